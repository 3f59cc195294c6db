#!/usr/bin/env bash
# Quick start: install, build, and bake the built-in Cornell box into out/cornell-box.ply.
# Extra arguments go to shbake (for example --time 60 or --order 4).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out/bin/shbake scenes/cornell-box/cornell-box.obj --out out/cornell-box.ply --max-edge 20 --time 30 \
  --report out/cornell-box.json "$@"
echo
echo "The baked vertices (per-vertex SH of outgoing radiance) are in $(pwd)/out/cornell-box.ply"
echo "and the bake's report (paths, time, rays per second, estimated error) in $(pwd)/out/cornell-box.json"
