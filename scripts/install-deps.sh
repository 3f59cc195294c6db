#!/usr/bin/env bash
# Installs every Debian package that building shbake and running its tests need, non-interactively.
# Safe to run again: apt-get skips what is already there. Needs root (or sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libembree-dev libtbb-dev libglm-dev
  libtinyobjloader-dev libtinygltf-dev libstb-dev libcli11-dev nlohmann-json3-dev
  libopenvdb-dev libboost-iostreams-dev python3-openvdb
  libgtest-dev googletest
  python3 python3-numpy python3-scipy python3-matplotlib python3-venv
  libceres-dev
  clang libclang-rt-dev
  libglfw3-dev libepoxy-dev libopenexr-dev libpng-dev
  xvfb xauth libgl1-mesa-dri libglx-mesa0
  libopenmpi-dev openmpi-bin
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
