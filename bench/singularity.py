#!/usr/bin/python3
"""Crease vertices of a baked Cornell box against a reference bake of the same vertices.

    /usr/bin/python3 bench/singularity.py REFERENCE.ply LABEL=BAKE.ply:REPORT.json ...

Crease vertices: within RADIUS (default 30 scene units) of a vertex whose normal differs by more than
60 degrees (the box's edges and corners, the blocks' edges, the floor at the blocks' feet). For each
bake: the mean relative difference of their band-0 luminance from the reference (the bias, with its
standard error; relative to max(reference, 1% of the median vertex), as in docs/ERROR.md), the RMS relative standard error the bake itself estimates, the relative MSE against
the reference less the reference's own share, and the figure of merit 1/(relMSE T).
"""
import json
import math
import sys

sys.path.insert(0, __file__.rsplit("/", 2)[0] + "/scripts")
from shply import read_sh_ply  # noqa: E402

RADIUS = 30.0


def lum(v):
    return sum(v["sh"][0])


def crease_indices(verts, count):
    out = []
    for i in range(count):
        a = verts[i]
        for j in range(count):
            b = verts[j]
            d2 = (a["x"] - b["x"]) ** 2 + (a["y"] - b["y"]) ** 2 + (a["z"] - b["z"]) ** 2
            if d2 < RADIUS * RADIUS and a["nx"] * b["nx"] + a["ny"] * b["ny"] + a["nz"] * b["nz"] < 0.5:
                out.append(i)
                break
    return out


def main():
    ref = read_sh_ply(sys.argv[1])["vertices"]
    print("| bake | paths | seconds | crease vertices | mean relative difference (bias) | RMS estimated rel. error | "
          "relMSE less reference | figure of merit | compensation share |")
    print("|---|---|---|---|---|---|---|---|---|")
    crease = None
    for spec in sys.argv[2:]:
        label, files = spec.split("=", 1)
        ply, report = files.split(":")
        bake = read_sh_ply(ply)["vertices"]
        with open(report) as f:
            rep = json.load(f)
        n = rep["sample_vertices"]
        if crease is None:
            crease = crease_indices(ref, n)
            # As in docs/ERROR.md: a vertex darker than 1% of the median is judged against that 1%
            # (the floor under the blocks is dark; a leak of 1e-5 there is no 100% error).
            lums = sorted(lum(ref[i]) for i in range(n))
            floor = 0.01 * lums[len(lums) // 2]
        diffs, rel2, mse = [], [], []
        for i in crease:
            r, x = lum(ref[i]), lum(bake[i])
            scale = math.sqrt(r * r + floor * floor)
            diffs.append((x - r) / scale)
            rel2.append(bake[i]["rel_error"] ** 2)
            mse.append(((x - r) / scale) ** 2 - (ref[i]["rel_error"] * r / scale) ** 2)
        k = len(diffs)
        mean = sum(diffs) / k
        sd = math.sqrt(sum((d - mean) ** 2 for d in diffs) / (k - 1) / k)
        rel_mse = sum(mse) / k
        fom = 1 / (rel_mse * rep["seconds"]) if rel_mse > 0 else float("inf")
        print(f"| {label} | {rep['paths']} | {rep['seconds']:.1f} | {k} | {100 * mean:+.2f}% +- {100 * sd:.2f}% | "
              f"{100 * math.sqrt(sum(rel2) / k):.2f}% | {rel_mse:.3g} | {fom:.3g} | {100 * rep.get('compensation_share', 0):.1f}% |")


if __name__ == "__main__":
    main()
