# runsim::control: the running controller as one step (planner -> swing/contact -> WBC).
# Knows no simulator: its input is a Measurement, its output a Command.
set(RUNSIM_CONTROL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/com_estimator.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/contact_switch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/friction_observer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gait_schedule.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/swing_reference.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/running_controller.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/balance_controller.cpp)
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

  # no-allocation proof: every source on the controller's path compiled with Eigen's malloc
  # guard and assertions on (the planner's, WBC's and QP's no-alloc libraries, and the
  # controller's own sources here), plus a counting malloc interposer (as the WBC's own test)
  add_executable(control_no_alloc_test tests/control_no_alloc_test.cpp ${RUNSIM_CONTROL_SOURCES})
  target_include_directories(control_no_alloc_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include ${_wbc_dir}/tests)
  target_link_libraries(control_no_alloc_test PRIVATE runsim_planner_noalloc runsim_wbc_noalloc runsim_testing
                                                      GTest::gtest_main)
  gtest_discover_tests(control_no_alloc_test)
endif()
