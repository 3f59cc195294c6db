#!/usr/bin/env bash
# plyfile and trimesh (PyPI) read shbake's vertex files as they are. Makes a venv in
# BUILD/ply-venv on first use (Debian's numpy through --system-site-packages where it suffices);
# skips (77) with a note where PyPI cannot be reached.
# Usage: check_ply_readers.sh BUILD_DIR SHBAKE SOURCE_DIR
set -euo pipefail
build=$1 shbake=$2 source=$3
venv=$build/ply-venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import plyfile, trimesh" 2>/dev/null; then
  rm -rf "$venv"
  python3 -m venv --system-site-packages "$venv"
  if ! "$venv/bin/pip" install -q --disable-pip-version-check plyfile==1.1.5 trimesh==5.2.5; then
    echo "SKIP: could not install plyfile and trimesh from PyPI"
    rm -rf "$venv"
    exit 77
  fi
fi
exec "$venv/bin/python" "$source/tests/python/check_ply_readers.py" "$shbake" "$source"
