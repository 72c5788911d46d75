/// \file expose_planner.cpp
/// pybind11 bindings of runsim::planner (thin: no logic beyond argument shape checks).
///
/// PlannerOutput: every array member is a named read-only numpy view into the planner's output
/// struct (no copy; the view keeps the planner alive and shows the next update's values: copy()
/// to keep one); foot arrays are (2, 3) [left; right], horizon matrices (2, n) / (6, n). Scalars
/// are returned as Python values (enums for subphase, stance_foot and status).
/// PlannerParams/PlannerInput Vec2/Vec3 attributes and the 2 x 3 foot array are converted
/// to/from new numpy arrays (16-48 bytes). PlannerParams.fields() is the C++ field table (names,
/// units, defaults, ranges, docs), from which the Python config is built.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <list>
#include <stdexcept>
#include <string>

#include "params_binding.hpp"
#include "runsim/planner/running_planner.hpp"
#include "runsim/planner/walking_planner.hpp"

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

/// Doc of a field of S from its table: "<doc>, <unit>".
template <class S>
const char* field_doc(const char* name) {
  for (const auto& f : S::fields())
    if (f.name == name) {
      static std::list<std::string> docs;  // set-up time only; stable storage for pybind11's const char*
      docs.push_back(f.unit.empty() ? f.doc : f.doc + ", " + f.unit);
      return docs.back().c_str();
    }
  throw std::logic_error(std::string("no field ") + name);
}

/// Read-only numpy view of `rows x cols` doubles at `data` (strides in bytes) owned by `owner`.
py::array view(const double* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
               py::handle owner) {
  py::array a(py::dtype::of<double>(), std::move(shape), std::move(strides), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
constexpr py::ssize_t kD = sizeof(double);
static_assert(sizeof(std::array<Vec3, 2>) == 6 * sizeof(double), "feet are 6 contiguous doubles");

/// Property: a Vec of N doubles, read-only view (O: PlannerOutput or WalkingOutput).
template <class O, class V>
auto vec_view(V O::*m) {
  return [m](py::object self) {
    const O& o = self.cast<const O&>();
    return view((o.*m).data(), {V::RowsAtCompileTime}, {kD}, self);
  };
}
/// Property: [left; right] 2 x 3, read-only view.
template <class O>
auto feet_view(std::array<Vec3, 2> O::*m) {
  return [m](py::object self) {
    const O& o = self.cast<const O&>();
    return view((o.*m)[0].data(), {2, 3}, {3 * kD, kD}, self);
  };
}
/// Property: [left, right] bools (2,), read-only view.
template <class O>
auto contact_view(std::array<bool, 2> O::*m) {
  return [m](py::object self) {
    const O& o = self.cast<const O&>();
    static_assert(sizeof(bool) == 1, "numpy bool is one byte");
    py::array a(py::dtype("bool"), {2}, {static_cast<py::ssize_t>(sizeof(bool))}, (o.*m).data(), self);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return a;
  };
}
/// Property: the first n columns of a column-major R x kMaxPreview matrix, read-only view.
template <int R>
auto horizon_view(Eigen::Matrix<double, R, planner::kMaxPreview> PlannerOutput::*m) {
  return [m](py::object self) {
    const PlannerOutput& o = self.cast<const PlannerOutput&>();
    return view((o.*m).data(), {R, o.n}, {kD, R * kD}, self);
  };
}

Vec3 to_vec3(const Eigen::Ref<const Vec>& v, const char* name) {
  if (v.size() != 3) throw std::invalid_argument(std::string(name) + ": expected 3 values");
  return Vec3(v);
}
}  // namespace

namespace {
/// The DCM walking planner (walking_planner.hpp), in the planner submodule beside the running one.
void expose_walking(py::module_& pm) {
  using planner::WalkingOutput;
  using planner::WalkingParams;
  using planner::WalkingPlanner;
  using planner::WalkPhase;
  py::enum_<WalkPhase>(pm, "WalkPhase", "Phase of the walking planner")
      .value("STANDING", WalkPhase::kStanding)
      .value("DOUBLE_SUPPORT", WalkPhase::kDoubleSupport)
      .value("SINGLE_SUPPORT", WalkPhase::kSingleSupport);
  pm.attr("MAX_WALK_STEPS") = planner::kMaxWalkSteps;

#define RW(name) .def_readwrite(#name, &WalkingParams::name, field_doc<WalkingParams>(#name))
  py::class_<WalkingParams> params_cls(pm, "WalkingParams",
                                       "DCM walking parameters, SI units. fields() describes every "
                                       "attribute; validate() or WalkingPlanner(params) raise ValueError "
                                       "naming a bad field.");
  params_cls.def(py::init<>())
      RW(mass_kg)
      RW(gravity)
      RW(dt_s)
      RW(com_height_m)
      RW(single_support_s)
      RW(double_support_s)
      RW(start_double_support_s)
      RW(final_double_support_s)
      RW(step_width_m)
      RW(step_length_max_m)
      RW(v_ref)
      RW(acc_max_mps2)
      RW(swing_apex_height_m)
      RW(foot_height_m)
      RW(z_floor_m)
      RW(n_preview_steps)
      RW(k_dcm)
      RW(kp_z)
      RW(kd_z)
      RW(foot_length_m)
      RW(foot_width_m)
      RW(height_settle_s)
      RW(step_adjust_max_m)
      RW(step_adjust_window)
      RW(step_width_min_m)
      RW(dcm_error_max_m)
      RW(stand_dcm_tol_m)
      RW(stand_vel_tol_mps);
#undef RW
  params_cls.def("omega", &WalkingParams::omega, "sqrt(gravity / com_height_m), 1/s");
  bind_field_table(params_cls);

  using O = WalkingOutput;
  py::class_<WalkingOutput>(pm, "WalkingOutput",
                            "Walking planner output of one tick. CoM and foot references at t + dt; "
                            "DCM/CMP values of the control law at t; phase fields at t + dt. Arrays "
                            "are live read-only numpy views (copy() to keep one).")
      .def_property_readonly("com_pos", vec_view(&O::com_pos), "measured CoM advanced by com_acc to t + dt (3,), m")
      .def_property_readonly("com_vel", vec_view(&O::com_vel), "CoM velocity at t + dt (3,), m/s")
      .def_property_readonly("com_acc", vec_view(&O::com_acc),
                             "commanded CoM acceleration over [t, t + dt], DCM and height feedback included (3,), m/s^2")
      .def_property_readonly("leg_force", vec_view(&O::leg_force), "m (com_acc + [0, 0, g]) (3,), N")
      .def_property_readonly("dcm", vec_view(&O::dcm), "measured DCM [x, y] and CoM height z (3,), m")
      .def_property_readonly("dcm_ref", vec_view(&O::dcm_ref), "reference DCM [x, y] and CoM height reference z (3,), m")
      .def_property_readonly("dcm_dot_ref", vec_view(&O::dcm_dot_ref), "reference DCM velocity (2,), m/s")
      .def_property_readonly("cmp", vec_view(&O::cmp), "commanded (clamped) CMP (2,), m")
      .def_property_readonly("cmp_ref", vec_view(&O::cmp_ref), "reference CMP (2,), m")
      .def_readonly("cmp_clamped", &O::cmp_clamped, "the feedback CMP was outside the support polygon")
      .def_property_readonly("step_adjust", vec_view(&O::step_adjust),
                             "offset of the swing target from the planned footstep (step adjustment) (2,), m")
      .def_property_readonly("foot_pos", feet_view(&O::foot_pos), "foot reference positions (2, 3) [left; right], m")
      .def_property_readonly("foot_vel", feet_view(&O::foot_vel), "foot reference velocities (2, 3), m/s")
      .def_property_readonly("foot_acc", feet_view(&O::foot_acc), "foot reference accelerations (2, 3), m/s^2")
      .def_property_readonly("foot_contact", contact_view(&O::foot_contact),
                             "planned contact [left, right] at t + dt (2,), bool")
      .def_readonly("phase", &O::phase, "WalkPhase at t + dt")
      .def_readonly("stance_foot", &O::stance_foot,
                    "single-support foot at t + dt (double support: the foot that stays)")
      .def_readonly("step_count", &O::step_count, "touch-downs since reset, at t")
      .def_readonly("phase_time_s", &O::phase_time_s, "time since the start of tick t's phase (0 on its first tick), s")
      .def_readonly("tick", &O::tick, "tick of time t: round(t / dt)")
      .def_property_readonly("v_cmd", vec_view(&O::v_cmd), "ramped command at t (2,), m/s")
      .def_readonly("omega", &O::omega, "sqrt(g / com_height_m), 1/s")
      .def_readonly("n_steps", &O::n_steps, "footsteps in `footsteps`")
      .def_property_readonly(
          "footsteps",
          [](py::object self) {
            const O& o = self.cast<const O&>();
            return view(o.footsteps.data(), {2, o.n_steps}, {kD, 2 * kD}, self);
          },
          "planned footsteps (2, n_steps), current stance foot first, m")
      .def_readonly("stopping", &O::stopping, "a stop is requested")
      .def_readonly("status", &O::status, "PlannerStatus of the producing update")
      .def_readonly("standing", &O::standing, "stopped with both feet down and the DCM settled");

  py::class_<WalkingPlanner>(pm, "WalkingPlanner",
                             "DCM walking planner. update() never allocates or raises; the GIL is "
                             "released while it runs.")
      .def(py::init<const WalkingParams&>(), py::arg("params"), "Validate params (ValueError naming the field).")
      .def("reset", &WalkingPlanner::reset, py::arg("t0"), py::arg("state"), py::call_guard<py::gil_scoped_release>(),
           "Standing start: both feet planted at the measured positions; steps (right foot first) when "
           "the commanded speed is non-zero. Runs one update; returns its PlannerStatus.")
      .def(
          "reset_single_support",
          [](WalkingPlanner& p, double t0, const PlannerInput& state, Foot stance_foot,
             const Eigen::Ref<const Vec>& swing_foot_vel) {
            const Vec3 v = to_vec3(swing_foot_vel, "swing_foot_vel");
            py::gil_scoped_release release;
            return p.reset_single_support(t0, state, stance_foot, v);
          },
          py::arg("t0"), py::arg("state"), py::arg("stance_foot"), py::arg("swing_foot_vel"),
          "Hand-over from running: stance_foot touched down at t0, the other foot in the air at "
          "state.foot_pos moving with swing_foot_vel (3,). Runs one update.")
      .def("update", &WalkingPlanner::update, py::arg("t"), py::arg("state"), py::call_guard<py::gil_scoped_release>(),
           "One tick at time t from the measured PlannerInput; returns a PlannerStatus.")
      .def(
          "update_arrays",
          [](WalkingPlanner& p, double t, const Eigen::Ref<const Vec>& com_pos, const Eigen::Ref<const Vec>& com_vel,
             const Eigen::Ref<const RowMat>& foot_pos) {
            PlannerInput in;
            in.com_pos = to_vec3(com_pos, "com_pos");
            in.com_vel = to_vec3(com_vel, "com_vel");
            in.foot_pos = array_to_feet(foot_pos, "foot_pos");
            py::gil_scoped_release release;
            return p.update(t, in);
          },
          py::arg("t"), py::arg("com_pos"), py::arg("com_vel"), py::arg("foot_pos"),
          "update() from numpy arrays: com_pos/vel (3,), foot_pos (2, 3) [left; right].")
      .def(
          "set_velocity",
          [](WalkingPlanner& p, const Eigen::Ref<const Vec>& v) { p.set_velocity(to_vec3(v, "v_ref")); },
          py::arg("v_ref"), "New target speed (3,) (z ignored), ramped by acc_max_mps2 from the next update.")
      .def("request_stop", &WalkingPlanner::request_stop,
           "Ramp to zero, place the last foot beside the stance foot, bring the DCM to the centre and stand.")
      .def_property_readonly("output", &WalkingPlanner::output, py::return_value_policy::reference_internal,
                             "WalkingOutput of the last update (overwritten by the next one)")
      .def_property_readonly("params", &WalkingPlanner::params, py::return_value_policy::copy,
                             "a copy of the parameters (phase times rounded to whole ticks)")
      .def(
          "sample_plan",
          [](const WalkingPlanner& p, double tau) {
            Vec2 xi, xid, r;
            p.sample_plan(tau, xi, xid, r);
            return py::make_tuple(xi, xid, r);
          },
          py::arg("tau"), "DCM reference, its velocity and the reference CMP tau s after the last update.")
      .def("command_at", &WalkingPlanner::command_at, py::arg("t"), "ramped command at absolute time t (2,), m/s");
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
      .value("QP_FAILED", planner::PlannerStatus::kQpFailed)
      .value("DIVERGED", planner::PlannerStatus::kDiverged, "walking: the DCM error exceeds dcm_error_max_m");
  pm.def("to_string", py::overload_cast<planner::PlannerStatus>(&planner::to_string), py::arg("status"),
         "Name of a PlannerStatus.");
  pm.attr("MAX_PREVIEW") = planner::kMaxPreview;
  pm.attr("MAX_FOCUS_SAMPLES") = planner::kMaxFocusSamples;

#define RW(name) .def_readwrite(#name, &PlannerParams::name, field_doc<PlannerParams>(#name))
  py::class_<PlannerParams> params_cls(pm, "PlannerParams",
                                       "Planner parameters, SI units; defaults from thesis Tables A.1/A.2 "
                                       "with optimal footsteps. fields() describes every attribute; "
                                       "validate() or RunningPlanner(params) raise ValueError naming a "
                                       "bad field.");
  params_cls.def(py::init<>())
      RW(mass_kg)
      RW(gravity)
      RW(dt_s)
      RW(n_preview)
      RW(stance_time_s)
      RW(flight_time_s)
      RW(z_td_des_m)
      RW(z_floor_m)
      RW(n_focus_samples)
      RW(v_ref)
      RW(chidot_to_n_des)
      RW(chiddot_to_n_des)
      RW(step_width_nominal_m)
      RW(swing_apex_height_m)
      RW(foot_height_m)
      RW(min_replan_stance_s)
      RW(footstep_mode)
      RW(desired_pattern)
      RW(gait)
      RW(alpha_ft)
      RW(alpha_ft_first_stance)
      RW(alpha_v)
      RW(step_length_max_m)
      RW(step_width_min_m)
      RW(step_width_max_m)
      RW(foot_length_m)
      RW(foot_width_m)
      RW(region_polygon_edges)
      RW(cop_adaptation)
      RW(step_timing)
      RW(stance_time_min_s)
      RW(stance_time_max_s)
      RW(timing_step_s)
      RW(timing_min_gain)
      RW(timing_freeze_s)
      RW(timing_cost_min)
      RW(lateral_recovery)
      RW(lateral_width_min_m)
      RW(lateral_cost_min)
      RW(lateral_timing)
      RW(reanchor_on_error)
      RW(reanchor_dv_mps)
      RW(reanchor_decel_mps2)
      RW(reanchor_v_max_mps);
#undef RW
  bind_field_table(params_cls);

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
                            "Planner output of one tick; references at t + dt. Arrays are live "
                            "read-only numpy views into the planner (the next update overwrites "
                            "them: copy() to keep one); scalars are values.")
      .def_property_readonly("com_pos", vec_view(&PlannerOutput::com_pos), "reference CoM position (3,), m")
      .def_property_readonly("com_vel", vec_view(&PlannerOutput::com_vel), "reference CoM velocity (3,), m/s")
      .def_property_readonly("com_acc", vec_view(&PlannerOutput::com_acc), "reference CoM acceleration (3,), m/s^2")
      .def_property_readonly("leg_force", vec_view(&PlannerOutput::leg_force), "F_leg = m (a + [0, 0, g]) (3,), N")
      .def_property_readonly("foot_pos", feet_view(&PlannerOutput::foot_pos),
                             "foot reference positions (2, 3) [left; right], m")
      .def_property_readonly("foot_vel", feet_view(&PlannerOutput::foot_vel), "foot reference velocities (2, 3), m/s")
      .def_property_readonly("foot_acc", feet_view(&PlannerOutput::foot_acc),
                             "foot reference accelerations (2, 3), m/s^2")
      .def_property_readonly("foot_contact", contact_view(&PlannerOutput::foot_contact),
                             "planned contact [left, right] at t + dt (2,), bool")
      .def_readonly("subphase", &PlannerOutput::subphase, "Subphase of the plan at t + dt (tick clock)")
      .def_readonly("stance_foot", &PlannerOutput::stance_foot, "stance foot of preview phase 1")
      .def_readonly("phase_count", &PlannerOutput::phase_count, "completed phases since reset")
      .def_readonly("phase_time_s", &PlannerOutput::phase_time_s, "t_p,1 at time t, s")
      .def_readonly("tick", &PlannerOutput::tick, "tick of time t: round(t / dt)")
      .def_readonly("phase_tick", &PlannerOutput::phase_tick, "t_p,1 in ticks")
      .def_readonly("phase_ticks", &PlannerOutput::phase_ticks, "T_p,1 in ticks (step timing may change it)")
      .def_readonly("next_touchdown_tick", &PlannerOutput::next_touchdown_tick, "tick of phase 2's touch-down")
      .def_readonly("timing_cost", &PlannerOutput::timing_cost, "footstep cost (eq. 4.1 terms) of the last re-plan")
      .def_readonly("lateral_cost", &PlannerOutput::lateral_cost, "its lateral (y) share")
      .def_readonly("lateral_recovery", &PlannerOutput::lateral_recovery, "the lateral recovery is on")
      .def_property_readonly("cop", vec_view(&PlannerOutput::cop), "force focus point of phase 1 (2,), m")
      .def_readonly("status", &PlannerOutput::status, "PlannerStatus of the producing update")
      .def_readonly("replanned", &PlannerOutput::replanned, "False when the optional near-take-off guard held the plan")
      .def_readonly("qp_iterations", &PlannerOutput::qp_iterations, "footstep QP iterations (0: analytic)")
      .def_readonly("n", &PlannerOutput::n, "number of preview phases")
      .def_property_readonly("footstep_target", horizon_view<2>(&PlannerOutput::footstep_target),
                             "target footsteps (2, n), m")
      .def_property_readonly("footstep_desired", horizon_view<2>(&PlannerOutput::footstep_desired),
                             "desired footsteps (2, n), m")
      .def_property_readonly("touch_down", horizon_view<6>(&PlannerOutput::touch_down),
                             "touch-down waypoints (6, n): [pos; vel]")
      .def_property_readonly("take_off", horizon_view<6>(&PlannerOutput::take_off),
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
          "set_velocity",
          [](RunningPlanner& p, const Eigen::Ref<const Vec>& v) { p.set_velocity(to_vec3(v, "v_ref")); },
          py::arg("v_ref"), "a new commanded CoM velocity (3,) from the next update (z ignored)")
      .def_property_readonly("commanded_velocity", &RunningPlanner::commanded_velocity,
                             "the command of set_velocity() (2,); params.v_ref is the effective one")
      .def_property_readonly("reanchored", &RunningPlanner::reanchored,
                             "the effective command is re-anchored (PlannerParams.reanchor_on_error)")
      .def_property_readonly("reanchor_count", &RunningPlanner::reanchor_count,
                             "speed re-anchorings since reset")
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
          "G (2n, n) of S_TO = G X_ft + h (per axis, same G for x and y; positions relative to affine_origin)")
      .def_property_readonly(
          "affine_h", [](const RunningPlanner& p) { const int n = p.affine().n; return Mat(p.affine().h.topRows(2 * n)); },
          "h (2n, 2): columns x, y (positions relative to affine_origin)")
      .def_property_readonly(
          "affine_origin", [](const RunningPlanner& p) { return Vec2(p.horizon_inputs().origin); },
          "xy of the horizon's frame (the last stance foot): S_TO - [origin; 0] = G (X - origin) + h (2,), m");

  expose_walking(pm);
}

}  // namespace runsim::bindings
