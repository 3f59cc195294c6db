#!/usr/bin/python3
"""Where a bake's error is: per-vertex true error of a baked .ply against a reference .ply.

    /usr/bin/python3 scripts/point_errors.py REFERENCE.ply BAKE.ply [--worst N]

Both files must hold the same mesh (the same scene and --max-edge). Vertices are matched by index
over the front copies the two files share (back copies, appended after them, depend on the run and
are left out). Per vertex, the relative squared error sum_kc (x - r)^2 / (sum_kc r^2 + eps), eps 1e-4
of the median over lit vertices (docs/ERROR.md's floor), and over the lit vertices: the relative MSE,
the median and 99th-percentile relative error, the share of the relative MSE the worst 1% and 10%
carry, and the N worst vertices with their position, normal and brightness against the median.
"""
import argparse
import sys

import numpy as np

TYPES = {"float": "<f4", "uchar": "u1", "int": "<i4", "uint": "<u4"}


def read_ply(path):
    with open(path, "rb") as f:
        props, n, element = [], 0, None
        while True:
            line = f.readline().decode("ascii", errors="replace").strip()
            if not line:
                sys.exit(f"point_errors: {path}: no end_header")
            words = line.split()
            if words[0] == "element":
                element = words[1]
                if element == "vertex":
                    n = int(words[2])
            elif words[0] == "property" and element == "vertex":
                props.append((words[2], TYPES[words[1]]))
            elif words[0] == "end_header":
                break
        rec = np.frombuffer(f.read(n * np.dtype(props).itemsize), dtype=np.dtype(props))
    return rec


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference")
    ap.add_argument("bake")
    ap.add_argument("--worst", type=int, default=10)
    a = ap.parse_args()
    ref, bake = read_ply(a.reference), read_ply(a.bake)
    sh = [p for p in ref.dtype.names if p.startswith("sh_")]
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
    r = np.stack([ref[p][:n].astype(np.float64) for p in sh], 1)
    x = np.stack([bake[p][:n].astype(np.float64) for p in sh], 1)
    num, den = ((x - r) ** 2).sum(1), (r**2).sum(1)
    lit = den > 1e-14 * den.max()
    med = np.median(den[lit])
    e2 = np.where(lit, num / (den + 1e-4 * med), 0.0)
    s = np.sort(e2[lit])[::-1]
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
