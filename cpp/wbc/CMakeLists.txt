# runsim::wbc: the inverse-dynamics whole-body controller of thesis ch. 6 (tasks as weighted
# least squares over u = [tau, contact forces, linkage forces], solved by runsim::qp).
add_library(runsim_wbc
  src/whole_body_controller.cpp
  src/centroidal_momentum.cpp
  src/yaw_momentum_task.cpp
)
add_library(runsim::wbc ALIAS runsim_wbc)
target_include_directories(runsim_wbc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(runsim_wbc PUBLIC runsim::qp runsim::common)

if(RUNSIM_BUILD_TESTS)
  add_executable(wbc_test tests/whole_body_controller_test.cpp)
  target_link_libraries(wbc_test PRIVATE runsim::wbc GTest::gtest GTest::gtest_main)
  gtest_discover_tests(wbc_test)

  # no-allocation proof: the controller's sources compiled with EIGEN_RUNTIME_NO_MALLOC and
  # with eigen_assert enabled (no NDEBUG), so that a heap allocation inside Eigen aborts the
  # test while set_is_malloc_allowed(false) is in force. A counting operator new catches
  # allocations outside Eigen (std::vector, strings) as well.
  # The source is compiled once so (runsim_wbc_noalloc, on runsim_qp_noalloc), for this test and
  # the controller's.
  add_library(runsim_wbc_noalloc STATIC src/whole_body_controller.cpp src/centroidal_momentum.cpp
    src/yaw_momentum_task.cpp)
  target_include_directories(runsim_wbc_noalloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(runsim_wbc_noalloc PUBLIC runsim_qp_noalloc)
  add_executable(wbc_no_alloc_test tests/whole_body_controller_no_alloc_test.cpp)
  target_link_libraries(wbc_no_alloc_test PRIVATE runsim_wbc_noalloc runsim_testing GTest::gtest GTest::gtest_main)
  gtest_discover_tests(wbc_no_alloc_test)
endif()
