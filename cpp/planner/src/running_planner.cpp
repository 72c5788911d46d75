/// \file running_planner.cpp
/// Online running planner (thesis ch. 3, errata readings): touch-down preview, vertical and
/// horizontal planning over n phases, evaluation at t + dt, desired footsteps, swing feet.
#include "runsim/planner/running_planner.hpp"
#include "runsim/planner/ticks.hpp"

#include "runsim/planner/footstep_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <utility>
#include <stdexcept>
#include <string>

namespace runsim::planner {

const char* to_string(PlannerStatus status) {
  switch (status) {
    case PlannerStatus::kOk: return "ok";
    case PlannerStatus::kInvalidInput: return "invalid_input";
    case PlannerStatus::kSingular: return "singular";
    case PlannerStatus::kQpFailed: return "qp_failed";
    case PlannerStatus::kDiverged: return "diverged";
  }
  return "unknown";
}

namespace {

/// Largest number of phase shifts one update() may perform (a larger time jump is invalid input).
constexpr int kMaxShiftsPerUpdate = 64;
/// Remaining swing time below which a swing foot is snapped to its target, s.
constexpr double kMinSwingRemaining = 1e-9;

inline Foot other(Foot f) { return f == Foot::kLeft ? Foot::kRight : Foot::kLeft; }
inline int idx(Foot f) { return static_cast<int>(f); }

void require(bool ok, const char* name, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("PlannerParams.") + name + ": " + what);
}

/// Ballistic flight (eq. 3.3) from (p0, v0) over s seconds, g vector [0, 0, -g].
inline void ballistic(const Vec3& p0, const Vec3& v0, double s, double g, Vec3& p, Vec3& v,
                      Vec3& a) {
  a = Vec3(0.0, 0.0, -g);
  p = p0 + v0 * s + 0.5 * a * s * s;
  v = v0 + a * s;
}

}  // namespace

const std::vector<FieldInfo<PlannerParams>>& PlannerParams::fields() {
  static const std::vector<FieldInfo<PlannerParams>> table = [] {
    FieldTable<PlannerParams> t;
    RUNSIM_FIELD(t, mass_kg, "kg", "robot mass m (Table A.1)").gt(0.0);
    RUNSIM_FIELD(t, gravity, "m/s^2", "g (gravity vector [0, 0, -g])").gt(0.0);
    RUNSIM_FIELD(t, dt_s, "s", "sampling time = one tick; references are at t + dt").gt(0.0);
    RUNSIM_FIELD(t, n_preview, "", "number of preview phases n").range(2, kMaxPreview);
    RUNSIM_FIELD(t, stance_time_s, "s", "stance time T_s of every phase (whole ticks)").gt(0.0);
    RUNSIM_FIELD(t, flight_time_s, "s", "flight time T_f before every stance (whole ticks)").min(0.0);
    RUNSIM_FIELD(t, z_td_des_m, "m", "desired touch-down CoM height z_TD,des").gt(0.0).max(3.0);
    RUNSIM_FIELD(t, z_floor_m, "m", "floor height for the force focus point");
    RUNSIM_FIELD(t, n_focus_samples, "",
                 "force-focus sample points n_f (interior midpoints of the stance; 1 sample has no "
                 "spread, so the focus cost is singular)")
        .range(2, kMaxFocusSamples);
    RUNSIM_FIELD(t, v_ref, "m/s", "commanded CoM velocity (z ignored)").range(-5.0, 5.0).config_key("v_ref_mps");
    RUNSIM_FIELD(t, chidot_to_n_des, "m/s", "desired final take-off velocity (QP cost)")
        .range(-5.0, 5.0)
        .config_key("chidot_to_n_des_mps");
    RUNSIM_FIELD(t, chiddot_to_n_des, "m/s^2", "final take-off acceleration")
        .range(-50.0, 50.0)
        .config_key("chiddot_to_n_des_mps2");
    RUNSIM_FIELD(t, step_width_nominal_m, "m", "nominal step width W_nom").range(0.0, 1.0);
    RUNSIM_FIELD(t, swing_apex_height_m, "m", "swing-foot apex above max(start, target)").range(0.0, 0.5);
    RUNSIM_FIELD(t, foot_height_m, "m",
                 "height of the foot reference point above the floor in contact (a robot's foot frame "
                 "may sit slightly below its sole: negative)")
        .range(-0.5, 0.5);
    RUNSIM_FIELD(t, min_replan_stance_s, "s",
                 "optional guard: below this remaining stance time the plan is held, not re-planned "
                 "(0: re-plan every tick, thesis 3.3.1)")
        .range(0.0, 0.2);
    RUNSIM_FIELD(t, footstep_mode, "", "targets = desired footsteps (ch. 3), or the footstep/CoP QP (ch. 4)")
        .choice_names({"analytic", "optimal"});
    RUNSIM_FIELD(t, desired_pattern, "", "desired-footstep layout (errata)").choice_names({"grid", "reanchor"});
    RUNSIM_FIELD(t, gait, "", "single- or double-stance footsteps (sec. 4.3)").choice_names({"running", "hopping"});
    RUNSIM_FIELD(t, alpha_ft, "1/m^2", "QP weight of the footstep adjustment, i > 1 (and i = 1 in flight)").gt(0.0);
    RUNSIM_FIELD(t, alpha_ft_first_stance, "1/m^2", "QP weight of footstep 1 in stance (errata: 0)").min(0.0);
    RUNSIM_FIELD(t, alpha_v, "s^2/m^2", "QP weight of the final take-off velocity error").min(0.0);
    RUNSIM_FIELD(t, step_length_max_m, "m", "L_max, footstep region semi-axis along x").gt(0.0);
    RUNSIM_FIELD(t, step_width_min_m, "m", "W_min").min(0.0);
    RUNSIM_FIELD(t, step_width_max_m, "m", "W_max (> W_min)").gt(0.0);
    RUNSIM_FIELD(t, foot_length_m, "m", "stance-foot support rectangle (CoP region), x").gt(0.0);
    RUNSIM_FIELD(t, foot_width_m, "m", "stance-foot support rectangle (CoP region), y").gt(0.0);
    RUNSIM_FIELD(t, region_polygon_edges, "", "edges of the polygon inscribed in the half-ellipse").range(2, 64);
    RUNSIM_FIELD(t, cop_adaptation, "", "footstep 1 free inside the stance foot in stance (sec. 4.2)");
    RUNSIM_FIELD(t, step_timing, "",
                 "step-timing adaptation (ours; thesis future work 2): in stance, phase 1's stance duration chosen "
                 "by the footstep cost of the re-plan");
    RUNSIM_FIELD(t, stance_time_min_s, "s", "step timing: shortest stance (whole ticks)").gt(0.0);
    RUNSIM_FIELD(t, stance_time_max_s, "s", "step timing: longest stance (whole ticks)").gt(0.0);
    RUNSIM_FIELD(t, timing_step_s, "s", "step timing: spacing of the candidate stance durations (whole ticks)").gt(0.0);
    RUNSIM_FIELD(t, timing_min_gain, "",
                 "step timing: relative cost decrease needed to change the stance duration (hysteresis)")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, timing_freeze_s, "s", "step timing: no change with less stance than this left").min(0.0);
    RUNSIM_FIELD(t, timing_cost_min, "",
                 "step timing: no search while the re-plan's footstep cost (eq. 4.1 terms) is below this")
        .min(0.0);
    RUNSIM_FIELD(t, lateral_recovery, "",
                 "lateral recovery (ours, issue 12): while the lateral footstep cost is large, the regions use "
                 "lateral_width_min_m instead of W_min (and, with lateral_timing, the stance duration is adapted)");
    RUNSIM_FIELD(t, lateral_width_min_m, "m",
                 "lateral recovery: W_min while it is on (negative: the next foot may cross the stance foot's line)")
        .range(-0.5, 0.5);
    RUNSIM_FIELD(t, lateral_cost_min, "",
                 "lateral recovery: on while the re-plan's lateral footstep cost (eq. 4.1's y terms) is at least this")
        .min(0.0);
    RUNSIM_FIELD(t, lateral_timing, "",
                 "lateral recovery: also adapt phase 1's stance duration (the step-timing search, gated on the lateral cost)");
    RUNSIM_FIELD(t, reanchor_on_error, "",
                 "speed re-anchoring (ours, issue 12; thesis Fig. 7.8): a measured horizontal CoM velocity more than "
                 "reanchor_dv_mps off the command becomes the command, the desired footsteps re-anchored at the last "
                 "placed foot, and the command returns at reanchor_decel_mps2");
    RUNSIM_FIELD(t, reanchor_dv_mps, "m/s", "speed re-anchoring: velocity error that re-anchors").gt(0.0).max(5.0);
    RUNSIM_FIELD(t, reanchor_decel_mps2, "m/s^2", "speed re-anchoring: rate of the command's return").gt(0.0).max(20.0);
    RUNSIM_FIELD(t, reanchor_v_max_mps, "m/s", "speed re-anchoring: largest effective command").gt(0.0).max(5.0);
    return t.take();
  }();
  return table;
}

int PlannerParams::stance_ticks() const { return whole_ticks(stance_time_s, dt_s); }
int PlannerParams::flight_ticks() const { return whole_ticks(flight_time_s, dt_s); }

void PlannerParams::validate() const {
  validate_fields(*this, fields(), "PlannerParams");
  require(z_floor_m < z_td_des_m, "z_floor_m", "must be below z_td_des_m");
  require(step_width_max_m > step_width_min_m, "step_width_max_m", "must be > step_width_min_m");
  require(step_width_max_m > lateral_width_min_m, "lateral_width_min_m", "must be < step_width_max_m");
  require(min_replan_stance_s < stance_time_s, "min_replan_stance_s", "must be in [0, stance_time_s)");
  for (const auto& [name, T] : {std::pair<const char*, double>{"stance_time_s", stance_time_s},
                                std::pair<const char*, double>{"flight_time_s", flight_time_s}}) {
    char buf[160];
    const char* err = whole_ticks_error(T, dt_s, buf, sizeof buf);
    require(err == nullptr, name, err);
  }
  require(stance_ticks() >= 1, "stance_time_s", "must be at least one tick of dt_s");
  for (const auto& [name, T] : {std::pair<const char*, double>{"stance_time_min_s", stance_time_min_s},
                                std::pair<const char*, double>{"stance_time_max_s", stance_time_max_s},
                                std::pair<const char*, double>{"timing_step_s", timing_step_s}}) {
    char buf[160];
    const char* err = whole_ticks_error(T, dt_s, buf, sizeof buf);
    require(err == nullptr, name, err);
  }
  if (adapts_timing()) {
    require(stance_time_min_s <= stance_time_s, "stance_time_min_s", "must be <= stance_time_s");
    require(stance_time_max_s >= stance_time_s, "stance_time_max_s", "must be >= stance_time_s");
  }
}

RunningPlanner::RunningPlanner(const PlannerParams& p) : params_(p) {
  // validate every parameter once; the loop trusts them afterwards
  p.validate();
  n_ = p.n_preview;
  n_f_ = p.flight_ticks();
  n_s_ = p.stance_ticks();
  n_p_ = n_f_ + n_s_;
  // the phase times the planner works with are the whole-tick ones
  params_.flight_time_s = n_f_ * p.dt_s;
  params_.stance_time_s = n_s_ * p.dt_s;
  t_period_ = n_p_ * p.dt_s;
  n_s1_ = n_s_;
  n_s_min_ = whole_ticks(p.stance_time_min_s, p.dt_s);
  n_s_max_ = whole_ticks(p.stance_time_max_s, p.dt_s);
  n_step_ = std::max(1, whole_ticks(p.timing_step_s, p.dt_s));
  n_freeze_ = static_cast<int>(std::ceil(p.timing_freeze_s / p.dt_s - 1e-9));
  out_.n = n_;
  v_goal_ = params_.v_ref.head<2>();
  qp_ = std::make_unique<FootstepQp>(params_);
}

RunningPlanner::~RunningPlanner() = default;

bool RunningPlanner::input_finite(const PlannerInput& s) const {
  return s.com_pos.allFinite() && s.com_vel.allFinite() && s.com_acc.allFinite() &&
         s.foot_pos[0].allFinite() && s.foot_pos[1].allFinite();
}

bool RunningPlanner::tick_of(double t, std::int64_t& k) const {
  const double ticks = t / params_.dt_s;
  if (!std::isfinite(ticks) || std::abs(ticks) > 1e15) return false;
  k = std::llround(ticks);
  return true;
}

Vec2 RunningPlanner::lateral_offset(Foot f) const {
  // left feet +W_nom/2, right feet -W_nom/2 about the line of travel (grid differences only)
  return Vec2(0.0, (f == Foot::kLeft ? 0.5 : -0.5) * params_.step_width_nominal_m);
}

PlannerStatus RunningPlanner::reset(double t0, const PlannerInput& state, Foot stance_foot) {
  std::int64_t k0 = 0;
  if (!tick_of(t0, k0) || !input_finite(state)) {
    out_.status = PlannerStatus::kInvalidInput;
    return out_.status;
  }
  const int s = idx(stance_foot), o = 1 - s;
  // phase 1 starts at its touch-down: the reset tick is phase 1's first stance tick (t_p,1 = T_f)
  phase_start_tick_ = k0 - n_f_;
  n_s1_ = n_s_;
  lat_on_ = false;
  stance_foot_ = stance_foot;
  phase_count_ = 0;
  grid_foot0_ = stance_foot;
  stance_feet_ = state.foot_pos;
  stance_captured_ = true;
  if (params_.gait == Gait::kHopping) {
    stance_pos_ = 0.5 * (state.foot_pos[0] + state.foot_pos[1]);
    for (int f = 0; f < 2; ++f) {
      feet_[f] = FootState{};
      feet_[f].planted = true;
      feet_[f].pos = state.foot_pos[f];
      feet_[f].t_ref = t0;
    }
  } else {
    stance_pos_ = state.foot_pos[s];
    feet_[s] = FootState{};
    feet_[s].planted = true;
    feet_[s].pos = state.foot_pos[s];
    feet_[s].t_ref = t0;
    // the other foot lifts at t0 and lands at the touch-down of phase 2 (a shorter first swing)
    feet_[o] = FootState{};
    feet_[o].planted = false;
    feet_[o].pos = state.foot_pos[o];
    feet_[o].t_ref = t0;
    feet_[o].lo_tick = k0;
    feet_[o].land_tick = phase_start_tick_ + n_p_ + n_f_;
    feet_[o].z_lo = state.foot_pos[o].z();
  }
  grid_origin_ = stance_pos_.head<2>();
  grid_j0_ = 0;
  if (recovering_) params_.v_ref.head<2>() = v_goal_;  // a reset ends a re-anchoring
  recovering_ = false;
  reanchor_offset_ = 0.0;
  reanchor_count_ = 0;
  started_ = true;
  have_plan_ = false;
  t_last_ = t0;
  return update(t0, state);
}

bool RunningPlanner::set_velocity(const Vec3& v_ref) {
  if (!v_ref.allFinite()) return false;
  v_goal_ = v_ref.head<2>();
  if (recovering_) return true;  // the re-anchored command ramps back to it (reanchor())
  rebase_velocity(v_goal_);
  return true;
}

void RunningPlanner::rebase_velocity(const Vec2& v) {
  if (v == params_.v_ref.head<2>()) return;
  // re-base the grid at phase 1's desired footstep under the old speed (see the header)
  grid_origin_ += static_cast<double>(phase_count_ - grid_j0_) * params_.v_ref.head<2>() * t_period_;
  grid_j0_ = phase_count_;
  params_.v_ref.head<2>() = v;
}

void RunningPlanner::reanchor(const PlannerInput& state) {
  // along the commanded direction only (x when at rest): the lateral velocity swings with every
  // step (~0.5 m/s at 0.5 m/s), and a lateral re-anchoring would chase that sway
  const double ng = v_goal_.norm();
  const Vec2 e = ng > 1e-9 ? Vec2(v_goal_ / ng) : Vec2(1.0, 0.0);
  const double along = e.dot(state.com_vel.head<2>());
  const double cmd = ng + reanchor_offset_;
  if (std::abs(along - cmd) > params_.reanchor_dv_mps) {
    reanchor_offset_ = std::clamp(along, -params_.reanchor_v_max_mps, params_.reanchor_v_max_mps) - ng;
    // the grid from the last placed foot: phase 1's (stance) or phase 0's (flight), minus the
    // grid's lateral offset of that step (desired_footsteps() adds it back)
    const int j = stance_captured_ ? phase_count_ : phase_count_ - 1;
    const Foot fj = (j % 2 == 0) ? grid_foot0_ : other(grid_foot0_);
    grid_origin_ = stance_pos_.head<2>() - (lateral_offset(fj) - lateral_offset(grid_foot0_));
    grid_j0_ = j;
    params_.v_ref.head<2>() = v_goal_ + reanchor_offset_ * e;
    ++reanchor_count_;
    recovering_ = true;
    return;
  }
  if (!recovering_) return;
  // back to the commanded speed at the rate limit
  const double step = params_.reanchor_decel_mps2 * params_.dt_s;
  if (std::abs(reanchor_offset_) > step) {
    reanchor_offset_ -= std::copysign(step, reanchor_offset_);
    rebase_velocity(v_goal_ + reanchor_offset_ * e);
  } else {
    reanchor_offset_ = 0.0;
    rebase_velocity(v_goal_);
    recovering_ = false;
  }
}

void RunningPlanner::shift_phase() {
  // take-off of phase 1 (thesis 3.3.1, third case): phase 2 becomes phase 1
  const std::int64_t k_to = phase_start_tick_ + n_p1();
  const double t_to = tick_time(k_to);
  if (params_.gait == Gait::kHopping) {
    for (int f = 0; f < 2; ++f) {
      FootState& fs = feet_[f];
      fs.planted = false;
      fs.vel.setZero();
      fs.acc.setZero();
      fs.t_ref = t_to;
      fs.lo_tick = k_to;
      fs.land_tick = k_to + n_f_;
      fs.z_lo = fs.pos.z();
    }
  } else {
    // the old stance foot lifts and lands at the touch-down of the phase after next
    FootState& fs = feet_[idx(stance_foot_)];
    fs.planted = false;
    fs.vel.setZero();
    fs.acc.setZero();
    fs.t_ref = t_to;
    fs.lo_tick = k_to;
    fs.land_tick = k_to + n_p_ + n_f_;
    fs.z_lo = fs.pos.z();
    stance_foot_ = other(stance_foot_);
  }
  // lateral recovery: off at a take-off whose last plan needed no large lateral change
  if (lat_on_ && lateral_cost() < params_.lateral_cost_min) lat_on_ = false;
  phase_start_tick_ = k_to;
  n_s1_ = n_s_;  // the new phase 1 starts with the nominal stance
  ++phase_count_;
  stance_captured_ = false;
}

void RunningPlanner::desired_footsteps() {
  const Vec2 step = params_.v_ref.head<2>() * t_period_;
  const bool hop = params_.gait == Gait::kHopping;
  if (params_.desired_pattern == DesiredPattern::kGrid) {
    // fixed grid from the initial stance foot (errata "Desired footsteps")
    for (int i = 0; i < n_; ++i) {
      const int j = phase_count_ + i;
      Vec2 d = grid_origin_ + static_cast<double>(j - grid_j0_) * step;
      if (!hop) {
        const Foot fj = (j % 2 == 0) ? grid_foot0_ : other(grid_foot0_);
        d += lateral_offset(fj) - lateral_offset(grid_foot0_);
      }
      x_des_.row(i) = d.transpose();
    }
  } else {
    // re-anchored at the last placed foot: phase 1's foot in stance, phase 0's in flight
    const int a = stance_captured_ ? 0 : -1;
    const Foot fa = stance_captured_ ? stance_foot_ : other(stance_foot_);
    for (int i = 0; i < n_; ++i) {
      Vec2 d = stance_pos_.head<2>() + static_cast<double>(i - a) * step;
      if (!hop) {
        const Foot fi = (i % 2 == 0) ? stance_foot_ : other(stance_foot_);
        d += lateral_offset(fi) - lateral_offset(fa);
      }
      x_des_.row(i) = d.transpose();
    }
  }
}

PlannerStatus RunningPlanner::choose_targets(bool stance, const PlannerInput& state) {
  // analytic targets: the desired footsteps; in stance footstep 1 is the physical stance foot
  x_ft_.topRows(n_) = x_des_.topRows(n_);
  if (stance) x_ft_.row(0) = stance_pos_.head<2>().transpose();
  out_.qp_iterations = 0;
  if (params_.footstep_mode != FootstepMode::kOptimal) return PlannerStatus::kOk;
  // footstep/CoP QP (thesis ch. 4) through S_TO = G X + h, in the horizon's frame (origin
  // hin_.origin: every position below is relative to it)
  const Vec2 o = hin_.origin;
  FootstepQpInputs in;
  in.n = n_;
  in.stance = stance;
  in.hopping = params_.gait == Gait::kHopping;
  in.right_first = stance_foot_ == Foot::kRight;
  in.prev = stance_pos_.head<2>() - o;
  const Vec2 half(0.5 * params_.foot_length_m, 0.5 * params_.foot_width_m);
  if (in.hopping) {
    // both feet: the box spanned by the outer contact points of the two feet
    in.support_lo = stance_feet_[0].head<2>().cwiseMin(stance_feet_[1].head<2>()) - half - o;
    in.support_hi = stance_feet_[0].head<2>().cwiseMax(stance_feet_[1].head<2>()) + half - o;
  } else {
    in.support_lo = stance_pos_.head<2>() - half - o;
    in.support_hi = stance_pos_.head<2>() + half - o;
  }
  in.flight_shift = params_.flight_time_s * state.com_vel.head<2>();
  in.tf = params_.flight_time_s;
  in.x_des.topRows(n_) = x_des_.topRows(n_).rowwise() - o.transpose();
  in.v_des = params_.chidot_to_n_des;
  in.relaxed_width = lat_on_;
  const qp::QpStatus st = qp_->solve(affine_, in);
  out_.qp_iterations = qp_->iterations();
  if (st != qp::QpStatus::kOptimal) return PlannerStatus::kQpFailed;  // analytic targets kept
  x_ft_.topRows(n_) = qp_->x().topRows(n_).rowwise() + o.transpose();
  return PlannerStatus::kOk;
}

PlannerStatus RunningPlanner::update(double t, const PlannerInput& state) {
  // bad input: keep the previous plan and output, report it
  std::int64_t k = 0;
  if (!started_ || !tick_of(t, k) || t < t_last_ || !input_finite(state)) {
    out_.status = PlannerStatus::kInvalidInput;
    return out_.status;
  }
  // take-off case: shift phases until tick k lies in phase 1 (integer clock: exactly n_p ticks)
  int shifts = 0;
  while (k - phase_start_tick_ >= n_p1()) {
    if (++shifts > kMaxShiftsPerUpdate) {
      out_.status = PlannerStatus::kInvalidInput;
      return out_.status;
    }
    shift_phase();
  }
  t_last_ = t;
  const bool stance = k - phase_start_tick_ >= n_f_;
  // touch-down: capture the physical stance foot (held fixed: no slippage, thesis 3.3.2)
  if (stance && !stance_captured_) {
    if (params_.gait == Gait::kHopping) {
      for (int f = 0; f < 2; ++f) {
        feet_[f].planted = true;
        feet_[f].pos = state.foot_pos[f];
        feet_[f].vel.setZero();
        feet_[f].acc.setZero();
        feet_[f].t_ref = t;
        stance_feet_[f] = state.foot_pos[f];
      }
      stance_pos_ = 0.5 * (state.foot_pos[0] + state.foot_pos[1]);
    } else {
      FootState& fs = feet_[idx(stance_foot_)];
      fs.planted = true;
      fs.pos = state.foot_pos[idx(stance_foot_)];
      fs.vel.setZero();
      fs.acc.setZero();
      fs.t_ref = t;
      stance_pos_ = fs.pos;
      stance_feet_[idx(stance_foot_)] = fs.pos;
    }
    stance_captured_ = true;
  }
  // speed re-anchoring after a large velocity error (not in the phase begun by a reset, which
  // starts from rest or from another gait)
  if (params_.reanchor_on_error && params_.gait == Gait::kRunning && phase_count_ > 0) reanchor(state);
  // optional near take-off guard: keep the last plan (see PlannerParams::min_replan_stance_s)
  PlannerStatus status = PlannerStatus::kOk;
  const double remaining = tick_time(phase_start_tick_ + n_p1()) - t;
  const bool freeze = stance && have_plan_ && remaining < params_.min_replan_stance_s &&
                      plan_phase_count_ == phase_count_;
  out_.replanned = !freeze;
  // step timing: not in the phase begun by a reset (from a standstill or at a gait switch the first
  // stance starts far from the gait, and its cost says so without a disturbance)
  const bool running = params_.gait == Gait::kRunning;
  const bool lat_timing = params_.lateral_recovery && params_.lateral_timing && lat_on_;
  const bool timing = (params_.step_timing || lat_timing) && stance && running && phase_count_ > 0;
  if (!freeze) {
    status = timing ? replan_timing(t, k, state) : replan(t, k, state, stance);
    out_.timing_cost = plan_cost();
    out_.lateral_cost = lateral_cost();
    // lateral recovery: on from the first tick whose plan needs a large lateral change (from the
    // next tick's re-plan on; not in the phase begun by reset(), which starts far from the gait)
    if (params_.lateral_recovery && running && phase_count_ > 0 && !lat_on_ &&
        out_.lateral_cost >= params_.lateral_cost_min) {
      lat_on_ = true;
    }
  }
  out_.lateral_recovery = lat_on_;
  evaluate_outputs(t, k);
  out_.status = status;
  return status;
}

PlannerStatus RunningPlanner::replan(double t, std::int64_t k, const PlannerInput& state, bool stance) {
  const double g = params_.gravity, Tf = params_.flight_time_s, Ts = params_.stance_time_s;
  // the off-tick part of t (0 up to rounding when t is a tick time, |.| <= dt / 2 otherwise)
  const double t_off = t - tick_time(k);
  // touch-down state of phase 1 (thesis 3.3.1): measured in stance, ballistic (3.30) in flight.
  // Remaining times come from the tick clock: in stance at least one tick is left (the last
  // stance tick plans the final dt of the stance), in flight the time to the touch-down tick.
  Vec3 p1, v1, a1;
  double ts1, t_td1;
  if (stance) {
    p1 = state.com_pos;
    v1 = state.com_vel;
    a1 = state.com_acc;
    ts1 = static_cast<double>(phase_start_tick_ + n_p1() - k) * params_.dt_s - t_off;
    t_td1 = t;
  } else {
    const double dTf = static_cast<double>(phase_start_tick_ + n_f_ - k) * params_.dt_s - t_off;
    ballistic(state.com_pos, state.com_vel, dTf, g, p1, v1, a1);
    ts1 = Ts;
    t_td1 = tick_time(phase_start_tick_ + n_f_);
  }
  // vertical planning phase by phase (eqs. 3.5-3.8); results go to temporaries first so that a
  // failure keeps the previous plan intact
  std::array<PolyCoeffs<5>, kMaxPreview> pz;
  std::array<double, kMaxPreview> ts, t_td;
  std::array<Vec3, kMaxPreview> td_p, td_v, to_p, to_v;
  double z = p1.z(), zd = v1.z(), zdd = a1.z();
  for (int i = 0; i < n_; ++i) {
    ts[i] = (i == 0) ? ts1 : Ts;
    // phase i's touch-down tick: start + n_f + i n_p (phase 1 in stance: the plan starts at t)
    t_td[i] = (i == 0) ? t_td1
                       : tick_time(phase_start_tick_ + n_p1() + n_f_ + static_cast<std::int64_t>(i - 1) * n_p_);
    td_p[i].z() = z;
    td_v[i].z() = zd;
    if (!solve_vertical_phase(z, zd, zdd, ts[i], Tf, params_.z_td_des_m, g, pz[i]))
      return PlannerStatus::kSingular;
    double zto, zdto, zddto;
    eval_poly<5>(pz[i], ts[i], zto, zdto, zddto);
    to_p[i].z() = zto;
    to_v[i].z() = zdto;
    vertical_flight(zto, zdto, Tf, g, z, zd);
    zdd = -g;
  }
  // per-phase horizontal matrices (eqs. 3.10-3.18)
  for (int i = 0; i < n_; ++i) {
    if (!build_horizontal_phase(pz[i], ts[i], params_.z_floor_m, g, params_.n_focus_samples,
                                hphase_[i]))
      return PlannerStatus::kSingular;
  }
  // boundary data and the affine take-off map S_TO = G X_ft + h (eqs. 3.19-3.26), in a frame at
  // the last stance foot: the horizon's numbers (h ~ the CoM's distance from the origin of X) and
  // so the QP's rounding do not grow with the distance from the world origin
  const Vec2 o = stance_pos_.head<2>();
  hin_.n = n_;
  hin_.origin = o;
  hin_.s_td1.row(0) = (p1.head<2>() - o).transpose();
  hin_.s_td1.row(1) = v1.head<2>().transpose();
  hin_.a_td1 = a1.head<2>();
  hin_.a_ton = params_.chiddot_to_n_des;
  for (int i = 0; i < n_; ++i) hin_.tf[i] = Tf;
  horizon_affine(hphase_.data(), hin_, affine_);
  // footsteps: desired pattern, then targets (analytic or QP)
  desired_footsteps();
  PlannerStatus status = choose_targets(stance, state);
  // waypoints by forward propagation, then the horizontal coefficients p = E H (eq. 3.16), in the
  // horizon's frame; the translated problem's solution is the translated solution (a constant
  // polynomial is its own focus-optimal member), so the origin is added back to positions and p_0
  x_loc_.topRows(n_) = x_ft_.topRows(n_).rowwise() - o.transpose();
  horizon_propagate(hphase_.data(), hin_, x_loc_.topRows(n_), s_to_.topRows(2 * n_),
                    s_td_.topRows(2 * n_));
  for (int i = 0; i < n_; ++i) {
    for (int a = 0; a < 2; ++a) {
      Eigen::Matrix<double, 5, 1> H;
      H << s_td_(2 * i, a), s_td_(2 * i + 1, a), (i == 0 ? hin_.a_td1(a) : 0.0),
          (i == n_ - 1 ? hin_.a_ton(a) : 0.0), x_loc_(i, a);
      PolyCoeffs<6>& pc = (a == 0) ? px_[i] : py_[i];
      pc.noalias() = hphase_[i].E * H;
      pc(0) += o(a);
      td_p[i](a) = s_td_(2 * i, a) + o(a);
      td_v[i](a) = s_td_(2 * i + 1, a);
      to_p[i](a) = s_to_(2 * i, a) + o(a);
      to_v[i](a) = s_to_(2 * i + 1, a);
    }
  }
  // commit the plan
  for (int i = 0; i < n_; ++i) {
    if (!px_[i].allFinite() || !py_[i].allFinite()) return PlannerStatus::kSingular;
  }
  pz_ = pz;
  ts_ = ts;
  td_time_ = t_td;
  td_pos_ = td_p;
  td_vel_ = td_v;
  to_pos_ = to_p;
  to_vel_ = to_v;
  plan_t0_ = t;
  plan_p0_ = state.com_pos;
  plan_v0_ = state.com_vel;
  have_plan_ = true;
  plan_phase_count_ = phase_count_;
  return status;
}

double RunningPlanner::plan_cost() const {
  // eq. 4.1's terms on the committed plan: footstep errors (footstep 1 in stance weighted by
  // alpha_ft,1) and the final take-off velocity error
  double c = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double w = (i == 0) ? params_.alpha_ft_first_stance : params_.alpha_ft;
    c += w * (x_ft_.row(i) - x_des_.row(i)).squaredNorm();
  }
  c += params_.alpha_v * (to_vel_[n_ - 1].head<2>() - params_.chidot_to_n_des).squaredNorm();
  return c;
}

double RunningPlanner::lateral_cost() const {
  double c = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double w = (i == 0) ? params_.alpha_ft_first_stance : params_.alpha_ft;
    const double e = x_ft_(i, 1) - x_des_(i, 1);
    c += w * e * e;
  }
  const double ev = to_vel_[n_ - 1].y() - params_.chidot_to_n_des.y();
  return c + params_.alpha_v * ev * ev;
}

void RunningPlanner::set_stance_ticks(int n_s1) {
  n_s1_ = n_s1;
  // the foot in the air lands at phase 2's touch-down
  FootState& fs = feet_[1 - idx(stance_foot_)];
  if (!fs.planted) fs.land_tick = phase_start_tick_ + n_p1() + n_f_;
}

PlannerStatus RunningPlanner::replan_timing(double t, std::int64_t k, const PlannerInput& state) {
  // the current duration first: its cost is the reference of the hysteresis
  const int cur = n_s1_;
  PlannerStatus st = replan(t, k, state, true);
  const int elapsed = static_cast<int>(k - phase_start_tick_) - n_f_;  // stance ticks before tick k
  const int left = cur - elapsed;
  const double c_cur = plan_cost();
  // the search's gate: the whole cost (step_timing) or, for the lateral recovery alone, its lateral share
  const bool gate = params_.step_timing ? c_cur < params_.timing_cost_min
                                        : lateral_cost() < params_.lateral_cost_min;
  if (st != PlannerStatus::kOk || left <= n_freeze_ || gate) return st;
  double c_best = c_cur;
  int best = cur;
  // candidates around the nominal duration, j = -K/2 .. K/2 (the current one skipped)
  for (int j = -kTimingCandidates / 2; j <= kTimingCandidates / 2; ++j) {
    const int cand = std::clamp(n_s_ + j * n_step_, n_s_min_, n_s_max_);
    if (cand == cur || cand - elapsed <= n_freeze_) continue;
    set_stance_ticks(cand);
    if (replan(t, k, state, true) != PlannerStatus::kOk) continue;
    const double c = plan_cost();
    if (c < c_best) {
      c_best = c;
      best = cand;
    }
  }
  if (best == cur || c_best >= (1.0 - params_.timing_min_gain) * c_cur) best = cur;
  set_stance_ticks(best);
  return replan(t, k, state, true);
}

Subphase RunningPlanner::eval_plan(double t_abs, Vec3& pos, Vec3& vel, Vec3& acc) const {
  const double g = params_.gravity;
  // before the first touch-down: the ballistic flight from the measured state (flight case)
  if (t_abs < td_time_[0]) {
    ballistic(plan_p0_, plan_v0_, t_abs - plan_t0_, g, pos, vel, acc);
    return Subphase::kFlight;
  }
  // eq. 3.29: find the phase, then eq. 3.28 within it
  for (int i = 0; i < n_; ++i) {
    const double s = t_abs - td_time_[i];
    if (s < ts_[i]) {
      eval_poly<6>(px_[i], s, pos.x(), vel.x(), acc.x());
      eval_poly<6>(py_[i], s, pos.y(), vel.y(), acc.y());
      eval_poly<5>(pz_[i], s, pos.z(), vel.z(), acc.z());
      return Subphase::kStance;
    }
    if (i == n_ - 1 || t_abs < td_time_[i + 1]) {
      ballistic(to_pos_[i], to_vel_[i], s - ts_[i], g, pos, vel, acc);
      return Subphase::kFlight;
    }
  }
  return Subphase::kFlight;  // unreachable
}

Subphase RunningPlanner::sample_plan(double tau, Vec3& pos, Vec3& vel, Vec3& acc) const {
  return eval_plan(t_last_ + tau, pos, vel, acc);
}

double RunningPlanner::horizon_s() const { return td_time_[n_ - 1] + ts_[n_ - 1] - t_last_; }

void RunningPlanner::eval_foot(int f, double te, const Vec2& target, Vec3& p, Vec3& v,
                               Vec3& a) const {
  const FootState& fs = feet_[f];
  const double z_tgt = params_.z_floor_m + params_.foot_height_m;
  // a planted foot is held (thesis 3.3.2); one tick after its lift-off it moves by O(dt^3): held
  if (fs.planted) {
    p = fs.pos;
    v.setZero();
    a.setZero();
    return;
  }
  // landed (by the tick clock: te is the tick after t): at the target, at rest
  const std::int64_t k_e = out_.tick + 1;
  if (k_e >= fs.land_tick) {
    p << target, z_tgt;
    v.setZero();
    a.setZero();
    return;
  }
  // horizontal: quintic re-planned from the current reference state to the (moving) target
  const double t_land = tick_time(fs.land_tick), t_lo = tick_time(fs.lo_tick);
  const double T_rem = t_land - fs.t_ref;
  if (T_rem <= kMinSwingRemaining) {
    p.head<2>() = target;
    v.head<2>().setZero();
    a.head<2>().setZero();
  } else {
    const double s = std::clamp(te - fs.t_ref, 0.0, T_rem);
    for (int k = 0; k < 2; ++k) {
      const PolyCoeffs<6> c = quintic_bvp(fs.pos(k), fs.vel(k), fs.acc(k), target(k), 0.0, 0.0, T_rem);
      eval_poly<6>(c, s, p(k), v(k), a(k));
    }
  }
  // vertical: lift to the apex over the first half, lower to the target over the second (errata 3.32)
  const double T_ft = static_cast<double>(fs.land_tick - fs.lo_tick) * params_.dt_s, half = 0.5 * T_ft;
  const double apex = std::max(fs.z_lo, z_tgt) + params_.swing_apex_height_m;
  const double s = std::clamp(te - t_lo, 0.0, T_ft);
  if (half <= 0.0) {
    p.z() = z_tgt;
    v.z() = 0.0;
    a.z() = 0.0;
  } else if (s < half) {
    const PolyCoeffs<6> c = quintic_bvp(fs.z_lo, 0.0, 0.0, apex, 0.0, 0.0, half);
    eval_poly<6>(c, s, p.z(), v.z(), a.z());
  } else {
    const PolyCoeffs<6> c = quintic_bvp(apex, 0.0, 0.0, z_tgt, 0.0, 0.0, half);
    eval_poly<6>(c, s - half, p.z(), v.z(), a.z());
  }
}

void RunningPlanner::evaluate_outputs(double t, std::int64_t k) {
  const double te = t + params_.dt_s;
  out_.tick = k;
  out_.phase_tick = static_cast<int>(k - phase_start_tick_);
  out_.phase_ticks = n_p1();
  out_.next_touchdown_tick = phase_start_tick_ + n_p1() + n_f_;
  // CoM reference at t + dt (eqs. 3.28-3.29) and leg force F = m (a + [0, 0, g]) (errata 3.1/5.1).
  // The plan is C2 across touch-down and take-off, so its value at a boundary does not depend on
  // the side it is evaluated on; the subphase at t + dt is that of tick k + 1 on the tick clock.
  eval_plan(te, out_.com_pos, out_.com_vel, out_.com_acc);
  {
    std::int64_t u = k + 1 - phase_start_tick_;
    if (u >= n_p1()) u -= n_p1();  // tick k + 1 is the next phase's take-off tick or later
    out_.subphase = (u >= n_f_) ? Subphase::kStance : Subphase::kFlight;
  }
  out_.leg_force = params_.mass_kg * (out_.com_acc + Vec3(0.0, 0.0, params_.gravity));
  // feet: stance foot held, swing feet towards their targets
  const bool hop = params_.gait == Gait::kHopping;
  const std::int64_t k_lift = phase_start_tick_ + n_p1();  // take-off tick of phase 1
  for (int f = 0; f < 2; ++f) {
    Vec2 target;
    if (hop) {
      target = x_ft_.row(0).transpose() + lateral_offset(static_cast<Foot>(f));
    } else {
      // swinging stance foot of phase 1 lands at footstep 1; the other foot at footstep 2
      const int j = (f == idx(stance_foot_)) ? 0 : 1;
      target = x_ft_.row(j).transpose();
    }
    eval_foot(f, te, target, out_.foot_pos[f], out_.foot_vel[f], out_.foot_acc[f]);
    const FootState& fs = feet_[f];
    out_.foot_contact[f] = fs.planted ? (k + 1 < k_lift) : (k + 1 >= fs.land_tick);
    // the reference at t + dt is the state the next tick re-plans the swing from
    if (!fs.planted) {
      feet_[f].pos = out_.foot_pos[f];
      feet_[f].vel = out_.foot_vel[f];
      feet_[f].acc = out_.foot_acc[f];
      feet_[f].t_ref = te;
    }
  }
  // bookkeeping and horizon
  out_.stance_foot = stance_foot_;
  out_.phase_count = phase_count_;
  out_.phase_time_s = static_cast<double>(out_.phase_tick) * params_.dt_s + (t - tick_time(k));
  out_.cop = x_ft_.row(0).transpose();
  out_.n = n_;
  for (int i = 0; i < n_; ++i) {
    out_.footstep_target.col(i) = x_ft_.row(i).transpose();
    out_.footstep_desired.col(i) = x_des_.row(i).transpose();
    out_.touch_down.col(i) << td_pos_[i], td_vel_[i];
    out_.take_off.col(i) << to_pos_[i], to_vel_[i];
  }
}

}  // namespace runsim::planner
