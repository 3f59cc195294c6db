#!/usr/bin/env bash
# Installs, builds and runs every test (CTest over GoogleTest). Tests that need ../shared skip
# with a note where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure --timeout 900 "$@"
