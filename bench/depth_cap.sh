#!/usr/bin/env bash
# The bias of a cap on the number of bounces, measured on the furnace of albedo 0.999, whose exact
# radiance is 1000 everywhere (Le = 1, L = Le / (1 - rho)). A cap of K bounces keeps the first
# terms of the Neumann series: the incident radiance K + 1 of them (Le at the first hit, then one
# per bounce), and a vertex's outgoing radiance Le + rho L_in one more, L_K = Le (1 - rho^(K+2)) /
# (1 - rho). So it loses about rho^K of the light: 37% at K = 1000, 4.5e-5 at 10,000 and e^-100
# at the default 100,000.
#
#   bash bench/depth_cap.sh [PATHS_PER_POINT=24]
#
# Forward estimator (paths from every vertex and probe, Russian roulette only below a throughput
# of 0.01, as in the CI test ClosedBox/Furnace.EveryPointSeesLeOverOneMinusRho/ForwardAlbedo0999Roulette001VerticesAndProbes), for caps from 100 to
# 100,000. For each: the mean band-0 radiance over all points with its standard error, against
# the truncated series and the exact answer. Writes docs/bench-depth-cap.md.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-24}
[ -x build/baker/shbake ] || bash scripts/build.sh
B=./build/baker/shbake
PY=/usr/bin/python3
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
OUT=docs/bench-depth-cap.md
rows=()
for K in 100 1000 3000 10000 100000; do
  echo "cap $K"
  $B scenes/furnace/furnace-0999.obj --out "$W/k$K.ply" --max-edge 0.25 --order 2 \
     --estimator forward --paths "$N" --rr-threshold 0.01 --max-depth "$K" --seed 5 --report "$W/k$K.json" --quiet
  rows+=("$K")
done
{
  echo "# Depth cap: its bias, measured"
  echo
  echo "Written by \`bash bench/depth_cap.sh $N\` on $(date -u +%Y-%m-%d), $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')."
  echo "Furnace of albedo 0.999 (\`scenes/furnace/furnace-0999.obj\`, exact radiance 1000), forward estimator,"
  echo "$N paths per point, \`--rr-threshold 0.01\`, the vertices (max-edge 0.25), order 2."
  echo "'mean radiance' is C_0 Y_00 averaged over the vertices and channels, with the standard error of that mean"
  echo "from the vertices' spread (each is traced on its own); 'series' is 1000 (1 - 0.999^(K+2)), what a cap of K keeps of a
vertex's outgoing radiance (K + 1 terms of the incident series, reflected, plus the vertex's own emission)." 
  echo
  echo "| cap K | mean radiance | its standard error | series | exact | (mean - series) / se | lost vs exact | seconds |"
  echo "|---|---|---|---|---|---|---|---|"
  for K in "${rows[@]}"; do
    $PY - "$W/k$K.ply" "$W/k$K.json" "$K" <<'PYEOF'
import json, math, sys
sys.path.insert(0, "scripts")
from shply import read_sh_ply
mesh = read_sh_ply(sys.argv[1])
rep = json.load(open(sys.argv[2]))
K = int(sys.argv[3])
y0 = 0.5 / math.sqrt(math.pi)
# The forward estimator traces every point on its own, so the points' values are independent
# estimates of the same radiance: their spread gives the standard error of their mean.
vals = [sum(v["sh"][0]) / 3 * y0 for v in mesh["vertices"]]
n = len(vals)
mean = sum(vals) / n
se = math.sqrt(sum((x - mean) ** 2 for x in vals) / (n - 1) / n)
series = 1000.0 * (1.0 - 0.999 ** (K + 2))
z = (mean - series) / se if se > 0 else float("nan")
print(f"| {K} | {mean:.2f} | {se:.2f} | {series:.2f} | 1000 | {z:+.2f} | {1 - mean / 1000:.2%} | {rep['seconds']:.1f} |")
PYEOF
  done
  echo
  echo "The bake's default cap is 100,000 (trace_context.h); paths end by Russian roulette long before it."
} > "$OUT"
cat "$OUT"
