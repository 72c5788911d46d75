# runsim::mujoco: the MuJoCo plant and the closed loop in C++, compiled against the headers and
# libmujoco inside the PyPI `mujoco` wheel (one MuJoCo in the process; Debian's libmujoco-dev is
# another ABI and is never used). The wheel is found through the Python interpreter, or given as
# -DRUNSIM_MUJOCO_DIR=<site-packages>/mujoco.
if(NOT RUNSIM_MUJOCO_DIR)
  if(NOT Python_EXECUTABLE)
    find_package(Python 3.9 COMPONENTS Interpreter)
  endif()
  if(Python_EXECUTABLE)
    execute_process(
      COMMAND ${Python_EXECUTABLE} -c "import mujoco, os; print(os.path.dirname(mujoco.__file__), end='')"
      OUTPUT_VARIABLE _mj_dir RESULT_VARIABLE _mj_rc ERROR_QUIET)
    if(_mj_rc EQUAL 0)
      set(RUNSIM_MUJOCO_DIR ${_mj_dir} CACHE PATH "folder of the PyPI mujoco package (headers and libmujoco)")
    endif()
  endif()
endif()
file(GLOB _mj_lib "${RUNSIM_MUJOCO_DIR}/libmujoco.so.*")
if(NOT RUNSIM_MUJOCO_DIR OR NOT _mj_lib OR NOT EXISTS "${RUNSIM_MUJOCO_DIR}/include/mujoco/mujoco.h")
  message(STATUS "runsim: PyPI mujoco not found (Python_EXECUTABLE=${Python_EXECUTABLE}); "
                 "the C++ closed loop (runsim::mujoco) is not built")
  return()
endif()
list(GET _mj_lib 0 _mj_lib)
message(STATUS "runsim: MuJoCo from the PyPI wheel: ${_mj_lib}")

add_library(runsim_mujoco_lib SHARED IMPORTED GLOBAL)
set_target_properties(runsim_mujoco_lib PROPERTIES
  IMPORTED_LOCATION ${_mj_lib}
  INTERFACE_INCLUDE_DIRECTORIES ${RUNSIM_MUJOCO_DIR}/include)

add_library(runsim_mujoco STATIC src/kangaroo_plant.cpp src/run_log.cpp src/closed_loop.cpp)
add_library(runsim::mujoco ALIAS runsim_mujoco)
target_include_directories(runsim_mujoco PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(runsim_mujoco PUBLIC runsim::control runsim_mujoco_lib)
set(RUNSIM_MUJOCO_DIR ${RUNSIM_MUJOCO_DIR} PARENT_SCOPE)

if(RUNSIM_BUILD_TESTS)
  add_executable(mujoco_loop_test tests/closed_loop_test.cpp)
  target_link_libraries(mujoco_loop_test PRIVATE runsim::mujoco runsim_testing GTest::gtest_main)
  target_compile_definitions(mujoco_loop_test PRIVATE
    RUNSIM_MODEL_XML="${PROJECT_SOURCE_DIR}/python/runsim/models/kangaroo.xml")
  set_target_properties(mujoco_loop_test PROPERTIES BUILD_RPATH ${RUNSIM_MUJOCO_DIR})
  gtest_discover_tests(mujoco_loop_test DISCOVERY_TIMEOUT 60)
endif()
