#!/usr/bin/env bash
# What --probe-levels saves (docs/LEAVE-OUT.md, issue 18 item 3): the probes of the built-in Cornell
# box at --voxel 25, order 2, baked uniformly and with 2 levels at equal time, against a long
# uniform reference (another seed). The errors are split by the voxels the 2-level bake baked
# (near the surfaces, or where the direct light varies: what the viewer's shaded surfaces read) and
# those it interpolated (scripts/probe_errors.py --split-by), for every bake on the same voxels.
# The bakes run in pairs side by side, one thread each: (uniform T, 2 levels T), then (2 levels
# by distance alone, --probe-level-tolerance 0, T; uniform 2T). Where ../shared is present,
# Sponza under sun and sky at --voxel 0.5 as well, uniform against 2 levels at equal time, by the
# bakes' own estimated errors (a reference of its 52,606 probes would take hours).
# Writes docs/bench-probe-levels.md. Uses build/.
# Usage: bash bench/probe_levels.sh [OUTDIR] [SECONDS...]   (default /tmp/shbake-probe-levels, 15 60)
#   environment: REF_SECONDS (600, on 2 threads; the reference is kept between runs), SPONZA_SECONDS (60),
#   REUSE=1 (bake nothing: rewrite the page from the bakes and error files in OUTDIR)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/shbake-probe-levels}
shift || true
budgets=("$@")
[ ${#budgets[@]} -gt 0 ] || budgets=(15 60)
for t in "${budgets[@]}"; do [[ $t =~ ^[0-9]+$ && $t -gt 0 ]] || { echo "probe_levels.sh: budget '$t' is not a whole number of seconds" >&2; exit 2; }; done
mkdir -p "$out"
bake=build/baker/shbake
shared=${SHBAKE_SHARED:-../shared}
box=scenes/cornell-box/cornell-box.obj
common=(--voxel 25 --order 2 --threads 1 --quiet)
if [ "${REUSE:-0}" = 1 ]; then
  [ -f "$out/runs.txt" ] || { echo "probe_levels.sh: REUSE=1 but $out/runs.txt is missing" >&2; exit 1; }
else
if [ ! -f "$out/box-ref.vdb" ]; then
  echo "== reference: ${REF_SECONDS:-600} s on 2 threads"
  $bake bake "$box" --out "$out/box-ref.vdb" --voxel 25 --order 2 --threads 2 --time "${REF_SECONDS:-600}" --seed 1001 --quiet \
    --report "$out/box-ref.json"
fi
# run NAME SECONDS LEVELS [ARGS...]
run() {
  local name=$1 secs=$2 levels=$3
  shift 3
  $bake bake "$box" --out "$out/$name.vdb" "${common[@]}" --time "$secs" --probe-levels "$levels" --seed 7 --report "$out/$name.json" "$@"
}
: > "$out/runs.txt"
for t in "${budgets[@]}"; do
  echo "== box, $t s: uniform and 2 levels side by side, then 2 levels by distance alone and uniform at $((2 * t)) s"
  run "box-$t-l1" "$t" 1 & run "box-$t-l2" "$t" 2 & wait
  run "box-$t-l2d" "$t" 2 --probe-level-tolerance 0 & run "box-$((2 * t))x-l1" "$((2 * t))" 1 & wait
  for r in "box-$t-l1" "box-$t-l2" "box-$t-l2d" "box-$((2 * t))x-l1"; do
    /usr/bin/python3 scripts/probe_errors.py "$out/box-ref.vdb" "$out/$r.vdb" --split-by "$out/box-$t-l2.vdb" --json > "$out/$r.error.json"
  done
  echo "$t" >> "$out/runs.txt"
done
sponza=$shared/scenes/dabrovic-sponza/sponza.obj
if [ -f "$sponza" ]; then
  st=${SPONZA_SECONDS:-60}
  echo "== Sponza, $st s: uniform and 2 levels side by side"
  for L in 1 2; do
    $bake bake "$sponza" --out "$out/sponza-l$L.vdb" --voxel 0.5 --order 2 --threads 1 --time "$st" --probe-levels $L --seed 7 --quiet \
      --sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55 --report "$out/sponza-l$L.json" &
  done
  wait
else
  echo "probe_levels.sh: $sponza not found: Sponza left out"
fi
fi  # REUSE

tmp=$(mktemp docs/.bench-probe-levels.XXXXXX)
trap 'rm -f "$tmp"' EXIT
/usr/bin/python3 - "$out" <<'PY' > "$tmp"
import json, os, platform, subprocess, sys
out = sys.argv[1]
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.machine())
load = lambda p: json.load(open(os.path.join(out, p)))
day = subprocess.run(["date", "-u", "+%Y-%m-%d"], capture_output=True, text=True).stdout.strip()
commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
ref = load("box-ref.json")
print("# Probe levels: time and error (bench/probe_levels.sh)\n")
print(f"`bash bench/probe_levels.sh` on {os.cpu_count()} cores of {cpu}, {day}, at {commit}. The built-in Cornell box's probes at "
      "`--voxel 25 --order 2`, one thread per bake, two bakes side by side. *uniform* bakes every voxel; *2 levels* "
      "(`--probe-levels 2`) interpolates from every 2nd voxel's probe the voxels at least 1.98 voxels from every surface "
      "where the direct light's field departs from that blend by at most 2% (`--probe-level-tolerance`, default); "
      "*2 levels, distance alone* skips the light test (tolerance 0). Errors are per voxel, relative L2 over directions, "
      "against a uniform reference of "
      f"{ref['paths']:,} paths on 2 threads (its own estimated error {100 * ref['probes']['estimated_relative_error']:.2f}%, "
      "not subtracted): over the whole grid, then over the voxels that the 2-level bake of the same budget baked "
      "(*near*: near the surfaces or where the light varies; what the viewer's shaded surfaces read) and those it "
      "interpolated (*far*), every bake on the same voxels (scripts/probe_errors.py --split-by).\n")
print("| budget | bake | paths | voxels baked | interpolated | relMSE, all | p95, all | relMSE near | p95 near | relMSE far | p95 far |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
summary = []
for t in [int(x) for x in open(os.path.join(out, "runs.txt")).read().split()]:
    rows = {}
    for name, label, budget in ((f"box-{t}-l1", "uniform", t), (f"box-{t}-l2", "2 levels", t),
                                (f"box-{t}-l2d", "2 levels, distance alone", t), (f"box-{2 * t}x-l1", "uniform", 2 * t)):
        r, e = load(f"{name}.json"), load(f"{name}.error.json")
        p = r["probes"]
        rows[name] = e
        n, f = e["baked"], e["interpolated"]
        print(f"| {budget} s | {label} | {r['paths']:,} | {p['valid']:,} | {p['interpolated']:,} | {e['rel_mse']:.3g} | {100 * e['p95']:.2f}% "
              f"| {n['rel_mse']:.3g} | {100 * n['p95']:.2f}% | {f['rel_mse']:.3g} | {100 * f['p95']:.2f}% |")
    u, l2, u2 = rows[f"box-{t}-l1"], rows[f"box-{t}-l2"], rows[f"box-{2 * t}x-l1"]
    summary.append(f"- {t} s: on the near voxels, relMSE {u['baked']['rel_mse'] / l2['baked']['rel_mse']:.2f}x lower with 2 levels than "
                   f"uniform, p95 {100 * l2['baked']['p95']:.2f}% against {100 * u['baked']['p95']:.2f}% (uniform at {2 * t} s: "
                   f"{100 * u2['baked']['p95']:.2f}%); on the far voxels {u['interpolated']['rel_mse'] / l2['interpolated']['rel_mse']:.2f}x; "
                   f"over the whole grid {u['rel_mse'] / l2['rel_mse']:.2f}x.")
print("\nRatios at equal time, uniform over 2 levels (above 1: 2 levels better), from the same run:\n")
print("\n".join(summary))
if os.path.exists(os.path.join(out, "sponza-l2.json")):
    print("\n## Sponza under sun and sky, `--voxel 0.5`, order 2\n")
    print("Each bake's own estimated errors over its baked probes (the interpolated voxels' error is not estimated apart; a "
          "reference of this grid would take hours).\n")
    print("| levels | seconds | paths | probes baked | interpolated | estimated error (probes) | .vdb bytes |")
    print("|---|---|---|---|---|---|---|")
    for L in (1, 2):
        r = load(f"sponza-l{L}.json")
        p = r["probes"]
        print(f"| {L} | {r['seconds']:.0f} | {r['paths']:,} | {p['valid']:,} | {p['interpolated']:,} | {100 * p['estimated_relative_error']:.2f}% "
              f"| {os.path.getsize(os.path.join(out, f'sponza-l{L}.vdb')):,} |")
notes = "docs/bench-probe-levels-notes.md"
if os.path.exists(notes):
    print("\n" + open(notes).read().strip())
PY
mv "$tmp" docs/bench-probe-levels.md
trap - EXIT
echo "probe_levels.sh: wrote docs/bench-probe-levels.md"
