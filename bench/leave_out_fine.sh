#!/usr/bin/env bash
# Every part of docs/LEAVE-OUT.md at once against a finer uniform bake: Dabrovic Sponza from
# ../shared under sun and sky, order 2, --voxel 1, uniform --max-edge 0.5 (the efficiency issue's
# Sponza setting; bench/leave_out.sh's uniform bake has 1). The reference is baked at 0.5 too, so
# every bake is judged at the 0.5 m mesh's vertices: the uniform bake at its own vertices, the
# refined ones between theirs (point_errors.py --interpolate), which leans toward the uniform bake.
# The bakes and their judging are bench/leave_out_lib.sh's every_part, as in bench/leave_out.sh.
# Writes docs/bench-leave-out-fine.md. Uses build/.
# Usage: bash bench/leave_out_fine.sh [OUTDIR]   (default /tmp/shbake-leave-out-fine; its reference is kept)
#   environment: PATHS (600), REF_PATHS (2400), REFINE (the refinements tried, comma-separated: auto)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/shbake-leave-out-fine}
mkdir -p "$out"
bake=build/baker/shbake
[ -x "$bake" ] || bash scripts/build.sh
sponza=${SHBAKE_SHARED:-../shared}/scenes/dabrovic-sponza/sponza.obj
if [ ! -f "$sponza" ]; then
  echo "leave_out_fine.sh: $sponza not found: nothing to do"
  exit 0
fi
lights=(--sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55)
source bench/leave_out_lib.sh
echo "== sponza-fine: reference (${REF_PATHS:-2400} paths at --max-edge 0.5, kept between runs)"
reference sponza-fine "$sponza" "${REF_PATHS:-2400}" --order 2 --max-edge 0.5 --voxel 1 "${lights[@]}"
: > "$out/every.txt"
every_part sponza-fine "$sponza" "${PATHS:-600}" 0.5 "${REFINE:-auto}" --order 2 --voxel 1 "${lights[@]}"
{
  /usr/bin/python3 scripts/leave_out_report.py "$out" "Every part at once against a uniform --max-edge 0.5 (bench/leave_out_fine.sh)"
  /usr/bin/python3 - "$out" <<'PY'
import json, os, sys
r = json.load(open(os.path.join(sys.argv[1], "sponza-fine-ref.json")))
print(f"\nThe reference: {r['paths']:,} paths (seed 1001) at `--max-edge 0.5 --voxel 1`, {r['sample_vertices']:,} sample vertices, "
      f"{r['seconds']:.0f} s; its estimated error {100 * r['vertex_estimated_relative_error']:.1f}% on the vertices and "
      f"{100 * r['probes']['estimated_relative_error']:.1f}% on the probes (RMS over points), which every row's errors include alike.")
PY
} > docs/bench-leave-out-fine.md
echo "wrote docs/bench-leave-out-fine.md"
