#!/usr/bin/env bash
# Frames per second of shview at 1280x720 under xvfb-run (Mesa llvmpipe here), for SH orders 2, 4
# and 8 in vertex and volume mode, on the built-in Cornell box from the classic camera. The bakes
# are tiny (the frame rate does not depend on how converged they are). Writes a Markdown table to
# stdout; docs/bench-viewer.md holds a run. Usage: bash bench/viewer_fps.sh [BUILD_DIR] [FRAMES]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
frames=${2:-10}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scene=scenes/cornell-box/cornell-box.obj
camera=278,273,-800,278,273,0,0,1,0,39.3
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "renderer: $(xvfb-run -a glxinfo -B 2>/dev/null | grep -E '^OpenGL renderer string|^OpenGL core profile version string' | cut -d: -f2 | paste -sd ';' | sed 's/^ //')"
echo
echo "| order | mode | vertices / probes | frames | seconds | frames per second |"
echo "|---|---|---|---|---|---|"
for order in 2 4 8; do
  "$build/baker/shbake" "$scene" --out "$work/box-$order.ply" --out "$work/box-$order.vdb" --order "$order" \
    --max-edge 40 --paths 64 --quiet
  for mode in vertex volume; do
    if [ "$mode" = vertex ]; then file="$work/box-$order.ply"; else file="$work/box-$order.vdb"; fi
    line=$(LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a "$build/viewer/shview" "$file" --scene "$scene" --camera "$camera" \
      --size 1280x720 --benchmark "$frames" 2>"$work/log")
    count=$(grep -oE '[0-9]+ (vertices|probes)' "$work/log" | head -1)
    secs=$(echo "$line" | sed -E 's/.*: ([0-9.]+) s, .*/\1/')
    fps=$(echo "$line" | sed -E 's/.* ([0-9.]+) frames per second/\1/')
    echo "| $order | $mode | $count | $frames | $secs | $fps |"
  done
done
