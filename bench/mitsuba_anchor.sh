#!/usr/bin/env bash
# Issue 11's outside anchor (docs/PERFORMANCE.md, "Against Mitsuba 3, per probe"): shbake's probes of
# McGuire's Cornell box (../shared) against per-probe path tracing in Mitsuba 3 at equal time per
# probe, both against ../shared/reference/cornell-box (bench/mitsuba_anchor.py says how).
# Makes a venv with Mitsuba 3 from PyPI in build/mitsuba-anchor-venv on first use (not CI): on
# Debian's Python, so that pyopenvdb is seen, and Mitsuba 3.5.2, whose Dr.Jit runs on Debian 12's
# LLVM 15 (3.9.1's llvm_ad_rgb kernels fail there: "LLVM ERROR: Cannot select ... fminimum").
# Usage: bash bench/mitsuba_anchor.sh [OUTDIR] [SECONDS...]   (defaults: a temporary folder, 30 120)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-$(mktemp -d)}
shift || true
budgets=("$@")
[ ${#budgets[@]} -gt 0 ] || budgets=(30 120)
shared=${SHBAKE_SHARED:-../shared}
scene="$shared/scenes/cornell-box/CornellBox-Original.obj"
ref="$shared/reference/cornell-box/reference.json"
[ -f "$scene" ] && [ -f "$ref" ] || { echo "mitsuba_anchor.sh: needs $scene and $ref" >&2; exit 1; }
[ -x build/baker/shbake ] || { echo "mitsuba_anchor.sh: build first (bash scripts/build.sh)" >&2; exit 1; }
venv=build/mitsuba-anchor-venv
if [ ! -x "$venv/bin/python" ]; then
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/pip" install -q "mitsuba==3.5.2"
fi
mkdir -p "$out"
bakes=()
for t in "${budgets[@]}"; do
  for e in local forward; do
    build/baker/shbake bake "$scene" --out "$out/$e-$t.vdb" --voxel 0.1 --order 2 --time "$t" --estimator "$e" --quiet \
      --report "$out/$e-$t.json"
    bakes+=("$out/$e-$t.vdb:$out/$e-$t.json")
  done
done
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(date -u +%Y-%m-%d); commit $(git rev-parse --short HEAD)"
echo "bakes: --voxel 0.1 --order 2 --time T, every core, defaults otherwise; Mitsuba on every core after them"
echo
"$venv/bin/python" bench/mitsuba_anchor.py "$scene" "$ref" 16 "${bakes[@]}" 2>&1 | grep -v '^ '
