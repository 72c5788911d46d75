# C++ benchmark binaries (RUNSIM_BUILD_BENCHMARKS=ON). Each component's benchmark is added only
# when its source exists, so a half-finished component never breaks the others.
set(RUNSIM_BENCH_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# QP solver: plain chrono timer (median / percentiles over slowly varying sequences)
if(TARGET runsim::qp AND EXISTS ${RUNSIM_BENCH_DIR}/qp_bench.cpp)
  add_executable(qp_bench qp_bench.cpp)
  target_include_directories(qp_bench PRIVATE ${RUNSIM_BENCH_DIR}/../../cpp/qp/tests)
  target_link_libraries(qp_bench PRIVATE runsim::qp)
  if(TARGET runsim::planner)  # --dump-footstep: the planner's condensed footstep QPs
    target_link_libraries(qp_bench PRIVATE runsim::planner)
    target_compile_definitions(qp_bench PRIVATE RUNSIM_QP_BENCH_PLANNER)
  endif()
endif()

# planner: one tick of RunningPlanner::update (Google Benchmark, Debian libbenchmark-dev)
if(TARGET runsim::planner AND EXISTS ${RUNSIM_BENCH_DIR}/planner_bench.cpp)
  find_package(benchmark REQUIRED)
  add_executable(planner_bench planner_bench.cpp)
  target_link_libraries(planner_bench PRIVATE runsim::planner benchmark::benchmark)
endif()
