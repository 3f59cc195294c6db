#!/usr/bin/env bash
# Writes lit copies of ../shared's real scenes, which have no emitter of their own, into OUTDIR:
#   OUTDIR/sponza/sponza.obj          Dabrovic Sponza under an emitting quad over its roof opening
#                                     (Ke 8, facing down, x -12..12, z -3..3, at y 15.7, above the roof)
#   OUTDIR/conference/conference.obj  the conference room (no materials: Kd 0.5 everywhere) with an
#                                     emitting panel under its ceiling (Ke 20, 400 x 400, at y 640)
# The originals are only read; the copies hold the original geometry and one added quad each.
# Usage: bash bench/lit_scenes.sh OUTDIR   (needs ../shared/scenes beside the checkout)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
shared=${SHBAKE_SHARED:-$here/../shared}
out=${1:?usage: lit_scenes.sh OUTDIR}
[ -d "$shared/scenes" ] || { echo "lit_scenes.sh: $shared/scenes not found" >&2; exit 1; }
mkdir -p "$out/sponza" "$out/conference"

# quad NAME X0 X1 Y Z0 Z1: two triangles at height Y, wound so that their normal points down (-y).
quad() {
  local base=$1 x0=$2 x1=$3 y=$4 z0=$5 z1=$6
  printf 'v %s %s %s\nv %s %s %s\nv %s %s %s\nv %s %s %s\n' "$x0" "$y" "$z0" "$x1" "$y" "$z0" "$x1" "$y" "$z1" "$x0" "$y" "$z1"
  # (x0,z0) (x1,z1) (x0,z1) and (x0,z0) (x1,z0) (x1,z1): (v2 - v1) x (v3 - v1) = (0, -dx dz, 0).
  printf 'f %d %d %d\nf %d %d %d\n' $((base + 1)) $((base + 3)) $((base + 4)) $((base + 1)) $((base + 2)) $((base + 3))
}

src="$shared/scenes/dabrovic-sponza"
cp "$src/sponza.mtl" "$out/sponza/sponza.mtl"
printf '\nnewmtl shbake_sky_panel\nKd 0 0 0\nKe 8 8 8\n' >> "$out/sponza/sponza.mtl"
nv=$(grep -c '^v ' "$src/sponza.obj")
{ cat "$src/sponza.obj"; echo; echo "g shbake_sky_panel"; echo "usemtl shbake_sky_panel"; quad "$nv" -12 12 15.7 -3 3; } > "$out/sponza/sponza.obj"

src="$shared/scenes/conference"
printf 'newmtl shbake_default\nKd 0.5 0.5 0.5\n\nnewmtl shbake_ceiling_panel\nKd 0 0 0\nKe 20 20 20\n' > "$out/conference/conference.mtl"
nv=$(grep -c '^v ' "$src/conference.obj")
{ echo "mtllib conference.mtl"; echo "usemtl shbake_default"; cat "$src/conference.obj"; echo; echo "g shbake_ceiling_panel";
  echo "usemtl shbake_ceiling_panel"; quad "$nv" -200 200 640 -200 200; } > "$out/conference/conference.obj"
echo "lit_scenes.sh: wrote $out/sponza/sponza.obj and $out/conference/conference.obj"
