# C++ benchmarks (Google Benchmark, Debian libbenchmark-dev). Built with -DRUNSIM_BUILD_BENCHMARKS=ON.
# Each component's benchmark is added only when its source and target exist, so a component
# being written does not break the others.
find_package(benchmark REQUIRED)

if(TARGET runsim::qp AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/qp_bench.cpp)
  add_executable(qp_bench qp_bench.cpp)
  target_link_libraries(qp_bench PRIVATE runsim::qp benchmark::benchmark)
endif()

if(TARGET runsim::planner AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/planner_bench.cpp)
  add_executable(planner_bench planner_bench.cpp)
  target_link_libraries(planner_bench PRIVATE runsim::planner benchmark::benchmark)
endif()
