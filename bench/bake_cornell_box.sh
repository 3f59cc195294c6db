#!/usr/bin/env bash
# Benchmark: bake the built-in Cornell box for 10, 30 and 100 seconds and tabulate time, paths per
# second, shadow rays per second and the estimated relative error into docs/bench-cornell-box.md.
# Usage: bash bench/bake_cornell_box.sh [MAX_EDGE_MM] (default 20). Needs out/bin/shbake (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
max_edge=${1:-20}
tmp=$(mktemp -d)
rows=()
for t in 10 30 100; do
  out/bin/shbake scenes/cornell-box/cornell-box.obj --out "$tmp/box.ply" --max-edge "$max_edge" --time "$t" \
    --quiet --report "$tmp/r$t.json"
  rows+=("$(/usr/bin/python3 - "$tmp/r$t.json" "$t" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {r['seconds']:.1f} | {r['paths']} | {r['paths_per_second']:.0f} | "
      f"{r['shadow_rays_per_second']/1e6:.2f} | {r['rays_per_second']/1e6:.2f} | "
      f"{100*r['estimated_relative_error']:.2f}% | {100*r['point_relative_error_median']:.2f}% | {100*r['point_relative_error_p95']:.2f}% |")
PY
)")
done
r="$tmp/r10.json"
verts=$(/usr/bin/python3 -c "import json;r=json.load(open('$r'));print(r['sample_points'], r['triangles'], r['threads'])")
set -- $verts
{
  echo "# Bake benchmark: the built-in Cornell box"
  echo
  echo "Command: \`bash bench/bake_cornell_box.sh $max_edge\` (each row: \`out/bin/shbake scenes/cornell-box/cornell-box.obj --out box.ply --max-edge $max_edge --time T --report r.json\`)."
  echo
  echo "Machine: $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')), $3 threads; $(date -u +%Y-%m-%d)."
  echo "Scene: $2 triangles after \`--max-edge $max_edge\` (mm), $1 sample vertices, order 2, default clamp radius (20% of the diagonal), Embree in robust mode."
  echo
  echo "| --time (s) | bake time (s) | paths | paths/s | shadow rays/s (M) | all rays/s (M) | estimated error | median vertex error | 95th percentile vertex error |"
  echo "|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "The estimated error is the RMS over lit vertices of each vertex's relative standard error (from the spread of"
  echo "the batch means; see docs/ERROR.md). It should fall as 1/sqrt(time): 10 s to 100 s divides it by about 3.2."
} > docs/bench-cornell-box.md
cat docs/bench-cornell-box.md
rm -rf "$tmp"
