find_package(GTest REQUIRED)
include(GoogleTest)
add_executable(shbake_tests
  test_statistics.cpp
  test_sh.cpp test_bsdf.cpp test_ply.cpp test_scene.cpp test_furnace.cpp test_cornell.cpp test_cli.cpp test_probes.cpp
  test_sampling.cpp test_ray_tracer.cpp test_bake_info.cpp
  test_error.cpp test_singularity.cpp test_lobes.cpp test_extremes.cpp test_dering.cpp test_malformed.cpp test_metadata.cpp test_transport.cpp test_sobol.cpp test_unbiased.cpp test_distributed.cpp test_render.cpp test_lights.cpp test_gltf.cpp test_textures.cpp test_bands.cpp test_refine.cpp test_probe_levels.cpp test_gather_rate.cpp test_node_density.cpp)
target_link_libraries(shbake_tests PRIVATE shbake_pipeline GTest::gtest_main nlohmann_json::nlohmann_json shbake_warnings)
target_compile_definitions(shbake_tests PRIVATE
  SHBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SHBAKE_BINARY="$<TARGET_FILE:shbake>"
  SHDERING_BINARY="$<TARGET_FILE:shdering>")
add_dependencies(shbake_tests shbake shdering)
# A unity build (scripts/build.sh's default) compiles these files as included into one batch, so GCC
# takes the fixtures that test_cli.cpp and test_furnace.cpp keep in anonymous namespaces for a
# header's and warns (-Wsubobject-linkage) that their TEST_F classes derive from them. They are
# each file's own, as in a build file by file, where GCC says nothing.
if(CMAKE_UNITY_BUILD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(shbake_tests PRIVATE -Wno-subobject-linkage)
endif()
gtest_discover_tests(shbake_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# Other tools read our files: pyopenvdb (Debian's python3-openvdb, importable by /usr/bin/python3
# only) and Blender (skipped with a note where it is not installed).
add_test(NAME pyopenvdb.ReadsTheProbeVolume
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/check_vdb_pyopenvdb.py $<TARGET_FILE:shbake> ${PROJECT_SOURCE_DIR})
add_test(NAME blender.ImportsTheProbeVolume
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/check_vdb_blender.sh $<TARGET_FILE:shbake> ${PROJECT_SOURCE_DIR})
set_tests_properties(blender.ImportsTheProbeVolume PROPERTIES SKIP_RETURN_CODE 77)
# plyfile and trimesh (PyPI, in a venv the script makes under the build folder) read the PLY.
add_test(NAME python.PlyfileAndTrimeshReadTheVertexFile
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/check_ply_readers.sh ${PROJECT_BINARY_DIR} $<TARGET_FILE:shbake> ${PROJECT_SOURCE_DIR})
set_tests_properties(python.PlyfileAndTrimeshReadTheVertexFile PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
# The benchmarks' judge of a refined mesh (scripts/point_errors.py --interpolate) against exact
# answers on synthetic meshes (numpy and scipy from Debian, for /usr/bin/python3).
add_test(NAME python.PointErrorsInterpolateLinearFieldsExactly
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/check_point_errors.py)

# The scene loader's libFuzzer target (tests/fuzz/): built with clang in build/fuzz by the script,
# regressions replayed, then 15 s of fuzzing from the seed corpus. Skipped (77) without clang/libFuzzer.
add_test(NAME fuzz.SceneLoader COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzz.sh ${PROJECT_BINARY_DIR} 15)
set_tests_properties(fuzz.SceneLoader PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# A GCC build and a Clang build bake the same files for the same seed (tests/determinism/): the
# script builds only shbake with clang++ in build/clang (same build type and flags; kept between
# runs), bakes the Cornell box, a glossy and mirrored variant and a forward bake with both, and
# compares the .ply with cmp and the .vdb grid by grid. Skipped (77) without clang or with a non-GCC
# main build. A cold run compiles the baker once more: 1 to 2 minutes on two cores; warm, 12 s.
string(TOUPPER "${CMAKE_BUILD_TYPE}" _shbake_build_type)
add_test(NAME determinism.GccAndClangBakeTheSame
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/determinism/gcc_vs_clang.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} $<TARGET_FILE:shbake>
          ${CMAKE_CXX_COMPILER_ID} $<CONFIG> "${CMAKE_CXX_FLAGS_${_shbake_build_type}}" "${CMAKE_CXX_FLAGS}")
set_tests_properties(determinism.GccAndClangBakeTheSame PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# The viewer, end to end under xvfb-run (tests/viewer/run_under_xvfb.sh skips with code 77 where
# it is missing). One CTest entry per test, each with its own X server.
if(SHBAKE_BUILD_VIEWER)
  add_executable(shview_tests test_viewer.cpp)
  target_link_libraries(shview_tests PRIVATE shview_lib shbake_common shbake_scene OpenVDB::openvdb GTest::gtest_main shbake_warnings)
  target_compile_definitions(shview_tests PRIVATE
    SHBAKE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHBAKE_BINARY="$<TARGET_FILE:shbake>"
    SHVIEW_BINARY="$<TARGET_FILE:shview>")
  add_dependencies(shview_tests shview shbake)
  foreach(t HelpListsTheKeysAndOptions ExactFurnaceRendersUniformInBothModes BakedFurnaceRendersUniformAtTheExactRadiance
            ScreenshotMatchesTheCpuReconstruction VolumeScreenshotMatchesTheCpuReconstruction McGuireCornellBoxAgreesWithMitsuba McGuireCornellBoxVolumeAgreesWithMitsuba
            BadFilesGetAClearMessageAndNonZeroExit
            PngScreenshotWindowAndBenchmark CpuToneMapIsTheViewers ThinWallKeepsTheDarkRoomDark DynamicResolutionHoldsTheFrameTime MovingBenchmarkReportsTheScale
            GltfSceneIsTheBakersScene SkyIsDrawnBehindTheScene ReadsTheDepthMomentsOfFormatOneFiles)
    add_test(NAME viewer.${t}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/viewer/run_under_xvfb.sh $<TARGET_FILE:shview_tests> --gtest_filter=Viewer.${t})
    set_tests_properties(viewer.${t} PROPERTIES SKIP_RETURN_CODE 77 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]" TIMEOUT 300)
  endforeach()
endif()

# Distribution (docs/DISTRIBUTED.md): a bake killed with SIGKILL or stopped with SIGINT and resumed
# equals an uninterrupted one; `mpirun -np 1/2/3` equals a plain bake, and a dead rank writes
# nothing. The MPI test is skipped (77) where shbake was built without MPI or mpirun is missing.
add_test(NAME distributed.KilledBakeResumesToTheSameFiles
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/distributed/kill_and_resume.sh $<TARGET_FILE:shbake> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/kill_and_resume)
# Their timeouts catch a hang, not a slow machine: on 2026-12-23, with a second test suite running
# beside CI on the same two cores, the kill-and-resume test took 207 s and the MPI test (three ranks)
# passed its comparison but ran past 300 s.
set_tests_properties(distributed.KilledBakeResumesToTheSameFiles PROPERTIES TIMEOUT 600)
if(MPI_CXX_FOUND)
  add_test(NAME distributed.MpiRanksBakeTheSameFiles
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/distributed/mpi_same_files.sh $<TARGET_FILE:shbake> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/mpi)
else()
  add_test(NAME distributed.MpiRanksBakeTheSameFiles
    COMMAND ${CMAKE_COMMAND} -E echo "mpi: SKIPPED: shbake was built without MPI (scripts/install-deps.sh installs Open MPI)")
  set_tests_properties(distributed.MpiRanksBakeTheSameFiles PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
endif()
set_tests_properties(distributed.MpiRanksBakeTheSameFiles PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
