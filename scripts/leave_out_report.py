#!/usr/bin/env python3
"""The tables of docs/bench-leave-out.md (and bench-leave-out-fine.md) from the files that bench/leave_out.sh
and bench/leave_out_fine.sh leave in their OUTDIR: cases.txt, every.txt, stops.txt and the bakes' reports and
error files. Usage: leave_out_report.py OUTDIR [TITLE] > PAGE.md"""
import json, os, platform, subprocess, sys
out = sys.argv[1]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
load = lambda p: json.load(open(os.path.join(out, p)))
day = subprocess.run(["date", "-u", "+%Y-%m-%d"], capture_output=True, text=True).stdout.strip()
title = sys.argv[2] if len(sys.argv) > 2 else "Leaving out bands: bytes and error (bench/leave_out.sh)"
print(f"# {title}\n")
cases_file = os.path.join(out, "cases.txt")
cases = [l.split() for l in open(cases_file) if l.strip()] if os.path.exists(cases_file) else []
if not cases:
    print(f"On {os.cpu_count()} cores of {cpu}, {day}.")
if cases:
    print(f"`bash bench/leave_out.sh` on {os.cpu_count()} cores of {cpu}, {day}. Each case is baked twice from the same seed and "
          "light paths: *uniform* is `--bands all --ply-layout dense` (the files of before), *leave-out* the defaults "
          "(`--bands significant`, sparse PLY), so that they differ by the rule alone; both against one long reference "
          "(`--bands all`, another seed). Errors are per point, relative L2 over directions, from the files "
          "(scripts/point_errors.py, scripts/probe_errors.py), not less the reference's own noise (the same for both; its "
          "estimated error is in the last column). Bake seconds are the leave-out bake's against the uniform one's.\n")
    print("| case | file | uniform bytes | leave-out bytes | smaller by | coefficients stored | uniform median / p95 error | leave-out median / p95 error | bake s (uniform, leave-out) | reference's estimated error |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for c in cases:
        name, paths, ref_paths, args = c[0], c[1], c[2], " ".join(c[3:])
        ref, uni, lo = load(f"{name}-ref.json"), load(f"{name}-uniform.json"), load(f"{name}-leave-out.json")
        for what, ext, key in (("vertices", "ply", "vertex"), ("probes", "vdb", "probe")):
            u = os.path.getsize(os.path.join(out, f"{name}-uniform.{ext}"))
            o = os.path.getsize(os.path.join(out, f"{name}-leave-out.{ext}"))
            share = lo["bands"][what]["stored_share"]
            eu, eo = load(f"{name}-uniform.{key}-error.json"), load(f"{name}-leave-out.{key}-error.json")
            own = ref["vertex_estimated_relative_error"] if what == "vertices" else ref["probes"]["estimated_relative_error"]
            print(f"| {name} | {what} (.{ext}) | {u:,} | {o:,} | {u / o:.2f}x | {100 * share:.1f}% "
                  f"| {100 * eu['median']:.2f}% / {100 * eu['p95']:.2f}% | {100 * eo['median']:.2f}% / {100 * eo['p95']:.2f}% "
                  f"| {uni['seconds']:.1f}, {lo['seconds']:.1f} | {100 * own:.2f}% |")
    print()
    for c in cases:
        name, paths, ref_paths, args = c[0], c[1], c[2], " ".join(c[3:])
        b = load(f"{name}-leave-out.json")["bands"]
        print(f"- {name}: `{args}`, {paths} paths ({ref_paths} for the reference); points by the highest band stored: "
              f"vertices {b['vertices']['points_by_max_band']}, probes {b['probes']['points_by_max_band']}.")
every = [l.split(None, 3) for l in open(os.path.join(out, "every.txt"))] if os.path.exists(os.path.join(out, "every.txt")) else []
if every:
    print("\n## Every part at once, at the same 95th-percentile error\n")
    print("*uniform* is the case's uniform bake again (`--bands all --ply-layout dense`, every probe baked, the case's "
          "`--max-edge`); *every part* is the defaults with `--probe-levels 2` and the refinement shown, first at the same "
          "paths, then at the paths that the 1 / sqrt(paths) fall of the error says reach the uniform bake's p95 on both "
          "vertices and probes, and again while either is still above it. Every bake, the uniform one included, is judged "
          "at the case's reference's points: its vertices' radiance as the viewer shows it, interpolated over its own "
          "triangles at each vertex of the reference (`scripts/point_errors.py --interpolate`; every vertex of the "
          "reference, its back copies included), its probes on every voxel of the reference's grid (interpolated voxels "
          "included). Seconds are wall time, loading and refining included, each bake alone, the faster of two runs; *less "
          "time* is the uniform bake's over this one's.\n")
    print("| case | bake | paths | vertices | .ply bytes | .vdb bytes | both files smaller by | vertices median / p95 | probes median / p95 | wall s | less time |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for case in dict.fromkeys(e[0] for e in every):
        uni = f"{case}-uniform-again"
        uw = float(open(os.path.join(out, f"{uni}.wall")).read())
        ub = sum(os.path.getsize(os.path.join(out, f"{uni}.{e}")) for e in ("ply", "vdb"))
        ev, ep = load(f"{uni}.vertex-error.json"), load(f"{uni}.probe-error.json")
        rows = [("uniform", uni)] + [(f"every part, `{me.strip()}`", n) for c, n, _, me in every if c == case]
        for label, bake in rows:
            r = load(f"{bake}.json")
            v, p = load(f"{bake}.vertex-error.json"), load(f"{bake}.probe-error.json")
            ply, vdb = (os.path.getsize(os.path.join(out, f"{bake}.{e}")) for e in ("ply", "vdb"))
            wall = float(open(os.path.join(out, f"{bake}.wall")).read())
            reached = " (reached)" if bake != uni and v["p95"] <= ev["p95"] and p["p95"] <= ep["p95"] else ""
            print(f"| {case} | {label} | {r['paths']:,} | {r['output_vertices']:,} | {ply:,} | {vdb:,} | {ub / (ply + vdb):.2f}x "
                  f"| {100 * v['median']:.2f}% / {100 * v['p95']:.2f}%{reached} | {100 * p['median']:.2f}% / {100 * p['p95']:.2f}% "
                  f"| {wall:.1f} | {uw / wall:.2f}x |")
targets = [l.strip() for l in open(os.path.join(out, "stops.txt")) if l.strip()] if os.path.exists(os.path.join(out, "stops.txt")) else []
if targets:
    print("\n## Converged points stop (`--point-target-error`)\n")
    print(f"box-order-2 again, the same seed and paths, one bake per target one after another (target 0: no stops, the "
          "defaults): each point takes part in the batches its pilot says it needs (times the safety factor 2, at least 16 "
          "of the plan's); *share* is the share of points x batches that ran. Errors against box-order-2's reference, "
          "as above.\n")
    print("| target | share run | bake s | points stopping | vertices median / p95 | vertices relMSE | probes median / p95 | probes relMSE |")
    print("|---|---|---|---|---|---|---|---|")
    for t in targets:
        r, v, p = load(f"stops-{t}.json"), load(f"stops-{t}.vertex-error.json"), load(f"stops-{t}.probe-error.json")
        ps = r.get("point_stops", {})
        print(f"| {t} | {ps.get('share', 1.0):.3f} | {r['seconds']:.1f} | {ps.get('points', 0):,} "
              f"| {100 * v['median']:.2f}% / {100 * v['p95']:.2f}% | {v['rel_mse']:.3g} "
              f"| {100 * p['median']:.2f}% / {100 * p['p95']:.2f}% | {p['rel_mse']:.3g} |")
