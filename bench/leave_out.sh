#!/usr/bin/env bash
# What leaving out bands saves and costs (docs/LEAVE-OUT.md, issue 18 item 1). Each case is baked
# twice from the same seed and paths: the uniform files of before (--bands all --ply-layout dense)
# and the defaults (--bands significant, sparse PLY). Since the light paths are the same, the two
# differ only by the rule, and the error each has is measured against one long reference bake
# (--bands all, another seed) from the files. Cases: the built-in Cornell box with its back wall
# made Phong (Kd 0.35, Ks 0.35, Ns 50) at orders 2 and 4, --max-edge 20 --voxel 50 (the efficiency
# issue's settings); Dabrovic Sponza from ../shared under sun and sky (scripts/bake-sponza.sh's
# lights), order 2, --max-edge 1 --voxel 1, where ../shared is present. Then, for the box at order
# 2 and for Sponza, every part at once (refinement, probe levels, bands) at the uniform bake's
# 95th-percentile error, and the box with converged points stopping. Writes
# docs/bench-leave-out.md. Uses build/.
# Usage: bash bench/leave_out.sh [OUTDIR]   (default /tmp/shbake-leave-out)
#   environment: BOX_PATHS (1500), BOX_REF_PATHS (12000), SPONZA_PATHS (600), SPONZA_REF_PATHS (4800),
#   EVERY_REFINE and SPONZA_EVERY_REFINE (the refinements tried, comma-separated), STOP_TARGETS
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/shbake-leave-out}
mkdir -p "$out"
bake=build/baker/shbake
shared=${SHBAKE_SHARED:-../shared}
sed '/^g back_wall$/i usemtl glossy' scenes/cornell-box/cornell-box.obj | sed 's/mtllib cornell-box.mtl/mtllib phong-wall.mtl/' > "$out/phong-wall.obj"
{ cat scenes/cornell-box/cornell-box.mtl; printf '\nnewmtl glossy\nKd 0.35 0.35 0.35\nKs 0.35 0.35 0.35\nNs 50\n'; } > "$out/phong-wall.mtl"
: > "$out/cases.txt"

# run_case NAME SCENE PATHS REF_PATHS ARGS...: the reference (kept between runs), the uniform and
# the leave-out bakes, and each one's per-point errors against the reference.
run_case() {
  local name=$1 scene=$2 paths=$3 ref_paths=$4
  shift 4
  echo "== $name: reference ($ref_paths paths), uniform and leave-out ($paths paths each)"
  [ -f "$out/$name-ref.vdb" ] || $bake "$scene" --out "$out/$name-ref.ply" --out "$out/$name-ref.vdb" --paths "$ref_paths" --seed 1001 \
    --bands all --quiet --report "$out/$name-ref.json" "$@"
  $bake "$scene" --out "$out/$name-uniform.ply" --out "$out/$name-uniform.vdb" --paths "$paths" --seed 7 \
    --bands all --ply-layout dense --quiet --report "$out/$name-uniform.json" "$@"
  $bake "$scene" --out "$out/$name-leave-out.ply" --out "$out/$name-leave-out.vdb" --paths "$paths" --seed 7 \
    --quiet --report "$out/$name-leave-out.json" "$@"
  for run in uniform leave-out; do
    /usr/bin/python3 scripts/point_errors.py "$out/$name-ref.ply" "$out/$name-$run.ply" --json > "$out/$name-$run.vertex-error.json"
    /usr/bin/python3 scripts/probe_errors.py "$out/$name-ref.vdb" "$out/$name-$run.vdb" --json > "$out/$name-$run.probe-error.json"
  done
  echo "$name $paths $ref_paths $*" >> "$out/cases.txt"
}

for L in 2 4; do
  run_case "box-order-$L" "$out/phong-wall.obj" "${BOX_PATHS:-1500}" "${BOX_REF_PATHS:-12000}" --order "$L" --max-edge 20 --voxel 50
done

# Every part at once: bands, the sparse PLY, --max-edge auto[:COARSE[:FINE]] and --probe-levels 2,
# against the uniform files of before (a case's uniform bake, above) at the same 95th-percentile
# point error: first at the same paths, then at the paths that the 1 / sqrt(paths) fall of the
# error says reach the uniform bake's p95 on both the vertices and the probes, and again (up to
# three tries) while either p95 is still above the uniform one's: a coarse mesh's interpolation
# error does not fall with the paths. Every bake, the uniform one included, is judged at the same
# points, against the case's reference: the vertices' radiance as the viewer shows it, interpolated
# over the bake's own triangles at each of the reference's vertices (point_errors.py --interpolate),
# the probes on every voxel of the reference's grid (the interpolated ones included). Seconds are
# wall time, loading and refining included, each bake alone, the faster of two runs (this
# machine's speed drifts by up to 1.5x within minutes).
timed() {  # timed NAME ARGS...: runs shbake ARGS twice (the same seed: the same files), writes the faster's wall seconds to $out/NAME.wall
  local name=$1 t0 t1 t2
  shift
  t0=$(date +%s.%N)
  $bake "$@"
  t1=$(date +%s.%N)
  $bake "$@"
  t2=$(date +%s.%N)
  /usr/bin/python3 -c "import sys; a, b, c = map(float, sys.argv[1:]); print(min(b - a, c - b))" "$t0" "$t1" "$t2" > "$out/$name.wall"
}
judge() {  # judge CASE NAME: NAME's errors against CASE's reference, at the reference's points
  /usr/bin/python3 scripts/point_errors.py "$out/$1-ref.ply" "$out/$2.ply" --json --interpolate > "$out/$2.vertex-error.json"
  /usr/bin/python3 scripts/probe_errors.py "$out/$1-ref.vdb" "$out/$2.vdb" --json > "$out/$2.probe-error.json"
}
next_paths() {  # next_paths CASE NAME PATHS: the paths that the 1 / sqrt(paths) fall says reach CASE's uniform p95 (0: reached)
  /usr/bin/python3 - "$out" "$1" "$2" "$3" <<'PY'
import json, math, os, sys
out, case, name, paths = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
j = lambda n: json.load(open(os.path.join(out, n)))
r = max(j(f"{name}.vertex-error.json")["p95"] / j(f"{case}-uniform-again.vertex-error.json")["p95"],
        j(f"{name}.probe-error.json")["p95"] / j(f"{case}-uniform-again.probe-error.json")["p95"])
print(0 if r <= 1 else math.ceil(paths * r * r * 1.05 / 100) * 100)
PY
}
# every_part CASE SCENE PATHS UNIFORM_MAX_EDGE REFINEMENTS ARGS...: REFINEMENTS separated by commas,
# each the --max-edge value and any --refine-* options; ARGS common to every bake.
every_part() {
  local case=$1 scene=$2 paths=$3 uniform_edge=$4 refinements me n=0 p try
  IFS=, read -r -a refinements <<< "$5"
  shift 5
  echo "== $case, every part: the uniform bake again, timed"
  timed "$case-uniform-again" "$scene" --out "$out/$case-uniform-again.ply" --out "$out/$case-uniform-again.vdb" --paths "$paths" --seed 7 \
    --bands all --ply-layout dense --quiet --report "$out/$case-uniform-again.json" --max-edge "$uniform_edge" "$@"
  judge "$case" "$case-uniform-again"
  for me in "${refinements[@]}"; do
    n=$((n + 1))
    p=$paths
    for try in 0 1 2 3; do
      if [ "$try" -gt 0 ]; then
        p=$(next_paths "$case" "$case-every-$n-$((try - 1))" "$p")
        [ "$p" = 0 ] && break
      fi
      echo "== $case, every part at --max-edge $me: $p paths"
      # shellcheck disable=SC2086  # $me is the --max-edge value and its --refine-* options
      timed "$case-every-$n-$try" "$scene" --out "$out/$case-every-$n-$try.ply" --out "$out/$case-every-$n-$try.vdb" --paths "$p" --seed 7 \
        --quiet --report "$out/$case-every-$n-$try.json" --probe-levels 2 "$@" --max-edge $me
      judge "$case" "$case-every-$n-$try"
      echo "$case $case-every-$n-$try $p --max-edge $me" >> "$out/every.txt"
    done
  done
}
: > "$out/every.txt"
every_part box-order-2 "$out/phong-wall.obj" "${BOX_PATHS:-1500}" 20 \
  "${EVERY_REFINE:-auto,auto:70,auto:70 --refine-samples 128 --refine-gathers 64}" --order 2 --voxel 50

# Converged points stop (--point-target-error, issue 18 item 2): the box at order 2, from the same
# seed and paths as above, without stops (target 0) and at each target, one after another so that
# their seconds compare; errors against box-order-2's reference.
: > "$out/stops.txt"
for T in ${STOP_TARGETS:-0 0.04 0.06 0.1}; do
  echo "== box-order-2, --point-target-error $T"
  stop_args=()
  [ "$T" = 0 ] || stop_args=(--point-target-error "$T")
  $bake "$out/phong-wall.obj" --out "$out/stops-$T.ply" --out "$out/stops-$T.vdb" --paths "${BOX_PATHS:-1500}" --seed 7 --quiet \
    --report "$out/stops-$T.json" --order 2 --max-edge 20 --voxel 50 "${stop_args[@]}"
  /usr/bin/python3 scripts/point_errors.py "$out/box-order-2-ref.ply" "$out/stops-$T.ply" --json > "$out/stops-$T.vertex-error.json"
  /usr/bin/python3 scripts/probe_errors.py "$out/box-order-2-ref.vdb" "$out/stops-$T.vdb" --json > "$out/stops-$T.probe-error.json"
  echo "$T" >> "$out/stops.txt"
done
sponza=$shared/scenes/dabrovic-sponza/sponza.obj
if [ -f "$sponza" ]; then
  run_case sponza "$sponza" "${SPONZA_PATHS:-600}" "${SPONZA_REF_PATHS:-4800}" --order 2 --max-edge 1 --voxel 1 \
    --sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55
  every_part sponza "$sponza" "${SPONZA_PATHS:-600}" 1 "${SPONZA_EVERY_REFINE:-auto,auto:2.2:0.55}" --order 2 --voxel 1 \
    --sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55
else
  echo "leave_out.sh: $sponza not found: Sponza left out"
fi

/usr/bin/python3 - "$out" <<'PY' > docs/bench-leave-out.md
import json, os, platform, subprocess, sys
out = sys.argv[1]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
load = lambda p: json.load(open(os.path.join(out, p)))
day = subprocess.run(["date", "-u", "+%Y-%m-%d"], capture_output=True, text=True).stdout.strip()
print("# Leaving out bands: bytes and error (bench/leave_out.sh)\n")
print(f"`bash bench/leave_out.sh` on {os.cpu_count()} cores of {cpu}, {day}. Each case is baked twice from the same seed and "
      "light paths: *uniform* is `--bands all --ply-layout dense` (the files of before), *leave-out* the defaults "
      "(`--bands significant`, sparse PLY), so that they differ by the rule alone; both against one long reference "
      "(`--bands all`, another seed). Errors are per point, relative L2 over directions, from the files "
      "(scripts/point_errors.py, scripts/probe_errors.py), not less the reference's own noise (the same for both; its "
      "estimated error is in the last column). Bake seconds are the leave-out bake's against the uniform one's.\n")
print("| case | file | uniform bytes | leave-out bytes | smaller by | coefficients stored | uniform median / p95 error | leave-out median / p95 error | bake s (uniform, leave-out) | reference's estimated error |")
print("|---|---|---|---|---|---|---|---|---|---|")
cases = [l.split() for l in open(os.path.join(out, "cases.txt"))]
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
PY
echo "wrote docs/bench-leave-out.md"
