# Benchmark programs (the benchmark scripts are beside them).
# How far an image is from a reference (bench/render.sh).
add_executable(shbake_image_compare image_compare.cpp)
target_link_libraries(shbake_image_compare PRIVATE shbake_common shbake_warnings)

# The collectives' cost, where MPI is found.
if(MPI_CXX_FOUND)
  # Times the bake's collectives: bench/distributed.sh runs it for docs/DISTRIBUTED.md's cost model.
  add_executable(shbake_collective_bench collective_cost.cpp ../baker/mpi_collective.cpp)
  target_include_directories(shbake_collective_bench PRIVATE ${PROJECT_SOURCE_DIR}/baker)
  target_link_libraries(shbake_collective_bench PRIVATE shbake_lib MPI::MPI_CXX shbake_warnings)
endif()

# Embree's bare ray rate on a scene, the yardstick for the bake's (bench/efficiency.sh).
add_executable(shbake_ray_rate ray_rate.cpp)
target_link_libraries(shbake_ray_rate PRIVATE shbake_lib embree CLI11::CLI11 shbake_warnings)
