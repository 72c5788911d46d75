/// \file running_controller.hpp
/// The running controller as one step (thesis Fig. 7.1):
///
///   Measurement -> RunningPlanner (CoM reference, contact plan, footsteps, CoP)
///               -> ContactSwitch + SwingReference per foot (swing/contact references)
///               -> WholeBodyController (inverse dynamics QP)  -> Command (torques)
///
/// It knows no simulator. A user with another simulator or a real robot fills a Measurement
/// each control period and calls step().
///
/// Conventions of the loop (ours, docs/mujoco_run.md): the tick k runs at t = k dt; the first
/// step() starts the planner at the touch-down of the left foot (phase 1 in stance) with the
/// right foot lifting, holds both feet at their measured poses and the torso upright. The
/// planner is fed the *reference* CoM acceleration of the previous tick as the measured one
/// (thesis ch. 7: accelerometers are noisy; zero at t = 0, Table A.4).
///
/// Gaits (gait_schedule.hpp): the schedule's first gait starts at tick 0 (walking: from standing,
/// both feet down). Hand-overs keep the data flow one way and reset the new planner from the
/// measured state: walk -> run at the first tick of a left single support (the right foot
/// lifting; thesis 7.2, Fig. 7.10), run -> walk at a left touch-down (single support on the left,
/// the right foot's swing re-timed to the walking plan), walk -> stand at once (the walking
/// planner's stop). Each tick the references of the active planner go to the WBC through one
/// GaitReference.
///
/// An optional planner switch (PlannerSwitchSettings) replaces the planner once, at the first
/// left touch-down at or after `after_s`, by one with another cop_adaptation; the new planner is
/// reset from the measured state (thesis 7.2 switches controllers at the start of a left stance).
///
/// Real-time contract: the constructor allocates and throws std::invalid_argument on bad
/// settings; step() does not allocate, throw or print.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "runsim/control/com_estimator.hpp"
#include "runsim/control/contact_switch.hpp"
#include "runsim/control/friction_observer.hpp"
#include "runsim/control/gait_schedule.hpp"
#include "runsim/control/measurement.hpp"
#include "runsim/control/swing_reference.hpp"
#include "runsim/planner/running_planner.hpp"
#include "runsim/planner/walking_planner.hpp"
#include "runsim/wbc/whole_body_controller.hpp"

namespace runsim::control {

/// Switch to a planner with another cop_adaptation once (thesis 7.2: at a left touch-down).
struct PlannerSwitchSettings {
  bool enabled = false;
  double after_s = 1.0;          ///< at the first left touch-down (planner clock) at or after this time
  bool cop_adaptation = false;   ///< cop_adaptation of the planner after the switch
  /// The field table (units, ranges, docs; runsim/common/field_info.hpp): the config's source.
  static const std::vector<FieldInfo<PlannerSwitchSettings>>& fields();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// The push state the WBC's torso gains are scheduled by (WbcSettings::kp/kd_torso_push; ours,
/// issue 12): a *measured* sideways push. The measured lateral push is the change of the planner's
/// CoM velocity (y, the CoM estimate when it is on) over the last window_s that the WBC's planned
/// contact forces do not explain:
///
///   dv_ext,y(t) = v_y(t) - v_y(t - window_s) - sum over the window of (sum_c f_c,y / m) dt
///
/// (the same prediction as the CoM estimate's; a push F for T >= window_s gives F window_s / m, a
/// push J in T <= window_s gives J / m at its end; the unpushed gait measured up to 0.10 m/s at
/// 2.75 m/s, forward / backward pushes up to 0.13, sideways ones 0.44 (70 N s in 0.8 s) and 1.0
/// (40 N s in 0.2 s)). The push state is on while the planner's lateral recovery is on, the lateral
/// share of its footstep cost was at least lateral_share_min on the tick it switched on, and
/// |dv_ext,y| was at least lateral_dv_min_mps within the last hold_s; it is latched until the
/// recovery switches off. lateral_dv_min_mps = 0 drops the measured push (with lateral_share_min
/// 0.5: the footstep-cost gate before it; with the default 0: the lateral recovery alone). Default
/// lateral_share_min 0 (the measured push alone; issue 12 probe: diagonal pushes such as 30 / 330 /
/// 210 deg in 0.2 s, which the share 0.5 left to the forward behaviour, gained 5-15 N s, 150 deg
/// 0.2 s lost 5; docs/mujoco_run.md "The gate: a measured push").
struct PushGateSettings {
  double lateral_dv_min_mps = 0.2;  ///< measured lateral push that opens the gate, m/s
  double window_s = 0.2;            ///< window of the measured lateral push, s (whole ticks)
  double hold_s = 0.5;              ///< a measured push opens the gate for this long after it, s
  double lateral_share_min = 0.0;   ///< lateral share of the footstep cost at the recovery's switch-on
  /// The field table (units, ranges, docs; runsim/common/field_info.hpp): the config's source.
  static const std::vector<FieldInfo<PushGateSettings>>& fields();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// Settings of the controller's own glue between planner and WBC.
struct ControllerSettings {
  ContactSettings contact;
  SwingSettings swing;
  PlannerSwitchSettings planner_switch;
  /// Gaits and commanded speeds over time (empty: the planner's gait and v_ref throughout).
  GaitSchedule schedule;
  /// The DCM walking planner's parameters (used when the schedule walks; dt_s must be the
  /// running planner's; its command ramp, acc_max_mps2, ramps the walking speed).
  planner::WalkingParams walking;
  ComEstimatorSettings com_estimator;  ///< the planner's CoM state: measured, or filtered (com_estimator.hpp)
  /// The WBC's floor friction: the told WbcSettings::mu, or lowered online by stance slip (friction_observer.hpp)
  FrictionObserverSettings friction_observer;
  /// When the WBC's torso push gains act: a measured sideways push (PushGateSettings)
  PushGateSettings push_gate;
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// The references of the active gait at t + dt, in one gait-agnostic form (what the WBC is sent,
/// and what the log records whichever planner made it).
struct GaitReference {
  GaitKind gait = GaitKind::kRunning;      ///< the active gait
  Vec3 v_cmd = Vec3::Zero();               ///< commanded CoM velocity given to the planner this tick
  Vec3 com_pos = Vec3::Zero(), com_vel = Vec3::Zero(), com_acc = Vec3::Zero();
  Vec3 leg_force = Vec3::Zero();           ///< m (com_acc + [0, 0, g]), N
  std::array<Vec3, 2> foot_pos{Vec3::Zero(), Vec3::Zero()};  ///< the planner's foot references
  std::array<Vec3, 2> foot_vel{Vec3::Zero(), Vec3::Zero()};
  std::array<Vec3, 2> foot_acc{Vec3::Zero(), Vec3::Zero()};
  std::array<bool, 2> foot_contact{true, true};  ///< planned contact of each foot at t + dt
  Vec2 cop = Vec2::Zero();                 ///< running: force focus point; walking: commanded CMP
  bool support = true;                     ///< running: stance subphase; walking: a foot planned down
  int stance_foot = 0;                     ///< running: phase 1's foot; walking: single-support foot
  int phase_count = 0;                     ///< running phases / walking steps since the gait started
  double phase_time_s = 0.0;               ///< time in the current phase / step, s
};

class RunningController {
 public:
  /// \param model     the robot for the WBC (nv, actuated dofs, limits, sole corners, mass)
  /// \param planner   planner parameters (planner.dt_s is the control period; foot_height_m the
  ///                  height of the foot point above the floor when standing)
  /// \param wbc       WBC weights, gains and limits (wbc.dt must equal planner.dt_s)
  RunningController(const wbc::WbcModel& model, const planner::PlannerParams& planner,
                    const wbc::WbcSettings& wbc, const ControllerSettings& settings = ControllerSettings());
  ~RunningController();
  RunningController(const RunningController&) = delete;
  RunningController& operator=(const RunningController&) = delete;

  /// One control tick at t = tick() dt from the measured state; returns the command.
  const Command& step(const Measurement& meas);

  /// Start again from tick 0 at the next step() (same settings): the first planner again (a
  /// planner switch is undone), contact switches and touch-down statistics cleared, the WBC's
  /// previous torques and warm start forgotten, the push state off, the friction estimate back at
  /// the told WbcSettings::mu (also in the WBC).
  void reset();

  // ---- state of the last step (overwritten by the next) ----
  int tick() const { return k_; }                 ///< ticks done
  double dt() const { return dt_; }
  const Command& command() const { return cmd_; }
  /// The current planner's output (after a planner switch this is the new planner's: take the
  /// reference again after each step rather than keeping it across ticks).
  const planner::PlannerOutput& plan() const { return planner_->output(); }
  const planner::RunningPlanner& planner() const { return *planner_; }
  /// The walking planner (nullptr when the schedule does not walk).
  const planner::WalkingPlanner* walking_planner() const { return walker_.get(); }
  /// The references of the active gait at t + dt (valid after the first step()).
  const GaitReference& reference() const { return ref_; }
  GaitKind gait() const { return active_; }
  /// Time of the last gait hand-over (NaN: none yet).
  double gait_switch_time() const { return gait_switched_at_s_; }
  const wbc::WholeBodyController& wbc() const { return wbc_; }
  const ContactSwitch& contact_switch(int foot) const { return sw_[static_cast<std::size_t>(foot)]; }
  /// Swing-foot position reference sent to the WBC (stale while the foot is in stance).
  const Vec3& foot_reference(int foot) const { return ref_pos_[static_cast<std::size_t>(foot)]; }
  /// The reference CoM acceleration fed back to the planner at the next tick.
  const Vec3& com_acc_feedback() const { return acc_fb_; }
  /// The CoM estimate given to the planners when settings().com_estimator.enabled.
  const ComEstimator& com_estimator() const { return com_est_; }
  /// The floor friction estimate given to the WBC when settings().friction_observer.enabled.
  const FrictionObserver& friction_observer() const { return friction_; }
  /// Accumulated wall time of the planner (update, switch) and of the WBC (references, QP) over
  /// every step() since construction, ns (steady_clock; for the benchmark's split).
  long long planner_ns() const { return planner_ns_; }
  long long wbc_ns() const { return wbc_ns_; }
  /// The push state sent to the WBC this tick (PushGateSettings).
  bool push_state() const { return push_state_; }
  /// The measured lateral push of this tick, dv_ext,y (PushGateSettings), m/s.
  double lateral_push_dv() const { return lat_dv_; }
  /// Time of the planner switch, NaN if none happened.
  double planner_switch_time() const { return switched_at_s_; }
  const ControllerSettings& settings() const { return settings_; }

 private:
  void start(const Measurement& meas);
  planner::PlannerInput planner_input(const Measurement& meas) const;
  /// The commanded speed of this tick from the schedule (rate-limited), and the gait asked for.
  void command_speed(double t);
  /// Copy the running planner's output into ref_.
  void reference_from_running(const planner::PlannerOutput& o);
  void reference_from_walking(const planner::WalkingOutput& o);
  /// Run the active planner for this tick, with the gait hand-overs (walk -> run at the first
  /// tick of a left single support, run -> walk at a left touch-down, walk -> stand at once).
  planner::PlannerStatus plan_tick(double t, const Measurement& meas);
  /// The running planner is at the first stance tick of a left touch-down.
  bool running_left_touchdown() const;
  /// The speed of the schedule segment command_speed() found this tick (the planner's v_ref
  /// without a schedule).
  Vec3 target_speed() const;
  /// The planned swing time of a foot lifting now in the active gait.
  double swing_time();
  /// The friction observer's tick (before the WBC's update): the stance feet's contact-point
  /// velocities and the forces of the last update; a lower estimate goes to the WBC.
  void observe_friction(double t, const Measurement& meas);

  ControllerSettings settings_;
  double dt_;
  double t_stance_, t_flight_;
  double gravity_;
  bool hopping_ = false;      ///< the running planner hops (double-stance footsteps)
  std::unique_ptr<planner::RunningPlanner> planner_, next_planner_;
  std::unique_ptr<planner::WalkingPlanner> walker_;
  wbc::WholeBodyController wbc_;
  std::array<ContactSwitch, 2> sw_;
  std::array<SwingReference, 2> swing_;
  std::array<bool, 2> planned_prev_{true, true};
  /// Step timing: phase 2's touch-down tick last seen for a foot in the air (-1: not yet seen
  /// since its lift-off); a change moves the switch's planned touch-down by the same ticks.
  std::array<std::int64_t, 2> td_tick_seen_{-1, -1};
  std::array<Vec3, 2> ref_pos_{Vec3::Zero(), Vec3::Zero()}, ref_vel_{Vec3::Zero(), Vec3::Zero()},
      ref_acc_{Vec3::Zero(), Vec3::Zero()};
  Vec3 acc_fb_ = Vec3::Zero();
  ComEstimator com_est_;             ///< used when settings_.com_estimator.enabled
  Vec3 acc_pred_ = Vec3::Zero();     ///< acceleration of the tick that just ended (the estimate's prediction)
  FrictionObserver friction_;        ///< used when settings_.friction_observer.enabled
  FrictionObserverInput friction_in_;
  Eigen::Matrix<double, 12, 1> foot_twist_ = Eigen::Matrix<double, 12, 1>::Zero();  ///< J_feet qvel
  GaitReference ref_;
  Vec3 v_cmd_ = Vec3::Zero();   ///< the rate-limited commanded speed
  GaitKind asked_ = GaitKind::kRunning;  ///< the gait of the active schedule segment
  GaitKind active_ = GaitKind::kRunning; ///< the gait being run (a change waits for its hand-over)
  GaitKind initial_gait_ = GaitKind::kRunning;
  int seg_ = -1;                         ///< the active schedule segment
  bool seg_changed_ = false;             ///< it changed at this tick
  bool fresh_reset_ = false;             ///< the running planner was reset; its first swing is shorter
  /// The push state of this tick and how it is measured (PushGateSettings, update_push_state()).
  void update_push_state(double t, bool walking, const Measurement& meas);
  /// The WBC's push state (WbcSettings::kp/kd_torso_push; PushGateSettings; latched until the
  /// lateral recovery switches off).
  bool push_state_ = false;
  bool lateral_recovery_prev_ = false;
  bool lateral_share_ok_ = false;   ///< the lateral share at the recovery's switch-on was enough
  /// Ring buffers of the last window ticks + 1: the planner's lateral CoM velocity and the running
  /// sum of the predicted lateral acceleration times dt (sized at construction).
  std::vector<double> lat_v_, lat_c_;
  int lat_n_ = 0;                   ///< samples in the buffers (up to their size)
  int lat_head_ = 0;                ///< index of this tick's sample
  double lat_dv_ = 0.0;             ///< dv_ext,y of this tick, m/s
  double lat_measured_until_ = -std::numeric_limits<double>::infinity();  ///< last |dv| >= min + hold
  double gait_switched_at_s_ = std::numeric_limits<double>::quiet_NaN();
  int k_ = 0;
  double switched_at_s_ = std::numeric_limits<double>::quiet_NaN();
  long long planner_ns_ = 0, wbc_ns_ = 0;
  Command cmd_;
};

}  // namespace runsim::control
