#!/usr/bin/env bash
# A bake killed with SIGKILL mid-way, then resumed from its checkpoint, writes the files of an
# uninterrupted bake (.ply byte for byte, .vdb grid by grid: OpenVDB puts a fresh UUID in every
# header); so does one stopped with SIGINT (Ctrl-C), which saves its state before it exits 130.
# Neither interrupted run leaves an output file.
# Usage: kill_and_resume.sh SHBAKE SOURCE_DIR WORK_DIR
set -euo pipefail
shbake="$1" src="$2" work="$3"
rm -rf "$work" && mkdir -p "$work" && cd "$work"
scene="$src/scenes/cornell-box/cornell-box.obj"
# About 4 s on two cores: long enough to be killed after its first checkpoint.
args=(bake "$scene" --voxel 50 --paths 8000 --seed 7 --threads 2)
fail() { echo "kill_and_resume: FAILED: $*"; exit 1; }

"$shbake" "${args[@]}" --quiet --out whole.ply --out whole.vdb

# Waits for the checkpoint file, then sends the signal; the bake must still be running then.
interrupt() {
  local signal="$1" name="$2"
  "$shbake" "${args[@]}" --quiet --out "$name.ply" --out "$name.vdb" --checkpoint "$name.part" --checkpoint-every 0.3 2>"$name.log" &
  local pid=$!
  for _ in $(seq 600); do [ -f "$name.part" ] && break; sleep 0.05; done
  [ -f "$name.part" ] || fail "$name: no checkpoint after 30 s"
  kill -0 "$pid" 2>/dev/null || fail "$name: the bake ended before it could be interrupted"
  kill "-$signal" "$pid"
  local status=0
  wait "$pid" || status=$?
  echo "kill_and_resume: $name: SIG$signal, exit status $status"
  [ ! -e "$name.ply" ] && [ ! -e "$name.vdb" ] || fail "$name: an interrupted bake wrote an output file"
  if [ "$signal" = INT ]; then
    [ "$status" -eq 130 ] || fail "$name: SIGINT gave exit status $status, expected 130"
    grep -q "state saved to $name.part" "$name.log" || fail "$name: no 'state saved' message: $(cat "$name.log")"
  fi
  "$shbake" "${args[@]}" --out "$name.ply" --out "$name.vdb" --resume "$name.part" 2>"$name.resume.log"
  grep "resuming from" "$name.resume.log" || fail "$name: the resumed bake did not say what it resumed"
  cmp whole.ply "$name.ply" || fail "$name: the resumed .ply differs from the uninterrupted one"
  /usr/bin/python3 "$src/tests/determinism/compare_vdb.py" whole.vdb "$name.vdb" || fail "$name: the resumed .vdb differs"
}
interrupt KILL killed
interrupt INT stopped
echo "kill_and_resume: OK"
