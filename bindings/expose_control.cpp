/// \file expose_control.cpp
/// pybind11 bindings of runsim::control (the running controller as one step) and runsim::mujoco
/// (the C++ closed loop). Thin: argument checks only.
///
/// Copies: Measurement's arrays are numpy views into the C++ struct (fill them in place, no copy
/// per tick); the closed loop's log channels are views of its preallocated buffers. step() and
/// ClosedLoop.run() release the GIL.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "params_binding.hpp"
#include "runsim/control/balance_controller.hpp"
#include "runsim/control/running_controller.hpp"
#ifdef RUNSIM_EXPOSE_MUJOCO
#include "runsim/mujoco/closed_loop.hpp"
#endif

namespace py = pybind11;

namespace runsim::bindings {

namespace {
using control::Command;
using control::ContactSettings;
using control::ControllerSettings;
using control::Measurement;
using control::PlannerSwitchSettings;
using control::ComEstimatorSettings;
using control::RunningController;
using control::SwingSettings;
using control::SwingXy;
using control::TouchdownStats;

/// A writable numpy view of an Eigen matrix owned by `owner` (kept alive by the array).
template <typename M>
py::array view(M& mat, py::handle owner) {
  using S = typename M::Scalar;
  constexpr bool row_major = M::IsRowMajor || M::ColsAtCompileTime == 1;
  const auto rows = static_cast<py::ssize_t>(mat.rows()), cols = static_cast<py::ssize_t>(mat.cols());
  if (M::ColsAtCompileTime == 1)
    return py::array(py::dtype::of<S>(), {rows}, {static_cast<py::ssize_t>(sizeof(S))}, mat.data(), owner);
  static_assert(row_major, "views of row-major matrices only");
  return py::array(py::dtype::of<S>(), {rows, cols},
                   {static_cast<py::ssize_t>(sizeof(S) * cols), static_cast<py::ssize_t>(sizeof(S))}, mat.data(),
                   owner);
}

py::dict stats_dict(const TouchdownStats& s) {
  py::dict d;
  d["early"] = s.early;
  d["late"] = s.late;
  d["forced"] = s.forced;
  d["count"] = s.count;
  d["offset_sum_s"] = s.offset_sum_s;
  d["offset_min_s"] = s.offset_min_s;
  d["offset_max_s"] = s.offset_max_s;
  return d;
}

#ifdef RUNSIM_EXPOSE_MUJOCO
/// The raw mjModel/mjData behind a mujoco.MjModel/MjData of the Python package this extension
/// was built against (same release: the process holds one MuJoCo).
template <typename T>
T* address_of(const py::object& obj, const char* what) {
  py::module_ mj = py::module_::import("mujoco");
  const std::string version = py::str(mj.attr("__version__"));
  const std::string built = std::to_string(mjVERSION_HEADER / 1000000) + "." +
                            std::to_string(mjVERSION_HEADER / 1000 % 1000) + "." + std::to_string(mjVERSION_HEADER % 1000);
  if (version.rfind(built, 0) != 0)
    throw std::runtime_error("runsim was built against mujoco " + built + " but mujoco " + version +
                             " is imported: reinstall runsim with the pinned mujoco");
  if (!py::isinstance(obj, mj.attr(what)))
    throw std::invalid_argument(std::string(what) + ": expected a mujoco." + what + ", got " +
                                std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  return reinterpret_cast<T*>(obj.attr("_address").cast<std::uintptr_t>());
}

/// An MjData made for this model (sizes agree), else ValueError.
void check_pair(const mjModel* m, const py::object& data) {
  const auto n = [&](const char* a) { return py::len(data.attr(a)); };
  if (static_cast<int>(n("qpos")) != m->nq || static_cast<int>(n("qvel")) != m->nv ||
      static_cast<int>(n("ctrl")) != m->nu)
    throw std::invalid_argument("MjData: not made from this MjModel (qpos/qvel/ctrl sizes differ)");
}
#endif
}  // namespace

void expose_control(py::module_& parent) {
  py::module_ m = parent.def_submodule("control", "The running controller as one step (runsim::control)");

  py::enum_<SwingXy>(m, "SwingXy", "Horizontal swing reference")
      .value("PLANNER", SwingXy::kPlanner, "the planner's quintic")
      .value("BLEND", SwingXy::kBlend, "restart at the measured foot state, blend back into the planner's")
      .value("REBASE", SwingXy::kRebase, "a quintic re-planned each tick from its own state to the target");

  py::class_<ContactSettings> contact_cls(m, "ContactSettings", "Contact switch between planned and measured contacts");
  contact_cls.def(py::init<>())
      .def_readwrite("early_touchdown", &ContactSettings::early_touchdown)
      .def_readwrite("early_fraction", &ContactSettings::early_fraction)
      .def_readwrite("late_timeout_s", &ContactSettings::late_timeout_s)
      .def_readwrite("unload_lead_s", &ContactSettings::unload_lead_s);
  bind_field_table(contact_cls);
  py::class_<SwingSettings> swing_cls(m, "SwingSettings", "Swing-foot reference on top of the planner's spline");
  swing_cls.def(py::init<>())
      .def_readwrite("landing_velocity_mps", &SwingSettings::landing_velocity_mps)
      .def_readwrite("late_descent_mps", &SwingSettings::late_descent_mps)
      .def_readwrite("lift_velocity_mps", &SwingSettings::lift_velocity_mps)
      .def_readwrite("swing_xy", &SwingSettings::swing_xy)
      .def_readwrite("swing_xy_lead_s", &SwingSettings::swing_xy_lead_s);
  bind_field_table(swing_cls);
  py::class_<PlannerSwitchSettings> switch_cls(m, "PlannerSwitchSettings", "One planner switch at a left touch-down");
  switch_cls.def(py::init<>())
      .def_readwrite("enabled", &PlannerSwitchSettings::enabled)
      .def_readwrite("after_s", &PlannerSwitchSettings::after_s)
      .def_readwrite("cop_adaptation", &PlannerSwitchSettings::cop_adaptation);
  bind_field_table(switch_cls);
  py::enum_<control::GaitKind>(m, "GaitKind", "The gaits behind the controller step")
      .value("RUNNING", control::GaitKind::kRunning, "the running planner, single-stance footsteps")
      .value("HOPPING", control::GaitKind::kHopping, "the running planner with double-stance footsteps (alone only)")
      .value("WALKING", control::GaitKind::kWalking, "the DCM walking planner")
      .value("STANDING", control::GaitKind::kStanding, "walking brought to a stop, both feet down");
  py::class_<control::GaitSegment>(m, "GaitSegment", "From t_s on: this gait at this commanded speed")
      .def(py::init([](double t_s, control::GaitKind gait, const Vec3& v_ref) {
             return control::GaitSegment{t_s, gait, v_ref};
           }),
           py::arg("t_s"), py::arg("gait"), py::arg("v_ref"))
      .def_readwrite("t_s", &control::GaitSegment::t_s)
      .def_readwrite("gait", &control::GaitSegment::gait)
      .def_readwrite("v_ref", &control::GaitSegment::v_ref);
  py::class_<control::GaitSchedule>(m, "GaitSchedule",
                                    "Gaits and commanded speeds over time (cpp/control/gait_schedule.hpp)")
      .def(py::init<>())
      .def_readwrite("acc_mps2", &control::GaitSchedule::acc_mps2)
      .def_property_readonly("n", [](const control::GaitSchedule& g) { return g.n; })
      .def(
          "add",
          [](control::GaitSchedule& g, const control::GaitSegment& s) {
            if (!g.add(s))
              throw std::invalid_argument("GaitSchedule: at most " + std::to_string(control::kMaxGaitSegments) +
                                          " segments");
          },
          py::arg("segment"))
      .def("segments",
           [](const control::GaitSchedule& g) {
             return std::vector<control::GaitSegment>(g.segments.begin(), g.segments.begin() + g.n);
           })
      .def("active", &control::GaitSchedule::active, py::arg("t"))
      .def("validate", &control::GaitSchedule::validate);
  py::class_<ComEstimatorSettings> est_cls(m, "ComEstimatorSettings", "CoM estimate given to the planner");
  est_cls.def(py::init<>())
      .def_readwrite("enabled", &ComEstimatorSettings::enabled)
      .def_readwrite("vel_time_constant_s", &ComEstimatorSettings::vel_time_constant_s)
      .def_readwrite("pos_time_constant_s", &ComEstimatorSettings::pos_time_constant_s)
      .def_readwrite("use_wbc_forces", &ComEstimatorSettings::use_wbc_forces);
  bind_field_table(est_cls);
  py::class_<control::FrictionObserverSettings> fo_cls(m, "FrictionObserverSettings",
                                                        "online floor-friction estimate from stance slip");
  fo_cls.def(py::init<>())
      .def_readwrite("enabled", &control::FrictionObserverSettings::enabled)
      .def_readwrite("slip_speed_mps", &control::FrictionObserverSettings::slip_speed_mps)
      .def_readwrite("slip_time_s", &control::FrictionObserverSettings::slip_time_s)
      .def_readwrite("min_normal_force_n", &control::FrictionObserverSettings::min_normal_force_n)
      .def_readwrite("min_corner_share", &control::FrictionObserverSettings::min_corner_share)
      .def_readwrite("ratio_factor", &control::FrictionObserverSettings::ratio_factor)
      .def_readwrite("mu_min", &control::FrictionObserverSettings::mu_min)
      .def_readwrite("max_pyramid_share", &control::FrictionObserverSettings::max_pyramid_share)
      .def_readwrite("drive_low_friction_switch", &control::FrictionObserverSettings::drive_low_friction_switch)
      .def_readwrite("step_factor", &control::FrictionObserverSettings::step_factor);
  bind_field_table(fo_cls);
  py::class_<control::FrictionObserverInput>(m, "FrictionObserverInput", "one tick of the friction observer's input")
      .def(py::init<>())
      .def_readwrite("contact_scale", &control::FrictionObserverInput::contact_scale)
      .def_readwrite("sole_contact", &control::FrictionObserverInput::sole_contact)
      .def_readwrite("point_vel", &control::FrictionObserverInput::point_vel)
      .def_readwrite("force", &control::FrictionObserverInput::force)
      .def_readwrite("pyramid_mu", &control::FrictionObserverInput::pyramid_mu);
  py::class_<control::FrictionObserver>(m, "FrictionObserver", "floor friction estimate, lowered by stance slip")
      .def(py::init<const control::FrictionObserverSettings&, double, double>(), py::arg("settings"), py::arg("dt_s"),
           py::arg("mu_told"))
      .def("update", [](control::FrictionObserver& o, const control::FrictionObserverInput& in, double t) {
             return o.update(in, t).changed; }, py::arg("input"), py::arg("t"), "One tick; True if it lowered mu.")
      .def("reset", &control::FrictionObserver::reset)
      .def_property_readonly("mu", &control::FrictionObserver::mu)
      .def_property_readonly("events", [](const control::FrictionObserver& o) { return o.output().events; })
      .def_property_readonly("last_ratio", [](const control::FrictionObserver& o) { return o.output().last_ratio; })
      .def_property_readonly("first_event_s", [](const control::FrictionObserver& o) { return o.output().first_event_s; })
      .def_property_readonly("first_ratio", [](const control::FrictionObserver& o) { return o.output().first_ratio; })
      .def_property_readonly("ignored", [](const control::FrictionObserver& o) { return o.output().ignored; })
      .def_property_readonly("sliding", [](const control::FrictionObserver& o) { return o.output().sliding; })
      .def_property_readonly("slip_ticks", &control::FrictionObserver::slip_ticks);
  py::class_<control::PushGateSettings> pg_cls(m, "PushGateSettings",
                                                "when the WBC's torso push gains act: a measured sideways push");
  pg_cls.def(py::init<>())
      .def_readwrite("lateral_dv_min_mps", &control::PushGateSettings::lateral_dv_min_mps)
      .def_readwrite("window_s", &control::PushGateSettings::window_s)
      .def_readwrite("hold_s", &control::PushGateSettings::hold_s)
      .def_readwrite("lateral_share_min", &control::PushGateSettings::lateral_share_min);
  bind_field_table(pg_cls);
  py::class_<ControllerSettings>(m, "ControllerSettings", "Settings of the controller's own glue")
      .def(py::init<>())
      .def_readwrite("contact", &ControllerSettings::contact)
      .def_readwrite("swing", &ControllerSettings::swing)
      .def_readwrite("planner_switch", &ControllerSettings::planner_switch)
      .def_readwrite("schedule", &ControllerSettings::schedule)
      .def_readwrite("walking", &ControllerSettings::walking)
      .def_readwrite("com_estimator", &ControllerSettings::com_estimator)
      .def_readwrite("friction_observer", &ControllerSettings::friction_observer)
      .def_readwrite("push_gate", &ControllerSettings::push_gate)
      .def("validate", &ControllerSettings::validate);

  py::enum_<control::BalanceMode>(m, "BalanceMode", "What the balance controller does (cpp/control/balance_controller.hpp)")
      .value("STAND", control::BalanceMode::kStand, "hold the CoM over the centre of the support polygon")
      .value("SWING", control::BalanceMode::kSwing, "shift the CoM over the left foot, swing the right foot, put it down");
  py::class_<control::BalanceSettings> balance_cls(m, "BalanceSettings",
                                                   "CoM PD gains and the swing schedule of the balance controller");
  balance_cls.def(py::init<>())
      .def_readwrite("mode", &control::BalanceSettings::mode)
      .def_readwrite("kp_com", &control::BalanceSettings::kp_com)
      .def_readwrite("kd_com", &control::BalanceSettings::kd_com)
      .def_readwrite("shift_time_s", &control::BalanceSettings::shift_time_s)
      .def_readwrite("settle_time_s", &control::BalanceSettings::settle_time_s)
      .def_readwrite("swing_time_s", &control::BalanceSettings::swing_time_s)
      .def_readwrite("step_m", &control::BalanceSettings::step_m)
      .def_readwrite("apex_m", &control::BalanceSettings::apex_m)
      .def_readwrite("com_margin_m", &control::BalanceSettings::com_margin_m);
  bind_field_table(balance_cls);

  py::class_<Measurement>(m, "Measurement",
                          "The measured state and dynamics of one tick. The array attributes are "
                          "writable numpy views into the C++ struct: fill them in place (a[:] = ...).")
      .def(py::init<int, int>(), py::arg("nv"), py::arg("n_links"))
      .def_readonly("nv", &Measurement::nv)
      .def_readonly("n_links", &Measurement::n_links)
      .def_property_readonly("com_pos", [](py::object self) { return view(self.cast<Measurement&>().com_pos, self); })
      .def_property_readonly("com_vel", [](py::object self) { return view(self.cast<Measurement&>().com_vel, self); })
      .def_property(
          "sole_contact", [](const Measurement& s) { return s.sole_contact; },
          [](Measurement& s, std::array<bool, 2> v) { s.sole_contact = v; })
      .def_property_readonly("M", [](py::object self) { return view(self.cast<Measurement&>().M, self); })
      .def_property_readonly("h", [](py::object self) { return view(self.cast<Measurement&>().h, self); })
      .def_property_readonly("qvel", [](py::object self) { return view(self.cast<Measurement&>().qvel, self); })
      .def_property_readonly("J_feet", [](py::object self) { return view(self.cast<Measurement&>().J_feet, self); })
      .def_property_readonly("dJqd_feet", [](py::object self) { return view(self.cast<Measurement&>().dJqd_feet, self); })
      .def_property_readonly("foot_pos", [](py::object self) { return view(self.cast<Measurement&>().foot_pos, self); })
      .def_property_readonly("foot_rot", [](py::object self) { return view(self.cast<Measurement&>().foot_rot, self); })
      .def_property_readonly("J_torso", [](py::object self) { return view(self.cast<Measurement&>().J_torso, self); })
      .def_property_readonly("dJqd_torso", [](py::object self) { return view(self.cast<Measurement&>().dJqd_torso, self); })
      .def_property_readonly("torso_rot", [](py::object self) { return view(self.cast<Measurement&>().torso_rot, self); })
      .def_property_readonly("J_link", [](py::object self) { return view(self.cast<Measurement&>().J_link, self); })
      .def_property_readonly("dJqd_link", [](py::object self) { return view(self.cast<Measurement&>().dJqd_link, self); });

  py::class_<RunningController>(m, "RunningController",
                                "planner -> swing/contact references -> WBC, one step per control period")
      .def(py::init<const wbc::WbcModel&, const planner::PlannerParams&, const wbc::WbcSettings&,
                    const ControllerSettings&>(),
           py::arg("model"), py::arg("planner"), py::arg("wbc"), py::arg("settings") = ControllerSettings(),
           "Raises ValueError naming a bad parameter.")
      .def(
          "step",
          [](RunningController& c, const Measurement& meas) {
            if (meas.nv != c.wbc().model().nv || meas.n_links != c.wbc().model().n_links)
              throw std::invalid_argument("step: Measurement sizes do not match the controller's model");
            py::gil_scoped_release release;
            c.step(meas);
          },
          py::arg("measurement"), "One tick at t = tick * dt (releases the GIL); the command is in tau.")
      .def("reset", &RunningController::reset)
      .def_property_readonly("tick", &RunningController::tick)
      .def_property_readonly("dt", &RunningController::dt)
      .def_property_readonly("tau", [](const RunningController& c) { return c.command().tau; })
      .def_property_readonly("wbc_status", [](const RunningController& c) { return c.command().wbc_status; })
      .def_property_readonly("planner_status", [](const RunningController& c) { return c.command().planner_status; })
      .def_property_readonly("plan", &RunningController::plan, py::return_value_policy::reference_internal)
      .def_property_readonly("wbc", &RunningController::wbc, py::return_value_policy::reference_internal)
      .def_property_readonly("friction_observer", &RunningController::friction_observer,
                             py::return_value_policy::reference_internal)
      .def("stance", [](const RunningController& c, int f) { return c.contact_switch(f).stance(); }, py::arg("foot"))
      .def("foot_reference", [](const RunningController& c, int f) { return Vec3(c.foot_reference(f)); }, py::arg("foot"))
      .def("touchdown_stats", [](const RunningController& c, int f) { return stats_dict(c.contact_switch(f).stats()); },
           py::arg("foot"))
      .def_property_readonly("push_state", &RunningController::push_state,
                             "the push state sent to the WBC this tick (PushGateSettings)")
      .def_property_readonly("lateral_push_dv", &RunningController::lateral_push_dv,
                             "the measured lateral push of this tick, m/s (PushGateSettings)")
      .def_property_readonly("planner_switch_time", &RunningController::planner_switch_time)
      .def_property_readonly("gait", &RunningController::gait, "the active gait")
      .def_property_readonly(
          "walking_plan",
          [](const RunningController& c) -> const planner::WalkingOutput* {
            return c.walking_planner() ? &c.walking_planner()->output() : nullptr;
          },
          py::return_value_policy::reference_internal, "the walking planner's output (None: the schedule does not walk)")
      .def_property_readonly("gait_switch_time", &RunningController::gait_switch_time,
                             "time of the last gait hand-over (NaN: none)")
      .def_property_readonly("planner_ns", &RunningController::planner_ns, "accumulated planner time, ns")
      .def_property_readonly("wbc_ns", &RunningController::wbc_ns, "accumulated WBC time (references + QP), ns");

#ifdef RUNSIM_EXPOSE_MUJOCO
  using mujoco::ClosedLoop;
  using mujoco::FallSettings;
  using mujoco::LoopSettings;
  using mujoco::LoopStatus;
  using mujoco::PushSettings;
  py::module_ mj = parent.def_submodule("mujoco", "The MuJoCo plant and closed loop in C++ (runsim::mujoco)");
  mj.attr("MUJOCO_VERSION_HEADER") = mjVERSION_HEADER;
  mj.def("mujoco_version", []() { return std::string(mj_versionString()); },
         "Version of the libmujoco loaded in this process.");
  py::enum_<LoopStatus>(mj, "LoopStatus", "Why the closed loop stopped")
      .value("RUNNING", LoopStatus::kRunning)
      .value("COMPLETED", LoopStatus::kCompleted)
      .value("NON_FINITE", LoopStatus::kNonFinite)
      .value("FELL_HEIGHT", LoopStatus::kFellHeight)
      .value("FELL_TILT", LoopStatus::kFellTilt)
      .value("FELL_CONTACT", LoopStatus::kFellContact);
  mj.def("to_string", [](LoopStatus s) { return std::string(mujoco::to_string(s)); });
  using mujoco::SetPushStatus;
  py::enum_<SetPushStatus>(mj, "SetPushStatus", "Outcome of ClosedLoop.set_push")
      .value("OK", SetPushStatus::kOk)
      .value("INVALID", SetPushStatus::kInvalid)
      .value("TOO_LATE", SetPushStatus::kTooLate);
  mj.def("to_string", [](SetPushStatus s) { return std::string(mujoco::to_string(s)); });
  py::class_<PushSettings>(mj, "PushSettings", "A push on the torso, scheduled by the planner's phase clock")
      .def(py::init<>())
      .def_readwrite("force", &PushSettings::force)
      .def_readwrite("duration_s", &PushSettings::duration_s)
      .def_readwrite("stance_foot", &PushSettings::stance_foot)
      .def_readwrite("after_s", &PushSettings::after_s);
  py::class_<FallSettings>(mj, "FallSettings", "When the robot has fallen (docs/metrics.md)")
      .def(py::init<>())
      .def_readwrite("fall_height_m", &FallSettings::fall_height_m)
      .def_readwrite("fall_tilt_deg", &FallSettings::fall_tilt_deg)
      .def_readwrite("body_contact", &FallSettings::body_contact);
  using mujoco::PerturbSettings;
  py::class_<PerturbSettings>(mj, "PerturbSettings", "Sensing noise and actuation delay (runsim.sim.perturb)")
      .def(py::init<>())
      .def_readwrite("com_noise_m", &PerturbSettings::com_noise_m)
      .def_readwrite("com_vel_noise_mps", &PerturbSettings::com_vel_noise_mps)
      .def_readwrite("actuation_delay_ticks", &PerturbSettings::actuation_delay_ticks)
      .def_readwrite("seed", &PerturbSettings::seed);
  py::class_<LoopSettings>(mj, "LoopSettings", "Substeps, the push schedule, the fall test, noise and delay")
      .def(py::init<>())
      .def_readwrite("substeps", &LoopSettings::substeps)
      .def_readwrite("push", &LoopSettings::push)
      .def_readwrite("fall", &LoopSettings::fall)
      .def_readwrite("perturb", &LoopSettings::perturb);
  using mujoco::KangarooPlant;
  py::class_<KangarooPlant>(mj, "KangarooPlant",
                            "The biped in MuJoCo as the controller's plant: fills a Measurement through MuJoCo's C API. "
                            "Takes a mujoco.MjModel and MjData (kept alive).")
      .def(py::init([](py::object model, py::object data) {
             const mjModel* m = address_of<const mjModel>(model, "MjModel");
             check_pair(m, data);
             return std::make_unique<KangarooPlant>(m, address_of<mjData>(data, "MjData"));
           }),
           py::arg("model"), py::arg("data"), py::keep_alive<1, 2>(), py::keep_alive<1, 3>())
      .def(
          "gather",
          [](KangarooPlant& p, Measurement& meas) {
            if (meas.nv != p.nv() || meas.n_links != p.n_links())
              throw std::invalid_argument("gather: Measurement sizes do not match the model");
            p.gather(meas);
          },
          py::arg("measurement"), "Fill the measurement from the current MjData (after mj_step1 or mj_forward).")
      .def_property_readonly("body_contact", &KangarooPlant::body_contact)
      .def_property_readonly("foot_height", &KangarooPlant::foot_height)
      .def_property_readonly("nv", &KangarooPlant::nv)
      .def_property_readonly("n_links", &KangarooPlant::n_links)
      .def("wbc_model", &KangarooPlant::wbc_model)
      .def("sole_normal_forces", [](const KangarooPlant& p) {
        double f[2];
        p.sole_normal_forces(f);
        return Vec2(f[0], f[1]);
      });
  py::class_<ClosedLoop>(mj, "ClosedLoop",
                         "KangarooPlant -> RunningController -> MuJoCo at 1 kHz, logged into preallocated buffers. "
                         "Takes a mujoco.MjModel and MjData (kept alive by the loop) whose initial state is set. "
                         "ClosedLoop.balance(...) builds the same loop around the BalanceController (stand, push, swing).")
      .def(py::init([](py::object model, py::object data, const planner::PlannerParams& p,
                       const wbc::WbcSettings& w, const ControllerSettings& c, const LoopSettings& l, int capacity,
                       py::object nominal) {
             const mjModel* mn = nominal.is_none() ? nullptr : address_of<const mjModel>(nominal, "MjModel");
             const mjModel* m = address_of<const mjModel>(model, "MjModel");
             check_pair(m, data);
             return std::make_unique<ClosedLoop>(m, address_of<mjData>(data, "MjData"), p, w, c, l, capacity, mn);
           }),
           py::arg("model"), py::arg("data"), py::arg("planner"), py::arg("wbc"), py::arg("controller"),
           py::arg("loop"), py::arg("capacity"), py::arg("nominal_model") = py::none(), py::keep_alive<1, 2>(),
           py::keep_alive<1, 3>(), py::keep_alive<1, 9>(),
           "nominal_model: the MjModel the controller believes in when the simulated one carries model errors "
           "(None: the simulated model).")
      .def_static(
          "balance",
          [](py::object model, py::object data, const control::BalanceSettings& b, const wbc::WbcSettings& w,
             const LoopSettings& l, int capacity) {
            const mjModel* m = address_of<const mjModel>(model, "MjModel");
            check_pair(m, data);
            return std::make_unique<ClosedLoop>(m, address_of<mjData>(data, "MjData"), b, w, l, capacity);
          },
          py::arg("model"), py::arg("data"), py::arg("balance"), py::arg("wbc"), py::arg("loop"), py::arg("capacity"),
          py::keep_alive<0, 1>(), py::keep_alive<0, 2>(),
          "The balance loop (runsim mujoco stand | push | swing): KangarooPlant -> BalanceController -> MuJoCo, "
          "the same log, push schedule (at loop.push.after_s) and fall test. Raises ValueError naming a bad "
          "parameter.")
      .def(
          "run",
          [](ClosedLoop& l, int n) {
            py::gil_scoped_release release;
            return l.run(n);
          },
          py::arg("n"), "Run up to n more ticks (releases the GIL); returns the LoopStatus.")
      .def_property_readonly("ticks", &ClosedLoop::ticks)
      .def_property_readonly("status", &ClosedLoop::status)
      .def_property_readonly("fall_value", &ClosedLoop::fall_value)
      .def_property_readonly("foot_height", &ClosedLoop::foot_height)
      .def_property_readonly("push_start_tick", &ClosedLoop::push_start_tick)
      .def_property_readonly("push_ticks", &ClosedLoop::push_ticks)
      .def_property_readonly("push_earliest_tick", &ClosedLoop::push_earliest_tick,
                             "first tick at which the current push may start (t >= after_s); no earlier tick depends on it")
      .def("set_push", &ClosedLoop::set_push, py::arg("push"),
           "Replace the push schedule before it can have acted (no push started, every tick run before the new "
           "push's earliest tick); continuing then gives the run of a loop built with it, bit for bit. Returns a "
           "SetPushStatus (nothing changes unless OK).")
      .def_property_readonly("controller", &ClosedLoop::running_controller, py::return_value_policy::reference_internal,
                             "the RunningController (None in a balance loop)")
      .def_property_readonly(
          "lift_tick", [](const ClosedLoop& l) { return l.balance_controller() ? l.balance_controller()->lift_tick() : -1; },
          "balance swing: the tick the right foot switches to SWING (-1: none)")
      .def_property_readonly(
          "touchdown_tick",
          [](const ClosedLoop& l) { return l.balance_controller() ? l.balance_controller()->touchdown_tick() : -1; },
          "balance swing: the tick the right foot switches back to STANCE (-1: none)")
      .def_property_readonly("tau_max", [](const ClosedLoop& l) { return l.wbc().model().tau_max; })
      .def_property_readonly("controller_mass_kg", [](const ClosedLoop& l) { return l.wbc().model().mass; },
                             "the total mass of the controller's (nominal) model")
      .def(
          "timing",
          [](const ClosedLoop& l) {
            const auto& t = l.timing();
            py::dict d;
            d["physics_ns"] = t.physics_ns;
            d["gather_ns"] = t.gather_ns;
            d["controller_ns"] = t.controller_ns;
            const auto* c = l.running_controller();
            d["planner_ns"] = c ? c->planner_ns() : 0LL;
            d["wbc_ns"] = c ? c->wbc_ns() : l.balance_controller()->wbc_ns();
            d["log_ns"] = t.log_ns;
            return d;
          },
          "Accumulated wall time per stage over the ticks run, ns (physics = mj_step1 + mj_step2).")
      .def(
          "log_channels",
          [](py::object self) {
            ClosedLoop& l = self.cast<ClosedLoop&>();
            py::dict out;
            for (const auto& [name, buf] : l.log().channels()) out[py::str(name)] = view(*buf, self);
            return out;
          },
          "Every log channel as a (capacity, width) numpy view of the loop's buffer (rows filled: ticks).");
#endif
}

}  // namespace runsim::bindings
