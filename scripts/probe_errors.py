#!/usr/bin/python3
"""Where a probe volume's error is: per-probe true error of a baked .vdb against a reference .vdb.

    /usr/bin/python3 scripts/probe_errors.py REFERENCE.vdb BAKE.vdb [--json]

Both files must hold probes of the same voxel size (the same scene and --voxel); probes are matched
by voxel, over those active in both files' sh_0. Per probe, the relative squared error
sum_kc (x - r)^2 / (sum_kc r^2 + eps), eps 1e-4 of the median of sum_kc r^2 over lit probes
(docs/ERROR.md's floor), over the bands of the lower of the two orders, a coefficient that a probe
does not store (inactive in its sh_k) counting as 0. Prints, over lit probes, the relative MSE, the
median, 95th and 99th percentile relative error; --json prints them as one JSON object. Where the
bake has interpolated voxels (--probe-levels, its probe_interpolated grid), the same figures follow
for its baked and its interpolated voxels apart ("baked", "interpolated"). Needs
Debian's python3-openvdb (importable by /usr/bin/python3 only).
"""
import argparse
import json
import os
import sys

import numpy as np
import pyopenvdb as vdb

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from point_errors import relative_squared_errors  # noqa: E402  (the same error and floor as the vertices')


def active_voxels(grid):
    """The coordinates of a grid's active voxels, tiles expanded, in index order."""
    coords = []
    for v in grid.iterOnValues():
        (i0, j0, k0), (i1, j1, k1) = v["min"], v["max"]
        coords += [(i, j, k) for i in range(i0, i1 + 1) for j in range(j0, j1 + 1) for k in range(k0, k1 + 1)]
    return sorted(coords)


def read_levels(path):
    """Only what --split-by needs of a bake: its active voxels, and those it interpolated."""
    coords = active_voxels(vdb.read(path, "sh_0"))
    try:
        acc = vdb.read(path, "probe_interpolated").getConstAccessor()
    except (KeyError, RuntimeError, ValueError):
        return coords, set()
    return coords, {ijk for ijk in coords if acc.isValueOn(ijk)}


def read(path):
    grids, meta = vdb.readAll(path)
    g = {x.name: x for x in grids}
    order = int(meta["sh_order"])
    coords = active_voxels(g["sh_0"])
    c = np.zeros((len(coords), (order + 1) ** 2, 3))
    for kk in range((order + 1) ** 2):
        acc = g[f"sh_{kk}"].getConstAccessor()
        for p, ijk in enumerate(coords):
            if acc.isValueOn(ijk):
                c[p, kk] = acc.getValue(ijk)
    interpolated = set()
    if "probe_interpolated" in g:
        acc = g["probe_interpolated"].getConstAccessor()
        interpolated = {ijk for ijk in coords if acc.isValueOn(ijk)}
    return order, dict(zip(coords, range(len(coords)))), c, interpolated


def summary(e2):
    return {"probes": int(e2.size), "rel_mse": float(e2.mean()), "median": float(np.sqrt(np.median(e2))),
            "p95": float(np.sqrt(np.quantile(e2, 0.95))), "p99": float(np.sqrt(np.quantile(e2, 0.99)))}


def line(name, out):
    return (f"{out['probes']} lit {name}: relMSE {out['rel_mse']:.3g}, median relative error {100 * out['median']:.2f}%, "
            f"95th percentile {100 * out['p95']:.2f}%, 99th {100 * out['p99']:.2f}%")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("reference")
    ap.add_argument("bake")
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--split-by", metavar="LEVELS.vdb",
                    help="split the figures by the voxels this bake (of --probe-levels) baked and interpolated, to compare a "
                         "uniform bake with it on the same voxels")
    a = ap.parse_args()
    ro, rindex, rc, _ = read(a.reference)
    bo, bindex, bc, interpolated = read(a.bake)
    if a.split_by:
        split_voxels, interpolated = read_levels(a.split_by)
        if set(split_voxels) != set(bindex):
            raise SystemExit(f"probe_errors.py: {a.split_by} does not hold the same voxels as {a.bake}")
    nk = (min(ro, bo) + 1) ** 2
    both = [ijk for ijk in bindex if ijk in rindex]
    r = np.array([rc[rindex[ijk], :nk] for ijk in both]).reshape(len(both), -1)
    x = np.array([bc[bindex[ijk], :nk] for ijk in both]).reshape(len(both), -1)
    e2, lit, _, _ = relative_squared_errors(((x - r) ** 2).sum(1), r)
    e2 = e2[lit]
    out = summary(e2)
    if interpolated:
        filled = np.array([ijk in interpolated for ijk in both])[lit]
        out["baked"] = summary(e2[~filled])
        out["interpolated"] = summary(e2[filled]) if filled.any() else None
    if a.json:
        print(json.dumps(out))
    else:
        print(line("probes", out))
        if interpolated:
            print("  " + line("baked", out["baked"]))
            if out["interpolated"]:
                print("  " + line("interpolated", out["interpolated"]))

if __name__ == "__main__":
    main()
