find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

# one extension module, runsim._core; one expose_<component>.cpp per component
pybind11_add_module(_core MODULE module.cpp)
foreach(component qp planner wbc control)
  if(TARGET runsim::${component} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/expose_${component}.cpp)
    target_sources(_core PRIVATE expose_${component}.cpp)
    target_link_libraries(_core PRIVATE runsim::${component})
    string(TOUPPER ${component} upper)
    target_compile_definitions(_core PRIVATE RUNSIM_EXPOSE_${upper})
  endif()
endforeach()
# the C++ closed loop: links the PyPI wheel's libmujoco, found at run time next to the installed
# runsim package (site-packages/mujoco) or, in a development build, in the wheel it was built with
if(TARGET runsim::mujoco)
  target_link_libraries(_core PRIVATE runsim::mujoco)
  target_compile_definitions(_core PRIVATE RUNSIM_EXPOSE_MUJOCO)
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../mujoco" BUILD_RPATH "${RUNSIM_MUJOCO_DIR}")
endif()
install(TARGETS _core LIBRARY DESTINATION runsim)
