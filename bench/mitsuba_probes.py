#!/usr/bin/env python3
"""Compares a baked probe volume with Mitsuba's probes of McGuire's Cornell box.

Usage: /usr/bin/python3 bench/mitsuba_probes.py VOLUME.vdb REFERENCE.json [VOXEL=0.1]
Prints, per reference probe, band 0's relative difference per channel, the relative L2
difference of bands 1 and 2 (over their coefficients and channels) and the probe's own estimated
relative error. Needs Debian's python3-openvdb (so /usr/bin/python3).
"""
import json
import math
import sys

import pyopenvdb as vdb


def main():
    path, ref_path = sys.argv[1], sys.argv[2]
    voxel = float(sys.argv[3]) if len(sys.argv) > 3 else 0.1
    ref = json.load(open(ref_path))
    order = int(ref["probes"]["order"])
    count = (order + 1) ** 2
    acc = [vdb.read(path, f"sh_{k}").getConstAccessor() for k in range(count)]
    err = vdb.read(path, "rel_error").getConstAccessor()
    print("| probe | band 0 (R, G, B) | band 1 | band 2 | estimated error |")
    print("|---|---|---|---|---|")
    for item in ref["probes"]["items"]:
        c = tuple(int(round(x / voxel)) for x in item["position"])
        sh = [acc[k].getValue(c) for k in range(count)]
        want = item["sh_rgb"]
        b0 = ", ".join(f"{sh[0][ch] / want[0][ch] - 1:+.2%}" for ch in range(3))
        bands = []
        for band in (1, 2):
            d2 = r2 = 0.0
            for k in range(band * band, (band + 1) ** 2):
                for ch in range(3):
                    d2 += (sh[k][ch] - want[k][ch]) ** 2
                    r2 += want[k][ch] ** 2
            bands.append(f"{math.sqrt(d2 / r2):.2%}")
        print(f"| {item['position']} | {b0} | {bands[0]} | {bands[1]} | {err.getValue(c):.2%} |")


if __name__ == "__main__":
    main()
