#!/usr/bin/env bash
# The gathers' rate per scene (--gathers auto, the default) against the fixed base 0.25, at equal
# time, the two bakes of each seed in turn (these machines drift by 1.3-1.5x within minutes):
#   sunsky  Dabrovic Sponza under sun and sky (bench/leave_out.sh's case: --order 2 --max-edge 1
#           --voxel 1), seeds 7 and 8, the true error against that case's reference (kept in
#           REF_DIR, default /tmp/shbake-leave-out, made here if absent: 4,800 paths, 550 s on both cores for the one kept since 2026-12-24);
#   roof    Sponza lit through its roof (bench/lit_scenes.sh) as loaded, --voxel 2, two pairs of
#           seeds each, the error between a pair's bakes (no reference needed: the relative MSE of
#           their difference, twice a bake's own);
#   box     the built-in box at --max-edge 20 --voxel 50, three pairs of seeds each, as roof.
# Usage: bash bench/gather_rate.sh [SECONDS]   (default 60; CASES="sunsky roof" by default, "box" too on request; needs
# ../shared/scenes for the first two) -> docs/bench-gather-rate.md
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
cases=${CASES:-sunsky roof}
shared=${SHBAKE_SHARED:-../shared}
work=${WORK:-/tmp/shbake-gather-rate}
bake=build/baker/shbake
PY=/usr/bin/python3
mkdir -p "$work"
[ -x "$bake" ] || bash scripts/build.sh
source bench/leave_out_lib.sh  # reference (reads $out and $bake)
sun=(--sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55)

# run CASE SEED MODE SCENE ARGS...: one bake of CASE at --gathers MODE into $work/CASE-MODE-SEED.*
run() {
  local c=$1 s=$2 m=$3 scene=$4
  shift 4
  echo "== $c, --gathers $m, seed $s, $secs s"
  $bake "$scene" --out "$work/$c-$m-$s.ply" --out "$work/$c-$m-$s.vdb" --time "$secs" --seed "$s" --gathers "$m" --quiet \
    --report "$work/$c-$m-$s.json" "$@"
}

# pairs CASE SEEDS SCENE ARGS...: both modes, each seed in turn, the first of each alternating.
pairs() {
  local c=$1 seeds=$2 scene=$3 s k=0
  shift 3
  for s in $seeds; do
    if [ $((k % 2)) = 0 ]; then run "$c" "$s" 0.25 "$scene" "$@"; run "$c" "$s" auto "$scene" "$@"
    else run "$c" "$s" auto "$scene" "$@"; run "$c" "$s" 0.25 "$scene" "$@"; fi
    k=$((k + 1))
  done
}

for c in $cases; do
  case $c in
    sunsky)
      sponza=$shared/scenes/dabrovic-sponza/sponza.obj
      [ -f "$sponza" ] || { echo "gather_rate.sh: $sponza not found: sunsky left out"; continue; }
      out=${REF_DIR:-/tmp/shbake-leave-out}
      mkdir -p "$out"
      reference sponza "$sponza" "${SPONZA_REF_PATHS:-4800}" --order 2 --max-edge 1 --voxel 1 "${sun[@]}"
      pairs sunsky "7 8" "$sponza" --order 2 --max-edge 1 --voxel 1 "${sun[@]}"
      for f in "$work"/sunsky-*.json; do
        b=${f%.json}
        $PY scripts/point_errors.py "$out/sponza-ref.ply" "$b.ply" --json --interpolate > "$b.vertex-error.json"
        $PY scripts/probe_errors.py "$out/sponza-ref.vdb" "$b.vdb" --json > "$b.probe-error.json"
      done
      echo "$out/sponza-ref" > "$work/sunsky.ref" ;;
    roof)
      [ -d "$shared/scenes" ] || { echo "gather_rate.sh: $shared/scenes not found: roof left out"; continue; }
      bash bench/lit_scenes.sh "$work/lit" > /dev/null
      pairs roof "1 2 3 4" "$work/lit/sponza/sponza.obj" --order 2 --voxel 2 ;;
    box)
      pairs box "1 2 3 4 5 6" scenes/cornell-box/cornell-box.obj --max-edge 20 --voxel 50 ;;
  esac
done

{
  echo "# The gathers' rate per scene against the fixed 0.25"
  echo
  echo "Written by \`CASES=\"$cases\" bash bench/gather_rate.sh $secs\` on $(date -u +%Y-%m-%d) at commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- baker common || echo " with uncommitted changes to baker/ or common/"),"
  echo "$(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1). Each bake on every core for $secs s, the two modes of a"
  echo "seed in turn. \`auto\` is the default (\`--gathers auto\`: the vertices' rate 0.25 sqrt(connection rays / gather rays"
  echo "per light path), down to 1/16 of it, never above; the probes at 0.25); \`0.25\` is \`--gathers 0.25\`."
  echo
  $PY scripts/gather_rate_report.py "$work" $cases
} > docs/bench-gather-rate.md
echo "wrote docs/bench-gather-rate.md"
