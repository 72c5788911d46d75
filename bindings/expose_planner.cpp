/// \file expose_planner.cpp
/// pybind11 bindings of runsim::planner (thin: no logic beyond argument shape checks).
///
/// Copies: PlannerParams/PlannerInput Vec2/Vec3 attributes and the 2 x 3 foot arrays are converted
/// to/from new numpy arrays (16-48 bytes); PlannerOutput's Vec2/Vec3 members are read-only views
/// into the planner's output (overwritten by the next update); horizon matrices are returned as
/// new arrays trimmed to n columns.
/// The per-tick fast path `log_row(out)` writes into a caller-allocated float64 row without copy.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <stdexcept>
#include <string>

#include "runsim/planner/running_planner.hpp"

namespace py = pybind11;

namespace runsim::bindings {

namespace {
using planner::Foot;
using planner::PlannerInput;
using planner::PlannerOutput;
using planner::PlannerParams;
using planner::RunningPlanner;
using RowMat23 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;

RowMat23 feet_to_array(const std::array<Vec3, 2>& f) {
  RowMat23 m;
  m.row(0) = f[0].transpose();
  m.row(1) = f[1].transpose();
  return m;
}

std::array<Vec3, 2> array_to_feet(const Eigen::Ref<const RowMat>& m, const char* name) {
  if (m.rows() != 2 || m.cols() != 3)
    throw std::invalid_argument(std::string(name) + ": expected a 2 x 3 array [left; right]");
  return {Vec3(m.row(0).transpose()), Vec3(m.row(1).transpose())};
}

Vec3 to_vec3(const Eigen::Ref<const Vec>& v, const char* name) {
  if (v.size() != 3) throw std::invalid_argument(std::string(name) + ": expected 3 values");
  return Vec3(v);
}
}  // namespace

void expose_planner(py::module_& m) {
  py::module_ pm = m.def_submodule("planner", "CoM running planner (thesis ch. 3) and footstep QP (ch. 4)");

  py::enum_<Foot>(pm, "Foot", "Which foot").value("LEFT", Foot::kLeft).value("RIGHT", Foot::kRight);
  py::enum_<planner::Subphase>(pm, "Subphase", "Subphase of a running phase")
      .value("FLIGHT", planner::Subphase::kFlight)
      .value("STANCE", planner::Subphase::kStance);
  py::enum_<planner::FootstepMode>(pm, "FootstepMode", "How target footsteps are chosen")
      .value("ANALYTIC", planner::FootstepMode::kAnalytic, "targets = desired footsteps (ch. 3)")
      .value("OPTIMAL", planner::FootstepMode::kOptimal, "footstep/CoP QP (ch. 4)");
  py::enum_<planner::DesiredPattern>(pm, "DesiredPattern", "Layout of the desired footsteps")
      .value("GRID", planner::DesiredPattern::kGrid, "fixed grid from the initial stance foot")
      .value("REANCHOR", planner::DesiredPattern::kReanchor, "re-anchored at the last placed foot");
  py::enum_<planner::Gait>(pm, "Gait", "Locomotion gait")
      .value("RUNNING", planner::Gait::kRunning)
      .value("HOPPING", planner::Gait::kHopping);
  py::enum_<planner::PlannerStatus>(pm, "PlannerStatus", "Outcome of RunningPlanner.update()")
      .value("OK", planner::PlannerStatus::kOk)
      .value("INVALID_INPUT", planner::PlannerStatus::kInvalidInput)
      .value("SINGULAR", planner::PlannerStatus::kSingular)
      .value("QP_FAILED", planner::PlannerStatus::kQpFailed);
  pm.def("to_string", &planner::to_string, py::arg("status"), "Name of a PlannerStatus.");
  pm.attr("MAX_PREVIEW") = planner::kMaxPreview;
  pm.attr("MAX_FOCUS_SAMPLES") = planner::kMaxFocusSamples;

#define RW(name, doc) .def_readwrite(#name, &PlannerParams::name, doc)
  py::class_<PlannerParams>(pm, "PlannerParams",
                            "Planner parameters, SI units; defaults from thesis Tables A.1/A.2. "
                            "Validated by RunningPlanner(params) (ValueError names the field).")
      .def(py::init<>())
      RW(mass_kg, "robot mass m, kg")
      RW(gravity, "g, m s^-2 (gravity vector [0, 0, -g])")
      RW(dt_s, "sampling time; references are at t + dt, s")
      RW(n_preview, "number of preview phases n (2..MAX_PREVIEW)")
      RW(stance_time_s, "stance time T_s of every phase, s")
      RW(flight_time_s, "flight time T_f before every stance, s")
      RW(z_td_des_m, "desired touch-down height, m")
      RW(z_floor_m, "floor height for the force focus point, m")
      RW(n_focus_samples, "n_f, interior samples of the force focus point")
      RW(v_ref, "commanded CoM velocity (3,), m/s (z ignored)")
      RW(chidot_to_n_des, "desired final take-off velocity (2,), m/s (QP cost)")
      RW(chiddot_to_n_des, "final take-off acceleration (2,), m/s^2")
      RW(step_width_nominal_m, "nominal step width W_nom, m")
      RW(swing_apex_height_m, "swing-foot apex above max(start, target), m")
      RW(foot_height_m, "foot reference point height above the floor in contact, m")
      RW(min_replan_stance_s, "no re-planning when less stance time than this remains, s")
      RW(footstep_mode, "FootstepMode")
      RW(desired_pattern, "DesiredPattern")
      RW(gait, "Gait")
      RW(alpha_ft, "QP footstep weight alpha_ft,i (i > 1, and i = 1 in flight)")
      RW(alpha_ft_first_stance, "QP weight of footstep 1 in stance (0: CoP free)")
      RW(alpha_v, "QP weight of the final take-off velocity alpha_chi_p,n")
      RW(step_length_max_m, "L_max, m")
      RW(step_width_min_m, "W_min, m")
      RW(step_width_max_m, "W_max, m")
      RW(foot_length_m, "support polygon length (CoP region), m")
      RW(foot_width_m, "support polygon width (CoP region), m")
      RW(region_polygon_edges, "edges of the polygon approximating the half-ellipse arc")
      RW(cop_adaptation, "CoP adaptation in stance (QP mode)");
#undef RW

  py::class_<PlannerInput>(pm, "PlannerInput", "Measured state at time t (world frame, SI).")
      .def(py::init<>())
      .def_readwrite("com_pos", &PlannerInput::com_pos, "CoM position (3,), m")
      .def_readwrite("com_vel", &PlannerInput::com_vel, "CoM velocity (3,), m/s")
      .def_readwrite("com_acc", &PlannerInput::com_acc, "CoM acceleration (3,), m/s^2")
      .def_property(
          "foot_pos", [](const PlannerInput& s) { return feet_to_array(s.foot_pos); },
          [](PlannerInput& s, const Eigen::Ref<const RowMat>& a) { s.foot_pos = array_to_feet(a, "foot_pos"); },
          "foot positions (2, 3) [left; right], m (a copy: assign the whole array)");

  py::class_<PlannerOutput>(pm, "PlannerOutput",
                            "Planner output of one tick; references at t + dt. The (3,)/(2,) "
                            "vectors are live read-only views that the next update overwrites "
                            "(copy() to keep); foot arrays and horizon matrices are copies.")
      .def_readonly("com_pos", &PlannerOutput::com_pos, "reference CoM position (3,), m")
      .def_readonly("com_vel", &PlannerOutput::com_vel, "reference CoM velocity (3,), m/s")
      .def_readonly("com_acc", &PlannerOutput::com_acc, "reference CoM acceleration (3,), m/s^2")
      .def_readonly("leg_force", &PlannerOutput::leg_force, "F_leg = m (a + [0, 0, g]) (3,), N")
      .def_property_readonly("foot_pos", [](const PlannerOutput& o) { return feet_to_array(o.foot_pos); },
                             "foot reference positions (2, 3) [left; right], m")
      .def_property_readonly("foot_vel", [](const PlannerOutput& o) { return feet_to_array(o.foot_vel); },
                             "foot reference velocities (2, 3), m/s")
      .def_property_readonly("foot_acc", [](const PlannerOutput& o) { return feet_to_array(o.foot_acc); },
                             "foot reference accelerations (2, 3), m/s^2")
      .def_property_readonly("foot_contact", [](const PlannerOutput& o) { return o.foot_contact; },
                             "planned contact [left, right] at t + dt")
      .def_readonly("subphase", &PlannerOutput::subphase, "Subphase of the plan at t + dt")
      .def_readonly("stance_foot", &PlannerOutput::stance_foot, "stance foot of preview phase 1")
      .def_readonly("phase_count", &PlannerOutput::phase_count, "completed phases since reset")
      .def_readonly("phase_time_s", &PlannerOutput::phase_time_s, "t_p,1 at time t, s")
      .def_readonly("cop", &PlannerOutput::cop, "force focus point of phase 1 (2,), m")
      .def_readonly("status", &PlannerOutput::status, "PlannerStatus of the producing update")
      .def_readonly("replanned", &PlannerOutput::replanned, "False when the near-take-off guard froze the plan")
      .def_readonly("qp_iterations", &PlannerOutput::qp_iterations, "footstep QP iterations (0: analytic)")
      .def_readonly("n", &PlannerOutput::n, "number of preview phases")
      .def_property_readonly("footstep_target",
                             [](const PlannerOutput& o) { return Mat(o.footstep_target.leftCols(o.n)); },
                             "target footsteps (2, n), m")
      .def_property_readonly("footstep_desired",
                             [](const PlannerOutput& o) { return Mat(o.footstep_desired.leftCols(o.n)); },
                             "desired footsteps (2, n), m")
      .def_property_readonly("touch_down", [](const PlannerOutput& o) { return Mat(o.touch_down.leftCols(o.n)); },
                             "touch-down waypoints (6, n): [pos; vel]")
      .def_property_readonly("take_off", [](const PlannerOutput& o) { return Mat(o.take_off.leftCols(o.n)); },
                             "take-off waypoints (6, n): [pos; vel]");

  py::class_<RunningPlanner>(pm, "RunningPlanner",
                             "Online CoM running planner. update() re-plans from the measured state "
                             "and evaluates the references at t + dt; it never allocates or raises.")
      .def(py::init<const PlannerParams&>(), py::arg("params"),
           "Validate params (ValueError naming the field) and size the workspace.")
      .def("reset", &RunningPlanner::reset, py::arg("t0"), py::arg("state"), py::arg("stance_foot"),
           py::call_guard<py::gil_scoped_release>(),
           "Start at the touch-down of stance_foot (the other foot lifting at t0); runs one update. "
           "Returns its PlannerStatus.")
      .def("update", &RunningPlanner::update, py::arg("t"), py::arg("state"),
           py::call_guard<py::gil_scoped_release>(),
           "One tick at time t from the measured PlannerInput; returns a PlannerStatus.")
      .def(
          "update_arrays",
          [](RunningPlanner& p, double t, const Eigen::Ref<const Vec>& com_pos,
             const Eigen::Ref<const Vec>& com_vel, const Eigen::Ref<const Vec>& com_acc,
             const Eigen::Ref<const RowMat>& foot_pos) {
            PlannerInput in;
            in.com_pos = to_vec3(com_pos, "com_pos");
            in.com_vel = to_vec3(com_vel, "com_vel");
            in.com_acc = to_vec3(com_acc, "com_acc");
            in.foot_pos = array_to_feet(foot_pos, "foot_pos");
            py::gil_scoped_release release;
            return p.update(t, in);
          },
          py::arg("t"), py::arg("com_pos"), py::arg("com_vel"), py::arg("com_acc"), py::arg("foot_pos"),
          "update() from numpy arrays: com_pos/vel/acc (3,), foot_pos (2, 3) [left; right].")
      .def_property_readonly("output", &RunningPlanner::output, py::return_value_policy::reference_internal,
                             "PlannerOutput of the last update (overwritten by the next one)")
      .def_property_readonly("params", &RunningPlanner::params, py::return_value_policy::copy,
                             "a copy of the parameters")
      .def(
          "sample_plan",
          [](const RunningPlanner& p, double tau) {
            Vec3 pos, vel, acc;
            const planner::Subphase s = p.sample_plan(tau, pos, vel, acc);
            return py::make_tuple(pos, vel, acc, s);
          },
          py::arg("tau"),
          "Evaluate the current plan tau s after the last update: (pos, vel, acc, Subphase).")
      .def("horizon_s", &RunningPlanner::horizon_s, "time from the last update to the last take-off, s")
      .def_property_readonly(
          "affine_G", [](const RunningPlanner& p) { const int n = p.affine().n; return Mat(p.affine().G.topLeftCorner(2 * n, n)); },
          "G (2n, n) of S_TO = G X_ft + h (per axis, same G for x and y)")
      .def_property_readonly(
          "affine_h", [](const RunningPlanner& p) { const int n = p.affine().n; return Mat(p.affine().h.topRows(2 * n)); },
          "h (2n, 2): columns x, y")
      .def("log_row_size", &RunningPlanner::log_row_size, "length of a log row: 39 + 16 n")
      .def("log_row_names", &RunningPlanner::log_row_names, "column names of log_row(), in order")
      .def(
          "log_row",
          [](const RunningPlanner& p, Eigen::Ref<Vec> out) {
            if (!p.write_log_row(out))
              throw std::invalid_argument("out: expected a writeable float64 vector of length log_row_size()");
          },
          py::arg("out").noconvert(),
          "Write every per-tick output into out (float64, length log_row_size(), e.g. a row of a "
          "preallocated C-order (n_steps, size) array) without allocating.");
}

}  // namespace runsim::bindings
