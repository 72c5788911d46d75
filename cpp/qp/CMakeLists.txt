# runsim::qp: dense Goldfarb-Idnani active-set QP solver (knows nothing of robots).
add_library(runsim_qp STATIC src/qp_solver.cpp)
add_library(runsim::qp ALIAS runsim_qp)
target_include_directories(runsim_qp PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(runsim_qp PUBLIC runsim::common)

if(RUNSIM_BUILD_TESTS)
  add_executable(qp_tests tests/qp_solver_test.cpp tests/qp_accuracy_test.cpp)
  target_include_directories(qp_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(qp_tests PRIVATE runsim::qp GTest::gtest_main)
  gtest_discover_tests(qp_tests)

  # no-allocation proof: the solver source compiled again with Eigen's runtime malloc check
  # (EIGEN_RUNTIME_NO_MALLOC; eigen_assert needs NDEBUG undefined), once, as runsim_qp_noalloc,
  # which the no-allocation tests of the planner, the WBC and the controller link too; plus a
  # counting operator new. The define and -UNDEBUG are PUBLIC: every unit of such a test agrees.
  add_library(runsim_qp_noalloc STATIC src/qp_solver.cpp)
  target_include_directories(runsim_qp_noalloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_compile_definitions(runsim_qp_noalloc PUBLIC EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(runsim_qp_noalloc PUBLIC -UNDEBUG)
  target_link_libraries(runsim_qp_noalloc PUBLIC runsim::common)
  add_executable(qp_noalloc_tests tests/qp_noalloc_test.cpp)
  target_include_directories(qp_noalloc_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  target_link_libraries(qp_noalloc_tests PRIVATE runsim_qp_noalloc GTest::gtest_main)
  gtest_discover_tests(qp_noalloc_tests)
endif()
