cmake_minimum_required(VERSION 3.22)
project(shbake VERSION 0.1.0 LANGUAGES CXX)

# ---- Options -------------------------------------------------------------------------------
option(BUILD_TESTING "Build the tests" ON)
option(SHBAKE_BUILD_VIEWER "Build the OpenGL viewer shview" ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
# Without this the TBB targets found by Embree's and our own lookups clash.
set(CMAKE_FIND_PACKAGE_PREFER_CONFIG ON)

# ---- Dependencies (all from Debian's packages; scripts/install-deps.sh installs them) --------
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(glm REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)  # glTF 2.0 scenes (Debian ships it as a shared library)
# Albedo textures (baker/texture.h): Debian's libstb, stb_image compiled into libstb.so.
find_package(PkgConfig REQUIRED)
pkg_check_modules(stb REQUIRED IMPORTED_TARGET stb)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Debian ships FindOpenVDB.cmake in OpenVDB's own cmake folder; it needs Boost iostreams, and it
# sets BUILD_SHARED_LIBS ON in our scope, so our libraries say STATIC explicitly.
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)
# Ceres (libceres-dev) fits the non-negative SH reconstruction (baker/sh_dering.cpp, the shdering tool).
find_package(Ceres REQUIRED)
# Images (common/image_file.h): OpenEXR and libpng, for `shbake render` and shview's screenshots.
find_package(OpenEXR 3 REQUIRED)
find_package(PNG REQUIRED)
if(SHBAKE_BUILD_VIEWER)
  # The viewer: GLFW and libepoxy (GL loader, through pkg-config).
  find_package(glfw3 3.3 REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(epoxy REQUIRED IMPORTED_TARGET epoxy)
endif()

# ---- Floating point: the same arithmetic from GCC and Clang -------------------------------------
# By default GCC fuses a * b + c into one fused multiply-add (one rounding instead of two) even
# across statements (-ffp-contract=fast), Clang only within one expression (=on). Wherever the
# target has FMA instructions (x86-64 with -march=haswell or native in CMAKE_CXX_FLAGS, every
# aarch64) the two builds would then round differently and bake different files for the same seed
# (determinism.GccAndClangBakeTheSame). Off for both: every operation rounds as written. The
# default x86-64 target has no FMA instructions, so there this changes no code.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-ffp-contract=off)
endif()

# ---- Warnings, as one interface target ----------------------------------------------------
add_library(shbake_warnings INTERFACE)
target_compile_options(shbake_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow=local -Wno-missing-field-initializers)

# ---- MPI (optional) ------------------------------------------------------------------------
# `mpirun -np N shbake bake ...` splits a bake's batches over the ranks (docs/DISTRIBUTED.md).
# Built where CMake finds MPI (scripts/install-deps.sh installs Open MPI); found here, at the top,
# so that baker/ links it and tests/ knows whether to test it.
find_package(MPI COMPONENTS CXX)

add_subdirectory(common)
add_subdirectory(baker)
add_subdirectory(bench)
if(SHBAKE_BUILD_VIEWER)
  add_subdirectory(viewer)
endif()

if(BUILD_TESTING)
  enable_testing()
  add_subdirectory(tests)
endif()
