# runsim::control: the running controller as one step (planner -> swing/contact -> WBC).
# Knows no simulator: its input is a Measurement, its output a Command.
set(RUNSIM_CONTROL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/contact_switch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/swing_reference.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/running_controller.cpp)
set(RUNSIM_CONTROL_SOURCES ${RUNSIM_CONTROL_SOURCES} PARENT_SCOPE)
add_library(runsim_control STATIC ${RUNSIM_CONTROL_SOURCES})
add_library(runsim::control ALIAS runsim_control)
target_include_directories(runsim_control PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(runsim_control PUBLIC runsim::planner runsim::wbc runsim::common)

if(RUNSIM_BUILD_TESTS)
  get_target_property(_wbc_dir runsim::wbc SOURCE_DIR)
  add_executable(control_test tests/control_test.cpp)
  target_include_directories(control_test PRIVATE ${_wbc_dir}/tests)
  target_link_libraries(control_test PRIVATE runsim::control GTest::gtest_main)
  gtest_discover_tests(control_test)

  # no-allocation proof: every source on the controller's path recompiled with Eigen's malloc
  # guard and assertions on, plus a counting malloc interposer (as the WBC's own test)
  get_target_property(_planner_dir runsim::planner SOURCE_DIR)
  get_target_property(_qp_dir runsim::qp SOURCE_DIR)
  file(GLOB _planner_src ${_planner_dir}/src/*.cpp)
  add_executable(control_no_alloc_test tests/control_no_alloc_test.cpp ${RUNSIM_CONTROL_SOURCES} ${_planner_src}
                 ${_wbc_dir}/src/whole_body_controller.cpp ${_qp_dir}/src/qp_solver.cpp)
  target_include_directories(control_no_alloc_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include
    ${_planner_dir}/include ${_wbc_dir}/include ${_qp_dir}/include ${_wbc_dir}/tests)
  target_link_libraries(control_no_alloc_test PRIVATE runsim::common GTest::gtest_main)
  target_compile_definitions(control_no_alloc_test PRIVATE EIGEN_RUNTIME_NO_MALLOC)
  target_compile_options(control_no_alloc_test PRIVATE -UNDEBUG)
  gtest_discover_tests(control_no_alloc_test)
endif()
