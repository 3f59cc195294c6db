#!/usr/bin/env bash
# Runs a viewer test under a virtual X server with Mesa's software rasteriser (llvmpipe), or
# skips it (exit 77, CTest's SKIP_RETURN_CODE) with a note where xvfb-run is missing.
set -euo pipefail
if ! command -v xvfb-run >/dev/null 2>&1; then
  echo "SKIP: xvfb-run is not installed (apt-get install xvfb xauth); the viewer tests need an X server"
  exit 77
fi
export LIBGL_ALWAYS_SOFTWARE=1
exec xvfb-run -a -s "-screen 0 1280x1024x24" "$@"
