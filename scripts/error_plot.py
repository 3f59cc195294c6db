#!/usr/bin/python3
"""Error against run time from shbake --report files: a log-log plot and a table.

    /usr/bin/python3 scripts/error_plot.py --out plot.png [--table table.md] [--title T] LABEL=REPORT.json ...

Each report's checkpoints give the estimated relative error (always) and the true one (when the bake
had a --reference). The plot draws the true relative MSE (solid) and the estimated one (dashed) of
every report against seconds, so estimators sit side by side; the table gives, at fixed budgets, the
relative MSE, the same less the reference's own share, the figure of merit 1/(relMSE T), and the
convergence slope of relMSE against time (about -1 for an unbiased estimator of finite variance).
Uses Debian's python3-matplotlib (run with /usr/bin/python3).
"""
import argparse
import json
import math
import sys

BUDGETS = [1, 3, 10, 30, 100, 300]


def load(spec):
    if "=" not in spec:
        sys.exit(f"error_plot: expected LABEL=REPORT.json, got {spec!r}")
    label, path = spec.split("=", 1)
    try:
        with open(path) as f:
            report = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"error_plot: {path}: {e}")
    cps = report.get("checkpoints")
    if not cps:
        sys.exit(f"error_plot: {path}: no checkpoints (was it written by shbake --report?)")
    return label, report, cps


def at_budget(cps, seconds):
    """The last checkpoint at or before `seconds` (what a bake of that budget gives), or None when
    the run stopped well short of it or had no checkpoint yet."""
    best = None
    for c in cps:
        if c["seconds"] <= seconds * 1.05:
            best = c
    if best is None or best["seconds"] < 0.7 * seconds:
        return None
    return best


def slope(cps, key, t_min, x="seconds"):
    """Least-squares slope of log(key) against log(x) over checkpoints from t_min seconds on."""
    pts = [(math.log(c[x]), math.log(c[key])) for c in cps if c["seconds"] >= t_min and c.get(key, 0) > 0]
    if len(pts) < 3:
        return float("nan")
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    sxy = sum((p[0] - mx) * (p[1] - my) for p in pts)
    return sxy / sxx


def rel_mse(c):
    return c.get("rel_mse", c["estimated_relative_error"] ** 2)


def table(runs):
    has_truth = all("rel_mse" in cps[-1] for _, _, cps in runs)
    lines = []
    head = "| run | budget (s) | paths | estimated rel. error | "
    head += "true rel. error | relMSE | relMSE less reference | figure of merit 1/(relMSE T) |" if has_truth else ""
    lines.append(head)
    lines.append("|" + "---|" * (head.count("|") - 1))
    for label, _, cps in runs:
        for b in BUDGETS:
            c = at_budget(cps, b)
            if c is None:
                continue
            row = f"| {label} | {c['seconds']:.1f} | {c['paths']} | {100 * c['estimated_relative_error']:.3f}% |"
            if has_truth:
                less = c["rel_mse"] - c["reference_rel_mse"]
                fom_less = f" ({1 / (less * c['seconds']):.3g})" if less > 0 else ""
                row += (f" {100 * c['true_relative_error']:.3f}% | {c['rel_mse']:.3g} | {less:.3g} |"
                        f" {c['figure_of_merit']:.3g}{fom_less} |")
            lines.append(row)
    lines.append("")
    lines.append("| run | slope of true relMSE vs time (from 3 s) | vs paths | slope of estimated relMSE vs time | vs paths |")
    lines.append("|---|---|---|---|---|")
    for label, _, cps in runs:
        for c in cps:
            c["estimated_rel_mse"] = c["estimated_relative_error"] ** 2
        s_true = slope(cps, "rel_mse", 3) if has_truth else float("nan")
        p_true = slope(cps, "rel_mse", 3, "paths") if has_truth else float("nan")
        lines.append(f"| {label} | {s_true:.2f} | {p_true:.2f} | {slope(cps, 'estimated_rel_mse', 3):.2f} | "
                     f"{slope(cps, 'estimated_rel_mse', 3, 'paths'):.2f} |")
    if has_truth and len(runs) >= 2:
        lines.append("")
        lines.append("Ratio of relative MSE at equal time (first run over each other run; above 1: the other run is better):")
        lines.append("")
        base_label, _, base = runs[0]
        for label, _, cps in runs[1:]:
            parts = []
            for b in BUDGETS:
                a, o = at_budget(base, b), at_budget(cps, b)
                if a and o:
                    parts.append(f"{b} s: {a['rel_mse'] / o['rel_mse']:.2f}")
            lines.append(f"- {base_label} / {label}: " + ", ".join(parts))
    return "\n".join(lines) + "\n"


def plot(runs, out, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.8), dpi=120)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for n, (label, _, cps) in enumerate(runs):
        col = colours[n % len(colours)]
        t = [c["seconds"] for c in cps]
        if "rel_mse" in cps[-1]:
            ax.loglog(t, [c["rel_mse"] for c in cps], "-o", ms=3, color=col, label=f"{label}: true")
        ax.loglog(t, [c["estimated_relative_error"] ** 2 for c in cps], "--", color=col, label=f"{label}: estimated")
    # A guide of slope -1: what an unbiased estimator of finite variance follows.
    t0, t1 = ax.get_xlim()
    y0 = min(rel_mse(runs[0][2][-1]), runs[0][2][-1]["estimated_relative_error"] ** 2)
    tl = runs[0][2][-1]["seconds"]
    ax.loglog([t0, t1], [y0 * tl / t0, y0 * tl / t1], ":", color="grey", label="slope -1")
    ax.set_xlabel("seconds")
    ax.set_ylabel("relative MSE")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="LABEL=REPORT.json")
    ap.add_argument("--out", help="PNG to write")
    ap.add_argument("--table", help="Markdown table to write ('-' for stdout)")
    ap.add_argument("--title", default="error against time")
    a = ap.parse_args()
    runs = [load(s) for s in a.runs]
    if a.out:
        plot(runs, a.out, a.title)
    if a.table:
        text = table(runs)
        if a.table == "-":
            sys.stdout.write(text)
        else:
            with open(a.table, "w") as f:
                f.write(text)


if __name__ == "__main__":
    main()
