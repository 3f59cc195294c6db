#!/usr/bin/env bash
# The README's bake (the built-in Cornell box, --max-edge 20, 30 s, both cores) by this checkout's
# shbake and by an older commit's, in turn on the same machine, so that the two compare at equal
# time whatever the machine's speed that hour (it drifts by up to 1.5x). For each of 2 x ROUNDS seeds
# both binaries bake once, alternating which goes first; each binary's bakes of seeds (1, 2), (3, 4),
# ... are then scored against each other (scripts/point_errors.py: the relative MSE of the difference
# of two independent bakes is the sum of theirs, so half of it is one bake's true relative MSE,
# with no reference needed). Writes docs/bench-against-commit.md. Uses build/.
#
#   bash bench/against_commit.sh [COMMIT=1cf0efa] [ROUNDS=4] [SECONDS=30]
#
# WORK=DIR keeps the older commit's clone and build between runs (default /tmp/shbake-against-COMMIT).
# 1cf0efa is the last commit of 2026-12-15, the day issue 11 quoted the README bake's 2.65%.
set -euo pipefail
cd "$(dirname "$0")/.."
commit=${1:-1cf0efa}
rounds=${2:-4}
seconds=${3:-30}
work=${WORK:-/tmp/shbake-against-$commit}
new=build/baker/shbake
[ -x "$new" ] || bash scripts/build.sh
old=$work/src/build/baker/shbake
if [ ! -x "$old" ]; then
  echo "== building $commit in $work/src"
  rm -rf "$work/src"
  mkdir -p "$work"
  git clone -q . "$work/src"
  git -C "$work/src" checkout -q "$commit"
  cmake -S "$work/src" -B "$work/src/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  ninja -C "$work/src/build" baker/shbake >/dev/null
fi
scene=scenes/cornell-box/cornell-box.obj
: > "$work/runs.txt"
for ((s = 1; s <= 2 * rounds; ++s)); do
  order="old new"
  [ $((s % 2)) = 0 ] && order="new old"
  for b in $order; do
    bin=$new
    [ "$b" = old ] && bin=$old
    echo "== seed $s, $b"
    "$bin" "$scene" --out "$work/$b-$s.ply" --max-edge 20 --time "$seconds" --seed "$s" --report "$work/$b-$s.json" --quiet
    echo "$b $s" >> "$work/runs.txt"
  done
done
for b in old new; do
  for ((r = 0; r < rounds; ++r)); do
    /usr/bin/python3 scripts/point_errors.py "$work/$b-$((2 * r + 1)).ply" "$work/$b-$((2 * r + 2)).ply" --json > "$work/$b-pair-$r.json"
  done
done

/usr/bin/python3 - "$work" "$commit" "$(git rev-parse --short HEAD)" "$rounds" "$seconds" <<'PY' > docs/bench-against-commit.md
import json, os, statistics, subprocess, sys
work, old_commit, new_commit, rounds, seconds = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]
j = lambda n: json.load(open(os.path.join(work, n)))
runs = [l.split() for l in open(os.path.join(work, "runs.txt"))]
cpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
model = next((l.split(":", 1)[1].strip() for l in cpu.splitlines() if l.startswith("Model name")), "?")
pct = lambda x: f"{100 * x:.2f}%"
print("# The README's bake against an older commit, in turn on one machine\n")
print(f"Written by `bash bench/against_commit.sh {old_commit} {rounds} {seconds}` on "
      f"{subprocess.run(['date', '-u', '+%Y-%m-%d'], capture_output=True, text=True).stdout.strip()}: "
      f"this checkout ({new_commit}) against {old_commit}, {os.cpu_count()} cores, {model}. Each bake is the README's "
      f"(`shbake scenes/cornell-box/cornell-box.obj --max-edge 20 --time {seconds}`, both cores) with the seed shown; "
      "the two binaries took turns, the first of each pair alternating, so each pair ran at about the same machine speed.\n")
print(f"| seed | first | {old_commit} paths | {old_commit} estimated error (RMS, median, p95) | {new_commit} paths | {new_commit} estimated error (RMS, median, p95) | estimated RMS, old over new |")
print("|---|---|---|---|---|---|---|")
ratios = []
for s in range(1, 2 * rounds + 1):
    o, n = j(f"old-{s}.json"), j(f"new-{s}.json")
    first = next(b for b, seed in runs if int(seed) == s)
    ratios.append(o["estimated_relative_error"] / n["estimated_relative_error"])
    f = lambda r: f"{pct(r['estimated_relative_error'])}, {pct(r['point_relative_error_median'])}, {pct(r['point_relative_error_p95'])}"
    print(f"| {s} | {first} | {o['paths']:,} | {f(o)} | {n['paths']:,} | {f(n)} | {ratios[-1]:.2f} |")
print()
print("True error from pairs of independent bakes of one binary (seeds 1 and 2, 3 and 4, ...): the relative MSE of "
      "their difference over the second's brightness, per vertex side, `scripts/point_errors.py A.ply B.ply`; "
      "half of it is one bake's relative MSE.\n")
print(f"| pair | {old_commit} pair relMSE | {new_commit} pair relMSE | old over new | {old_commit} pair median / p95 | {new_commit} pair median / p95 |")
print("|---|---|---|---|---|---|")
pr = []
for r in range(rounds):
    o, n = j(f"old-pair-{r}.json"), j(f"new-pair-{r}.json")
    pr.append(o["rel_mse"] / n["rel_mse"])
    print(f"| {2 * r + 1}, {2 * r + 2} | {o['rel_mse']:.3g} | {n['rel_mse']:.3g} | {pr[-1]:.2f} | {pct(o['median'])} / {pct(o['p95'])} | {pct(n['median'])} / {pct(n['p95'])} |")
print()
print(f"Estimated RMS error, old over new: median {statistics.median(ratios):.2f} (from {min(ratios):.2f} to {max(ratios):.2f}); "
      f"pair relative MSE, old over new: median {statistics.median(pr):.2f} (from {min(pr):.2f} to {max(pr):.2f}).")
PY
echo "against_commit.sh: wrote docs/bench-against-commit.md"
