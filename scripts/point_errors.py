#!/usr/bin/python3
"""Where a bake's error is: per-vertex true error of a baked .ply against a reference .ply.

    /usr/bin/python3 scripts/point_errors.py REFERENCE.ply BAKE.ply [--worst N] [--json]

Both files must hold the same mesh (the same scene and --max-edge). Vertices are matched by index
over the front copies the two files share (back copies, appended after them, depend on the run and
are left out). Per vertex, the relative squared error sum_kc (x - r)^2 / (sum_kc r^2 + eps), eps 1e-4
of the median over lit vertices (docs/ERROR.md's floor), and over the lit vertices: the relative MSE,
the median and 99th-percentile relative error, the share of the relative MSE the worst 1% and 10%
carry, and the N worst vertices with their position, normal and brightness against the median.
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
    a = ap.parse_args()
    (ref, ref_sh), (bake, bake_sh) = read_ply(a.reference), read_ply(a.bake)
    if ref_sh.shape[1] != bake_sh.shape[1]:
        sys.exit("point_errors: the two files' SH orders differ")
    kind = "sample_kind" in ref.dtype.names
    # Front copies: the vertices both files have, in the same order (same mesh).
    m = min(len(ref), len(bake))
    same = np.ones(m, bool)
    for c in ("x", "y", "z", "nx", "ny", "nz"):
        same &= ref[c][:m] == bake[c][:m]
    n = m if same.all() else int(np.argmin(same))
    if n < m // 2:
        sys.exit("point_errors: the two files' vertices differ: not the same mesh")
    pos = np.stack([ref[c][:n] for c in "xyz"], 1)
    r = ref_sh[:n].astype(np.float64)
    x = bake_sh[:n].astype(np.float64)
    e2, lit, den, med = relative_squared_errors(((x - r) ** 2).sum(1), r)
    s = np.sort(e2[lit])[::-1]
    if a.json:
        print(json.dumps({"vertices": int(lit.sum()), "rel_mse": float(s.mean()), "median": float(np.sqrt(np.median(s))),
                          "p95": float(np.sqrt(np.quantile(s, 0.95))), "p99": float(np.sqrt(np.quantile(s, 0.99)))}))
        return
    print(f"{lit.sum()} lit vertices of {n}: relMSE {s.mean():.3g}, median relative error {100 * np.sqrt(np.median(s)):.2f}%, "
          f"99th percentile {100 * np.sqrt(np.quantile(s, 0.99)):.2f}%; the worst 1% carry {s[: len(s) // 100].sum() / s.sum():.0%} "
          f"of the relMSE, the worst 10% {s[: len(s) // 10].sum() / s.sum():.0%}")
    normal = np.stack([ref[c][:n] for c in ("nx", "ny", "nz")], 1)
    print("worst vertices: position, normal, brightness (squared norm over the median), relative error")
    for j in np.argsort(-e2)[: a.worst]:
        print(f"  ({pos[j][0]:.1f}, {pos[j][1]:.1f}, {pos[j][2]:.1f})  n ({normal[j][0]:.2f}, {normal[j][1]:.2f}, {normal[j][2]:.2f})"
              f"  {den[j] / med:.3g}  {100 * np.sqrt(e2[j]):.1f}%" + (f"  kind {ref['sample_kind'][j]}" if kind else ""))


if __name__ == "__main__":
    main()
