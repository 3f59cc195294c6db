#!/usr/bin/env bash
# The corner singularity, measured: on the Cornell box's crease vertices, the default remedy (clamp
# plus Kollig-Keller compensation), the clamp alone and the unclamped estimator, at growing path
# counts, against a long forward bake (which samples directions, so it has no 1/d^2 kernel).
#
#   bash bench/singularity.sh [REFERENCE_SECONDS=300]
#
# Writes docs/bench-singularity.md (the table comes from bench/singularity.py).
set -euo pipefail
cd "$(dirname "$0")/.."
REF_T=${1:-300}
[ -x build/baker/shbake ] || bash scripts/build.sh
B=./build/baker/shbake
BOX=scenes/cornell-box/cornell-box.obj
W=${WORK_DIR:-$(mktemp -d)}  # WORK_DIR=DIR reuses the bakes already there
POINTS=(--max-edge 100 --order 2)
[ -f "$W/ref.ply" ] || $B $BOX --out "$W/ref.ply" "${POINTS[@]}" --estimator forward --time "$REF_T" --seed 500 --report "$W/ref.json" --quiet
runs=()
for n in 5000 20000 80000; do
  for cfg in "default:" "clamp-alone:--gathers 0" "unclamped:--clamp-radius 0"; do
    name=${cfg%%:*}
    args=${cfg#*:}
    # shellcheck disable=SC2086
    [ -f "$W/$name-$n.json" ] || $B $BOX --out "$W/$name-$n.ply" "${POINTS[@]}" --paths $n --seed 7 $args --report "$W/$name-$n.json" --quiet
    runs+=("$name $n=$W/$name-$n.ply:$W/$name-$n.json")
  done
done
# The clamp radius (fraction of the diagonal), at one budget.
for r in 0.02 0.05 0.1 0.2; do
  [ -f "$W/radius-$r.json" ] || $B $BOX --out "$W/radius-$r.ply" "${POINTS[@]}" --paths 40000 --seed 7 --clamp-radius $r \
     --report "$W/radius-$r.json" --quiet
  runs+=("radius $r, 40000=$W/radius-$r.ply:$W/radius-$r.json")
done
{
  echo "# The corner singularity: remedies compared on the Cornell box's crease vertices"
  echo
  echo "Written by \`bash bench/singularity.sh $REF_T\` on $(date -u +%Y-%m-%d), $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')."
  echo "Cornell box (built in), max-edge 100 mm; reference: a $REF_T s forward bake of the same vertices."
  echo "default: kernel clamped at 5% of the diagonal, compensated by gathers; clamp-alone: --gathers 0;"
  echo "unclamped: --clamp-radius 0."
  echo
  /usr/bin/python3 bench/singularity.py "$W/ref.ply" "${runs[@]}"
} > docs/bench-singularity.md
echo "wrote docs/bench-singularity.md"
