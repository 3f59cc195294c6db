#!/usr/bin/env bash
# Albedo textures end to end (docs/TEXTURES.md): writes a small textured scene (a floor with a
# coloured checker, a back wall with stripes, an untextured box, none subdivided: 4 vertices per
# face), bakes its vertices and probes under a sun and a sky, takes a screenshot in each of
# shview's modes and puts them side by side in docs/textures-demo.png.
# Usage: bash bench/texture_demo.sh [OUTDIR] [SECONDS]   (defaults: out/textures, 20 s)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/textures}
secs=${2:-20}
[ -x build/baker/shbake ] && [ -x build/viewer/shview ] || bash scripts/build.sh
mkdir -p "$out"
/usr/bin/python3 - "$out" <<'PY'
import sys, numpy as np, matplotlib.pyplot as plt
out = sys.argv[1]
i, j = np.meshgrid(np.arange(64), np.arange(64))
checker = ((i // 8 + j // 8) % 2)[..., None] * np.array([0.85, 0.8, 0.7]) + (1 - (i // 8 + j // 8) % 2)[..., None] * np.array([0.15, 0.25, 0.5])
plt.imsave(f"{out}/checker.png", checker)
stripes = np.where(((np.arange(128) // 16) % 2)[None, :, None] == 0, np.array([0.8, 0.15, 0.1]), np.array([0.9, 0.9, 0.85]))
plt.imsave(f"{out}/stripes.png", np.repeat(stripes, 8, axis=0))
PY
cat > "$out/room.mtl" <<'MTL'
newmtl floor
Kd 1 1 1
map_Kd checker.png
newmtl wall
Kd 1 1 1
map_Kd stripes.png
newmtl box
Kd 0.7 0.7 0.7
MTL
cat > "$out/room.obj" <<'OBJ'
mtllib room.mtl
v -5 0 -5
v 5 0 -5
v 5 0 5
v -5 0 5
v -5 4 -5
v 5 4 -5
vt 0 0
vt 2 0
vt 2 2
vt 0 2
vt 0 1
vt 1 1
vt 1 0
usemtl floor
f 1/1 3/3 2/2
f 1/1 4/4 3/3
usemtl wall
f 1/1 2/7 6/6
f 1/1 6/6 5/5
v -1 0 -1
v 1 0 -1
v 1 0 1
v -1 0 1
v -1 2 -1
v 1 2 -1
v 1 2 1
v -1 2 1
usemtl box
f 11 12 13
f 11 13 14
f 7 8 12
f 7 12 11
f 8 9 13
f 8 13 12
f 9 10 14
f 9 14 13
f 10 7 11
f 10 11 14
OBJ
build/baker/shbake bake "$out/room.obj" --out "$out/room.ply" --out "$out/room.vdb" --voxel 0.5 \
  --sun 0.5,1,0.8,3,2.9,2.7 --sky 0.15,0.2,0.3 --time "$secs" --report "$out/room.json"
cam=9,6,10,0,1,0,0,1,0,45
shot() { if [ -n "${DISPLAY:-}" ]; then build/viewer/shview "$@"; else LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a build/viewer/shview "$@"; fi; }
shot "$out/room.ply" --camera "$cam" --size 640x400 --screenshot "$out/vertex.png" --quiet
shot "$out/room.vdb" --scene "$out/room.obj" --camera "$cam" --size 640x400 --screenshot "$out/volume.png" --quiet
/usr/bin/python3 - "$out" <<'PY'
import sys, numpy as np, matplotlib.pyplot as plt
out = sys.argv[1]
a, b = plt.imread(f"{out}/vertex.png")[..., :3], plt.imread(f"{out}/volume.png")[..., :3]
plt.imsave("docs/textures-demo.png", np.concatenate([a, np.ones((a.shape[0], 8, 3)), b], axis=1))
PY
echo "texture_demo.sh: $out/room.ply, $out/room.vdb; docs/textures-demo.png (vertex mode | volume mode)"
