# shbake_scene: scene files (OBJ + MTL with tinyobjloader, glTF 2.0 with tinygltf) into the Scene
# the baker works on; shview's volume mode reads its scenes through it too.
add_library(shbake_scene STATIC scene.cpp gltf_scene.cpp texture.cpp)
target_include_directories(shbake_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shbake_scene PUBLIC shbake_common PRIVATE tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF PkgConfig::stb shbake_warnings)

# shbake_lib: ray tracing (Embree, private), lights, light paths and estimators.
add_library(shbake_lib STATIC
  band_rule.cpp ray_tracer.cpp bsdf.cpp emitters.cpp lights.cpp environment_map.cpp sample_points.cpp probe_grid.cpp probe_levels.cpp
  radiance_estimate.cpp sobol.cpp exact_statistics.cpp lobe_projector.cpp estimator.cpp local_estimator.cpp node_density.cpp forward_estimator.cpp reference.cpp bake.cpp
  render_view.cpp camera_estimators.cpp probe_depth.cpp mesh_refine.cpp)
target_include_directories(shbake_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shbake_lib PUBLIC shbake_common shbake_scene TBB::tbb PRIVATE embree shbake_warnings)
# What a baked file holds (bake_info.h, `shbake info`); its JSON is nlohmann's.
target_sources(shbake_lib PRIVATE bake_info.cpp)
target_link_libraries(shbake_lib PUBLIC nlohmann_json::nlohmann_json)

# shbake_pipeline: the whole bake as one call (run_bake: load, place, bake, dering, write), the
# camera-bound render (run_render) and their JSON reports; what the command line, the tests and later drivers call.
add_library(shbake_pipeline STATIC run_bake.cpp run_render.cpp report.cpp fingerprint.cpp partial_file.cpp)
target_include_directories(shbake_pipeline PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shbake_pipeline PUBLIC shbake_lib shbake_dering nlohmann_json::nlohmann_json PRIVATE shbake_warnings)

# shbake: the command line.
add_executable(shbake main.cpp progress_bar.cpp render_command.cpp light_options.cpp)
target_link_libraries(shbake PRIVATE shbake_pipeline CLI11::CLI11 shbake_warnings)
install(TARGETS shbake RUNTIME DESTINATION bin)

# shbake_dering: the non-negative SH reconstruction (Ceres); a library of its own so that only what
# deringes links Ceres.
add_library(shbake_dering STATIC sh_dering.cpp)
target_include_directories(shbake_dering PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shbake_dering PUBLIC shbake_common PRIVATE Ceres::ceres TBB::tbb shbake_warnings)

# shbake_dering_command: the dering command (its options, its run over a file, its printed summary),
# for shdering and `shbake dering`.
add_library(shbake_dering_command STATIC dering_command.cpp)
target_link_libraries(shbake_dering_command PUBLIC shbake_dering PRIVATE CLI11::CLI11 shbake_warnings)
target_link_libraries(shbake PRIVATE shbake_dering_command)

# shdering: deringes a baked .ply or .vdb (every point made non-negative, smallest L2 change); the
# same command as `shbake dering`.
add_executable(shdering dering_main.cpp)
target_link_libraries(shdering PRIVATE shbake_dering_command shbake_warnings)
install(TARGETS shdering RUNTIME DESTINATION bin)

# MPI (optional, found by the top-level CMakeLists.txt): the ranks' collectives (mpi_collective.h).
# The library itself never links MPI, only the command line does.
if(MPI_CXX_FOUND)
  target_sources(shbake PRIVATE mpi_collective.cpp)
  target_link_libraries(shbake PRIVATE MPI::MPI_CXX)
  target_compile_definitions(shbake PRIVATE SHBAKE_WITH_MPI=1)
  message(STATUS "shbake: MPI found (${MPI_CXX_LIBRARY_VERSION_STRING}): mpirun -np N shbake bake ... splits the batches")
else()
  message(STATUS "shbake: MPI not found: shbake is built without mpirun support (scripts/install-deps.sh installs Open MPI)")
endif()
