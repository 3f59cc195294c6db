#!/usr/bin/env python3
"""Writes the binary members of the malformed-file battery (the .ply and .vdb files here).

Run with /usr/bin/python3 (pyopenvdb is Debian's python3-openvdb). The files are checked in; this
script is how they were made, so that each can be remade or changed on purpose.
"""
import math
import os
import struct

import numpy as np
import pyopenvdb as vdb

HERE = os.path.dirname(os.path.abspath(__file__))


def ply(name, order=0, count=3, fmt="binary_little_endian", magic="ply", sh_order_line=None,
        props=None, values=None, body_bytes=None, faces=((0, 1, 2),), face_prop="property list uchar int vertex_indices",
        face_data=None, end_header=True, vertex_element=True):
    """A small SH PLY: header lines, then `count` vertices of float x y z nx ny nz, sh_*_k, uchar sample_kind.

    vertex_element=False leaves the vertex element (its header lines and its data) out, faces only."""
    nk = (order + 1) ** 2
    if props is None:
        props = ["float " + p for p in ("x", "y", "z", "nx", "ny", "nz")]
        props += ["float sh_%s_%d" % (c, k) for k in range(nk) for c in "rgb"]
        props += ["uchar sample_kind"]
    head = [magic, "format %s 1.0" % fmt, "comment shbake_format 1"]
    head.append(sh_order_line if sh_order_line is not None else "comment sh_order %d" % order)
    if vertex_element:
        head.append("element vertex %d" % count)
        head += ["property " + p for p in props]
    head.append("element face %d" % len(faces))
    head.append(face_prop)
    if end_header:
        head.append("end_header")
    body = b""
    for v in range(3 if vertex_element else 0):
        vals = [float(v), 0.0, 0.0, 0.0, 0.0, 1.0] + [1.0] * (3 * nk) if values is None else values(v)
        body += struct.pack("<%df" % len(vals), *vals) + struct.pack("<B", 0 if v < 2 else 1)
    if face_data is not None:
        body += face_data
    else:
        for f in faces:
            body += struct.pack("<B3i", 3, *f)
    if body_bytes is not None:
        body = body[:body_bytes]
    with open(os.path.join(HERE, name), "wb") as out:
        out.write(("\n".join(head) + "\n").encode() + body)


def main():
    # PLY
    ply("ply-wrong-magic.ply", magic="plx")
    ply("ply-ascii.ply", fmt="ascii")
    ply("ply-big-endian.ply", fmt="binary_big_endian")
    ply("ply-no-end-header.ply", end_header=False, body_bytes=0)
    ply("ply-no-sh-order.ply", sh_order_line="comment made by hand")
    ply("ply-sh-order-out-of-range.ply", sh_order_line="comment sh_order 99")
    ply("ply-sh-order-not-a-number.ply", sh_order_line="comment sh_order two")
    ply("ply-unknown-property-type.ply", props=["float128 x"])
    ply("ply-truncated-body.ply", body_bytes=60)
    ply("ply-vertex-count-mismatch.ply", count=5)
    ply("ply-vertex-count-huge.ply", count=4000000000)
    nk1 = 4  # order 1 declared, only coefficient 0 present
    ply("ply-missing-sh-properties.ply", order=1,
        props=["float " + p for p in ("x", "y", "z", "nx", "ny", "nz")] + ["float sh_%s_0" % c for c in "rgb"],
        values=lambda v: [float(v), 0, 0, 0, 0, 1, 1, 1, 1])
    ply("ply-sh-property-beyond-order.ply",
        props=["float " + p for p in ("x", "y", "z", "nx", "ny", "nz")] + ["float sh_%s_%d" % (c, k) for k in (0, 9) for c in "rgb"],
        values=lambda v: [float(v), 0, 0, 0, 0, 1] + [1.0] * 6)
    ply("ply-no-position.ply",
        props=["float " + p for p in ("nx", "ny", "nz")] + ["float sh_%s_0" % c for c in "rgb"] + ["uchar sample_kind"],
        values=lambda v: [0, 0, 1, 1, 1, 1])
    ply("ply-nan-coefficient.ply", values=lambda v: [float(v), 0, 0, 0, 0, 1, 1.0, math.nan if v == 1 else 1.0, 1.0])
    ply("ply-inf-position.ply", values=lambda v: [math.inf if v == 2 else float(v), 0, 0, 0, 0, 1, 1.0, 1.0, 1.0])
    ply("ply-face-index-out-of-range.ply", faces=((0, 1, 7),))
    ply("ply-face-negative-list-count.ply", face_prop="property list int int vertex_indices",
        face_data=struct.pack("<i", -1) + struct.pack("<3i", 0, 1, 2))
    ply("ply-face-truncated.ply", body_bytes=3 * 37 + 5)
    kinds = lambda v: [float(v), 0, 0, 0, 0, 1, 1.0, 1.0, 1.0]
    ply("ply-sample-kind-out-of-range.ply", values=kinds)
    with open(os.path.join(HERE, "ply-sample-kind-out-of-range.ply"), "r+b") as f:
        data = f.read()
        start = data.index(b"end_header\n") + len(b"end_header\n")
        f.seek(start + 36)  # vertex 0's sample_kind
        f.write(bytes([9]))
    open(os.path.join(HERE, "ply-empty.ply"), "wb").close()
    ply("ply-face-without-vertex-element.ply", vertex_element=False)
    # The albedo-texture layer (README, "What the PLY holds"): a texcoord list of 4 numbers for 3
    # corners, and a texnumber that names no TextureFile.
    textured = "property list uchar int vertex_indices\nproperty list uchar float texcoord\nproperty int texnumber"
    ply("ply-texcoord-wrong-count.ply", face_prop=textured,
        face_data=struct.pack("<B3i", 3, 0, 1, 2) + struct.pack("<B4f", 4, 0, 0, 1, 0) + struct.pack("<i", -1))
    ply("ply-texnumber-out-of-range.ply", face_prop=textured,
        face_data=struct.pack("<B3i", 3, 0, 1, 2) + struct.pack("<B6f", 6, 0, 0, 1, 0, 0, 1) + struct.pack("<i", 2))

    # VDB
    def sh_grid(k, value=1.0, grid_type=vdb.Vec3SGrid):
        g = grid_type()
        g.name = "sh_%d" % k
        g.transform = vdb.createLinearTransform(0.5)
        shape = (2, 2, 2, 3) if grid_type is vdb.Vec3SGrid else (2, 2, 2)
        g.copyFromArray(np.full(shape, value, dtype=np.float32))
        return g

    path = lambda n: os.path.join(HERE, n)
    vdb.write(path("vdb-valid-order-0.vdb"), grids=[sh_grid(0)], metadata={"sh_order": 0})
    data = open(path("vdb-valid-order-0.vdb"), "rb").read()
    open(path("vdb-truncated.vdb"), "wb").write(data[: len(data) // 2])
    os.remove(path("vdb-valid-order-0.vdb"))
    open(path("vdb-header-only.vdb"), "wb").write(data[:16])
    open(path("vdb-not-a-vdb.vdb"), "wb").write(b"this is a text file, not OpenVDB\n")
    open(path("vdb-empty.vdb"), "wb").close()
    density = vdb.FloatGrid()
    density.name = "density"
    density.copyFromArray(np.ones((2, 2, 2), dtype=np.float32))
    vdb.write(path("vdb-no-sh-grids.vdb"), grids=[density], metadata={"sh_order": 0})
    vdb.write(path("vdb-wrong-grid-type.vdb"), grids=[sh_grid(0, grid_type=vdb.FloatGrid)], metadata={"sh_order": 0})
    vdb.write(path("vdb-no-sh-order.vdb"), grids=[sh_grid(0)])
    vdb.write(path("vdb-sh-order-not-an-integer.vdb"), grids=[sh_grid(0)], metadata={"sh_order": "two"})
    vdb.write(path("vdb-sh-order-out-of-range.vdb"), grids=[sh_grid(0)], metadata={"sh_order": -3})
    vdb.write(path("vdb-missing-grid.vdb"), grids=[sh_grid(0)], metadata={"sh_order": 1})
    nan_grid = sh_grid(0)
    nan_grid.getAccessor().setValueOn((1, 0, 1), (1.0, math.nan, 1.0))  # copyFromArray drops NaN voxels
    vdb.write(path("vdb-nan-coefficient.vdb"), grids=[nan_grid], metadata={"sh_order": 0})
    # A valid sh_0 beside a NaN where the per-probe grids hold a value for an active probe.
    rel_error = vdb.FloatGrid()
    rel_error.name = "rel_error"
    rel_error.transform = vdb.createLinearTransform(0.5)
    rel_error.copyFromArray(np.full((2, 2, 2), 0.01, dtype=np.float32))
    rel_error.getAccessor().setValueOn((1, 0, 1), math.nan)
    vdb.write(path("vdb-nan-rel-error.vdb"), grids=[sh_grid(0), rel_error], metadata={"sh_order": 0})
    offset = vdb.Vec3SGrid()
    offset.name = "probe_offset"
    offset.transform = vdb.createLinearTransform(0.5)
    offset.getAccessor().setValueOn((1, 0, 1), (0.0, math.nan, 0.0))
    vdb.write(path("vdb-nan-probe-offset.vdb"), grids=[sh_grid(0), offset], metadata={"sh_order": 0})


if __name__ == "__main__":
    main()
