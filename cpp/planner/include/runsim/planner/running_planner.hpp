/// \file running_planner.hpp
/// Online CoM running planner (thesis ch. 3): per-phase 4th-order vertical and 5th-order
/// horizontal splines, ballistic flights, analytic solution over n preview phases, re-planned every
/// tick from the measured CoM state, plus swing-foot splines.
///
/// This header fixes the interface that the bindings and the Python front end use. Internals
/// (spline algebra, per-phase matrices, footstep optimiser) live in their own headers.
#pragma once

#include <array>

#include "runsim/common/fwd.hpp"

namespace runsim::planner {

/// Largest number of preview phases n supported by the fixed-size workspace.
inline constexpr int kMaxPreview = 10;
/// Largest number of force-focus sample points n_f.
inline constexpr int kMaxFocusSamples = 64;

enum class Foot : int { kLeft = 0, kRight = 1 };
enum class Subphase : int { kFlight = 0, kStance = 1 };

/// How the target footsteps of the horizon are chosen.
enum class FootstepMode : int {
  kAnalytic = 0,  ///< targets = desired footsteps (thesis ch. 3)
  kOptimal = 1,   ///< footstep QP over all n targets (thesis ch. 4)
};

/// How the desired footsteps are laid out (errata: "Desired footsteps").
enum class DesiredPattern : int {
  kGrid = 0,      ///< fixed grid from the initial stance foot: step j at x0 + j v T_p, alternating W_nom
  kReanchor = 1,  ///< re-anchored at the last placed foot each step
};

/// Outcome of RunningPlanner::update().
enum class PlannerStatus : int {
  kOk = 0,
  kInvalidInput = 1,   ///< NaN/Inf in the measured state
  kSingular = 2,       ///< a per-phase boundary-value matrix was singular (e.g. zero stance time)
  kQpFailed = 3,       ///< footstep QP did not return kOptimal (the analytic targets are used)
};

const char* to_string(PlannerStatus status);

/// Planner parameters. SI units. Defaults: thesis Tables A.1/A.2 (chapter 5, point mass).
struct PlannerParams {
  double mass_kg = 40.0;              ///< m
  double gravity = kGravity;          ///< g in m s^-2 (g vector = [0, 0, -g])
  double dt_s = 1e-3;                 ///< planner sampling time; references are at t + dt
  int n_preview = 5;                  ///< n >= 2
  double stance_time_s = 0.264;       ///< T_s of every preview phase
  double flight_time_s = 0.136;       ///< T_f of every preview phase (flight before its stance)
  double z_td_des_m = 0.83;           ///< desired touch-down height z_TD,des
  double z_floor_m = 0.0;             ///< floor height for the force focus point
  int n_focus_samples = 10;           ///< n_f, interior midpoints of the stance
  Vec3 v_ref = Vec3(0.5, 0.0, 0.0);   ///< commanded CoM velocity (z ignored)
  Vec2 chidot_to_n_des = Vec2::Zero();   ///< desired final take-off velocity (x, y)
  Vec2 chiddot_to_n_des = Vec2::Zero();  ///< final take-off acceleration (design input)
  double step_width_nominal_m = 0.25; ///< W_nom
  double swing_apex_height_m = 0.10;  ///< apex of the swing-foot z spline above the start/target
  FootstepMode footstep_mode = FootstepMode::kAnalytic;
  DesiredPattern desired_pattern = DesiredPattern::kGrid;
};

/// Measured state at time t (world frame).
struct PlannerInput {
  Vec3 com_pos = Vec3::Zero();   ///< CoM position, m
  Vec3 com_vel = Vec3::Zero();   ///< CoM velocity, m/s
  Vec3 com_acc = Vec3::Zero();   ///< CoM acceleration (the thesis feeds back the reference), m/s^2
  std::array<Vec3, 2> foot_pos{Vec3::Zero(), Vec3::Zero()};  ///< [left, right] foot positions, m
};

/// Planner output of one tick. References are evaluated at t + dt.
struct PlannerOutput {
  Vec3 com_pos = Vec3::Zero();
  Vec3 com_vel = Vec3::Zero();
  Vec3 com_acc = Vec3::Zero();
  Vec3 leg_force = Vec3::Zero();                       ///< F_leg = m (a + [0, 0, g]), N
  std::array<Vec3, 2> foot_pos{Vec3::Zero(), Vec3::Zero()};  ///< [left, right] references
  std::array<Vec3, 2> foot_vel{Vec3::Zero(), Vec3::Zero()};
  std::array<Vec3, 2> foot_acc{Vec3::Zero(), Vec3::Zero()};
  std::array<bool, 2> foot_contact{false, false};      ///< planned contact of each foot at t + dt
  Subphase subphase = Subphase::kStance;               ///< of preview phase 1 at t + dt
  Foot stance_foot = Foot::kLeft;                      ///< foot of preview phase 1
  int phase_count = 0;                                 ///< completed phases since reset
  double phase_time_s = 0.0;                           ///< t_p,1 (0 at the start of phase 1's flight)
  Vec2 cop = Vec2::Zero();                             ///< force focus point of phase 1 = target footstep 1
  int n = 0;                                           ///< preview phases in the arrays below
  Eigen::Matrix<double, 2, kMaxPreview> footstep_target = Eigen::Matrix<double, 2, kMaxPreview>::Zero();
  Eigen::Matrix<double, 2, kMaxPreview> footstep_desired = Eigen::Matrix<double, 2, kMaxPreview>::Zero();
  Eigen::Matrix<double, 6, kMaxPreview> touch_down = Eigen::Matrix<double, 6, kMaxPreview>::Zero();  ///< [pos; vel]
  Eigen::Matrix<double, 6, kMaxPreview> take_off = Eigen::Matrix<double, 6, kMaxPreview>::Zero();    ///< [pos; vel]
};

/// The online running planner. Construct once (may allocate, throws std::invalid_argument on bad
/// parameters); reset() and update() never allocate, throw or print.
class RunningPlanner {
 public:
  explicit RunningPlanner(const PlannerParams& params);

  /// Start at the touch-down of `stance_foot` (phase 1 in stance, t_p,1 = T_f), the other foot
  /// lifting at t0. Desired footsteps are laid out from the stance foot.
  void reset(double t0, const PlannerInput& state, Foot stance_foot);

  /// One tick: re-plan from the measured state at time t and evaluate the references at t + dt.
  PlannerStatus update(double t, const PlannerInput& state);

  const PlannerOutput& output() const { return out_; }
  const PlannerParams& params() const { return params_; }

  /// Evaluate the current plan at `tau` seconds after the current time (0 <= tau < horizon).
  void sample_plan(double tau, Vec3& pos, Vec3& vel, Vec3& acc) const;

 private:
  PlannerParams params_;
  PlannerOutput out_;
  // workspace members follow: the implementation's choice (fixed-size where n <= kMaxPreview)
};

}  // namespace runsim::planner
