#!/usr/bin/env bash
# `mpirun -np 1, 2 and 3 shbake bake --paths N` write the files of a plain bake with the same
# --paths (.ply byte for byte, .vdb grid by grid); with --time the ranks stop together; a rank
# killed mid-bake ends the job non-zero with no output file.
# CI runs as root: Open MPI refuses that unless told (OMPI_ALLOW_RUN_AS_ROOT below).
# Usage: mpi_same_files.sh SHBAKE SOURCE_DIR WORK_DIR; exit 77 (skipped) without mpirun.
set -euo pipefail
shbake="$1" src="$2" work="$3"
if ! command -v mpirun >/dev/null; then
  echo "mpi: SKIPPED: mpirun is not installed (scripts/install-deps.sh installs Open MPI)"
  exit 77
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work" && mkdir -p "$work" && cd "$work"
scene="$src/scenes/cornell-box/cornell-box.obj"
fail() { echo "mpi: FAILED: $*"; exit 1; }
# Vertices and probes, with the adaptive probes' pilots (which the ranks share), on the built-in
# box with glossy (Phong) walls and a mirror wall (tests/determinism/glossy-mirror.mtl), subdivided:
# every kind of slot (Lambertian band 0, Phong and mirror up to the order, probes).
sed 's/^mtllib cornell-box\.mtl$/mtllib glossy-mirror.mtl/' "$scene" >glossy.obj
cp "$src/tests/determinism/glossy-mirror.mtl" .
grep -q '^mtllib glossy-mirror.mtl$' glossy.obj || fail "cornell-box.obj no longer names cornell-box.mtl"
args=(bake glossy.obj --voxel 80 --max-edge 200 --paths 3000 --seed 11 --quiet)
"$shbake" "${args[@]}" --threads 2 --out plain.ply --out plain.vdb
for np in 1 2 3; do
  mpirun --oversubscribe -np "$np" "$shbake" "${args[@]}" --threads 1 --out "np$np.ply" --out "np$np.vdb" --report "np$np.json"
  cmp plain.ply "np$np.ply" || fail "-np $np: the .ply differs from the plain bake's"
  /usr/bin/python3 "$src/tests/determinism/compare_vdb.py" plain.vdb "np$np.vdb" >/dev/null || fail "-np $np: the .vdb differs"
  grep -q "\"ranks\": $np" "np$np.json" || fail "-np $np: the report does not say $np ranks"
  echo "mpi: -np $np: the same files as the plain bake"
done

# Ctrl-C under mpirun (SIGINT to mpirun, which passes it on): rank 0 saves every rank's state,
# and 3 ranks resume what 2 began, to a plain bake's files.
# A bake of a few seconds, so that it is still running when stopped.
long=(bake "$scene" --voxel 50 --paths 12000 --seed 5 --quiet)
"$shbake" "${long[@]}" --threads 2 --out long.ply --out long.vdb
mpirun --oversubscribe -np 2 "$shbake" "${long[@]}" --threads 1 --out int.ply --out int.vdb --checkpoint int.part \
  --checkpoint-every 0.2 >int.log 2>&1 &
job=$!
for _ in $(seq 600); do [ -f int.part ] && break; sleep 0.05; done
[ -f int.part ] || fail "no checkpoint under mpirun after 30 s"
kill -INT "$job"
wait "$job" || true
[ ! -e int.ply ] || fail "an interrupted mpirun bake wrote its .ply"
mpirun --oversubscribe -np 3 "$shbake" "${long[@]}" --threads 1 --out int.ply --out int.vdb --resume int.part
cmp long.ply int.ply || fail "stopped under -np 2, resumed under -np 3: the .ply differs"
/usr/bin/python3 "$src/tests/determinism/compare_vdb.py" long.vdb int.vdb >/dev/null || fail "resumed under -np 3: the .vdb differs"
echo "mpi: stopped with SIGINT under -np 2, resumed under -np 3: the same files"

# A time budget: the ranks agree to stop, and rank 0 writes once.
mpirun --oversubscribe -np 2 "$shbake" bake "$scene" --voxel 80 --time 2 --threads 1 --quiet --out time.ply --report time.json
grep -q '"stopped_by": "time"' time.json || fail "--time under mpirun: not stopped by time"
echo "mpi: --time 2 with 2 ranks stopped by time"

# A rank that dies: the job ends non-zero and nothing is written.
mpirun --oversubscribe -np 2 "$shbake" bake "$scene" --voxel 40 --paths 200000 --threads 1 --quiet --out dead.ply --out dead.vdb \
  >dead.log 2>&1 &
job=$!
victim=""
for _ in $(seq 200); do
  victim=$(pgrep -f "dead.ply --out dead.vdb" | grep -v "^$job\$" | tail -n 1 || true)
  [ -n "$victim" ] && [ "$(pgrep -f "dead.ply --out dead.vdb" | wc -l)" -ge 3 ] && break
  sleep 0.05
done
[ -n "$victim" ] || fail "no rank to kill"
sleep 1
kill -KILL "$victim"
status=0
wait "$job" || status=$?
[ "$status" -ne 0 ] || fail "a killed rank: mpirun exited 0"
[ ! -e dead.ply ] && [ ! -e dead.vdb ] || fail "a killed rank: an output file was written"
echo "mpi: a killed rank ended the job with status $status, no file; mpirun said: $(grep -m1 -i "signal\|killed\|exited" dead.log || true)"
echo "mpi: OK"
