#!/usr/bin/python3
"""The bake's ray rate against Embree's bare rate, and the cost of a light path against the scene's size.

    /usr/bin/python3 scripts/efficiency_rays.py rays SCENE:BARE1.json:BARE2.json:LOCAL.json:FORWARD.json ...
    /usr/bin/python3 scripts/efficiency_rays.py scaling LABEL:REPORT.json:MAXRSS_KB ...

rays: BARE*.json are two runs of bench/shbake_ray_rate on the scene, one before and one after the
bakes (their mean is used; both are shown); LOCAL and FORWARD are --report files of bakes on one
thread. For each bake, the rays it traced (its pilots' included) are priced at the bare loop's rate
for their kind: a local bake's connections at the bare rate of fans of 512 rays by rtcOccluded1M,
its gathers (and the paths they trace on) at the rate of bounded closest hits, its light paths at
the rate of unbounded ones; a forward bake's emitter samples at the rate of single rtcOccluded1
calls, its paths at the unbounded rate. "Embree-bare seconds" is that sum: the time Embree alone
would take for the same rays. The share is Embree-bare seconds over the bake's seconds, the issue's
"ray rate against a bare Embree loop": 100% would mean the bake did nothing but trace.

scaling: per bake, seconds per light path (the bake's seconds, pilots included, over all its paths,
pilots' too), shadow and gather rays per path, and the peak resident memory (/usr/bin/time's %M).
"""
import json
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"efficiency_rays: {path}: {e}")


def kinds(r):
    """Shadow, gather and path rays of a report, its pilots' included."""
    p = r.get("pilot", {})
    return (r["shadow_rays"] + p.get("shadow_rays", 0), r["gather_rays"] + p.get("gather_rays", 0),
            r["path_rays"] + p.get("path_rays", 0))


def mega(x):
    return f"{x / 1e6:.2f}"


def rays(specs):
    print("| scene | triangles | Embree bare, M rays/s: fans / pairs / single / gathers / paths | estimator | rays | seconds | M rays/s | Embree-bare seconds | share of the bare rate |")
    print("|---|---|---|---|---|---|---|---|---|")
    for spec in specs:
        name, b1, b2, lp, fp = spec.split(":")
        bare = [load(b1), load(b2)]
        rate = {k: sum(b[k] for b in bare) / 2 for k in
                ("bare_occluded_fan", "bare_occluded_pairs", "bare_occluded_single", "bare_intersect_gather", "bare_intersect_path")}
        spread = lambda k: "-".join(mega(b[k]) for b in bare)
        bare_text = " / ".join(spread(k) for k in
                               ("bare_occluded_fan", "bare_occluded_pairs", "bare_occluded_single", "bare_intersect_gather", "bare_intersect_path"))
        for path in (lp, fp):
            r = load(path)
            s, g, p = kinds(r)
            if r["estimator"] == "local":
                bare_s = s / rate["bare_occluded_fan"] + g / rate["bare_intersect_gather"] + p / rate["bare_intersect_path"]
            else:
                bare_s = s / rate["bare_occluded_single"] + (g + p) / rate["bare_intersect_path"]
            total = s + g + p
            print(f"| {name} | {bare[0]['triangles']:,} | {bare_text} | {r['estimator']} | {total:.3g} | {r['seconds']:.1f} | "
                  f"{mega(total / r['seconds'])} | {bare_s:.1f} | **{100 * bare_s / r['seconds']:.0f}%** |")


def scaling(specs):
    print("| bake | triangles | vertices | probes | light paths | seconds per path | shadow rays per path | gather rays per path | peak memory (MB) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for spec in specs:
        label, path, rss = spec.rsplit(":", 2)
        r = load(path)
        s, g, p = kinds(r)
        paths = r["paths"] + r.get("pilot", {}).get("paths", 0)
        probes = r.get("probes", {}).get("valid", 0)
        vertices = r.get("sample_vertices", 0)
        print(f"| {label} | {r['triangles']:,} | {vertices:,} | {probes:,} | {paths:,} | {r['seconds'] / paths:.3g} | "
              f"{s / paths:.3g} | {g / paths:.3g} | {int(rss) / 1024:.0f} |")


if __name__ == "__main__":
    if len(sys.argv) < 3 or sys.argv[1] not in ("rays", "scaling"):
        sys.exit(__doc__)
    (rays if sys.argv[1] == "rays" else scaling)(sys.argv[2:])
