#!/usr/bin/python3
"""The tables of docs/bench-gather-rate.md from bench/gather_rate.sh's bakes.

    /usr/bin/python3 scripts/gather_rate_report.py WORK CASE...

WORK holds CASE-MODE-SEED.{json,ply,vdb} (MODE 0.25 or auto). sunsky: each bake's true error
against the reference (CASE-MODE-SEED.vertex-error.json and .probe-error.json, written by the
bench). roof, box: consecutive seeds paired, the relative MSE between a pair's two bakes
(scripts/point_errors.py and probe_errors.py with one bake as the other's reference).
"""
import glob
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def load(path):
    with open(path) as f:
        return json.load(f)


def rate_of(report):
    g = report.get("gather_rate", {})
    v, p = g.get("vertices", {}).get("chosen"), g.get("probes", {}).get("chosen")
    if g.get("rule") != "auto":
        return f"{g.get('base', 0):g}"
    return f"{v:.3g} / {p:.3g}" if v is not None and p is not None else f"{v or p:.3g}"


def errors(ref, bake):
    out = {}
    for kind, script, ext in (("v", "point_errors.py", ".ply"), ("p", "probe_errors.py", ".vdb")):
        if not (os.path.exists(ref + ext) and os.path.exists(bake + ext)):
            continue
        run = subprocess.run([sys.executable, os.path.join(HERE, script), ref + ext, bake + ext, "--json"], capture_output=True, text=True)
        if run.returncode == 0:
            out[kind] = json.loads(run.stdout)
    return out


def bakes(work, case):
    found = {}
    for path in glob.glob(os.path.join(work, f"{case}-*-*.json")):
        m = re.match(rf"{case}-(0\.25|auto)-(\d+)\.json$", os.path.basename(path))
        if m:
            found[(m.group(1), int(m.group(2)))] = path[:-5]
    return found


def sunsky(work):
    print("## Sponza under sun and sky: true error against the reference")
    print()
    ref = open(os.path.join(work, "sunsky.ref")).read().strip() if os.path.exists(os.path.join(work, "sunsky.ref")) else "?"
    print(f"Reference: `{ref}.*` (bench/leave_out.sh's case). Rates: vertices / probes.")
    print()
    print("| seed | --gathers | rate | paths | gather rays | shadow rays | vertices relMSE | vertices median | probes relMSE | probes median |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    found = bakes(work, "sunsky")
    for seed in sorted({s for _, s in found}):
        for mode in ("0.25", "auto"):
            b = found.get((mode, seed))
            if not b:
                continue
            r, v, p = load(b + ".json"), load(b + ".vertex-error.json"), load(b + ".probe-error.json")
            print(f"| {seed} | {mode} | {rate_of(r)} | {r['paths']:,} | {r['gather_rays']:.3g} | {r['shadow_rays']:.3g} | "
                  f"{v['rel_mse']:.3g} | {100 * v['median']:.1f}% | {p['rel_mse']:.3g} | {100 * p['median']:.1f}% |")
    print()


def paired(work, case, title):
    print(f"## {title}: the error between pairs of bakes")
    print()
    print("| seeds | --gathers | rate | paths | vertices pair relMSE | vertices median | probes pair relMSE | probes median |")
    print("|---|---|---|---|---|---|---|---|")
    found = bakes(work, case)
    seeds = sorted({s for _, s in found})
    for mode in ("0.25", "auto"):
        for a, b in zip(seeds[0::2], seeds[1::2]):
            if (mode, a) not in found or (mode, b) not in found:
                continue
            ra, rb = load(found[(mode, a)] + ".json"), load(found[(mode, b)] + ".json")
            e = errors(found[(mode, a)], found[(mode, b)])
            v, p = e.get("v", {}), e.get("p", {})
            fmt = lambda d, k, pct=False: (f"{100 * d[k]:.1f}%" if pct else f"{d[k]:.3g}") if k in d else "-"
            print(f"| {a}, {b} | {mode} | {rate_of(ra)} | {ra['paths']:,}, {rb['paths']:,} | {fmt(v, 'rel_mse')} | {fmt(v, 'median', True)} | "
                  f"{fmt(p, 'rel_mse')} | {fmt(p, 'median', True)} |")
    print()


def main():
    work, cases = sys.argv[1], sys.argv[2:]
    for c in cases:
        if c == "sunsky":
            sunsky(work)
        elif c == "roof":
            paired(work, "roof", "Sponza lit through its roof, as loaded, --voxel 2")
        elif c == "box":
            paired(work, "box", "The built-in box, --max-edge 20 --voxel 50")


if __name__ == "__main__":
    main()
