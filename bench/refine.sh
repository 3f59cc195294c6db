#!/usr/bin/env bash
# --max-edge auto against uniform --max-edge (docs/LEAVE-OUT.md, issue 18 item 3). For each scene,
# one camera: a long `shbake render` of it is the reference image (the double local estimate from
# the camera, with its own per-pixel error); each mesh is baked for the same time and shown by
# shview at the same camera, and the screenshot's relative MSE against the reference (less the
# reference's own noise) says how close the baked-then-viewed image is. Cases: the built-in
# Cornell box (its ceiling light) and, where ../shared is present, Dabrovic Sponza under sun and
# sky (scripts/bake-sponza.sh's lights). Writes docs/bench-refine.md and screenshots in
# docs/refine/. Uses build/; the viewer runs under xvfb-run with llvmpipe when there is no display.
# Usage: bash bench/refine.sh [SECONDS] [REFERENCE_SECONDS]   (defaults 60 and 300, per case)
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
  echo "\`bash bench/refine.sh $secs $ref_secs\`, $(date -u +%Y-%m-%d), $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs))."
  echo "Each mesh baked for ${secs} s in all (order 2, 2 threads, seed 1; \`--max-edge auto\` bakes for ${secs} s less its refinement's time), shown by"
  echo "shview at the camera below (640x360) and compared with a ${ref_secs} s \`shbake render\` of the same camera:"
  echo "image relMSE is the screenshot's relative MSE against it less the reference's own (from its error image)."
  echo
} > "$md"

# run_case NAME SCENE CAMERA LIGHTS MESHES...: one reference render, then each --max-edge setting.
run_case() {
  local name=$1 scene=$2 cam=$3 lights=$4
  shift 4
  echo "== $name: reference render (${ref_secs} s)"
  # shellcheck disable=SC2086
  [ -f "$work/$name-ref.exr" ] || $bake render "$scene" $lights --camera "$cam" --size 640x360 --time "$ref_secs" --seed 7 \
    --out "$work/$name-ref.exr" --error-image "$work/$name-ref-err.exr" --no-preview --quiet
  {
    echo "## $name"
    echo
    local what=$lights
    [ -n "$what" ] || what="its emitters"
    echo "Camera \`$cam\`; lights: $what."
    echo
    echo "| --max-edge | triangles | vertices | refinement s | paths in ${secs} s | estimated error (median, p95 point) | .ply bytes | image relMSE |"
    echo "|---|---|---|---|---|---|---|---|"
  } >> "$md"
  for m in "$@"; do
    echo "== $name: --max-edge $m (${secs} s)"
    local tag=${m//[:.]/_} t=$secs
    if [[ $m == auto* ]]; then  # the refinement's time comes out of the budget: measured by a bake of one path
      # shellcheck disable=SC2086
      $bake bake "$scene" $lights --max-edge "$m" --paths 1 --threads 2 --out "$work/$name-dry.ply" --report "$work/$name-dry.json" --quiet
      t=$(json "$work/$name-dry.json" "max(1.0, $secs - d['refine']['seconds'])")
    fi
    # shellcheck disable=SC2086
    $bake bake "$scene" $lights --max-edge "$m" --time "$t" --threads 2 --seed 1 --out "$work/$name-$tag.ply" \
      --report "$work/$name-$tag.json" --quiet
    shot "$work/$name-$tag.ply" --camera "$cam" --size 640x360 --screenshot "$work/$name-$tag.exr" --quiet > /dev/null
    shot "$work/$name-$tag.ply" --camera "$cam" --size 640x360 --screenshot "docs/refine/$name-$tag.png" --quiet > /dev/null
    local c r
    c=$("$compare" "$work/$name-ref.exr" "$work/$name-$tag.exr" --reference-error "$work/$name-ref-err.exr" --skip-above 30)
    r=$work/$name-$tag.json
    echo "| $m | $(json "$r" 'd["triangles"]') | $(json "$r" 'd["sample_vertices"]') | $(json "$r" '"%.1f" % d["refine"]["seconds"] if "refine" in d else "-"') |" \
      "$(json "$r" 'd["paths"]') | $(json "$r" '"%.1f%% (%.1f%%, %.1f%%)" % (100 * d["estimated_relative_error"], 100 * d["point_relative_error_median"], 100 * d["point_relative_error_p95"])') | $(stat -c %s "$work/$name-$tag.ply") |" \
      "$(echo "$c" | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print("%.4g" % (d["rel_mse"] - d["reference_rel_mse"]))') |" >> "$md"
  done
  echo >> "$md"
  echo "Screenshots: $(for m in "$@"; do t=${m//[:.]/_}; printf '[%s](refine/%s-%s.png) ' "$m" "$name" "$t"; done)" >> "$md"
  echo >> "$md"
}

run_case cornell-box scenes/cornell-box/cornell-box.obj 278,273,-800,278,273,0,0,1,0,39.3 "" 40 20 10 auto
sponza=$shared/scenes/dabrovic-sponza/sponza.obj
if [ -f "$sponza" ]; then
  run_case sponza "$sponza" -13,3,0,10,5,0,0,1,0,60 "--sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55" 1 0.5 auto
else
  echo "refine.sh: $sponza not found: Sponza left out" | tee -a "$md"
fi
echo "wrote $md"
