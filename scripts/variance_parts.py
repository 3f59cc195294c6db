#!/usr/bin/python3
"""One table row per setting of bench/variance_parts.sh, from its bakes in WORK.

    /usr/bin/python3 scripts/variance_parts.py WORK LABEL [LABEL ...]

For each LABEL, the bakes WORK/LABEL-K-S.{ply,json} (pair K, seed S = 1, 2): their mean paths,
seconds and shadow rays, the means of their own estimated errors (RMS, median and 95th percentile
over lit point sides), and from each pair the true error of one bake: per vertex, half the squared
difference of the two bakes over the squared brightness (sum over coefficients and channels, with
docs/ERROR.md's floor of 1% of the median: point_errors.relative_squared_errors), the mean over
lit vertices (relative MSE) and the square root of the median; and the bakes' estimated RMS error over the true RMS error, the square
root of that relative MSE (docs/ERROR.md's figure is that RMS over lit point sides). The
brightness is the mean of the first LABEL's bakes, so every row is judged against the same
radiance. Vertices are the front copies (the report's sample_vertices).
"""
import glob
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from point_errors import read_ply, relative_squared_errors  # noqa: E402


def front(path, n):
    """The first n vertices' coefficients (N, K), in double precision."""
    return read_ply(path)[1][:n].astype(np.float64)


def pairs(work, label):
    ks = sorted({int(os.path.basename(f).rsplit("-", 2)[1]) for f in glob.glob(f"{work}/{label}-*-1.ply")})
    return [(f"{work}/{label}-{k}-1", f"{work}/{label}-{k}-2") for k in ks]


def main():
    work, labels = sys.argv[1], sys.argv[2:]
    first = pairs(work, labels[0])
    if not first:
        sys.exit(f"variance_parts: no bakes of {labels[0]} in {work}")
    # Front copies: the mesh's vertices, the report's sample_vertices (back copies follow them and
    # depend on the run).
    n = json.load(open(first[0][0] + ".json"))["sample_vertices"]
    ref = np.mean([front(p + ".ply", n) for pr in first for p in pr], axis=0)
    print("| setting | bakes | paths | seconds | shadow rays | estimated RMS | estimated median | estimated p95 "
          "| true relMSE (per pair) | true median | estimated RMS over true RMS |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for label in labels:
        prs = pairs(work, label)
        if not prs:
            sys.exit(f"variance_parts: no bakes of {label} in {work}")
        js = [json.load(open(p + ".json")) for pr in prs for p in pr]
        rel, med = [], []
        for a, b in prs:
            e2, lit, _, _ = relative_squared_errors(((front(a + ".ply", n) - front(b + ".ply", n)) ** 2).sum(1) / 2, ref)
            rel.append(e2[lit].mean())
            med.append(np.sqrt(np.median(e2[lit])))
        mean = lambda key: np.mean([j[key] for j in js])  # noqa: E731
        print(f"| {label} | {len(js)} | {mean('paths'):,.0f} | {mean('seconds'):.1f} | {mean('shadow_rays'):.3g} "
              f"| {100 * mean('estimated_relative_error'):.2f}% | {100 * mean('point_relative_error_median'):.2f}% "
              f"| {100 * mean('point_relative_error_p95'):.2f}% | {np.mean(rel):.2e} ({' '.join(f'{r:.1e}' for r in rel)}) "
              f"| {100 * np.mean(med):.2f}% | {mean('estimated_relative_error') / np.sqrt(np.mean(rel)):.2f} |")


if __name__ == "__main__":
    main()
