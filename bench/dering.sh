#!/usr/bin/env bash
# Deringing cost and effect on real bakes (docs/DERINGING.md): the built-in Cornell box's probes at
# orders 2, 4, 8 and 16, and the vertices of a Phong variant of it at order 8. Uses build/.
# Usage: bash bench/dering.sh [OUTDIR]   (default /tmp/shbake-dering-bench)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/shbake-dering-bench}
mkdir -p "$out/phong"
bake=build/baker/shbake
dering=build/baker/shdering
box=scenes/cornell-box/cornell-box.obj
# Probe volumes: a coarser voxel at the higher orders keeps each run to a few minutes.
for spec in "2 17.2" "4 17.2" "8 40" "16 110"; do
  set -- $spec
  echo "== probes, order $1, voxel $2 mm, 20 s bake"
  $bake $box --out "$out/probes-$1.vdb" --order "$1" --voxel "$2" --time 20 --quiet
  $dering "$out/probes-$1.vdb" "$out/probes-$1-dering.vdb"
done
# Vertices of a glossy box: the white walls and blocks made Phong (Kd 0.4, Ks 0.5, Ns 60).
cp $box "$out/phong/cornell-box.obj"
sed 's/^Kd 0.725 0.71 0.68$/Kd 0.4 0.4 0.4/; 0,/^Ks 0 0 0$/s//Ks 0.5 0.5 0.5\nNs 60/' \
  scenes/cornell-box/cornell-box.mtl > "$out/phong/cornell-box.mtl"
echo "== vertices of the Phong box, order 8, --max-edge 60, 20 s bake"
$bake "$out/phong/cornell-box.obj" --out "$out/phong-8.ply" --order 8 --max-edge 60 --time 20 --quiet
$dering "$out/phong-8.ply" "$out/phong-8-dering.ply"
