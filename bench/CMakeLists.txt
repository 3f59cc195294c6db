# Benchmark programs (the benchmark scripts are beside them). Built only where MPI is found.
if(MPI_CXX_FOUND)
  # Times the bake's collectives: bench/distributed.sh runs it for docs/DISTRIBUTED.md's cost model.
  add_executable(shbake_collective_bench collective_cost.cpp ../baker/mpi_collective.cpp)
  target_include_directories(shbake_collective_bench PRIVATE ${PROJECT_SOURCE_DIR}/baker)
  target_link_libraries(shbake_collective_bench PRIVATE shbake_lib MPI::MPI_CXX shbake_warnings)
endif()
