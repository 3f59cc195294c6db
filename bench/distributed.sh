#!/usr/bin/env bash
# Measures what docs/DISTRIBUTED.md's cost model needs, on this machine, in one run:
#   1. throughput: `mpirun -np 2 --threads 1` against one process `--threads 2`, the same --paths,
#      alternated REPS times (the built-in box, vertices and probes; and lit Sponza, vertices and
#      probes as loaded at --voxel 2, whose sums are large);
#   2. the collectives' cost: the reports' collective_seconds, reductions and bytes per rank, and
#      build/bench/shbake_collective_bench (the latency of a small collective, the bandwidth of a
#      full sum) under `mpirun -np 2`.
# Writes docs/bench-distributed.md and the reports under WORK.
# Usage: bash bench/distributed.sh [BUILD_DIR]   (REPS=3 SPONZA_PATHS=600 WORK=/tmp/shbake-distributed)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
shbake="$build/baker/shbake"
reps=${REPS:-3}
work=${WORK:-/tmp/shbake-distributed}
command -v mpirun >/dev/null || { echo "distributed.sh: mpirun not found (scripts/install-deps.sh)" >&2; exit 1; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$work"
bash "$here/bench/lit_scenes.sh" "$work/scenes" >/dev/null

run() {  # name, then the bake's arguments
  local name="$1"
  shift
  local t0=$SECONDS
  "$@" --quiet --report "$work/$name.json"
  echo "distributed.sh: $name done in $((SECONDS - t0)) s"
}
box=("$here/scenes/cornell-box/cornell-box.obj" --voxel 50 --paths 16000 --seed 3 --out "$work/box.ply" --out "$work/box.vdb")
sponza=("$work/scenes/sponza/sponza.obj" --voxel 2 --paths "${SPONZA_PATHS:-600}" --seed 3 --out "$work/sponza.ply" --out "$work/sponza.vdb")
for r in $(seq "$reps"); do
  run "box-plain-$r" "$shbake" bake "${box[@]}" --threads 2
  run "box-mpi-$r" mpirun -np 2 "$shbake" bake "${box[@]}" --threads 1
done
run sponza-plain "$shbake" bake "${sponza[@]}" --threads 2
run sponza-mpi mpirun -np 2 "$shbake" bake "${sponza[@]}" --threads 1
mpirun -np 2 "$build/bench/shbake_collective_bench" >"$work/collectives.txt"

/usr/bin/python3 - "$work" "$here/docs/bench-distributed.md" "$reps" <<'PY'
import json, platform, subprocess, sys, datetime, os
work, out, reps = sys.argv[1], sys.argv[2], int(sys.argv[3])
def load(n): return json.load(open(f"{work}/{n}.json"))
cpu = subprocess.run(["sh", "-c", "grep -m1 'model name' /proc/cpuinfo | cut -d: -f2"], capture_output=True, text=True).stdout.strip()
mpi = subprocess.run(["sh", "-c", "mpirun --version | head -1"], capture_output=True, text=True).stdout.strip()
rows = []
def row(label, r):
    w = r["batches"] / max(1, r["ranks"]) / (2 * r["threads"])  # windows per rank
    small = r["collective_seconds"] - r["reduction_seconds"]
    rows.append(f"| {label} | {r['ranks']} x {r['threads']} | {r['paths']} | {r['seconds']:.2f} | {r['paths']/r['seconds']:.0f} | "
                f"{r['collective_seconds']:.3f} | {r['collectives']} | {1e3*small/max(1,r['collectives']-r['reductions']):.3f} | "
                f"{r['reductions']} | {r['reduction_bytes']/1e6:.1f} | {1e3*r['reduction_seconds']/max(1,r['reductions']):.1f} |")
ratios = []
for i in range(1, reps + 1):
    p, m = load(f"box-plain-{i}"), load(f"box-mpi-{i}")
    row(f"box, run {i}, one process", p); row(f"box, run {i}, mpirun -np 2", m)
    ratios.append((m["paths"]/m["seconds"]) / (p["paths"]/p["seconds"]))
p, m = load("sponza-plain"), load("sponza-mpi")
row("Sponza, one process", p); row("Sponza, mpirun -np 2", m)
sponza_ratio = (m["paths"]/m["seconds"]) / (p["paths"]/p["seconds"])
with open(out, "w") as f:
    f.write(f"""# Distributed bakes: measured

Written by `bash bench/distributed.sh` on {datetime.date.today()} ({cpu}, {os.cpu_count()} cores; {mpi}).
The cost model that uses these numbers is in [DISTRIBUTED.md](DISTRIBUTED.md). The machine is shared
and noisy: compare rows of one run.

Each pair bakes the same `--paths` with the same seed (so the same batches and the same files):
one process with `--threads 2`, and `mpirun -np 2` with `--threads 1`. Seconds are the bake's own
(scene loading excluded). "Small" collectives are the per-window ones (the sums of four counters and
rank 0's broadcasts, about once a second), waiting for the slowest rank included; "full sums" add
every slot's exact statistics (pilots, error checkpoints, the end).

| bake | ranks x threads | paths | s | paths/s | collectives, s | calls | per small call, ms | full sums | MB per rank each | per full sum, ms |
|---|---|---|---|---|---|---|---|---|---|---|
""")
    f.write("\n".join(rows) + "\n\n")
    f.write(f"Throughput of `-np 2 --threads 1` over one process `--threads 2`: box {', '.join(f'{x:.2f}' for x in ratios)}; Sponza {sponza_ratio:.2f}.\n")
    f.write("\n`mpirun -np 2 build/bench/shbake_collective_bench` (2,000 small collectives, 5 full sums of each size):\n\n```\n")
    f.write(open(f"{work}/collectives.txt").read())
    f.write("```\n")
print(open(out).read())
PY
