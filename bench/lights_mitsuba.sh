#!/usr/bin/env bash
# shbake render against Mitsuba 3 for each light type (bench/lights_mitsuba.py; docs/LIGHTS.md).
# Makes a venv with Mitsuba 3 from PyPI in build/mitsuba-venv on first use (not CI).
# Usage: bash bench/lights_mitsuba.sh [OUTDIR] [SECONDS] [SPP]   (defaults: a temporary folder, 20 s, 2048 spp)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-$(mktemp -d)}
secs=${2:-20}
spp=${3:-2048}
[ -x build/baker/shbake ] && [ -x build/bench/shbake_image_compare ] || { echo "lights_mitsuba.sh: build first (bash scripts/build.sh)" >&2; exit 1; }
venv=build/mitsuba-venv
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install -q mitsuba numpy
fi
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(date -u +%Y-%m-%d)"
"$venv/bin/python" bench/lights_mitsuba.py "$out" "$secs" "$spp"
