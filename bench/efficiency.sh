#!/usr/bin/env bash
# Efficiency of the local estimate against per-point path tracing (--estimator forward), side by
# side in one run, on the built-in Cornell box and on two real scenes of ../shared (lit by
# bench/lit_scenes.sh): true relative MSE of vertices and probes against a long reference bake,
# less the reference's own share; figure of merit; the ratio at equal time. Writes
# docs/PERFORMANCE.md, and the reports and plots to docs/efficiency/.
#
#   bash bench/efficiency.sh [BUDGET_SECONDS=120] [REFERENCE_SECONDS=600]
#
# ONLY="cornell sponza conference" picks scenes (those needing ../shared are skipped without it).
# Both estimators run at once with one thread each, so they share the machine's load; the reference
# runs alone on every core, with its own seed. Checkpoints at 30 and 120 s (and 480 s with a budget
# that long) come from the same runs.
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-120}
REF_T=${2:-600}
OUT=docs/efficiency
WORK=${WORK:-$(mktemp -d)}
mkdir -p "$OUT"
[ -x build/baker/shbake ] || bash scripts/build.sh
B=./build/baker/shbake
PY=/usr/bin/python3
ONLY=${ONLY:-cornell sponza conference}
if [ -d ../shared/scenes ]; then bash bench/lit_scenes.sh "$WORK/lit" >/dev/null; fi

scene_args() {  # name -> scene file and point settings
  case $1 in
    cornell) echo "scenes/cornell-box/cornell-box.obj --max-edge 20 --voxel 50 --order 2" ;;
    sponza) echo "$WORK/lit/sponza/sponza.obj --max-edge 0.5 --voxel 1 --order 2" ;;
    conference) echo "$WORK/lit/conference/conference.obj --order 2" ;;
  esac
}

specs=()
for name in $ONLY; do
  if [ "$name" != cornell ] && [ ! -d "$WORK/lit" ]; then echo "$name: ../shared/scenes absent, skipped"; continue; fi
  read -r -a args <<<"$(scene_args "$name")"
  d="$WORK/$name"
  mkdir -p "$d"
  echo "$name: reference, $REF_T s on every core"
  $B "${args[@]}" --out "$d/ref.ply" --out "$d/ref.vdb" --time "$REF_T" --seed 1000 --report "$OUT/$name-reference.json" --quiet
  echo "$name: local and forward, $T s each, one thread each, side by side"
  for e in local forward; do
    $B "${args[@]}" --out "$d/$e.ply" --out "$d/$e.vdb" --estimator $e --time "$T" --threads 1 --seed 7 \
       --reference "$d/ref.ply" --reference "$d/ref.vdb" --report "$OUT/$name-$e.json" --quiet &
  done
  wait
  specs+=("$name:$OUT/$name-local.json:$OUT/$name-forward.json")
done

budgets=30
[ "$T" -ge 120 ] && budgets=30,120
[ "$T" -ge 480 ] && budgets=30,120,480
{
  echo "# Performance: the local estimate against per-point path tracing"
  echo
  echo "Written by \`bash bench/efficiency.sh $T $REF_T\` on $(date -u +%Y-%m-%d) at commit $(git rev-parse --short HEAD),"
  echo "$(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'). Each estimator ran with one thread while the other ran;"
  echo "relMSE is the true relative MSE against the reference less the reference's own estimated share."
  echo
  $PY scripts/efficiency_table.py --budgets "$budgets" --plot-dir "$OUT" "${specs[@]}"
  echo
  echo "| scene | estimator | paths | seconds | shadow rays | gather rays | rays/s | light paths | connection roulette | clamp radius |"
  echo "|---|---|---|---|---|---|---|---|---|---|"
  for s in "${specs[@]}"; do
    IFS=: read -r name lp fp <<<"$s"
    for f in "$lp" "$fp"; do
      $PY -c "import json,sys; r=json.load(open(sys.argv[1])); print(f\"| {sys.argv[2]} | {r['estimator']} | {r['paths']:,} | {r['seconds']:.0f} | {r['shadow_rays']:.3g} | {r['gather_rays']:.3g} | {r['rays_per_second']:.3g} | {r.get('light_paths','')} | {r.get('connection_roulette',0)} | {r['clamp_radius']:.3g} |\")" "$f" "$name"
    done
  done
  echo
  echo "Error against time, per scene (vertices blue, probes orange; local solid, forward faded):"
  echo
  for s in "${specs[@]}"; do echo "![${s%%:*}](efficiency/${s%%:*}.png)"; done
} > docs/PERFORMANCE.md
echo "wrote docs/PERFORMANCE.md and the plots in $OUT/"
