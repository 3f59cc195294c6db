#!/usr/bin/env bash
# What leaving out bands saves and costs (docs/LEAVE-OUT.md, issue 18 item 1). Each case is baked
# twice from the same seed and paths: the uniform files of before (--bands all --ply-layout dense)
# and the defaults (--bands significant, sparse PLY). Since the light paths are the same, the two
# differ only by the rule, and the error each has is measured against one long reference bake
# (--bands all, another seed) from the files. Cases: the built-in Cornell box with its back wall
# made Phong (Kd 0.35, Ks 0.35, Ns 50) at orders 2 and 4, --max-edge 20 --voxel 50 (the efficiency
# issue's settings); Dabrovic Sponza from ../shared under sun and sky (scripts/bake-sponza.sh's
# lights), order 2, --max-edge 1 --voxel 1, where ../shared is present. Then, for the box at order
# 2 and for Sponza, every part at once (refinement, probe levels, bands) at the uniform bake's
# 95th-percentile error, and the box with converged points stopping. Writes
# docs/bench-leave-out.md. Uses build/.
# Usage: bash bench/leave_out.sh [OUTDIR]   (default /tmp/shbake-leave-out)
#   environment: BOX_PATHS (1500), BOX_REF_PATHS (12000), SPONZA_PATHS (600), SPONZA_REF_PATHS (4800),
#   EVERY_REFINE and SPONZA_EVERY_REFINE (the refinements tried, comma-separated), STOP_TARGETS
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/shbake-leave-out}
mkdir -p "$out"
bake=build/baker/shbake
shared=${SHBAKE_SHARED:-../shared}
sed '/^g back_wall$/i usemtl glossy' scenes/cornell-box/cornell-box.obj | sed 's/mtllib cornell-box.mtl/mtllib phong-wall.mtl/' > "$out/phong-wall.obj"
{ cat scenes/cornell-box/cornell-box.mtl; printf '\nnewmtl glossy\nKd 0.35 0.35 0.35\nKs 0.35 0.35 0.35\nNs 50\n'; } > "$out/phong-wall.mtl"
: > "$out/cases.txt"

source bench/leave_out_lib.sh  # reference, timed, judge, next_paths, every_part

# run_case NAME SCENE PATHS REF_PATHS ARGS...: the reference (kept between runs), the uniform and
# the leave-out bakes, and each one's per-point errors against the reference.
run_case() {
  local name=$1 scene=$2 paths=$3 ref_paths=$4
  shift 4
  echo "== $name: reference ($ref_paths paths), uniform and leave-out ($paths paths each)"
  reference "$name" "$scene" "$ref_paths" "$@"
  $bake "$scene" --out "$out/$name-uniform.ply" --out "$out/$name-uniform.vdb" --paths "$paths" --seed 7 \
    --bands all --ply-layout dense --quiet --report "$out/$name-uniform.json" "$@"
  $bake "$scene" --out "$out/$name-leave-out.ply" --out "$out/$name-leave-out.vdb" --paths "$paths" --seed 7 \
    --quiet --report "$out/$name-leave-out.json" "$@"
  for run in uniform leave-out; do
    /usr/bin/python3 scripts/point_errors.py "$out/$name-ref.ply" "$out/$name-$run.ply" --json > "$out/$name-$run.vertex-error.json"
    /usr/bin/python3 scripts/probe_errors.py "$out/$name-ref.vdb" "$out/$name-$run.vdb" --json > "$out/$name-$run.probe-error.json"
  done
  echo "$name $paths $ref_paths $*" >> "$out/cases.txt"
}

for L in 2 4; do
  run_case "box-order-$L" "$out/phong-wall.obj" "${BOX_PATHS:-1500}" "${BOX_REF_PATHS:-12000}" --order "$L" --max-edge 20 --voxel 50
done

# Every part at once (bench/leave_out_lib.sh says how each bake is run and judged).
: > "$out/every.txt"
every_part box-order-2 "$out/phong-wall.obj" "${BOX_PATHS:-1500}" 20 \
  "${EVERY_REFINE:-auto,auto:70,auto:70 --refine-samples 128 --refine-gathers 64}" --order 2 --voxel 50

# Converged points stop (--point-target-error, issue 18 item 2): the box at order 2, from the same
# seed and paths as above, without stops (target 0) and at each target, one after another so that
# their seconds compare; errors against box-order-2's reference.
: > "$out/stops.txt"
for T in ${STOP_TARGETS:-0 0.04 0.06 0.1}; do
  echo "== box-order-2, --point-target-error $T"
  stop_args=()
  [ "$T" = 0 ] || stop_args=(--point-target-error "$T")
  $bake "$out/phong-wall.obj" --out "$out/stops-$T.ply" --out "$out/stops-$T.vdb" --paths "${BOX_PATHS:-1500}" --seed 7 --quiet \
    --report "$out/stops-$T.json" --order 2 --max-edge 20 --voxel 50 "${stop_args[@]}"
  /usr/bin/python3 scripts/point_errors.py "$out/box-order-2-ref.ply" "$out/stops-$T.ply" --json > "$out/stops-$T.vertex-error.json"
  /usr/bin/python3 scripts/probe_errors.py "$out/box-order-2-ref.vdb" "$out/stops-$T.vdb" --json > "$out/stops-$T.probe-error.json"
  echo "$T" >> "$out/stops.txt"
done
sponza=$shared/scenes/dabrovic-sponza/sponza.obj
if [ -f "$sponza" ]; then
  run_case sponza "$sponza" "${SPONZA_PATHS:-600}" "${SPONZA_REF_PATHS:-4800}" --order 2 --max-edge 1 --voxel 1 \
    --sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55
  every_part sponza "$sponza" "${SPONZA_PATHS:-600}" 1 "${SPONZA_EVERY_REFINE:-auto,auto:2.2:0.55}" --order 2 --voxel 1 \
    --sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55
else
  echo "leave_out.sh: $sponza not found: Sponza left out"
fi

/usr/bin/python3 scripts/leave_out_report.py "$out" > docs/bench-leave-out.md
echo "wrote docs/bench-leave-out.md"
