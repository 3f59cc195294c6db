#!/usr/bin/env bash
# A GCC build and a Clang build of shbake must bake the same files for the same seed. C++ leaves the
# order in which a call's arguments are evaluated unspecified, so f(rng.uniform(), rng.uniform())
# draws its numbers in one order under GCC and in the other under Clang; and floating-point
# contraction (fused multiply-adds) must be the same for both (top-level CMakeLists.txt). This
# builds only the `shbake` target with clang++ in BUILD_DIR/clang (kept between runs, so a warm run
# rebuilds nothing), then bakes with both binaries:
#   - the built-in Cornell box (Lambertian), vertices and probes from the same light paths;
#   - the same box with glossy (Phong) walls and blocks and a mirror wall (glossy-mirror.mtl),
#     subdivided (more vertices, and the subdivision's arithmetic);
#   - that glossy box with the forward estimator (its own sampling code).
# The .ply files must be identical byte for byte (cmp). The .vdb files cannot be: OpenVDB writes a
# fresh UUID into every file's header, so compare_vdb.py compares them grid by grid (metadata,
# transform, active voxels, every stored value by its bits).
# Exit 77 (CTest: skipped) where clang++ is missing or the main build is not GCC.
# Usage: gcc_vs_clang.sh BUILD_DIR SOURCE_DIR GCC_SHBAKE COMPILER_ID BUILD_TYPE BUILD_TYPE_FLAGS [CXX_FLAGS]
# (the main build's CMAKE_CXX_COMPILER_ID, build type, CMAKE_CXX_FLAGS_<TYPE> and CMAKE_CXX_FLAGS).
set -euo pipefail
binary_dir="$1" source_dir="$2" gcc_shbake="$3" compiler_id="$4" build_type="$5" type_flags="$6" cxx_flags="${7:-}"
here="$(cd "$(dirname "$0")" && pwd)"
if [ "$compiler_id" != GNU ]; then
  echo "determinism: SKIPPED: the main build uses $compiler_id, not GCC; configure it with g++ to compare the two"
  exit 77
fi
if ! command -v clang++ >/dev/null; then
  echo "determinism: SKIPPED: clang++ is not installed (scripts/install-deps.sh installs clang)"
  exit 77
fi
build="$binary_dir/clang"
start=$SECONDS

# 1. The Clang build: the same build type and flags as the main build, no tests, no viewer (only
# the baker is compared). Configured again only when those settings change, so that a warm run
# costs a no-op build; `cmake --build` reruns CMake by itself when a CMakeLists.txt changes. A unity
# build (sources compiled in batches of 16): cold, it took 62 s on two cores against about 190 s
# file by file, and it changes no result (the same bits as the GCC build, which is compared below).
settings="$build_type|$type_flags|$cxx_flags|unity16"
if [ ! -f "$build/CMakeCache.txt" ] || [ "$(cat "$build/settings" 2>/dev/null)" != "$settings" ]; then
  generator=()
  command -v ninja >/dev/null && [ ! -f "$build/CMakeCache.txt" ] && generator=(-G Ninja)
  cmake -S "$source_dir" -B "$build" "${generator[@]}" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE="$build_type" \
    -DCMAKE_CXX_FLAGS_"${build_type^^}"="$type_flags" -DCMAKE_CXX_FLAGS="$cxx_flags" -DBUILD_TESTING=OFF -DSHBAKE_BUILD_VIEWER=OFF \
    -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=16 >"$build.configure.log" 2>&1 || {
    tail -n 30 "$build.configure.log"
    echo "determinism: FAILED: configuring the Clang build (log: $build.configure.log)"
    exit 1
  }
  echo "$settings" >"$build/settings"
fi
cmake --build "$build" --target shbake --parallel "$(nproc)" >"$build.build.log" 2>&1 || {
  tail -n 40 "$build.build.log"
  echo "determinism: FAILED: building shbake with clang++ (log: $build.build.log)"
  exit 1
}
clang_shbake="$build/baker/shbake"
echo "determinism: clang build ready after $((SECONDS - start)) s"

# 2. The bakes, the same command with each binary.
work="$binary_dir/determinism"
rm -rf "$work"
mkdir -p "$work/gcc" "$work/clang"
# The glossy box: cornell-box.obj with glossy-mirror.mtl in place of its own MTL.
sed 's/^mtllib cornell-box\.mtl$/mtllib glossy-mirror.mtl/' "$source_dir/scenes/cornell-box/cornell-box.obj" >"$work/glossy-mirror.obj"
cp "$here/glossy-mirror.mtl" "$work/"
grep -q '^mtllib glossy-mirror.mtl$' "$work/glossy-mirror.obj" || { echo "determinism: FAILED: cornell-box.obj no longer names cornell-box.mtl"; exit 1; }

common=(--seed 11 --threads 2 --quiet --voxel 100)
bake() {  # bake NAME SCENE ARGS...: writes NAME.ply and NAME.vdb with each binary
  local name="$1" scene="$2"
  shift 2
  for compiler in gcc clang; do
    local exe="$gcc_shbake"
    [ "$compiler" = clang ] && exe="$clang_shbake"
    "$exe" "$scene" --out "$work/$compiler/$name.ply" --out "$work/$compiler/$name.vdb" "${common[@]}" "$@"
  done
}
bake cornell "$source_dir/scenes/cornell-box/cornell-box.obj" --paths 4000
bake glossy "$work/glossy-mirror.obj" --max-edge 150 --paths 4000
bake glossy-forward "$work/glossy-mirror.obj" --estimator forward --paths 64

# 3. The comparisons: every file, each failure named.
failed=0
for name in cornell glossy glossy-forward; do
  if cmp "$work/gcc/$name.ply" "$work/clang/$name.ply"; then
    echo "ok   $name.ply: identical"
  else
    echo "FAIL $name.ply: the GCC and Clang bakes differ"
    failed=1
  fi
  if /usr/bin/python3 "$here/compare_vdb.py" "$work/gcc/$name.vdb" "$work/clang/$name.vdb"; then
    echo "ok   $name.vdb: identical grids"
  else
    echo "FAIL $name.vdb: the GCC and Clang bakes differ"
    failed=1
  fi
done
echo "determinism: $((SECONDS - start)) s in all"
exit $failed
