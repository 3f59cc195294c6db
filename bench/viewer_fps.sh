#!/usr/bin/env bash
# Frames per second of shview at 1280x720 under xvfb-run (Mesa llvmpipe here), SH orders 2, 4 and 8,
# vertex and volume mode, on the built-in Cornell box (the classic camera) and on Dabrovic Sponza
# from ../shared (lit through its roof by bench/lit_scenes.sh; as loaded, probes at voxel 1; skipped
# where ../shared is absent). Two benchmarks per row:
#   still:  --benchmark N, the start view at full resolution (every frame the whole pipeline);
#   moving: --benchmark N --path orbit, the camera swinging 30 degrees either way about its target,
#           with dynamic resolution holding 33 ms (docs/VIEWER.md): fps, mean and least scale, p99.
# The bakes are tiny (the frame rate does not depend on how converged they are). Writes a Markdown
# table to stdout; docs/bench-viewer.md holds a run.
# Usage: bash bench/viewer_fps.sh [BUILD_DIR] [STILL_FRAMES] [MOVING_FRAMES]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
still=${2:-5}
moving=${3:-90}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
shared=${SHBAKE_SHARED:-../shared}
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo
renderer_said=""
echo "| scene | order | mode | vertices / probes | still fps | moving fps | mean scale | least scale | p99 frame ms | still frame s |"
echo "|---|---|---|---|---|---|---|---|---|---|"
scenes=("box|scenes/cornell-box/cornell-box.obj|278,273,-800,278,273,0,0,1,0,39.3|--max-edge 40|")
if [ -d "$shared/scenes/dabrovic-sponza" ]; then
  bash bench/lit_scenes.sh "$work/lit" >/dev/null
  scenes+=("Sponza|$work/lit/sponza/sponza.obj|-13,3,0,10,5,0,0,1,0,60||--voxel 1")
fi
for entry in "${scenes[@]}"; do
  IFS='|' read -r name scene camera vertex_args probe_args <<<"$entry"
  for order in 2 4 8; do
    # shellcheck disable=SC2086
    "$build/baker/shbake" "$scene" --out "$work/b-$order.ply" --out "$work/b-$order.vdb" --order "$order" $vertex_args $probe_args \
      --paths 64 --quiet
    for mode in vertex volume; do
      if [ "$mode" = vertex ]; then file="$work/b-$order.ply"; else file="$work/b-$order.vdb"; fi
      view=("$build/viewer/shview" "$file" --scene "$scene" --camera "$camera" --size 1280x720)
      line=$(LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a "${view[@]}" --benchmark "$still" 2>"$work/log")
      count=$(grep -oE '[0-9]+ (vertices|probes)' "$work/log" | head -1)
      [ -n "$renderer_said" ] || renderer_said=$(grep -m1 '^OpenGL\|OpenGL ' "$work/log" || true)
      still_fps=$(echo "$line" | sed -E 's/.* ([0-9.]+) frames per second/\1/')
      line=$(LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a "${view[@]}" --benchmark "$moving" --path orbit 2>>"$work/log")
      fps=$(echo "$line" | sed -E 's/.* ([0-9.]+) frames per second;.*/\1/')
      mean=$(echo "$line" | sed -E 's/.*scale mean ([0-9.]+),.*/\1/')
      least=$(echo "$line" | sed -E 's/.*least ([0-9.]+);.*/\1/')
      p99=$(echo "$line" | sed -E 's/.*p99 ([0-9.]+) ms.*/\1/')
      frame=$(echo "$line" | sed -E 's/.*still full-resolution frame ([0-9.]+) s.*/\1/')
      echo "| $name | $order | $mode | $count | $still_fps | $fps | $mean | $least | $p99 | $frame |"
    done
  done
done
echo
echo "renderer: ${renderer_said:-unknown}"
