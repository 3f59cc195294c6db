#!/usr/bin/env bash
# Error against time, local estimates against per-point forward path tracing, on the Cornell box
# (vertices and probes, against one long reference) and on the furnace (exact reference).
#
#   bash bench/compare_estimators.sh [SECONDS=300] [REFERENCE_SECONDS=1200]
#
# Both estimators run at the same time, one thread each, so that they share the machine's load
# (these machines are shared and noisy: compare within a run). Every report's checkpoints, spaced
# by sqrt(2) in time, are what a bake of that budget gives. Writes docs/bench-estimators/: the
# reports, RESULTS.md (tables) and the plots. REF_DIR=DIR reuses DIR/ref.ply and DIR/ref.vdb.
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-300}
REF_T=${2:-1200}
OUT=docs/bench-estimators
mkdir -p "$OUT"
[ -x build/baker/shbake ] || bash scripts/build.sh
B=./build/baker/shbake
BOX=scenes/cornell-box/cornell-box.obj
BOX_POINTS=(--max-edge 100 --voxel 100 --order 2)
FURNACE=scenes/furnace/furnace-090.obj
FURNACE_POINTS=(--max-edge 0.25 --voxel 0.1 --order 2)
REF_DIR=${REF_DIR:-$(mktemp -d)}
PY=/usr/bin/python3

if [ ! -f "$REF_DIR/ref.ply" ] || [ ! -f "$REF_DIR/ref.vdb" ]; then
  echo "reference: $REF_T s, all threads"
  $B $BOX --out "$REF_DIR/ref.ply" --out "$REF_DIR/ref.vdb" "${BOX_POINTS[@]}" --time "$REF_T" --seed 1000 \
     --report "$REF_DIR/ref.json" --quiet
fi
[ -f "$REF_DIR/ref.json" ] && cp "$REF_DIR/ref.json" "$OUT/cornell-reference.json"

pair() {  # name scene points... -- reference args...
  local name=$1 scene=$2
  shift 2
  echo "$name: both estimators, $T s each, one thread each, side by side"
  for e in local forward; do
    $B "$scene" --out "$REF_DIR/$name-$e.ply" --out "$REF_DIR/$name-$e.vdb" "$@" --estimator $e --time "$T" --threads 1 \
       --seed 7 --report "$OUT/$name-$e.json" --quiet &
  done
  wait
}
# ONLY="cornell" or ONLY="furnace" reruns one pair (the tables are rebuilt from both reports).
ONLY=${ONLY:-cornell furnace}
[[ " $ONLY " == *" cornell "* ]] && pair cornell $BOX "${BOX_POINTS[@]}" --reference "$REF_DIR/ref.ply" --reference "$REF_DIR/ref.vdb"
[[ " $ONLY " == *" furnace "* ]] && pair furnace $FURNACE "${FURNACE_POINTS[@]}" --reference uniform:10

{
  echo "# Local against forward estimates: measured tables"
  echo
  echo "Written by \`bash bench/compare_estimators.sh $T $REF_T\` on $(date -u +%Y-%m-%d), $(nproc) cores,"
  echo "$(lscpu | sed -n 's/^Model name: *//p'). Each estimator ran with one thread while the other ran."
  echo
  counts=$($PY -c "import json,sys; r=json.load(open(sys.argv[1])); print(r['sample_vertices'], r['probes']['valid'])" "$OUT/cornell-local.json")
  echo "## McGuire's Cornell box, ${counts% *} vertices and ${counts#* } probes (max-edge 100 mm, voxel 100 mm, order 2),"
  echo "against a $REF_T s local bake (seed 1000): 'relMSE less reference' removes the reference's own estimated share."
  echo
  $PY scripts/error_plot.py local="$OUT/cornell-local.json" forward="$OUT/cornell-forward.json" --table -
  echo
  echo "## Furnace, albedo 0.9 (exact radiance 10), max-edge 0.25, voxel 0.1"
  echo
  $PY scripts/error_plot.py local="$OUT/furnace-local.json" forward="$OUT/furnace-forward.json" --table -
} > "$OUT/RESULTS.md"
$PY scripts/error_plot.py local="$OUT/cornell-local.json" forward="$OUT/cornell-forward.json" --out "$OUT/cornell.png" \
    --title "Cornell box: vertices and probes, order 2"
$PY scripts/error_plot.py local="$OUT/furnace-local.json" forward="$OUT/furnace-forward.json" --out "$OUT/furnace.png" \
    --title "Furnace, albedo 0.9: vertices and probes"
echo "wrote $OUT/RESULTS.md, $OUT/cornell.png, $OUT/furnace.png"
