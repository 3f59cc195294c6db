#!/usr/bin/env bash
# --max-edge auto against uniform --max-edge (docs/LEAVE-OUT.md, issue 18 item 3) at equal time.
# For each scene and camera, a long `shbake render` (the double local estimate from the camera,
# 640x360, with its per-pixel error) is the reference; each mesh is baked by the default local
# estimate for SECONDS in all (`--max-edge auto` for SECONDS less its refinement's time, measured by
# a bake of one path) and shown by shview at the same camera. Image relMSE is the screenshot's
# relative MSE against the reference less the reference's own noise (from its error image); mean
# ratio is the screenshot's brightness over the reference's. Pixels brighter than 5 (the sum of
# their channels) are left out: the light and its edge, which the render averages over the pixel
# and the viewer draws whole or not at all. Cases: the built-in Cornell box (its
# ceiling light) and, where ../shared is present, Dabrovic Sponza under sun and sky
# (scripts/bake-sponza.sh's lights). References are kept in WORK between runs. Writes
# docs/bench-refine.md and screenshots in docs/refine/. Uses build/; the viewer runs under
# xvfb-run with llvmpipe when there is no display.
# Usage: bash bench/refine.sh [SECONDS] [REFERENCE_SECONDS]   (defaults 60 and 300, per case)
#   environment: WORK (/tmp/shbake-refine)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-60}
ref_secs=${2:-300}
bake=build/baker/shbake
compare=build/bench/shbake_image_compare
shared=${SHBAKE_SHARED:-../shared}
work=${WORK:-/tmp/shbake-refine}
mkdir -p "$work" docs/refine
shot() { if [ -n "${DISPLAY:-}" ]; then build/viewer/shview "$@"; else LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a build/viewer/shview "$@"; fi; }
json() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$1"; }
md=docs/bench-refine.md
{
  echo "# --max-edge auto against uniform subdivision"
  echo
  echo "\`bash bench/refine.sh $secs $ref_secs\`, $(date -u +%Y-%m-%d), $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), order 2, seed 1."
  echo "Every image is shview's screenshot at 640x360 against a \`shbake render\` of the same camera; image relMSE is"
  echo "their relative MSE less the reference's own (from its error image), mean ratio the screenshot's brightness over the reference's;"
  echo "pixels brighter than 5 (the light and its edge, averaged over the pixel by the render, drawn whole or not by the viewer) are left out."
  echo
  echo "Each mesh baked by the default local estimate for ${secs} s in all (\`--max-edge auto\` for ${secs} s less its refinement's"
  echo "time), against a ${ref_secs} s render of the same camera."
  echo
} > "$md"

# measure REFERENCE IMAGE: "relMSE | mean ratio" for the table.
measure() {
  "$compare" "$1" "$2" --reference-error "${1%.exr}-err.exr" --skip-above 5 |
    /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print("%.4g | %.3f" % (d["rel_mse"] - d["reference_rel_mse"], d["mean_ratio"]))'
}

# run_case NAME SCENE CAMERA LIGHTS MESHES...
run_case() {
  local name=$1 scene=$2 cam=$3 lights=$4
  shift 4
  local what=$lights
  [ -n "$what" ] || what="its emitters"
  echo "== $name: reference render (${ref_secs} s, kept in $work)"
  # shellcheck disable=SC2086
  [ -f "$work/$name-ref.exr" ] || $bake render "$scene" $lights --camera "$cam" --size 640x360 --time "$ref_secs" --seed 7 \
    --out "$work/$name-ref.exr" --error-image "$work/$name-ref-err.exr" --no-preview --quiet
  {
    echo "## $name"
    echo
    echo "Camera \`$cam\`; lights: $what."
    echo
    echo "| --max-edge | triangles | vertices | refinement s | .ply bytes | paths in ${secs} s | estimated error (median, p95 point) | image relMSE | mean ratio |"
    echo "|---|---|---|---|---|---|---|---|---|"
  } >> "$md"
  for m in "$@"; do
    local tag=${m//[:.]/_} t=$secs
    if [[ $m == auto* ]]; then  # the refinement's time comes out of the budget: measured by a bake of one path
      # shellcheck disable=SC2086
      $bake bake "$scene" $lights --max-edge "$m" --paths 1 --threads 2 --out "$work/$name-dry.ply" --report "$work/$name-dry.json" --quiet
      t=$(json "$work/$name-dry.json" "max(1.0, $secs - d['refine']['seconds'])")
    fi
    echo "== $name: --max-edge $m, all the light (${t} s)"
    # shellcheck disable=SC2086
    $bake bake "$scene" $lights --max-edge "$m" --time "$t" --threads 2 --seed 1 --out "$work/$name-$tag.ply" \
      --report "$work/$name-$tag.json" --quiet
    shot "$work/$name-$tag.ply" --camera "$cam" --size 640x360 --screenshot "$work/$name-$tag.exr" --quiet > /dev/null
    shot "$work/$name-$tag.ply" --camera "$cam" --size 640x360 --screenshot "docs/refine/$name-$tag.png" --quiet > /dev/null
    local r=$work/$name-$tag.json
    echo "| $m | $(json "$r" 'd["triangles"]') | $(json "$r" 'd["sample_vertices"]') | $(json "$r" '"%.1f" % d["refine"]["seconds"] if "refine" in d else "-"') |" \
      "$(stat -c %s "$work/$name-$tag.ply") |" \
      "$(json "$r" 'd["paths"]') | $(json "$r" '"%.1f%% (%.1f%%, %.1f%%)" % (100 * d["estimated_relative_error"], 100 * d["point_relative_error_median"], 100 * d["point_relative_error_p95"])') |" \
      "$(measure "$work/$name-ref.exr" "$work/$name-$tag.exr") |" >> "$md"
  done
  echo >> "$md"
  echo "Screenshots: $(for m in "$@"; do t=${m//[:.]/_}; printf '[%s](refine/%s-%s.png) ' "$m" "$name" "$t"; done)" >> "$md"
  echo >> "$md"
}

run_case cornell-box scenes/cornell-box/cornell-box.obj 278,273,-800,278,273,0,0,1,0,39.3 "" 40 20 10 auto
sponza=$shared/scenes/dabrovic-sponza/sponza.obj
if [ -f "$sponza" ]; then
  run_case sponza "$sponza" -13,3,0,10,5,0,0,1,0,60 "--sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55" 1 0.5 auto
  # The sun's shadows of the colonnade on the floor, one strip per mesh, at twice the size.
  /usr/bin/python3 - docs/refine/sponza-shadows.png docs/refine/sponza-auto.png docs/refine/sponza-1.png docs/refine/sponza-0_5.png <<'PY'
import sys
from PIL import Image
out, shots = sys.argv[1], sys.argv[2:]
strip = (100, 240, 400, 360)
im = Image.new("RGB", (300, 120 * len(shots)))
for i, s in enumerate(shots):
    im.paste(Image.open(s).convert("RGB").crop(strip), (0, 120 * i))
im.resize((600, 240 * len(shots))).save(out)
PY
  echo "The colonnade's shadows on the floor, top to bottom auto, 1 and 0.5 (a strip of each screenshot at twice its size):" >> "$md"
  echo >> "$md"
  echo "![](refine/sponza-shadows.png)" >> "$md"
  echo >> "$md"
else
  echo "refine.sh: $sponza not found: Sponza left out" | tee -a "$md"
fi
echo "wrote $md"
