# The scene loader's libFuzzer target, a build of its own: it needs clang (-fsanitize=fuzzer), while
# the main build uses the system compiler. tests/fuzz/run_fuzz.sh configures it in build/fuzz and
# runs it for a bounded time; the main build's ctest calls that script (test fuzz.SceneLoader).
cmake_minimum_required(VERSION 3.22)
project(shbake_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz target needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()
find_package(glm REQUIRED)
set(root ${CMAKE_CURRENT_SOURCE_DIR}/../..)
# The loader and tinyobjloader itself are compiled here, so that both are instrumented (Debian's
# libtinyobjloader.so is not, and the fuzzer would be blind inside it).
add_executable(fuzz_scene fuzz_scene.cpp tinyobj_implementation.cpp ${root}/baker/scene.cpp ${root}/baker/texture.cpp)
target_include_directories(fuzz_scene PRIVATE ${root}/common ${root}/baker)
# Debian's tinyobjloader target defines TINYOBJLOADER_USE_DOUBLE; scene.cpp relies on it.
target_compile_definitions(fuzz_scene PRIVATE TINYOBJLOADER_USE_DOUBLE)
set(sanitizers -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_compile_options(fuzz_scene PRIVATE ${sanitizers})
target_link_options(fuzz_scene PRIVATE ${sanitizers})
# Albedo textures (a map_Kd the fuzzer names is decoded by Debian's libstb, not instrumented).
find_package(PkgConfig REQUIRED)
pkg_check_modules(stb REQUIRED IMPORTED_TARGET stb)
target_link_libraries(fuzz_scene PRIVATE glm::glm PkgConfig::stb)
