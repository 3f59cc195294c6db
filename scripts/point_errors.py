#!/usr/bin/python3
"""Where a bake's error is: per-vertex true error of a baked .ply against a reference .ply.

    /usr/bin/python3 scripts/point_errors.py REFERENCE.ply BAKE.ply [--worst N] [--json] [--interpolate]
        [--all-sides] [--within X0,Y0,Z0,X1,Y1,Z1]

Both files must hold the same mesh (the same scene and --max-edge). Vertices are matched by index
over the front copies the two files share (back copies, appended after them, depend on the run and
are left out). With --interpolate the meshes may differ (e.g. BAKE at --max-edge auto): BAKE's
radiance is what a viewer shows, interpolated linearly over its triangles, read at each of
REFERENCE's front vertices on the nearest triangle that faces the same way (BAKE's own vertex
where it has one there). Per vertex, the relative squared error sum_kc (x - r)^2 / (sum_kc r^2 +
eps), eps 1e-4 of the median over lit vertices (docs/ERROR.md's floor), and over the lit vertices: the relative MSE,
the median and 99th-percentile relative error, the share of the relative MSE the worst 1% and 10%
carry, and the N worst vertices with their position, normal and brightness against the median.
--all-sides judges every side both files hold, back copies included, each matched by its position
and normal (what the bake's own `--reference` compares); --within splits the figures between the
point sides inside an axis-aligned box and the rest (their counts, relative MSE and share of it).
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from shply import read_sh_arrays  # noqa: E402


def read_ply(path):
    """The vertex records and the dense coefficients (N, K, 3), either PLY layout."""
    _, _, rec, coeffs = read_sh_arrays(path)
    return rec, coeffs.reshape(len(rec), -1)


def read_mesh(path):
    """A baked .ply as (positions (N, 3), normals (N, 3), triangles (F, 3), coefficients (N, K)) and
    its vertex records."""
    faces = []
    _, _, rec, coeffs = read_sh_arrays(path, faces)
    if not faces:
        sys.exit(f"point_errors: {path} has no triangle list to interpolate over")
    pos = np.stack([rec[c] for c in "xyz"], 1).astype(np.float64)
    nrm = np.stack([rec[c] for c in ("nx", "ny", "nz")], 1).astype(np.float64)
    return (pos, nrm, faces[0], coeffs.reshape(len(rec), -1).astype(np.float64)), rec


SIDE = ("x", "y", "z", "nx", "ny", "nz")


def side_index(rec):
    """Each (position, normal) of the records to the index of its first record."""
    index = {}
    for j, key in enumerate(zip(*(np.asarray(rec[c]) for c in SIDE))):
        index.setdefault(key, j)
    return index


def back_copies(rec):
    """True for each vertex that repeats an earlier one's position with the exactly opposite normal."""
    seen, back = set(), np.zeros(len(rec), bool)
    cols = [rec[c] for c in ("x", "y", "z", "nx", "ny", "nz")]
    for j, (x, y, z, nx, ny, nz) in enumerate(zip(*cols)):
        if (x, y, z, -nx, -ny, -nz) in seen:
            back[j] = True
        seen.add((x, y, z, nx, ny, nz))
    return back


def interpolate_at(mesh, q, qn, candidates=48, chunk=4096):
    """interpolate_at_chunk over `chunk` points at a time (its arrays are points x candidates)."""
    parts = [interpolate_at_chunk(mesh, q[i:i + chunk], qn[i:i + chunk], candidates) for i in range(0, len(q), chunk)]
    return np.concatenate([x for x, _ in parts]), np.concatenate([d for _, d in parts])


def interpolate_at_chunk(mesh, q, qn, candidates):
    """The mesh's per-vertex coefficients, interpolated linearly at the points q (M, 3) of normals qn:
    on each point's nearest triangle among those whose corners' mean normal agrees with qn
    (cos > 0.5), at the closest point's barycentric coordinates (clamped to the triangle). Returns
    (M, K) coefficients and each point's distance to its triangle.
    The candidates are the triangles of the k nearest centroids. A triangle left out has its
    centroid at least d_k (the k-th nearest) away, so it is at least d_k - R from q, R the largest
    distance of a corner from its centroid: where the best candidate is nearer than that, it is the
    nearest triangle of all. So is one that q lies on (distance under 1e-5 of the mesh's size: the
    two meshes are subdivisions of one scene, written in single precision). Elsewhere the search is
    repeated with 8k candidates, up to 4,096, and then the best one found is taken."""
    from scipy.spatial import cKDTree
    pos, nrm, tri, coeffs = mesh
    a, b, c = pos[tri[:, 0]], pos[tri[:, 1]], pos[tri[:, 2]]
    centroid = (a + b + c) / 3
    reach = max(np.linalg.norm(v - centroid, axis=1).max() for v in (a, b, c))
    fn = nrm[tri].sum(1)
    fn /= np.maximum(np.linalg.norm(fn, axis=1, keepdims=True), 1e-30)
    k = min(candidates, len(tri))
    d_k, cand = cKDTree(centroid).query(q, k=k)
    cand, d_k = cand.reshape(len(q), -1), d_k.reshape(len(q), -1)[:, -1]
    A, B, C = a[cand], b[cand], c[cand]  # (M, k, 3)
    P = q[:, None, :]
    # Closest point: the plane's projection if its barycentrics are inside, else the nearest of the
    # three edges (each segment's clamped projection).
    e0, e1, v = B - A, C - A, P - A
    d00, d01, d11 = (e0 * e0).sum(-1), (e0 * e1).sum(-1), (e1 * e1).sum(-1)
    d20, d21 = (v * e0).sum(-1), (v * e1).sum(-1)
    den = np.maximum(d00 * d11 - d01 * d01, 1e-300)
    w1 = (d11 * d20 - d01 * d21) / den
    w2 = (d00 * d21 - d01 * d20) / den
    bary = np.stack([1 - w1 - w2, w1, w2], -1)
    inside = (bary >= 0).all(-1)
    best_d = np.where(inside, np.linalg.norm(P - (A + w1[..., None] * e0 + w2[..., None] * e1), axis=-1), np.inf)
    for (i, j) in ((0, 1), (1, 2), (2, 0)):
        X, Y = (A, B, C)[i], (A, B, C)[j]
        t = np.clip(((P - X) * (Y - X)).sum(-1) / np.maximum(((Y - X) ** 2).sum(-1), 1e-300), 0, 1)
        d = np.linalg.norm(P - (X + t[..., None] * (Y - X)), axis=-1)
        better = ~inside & (d < best_d)
        best_d = np.where(better, d, best_d)
        w = np.zeros_like(bary)
        w[..., i], w[..., j] = 1 - t, t
        bary = np.where(better[..., None], w, bary)
    facing = (fn[cand] * qn[:, None, :]).sum(-1) > 0.5
    best_d = np.where(facing, best_d, np.inf)
    pick = np.argmin(best_d, 1)
    rows = np.arange(len(q))
    f, wb, dist = cand[rows, pick], bary[rows, pick], best_d[rows, pick]
    x = (coeffs[tri[f]] * wb[:, :, None]).sum(1)
    size = np.linalg.norm(pos.max(0) - pos.min(0))
    unsure = ~((dist <= d_k - reach) | (dist <= 1e-5 * size))
    if unsure.any():
        if k == len(tri) or k >= 4096:  # every triangle was a candidate, or enough were
            if not np.isfinite(dist).all():
                sys.exit(f"point_errors: {int((~np.isfinite(dist)).sum())} reference vertices have no triangle facing their way")
        else:
            x[unsure], dist[unsure] = interpolate_at(mesh, q[unsure], qn[unsure], k * 8, max(1, 4096 * 48 // (k * 8)))
    return x, dist


def relative_squared_errors(num, ref):
    """Per vertex sum_kc err^2 / (sum_kc r^2 + eps) for squared errors `num` (N,) against the
    coefficients `ref` (N, K): eps is 1e-4 of the median over lit vertices (docs/ERROR.md's floor),
    and a vertex is lit when its squared norm exceeds 1e-14 of the largest. Returns (e2, lit, den,
    median): e2 is 0 where unlit; den the squared norms and median their median over lit vertices."""
    den = (ref**2).sum(1)
    lit = den > 1e-14 * den.max()
    med = np.median(den[lit])
    return np.where(lit, num / (den + 1e-4 * med), 0.0), lit, den, med


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference")
    ap.add_argument("bake")
    ap.add_argument("--worst", type=int, default=10)
    ap.add_argument("--json", action="store_true", help="print relMSE, median, p95 and p99 as one JSON object")
    ap.add_argument("--interpolate", action="store_true",
                    help="BAKE's mesh may differ: read its interpolated radiance at REFERENCE's vertices")
    ap.add_argument("--all-sides", action="store_true",
                    help="judge back copies too, every side matched by position and normal (as the bake's --reference does)")
    ap.add_argument("--within", metavar="X0,Y0,Z0,X1,Y1,Z1",
                    help="split the figures between the sides inside this box and the rest")
    a = ap.parse_args()
    if a.all_sides and a.interpolate:
        sys.exit("point_errors: --all-sides needs the same mesh; it does not go with --interpolate")
    box = None
    if a.within is not None:
        try:
            box = np.array([float(t) for t in a.within.split(",")])
        except ValueError:
            box = np.zeros(0)
        if box.shape != (6,) or not np.all(box[:3] <= box[3:]):
            sys.exit(f"point_errors: --within {a.within}: expected six numbers X0,Y0,Z0,X1,Y1,Z1 with X0 <= X1, Y0 <= Y1, Z0 <= Z1")
    ref, ref_sh = read_ply(a.reference)
    kind = "sample_kind" in ref.dtype.names
    if a.interpolate:
        mesh, mesh_rec = read_mesh(a.bake)
        if mesh[3].shape[1] != ref_sh.shape[1]:
            sys.exit("point_errors: the two files' SH orders differ")
        # The reference's front copies, as without --interpolate: its back copies (a vertex at an
        # earlier one's position with the exactly opposite normal, appended after every front
        # vertex) depend on the run and are left out.
        sel = np.flatnonzero(~back_copies(ref))
        pos = np.stack([ref[c][sel] for c in "xyz"], 1).astype(np.float64)
        qn = np.stack([ref[c][sel] for c in ("nx", "ny", "nz")], 1).astype(np.float64)
        # Where the bake has a vertex at the same position with the same normal, that vertex's own
        # value (what the viewer shows there, and exact where the two meshes are the same);
        # elsewhere the interpolation.
        index = side_index(mesh_rec)
        cols = [ref[c][sel] for c in SIDE]
        same = np.array([index.get(key, -1) for key in zip(*cols)], np.int64)
        x = np.empty((len(pos), mesh[3].shape[1]))
        x[same >= 0] = mesh[3][same[same >= 0]]
        if (same < 0).any():
            x[same < 0], _ = interpolate_at(mesh, pos[same < 0], qn[same < 0])
        r = ref_sh[sel].astype(np.float64)
    elif a.all_sides:
        bake, bake_sh = read_ply(a.bake)
        if ref_sh.shape[1] != bake_sh.shape[1]:
            sys.exit("point_errors: the two files' SH orders differ")
        # Every side the two files share, matched by position and normal.
        index = side_index(bake)
        match = np.array([index.get(key, -1) for key in zip(*(np.asarray(ref[c]) for c in SIDE))], np.int64)
        sel = np.flatnonzero(match >= 0)
        if len(sel) < len(ref) // 2:
            sys.exit("point_errors: the two files' vertices differ: not the same mesh")
        pos = np.stack([ref[c][sel] for c in "xyz"], 1)
        r = ref_sh[sel].astype(np.float64)
        x = bake_sh[match[sel]].astype(np.float64)
    else:
        bake, bake_sh = read_ply(a.bake)
        if ref_sh.shape[1] != bake_sh.shape[1]:
            sys.exit("point_errors: the two files' SH orders differ")
        # Front copies: the vertices both files have, in the same order (same mesh).
        m = min(len(ref), len(bake))
        same = np.ones(m, bool)
        for c in ("x", "y", "z", "nx", "ny", "nz"):
            same &= ref[c][:m] == bake[c][:m]
        n = m if same.all() else int(np.argmin(same))
        if n < m // 2:
            sys.exit("point_errors: the two files' vertices differ: not the same mesh")
        sel = np.arange(n)
        pos = np.stack([ref[c][:n] for c in "xyz"], 1)
        r = ref_sh[:n].astype(np.float64)
        x = bake_sh[:n].astype(np.float64)
    e2, lit, den, med = relative_squared_errors(((x - r) ** 2).sum(1), r)
    s = np.sort(e2[lit])[::-1]
    split = {}
    if box is not None:
        inside = np.all((pos >= box[:3]) & (pos <= box[3:]), 1)
        for name, m in (("inside", lit & inside), ("outside", lit & ~inside)):
            split[name] = {"vertices": int(m.sum()), "rel_mse": float(e2[m].mean()) if m.any() else 0.0,
                           "share": float(e2[m].sum() / s.sum()) if s.sum() > 0 else 0.0}
    if a.json:
        out = {"vertices": int(lit.sum()), "rel_mse": float(s.mean()), "median": float(np.sqrt(np.median(s))),
               "p95": float(np.sqrt(np.quantile(s, 0.95))), "p99": float(np.sqrt(np.quantile(s, 0.99)))}
        out.update(split)
        print(json.dumps(out))
        return
    print(f"{lit.sum()} lit vertices of {len(sel)}: relMSE {s.mean():.3g}, median relative error {100 * np.sqrt(np.median(s)):.2f}%, "
          f"99th percentile {100 * np.sqrt(np.quantile(s, 0.99)):.2f}%; the worst 1% carry {s[: len(s) // 100].sum() / s.sum():.0%} "
          f"of the relMSE, the worst 10% {s[: len(s) // 10].sum() / s.sum():.0%}")
    for name, v in split.items():
        print(f"{name} the box {a.within}: {v['vertices']} lit sides, relMSE {v['rel_mse']:.3g}, {v['share']:.0%} of the relMSE")
    normal = np.stack([ref[c][sel] for c in ("nx", "ny", "nz")], 1)
    print("worst vertices: position, normal, brightness (squared norm over the median), relative error")
    for j in np.argsort(-e2)[: a.worst]:
        print(f"  ({pos[j][0]:.1f}, {pos[j][1]:.1f}, {pos[j][2]:.1f})  n ({normal[j][0]:.2f}, {normal[j][1]:.2f}, {normal[j][2]:.2f})"
              f"  {den[j] / med:.3g}  {100 * np.sqrt(e2[j]):.1f}%" + (f"  kind {ref['sample_kind'][sel[j]]}" if kind else ""))


if __name__ == "__main__":
    main()
