/// \file module.cpp
/// The runsim._core extension: thin pybind11 bindings, one expose_<component>.cpp per component.
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace runsim::bindings {
void expose_qp(py::module_& m);
void expose_planner(py::module_& m);
void expose_wbc(py::module_& m);
void expose_control(py::module_& m);
}  // namespace runsim::bindings

PYBIND11_MODULE(_core, m) {
  m.doc() = "runsim C++ core: dense active-set QP, running planner, whole-body controller.";
#ifdef RUNSIM_EXPOSE_QP
  runsim::bindings::expose_qp(m);
#endif
#ifdef RUNSIM_EXPOSE_PLANNER
  runsim::bindings::expose_planner(m);
#endif
#ifdef RUNSIM_EXPOSE_WBC
  runsim::bindings::expose_wbc(m);
#endif
#ifdef RUNSIM_EXPOSE_CONTROL
  runsim::bindings::expose_control(m);  // also the MuJoCo closed loop (RUNSIM_EXPOSE_MUJOCO)
#endif
}
