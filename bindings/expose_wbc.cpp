/// \file expose_wbc.cpp
/// Thin pybind11 bindings of runsim::wbc::WholeBodyController (thesis ch. 6).
///
/// numpy in: vectors as Eigen::Ref<const Vec> (1-D float64, no copy); matrices as
/// Eigen::Ref<const RowMat> (C-order float64, no copy; MuJoCo's and runsim.robot's buffers are
/// C-order). Other dtypes/orders are converted by pybind11 (a copy).
/// numpy out: read-only views into the controller's workspace (overwritten by the next update:
/// call .copy() to keep a result).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <list>
#include <stdexcept>

#include "params_binding.hpp"
#include "runsim/wbc/centroidal_momentum.hpp"
#include "runsim/wbc/whole_body_controller.hpp"

namespace py = pybind11;

namespace runsim::bindings {

namespace {
using wbc::Foot;
using wbc::FootMode;
using wbc::WbcModel;
using wbc::WbcSettings;
using wbc::WbcStatus;
using wbc::WholeBodyController;
using RefRow = Eigen::Ref<const RowMat>;
using RefV = Eigen::Ref<const Vec>;

WbcModel make_model(int nv, const std::vector<int>& actuated_dofs, const Vec& tau_max,
                    const py::array_t<double, py::array::c_style | py::array::forcecast>& corners,
                    double mass, int n_links, const std::vector<int>& dof_parent) {
  if (corners.ndim() != 3 || corners.shape(0) != wbc::kNumFeet || corners.shape(1) != 3 ||
      corners.shape(2) != wbc::kCornersPerFoot)
    throw std::invalid_argument("WbcModel.corners: must have shape (2, 3, 4)");
  WbcModel m;
  m.nv = nv;
  m.actuated_dofs = actuated_dofs;
  m.tau_max = tau_max;
  const auto c = corners.unchecked<3>();
  for (int k = 0; k < wbc::kNumFeet; ++k)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < wbc::kCornersPerFoot; ++j) m.corners[static_cast<std::size_t>(k)](i, j) = c(k, i, j);
  m.mass = mass;
  m.n_links = n_links;
  m.dof_parent = dof_parent;
  m.validate();
  return m;
}

/// Doc of a WbcSettings field from its table: "<doc>, <unit>".
const char* field_doc(const char* name) {
  for (const auto& f : WbcSettings::fields())
    if (f.name == name) {
      static std::list<std::string> docs;  // set-up time only; stable storage for pybind11's const char*
      docs.push_back(f.unit.empty() ? f.doc : f.doc + ", " + f.unit);
      return docs.back().c_str();
    }
  throw std::logic_error(std::string("no WbcSettings field ") + name);
}

const char* kUpdateDoc = R"doc(One control tick: build and solve the QP of thesis eq. 6.16.

M (nv, nv) mass matrix; h (nv,) = C qdot + gravity - passive forces; qdot (nv,);
J_feet (12, nv) hybrid foot Jacobians at the foot points, rows [lin; ang] per foot, world;
dJqd_feet (12,) Jdot qdot; foot_pos (2, 3); foot_rot (6, 3) the two world-from-foot rotations;
J_torso (3, nv) torso angular Jacobian; dJqd_torso (3,); torso_rot (3, 3);
J_link (3 n_links, nv) Jacobian of the linkage residuals; dJqd_link (3 n_links,).
C-order float64 arrays are read without copies. Releases the GIL. Returns a WbcStatus; the
command is in tau (the damped previous torques when the status is not OK).)doc";
}  // namespace

void expose_wbc(py::module_& parent) {
  py::module_ m = parent.def_submodule("wbc", "Inverse-dynamics whole-body controller (runsim::wbc, thesis ch. 6)");
  py::enum_<Foot>(m, "Foot", "Foot index of the whole-body controller.")
      .value("LEFT", Foot::kLeft)
      .value("RIGHT", Foot::kRight);
  py::enum_<FootMode>(m, "FootMode", "Commanded foot mode; the contact scale ramps towards it.")
      .value("STANCE", FootMode::kStance, "foot in contact: contact scale -> 1")
      .value("SWING", FootMode::kSwing, "foot in the air: contact scale -> 0, forces fixed to zero");
  py::enum_<WbcStatus>(m, "WbcStatus", "Outcome of WholeBodyController.update().")
      .value("OK", WbcStatus::kOk, "QP solved; tau is optimal")
      .value("INVALID_INPUT", WbcStatus::kInvalidInput, "NaN/Inf or wrong sizes in the inputs")
      .value("MASS_MATRIX_NOT_PD", WbcStatus::kMassMatrixNotPd, "M is not positive definite")
      .value("QP_INFEASIBLE", WbcStatus::kQpInfeasible, "constraints conflict; see describe_conflicts()")
      .value("QP_MAX_ITERATIONS", WbcStatus::kQpMaxIterations, "QP iteration limit reached")
      .value("QP_FAILED", WbcStatus::kQpFailed, "other QP failure")
      .value("MASS_MATRIX_NOT_TREE", WbcStatus::kMassMatrixNotTree,
             "M has an entry outside WbcModel.dof_parent's tree pattern (checked on the first update)");

  py::class_<WbcModel>(m, "WbcModel", "Robot description for the whole-body controller.")
      .def(py::init(&make_model), py::arg("nv"), py::arg("actuated_dofs"), py::arg("tau_max"),
           py::arg("corners"), py::arg("mass"), py::arg("n_links"), py::arg("dof_parent") = std::vector<int>(),
           "nv generalized velocities; actuated_dofs (n_act,) dof indices S selects; tau_max "
           "(n_act,) limits (N m / N); corners (2, 3, 4) contact corners in the foot frame "
           "relative to the foot point (m); mass (kg); n_links linkage point constraints; dof_parent "
           "(nv,) parent dof of each dof, -1 for the root (MuJoCo's dof_parentid: M's tree sparsity; "
           "empty: M dense). "
           "Raises ValueError naming a bad parameter.")
      .def_readonly("nv", &WbcModel::nv)
      .def_readonly("actuated_dofs", &WbcModel::actuated_dofs)
      .def_readonly("tau_max", &WbcModel::tau_max)
      .def_readonly("mass", &WbcModel::mass)
      .def_readonly("n_links", &WbcModel::n_links)
      .def_readonly("dof_parent", &WbcModel::dof_parent);

  py::class_<WbcSettings> settings_cls(m, "WbcSettings",
                                      "Weights, gains and limits of the controller (defaults: thesis Table A.5). "
                                      "fields() describes every attribute; validate() raises ValueError naming "
                                      "a bad field.");
  settings_cls.def(py::init<>())
      .def_readwrite("w_com", &WbcSettings::w_com, field_doc("w_com"))
      .def_readwrite("w_torso", &WbcSettings::w_torso, field_doc("w_torso"))
      .def_readwrite("kp_torso", &WbcSettings::kp_torso, field_doc("kp_torso"))
      .def_readwrite("kp_torso_pitch_forward", &WbcSettings::kp_torso_pitch_forward, field_doc("kp_torso_pitch_forward"))
      .def_readwrite("kd_torso", &WbcSettings::kd_torso, field_doc("kd_torso"))
      .def_readwrite("kd_torso_push", &WbcSettings::kd_torso_push, field_doc("kd_torso_push"))
      .def_readwrite("kp_torso_push", &WbcSettings::kp_torso_push, field_doc("kp_torso_push"))
      .def_readwrite("w_stance", &WbcSettings::w_stance, field_doc("w_stance"))
      .def_readwrite("kd_stance", &WbcSettings::kd_stance, field_doc("kd_stance"))
      .def_readwrite("kp_stance_rot", &WbcSettings::kp_stance_rot, field_doc("kp_stance_rot"))
      .def_readwrite("w_swing_max", &WbcSettings::w_swing_max, field_doc("w_swing_max"))
      .def_readwrite("w_swing_min", &WbcSettings::w_swing_min, field_doc("w_swing_min"))
      .def_readwrite("kp_foot", &WbcSettings::kp_foot, field_doc("kp_foot"))
      .def_readwrite("kd_foot", &WbcSettings::kd_foot, field_doc("kd_foot"))
      .def_readwrite("w_foot_rot_max", &WbcSettings::w_foot_rot_max, field_doc("w_foot_rot_max"))
      .def_readwrite("w_foot_rot_min", &WbcSettings::w_foot_rot_min, field_doc("w_foot_rot_min"))
      .def_readwrite("kp_foot_rot", &WbcSettings::kp_foot_rot, field_doc("kp_foot_rot"))
      .def_readwrite("kd_foot_rot", &WbcSettings::kd_foot_rot, field_doc("kd_foot_rot"))
      .def_readwrite("w_link", &WbcSettings::w_link, field_doc("w_link"))
      .def_readwrite("w_reg_tau", &WbcSettings::w_reg_tau, field_doc("w_reg_tau"))
      .def_readwrite("w_reg_force", &WbcSettings::w_reg_force, field_doc("w_reg_force"))
      .def_readwrite("w_reg_link", &WbcSettings::w_reg_link, field_doc("w_reg_link"))
      .def_readwrite("mu", &WbcSettings::mu, field_doc("mu"))
      .def_readwrite("friction_margin", &WbcSettings::friction_margin, field_doc("friction_margin"))
      .def_property_readonly("mu_qp", &WbcSettings::mu_qp, "the friction pyramid's coefficient, friction_margin * mu")
      .def_readwrite("w_yaw_momentum", &WbcSettings::w_yaw_momentum, field_doc("w_yaw_momentum"))
      .def_readwrite("kd_yaw_momentum", &WbcSettings::kd_yaw_momentum, field_doc("kd_yaw_momentum"))
      .def_readwrite("low_friction_mu", &WbcSettings::low_friction_mu, field_doc("low_friction_mu"))
      .def_readwrite("w_yaw_momentum_low_friction", &WbcSettings::w_yaw_momentum_low_friction,
                     field_doc("w_yaw_momentum_low_friction"))
      .def_readwrite("kd_yaw_momentum_low_friction", &WbcSettings::kd_yaw_momentum_low_friction,
                     field_doc("kd_yaw_momentum_low_friction"))
      .def_property_readonly("low_friction", &WbcSettings::low_friction,
                             "mu < low_friction_mu: the yaw-momentum task's low-friction pair applies")
      .def_property_readonly("yaw_momentum_weight", &WbcSettings::yaw_momentum_weight,
                             "the yaw-momentum task's weight in force")
      .def_property_readonly("yaw_momentum_damping", &WbcSettings::yaw_momentum_damping,
                             "the yaw-momentum task's damping in force")
      .def_readwrite("fz_max", &WbcSettings::fz_max, field_doc("fz_max"))
      .def_readwrite("fz_min", &WbcSettings::fz_min, field_doc("fz_min"))
      .def_readwrite("ramp_time", &WbcSettings::ramp_time, field_doc("ramp_time"))
      .def_readwrite("dt", &WbcSettings::dt, field_doc("dt"))
      .def_readwrite("fallback_decay", &WbcSettings::fallback_decay, field_doc("fallback_decay"))
      .def_readwrite("qp_max_iterations", &WbcSettings::qp_max_iterations, field_doc("qp_max_iterations"));
  bind_field_table(settings_cls);

  m.def(
      "centroidal_angular_momentum",
      [](const RowMat& M, const Vec& qdot, const Mat3& R) { return Vec3(wbc::centroidal_angular_momentum(M, qdot, R)); },
      py::arg("M"), py::arg("qdot"), py::arg("R"),
      "Centroidal angular momentum (3,), world, kg m^2/s, from the joint-space inertia M (free base "
      "first: world linear, base-frame angular velocity), qdot and the base rotation R (world from base).");
  constexpr auto ref = py::return_value_policy::reference_internal;
  py::class_<WholeBodyController>(m, "WholeBodyController",
                                  "Inverse-dynamics whole-body controller (thesis ch. 6).")
      .def(py::init<const WbcModel&, const WbcSettings&>(), py::arg("model"),
           py::arg_v("settings", WbcSettings(), "WbcSettings()"), "Size every buffer; ValueError for bad parameters.")
      .def_property_readonly("nu", &WholeBodyController::nu, "number of decision variables")
      .def_property_readonly("n_in", &WholeBodyController::n_in, "friction rows")
      .def_property_readonly("n_act", &WholeBodyController::n_act)
      .def("set_com_acceleration", &WholeBodyController::set_com_acceleration, py::arg("xdd_des"),
           "Desired CoM acceleration (3,), world, m/s^2.")
      .def("set_com_position", &WholeBodyController::set_com_position, py::arg("com"),
           "Whole-body CoM (3,), world, m: the yaw-momentum task's moment arms.")
      .def("set_push_recovery", &WholeBodyController::set_push_recovery, py::arg("on"),
           "A push is being recovered: the torso stiffness and damping are kp_torso_push / kd_torso_push on their non-zero axes.")
      .def_property_readonly("push_recovery", &WholeBodyController::push_recovery)
      .def("set_foot_reference", &WholeBodyController::set_foot_reference, py::arg("foot"),
           py::arg("pos"), py::arg("vel"), py::arg("acc"), py::arg("rot"), py::arg("swing_progress"),
           "Swing-foot reference: pos, vel, acc (3,) of the foot point, rot (3, 3) world from "
           "foot, swing_progress in [0, 1] (time-varying weight).")
      .def("set_torso_reference", &WholeBodyController::set_torso_reference, py::arg("rot"),
           py::arg("omega"), py::arg("domega"), "Torso orientation reference.")
      .def("set_foot_mode", &WholeBodyController::set_foot_mode, py::arg("foot"), py::arg("mode"),
           py::arg("immediate") = false,
           "Command STANCE or SWING; the contact scale ramps (immediate=True jumps).")
      .def("foot_mode", &WholeBodyController::foot_mode, py::arg("foot"))
      .def("set_friction_coefficient", &WholeBodyController::set_friction_coefficient, py::arg("mu"),
           py::arg("low_friction_switch") = true,
           "The floor friction assumed from now on (the pyramid, and with low_friction_switch the yaw-momentum "
           "task's pair; starts at settings.mu)")
      .def_property_readonly("switch_friction_coefficient", &WholeBodyController::switch_friction_coefficient,
                             "The friction the low-friction switch looks at")
      .def_property_readonly("friction_coefficient", &WholeBodyController::friction_coefficient,
                             "The floor friction in force (settings.mu until set_friction_coefficient)")
      .def("contact_scale", &WholeBodyController::contact_scale, py::arg("foot"),
           "Contact scale in [0, 1] (force bound factor).")
      .def("update", &WholeBodyController::update, py::arg("M"), py::arg("h"), py::arg("qdot"),
           py::arg("J_feet"), py::arg("dJqd_feet"), py::arg("foot_pos"), py::arg("foot_rot"),
           py::arg("J_torso"), py::arg("dJqd_torso"), py::arg("torso_rot"), py::arg("J_link"),
           py::arg("dJqd_link"), kUpdateDoc, py::call_guard<py::gil_scoped_release>())
      .def("reset", &WholeBodyController::reset, "Forget previous torques and the warm start.")
      .def_property_readonly("status", &WholeBodyController::status)
      .def_property_readonly("tau", &WholeBodyController::tau, ref, "torque command (n_act,), view")
      .def_property_readonly("u", &WholeBodyController::u, ref, "decision vector (nu,), view")
      .def_property_readonly("qdd", &WholeBodyController::qdd, ref, "predicted qdd (nv,), view")
      .def_property_readonly(
          "contact_forces", [](const WholeBodyController& c) { return Vec(c.contact_forces()); },
          "contact forces (24,) = 8 points x [fx, fy, fz], left foot first, world, N (copy)")
      .def_property_readonly(
          "link_forces", [](const WholeBodyController& c) { return Vec(c.link_forces()); },
          "linkage constraint forces (3 n_links,) (copy)")
      .def_property_readonly("contact_points", &WholeBodyController::contact_points, ref,
                             "contact point positions (3, 8), world, view")
      .def_property_readonly("task_errors", &WholeBodyController::task_errors, ref,
                             "[com N, torso, foot L, foot R, linkage] infinity norms, view")
      .def_property_readonly("yaw_momentum", &WholeBodyController::yaw_momentum,
                             "centroidal angular momentum about z of the last update, kg m^2/s")
      .def_property_readonly("yaw_momentum_rate", &WholeBodyController::yaw_momentum_rate,
                             "the solution's contact moment about the CoM's vertical, N m")
      .def_property_readonly("qp_status", &WholeBodyController::qp_status)
      .def_property_readonly("qp_iterations", &WholeBodyController::qp_iterations)
      .def_property_readonly("qp_n", &WholeBodyController::qp_n,
                             "variables of the QP solved (torques, loaded feet's corner forces)")
      .def_property_readonly("hessian", &WholeBodyController::hessian, ref,
                             "Hessian of the QP solved (qp_n x qp_n; linkage forces condensed out), view")
      .def_property_readonly("gradient", &WholeBodyController::gradient, ref)
      .def_property_readonly("free_variables", [](const WholeBodyController& c) { return Eigen::VectorXi(c.free_variables()); },
                             "index into u of each QP variable (copy)")
      .def_property_readonly("task_qp_n", &WholeBodyController::task_qp_n,
                             "variables of the task QP before condensing: qp_n + 3 n_links")
      .def_property_readonly("task_qp_hessian", [](const WholeBodyController& c) { return Mat(c.task_qp_hessian()); },
                             "Hessian of the task QP (linkage forces last) (copy)")
      .def_property_readonly("task_qp_gradient", [](const WholeBodyController& c) { return Vec(c.task_qp_gradient()); },
                             "gradient of the task QP (copy)")
      .def_property_readonly("lower_bounds", &WholeBodyController::lower_bounds, ref)
      .def_property_readonly("upper_bounds", &WholeBodyController::upper_bounds, ref)
      .def_property_readonly("inequality_matrix", &WholeBodyController::inequality_matrix, ref)
      .def_property_readonly("inequality_upper", &WholeBodyController::inequality_upper, ref)
      .def_property_readonly("num_conflicts", &WholeBodyController::num_conflicts)
      .def("describe_conflicts", &WholeBodyController::describe_conflicts,
           "Text naming the conflicting constraints after QP_INFEASIBLE.");
}

}  // namespace runsim::bindings
