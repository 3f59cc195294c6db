#!/usr/bin/env bash
# Adaptive compensation of probes (LocalEstimator::adapt, --max-gather-boost) against the plain
# allocation, side by side, one thread each, for the same time:
#  1. the built-in Cornell box's probes (voxel 100 mm, order 2) against a long reference: the true
#     error and the figure of merit at every checkpoint;
#  2. McGuire's Cornell box at voxel 0.1, order 4 (7,648 probes; needs ../shared), whose reference
#     probe at (0.6, 0.5, 0.6) is dark and 0.025 from a block: the estimated error, its 95th
#     percentile, and the six probes of Mitsuba 3 (bench/mitsuba_probes.py).
#
#   bash bench/adaptive_probes.sh [SECONDS=60] [GRID_SECONDS=240] [REFERENCE_SECONDS=600]
#
# REF_DIR=DIR reuses DIR/ref-probes.vdb. Writes docs/bench-adaptive-probes.md.
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-60}
GT=${2:-240}
REF_T=${3:-600}
[ -x build/baker/shbake ] || bash scripts/build.sh
B=./build/baker/shbake
PY=/usr/bin/python3
BOX=scenes/cornell-box/cornell-box.obj
REF_DIR=${REF_DIR:-$(mktemp -d)}
mkdir -p "$REF_DIR"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
REF_NOTE="the reference reused from REF_DIR"
if [ ! -f "$REF_DIR/ref-probes.vdb" ]; then
  REF_NOTE="a $REF_T s bake"
  echo "reference: $REF_T s, all threads"
  $B $BOX --out "$REF_DIR/ref-probes.vdb" --voxel 100 --order 2 --time "$REF_T" --seed 901 --quiet
fi
echo "built-in box: plain and adaptive, $T s each"
for m in 1 64; do
  $B $BOX --out "$W/box-$m.vdb" --voxel 100 --order 2 --time "$T" --threads 1 --seed 7 --max-gather-boost $m \
     --reference "$REF_DIR/ref-probes.vdb" --report "$W/box-$m.json" --quiet &
done
wait
SHARED=../shared
if [ -f "$SHARED/scenes/cornell-box/CornellBox-Original.obj" ]; then
  echo "McGuire's box, voxel 0.1, order 4: plain and adaptive, $GT s each"
  for m in 1 64; do
    $B "$SHARED/scenes/cornell-box/CornellBox-Original.obj" --out "$W/grid-$m.vdb" --voxel 0.1 --order 4 --time "$GT" \
       --threads 1 --seed 12 --max-gather-boost $m --report "$W/grid-$m.json" --quiet &
  done
  wait
fi
{
  echo "# Adaptive compensation of probes, measured"
  echo
  echo "Written by \`bash bench/adaptive_probes.sh $T $GT $REF_T\` on $(date -u +%Y-%m-%d), $(nproc) cores,"
  echo "$(lscpu | sed -n 's/^Model name: *//p'). plain: \`--max-gather-boost 1\`; adaptive: \`--max-gather-boost 64\` (the default, with the default \`--gather-boost-exponent\`)."
  echo "Each pair ran side by side, one thread each."
  echo
  echo "## Built-in Cornell box, probes at voxel 100 mm, order 2, against $REF_NOTE"
  echo
  $PY scripts/error_plot.py plain="$W/box-1.json" adaptive="$W/box-64.json" --table -
  if [ -f "$W/grid-1.json" ]; then
    echo
    echo "## McGuire's Cornell box, voxel 0.1, order 4, $GT s each"
    echo
    echo "| run | paths | probes boosted (gathers only) | mean boost | estimated error | median probe | 95th percentile |"
    echo "|---|---|---|---|---|---|---|"
    for m in 1 64; do
      $PY - "$W/grid-$m.json" "$m" <<'PYEOF'
import json, sys
r = json.load(open(sys.argv[1]))
p = r["pilot"]
name = "plain" if sys.argv[2] == "1" else "adaptive"
print(f"| {name} | {r['paths']} | {p['boosted_points']} ({p['gathers_only_points']}) | {p['mean_gather_boost']:.2f} | "
      f"{r['estimated_relative_error']:.2%} | {r['point_relative_error_median']:.2%} | {r['point_relative_error_p95']:.2%} |")
PYEOF
    done
    for m in 1 64; do
      echo
      echo "Against Mitsuba 3's probes ($([ $m = 1 ] && echo plain || echo adaptive); the reference's own error is about 0.3% in band 0, 0.6% in bands 1-2):"
      echo
      $PY bench/mitsuba_probes.py "$W/grid-$m.vdb" "$SHARED/reference/cornell-box/reference.json" 0.1
    done
  fi
} > docs/bench-adaptive-probes.md
cat docs/bench-adaptive-probes.md
