#!/usr/bin/env bash
# Installs, builds and runs every test (CTest over GoogleTest). Tests that need ../shared skip
# with a note where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
# Two tests at a time (every test has its own scratch files, so they do not collide); set
# SHBAKE_TEST_JOBS=1 to run them one by one.
ctest --test-dir build --output-on-failure --timeout 900 -j "${SHBAKE_TEST_JOBS:-2}" "$@"
