#!/usr/bin/env bash
# Installs the dependencies (Debian packages), configures and builds shbake in build/, and installs
# it into out/ (out/bin/shbake). Extra arguments go to the CMake configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
[ -f build/CMakeCache.txt ] && generator=()
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "${generator[@]}" "$@"
cmake --build build --parallel "$(nproc)"
cmake --install build --prefix out >/dev/null
echo "build: installed out/bin/shbake"
