/// \file running_planner.hpp
/// Online CoM running planner (thesis ch. 3): per-phase 4th-order vertical and 5th-order
/// horizontal splines, ballistic flights, analytic solution over n preview phases, re-planned every
/// tick from the measured CoM state, plus swing-foot splines; optionally the footstep/CoP QP of
/// thesis ch. 4.
///
/// This header fixes the interface that the bindings and the Python front end use. Internals
/// (spline algebra, per-phase matrices, footstep optimiser) live in their own headers.
///
/// Timing convention: phase i = flight T_f,i, then stance T_s,i (period T_p,i = T_f,i + T_s,i);
/// every preview phase uses params.flight_time_s and params.stance_time_s. The phase time t_p,1 is
/// 0 at the take-off that starts phase 1's flight. Phase i+1's stance foot is the other foot.
///
/// Tick clock: the planner counts time in ticks of dt_s (tick k = round(t / dt_s)). Phase
/// boundaries are whole ticks (T_f = round(T_f / dt) ticks, T_s likewise), so every flight and
/// stance lasts exactly its number of ticks whatever the rounding of t; tick k is in stance iff
/// k - (phase start tick) >= T_f ticks, and a take-off happens at exactly T_p ticks. The
/// continuous plan is evaluated at the real times t and t + dt.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runsim/common/field_info.hpp"
#include "runsim/common/fwd.hpp"
#include "runsim/planner/horizon.hpp"
#include "runsim/planner/phase.hpp"
#include "runsim/planner/planner_types.hpp"

namespace runsim::planner {

class FootstepQp;  // footstep_qp.hpp (thesis ch. 4)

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
  kReanchor = 1,  ///< re-anchored at the last placed (stance) foot each tick
};

/// Locomotion gait (thesis 4.3).
enum class Gait : int {
  kRunning = 0,  ///< single-stance footsteps, alternating feet
  kHopping = 1,  ///< double-stance footsteps: both feet land together, W_nom apart around the hop centre
};

/// Outcome of RunningPlanner::update().
enum class PlannerStatus : int {
  kOk = 0,
  kInvalidInput = 1,   ///< NaN/Inf in the measured state, or time before the last update
  kSingular = 2,       ///< a per-phase boundary-value matrix was singular (e.g. zero stance time)
  kQpFailed = 3,       ///< footstep QP did not return kOptimal (the analytic targets are used)
  kDiverged = 4,       ///< walking planner: |DCM - reference| > dcm_error_max_m (outputs still computed)
};

const char* to_string(PlannerStatus status);

/// Planner parameters. SI units. Defaults: thesis Tables A.1/A.2 (chapter 5, point mass) with
/// optimal footsteps (ch. 4). fields() is the one description of every member (unit, range or
/// choices, doc; the defaults are the initialisers below); validate() checks it.
struct PlannerParams {
  double mass_kg = 40.0;              ///< m
  double gravity = kGravity;          ///< g in m s^-2 (g vector = [0, 0, -g])
  double dt_s = 1e-3;                 ///< planner sampling time = one tick; references are at t + dt
  int n_preview = 5;                  ///< n, 2 <= n <= kMaxPreview
  /// T_s of every preview phase. Phase durations are whole ticks: T_s and T_f must be multiples
  /// of dt_s (within 1e-9 relative); the planner uses round(T / dt) ticks.
  double stance_time_s = 0.264;
  double flight_time_s = 0.136;       ///< T_f of every preview phase (flight before its stance)
  double z_td_des_m = 0.83;           ///< desired touch-down height z_TD,des
  double z_floor_m = 0.0;             ///< floor height for the force focus point
  int n_focus_samples = 10;           ///< n_f, interior midpoints of the stance (2..kMaxFocusSamples)
  Vec3 v_ref = Vec3(0.5, 0.0, 0.0);   ///< commanded CoM velocity (z ignored)
  Vec2 chidot_to_n_des = Vec2::Zero();   ///< desired final take-off velocity (x, y) (QP cost)
  Vec2 chiddot_to_n_des = Vec2::Zero();  ///< final take-off acceleration (design input)
  double step_width_nominal_m = 0.25; ///< W_nom
  double swing_apex_height_m = 0.10;  ///< apex of the swing-foot z spline above max(start, target)
  /// Height of the foot reference point above the floor when the foot is on the ground (target z
  /// of a landing foot = z_floor_m + foot_height_m). 0 for a sole-centred foot frame.
  double foot_height_m = 0.0;
  /// Optional re-planning guard near take-off: while the remaining stance time T_p,1 - t_p,1 is
  /// below this, phase 1 is not re-planned and the last plan is evaluated. 0 (default): re-plan
  /// every tick (thesis 3.3.1); on the tick clock the last stance tick plans one remaining tick.
  /// Must be in [0, stance_time_s).
  double min_replan_stance_s = 0.0;
  FootstepMode footstep_mode = FootstepMode::kOptimal;
  DesiredPattern desired_pattern = DesiredPattern::kGrid;
  Gait gait = Gait::kRunning;

  // ---- footstep QP (thesis ch. 4; Tables A.1/A.2 and errata) ----
  double alpha_ft = 1e4;              ///< alpha_ft,i, footstep error weight (i > 1, and i = 1 in flight), m^-2
  double alpha_ft_first_stance = 0.0; ///< alpha_ft,1 in stance (errata: 0 lets the CoP move)
  double alpha_v = 1e3;               ///< alpha_chi_p,n, final take-off velocity weight, (m/s)^-2
  double step_length_max_m = 0.8;     ///< L_max, ellipse semi-axis along x
  double step_width_min_m = 0.12;     ///< W_min
  double step_width_max_m = 0.55;     ///< W_max (ellipse lateral semi-axis W_max - W_min)
  double foot_length_m = 0.21;        ///< support polygon length (CoP region, x)
  double foot_width_m = 0.09;         ///< support polygon width (CoP region, y)
  int region_polygon_edges = 16;      ///< edges of the inscribed polygon approximating the half-ellipse arc (>= 2)
  bool cop_adaptation = true;         ///< in stance, footstep 1 free in the support polygon; off: fixed to the stance foot

  // ---- step-timing adaptation (ours; thesis future work 2), off by default ----
  /// In stance, phase 1's stance duration is chosen every tick among T_s,1 + j timing_step_s
  /// (|j| <= kTimingCandidates / 2, whole ticks, within [stance_time_min_s, stance_time_max_s])
  /// by the footstep cost of the re-plan (eq. 4.1's terms: footstep errors + final take-off
  /// velocity error), searched only while the current cost exceeds timing_cost_min; a new
  /// duration is taken only if its cost is below (1 - timing_min_gain) of the current one's and
  /// more than timing_freeze_s of stance is left under both. Later phases keep T_s; the phase
  /// begun by reset() keeps its timing.
  bool step_timing = false;
  double stance_time_min_s = 0.2;     ///< shortest adapted stance (whole ticks)
  double stance_time_max_s = 0.45;    ///< longest adapted stance (whole ticks)
  double timing_step_s = 0.04;        ///< spacing of the candidate stance durations (whole ticks)
  double timing_min_gain = 0.3;       ///< relative cost decrease needed to change the stance duration
  double timing_freeze_s = 0.05;      ///< no change when less stance than this is left (the unloading ramp)
  /// No search while the current plan's cost is below this (the unpushed gait keeps its timing;
  /// its cost is ~1e-2 and below, a push that needs a step change gives 1e3 and above).
  double timing_cost_min = 100.0;

  // ---- lateral recovery (ours, issue 12), off by default ----
  /// While the lateral share of the re-plan's footstep cost (eq. 4.1's y terms: lateral footstep
  /// errors + lateral final take-off velocity error) is at least lateral_cost_min, the footstep
  /// regions use lateral_width_min_m instead of W_min (a sideways push towards the stance foot's
  /// side must be caught by the other foot, which W_min keeps from crossing the stance foot's
  /// line), and with lateral_timing phase 1's stance duration is searched as by step_timing
  /// (only while the lateral cost is that large, so pushes that need no lateral step change keep
  /// the nominal timing). Switched on at the first such tick (never in the phase begun by
  /// reset()), off at a take-off whose last plan's lateral cost is below lateral_cost_min.
  bool lateral_recovery = false;
  double lateral_width_min_m = -0.05; ///< W_min while the lateral recovery is on (< 0: crossing)
  double lateral_cost_min = 100.0;    ///< lateral footstep cost that switches it on
  bool lateral_timing = true;         ///< the lateral recovery also adapts phase 1's stance duration

  /// Step timing is adapted (step_timing, or the lateral recovery's lateral_timing).
  bool adapts_timing() const { return step_timing || (lateral_recovery && lateral_timing); }

  // ---- speed re-anchoring after a large velocity error (ours, issue 12; thesis Fig. 7.8), off by default ----
  /// Running, after the phase begun by reset(): when the measured horizontal CoM velocity along the
  /// command's direction (x at rest) differs from the planner's effective command (params().v_ref)
  /// by more than reanchor_dv_mps, the effective command's speed along it becomes the measured one
  /// (at most reanchor_v_max_mps; the lateral component stays the command's: the lateral velocity
  /// swings with every step) and the desired-footstep
  /// grid is re-anchored at the last placed foot (phase 1's in stance, phase 0's in flight). A push
  /// is then caught as a change of speed: the next footsteps are the ones of running at the pushed
  /// speed (no braking step beyond the legs' reach and force), and the command returns to the one of
  /// set_velocity() at reanchor_decel_mps2 (re-triggered while the robot lags by more than the
  /// threshold). Below the threshold nothing changes (the unpushed gait is bit-identical).
  bool reanchor_on_error = false;
  double reanchor_dv_mps = 0.5;       ///< velocity error that re-anchors, m/s
  double reanchor_decel_mps2 = 0.5;   ///< rate at which the effective command returns, m/s^2
  double reanchor_v_max_mps = 2.5;    ///< largest effective command, m/s

  /// Every member: name, unit, range or choices, doc (built once, at first use; allocates).
  static const std::vector<FieldInfo<PlannerParams>>& fields();
  /// Throws std::invalid_argument "PlannerParams.<field>: ..." for the first bad field: the
  /// ranges of fields(), then the cross-field rules (z_floor_m < z_td_des_m, W_min < W_max,
  /// min_replan_stance_s < stance_time_s, phase times whole ticks, at least one stance tick).
  void validate() const;
  /// Phase durations in ticks: round(T / dt_s) (call after validate()).
  int stance_ticks() const;
  int flight_ticks() const;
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
  Subphase subphase = Subphase::kStance;               ///< of the plan at t + dt
  Foot stance_foot = Foot::kLeft;                      ///< foot of preview phase 1 (at time t)
  int phase_count = 0;                                 ///< completed phases since reset (at time t)
  double phase_time_s = 0.0;                           ///< t_p,1 at time t (0 at the start of phase 1's flight)
  std::int64_t tick = 0;                               ///< tick of time t: round(t / dt_s)
  int phase_tick = 0;                                  ///< t_p,1 in ticks (tick - phase 1's start tick)
  int phase_ticks = 0;                                 ///< T_p,1 in ticks (phase 1's flight + stance; step timing may change it)
  std::int64_t next_touchdown_tick = 0;                ///< tick of phase 2's touch-down (the swinging foot's landing)
  double timing_cost = 0.0;                            ///< footstep cost (eq. 4.1's terms) of the last re-plan
  double lateral_cost = 0.0;                           ///< its lateral (y) share
  bool lateral_recovery = false;                       ///< the lateral recovery is on (PlannerParams::lateral_recovery)
  Vec2 cop = Vec2::Zero();                             ///< force focus point of phase 1 = target footstep 1
  PlannerStatus status = PlannerStatus::kOk;           ///< status of the update that produced this output
  bool replanned = true;                               ///< false when the near-take-off guard froze the plan
  int qp_iterations = 0;                               ///< active-set iterations of the footstep QP (0: analytic)
  int n = 0;                                           ///< preview phases in the arrays below
  Eigen::Matrix<double, 2, kMaxPreview> footstep_target = Eigen::Matrix<double, 2, kMaxPreview>::Zero();
  Eigen::Matrix<double, 2, kMaxPreview> footstep_desired = Eigen::Matrix<double, 2, kMaxPreview>::Zero();
  Eigen::Matrix<double, 6, kMaxPreview> touch_down = Eigen::Matrix<double, 6, kMaxPreview>::Zero();  ///< [pos; vel]
  Eigen::Matrix<double, 6, kMaxPreview> take_off = Eigen::Matrix<double, 6, kMaxPreview>::Zero();    ///< [pos; vel]
};

/// Candidate stance durations of the step-timing adaptation (the current one and this many more).
inline constexpr int kTimingCandidates = 4;

/// The online running planner. Construct once (may allocate, throws std::invalid_argument on bad
/// parameters); reset() and update() never allocate, throw or print.
class RunningPlanner {
 public:
  explicit RunningPlanner(const PlannerParams& params);
  ~RunningPlanner();
  RunningPlanner(const RunningPlanner&) = delete;
  RunningPlanner& operator=(const RunningPlanner&) = delete;

  /// Start at the touch-down of `stance_foot` (phase 1 in stance, t_p,1 = T_f), the other foot
  /// lifting at t0. Desired footsteps are laid out from the stance foot. Runs one update(t0, state).
  /// \return the status of that first update.
  PlannerStatus reset(double t0, const PlannerInput& state, Foot stance_foot);

  /// One tick: re-plan from the measured state at time t and evaluate the references at t + dt.
  /// Re-planning cases (thesis 3.3.1): t_p,1 >= T_p,1 shifts the phases (take-off) first; in flight
  /// the touch-down state is predicted ballistically (eq. 3.30, acceleration [0, 0, -g]); in stance
  /// the measured state is the touch-down state with the remaining stance time T_p,1 - t_p,1.
  /// On kInvalidInput/kSingular the previous plan is kept and evaluated at t + dt.
  PlannerStatus update(double t, const PlannerInput& state);

  /// A new commanded CoM velocity (params().v_ref) from the next update() on (a speed schedule;
  /// real-time safe). The desired footsteps already behind the current phase are kept: the grid
  /// pattern is re-based at phase 1's desired footstep, so that the grid continues from where the
  /// old speed put it with steps v_ref T_p (a fixed grid with the new step from the reset foot
  /// would jump by (v_new - v_old) T_p per completed phase). z is ignored. Non-finite values are
  /// refused (returns false, nothing changed).
  bool set_velocity(const Vec3& v_ref);

  /// The command given by set_velocity() (or the parameters); params().v_ref is the effective one,
  /// which differs while a re-anchoring (PlannerParams::reanchor_on_error) ramps back to it.
  Vec2 commanded_velocity() const { return v_goal_; }
  /// Whether the effective command is re-anchored (ramping back to commanded_velocity()).
  bool reanchored() const { return recovering_; }
  /// Number of ticks that re-anchored since reset() (a push re-anchors on several).
  int reanchor_count() const { return reanchor_count_; }

  const PlannerOutput& output() const { return out_; }
  const PlannerParams& params() const { return params_; }

  /// Evaluate the current plan at `tau` seconds after the time of the last update (tau >= 0;
  /// beyond the last take-off the plan continues ballistically).
  /// \param[out] pos, vel, acc  CoM position (m), velocity (m/s), acceleration (m/s^2)
  /// \return the subphase of the plan at that time.
  Subphase sample_plan(double tau, Vec3& pos, Vec3& vel, Vec3& acc) const;

  /// Time from the last update to the last take-off of the horizon, s.
  double horizon_s() const;

  /// Affine map S_TO = G X_ft + h of the last re-plan (per axis; see HorizonAffine), in the
  /// horizon's frame: positions in X_ft, h and S_TO relative to horizon_inputs().origin.
  const HorizonAffine& affine() const { return affine_; }
  /// Boundary data of the last re-plan (S_TD,1 relative to origin, accelerations, flight times).
  const HorizonInputs& horizon_inputs() const { return hin_; }
  /// Per-phase horizontal matrices of the last re-plan (phase i at index i, i < n).
  const HorizontalPhase& horizontal_phase(int i) const { return hphase_[i]; }
  /// Vertical coefficients p_z of preview phase i (0-based) and horizontal p_x, p_y.
  const PolyCoeffs<5>& pz(int i) const { return pz_[i]; }
  const PolyCoeffs<6>& px(int i) const { return px_[i]; }
  const PolyCoeffs<6>& py(int i) const { return py_[i]; }
  /// Absolute time of preview phase i's touch-down and its stance duration in the plan, s.
  double plan_touch_down_time(int i) const { return td_time_[i]; }
  double plan_stance_time(int i) const { return ts_[i]; }

 private:
  struct FootState {
    bool planted = true;  ///< on the ground, held at pos
    Vec3 pos = Vec3::Zero(), vel = Vec3::Zero(), acc = Vec3::Zero();  ///< reference at t_ref
    double t_ref = 0.0;   ///< time of the reference state above
    std::int64_t lo_tick = 0;    ///< lift-off tick of the current swing
    std::int64_t land_tick = 0;  ///< planned landing tick of the current swing
    double z_lo = 0.0;    ///< height at lift-off
  };

  bool input_finite(const PlannerInput& s) const;
  /// Tick of time t (false if t is not finite or beyond the tick range).
  bool tick_of(double t, std::int64_t& k) const;
  double tick_time(std::int64_t k) const { return static_cast<double>(k) * params_.dt_s; }
  void shift_phase();
  void desired_footsteps();
  PlannerStatus replan(double t, std::int64_t k, const PlannerInput& state, bool stance);
  /// Step timing: choose phase 1's stance ticks n_s1_ by the re-plan's cost; leaves the plan of
  /// the chosen duration committed.
  PlannerStatus replan_timing(double t, std::int64_t k, const PlannerInput& state);
  /// Footstep cost of the committed plan (footstep errors + final take-off velocity error).
  double plan_cost() const;
  /// The lateral (y) terms of plan_cost().
  double lateral_cost() const;
  /// Phase 1's period in ticks.
  int n_p1() const { return n_f_ + n_s1_; }
  /// Set phase 1's stance ticks (moves the swinging foot's landing with phase 2's touch-down).
  void set_stance_ticks(int n_s1);
  PlannerStatus choose_targets(bool stance, const PlannerInput& state);
  void evaluate_outputs(double t, std::int64_t k);
  Subphase eval_plan(double t_abs, Vec3& pos, Vec3& vel, Vec3& acc) const;
  void eval_foot(int f, double t_eval, const Vec2& target, Vec3& p, Vec3& v, Vec3& a) const;
  Vec2 lateral_offset(Foot f) const;
  /// Speed re-anchoring of this tick (PlannerParams::reanchor_on_error).
  void reanchor(const PlannerInput& state);
  /// Re-base the grid at phase 1's desired footstep and set the effective command (set_velocity's rule).
  void rebase_velocity(const Vec2& v);

  PlannerParams params_;
  PlannerOutput out_;
  int n_ = 0;
  int n_f_ = 0, n_s_ = 0, n_p_ = 0;  ///< T_f, T_s, T_p in ticks
  int n_s1_ = 0;                     ///< phase 1's stance ticks (n_s_ unless step timing changed it)
  bool lat_on_ = false;              ///< lateral recovery on (PlannerParams::lateral_recovery)
  int n_s_min_ = 0, n_s_max_ = 0, n_step_ = 0, n_freeze_ = 0;  ///< step-timing bounds in ticks
  double t_period_ = 0.0;      ///< T_p = n_p dt
  double t_last_ = 0.0;        ///< time of the last update
  bool started_ = false;
  bool have_plan_ = false;     ///< a plan has been computed since reset
  int plan_phase_count_ = 0;   ///< phase_count_ when the current plan was computed

  // phase clock
  std::int64_t phase_start_tick_ = 0;  ///< tick of phase 1's flight start (t_p,1 = 0)
  Foot stance_foot_ = Foot::kLeft;  ///< stance foot of phase 1 (running)
  int phase_count_ = 0;
  bool stance_captured_ = false;    ///< phase 1's stance foot position has been captured
  Vec3 stance_pos_ = Vec3::Zero();  ///< physical position of the last stance foot (hopping: centre)
  std::array<Vec3, 2> stance_feet_{Vec3::Zero(), Vec3::Zero()};  ///< captured feet of the last stance
  Foot grid_foot0_ = Foot::kLeft;   ///< stance foot at reset (grid step 0)
  Vec2 grid_origin_ = Vec2::Zero(); ///< xy of grid step grid_j0_ (running: that foot; hopping: centre)
  int grid_j0_ = 0;                 ///< phase count of the grid's origin (re-based by set_velocity)
  Vec2 v_goal_ = Vec2::Zero();      ///< the command of set_velocity() (params_.v_ref: the effective one)
  bool recovering_ = false;         ///< re-anchored: the effective command ramps back to v_goal_
  double reanchor_offset_ = 0.0;    ///< effective minus commanded speed along the command's direction, m/s
  int reanchor_count_ = 0;

  // plan (absolute times)
  double plan_t0_ = 0.0;       ///< time of the state the plan starts from
  Vec3 plan_p0_ = Vec3::Zero(), plan_v0_ = Vec3::Zero();  ///< ballistic start (flight case)
  std::array<double, kMaxPreview> td_time_{};  ///< touch-down time of phase i
  std::array<double, kMaxPreview> ts_{};       ///< stance duration of phase i in the plan
  std::array<PolyCoeffs<5>, kMaxPreview> pz_{};
  std::array<PolyCoeffs<6>, kMaxPreview> px_{};
  std::array<PolyCoeffs<6>, kMaxPreview> py_{};
  std::array<Vec3, kMaxPreview> to_pos_{}, to_vel_{};
  std::array<Vec3, kMaxPreview> td_pos_{}, td_vel_{};

  // workspace
  std::array<HorizontalPhase, kMaxPreview> hphase_{};
  HorizonInputs hin_;
  HorizonAffine affine_;
  FootstepMat x_des_ = FootstepMat::Zero();   ///< desired footsteps (n x 2)
  FootstepMat x_ft_ = FootstepMat::Zero();    ///< target footsteps (n x 2)
  FootstepMat x_loc_ = FootstepMat::Zero();   ///< target footsteps relative to hin_.origin
  Eigen::Matrix<double, 2 * kMaxPreview, 2> s_to_ = Eigen::Matrix<double, 2 * kMaxPreview, 2>::Zero();
  Eigen::Matrix<double, 2 * kMaxPreview, 2> s_td_ = Eigen::Matrix<double, 2 * kMaxPreview, 2>::Zero();
  std::array<FootState, 2> feet_{};
  std::unique_ptr<FootstepQp> qp_;  ///< footstep/CoP QP workspace (created in the constructor)
};

}  // namespace runsim::planner
