cmake_minimum_required(VERSION 3.20)
project(runsim VERSION 0.1.0 LANGUAGES CXX)

# runsim: real-time running planner, footstep QP and whole-body controller.
# Components (one CMake target each): runsim::common <- runsim::qp <- runsim::wbc,
# runsim::common <- runsim::planner (the footstep QP links runsim::qp).

option(RUNSIM_BUILD_TESTS "Build the C++ unit tests (GoogleTest, run with ctest)" OFF)
option(RUNSIM_BUILD_BENCHMARKS "Build the C++ benchmark binaries" OFF)
option(RUNSIM_BUILD_PYTHON "Build the pybind11 extension runsim._core" ${SKBUILD})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Eigen is template-heavy: reuse object files between the wheel build and the ctest build.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

if(RUNSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

add_subdirectory(cpp/common)
foreach(component qp planner wbc control mujoco)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/${component}/CMakeLists.txt)
    add_subdirectory(cpp/${component})
  endif()
endforeach()

if(RUNSIM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks/cpp)
endif()

if(RUNSIM_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()
