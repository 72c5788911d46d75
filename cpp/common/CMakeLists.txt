add_library(runsim_common INTERFACE)
add_library(runsim::common ALIAS runsim_common)
target_include_directories(runsim_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(runsim_common INTERFACE Eigen3::Eigen)
target_compile_features(runsim_common INTERFACE cxx_std_17)

# test helpers shared by the components' tests (the counting malloc of the no-allocation tests)
add_library(runsim_testing INTERFACE)
target_include_directories(runsim_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/testing)
