#!/usr/bin/python3
"""The local and forward estimators side by side, per scene, from shbake --report files.

    /usr/bin/python3 scripts/efficiency_table.py [--plot-dir DIR] SCENE:BUDGET:LOCAL.json:FORWARD.json ...

For every scene, budget and kind of point (vertices, probes), from the pair of bakes of that
budget (a bake's own end, not a checkpoint of a longer bake: the pilots of the adaptive allocation
take a share of the budget, which a longer bake's early checkpoints overstate), the table gives each estimator's true
relative MSE less the reference's own share (the reports' last checkpoint, from a bake with
--reference), its figure of merit 1/(relMSE T) and the ratio forward/local of the relative MSE at
equal time: above 1, the local estimate is better. With --plot-dir, one plot of relative MSE
against time per scene, from its longest pair's checkpoints. Uses Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import json
import os
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"efficiency_table: {path}: {e}")


def corrected(c, part):
    """relMSE of `part` ('vertex' or 'probe') less the reference's share; None where absent."""
    if f"{part}_rel_mse" not in c:
        return None
    return c[f"{part}_rel_mse"] - c[f"{part}_reference_rel_mse"]


def rows(scene, budget, local, forward):
    out = []
    for part, name in (("vertex", "vertices"), ("probe", "probes")):
        a, f = local["checkpoints"][-1], forward["checkpoints"][-1]
        la, lf = corrected(a, part), corrected(f, part)
        if la is None or lf is None:
            continue
        fom = lambda e, c: f"{1 / (e * c['seconds']):.3g}" if e > 0 else "n/a"
        ratio = f"{lf / la:.2f}" if la > 0 and lf > 0 else "n/a"
        out.append(f"| {scene} | {name} | {budget} | {a['paths']:,} | {la:.3g} | {fom(la, a)} | {f['paths']:,} | {lf:.3g} | "
                   f"{fom(lf, f)} | **{ratio}** |")
    return out


def plot(scene, local, forward, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.8), dpi=120)
    for label, rep, style in (("local", local, "-o"), ("forward", forward, "-s")):
        for part, colour in (("vertex", "C0"), ("probe", "C1")):
            pts = [(c["seconds"], corrected(c, part)) for c in rep["checkpoints"]]
            pts = [(t, e) for t, e in pts if e is not None and e > 0]
            if pts:
                ax.loglog(*zip(*pts), style, ms=3, color=colour, alpha=1.0 if label == "local" else 0.6,
                          label=f"{label}, {part} relMSE")
    ax.set_xlabel("seconds (one thread each, side by side)")
    ax.set_ylabel("true relative MSE, less the reference's")
    ax.set_title(scene)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pairs", nargs="+", help="SCENE:BUDGET:LOCAL.json:FORWARD.json")
    ap.add_argument("--plot-dir")
    a = ap.parse_args()
    print("| scene | points | budget (s) | local paths | local relMSE | local FOM | forward paths | forward relMSE | forward FOM | forward / local |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    longest = {}
    for spec in a.pairs:
        scene, budget, lp, fp = spec.split(":")
        local, forward = load(lp), load(fp)
        for r in rows(scene, budget, local, forward):
            print(r)
        if scene not in longest or float(budget) > longest[scene][0]:
            longest[scene] = (float(budget), local, forward)
    if a.plot_dir:
        for scene, (_, local, forward) in longest.items():
            plot(scene, local, forward, os.path.join(a.plot_dir, f"{scene}.png"))


if __name__ == "__main__":
    main()
