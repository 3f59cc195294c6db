"""Compares two OpenVDB files grid by grid, bit for bit, with pyopenvdb (Debian's python3-openvdb).

Usage: /usr/bin/python3 compare_vdb.py A.vdb B.vdb. Exit 0 when they hold the same grids. The files
themselves cannot be compared with cmp: OpenVDB writes a fresh UUID into every file's header (and
Blosc's output need not be the same for the same input across builds). So this compares what a
reader gets: the file's metadata, and for each grid its name, value type, class, background,
transform, metadata, active voxel count, tree shape (depth, leaf and internal node counts), every
active value (voxels and tiles) with its coordinates, and every value, active or not, inside the box
of its leaf nodes, read densely with copyToArray. Floats are compared by their bit patterns, so
that -0 differs from 0 and NaN equals the same NaN.

Outside the leaves' box a tree holds only tiles; the inactive ones are not walked one by one (a
grid of 8^3 voxels has 37,000 of them, all background in shbake's files, and walking them in Python
took 30 s for a bake's 139 grids): an inactive tile there is seen only through the node counts.
"""
import struct
import sys

import numpy as np
import pyopenvdb as vdb

# numpy's type for each pyopenvdb value type, with the number of components.
DENSE = {"float": (np.float32, 1), "vec3s": (np.float32, 3), "double": (np.float64, 1), "int32": (np.int32, 1),
         "int64": (np.int64, 1), "bool": (np.bool_, 1), "vec3d": (np.float64, 3), "vec3i": (np.int32, 3)}


def bits(value):
    """A float or vector value as the bytes of its float32 components: exact, and total over NaN and -0."""
    if isinstance(value, tuple):
        return struct.pack(f"<{len(value)}f", *value)
    return struct.pack("<f", value)


def value_at(grid, ijk):
    """The value and active state at a coordinate, for a readable message."""
    acc = grid.getConstAccessor()
    return acc.getValue(ijk), "active" if acc.isValueOn(ijk) else "inactive"


def describe(grid):
    """Everything a reader sees in a grid, as comparable Python values."""
    xf = grid.transform
    # The transform: the voxel size and where a few index points land cover a linear map.
    corners = [xf.indexToWorld(p) for p in ((0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1), (7, -5, 3))]
    active = [(v["min"], v["max"], bits(v["value"])) for v in grid.iterOnValues()]
    lo, hi = grid.evalLeafBoundingBox()
    dtype, components = DENSE[grid.valueTypeName]
    shape = tuple(max(0, h - l + 1) for l, h in zip(lo, hi)) + ((components,) if components > 1 else ())
    dense = np.zeros(shape, dtype=dtype)
    if dense.size:
        grid.copyToArray(dense, ijk=lo)
    return {
        "tree": (grid.treeDepth, grid.leafCount(), grid.nonLeafCount()),
        "active values": active,
        "leaf box": ((lo, hi), dense.tobytes()),
        "type": grid.valueTypeName,
        "class": grid.gridClass,
        "background": bits(grid.background),
        "transform": (tuple(xf.voxelSize()), corners),
        "metadata": {k: repr(grid[k]) for k in grid.metadata.keys()},
        "active voxels": grid.activeVoxelCount(),
    }


def differing_keys(what, a, b):
    """One failure line naming the keys whose values differ between the dictionaries a and b."""
    keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    return [f"{what} differs in {keys}: {[(a.get(k), b.get(k)) for k in keys]}"] if keys else []


def main(a_path, b_path):
    a_grids, a_meta = vdb.readAll(a_path)
    b_grids, b_meta = vdb.readAll(b_path)
    failures = differing_keys("file metadata", a_meta, b_meta)
    a_names, b_names = [g.name for g in a_grids], [g.name for g in b_grids]
    if a_names != b_names:
        failures.append(f"grid names differ: {a_names} vs {b_names}")
    b_by_name = {g.name: g for g in b_grids}
    for ga in a_grids:
        gb = b_by_name.get(ga.name)
        if gb is None:
            continue
        da, db = describe(ga), describe(gb)
        for key in da:
            if da[key] == db[key]:
                continue
            if key == "metadata":
                failures += differing_keys(f"grid {ga.name}: metadata", da[key], db[key])
            elif key == "active values":
                # Name the first voxel or tile that differs rather than printing whole trees.
                a = {v[:2]: v[2:] for v in da[key]}
                b = {v[:2]: v[2:] for v in db[key]}
                where = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
                ijk = where[0][0]
                failures.append(f"grid {ga.name}: {len(where)} of {len(a)} active values differ, the first at {ijk}: "
                                f"{value_at(ga, ijk)} vs {value_at(gb, ijk)}")
            elif key == "leaf box":
                box_a, box_b = da[key][0], db[key][0]
                if box_a != box_b:
                    failures.append(f"grid {ga.name}: the leaves' box differs: {box_a} vs {box_b}")
                elif da["active values"] == db["active values"]:  # else reported above
                    failures.append(f"grid {ga.name}: inactive values inside the leaves' box {box_a} differ")
            else:
                failures.append(f"grid {ga.name}: {key} differs: {da[key]} vs {db[key]}")
    shown = 8  # the first few name the problem; every grid of a diverged bake differs alike
    for f in failures[:shown]:
        print("FAIL " + f)
    if len(failures) > shown:
        print(f"FAIL ... and {len(failures) - shown} more")
    print(f"{len(a_grids)} grids compared: " + ("identical" if not failures else f"{len(failures)} differences"))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
