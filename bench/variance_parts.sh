#!/usr/bin/env bash
# Where the local estimate's variance is, and what a few levers do to it, on the built-in Cornell
# box's vertices (--max-edge 20, order 2, one thread per bake): issue 11's "measure before you
# choose". Writes docs/bench-variance-parts.md.
#
#   bash bench/variance_parts.sh [ROUNDS=4] [SECONDS=20]
#
# Part 1, at equal paths (2048 in batches of 32): the bake as it is, without its compensation
# gathers (--gathers 0, which drops the clamped near field: biased, for the split only), and with
# its light paths cut after one and two bounces as well (--max-depth 1, 2). Part 2, at equal time
# (SECONDS per bake): the defaults against settings the command line reaches (Russian roulette
# from a lower throughput, more or fewer gathers). Every setting bakes ROUNDS pairs of seeds, two
# bakes at once (one thread each), so that the machine's load is shared. Each row gives the bakes'
# own estimated errors (their means over the bakes: RMS, median and 95th percentile over lit point
# sides, docs/ERROR.md) and, from each pair's difference, the vertices' true relative MSE and
# median relative error (the difference of two independent bakes has twice one bake's variance;
# scripts/variance_parts.py), against the brightness of the first setting's bakes.
# WORK=DIR keeps the bakes; REUSE=1 WORK=DIR writes the page again from them without baking.
# Hand-written notes in docs/bench-variance-parts-notes.md are appended to the page.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${1:-4}
SECS=${2:-20}
[[ "$ROUNDS" =~ ^[1-9][0-9]*$ ]] || { echo "variance_parts.sh: ROUNDS must be a whole number of at least 1, not '$ROUNDS'" >&2; exit 2; }
[[ "$SECS" =~ ^[0-9]+([.][0-9]+)?$ ]] || { echo "variance_parts.sh: SECONDS must be a number, not '$SECS'" >&2; exit 2; }
WORK=${WORK:-$(mktemp -d)}
mkdir -p "$WORK"
[ -x build/baker/shbake ] || bash scripts/build.sh
B=./build/baker/shbake
S=scenes/cornell-box/cornell-box.obj
bake_pairs() {  # LABEL ARGS...: ROUNDS pairs, two at once
  local lab=$1; shift
  [ -z "${REUSE:-}" ] || return 0
  for k in $(seq 1 "$ROUNDS"); do
    local pids=()
    for s in 1 2; do
      "$B" bake "$S" --max-edge 20 --threads 1 --seed $((1000 + 2 * k + s)) --quiet "$@" \
        --out "$WORK/$lab-$k-$s.ply" --report "$WORK/$lab-$k-$s.json" &
      pids+=($!)
    done
    for p in "${pids[@]}"; do wait "$p" || { echo "variance_parts: a bake of $lab failed" >&2; exit 1; }; done
  done
  echo "variance_parts: $lab done" >&2
}
P="--paths 2048 --batch-paths 32"
bake_pairs full $P
bake_pairs no-gathers $P --gathers 0
bake_pairs depth-2 $P --gathers 0 --max-depth 2
bake_pairs depth-1 $P --gathers 0 --max-depth 1
bake_pairs defaults --time "$SECS"
bake_pairs rr-0.5 --time "$SECS" --rr-threshold 0.5
bake_pairs rr-0.25 --time "$SECS" --rr-threshold 0.25
bake_pairs gathers-0.125 --time "$SECS" --gathers 0.125
bake_pairs gathers-0.5 --time "$SECS" --gathers 0.5
page=docs/bench-variance-parts.md
tmp="$page.tmp-$$"
trap 'rm -f "$tmp"' EXIT
{
  echo "# Where the local estimate's variance is (issue 11)"
  echo
  echo "Written by \`bash bench/variance_parts.sh $ROUNDS $SECS\` on $(date -u +%Y-%m-%d) at commit $(git rev-parse --short HEAD),"
  echo "$(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'). The built-in Cornell box's vertices (\`--max-edge 20\`, order 2),"
  echo "one thread per bake, two bakes at once, $ROUNDS pairs of seeds per setting (the script's header says how each figure is made)."
  echo
  echo "## At equal paths (2048, in batches of 32)"
  echo
  /usr/bin/python3 scripts/variance_parts.py "$WORK" full no-gathers depth-2 depth-1
  echo
  echo "## At equal time ($SECS s per bake)"
  echo
  /usr/bin/python3 scripts/variance_parts.py "$WORK" defaults rr-0.5 rr-0.25 gathers-0.125 gathers-0.5
  if [ -f docs/bench-variance-parts-notes.md ]; then echo; cat docs/bench-variance-parts-notes.md; fi
} > "$tmp"
mv "$tmp" "$page"  # a table that fails leaves the old page whole
echo "wrote $page"
