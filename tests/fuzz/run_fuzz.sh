#!/usr/bin/env bash
# Builds the scene loader's fuzz target with clang (tests/fuzz/CMakeLists.txt, in BUILD/fuzz), replays
# every file of tests/fuzz/regressions/ (each once crashed the loader), then fuzzes from the seed
# corpus for SECONDS (default 25). Exit 77 (CTest: skipped) where clang or libFuzzer is missing.
# Usage: run_fuzz.sh BUILD_DIR [SECONDS]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$1/fuzz"
seconds="${2:-25}"
if ! command -v clang++ >/dev/null; then
  echo "fuzz: SKIPPED: clang++ is not installed (scripts/install-deps.sh installs clang and libclang-rt-dev)"
  exit 77
fi
probe="$(mktemp -d)"
trap 'rm -rf "$probe"' EXIT
echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' > "$probe/p.cpp"
if ! clang++ -fsanitize=fuzzer,address,undefined "$probe/p.cpp" -o "$probe/p" 2>"$probe/log"; then
  echo "fuzz: SKIPPED: clang++ cannot link -fsanitize=fuzzer (install libclang-rt-dev):"
  head -3 "$probe/log"
  exit 77
fi
generator=()
command -v ninja >/dev/null && [ ! -f "$build/CMakeCache.txt" ] && generator=(-G Ninja)
cmake -S "$here" -B "$build" -DCMAKE_CXX_COMPILER=clang++ "${generator[@]}" >/dev/null
cmake --build "$build" >/dev/null
fuzzer="$build/fuzz_scene"
export ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1
# 1. Regressions: each input once crashed the loader; now each must run clean.
regressions=("$here"/regressions/*)
if [ -e "${regressions[0]}" ]; then
  "$fuzzer" -runs=1 "${regressions[@]}" 2>&1 | tail -n 2
  echo "fuzz: ${#regressions[@]} regression inputs replayed clean"
fi
# 2. Bounded fuzzing from the seed corpus. New inputs go to a scratch corpus in the build tree, so
# the checked-in corpus stays small; a crash leaves crash-* in $build/artifacts.
mkdir -p "$build/corpus" "$build/artifacts"
"$fuzzer" "$build/corpus" "$here/corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 -dict="$here/obj.dict" \
  -artifact_prefix="$build/artifacts/" -print_final_stats=1 >"$build/fuzz.log" 2>&1 || {
  status=$?
  tail -n 60 "$build/fuzz.log"
  echo "fuzz: FAILED (exit $status); the crashing input is in $build/artifacts/"
  exit 1
}
grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb" "$build/fuzz.log" || true
grep -E "^#[0-9]+[[:space:]]+DONE" "$build/fuzz.log" | tail -n 1 || true
echo "fuzz: ${seconds} s of fuzzing found nothing"
