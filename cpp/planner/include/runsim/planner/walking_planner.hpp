/// \file walking_planner.hpp
/// DCM walking planner (divergent component of motion; Englsberger et al., "Three-dimensional
/// bipedal walking control based on divergent component of motion", and Egle et al., cited in the
/// thesis as [5], [26]) beside the running planner: a footstep plan from the commanded speed,
/// flat-footed steps with double-support phases, a continuous CMP reference and the DCM reference
/// obtained by backward recursion from the end of the plan, and a DCM feedback law.
///
/// Linear inverted pendulum of constant height z0 = com_height_m, omega = sqrt(g / z0):
///   x'' = omega^2 (x - r_cmp),   xi = x + x' / omega,   xi' = omega (xi - r_cmp)   (xy).
///
/// Step timing (whole ticks of dt_s): step j = single support on footstep F_j (T_ss; the other foot
/// swings from F_{j-1} to F_{j+1}), then double support (T_ds) in which the CMP reference moves
/// linearly from F_j (trailing foot) to F_{j+1} (leading foot). A start from standing has one
/// initial double support (start_double_support_s) in which the CMP moves from the centre of the
/// feet to the first stance foot (left; first swing foot: right) on a quadratic whose bulge makes
/// the DCM reference start at the standing one (both references continuous). A stop ends with a
/// final double support (final_double_support_s) in which the CMP moves from the last stance foot
/// to the centre of the feet, where the DCM reference ends.
///
/// DCM reference: for a CMP polynomial r(s) on a segment of duration T (s in [0, T]) with end value
/// xi(T) = xi_e, xi(s) = xi_p(s) + e^{omega (s - T)} (xi_e - xi_p(T)) with the particular solution
/// xi_p = r + r' / omega + r'' / omega^2 (exact for degree <= 2). Constant CMP (single support):
/// xi(s) = r + e^{omega (s - T)} (xi_e - r). Linear CMP r_a -> r_b (double support):
/// xi(s) = r(s) + d / omega + e^{omega (s - T)} (xi_e - r_b - d / omega), d = (r_b - r_a) / T.
/// Per step, the DCM offset o_j = xi(start of SS_j) - F_j obeys o_j = b k D_j + b g o_{j+1}
/// (b = e^{-omega T_ss}, g = e^{-omega T_ds}, k = (1 - g) / (omega T_ds), D_j = F_{j+1} - F_j).
/// Terminal (end-of-plan) condition at the last planned footstep F_N: the offset of the continued
/// footstep pattern, o_N = b k sum_{m >= 0} (b g)^m D_{N+m}, summed explicitly while the command
/// ramp still changes the steps and in closed form afterwards (L / (1 - a) + w / (1 + a), a = b g,
/// L the constant step, w the alternating lateral step); a stop ends in xi = centre of the feet.
///
/// Control law (per tick, from the measured state at t): xi = x + x'/omega,
///   r_cmp = r_ref + k_dcm (xi - xi_ref)  ( = xi - xi'_ref / omega + (k_dcm - 1)(xi - xi_ref) ),
/// clamped to the support polygon (the stance foot's rectangle, or the convex hull of both feet in
/// double support; the feet in contact both at t and at t + dt), then
///   com_acc_xy = omega^2 (x - r_cmp). Unclamped DCM error dynamics: e' = -omega (k_dcm - 1) e.
/// Vertical: z_ref(t) = quintic from the measured (z, z') at reset to z_floor_m + com_height_m over
/// height_settle_s, then constant; com_acc_z = z''_ref + kp_z (z_ref - z) + kd_z (z'_ref - z').
///
/// Footsteps: a CoM path anchored at the last placed foot (path point = foot - side W/2 e_y,
/// side = +1 left, -1 right); step j moves the path by L_j = the integral of the ramped command
/// over [middle of DS_{j-1} - T_step/2, + T_step/2] (= v T_step at constant speed), clamped to
/// |L_j| <= step_length_max_m; F_j = path_j + side_j W/2 e_y (world y is lateral, no yaw).
/// The command v(t) moves in a straight line in velocity space to its target at acc_max_mps2.
///
/// Tick clock: like the running planner, tick k = round(t / dt_s), phase boundaries are whole
/// ticks and tick k's phase holds over [t_k, t_k + dt).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "runsim/common/field_info.hpp"
#include "runsim/common/fwd.hpp"
#include "runsim/common/quintic.hpp"
#include "runsim/planner/running_planner.hpp"

namespace runsim::planner {

/// Footsteps the plan can hold (current stance foot + n_preview_steps planned ones).
inline constexpr int kMaxWalkSteps = 16;
/// Extra footsteps beyond the plan summed explicitly for the terminal DCM condition while the
/// command ramp still changes the step length (the rest in closed form).
inline constexpr int kMaxWalkTailSteps = 32;
/// DCM reference segments of one plan (initial DS + SS/DS per footstep + final DS).
inline constexpr int kMaxWalkSegments = 2 * kMaxWalkSteps + 4;

enum class WalkPhase : int { kStanding = 0, kDoubleSupport = 1, kSingleSupport = 2 };

const char* to_string(WalkPhase phase);

/// Walking parameters. SI units. fields() is the one description of every member; validate()
/// checks it (ranges, then the cross-field rules: phase times whole ticks of dt_s, >= 1 tick).
struct WalkingParams {
  double mass_kg = 40.0;            ///< robot mass (for the leg force output), kg
  double gravity = kGravity;        ///< g, m s^-2
  double dt_s = 1e-3;               ///< tick; references at t + dt
  double com_height_m = 0.72;       ///< constant CoM height above z_floor_m (omega = sqrt(g / z))
  double single_support_s = 0.40;   ///< T_ss (whole ticks)
  double double_support_s = 0.10;   ///< T_ds (whole ticks, >= 1 tick)
  double start_double_support_s = 0.60;  ///< initial weight shift from standing (whole ticks)
  double final_double_support_s = 0.40;  ///< final CMP shift to the centre of the feet (whole ticks)
  double step_width_m = 0.25;       ///< nominal lateral distance W between the feet
  double step_length_max_m = 0.35;  ///< |L_j| <= this (path displacement per step)
  Vec3 v_ref = Vec3(0.4, 0.0, 0.0); ///< initial commanded speed (z ignored)
  double acc_max_mps2 = 0.5;        ///< the command ramps to its target at this rate
  double swing_apex_height_m = 0.05;///< swing apex above max(lift-off height, landing height)
  double foot_height_m = 0.0;       ///< foot reference point above the floor in contact
  double z_floor_m = 0.0;           ///< floor height
  int n_preview_steps = 4;          ///< planned footsteps N after the current stance foot
  double k_dcm = 3.0;               ///< DCM gain of r_cmp = r_ref + k_dcm (xi - xi_ref), > 1
  double kp_z = 100.0;              ///< vertical CoM PD, 1/s^2
  double kd_z = 20.0;               ///< vertical CoM PD, 1/s
  double foot_length_m = 0.21;      ///< support rectangle of a foot (CMP clamp), x
  double foot_width_m = 0.09;       ///< support rectangle of a foot (CMP clamp), y
  double height_settle_s = 0.5;     ///< CoM height quintic after a reset, s
  /// Step adjustment: when the feedback CMP is clamped in single support, the swing target moves
  /// so that the DCM reference absorbs the part of the DCM error the CMP cannot (0: off); at most
  /// this far from the planned footstep, during the first step_adjust_window of the swing.
  double step_adjust_max_m = 0.15;
  double step_adjust_window = 0.75; ///< share of the single support in which the target may move
  double step_width_min_m = 0.12;   ///< an adjusted footstep stays this far lateral of the stance foot
  double dcm_error_max_m = 0.5;     ///< status kDiverged while |xi - xi_ref| exceeds this
  double stand_dcm_tol_m = 0.005;   ///< standing once |xi - xi_ref| below this ...
  double stand_vel_tol_mps = 0.01;  ///< ... and |x'| below this (xy)

  static const std::vector<FieldInfo<WalkingParams>>& fields();
  /// Throws std::invalid_argument "WalkingParams.<field>: ..." for the first bad field.
  void validate() const;
  double omega() const;             ///< sqrt(gravity / com_height_m)
};

/// Output of one tick. CoM and foot references are at t + dt; the DCM/CMP quantities are those of
/// the control law at the measured time t. phase, stance_foot and foot_contact describe the plan at
/// t + dt; step_count and phase_time_s are those of time t (as PlannerOutput's phase_time_s: the
/// first tick of a phase has phase_time_s = 0).
struct WalkingOutput {
  Vec3 com_pos = Vec3::Zero();      ///< CoM reference at t + dt: measured state advanced by com_acc
  Vec3 com_vel = Vec3::Zero();      ///< CoM velocity reference at t + dt
  Vec3 com_acc = Vec3::Zero();      ///< commanded CoM acceleration over [t, t + dt] (with the feedback)
  Vec3 leg_force = Vec3::Zero();    ///< m (com_acc + [0, 0, g]), N (total contact force)
  Vec3 dcm = Vec3::Zero();          ///< measured DCM xy (x + x'/omega); z = measured CoM height
  Vec3 dcm_ref = Vec3::Zero();      ///< reference DCM xy at t; z = CoM height reference at t
  Vec2 dcm_dot_ref = Vec2::Zero();  ///< xi'_ref = omega (xi_ref - r_ref) at t
  Vec2 cmp = Vec2::Zero();          ///< commanded (clamped) CMP at t
  Vec2 cmp_ref = Vec2::Zero();      ///< reference CMP at t
  bool cmp_clamped = false;         ///< the feedback CMP was outside the support polygon
  Vec2 step_adjust = Vec2::Zero();  ///< offset of the swing target from the planned footstep (step adjustment), m
  std::array<Vec3, 2> foot_pos{Vec3::Zero(), Vec3::Zero()};  ///< [left, right] references at t + dt
  std::array<Vec3, 2> foot_vel{Vec3::Zero(), Vec3::Zero()};
  std::array<Vec3, 2> foot_acc{Vec3::Zero(), Vec3::Zero()};
  std::array<bool, 2> foot_contact{true, true};  ///< planned contact of each foot at t + dt
  WalkPhase phase = WalkPhase::kStanding;        ///< phase at t + dt
  Foot stance_foot = Foot::kLeft;   ///< at t + dt: single-support foot (double support: the foot that stays)
  int step_count = 0;               ///< touch-downs since reset, at t
  double phase_time_s = 0.0;        ///< time since the start of tick t's phase (0 on its first tick)
  std::int64_t tick = 0;            ///< tick of t
  Vec2 v_cmd = Vec2::Zero();        ///< ramped command at t
  double omega = 0.0;               ///< sqrt(g / com_height_m), 1/s
  int n_steps = 0;                  ///< footsteps in `footsteps` (current stance foot first)
  Eigen::Matrix<double, 2, kMaxWalkSteps> footsteps = Eigen::Matrix<double, 2, kMaxWalkSteps>::Zero();
  bool stopping = false;            ///< a stop is requested (the plan ends with the feet side by side)
  PlannerStatus status = PlannerStatus::kOk;
  bool standing = false;            ///< stopped, both feet down and the DCM settled
};

/// One segment of the DCM reference: CMP r(s) = c0 + c1 s + c2 s^2 for s in [0, T] from t0.
struct WalkSegment {
  double t0 = 0.0, T = 0.0;
  Vec2 c0 = Vec2::Zero(), c1 = Vec2::Zero(), c2 = Vec2::Zero();
  Vec2 xi_end = Vec2::Zero();       ///< DCM reference at t0 + T
  bool single_support = false;
};

/// The DCM walking planner. Construct once (may allocate; throws std::invalid_argument on bad
/// parameters); everything else never allocates, throws or prints.
class WalkingPlanner {
 public:
  explicit WalkingPlanner(const WalkingParams& params);

  /// Standing start: both feet planted at the measured positions, the DCM reference at their
  /// centre. Begins stepping (first stance foot: left, first swing foot: right) when the commanded
  /// target speed is non-zero. Runs update(t0, state). The target speed is not reset: it is
  /// params.v_ref or the last set_velocity() (zero after a request_stop()).
  PlannerStatus reset(double t0, const PlannerInput& state);
  /// Hand-over from running: `stance_foot` touched down at t0 (single support starts), the other
  /// foot is in the air at state.foot_pos moving with swing_foot_vel; the command ramp starts at
  /// the measured CoM velocity (xy); the CoM height goes from the measured (z, z') to
  /// com_height_m on a quintic. Runs update(t0, state). The target speed persists (see reset).
  PlannerStatus reset_single_support(double t0, const PlannerInput& state, Foot stance_foot,
                                     const Vec3& swing_foot_vel);
  /// One tick from the measured state at time t. On kInvalidInput the previous output is kept;
  /// kDiverged: the DCM error exceeds dcm_error_max_m (the outputs are computed as usual).
  PlannerStatus update(double t, const PlannerInput& state);
  /// New target speed (z ignored), applied at the next update and ramped by acc_max_mps2. Cancels
  /// a stop whose last foot has not landed yet.
  void set_velocity(const Vec3& v_ref);
  /// Ramp the command to zero, then place the last foot beside the stance foot, bring the DCM to
  /// the centre of the feet and stand (output().standing once settled).
  void request_stop();

  const WalkingOutput& output() const { return out_; }
  const WalkingParams& params() const { return params_; }

  /// DCM reference xi, its derivative and the reference CMP of the current plan at t + tau (t of
  /// the last update, tau >= 0). Beyond the plan: the standing point after a stop, else the
  /// single support on the last footstep. \return false before the first update.
  bool sample_plan(double tau, Vec2& xi, Vec2& xi_dot, Vec2& cmp) const;
  /// Segments of the current plan (segment 0 is the current phase).
  int n_segments() const { return n_seg_; }
  const WalkSegment& segment(int i) const { return seg_[i]; }
  /// Commanded speed of the ramp at absolute time t (xy).
  Vec2 command_at(double t) const;

 private:
  enum class Mode : int { kStanding, kStart, kSingle, kDouble, kFinal };
  struct SwingFoot {
    std::int64_t lo_tick = 0, land_tick = 0;
    Quintic z_up, z_down;
    int up_ticks = 1;
    Vec2 target = Vec2::Zero();
  };

  bool input_finite(const PlannerInput& s) const;
  int duration_ticks(Mode m) const;
  void advance_to(std::int64_t k);
  void enter(Mode m, std::int64_t k);
  void start_swing(int f, std::int64_t k, const Vec3& p, const Vec3& v);
  void apply_pending(double t);
  double path_integral(double a, double b, Vec2& out) const;  ///< ramp displacement over [a, b]
  Vec2 step_length(double a) const;
  void build_plan(std::int64_t k);
  void eval_segment(const WalkSegment& s, double tau, Vec2& xi, Vec2& r) const;
  Vec2 clamp_cmp(const Vec2& r, bool left, bool right, bool& clamped) const;
  void eval_swing(int f, std::int64_t k);
  void phase_after(std::int64_t k1, Mode& m, std::int64_t& start, Foot& stance, int& steps) const;

  WalkingParams params_;
  WalkingOutput out_;
  double omega_ = 0.0;
  int n_ss_ = 0, n_ds_ = 0, n_start_ = 0, n_final_ = 0, n_step_ = 0;
  double T_ss_ = 0.0, T_ds_ = 0.0, T_start_ = 0.0, T_final_ = 0.0, T_step_ = 0.0;
  double beta_ = 0.0, gamma_ = 0.0, kappa_ = 0.0, kappa_final_ = 0.0;  ///< per-step recursion constants

  bool started_ = false;
  std::int64_t last_tick_ = 0;
  Mode mode_ = Mode::kStanding;
  std::int64_t phase_start_ = 0;
  Foot stance_ = Foot::kLeft;       ///< footstep F_0's foot (double support: the trailing foot)
  int step_count_ = 0;
  std::array<Vec3, 2> planted_{Vec3::Zero(), Vec3::Zero()};  ///< positions of planted feet
  std::array<bool, 2> swinging_{false, false};
  std::array<SwingFoot, 2> swing_{};
  std::array<Vec3, 2> fpos_{Vec3::Zero(), Vec3::Zero()}, fvel_{Vec3::Zero(), Vec3::Zero()},
      facc_{Vec3::Zero(), Vec3::Zero()};  ///< foot references at the current tick
  std::array<Vec3, 2> fprev_pos_{Vec3::Zero(), Vec3::Zero()}, fprev_vel_{Vec3::Zero(), Vec3::Zero()},
      fprev_acc_{Vec3::Zero(), Vec3::Zero()};  ///< the same at the previous update (repeated tick)
  Vec2 centre_ = Vec2::Zero();      ///< standing point (DCM and CMP reference while standing)
  bool swing_final_ = false;        ///< the current swing places the last foot of a stop
  bool standing_ = false;
  bool solve_start_ = false;        ///< the start segment's bulge is solved at the next plan
  WalkSegment start_seg_;

  // command ramp v(t): from v0 at t_cmd straight to target at acc_max
  double t_cmd_ = 0.0;
  Vec2 v0_ = Vec2::Zero(), target_ = Vec2::Zero();
  bool stopping_ = false;
  bool pending_ = false, pending_stop_ = false;
  Vec2 pending_target_ = Vec2::Zero();

  // vertical
  double t_z0_ = 0.0;
  Quintic zq_;
  double z_goal_ = 0.0;

  // plan
  int n_fs_ = 0;                     ///< footsteps F_0 .. F_{n_fs - 1}
  std::array<Vec2, kMaxWalkSteps + 1> fs_{};
  bool plan_final_ = false;          ///< the plan ends with a stop (standing at the centre)
  int n_seg_ = 0;
  std::array<WalkSegment, kMaxWalkSegments> seg_{};
  Vec2 final_centre_ = Vec2::Zero();
  Vec2 o_terminal_ = Vec2::Zero();   ///< DCM offset at the start of SS on the last footstep
  Vec2 adjust_ = Vec2::Zero();       ///< step adjustment of the current swing target
  double t_last_ = 0.0;
};

}  // namespace runsim::planner
