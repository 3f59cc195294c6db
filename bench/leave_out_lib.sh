# Shell functions of bench/leave_out.sh and bench/leave_out_fine.sh (sourced; they read $out and $bake).

# reference CASE SCENE PATHS ARGS...: CASE's long reference bake (--bands all, seed 1001) into
# $out/CASE-ref.*, kept between runs.
reference() {
  local name=$1 scene=$2 paths=$3
  shift 3
  [ -f "$out/$name-ref.vdb" ] || $bake "$scene" --out "$out/$name-ref.ply" --out "$out/$name-ref.vdb" --paths "$paths" --seed 1001 \
    --bands all --quiet --report "$out/$name-ref.json" "$@"
}

# Every part at once: bands, the sparse PLY, --max-edge auto[:COARSE[:FINE]] and --probe-levels 2,
# against the uniform files of before (a case's uniform bake, above) at the same 95th-percentile
# point error: first at the same paths, then at the paths that the 1 / sqrt(paths) fall of the
# error says reach the uniform bake's p95 on both the vertices and the probes, and again (up to
# three tries) while either p95 is still above the uniform one's: a coarse mesh's interpolation
# error does not fall with the paths. Every bake, the uniform one included, is judged at the same
# points, against the case's reference: the vertices' radiance as the viewer shows it, interpolated
# over the bake's own triangles at each of the reference's vertices (point_errors.py --interpolate),
# the probes on every voxel of the reference's grid (the interpolated ones included). Seconds are
# wall time, loading and refining included, each bake alone, the faster of two runs (this
# machine's speed drifts by up to 1.5x within minutes).
timed() {  # timed NAME ARGS...: runs shbake ARGS twice (the same seed: the same files), writes the faster's wall seconds to $out/NAME.wall
  local name=$1 t0 t1 t2
  shift
  t0=$(date +%s.%N)
  $bake "$@"
  t1=$(date +%s.%N)
  $bake "$@"
  t2=$(date +%s.%N)
  /usr/bin/python3 -c "import sys; a, b, c = map(float, sys.argv[1:]); print(min(b - a, c - b))" "$t0" "$t1" "$t2" > "$out/$name.wall"
}
judge() {  # judge CASE NAME: NAME's errors against CASE's reference, at the reference's points
  /usr/bin/python3 scripts/point_errors.py "$out/$1-ref.ply" "$out/$2.ply" --json --interpolate > "$out/$2.vertex-error.json"
  /usr/bin/python3 scripts/probe_errors.py "$out/$1-ref.vdb" "$out/$2.vdb" --json > "$out/$2.probe-error.json"
}
next_paths() {  # next_paths CASE NAME PATHS: the paths that the 1 / sqrt(paths) fall says reach CASE's uniform p95 (0: reached)
  /usr/bin/python3 - "$out" "$1" "$2" "$3" <<'PY'
import json, math, os, sys
out, case, name, paths = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
j = lambda n: json.load(open(os.path.join(out, n)))
r = max(j(f"{name}.vertex-error.json")["p95"] / j(f"{case}-uniform-again.vertex-error.json")["p95"],
        j(f"{name}.probe-error.json")["p95"] / j(f"{case}-uniform-again.probe-error.json")["p95"])
print(0 if r <= 1 else math.ceil(paths * r * r * 1.05 / 100) * 100)
PY
}
# every_part CASE SCENE PATHS UNIFORM_MAX_EDGE REFINEMENTS ARGS...: REFINEMENTS separated by commas,
# each the --max-edge value and any --refine-* options; ARGS common to every bake.
every_part() {
  local case=$1 scene=$2 paths=$3 uniform_edge=$4 refinements me n=0 p try
  IFS=, read -r -a refinements <<< "$5"
  shift 5
  echo "== $case, every part: the uniform bake again, timed"
  timed "$case-uniform-again" "$scene" --out "$out/$case-uniform-again.ply" --out "$out/$case-uniform-again.vdb" --paths "$paths" --seed 7 \
    --bands all --ply-layout dense --quiet --report "$out/$case-uniform-again.json" --max-edge "$uniform_edge" "$@"
  judge "$case" "$case-uniform-again"
  for me in "${refinements[@]}"; do
    n=$((n + 1))
    p=$paths
    for try in 0 1 2 3; do
      if [ "$try" -gt 0 ]; then
        p=$(next_paths "$case" "$case-every-$n-$((try - 1))" "$p")
        [ "$p" = 0 ] && break
      fi
      echo "== $case, every part at --max-edge $me: $p paths"
      # shellcheck disable=SC2086  # $me is the --max-edge value and its --refine-* options
      timed "$case-every-$n-$try" "$scene" --out "$out/$case-every-$n-$try.ply" --out "$out/$case-every-$n-$try.vdb" --paths "$p" --seed 7 \
        --quiet --report "$out/$case-every-$n-$try.json" --probe-levels 2 "$@" --max-edge $me
      judge "$case" "$case-every-$n-$try"
      echo "$case $case-every-$n-$try $p --max-edge $me" >> "$out/every.txt"
    done
  done
}
