# runsim::planner: online CoM running planner (thesis ch. 3) and footstep/CoP QP (ch. 4).
set(RUNSIM_PLANNER_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/src/phase.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/horizon.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/running_planner.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/footstep_qp.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/walking_planner.cpp)

add_library(runsim_planner STATIC ${RUNSIM_PLANNER_SOURCES})
add_library(runsim::planner ALIAS runsim_planner)
target_include_directories(runsim_planner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(runsim_planner PUBLIC runsim::common runsim::qp)

if(RUNSIM_BUILD_TESTS)
  foreach(t phase_test horizon_test running_planner_test footstep_qp_test walking_planner_test)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/${t}.cpp)
      add_executable(planner_${t} tests/${t}.cpp)
      target_link_libraries(planner_${t} PRIVATE runsim::planner GTest::gtest_main)
      gtest_discover_tests(planner_${t})
    endif()
  endforeach()
  # no-allocation test: the planner sources recompiled once with Eigen's malloc guard and
  # assertions on (runsim_planner_noalloc, on runsim_qp_noalloc; the controller's test links it too)
  add_library(runsim_planner_noalloc STATIC ${RUNSIM_PLANNER_SOURCES})
  target_include_directories(runsim_planner_noalloc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(runsim_planner_noalloc PUBLIC runsim_qp_noalloc)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/planner_no_alloc_test.cpp)
    add_executable(planner_no_alloc_test tests/planner_no_alloc_test.cpp)
    target_link_libraries(planner_no_alloc_test PRIVATE runsim_planner_noalloc GTest::gtest_main)
    gtest_discover_tests(planner_no_alloc_test)
  endif()
endif()
