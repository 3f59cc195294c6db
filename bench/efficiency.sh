#!/usr/bin/env bash
# Efficiency of the local estimate against per-point path tracing (--estimator forward), side by
# side in one run, on the built-in Cornell box and on two real scenes of ../shared (lit by
# bench/lit_scenes.sh; Sponza also as it is, under the sun and sky of bench/gather_rate.sh): true relative MSE of vertices and probes against a long reference bake,
# less the reference's own share; figure of merit; the ratio at equal time. Then the bake's ray rate
# against Embree's bare rate (bench/ray_rate.cpp), and the cost of a light path against the number
# of points and of triangles. Writes docs/PERFORMANCE.md from its sections, each kept in
# docs/efficiency/SECTION.md with its own date and commit (SECTIONS="estimators rays scaling" picks
# which to run; the others are kept from their last run), and the reports and plots to docs/efficiency/.
# SECTIONS=anchor (not run by default: it makes a venv with Mitsuba 3 from PyPI) writes the outside
# anchor, the probes against per-probe path tracing in Mitsuba 3 (bench/mitsuba_anchor.sh), for
# ANCHOR_BUDGETS (default "30 120 480") seconds.
#
#   bash bench/efficiency.sh [BUDGETS="30 120"] [REFERENCE_SECONDS=600]
#
# Every budget is a pair of bakes of its own (a longer bake's early checkpoints would overstate the
# share its pilots take).
# SPONZA_POINTS="--voxel 2" bakes Sponza's points coarser than the issue's --max-edge 0.5 --voxel 1.
# WORK=DIR keeps the references (DIR/SCENE/ref.*) for a rerun. ONLY="cornell sponza conference sunsky" picks scenes (those needing ../shared are skipped without it);
# SUNSKY_POINTS (default "--max-edge 1 --voxel 1", bench/gather_rate.sh's) sets the sunlit Sponza's points.
# with KEEP=1 the estimators table keeps the other scenes' rows from the reports of their last run (KEPT_FROM says which, in words).
# Both estimators run at once with one thread each, so they share the machine's load; the reference
# runs alone on every core, with its own seed.
set -euo pipefail
cd "$(dirname "$0")/.."
BUDGETS=${1:-30 120}
REF_T=${2:-600}
OUT=docs/efficiency
WORK=${WORK:-$(mktemp -d)}
mkdir -p "$OUT"
[ -x build/baker/shbake ] && [ -x build/bench/shbake_ray_rate ] || bash scripts/build.sh
SECTIONS=${SECTIONS:-estimators rays scaling}
RAY_T=${RAY_T:-20}        # seconds of each bake of the ray-rate section
SCALE_T=${SCALE_T:-20}    # seconds of each bake of the scaling section
stamp() {  # the line that dates a section
  echo "Written by \`${SPONZA_POINTS:+SPONZA_POINTS=\"$SPONZA_POINTS\" }SECTIONS=$1 bash bench/efficiency.sh${2:+ $2}\` on $(date -u +%Y-%m-%d) at commit $(git rev-parse --short HEAD),"
  echo "$(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')."
}
has() { [[ " $SECTIONS " == *" $1 "* ]]; }
B=./build/baker/shbake
PY=/usr/bin/python3
ONLY=${ONLY:-cornell sponza conference sunsky}
SCENES="cornell sponza conference sunsky"  # the order of the tables
SUN=(--sun 0.35,1,0.25,6,5.6,5 --sky 0.25,0.35,0.55)  # bench/gather_rate.sh's
if [ -d ../shared/scenes ]; then bash bench/lit_scenes.sh "$WORK/lit" >/dev/null; fi

scene_args() {  # name -> scene file and point settings
  case $1 in
    cornell) echo "scenes/cornell-box/cornell-box.obj --max-edge 20 --voxel 50 --order 2" ;;
    sponza) echo "$WORK/lit/sponza/sponza.obj ${SPONZA_POINTS:---max-edge 0.5 --voxel 1} --order 2" ;;
    conference) echo "$WORK/lit/conference/conference.obj --order 2" ;;
    sunsky) echo "${SHBAKE_SHARED:-../shared}/scenes/dabrovic-sponza/sponza.obj ${SUNSKY_POINTS:---max-edge 1 --voxel 1} --order 2 ${SUN[*]}" ;;
  esac
}

estimators() {
  specs=()  # scene:budget:local report:forward report
  for name in $ONLY; do
    if [ "$name" != cornell ] && [ ! -d "$WORK/lit" ]; then echo "$name: ../shared/scenes absent, skipped"; continue; fi
    read -r -a args <<<"$(scene_args "$name")"
    d="$WORK/$name"
    mkdir -p "$d"
    if [ -f "$d/ref.ply" ] && [ -f "$d/ref.vdb" ] && [ -f "$OUT/$name-reference.json" ]; then
      echo "$name: reusing the reference in $d (WORK=$WORK)"
    else
      echo "$name: reference, $REF_T s on every core"
      $B "${args[@]}" --out "$d/ref.ply" --out "$d/ref.vdb" --time "$REF_T" --seed 1000 --report "$OUT/$name-reference.json" --quiet
    fi
    for b in $BUDGETS; do
      echo "$name: local and forward, $b s each, one thread each, side by side"
      for e in local forward; do
        $B "${args[@]}" --out "$d/$e-$b.ply" --out "$d/$e-$b.vdb" --estimator $e --time "$b" --threads 1 --seed 7 \
           --reference "$d/ref.ply" --reference "$d/ref.vdb" --report "$OUT/$name-$e-$b.json" --quiet &
      done
      wait
      specs+=("$name:$b:$OUT/$name-local-$b.json:$OUT/$name-forward-$b.json")
    done
  done
  # KEEP=1: the rows of the scenes not run this time, from their last run's reports in $OUT (each
  # row's two estimators still ran side by side, in that run).
  kept=()
  if [ "${KEEP:-0}" = 1 ]; then
    for name in $SCENES; do
      [[ " $ONLY " == *" $name "* ]] && continue
      for b in $BUDGETS; do
        if [ -f "$OUT/$name-local-$b.json" ] && [ -f "$OUT/$name-forward-$b.json" ]; then
          specs+=("$name:$b:$OUT/$name-local-$b.json:$OUT/$name-forward-$b.json")
          [[ " ${kept[*]} " == *" $name "* ]] || kept+=("$name")
        fi
      done
    done
    ordered=()
    for name in $SCENES; do
      for sp in "${specs[@]}"; do if [ "${sp%%:*}" = "$name" ]; then ordered+=("$sp"); fi; done
    done
    specs=("${ordered[@]}")
  fi
  {
    echo "## Error at equal time"
    echo
    stamp estimators "\"$BUDGETS\" $REF_T"
    echo "Each estimator ran with one thread while the other ran;"
    echo "relMSE is the true relative MSE against the reference less the reference's own estimated share."
    [ ${#kept[@]} = 0 ] || echo "The rows of ${kept[*]} are kept from the section's run before (KEEP=1, ONLY=\"$ONLY\"): ${KEPT_FROM:-see their reports in docs/efficiency/}."
    echo
    $PY scripts/efficiency_table.py --plot-dir "$OUT" "${specs[@]}"
    echo
    echo "| scene (budget) | estimator | paths | seconds | shadow rays | gather rays | rays/s | light paths | connection roulette | clamp radius |"
    echo "|---|---|---|---|---|---|---|---|---|---|"
    for s in "${specs[@]}"; do
      IFS=: read -r name b lp fp <<<"$s"
      for f in "$lp" "$fp"; do
        $PY -c "import json,sys; r=json.load(open(sys.argv[1])); print(f\"| {sys.argv[2]} ({sys.argv[3]} s) | {r['estimator']} | {r['paths']:,} | {r['seconds']:.0f} | {r['shadow_rays']:.3g} | {r['gather_rays']:.3g} | {r['rays_per_second']:.3g} | {r.get('light_paths','')} | {r.get('connection_roulette',0)} | {r['clamp_radius']:.3g} |\")" "$f" "$name" "$b"
      done
    done
    echo
    cat "$OUT/estimators-notes.md" 2>/dev/null || true
    echo
    echo "Error against time, per scene (vertices blue, probes orange; local solid, forward faded):"
    echo
    for name in $(printf '%s\n' "${specs[@]}" | cut -d: -f1 | uniq); do echo "![$name](efficiency/$name.png)"; done
  } > "$OUT/estimators.md"
}

max_edge_of() {  # the --max-edge value among a scene's arguments (0: as loaded)
  local prev="" a
  for a in "$@"; do [ "$prev" = --max-edge ] && { echo "$a"; return; }; prev=$a; done
  echo 0
}

rays() {  # the bakes' ray rate against bench/ray_rate.cpp's bare Embree loops, on one thread and on all, alone
  local specs=() name args d me th
  for name in $ONLY; do
    if [ "$name" != cornell ] && [ ! -d "$WORK/lit" ]; then echo "$name: ../shared/scenes absent, skipped"; continue; fi
    read -r -a args <<<"$(scene_args "$name")"
    d="$WORK/$name"
    mkdir -p "$d"
    me=$(max_edge_of "${args[@]}")
    for th in 1 "$(nproc)"; do
      echo "$name: ray rates on $th threads: bare Embree, then local and forward ($RAY_T s each), then bare Embree again"
      build/bench/shbake_ray_rate "${args[0]}" --max-edge "$me" --threads "$th" --seconds 2 > "$OUT/$name-bare-1-t$th.json"
      for e in local forward; do
        $B "${args[@]}" --out "$d/rays-$e.ply" --out "$d/rays-$e.vdb" --estimator $e --time "$RAY_T" --threads "$th" --seed 7 \
           --report "$OUT/$name-rays-$e-t$th.json" --quiet
      done
      build/bench/shbake_ray_rate "${args[0]}" --max-edge "$me" --threads "$th" --seconds 2 > "$OUT/$name-bare-2-t$th.json"
      specs+=("$name, $th thread$([ "$th" = 1 ] || echo s):$OUT/$name-bare-1-t$th.json:$OUT/$name-bare-2-t$th.json:$OUT/$name-rays-local-t$th.json:$OUT/$name-rays-forward-t$th.json")
      [ "$(nproc)" = 1 ] && break
    done
  done
  {
    echo "## Ray rate against a bare Embree loop"
    echo
    stamp rays
    echo "Each program ran alone, on one thread and then on every core. The bare loops (\`build/bench/shbake_ray_rate SCENE --max-edge E --threads T\`,"
    echo "bench/ray_rate.cpp) trace rays drawn in advance on the bake's own triangles and Embree settings, and do"
    echo "nothing else; they ran before and after the bakes (both figures shown). Each bake's rays (its pilots'"
    echo "included) are priced at the bare rate of their kind (scripts/efficiency_rays.py says which), and the share"
    echo "is that time over the bake's: the issue's goal is 80%."
    echo
    $PY scripts/efficiency_rays.py rays "${specs[@]}"
    echo
    cat "$OUT/rays-notes.md" 2>/dev/null || true
  } > "$OUT/rays.md"
}

scaling() {  # seconds per light path, rays per path and peak memory, against points and triangles
  local rows=() v name args label f
  run_one() {  # label, report, bake arguments...: one bake under /usr/bin/time
    local label=$1 report=$2
    shift 2
    echo "scaling: $label"
    /usr/bin/time -f %M -o "$report.rss" $B "$@" --time "$SCALE_T" --threads 1 --seed 7 --report "$report" --quiet
    rows+=("$label:$report:$(tail -n 1 "$report.rss")")
  }
  for v in 58 25.6 11.7; do
    run_one "cornell, probes at --voxel $v" "$OUT/scale-cornell-voxel-$v.json" scenes/cornell-box/cornell-box.obj --out "$WORK/scale.vdb" --voxel "$v" --order 2
  done
  for name in $ONLY; do
    if [ "$name" != cornell ] && [ ! -d "$WORK/lit" ]; then continue; fi
    read -r -a args <<<"$(scene_args "$name")"
    f=${args[0]}
    label=$name
    [ "$name" = cornell ] && label="cornell --max-edge 20"
    run_one "$label, probes at the default --voxel" "$OUT/scale-$name-probes.json" "$f" $([ "$name" = cornell ] && echo --max-edge 20) --out "$WORK/scale.vdb" --order 2
    run_one "$label, vertices" "$OUT/scale-$name-vertices.json" "$f" $([ "$name" = cornell ] && echo --max-edge 20) --out "$WORK/scale.ply" --order 2
  done
  {
    echo "## Cost against points and triangles"
    echo
    stamp scaling
    echo "Each bake ran alone, on one thread, for $SCALE_T s, order 2, local estimator with its defaults; Sponza and"
    echo "the conference room as loaded, lit by bench/lit_scenes.sh. Seconds per path count the pilots' paths and"
    echo "time; peak memory is the process's peak resident set (\`/usr/bin/time -f %M\`)."
    echo
    $PY scripts/efficiency_rays.py scaling "${rows[@]}"
    echo
    cat "$OUT/scaling-notes.md" 2>/dev/null || true
  } > "$OUT/scaling.md"
}

anchor() {  # issue 11's outside anchor: the probes of McGuire's box against Mitsuba 3 per probe (bench/mitsuba_anchor.sh)
  local shared=${SHBAKE_SHARED:-../shared}
  if [ ! -f "$shared/reference/cornell-box/reference.json" ]; then
    echo "efficiency.sh: the anchor needs $shared/reference/cornell-box; skipped" >&2
    return
  fi
  local budgets=${ANCHOR_BUDGETS:-30 120 480}
  # shellcheck disable=SC2086  # the budgets are words
  bash bench/mitsuba_anchor.sh "$WORK/anchor" $budgets > "$WORK/anchor.out"
  {
    echo "## Against Mitsuba 3, per probe (the outside anchor)"
    echo
    stamp anchor
    echo "McGuire's Cornell box from \`../shared\` at \`--voxel 0.1 --order 2\`, each bake on every core for"
    echo "ANCHOR_BUDGETS=\"$budgets\" seconds. Per-probe path tracing in Mitsuba 3 (llvm_ad_rgb, every core; its version as printed below) gets, at"
    echo "each of the six probes of \`../shared/reference/cornell-box\`, as many paths as its own rate buys in the"
    echo "bake's seconds per probe: one path per direction, stratified in equal-area cells as a cube map's pixels"
    echo "are, projected onto SH; both sides against a finer Mitsuba reference at those points (bench/mitsuba_anchor.py"
    echo "gives the method). relMSE: bands 0-2, the mean over the six probes (and 16 sets for Mitsuba); the ratio is"
    echo "of the figures of merit 1 / (relMSE x seconds per probe)."
    echo
    grep -v '^machine:' "$WORK/anchor.out"
    echo
    cat "$OUT/anchor-notes.md" 2>/dev/null || true
  } > "$OUT/anchor.md"
}

has estimators && estimators
has rays && rays
has scaling && scaling
has anchor && anchor
{
  echo "# Performance: the local estimate against per-point path tracing"
  echo
  echo "Issue 11's measurements, in sections that bench/efficiency.sh writes (each with its own date and commit;"
  echo "the notes under the tables, docs/efficiency/*-notes.md, are written by hand from the run above them)."
  for sec in estimators anchor rays scaling; do
    [ -f "$OUT/$sec.md" ] && { echo; cat "$OUT/$sec.md"; }
  done
} > docs/PERFORMANCE.md
echo "wrote docs/PERFORMANCE.md and the reports and plots in $OUT/"
