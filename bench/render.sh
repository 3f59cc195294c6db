#!/usr/bin/env bash
# The figures and tables of docs/RENDER.md, from one run on this machine:
#   1. the seed's figs. 3-6 remade: one light path's image at multiplicity 1, 2 and 3 (the pure
#      local estimate: no clamp, no gathers, as the paper draws it), and the average of many paths,
#      on the built-in Cornell box and on Dabrovic Sponza lit through its roof (bench/lit_scenes.sh);
#   2. error against time, the double local estimate against path tracing from the eye at equal
#      time: McGuire's Cornell box against Mitsuba's front.exr, and the glossy box with a mirror wall
#      against a long path-traced reference (its own noise reported and subtracted);
#   3. the three-way comparison for one camera: shbake render, and shview's screenshots of bakes at
#      orders 2, 4 and 8 in vertex and volume mode, each against front.exr.
# Writes images and reports to OUTDIR (default docs/render) and the Markdown tables to stdout
# (docs/bench-render.md holds a run). Needs build/ (bash scripts/build.sh) and ../shared; the viewer
# runs under xvfb-run (Mesa llvmpipe here).
# Usage: bash bench/render.sh [OUTDIR] [SECONDS]   (SECONDS per timed render, default 60)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-docs/render}
secs=${2:-60}
shared=${SHBAKE_SHARED:-../shared}
shbake=build/baker/shbake
shview=build/viewer/shview
compare=build/bench/shbake_image_compare
[ -x "$shbake" ] && [ -x "$compare" ] || { echo "render.sh: build first (bash scripts/build.sh)" >&2; exit 1; }
[ -d "$shared/scenes" ] || { echo "render.sh: $shared/scenes not found" >&2; exit 1; }
mkdir -p "$out"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bash bench/lit_scenes.sh "$work/lit" >/dev/null
box=scenes/cornell-box/cornell-box.obj
box_cam=278,273,-800,278,273,0,0,1,0,39.3
sponza=$work/lit/sponza/sponza.obj
sponza_cam=-13,3,0,10,5,0,0,1,0,60
mcguire=$shared/scenes/cornell-box/CornellBox-Original.obj
mcguire_cam=0,1,3.5,0,1,0,0,1,0,40
front=$shared/reference/cornell-box/front.exr
# The glossy box: white walls Kd 0.45, Ks 0.25, Ns 20; the green wall a mirror (illum 3, Ks 0.8-0.9).
sed 's/mtllib cornell-box.mtl/mtllib glossy.mtl/' $box > "$work/glossy.obj"
printf 'newmtl white\nKd 0.45 0.45 0.45\nKs 0.25 0.25 0.25\nNs 20\nnewmtl green\nKd 0 0 0\nKs 0.8 0.9 0.8\nillum 3\nnewmtl red\nKd 0.63 0.065 0.05\nnewmtl light\nKd 0.78 0.78 0.78\nKe 17 12 4\n' > "$work/glossy.mtl"

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $(date -u +%Y-%m-%d); ${secs} s per timed render"
echo

# ---- 1. The seed's figs. 3-6 -------------------------------------------------------------------
echo "## One light path, by multiplicity, and the average (figs. 3-6)"
echo
echo "| scene | multiplicity 1 | multiplicity 2 | multiplicity 3 | average, ${secs} s |"
echo "|---|---|---|---|---|"
for entry in "box|$box|$box_cam|256x256|0" "sponza|$sponza|$sponza_cam|384x216|-1.5"; do
  IFS='|' read -r name scene cam size stops <<< "$entry"
  row="| $name |"
  for k in 1 2 3; do
    "$shbake" render "$scene" --camera "$cam" --size "$size" --paths 1 --seed 11 --multiplicity "$k" --clamp-radius 0 --gathers 0 \
      --exposure "$stops" --out "$work/$name-m$k.exr" --preview "$out/$name-path-m$k.png" --quiet
    row="$row ![]($(basename "$out")/$name-path-m$k.png) |"
  done
  "$shbake" render "$scene" --camera "$cam" --size "$size" --time "$secs" --exposure "$stops" --out "$work/$name-avg.exr" --preview "$out/$name-average.png" \
    --report "$out/$name-average.json" --quiet
  row="$row ![]($(basename "$out")/$name-average.png) |"
  echo "$row"
done
echo

# ---- 2. Error against time ----------------------------------------------------------------------
echo "## Error against time, double local against path tracing from the eye"
echo
"$shbake" render "$mcguire" --camera "$mcguire_cam" --size 256x256 --time "$secs" --reference "$front" --out "$work/mcguire-local.exr" \
  --preview "$out/mcguire-local.png" --report "$out/mcguire-local.json" --quiet
"$shbake" render "$mcguire" --camera "$mcguire_cam" --size 256x256 --time "$secs" --reference "$front" --estimator forward \
  --out "$work/mcguire-forward.exr" --error-image "$work/mcguire-forward-err.exr" --preview "$out/mcguire-forward.png" \
  --report "$out/mcguire-forward.json" --quiet
# front.exr's own noise (4096 samples per pixel): our path tracer's variance per sample carried over to
# its sample count, on the argument that two path tracers with NEE and MIS have about the same.
spp=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["paths"])' "$out/mcguire-forward.json")
front_own=$("$compare" "$front" "$front" --reference-error "$work/mcguire-forward-err.exr" --error-scale "$(/usr/bin/python3 -c "print($spp / 4096)")" |
  /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["reference_rel_mse"])')
# The glossy box's reference: path tracing for 5 times as long; its own noise is measured (--error-image).
"$shbake" render "$work/glossy.obj" --camera "$box_cam" --size 128x128 --time $((5 * secs)) --estimator forward --seed 99 \
  --out "$work/glossy-ref.exr" --error-image "$work/glossy-ref-err.exr" --preview "$out/glossy-reference.png" --quiet
for est in local forward; do
  "$shbake" render "$work/glossy.obj" --camera "$box_cam" --size 128x128 --time "$secs" --estimator $est --reference "$work/glossy-ref.exr" \
    --out "$work/glossy-$est.exr" --preview "$out/glossy-$est.png" --report "$out/glossy-$est.json" --quiet
done
own=$("$compare" "$work/glossy-ref.exr" "$work/glossy-ref.exr" --reference-error "$work/glossy-ref-err.exr" |
  /usr/bin/python3 -c 'import json,sys; print(json.load(sys.stdin)["reference_rel_mse"])')
echo "The references' own relative MSE, which the table subtracts: front.exr $front_own (our path tracer's variance per"
echo "sample over its 4096 samples), the glossy box's path-traced reference $own (from its own standard errors)."
echo
/usr/bin/python3 - "$out" "$own" "$front_own" <<'EOF'
import json, sys
out, own, front_own = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
print("| scene | estimator | paths | rays/s | estimated error | true relative MSE | less the reference's own | relMSE x seconds |")
print("|---|---|---|---|---|---|---|---|")
for scene, ref_own in (("mcguire", front_own), ("glossy", own)):
    for est in ("local", "forward"):
        r = json.load(open(f"{out}/{scene}-{est}.json"))
        net = r["rel_mse"] - ref_own
        unit = "light paths" if est == "local" else "samples/pixel"
        print(f"| {scene} | {est} | {r['paths']} {unit} | {r['rays_per_second']/1e6:.2f} M | {100*r['estimated_relative_error']:.2f}% | "
              f"{r['rel_mse']:.3g} | {net:.3g} | {net*r['seconds']:.3g} |")
EOF
echo
for scene in mcguire glossy; do
  /usr/bin/python3 scripts/error_plot.py --out "$out/$scene-error-vs-time.png" --title "$scene: double local against path tracing" \
    "double local=$out/$scene-local.json" "forward=$out/$scene-forward.json" > /dev/null
done
echo "![]($(basename "$out")/mcguire-error-vs-time.png) ![]($(basename "$out")/glossy-error-vs-time.png)"
echo

# ---- 3. What the view-independent representation costs ------------------------------------------
echo "## The three-way comparison: render, baked and viewed, reference"
echo
echo "McGuire's box, the reference camera, 256x256; each against front.exr (the light's own pixels left out)."
echo
echo "| image | how | relative MSE | mean relative difference |"
echo "|---|---|---|---|"
row() { echo "| $1 | $2 | $(echo "$3" | /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); print("%.4g | %.4f" % (d["rel_mse"], d["mean_relative_difference"]))') |"; }
row "shbake render" "double local, ${secs} s" "$("$compare" "$front" "$work/mcguire-local.exr" --skip-above 3)"
row "shbake render" "path tracing, ${secs} s" "$("$compare" "$front" "$work/mcguire-forward.exr" --skip-above 3)"
if [ -x "$shview" ] && command -v xvfb-run >/dev/null; then
  for order in 2 4 8; do
    "$shbake" "$mcguire" --out "$work/v$order.ply" --max-edge 0.1 --order "$order" --time "$secs" --quiet
    "$shbake" "$mcguire" --out "$work/p$order.vdb" --voxel 0.1 --order "$order" --time "$secs" --quiet
    LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a "$shview" "$work/v$order.ply" --camera "$mcguire_cam" --size 256x256 --screenshot "$work/v$order.exr" --quiet >/dev/null
    LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a "$shview" "$work/p$order.vdb" --scene "$mcguire" --camera "$mcguire_cam" --size 256x256 \
      --screenshot "$work/p$order.exr" --quiet >/dev/null
    LIBGL_ALWAYS_SOFTWARE=1 xvfb-run -a "$shview" "$work/p$order.vdb" --scene "$mcguire" --camera "$mcguire_cam" --size 256x256 \
      --screenshot "$out/mcguire-volume-$order.png" --quiet >/dev/null
    row "shview, vertex mode" "order $order, --max-edge 0.1, ${secs} s bake" "$("$compare" "$front" "$work/v$order.exr" --skip-above 3)"
    row "shview, volume mode" "order $order, --voxel 0.1, ${secs} s bake" "$("$compare" "$front" "$work/p$order.exr" --skip-above 3)"
  done
else
  echo "(shview or xvfb-run not found: the viewer's rows are left out)"
fi
