#!/usr/bin/env bash
# Dabrovic Sponza (from ../shared/scenes, not in this repository: non-commercial use only) under a
# sun and a sky, end to end: builds shbake if needed, bakes its vertices and probes from the same
# light paths, and takes screenshots in both of shview's modes (under xvfb-run with Mesa's
# llvmpipe when there is no display).
# Usage: bash scripts/bake-sponza.sh [OUTDIR] [SECONDS]   (defaults: out/sponza, 120 s)
# Extra lighting: SUN="DX,DY,DZ,R,G,B[,ANGLE]" SKY="R,G,B" (or a .exr) in the environment.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/sponza}
secs=${2:-120}
shared=${SHBAKE_SHARED:-../shared}
scene=$shared/scenes/dabrovic-sponza/sponza.obj
[ -f "$scene" ] || { echo "bake-sponza.sh: $scene not found (../shared beside the checkout)" >&2; exit 1; }
[ -x build/baker/shbake ] && [ -x build/viewer/shview ] || bash scripts/build.sh
# The sun high in the south-west, through the atrium's open roof; a pale blue sky.
sun=${SUN:-0.35,1,0.25,6,5.6,5}
sky=${SKY:-0.25,0.35,0.55}
mkdir -p "$out"
build/baker/shbake bake "$scene" --out "$out/sponza.ply" --out "$out/sponza.vdb" --voxel 1 --max-edge 1 \
  --sun "$sun" --sky "$sky" --time "$secs" --report "$out/sponza.json"
cam=-13,3,0,10,5,0,0,1,0,60
shot() { if [ -n "${DISPLAY:-}" ]; then build/viewer/shview "$@"; else LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a build/viewer/shview "$@"; fi; }
shot "$out/sponza.ply" --camera "$cam" --size 1280x720 --screenshot "$out/sponza-vertex.png" --quiet
shot "$out/sponza.vdb" --scene "$scene" --camera "$cam" --size 1280x720 --screenshot "$out/sponza-volume.png" --quiet
echo
echo "bake-sponza.sh: $out/sponza.ply (vertices), $out/sponza.vdb (probes), $out/sponza.json (report),"
echo "screenshots $out/sponza-vertex.png and $out/sponza-volume.png"
