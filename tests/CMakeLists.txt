find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(shbake_tests
  test_sh.cpp test_bsdf.cpp test_ply.cpp test_scene.cpp test_furnace.cpp test_cornell.cpp test_cli.cpp test_probes.cpp
  test_error.cpp test_singularity.cpp test_lobes.cpp test_extremes.cpp test_dering.cpp test_malformed.cpp)
target_link_libraries(shbake_tests PRIVATE shbake_lib shbake_dering GTest::gtest_main nlohmann_json::nlohmann_json shbake_warnings)
target_compile_definitions(shbake_tests PRIVATE
  SHBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHBAKE_BINARY="$<TARGET_FILE:shbake>"
  SHDERING_BINARY="$<TARGET_FILE:shdering>")
add_dependencies(shbake_tests shbake shdering)
gtest_discover_tests(shbake_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Other tools read our files: pyopenvdb (Debian's python3-openvdb, importable by /usr/bin/python3
# only) and Blender (skipped with a note where it is not installed).
add_test(NAME pyopenvdb.ReadsTheProbeVolume
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/check_vdb_pyopenvdb.py $<TARGET_FILE:shbake> ${PROJECT_SOURCE_DIR})
add_test(NAME blender.ImportsTheProbeVolume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/check_vdb_blender.sh $<TARGET_FILE:shbake> ${PROJECT_SOURCE_DIR})
set_tests_properties(blender.ImportsTheProbeVolume PROPERTIES SKIP_RETURN_CODE 77)

# The scene loader's libFuzzer target (tests/fuzz/): built with clang in build/fuzz by the script,
# regressions replayed, then 15 s of fuzzing from the seed corpus. Skipped (77) without clang/libFuzzer.
add_test(NAME fuzz.SceneLoader COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${PROJECT_BINARY_DIR} 15)
set_tests_properties(fuzz.SceneLoader PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
