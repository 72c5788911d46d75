/// \file balance_controller.hpp
/// The whole-body controller without a planner, as one step: standing balance and the one-foot
/// swing of `runsim mujoco stand | push | swing`.
///
///   Measurement -> CoM reference (PD law) + scheduled foot modes / swing reference
///               -> WholeBodyController (inverse dynamics QP) -> Command (torques)
///
/// CoM law (ours): xdd_des = a_ref + kp (c_ref - c) + kd (v_ref - v), per axis. The first step()
/// takes the measured state as the start: both feet in stance at their measured poses, the torso
/// upright, c_ref = the measured CoM with x, y at the centre of the support polygon (the middle of
/// the two foot points).
///
/// Modes:
///  * kStand: c_ref fixed there, v_ref = a_ref = 0 (a push is the loop's, not the controller's).
///  * kSwing: c_ref moves along the one quintic (runsim/common/quintic.hpp, zero velocity and
///    acceleration at both ends) over `shift_time_s` to the left foot point (y offset by
///    -com_margin_m); after `settle_time_s` the right foot switches to SWING (its contact forces
///    ramp to zero over the WBC's ramp_time) and follows x, y along a quintic from its start to
///    start + step_m in `swing_time_s`, z along a quintic up to the apex (max of start and target
///    z, + apex_m) in the first half and down to the target z in the second (errata 3.32); at the
///    end of the swing it switches back to STANCE (the forces ramp up) and the reference rests at
///    the target. The switch ticks are fixed before the run (lift_tick(), touchdown_tick()).
///
/// Real-time contract: the constructor allocates and throws std::invalid_argument on bad
/// settings; step() does not allocate, throw or print.
#pragma once

#include <array>
#include <vector>

#include "runsim/common/field_info.hpp"
#include "runsim/common/quintic.hpp"
#include "runsim/control/measurement.hpp"
#include "runsim/control/running_controller.hpp"
#include "runsim/wbc/whole_body_controller.hpp"

namespace runsim::control {

enum class BalanceMode : int {
  kStand = 0,  ///< hold the CoM over the centre of the support polygon
  kSwing = 1,  ///< shift the CoM over the left foot, swing the right foot, put it down
};

/// Gains and the swing schedule of the balance controller (defaults: StandConfig / SwingConfig of
/// runsim.config.wbc, which take them from this table).
struct BalanceSettings {
  BalanceMode mode = BalanceMode::kStand;  ///< set by the job (not a config key)
  Vec3 kp_com = Vec3(60.0, 60.0, 100.0);   ///< CoM PD stiffness, 1/s^2
  Vec3 kd_com = Vec3(15.0, 15.0, 20.0);    ///< CoM PD damping, 1/s
  double shift_time_s = 1.5;               ///< swing: CoM shift over the left foot (quintic)
  double settle_time_s = 0.5;              ///< swing: hold before lift-off
  double swing_time_s = 0.8;               ///< swing: duration T_ft
  Vec3 step_m = Vec3(0.08, 0.0, 0.0);      ///< swing: target minus start of the right foot
  double apex_m = 0.08;                    ///< swing: apex height above the higher end point
  double com_margin_m = 0.0;               ///< swing: lateral CoM offset from the stance foot point

  /// The field table (units, ranges, docs; runsim/common/field_info.hpp): the config's source.
  static const std::vector<FieldInfo<BalanceSettings>>& fields();
  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

class BalanceController {
 public:
  /// \param model  the robot for the WBC;  \param wbc  WBC weights (wbc.dt is the control period)
  BalanceController(const wbc::WbcModel& model, const wbc::WbcSettings& wbc, const BalanceSettings& settings);
  BalanceController(const BalanceController&) = delete;
  BalanceController& operator=(const BalanceController&) = delete;

  /// One control tick at t = tick() dt from the measured state; returns the command.
  const Command& step(const Measurement& meas);

  // ---- state of the last step (overwritten by the next) ----
  int tick() const { return k_; }
  double dt() const { return dt_; }
  const Command& command() const { return cmd_; }
  /// The references of this tick in the loop's gait-agnostic form: the CoM reference (com_acc is
  /// the commanded acceleration xdd_des, feed-forward plus PD: what the WBC is sent), the foot
  /// references and the planned contacts (gait kStanding; support, stance_foot 0 in single
  /// stance; phase_time_s the time since the last foot switch).
  const GaitReference& reference() const { return ref_; }
  const wbc::WholeBodyController& wbc() const { return wbc_; }
  const BalanceSettings& settings() const { return settings_; }
  /// Whether the WBC holds the foot in stance.
  bool stance(int foot) const { return stance_[static_cast<std::size_t>(foot)]; }
  /// The right foot's SWING and STANCE ticks (kSwing; -1 in kStand).
  int lift_tick() const { return lift_k_; }
  int touchdown_tick() const { return td_k_; }
  /// Accumulated wall time of the WBC (references + QP), ns (steady_clock).
  long long wbc_ns() const { return wbc_ns_; }

 private:
  void start(const Measurement& meas);

  BalanceSettings settings_;
  double dt_;
  wbc::WholeBodyController wbc_;
  int lift_k_ = -1, td_k_ = -1;
  int k_ = 0;
  std::array<bool, 2> stance_{true, true};
  Vec3 com_start_ = Vec3::Zero(), com_goal_ = Vec3::Zero();
  Vec3 swing_start_ = Vec3::Zero(), swing_goal_ = Vec3::Zero(), apex_ = Vec3::Zero();
  Mat3 rot_right_ = Mat3::Identity();
  std::array<Quintic, 3> com_shift_{};    ///< per axis, over shift_time_s
  std::array<Quintic, 2> swing_xy_{};     ///< x, y over swing_time_s
  Quintic swing_up_, swing_down_;         ///< z, each over swing_time_s / 2
  GaitReference ref_;
  long long wbc_ns_ = 0;
  Command cmd_;
};

}  // namespace runsim::control
