#!/usr/bin/python3
"""scripts/point_errors.py --interpolate reads a mesh's radiance where another mesh's vertices are,
as the viewer's linear interpolation shows it. Checked against exact answers on synthetic meshes:

1. a linear field over a square, on a coarse grid of triangles, read at the vertices of a finer one
   (and at random points): linear interpolation reproduces a linear field exactly, so the values
   must agree to rounding (1e-12 of the field's size);
2. two sheets in one plane facing opposite ways, each with its own field: a point reads the sheet
   that faces its way;
3. one large triangle among many small ones whose centroids are nearer the point than the large
   triangle's: the point lies on the large one and must read it (the search's widening step);
4. the whole command on two PLY files written here: a fine reference with back copies (the same
   positions, opposite normals, other values) and a coarse bake of the same linear field: the
   relative MSE must be zero to rounding, over the reference's front vertices alone;
5. --all-sides on two files of the same mesh whose back copies come in other orders: each side is
   matched by position and normal, so one back side set off by a known amount gives exactly its
   relative squared error over the count of sides, and --within a box around it puts all of it
   inside.
Exits non-zero with a message on the first failure.
"""
import json
import os
import struct
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from point_errors import interpolate_at  # noqa: E402

TOL = 1e-12  # rounding of a few products of numbers of order 1


def grid(n, z=0.0, normal=1.0):
    """An n x n vertex grid over [0, 1]^2 at height z, two triangles per cell, normals (0, 0, normal)."""
    u = np.linspace(0.0, 1.0, n)
    x, y = np.meshgrid(u, u, indexing="ij")
    pos = np.stack([x.ravel(), y.ravel(), np.full(n * n, z)], 1)
    nrm = np.tile([0.0, 0.0, normal], (n * n, 1))
    tri = []
    for i in range(n - 1):
        for j in range(n - 1):
            v = i * n + j
            t1, t2 = (v, v + n, v + n + 1), (v, v + n + 1, v + 1)
            tri += [t1, t2] if normal > 0 else [t1[::-1], t2[::-1]]
    return pos, nrm, np.array(tri, np.int64)


def field(p, w):
    """A linear field of two coefficients: w . (1, x, y, z), and twice that minus x."""
    f = w[0] + p @ np.asarray(w[1:])
    return np.stack([f, 2 * f - p[:, 0]], 1)


def write_ply(path, pos, nrm, tri, c0):
    """A shbake-style PLY of order 0: positions, normals, band 0 per channel, triangles."""
    head = ["ply", "format binary_little_endian 1.0", "comment shbake_format 2", "comment sh_order 0",
            f"element vertex {len(pos)}"] + [f"property float {n}" for n in ("x", "y", "z", "nx", "ny", "nz")]
    head += [f"property float sh_{ch}_0" for ch in "rgb"]
    head += [f"element face {len(tri)}", "property list uchar int vertex_indices", "end_header"]
    with open(path, "wb") as f:
        f.write(("\n".join(head) + "\n").encode("ascii"))
        for p, n, c in zip(pos, nrm, c0):
            f.write(struct.pack("<9f", *p, *n, *c))
        for t in tri:
            f.write(struct.pack("<B3i", 3, *t))


def fail(msg):
    sys.exit("check_point_errors: " + msg)


def main():
    # 1. Linear field, coarse 5 x 5 grid read at a fine 33 x 33 grid and at random points.
    w = (2.0, 3.0, -1.0, 0.0)
    pos, nrm, tri = grid(5)
    mesh = (pos, nrm, tri, field(pos, w))
    rng = np.random.default_rng(1)
    fine, _, _ = grid(33)
    q = np.concatenate([fine, np.column_stack([rng.random((500, 2)), np.zeros(500)])])
    qn = np.tile([0.0, 0.0, 1.0], (len(q), 1))
    x, dist = interpolate_at(mesh, q, qn, candidates=4)
    err = np.abs(x - field(q, w)).max()
    if err > TOL * 4 or dist.max() > TOL:
        fail(f"linear field: largest error {err:.3g}, largest distance {dist.max():.3g}")

    # 2. Two sheets facing opposite ways in one plane.
    p2, n2, t2 = grid(4, normal=-1.0)
    w2 = (-5.0, 0.5, 7.0, 0.0)
    both = (np.concatenate([pos, p2]), np.concatenate([nrm, n2]), np.concatenate([tri, t2 + len(pos)]),
            np.concatenate([field(pos, w), field(p2, w2)]))
    up, _ = interpolate_at(both, q, qn)
    down, _ = interpolate_at(both, q, -qn)
    e_up, e_down = np.abs(up - field(q, w)).max(), np.abs(down - field(q, w2)).max()
    if e_up > TOL * 10 or e_down > TOL * 10:
        fail(f"two sheets: the up-facing points are off by {e_up:.3g}, the down-facing by {e_down:.3g}")

    # 3. A large triangle (0,0)-(100,0)-(0,100) at z = 0, and 200 small ones at z = 0.01 just
    #    above the point (1, 1, 0): their centroids are far nearer it than the large one's (33, 33).
    big = np.array([[0.0, 0, 0], [100, 0, 0], [0, 100, 0]])
    small = []
    for s in range(200):
        c = np.array([1.0 + 0.01 * (s % 20), 1.0 + 0.01 * (s // 20), 0.01 + 0.001 * s])
        small += [c, c + [0.004, 0, 0], c + [0, 0.004, 0]]
    p3 = np.concatenate([big, np.array(small)])
    t3 = np.arange(len(p3)).reshape(-1, 3)
    n3 = np.tile([0.0, 0.0, 1.0], (len(p3), 1))
    w3 = (1.0, 0.25, 0.5, 0.0)
    c3 = field(p3, w3)
    c3[3:] = 1e3  # the small triangles' values: far from the large one's field
    qp = np.array([[1.0, 1.0, 0.0], [2.0, 1.5, 0.0]])
    x3, d3 = interpolate_at((p3, n3, t3, c3), qp, np.tile([0.0, 0.0, 1.0], (2, 1)), candidates=8)
    e3 = np.abs(x3 - field(qp, w3)).max()
    if e3 > TOL * 100 or d3.max() > TOL:
        fail(f"large triangle among small ones: off by {e3:.3g}, at distance {d3.max():.3g}")

    # 4. The command: values exact in single precision (multiples of 1/64 over a grid of step 1/8
    #    read from a grid of step 1/2), so the interpolation reproduces them to rounding.
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "point_errors.py")
    lin = lambda p: np.stack([1 + p[:, 0] + 0.5 * p[:, 1], 2 + 0.25 * p[:, 0], 3 - p[:, 1]], 1)
    fp, fnrm, ftri = grid(9)
    bp, bnrm, btri = grid(3)
    with tempfile.TemporaryDirectory() as d:
        ref_path, bake_path = os.path.join(d, "ref.ply"), os.path.join(d, "bake.ply")
        # The reference: front vertices, then their back copies with other values and flipped faces.
        write_ply(ref_path, np.concatenate([fp, fp]), np.concatenate([fnrm, -fnrm]),
                  np.concatenate([ftri, ftri[:, ::-1] + len(fp)]), np.concatenate([lin(fp), 50 + lin(fp)]))
        write_ply(bake_path, bp, bnrm, btri, lin(bp))
        res = subprocess.run([sys.executable, script, ref_path, bake_path, "--interpolate", "--json"],
                             capture_output=True, text=True)
        if res.returncode != 0:
            fail("point_errors.py --interpolate failed: " + res.stderr.strip())
        out = json.loads(res.stdout)
        if out["vertices"] != len(fp) or not out["rel_mse"] < 1e-12:
            fail(f"the command: {out['vertices']} vertices judged (expected {len(fp)} front vertices), relMSE {out['rel_mse']:.3g}")
        # 5. --all-sides: the bake's back copies in reverse order, one of them off by 0.5 in red.
        back = np.arange(len(fp))[::-1]
        vals = np.concatenate([lin(fp), 50 + lin(fp)[back]])
        off = 7  # a side among the bake's back copies
        vals[len(fp) + off, 0] += 0.5
        write_ply(bake_path, np.concatenate([fp, fp[back]]), np.concatenate([fnrm, -fnrm[back]]),
                  np.concatenate([ftri, ftri[:, ::-1] + len(fp)]), vals)
        ref_vals = np.concatenate([lin(fp), 50 + lin(fp)]).astype(np.float32).astype(np.float64)
        den = (ref_vals**2).sum(1)
        want = 0.25 / (den[len(fp) + back[off]] + 1e-4 * np.median(den)) / len(den)
        q = fp[back[off]]
        box = ",".join(f"{v:.6f}" for v in (*(q - 0.01), *(q + 0.01)))
        res = subprocess.run([sys.executable, script, ref_path, bake_path, "--all-sides", "--within", box, "--json"],
                             capture_output=True, text=True)
        if res.returncode != 0:
            fail("point_errors.py --all-sides failed: " + res.stderr.strip())
        side = json.loads(res.stdout)
        if side["vertices"] != 2 * len(fp) or abs(side["rel_mse"] - want) > 1e-6 * want:
            fail(f"--all-sides: {side['vertices']} sides (expected {2 * len(fp)}), relMSE {side['rel_mse']:.6g} (expected {want:.6g})")
        if side["inside"]["vertices"] != 2 or abs(side["inside"]["share"] - 1) > 1e-9 or side["outside"]["rel_mse"] != 0:
            fail(f"--within: {side['inside']} inside, {side['outside']} outside (expected the box's 2 sides to carry all of it)")
    print("check_point_errors: linear fields reproduced to", f"{max(err, e_up, e_down, e3):.2g}; the command's relMSE {out['rel_mse']:.2g}")


if __name__ == "__main__":
    main()
