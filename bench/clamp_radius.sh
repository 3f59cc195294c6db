#!/usr/bin/env bash
# The default clamp radius, chosen by measurement: the built-in Cornell box's vertices (all of
# them, creases included) baked for the same time at clamp radii of 2, 5, 10 and 20% of the
# diagonal, several seeds each, against one long reference; the figure of merit 1/(relMSE T) of
# each (higher is better) at every checkpoint.
#
#   [RADII="0.02 0.05 0.1 0.2"] [REF_DIR=DIR] bash bench/clamp_radius.sh [SECONDS=60] [SEEDS=3] [REFERENCE_SECONDS=600]
#
# Two bakes run side by side, one thread each (these machines are shared: the ratios within a
# run are what counts). REF_DIR=DIR reuses DIR/ref-vertices.ply. Writes docs/bench-clamp-radius.md.
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-60}
SEEDS=${2:-3}
REF_T=${3:-600}
[ -x build/baker/shbake ] || bash scripts/build.sh
B=./build/baker/shbake
BOX=scenes/cornell-box/cornell-box.obj
POINTS=(--max-edge 100 --order 2)
read -r -a RADII <<< "${RADII:-0.02 0.05 0.1 0.2}"  # RADII="0.05 0.1" to measure fewer
REF_DIR=${REF_DIR:-$(mktemp -d)}
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
PY=/usr/bin/python3
REF_NOTE="a forward bake of the same vertices reused from REF_DIR"
if [ ! -f "$REF_DIR/ref-vertices.ply" ]; then
  REF_NOTE="a $REF_T s forward bake of the same vertices"
  echo "reference: $REF_T s, all threads, forward estimator (no kernel, so no clamp to favour)"
  $B $BOX --out "$REF_DIR/ref-vertices.ply" "${POINTS[@]}" --estimator forward --time "$REF_T" --seed 900 --quiet
fi
jobs_list=()
for s in $(seq 1 "$SEEDS"); do
  for r in "${RADII[@]}"; do jobs_list+=("$r:$s"); done
done
i=0
for job in "${jobs_list[@]}"; do
  r=${job%%:*}
  s=${job#*:}
  echo "radius $r, seed $s"
  $B $BOX --out "$W/r$r-s$s.ply" "${POINTS[@]}" --clamp-radius "$r" --time "$T" --threads 1 --seed "$s" \
     --reference "$REF_DIR/ref-vertices.ply" --report "$W/r$r-s$s.json" --quiet &
  i=$((i + 1))
  if ((i % 2 == 0)); then wait; fi
done
wait
{
  echo "# The clamp radius, measured on a whole scene"
  echo
  echo "Written by \`RADII=\"${RADII[*]}\" bash bench/clamp_radius.sh $T $SEEDS $REF_T\` on $(date -u +%Y-%m-%d), $(nproc) cores,"
  echo "$(lscpu | sed -n 's/^Model name: *//p'). Built-in Cornell box, every vertex (max-edge 100 mm, order 2), $T s"
  echo "per bake on one thread, two bakes at a time; reference: $REF_NOTE."
  echo "Figure of merit 1/(relMSE T), the relative MSE less the reference's own estimated share, at the checkpoint"
  echo "nearest each budget, mean and range over $SEEDS seeds (higher is better)."
  echo
  $PY - "$W" "$SEEDS" "${RADII[@]}" <<'PYEOF'
import json, sys
w, seeds, radii = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
T = max(c["seconds"] for r in radii for s in range(1, seeds + 1)
        for c in json.load(open(f"{w}/r{r}-s{s}.json"))["checkpoints"])
budgets = [T / 16, T / 4, T]
def at(run, b):  # the last checkpoint within the budget (checkpoints are sqrt(2) apart)
    cs = [c for c in run["checkpoints"] if c["seconds"] <= b * 1.05]
    return cs[-1] if cs else run["checkpoints"][0]
print("| radius (of diagonal) | compensation share | " + " | ".join(f"FoM, about {b:.0f} s" for b in budgets) + " | true error at the end |")
print("|---|---|" + "---|" * len(budgets) + "---|")
for r in radii:
    runs = [json.load(open(f"{w}/r{r}-s{s}.json")) for s in range(1, seeds + 1)]
    share = sum(x["compensation_share"] for x in runs) / len(runs)
    cells = []
    for b in budgets:
        # Less the reference's own estimated share of the relative MSE (docs/ERROR.md).
        f = [1.0 / ((c["rel_mse"] - c["reference_rel_mse"]) * c["seconds"]) for c in (at(x, b) for x in runs)]
        cells.append(f"{sum(f) / len(f):.0f} ({min(f):.0f}-{max(f):.0f})")
    last = [x["true_relative_error"] for x in runs]
    print(f"| {float(r):.0%} | {share:.1%} | " + " | ".join(cells) + f" | {sum(last) / len(last):.3%} |")
PYEOF
} > docs/bench-clamp-radius.md
cat docs/bench-clamp-radius.md
