#!/usr/bin/env bash
# Installs the dependencies (Debian packages), configures and builds shbake in build/, and installs
# it into out/ (out/bin/shbake). Extra arguments go to the CMake configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# A fresh build directory gets Ninja and a unity build (CMake compiles each target's sources in
# batches of 16, one compiler run per batch): it parses the heavy headers (OpenVDB, Embree, TBB,
# GoogleTest) once per batch, not once per file: a clean build on two cores took 160 s against
# 315 s file by file (2026-12-24, the CI machine). An existing build directory keeps its own settings, so a
# developer who configured with -DCMAKE_UNITY_BUILD=OFF keeps rebuilding one file at a time.
fresh=()
if [ ! -f build/CMakeCache.txt ]; then
  command -v ninja >/dev/null && fresh=(-G Ninja)
  fresh+=(-DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=16)
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${fresh[@]}" "$@"
cmake --build build --parallel "$(nproc)"
cmake --install build --prefix out >/dev/null
echo "build: installed out/bin/shbake"
