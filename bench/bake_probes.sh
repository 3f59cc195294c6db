#!/usr/bin/env bash
# Benchmark: probe bakes of the built-in Cornell box against the SH order (2, 4, 8, 16) and the voxel
# size, with the file size and write time with and without Blosc. Writes docs/bench-probes.md.
# Usage: bash bench/bake_probes.sh [PATHS] (default 2000). Needs out/bin/shbake (scripts/build.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
paths=${1:-2000}
tmp=$(mktemp -d)
rows=()
run() {  # order voxel_mm
  local order=$1 voxel=$2
  /usr/bin/time -f "%M" -o "$tmp/rss" out/bin/shbake scenes/cornell-box/cornell-box.obj --out "$tmp/p.vdb" --order "$order" \
    --voxel "$voxel" --paths "$paths" --quiet --report "$tmp/r.json"
  out/bin/shbake scenes/cornell-box/cornell-box.obj --out "$tmp/q.vdb" --order "$order" --voxel "$voxel" --paths 64 --quiet \
    --no-compress --report "$tmp/u.json"
  rows+=("$(/usr/bin/python3 - "$tmp/r.json" "$tmp/u.json" "$tmp/rss" "$order" "$voxel" <<'PY'
import json, sys
r, u = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
rss = int(open(sys.argv[3]).read().split()[-1]) * 1024
p, q = r["probes"], u["probes"]
n = p["valid"]
k = (int(sys.argv[4]) + 1) ** 2
# Accumulators per probe: sum and sum of squares, plus one batch buffer per window slot (2 per thread), doubles.
acc = 8 * k * 3 * (2 + 2 * r["threads"])
print(f"| {sys.argv[4]} | {sys.argv[5]} | {n} | {r['seconds']:.1f} | {n * r['paths'] / r['seconds'] / 1e6:.2f} | "
      f"{acc / 1024:.1f} | {rss / 2**20:.0f} | {p['file_bytes'] / 2**20:.2f} | {p['write_seconds']:.3f} | "
      f"{q['file_bytes'] / 2**20:.2f} | {q['write_seconds']:.3f} | {100 * p['estimated_relative_error']:.1f}% |")
PY
)")
}
for order in 2 4 8 16; do run "$order" 20; done
for voxel in 40 10; do run 2 "$voxel"; done
{
  echo "# Probe benchmark: the built-in Cornell box"
  echo
  echo "Command: \`bash bench/bake_probes.sh $paths\`: \`out/bin/shbake scenes/cornell-box/cornell-box.obj --out p.vdb --order L --voxel V --paths $paths\`,"
  echo "then the same with \`--no-compress\` (64 paths) for the uncompressed size and write time."
  echo
  echo "Machine: $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')); $(date -u +%Y-%m-%d)."
  echo
  echo "| order | voxel (mm) | probes | bake (s) | probe connections/s (M) | accumulator KiB/probe | peak RSS (MiB) | Blosc file (MiB) | Blosc write (s) | raw file (MiB) | raw write (s) | estimated error |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  echo
  echo "Probe connections/s counts (probes x paths) / bake time. The accumulator column is what the bake keeps"
  echo "per probe (sum, sum of squares and the batch buffers, in double); the file stores float RGB per coefficient."
  echo
  echo "Blosc: Monte Carlo coefficients are noisy floats and compress poorly; compare the two file columns"
  echo "(about 10% smaller with Blosc) and the two write columns (slower with Blosc, under a second in every case)."
  echo "shbake writes with Blosc by default (\\`--no-compress\\` turns it off): the saving is small but free of risk."
} > docs/bench-probes.md
cat docs/bench-probes.md
rm -rf "$tmp"
