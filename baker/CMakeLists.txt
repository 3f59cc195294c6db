# shbake_lib: scene loading, ray tracing (Embree, private), light paths and estimators.
add_library(shbake_lib STATIC
  scene.cpp ray_tracer.cpp bsdf.cpp emitters.cpp sample_points.cpp probe_grid.cpp
  radiance_estimate.cpp lobe_projector.cpp estimator.cpp local_estimator.cpp forward_estimator.cpp reference.cpp bake.cpp)
target_include_directories(shbake_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(shbake_lib PUBLIC shbake_common TBB::tbb PRIVATE embree tinyobjloader::tinyobjloader shbake_warnings)

# shbake: the command line.
add_executable(shbake main.cpp progress_bar.cpp)
target_link_libraries(shbake PRIVATE shbake_lib CLI11::CLI11 nlohmann_json::nlohmann_json shbake_warnings)
install(TARGETS shbake RUNTIME DESTINATION bin)
