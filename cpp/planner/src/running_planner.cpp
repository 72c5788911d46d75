/// \file running_planner.cpp
/// Online running planner (thesis ch. 3, errata readings): touch-down preview, vertical and
/// horizontal planning over n phases, evaluation at t + dt, desired footsteps, swing feet.
#include "runsim/planner/running_planner.hpp"

#include "runsim/planner/footstep_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace runsim::planner {

const char* to_string(PlannerStatus status) {
  switch (status) {
    case PlannerStatus::kOk: return "ok";
    case PlannerStatus::kInvalidInput: return "invalid_input";
    case PlannerStatus::kSingular: return "singular";
    case PlannerStatus::kQpFailed: return "qp_failed";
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

RunningPlanner::RunningPlanner(const PlannerParams& p) : params_(p) {
  // validate every parameter once; the loop trusts them afterwards
  require(std::isfinite(p.mass_kg) && p.mass_kg > 0.0, "mass_kg", "must be finite and > 0");
  require(std::isfinite(p.gravity) && p.gravity > 0.0, "gravity", "must be finite and > 0");
  require(std::isfinite(p.dt_s) && p.dt_s > 0.0, "dt_s", "must be finite and > 0");
  require(p.n_preview >= 2 && p.n_preview <= kMaxPreview, "n_preview",
          "must be in [2, kMaxPreview=10]");
  require(std::isfinite(p.stance_time_s) && p.stance_time_s > 0.0, "stance_time_s",
          "must be finite and > 0");
  require(std::isfinite(p.flight_time_s) && p.flight_time_s >= 0.0, "flight_time_s",
          "must be finite and >= 0");
  require(std::isfinite(p.z_td_des_m), "z_td_des_m", "must be finite");
  require(std::isfinite(p.z_floor_m) && p.z_floor_m < p.z_td_des_m, "z_floor_m",
          "must be finite and below z_td_des_m");
  require(p.n_focus_samples >= 1 && p.n_focus_samples <= kMaxFocusSamples, "n_focus_samples",
          "must be in [1, kMaxFocusSamples=64]");
  require(p.v_ref.allFinite(), "v_ref", "must be finite");
  require(p.chidot_to_n_des.allFinite(), "chidot_to_n_des", "must be finite");
  require(p.chiddot_to_n_des.allFinite(), "chiddot_to_n_des", "must be finite");
  require(std::isfinite(p.step_width_nominal_m) && p.step_width_nominal_m >= 0.0,
          "step_width_nominal_m", "must be finite and >= 0");
  require(std::isfinite(p.swing_apex_height_m) && p.swing_apex_height_m >= 0.0,
          "swing_apex_height_m", "must be finite and >= 0");
  require(std::isfinite(p.foot_height_m), "foot_height_m", "must be finite");
  require(std::isfinite(p.min_replan_stance_s) && p.min_replan_stance_s >= 0.0 &&
              p.min_replan_stance_s < p.stance_time_s,
          "min_replan_stance_s", "must be in [0, stance_time_s)");
  require(std::isfinite(p.alpha_ft) && p.alpha_ft > 0.0, "alpha_ft", "must be finite and > 0");
  require(std::isfinite(p.alpha_ft_first_stance) && p.alpha_ft_first_stance >= 0.0,
          "alpha_ft_first_stance", "must be finite and >= 0");
  require(std::isfinite(p.alpha_v) && p.alpha_v >= 0.0, "alpha_v", "must be finite and >= 0");
  require(std::isfinite(p.step_length_max_m) && p.step_length_max_m > 0.0, "step_length_max_m",
          "must be finite and > 0");
  require(std::isfinite(p.step_width_min_m) && p.step_width_min_m >= 0.0, "step_width_min_m",
          "must be finite and >= 0");
  require(std::isfinite(p.step_width_max_m) && p.step_width_max_m > p.step_width_min_m,
          "step_width_max_m", "must be finite and > step_width_min_m");
  require(std::isfinite(p.foot_length_m) && p.foot_length_m > 0.0, "foot_length_m",
          "must be finite and > 0");
  require(std::isfinite(p.foot_width_m) && p.foot_width_m > 0.0, "foot_width_m",
          "must be finite and > 0");
  require(p.region_polygon_edges >= 2 && p.region_polygon_edges <= 64, "region_polygon_edges",
          "must be in [2, 64]");
  n_ = p.n_preview;
  t_period_ = p.stance_time_s + p.flight_time_s;
  out_.n = n_;
  qp_ = std::make_unique<FootstepQp>(p);
}

RunningPlanner::~RunningPlanner() = default;

bool RunningPlanner::input_finite(const PlannerInput& s) const {
  return s.com_pos.allFinite() && s.com_vel.allFinite() && s.com_acc.allFinite() &&
         s.foot_pos[0].allFinite() && s.foot_pos[1].allFinite();
}

Vec2 RunningPlanner::lateral_offset(Foot f) const {
  // left feet +W_nom/2, right feet -W_nom/2 about the line of travel (grid differences only)
  return Vec2(0.0, (f == Foot::kLeft ? 0.5 : -0.5) * params_.step_width_nominal_m);
}

PlannerStatus RunningPlanner::reset(double t0, const PlannerInput& state, Foot stance_foot) {
  if (!std::isfinite(t0) || !input_finite(state)) {
    out_.status = PlannerStatus::kInvalidInput;
    return out_.status;
  }
  const int s = idx(stance_foot), o = 1 - s;
  // phase 1 starts at its touch-down: t_p,1 = T_f. In floating point t0 - (t0 - T_f) can round
  // below T_f (2.0 - (2.0 - 0.19) < 0.19), which would make the reset tick a flight tick (footstep
  // 1 free, a ballistic touch-down prediction): step the phase start down by ulps until the reset
  // tick is in stance (at most a few steps; t_p,1 then exceeds T_f by ~1e-16 s).
  phase_start_t_ = t0 - params_.flight_time_s;
  while (t0 - phase_start_t_ < params_.flight_time_s)
    phase_start_t_ = std::nextafter(phase_start_t_, -std::numeric_limits<double>::infinity());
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
    feet_[o].t_lo = t0;
    feet_[o].t_land = t0 + params_.stance_time_s + params_.flight_time_s;
    feet_[o].z_lo = state.foot_pos[o].z();
  }
  grid_origin_ = stance_pos_.head<2>();
  started_ = true;
  have_plan_ = false;
  t_last_ = t0;
  return update(t0, state);
}

void RunningPlanner::shift_phase() {
  // take-off of phase 1 (thesis 3.3.1, third case): phase 2 becomes phase 1
  const double t_to = phase_start_t_ + t_period_;
  const double Tf = params_.flight_time_s, Ts = params_.stance_time_s;
  if (params_.gait == Gait::kHopping) {
    for (int f = 0; f < 2; ++f) {
      FootState& fs = feet_[f];
      fs.planted = false;
      fs.vel.setZero();
      fs.acc.setZero();
      fs.t_ref = t_to;
      fs.t_lo = t_to;
      fs.t_land = t_to + Tf;
      fs.z_lo = fs.pos.z();
    }
  } else {
    // the old stance foot lifts and lands at the touch-down of the phase after next
    FootState& fs = feet_[idx(stance_foot_)];
    fs.planted = false;
    fs.vel.setZero();
    fs.acc.setZero();
    fs.t_ref = t_to;
    fs.t_lo = t_to;
    fs.t_land = t_to + Tf + Ts + Tf;
    fs.z_lo = fs.pos.z();
    stance_foot_ = other(stance_foot_);
  }
  phase_start_t_ = t_to;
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
      Vec2 d = grid_origin_ + static_cast<double>(j) * step;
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
  // footstep/CoP QP (thesis ch. 4) through S_TO = G X + h
  FootstepQpInputs in;
  in.n = n_;
  in.stance = stance;
  in.hopping = params_.gait == Gait::kHopping;
  in.right_first = stance_foot_ == Foot::kRight;
  in.prev = stance_pos_.head<2>();
  const Vec2 half(0.5 * params_.foot_length_m, 0.5 * params_.foot_width_m);
  if (in.hopping) {
    // both feet: the box spanned by the outer contact points of the two feet
    in.support_lo = stance_feet_[0].head<2>().cwiseMin(stance_feet_[1].head<2>()) - half;
    in.support_hi = stance_feet_[0].head<2>().cwiseMax(stance_feet_[1].head<2>()) + half;
  } else {
    in.support_lo = stance_pos_.head<2>() - half;
    in.support_hi = stance_pos_.head<2>() + half;
  }
  in.flight_shift = params_.flight_time_s * state.com_vel.head<2>();
  in.tf = params_.flight_time_s;
  in.x_des.topRows(n_) = x_des_.topRows(n_);
  in.v_des = params_.chidot_to_n_des;
  const qp::QpStatus st = qp_->solve(affine_, in);
  out_.qp_iterations = qp_->iterations();
  if (st != qp::QpStatus::kOptimal) return PlannerStatus::kQpFailed;  // analytic targets kept
  x_ft_.topRows(n_) = qp_->x().topRows(n_);
  return PlannerStatus::kOk;
}

PlannerStatus RunningPlanner::update(double t, const PlannerInput& state) {
  // bad input: keep the previous plan and output, report it
  if (!started_ || !std::isfinite(t) || t < t_last_ || !input_finite(state)) {
    out_.status = PlannerStatus::kInvalidInput;
    return out_.status;
  }
  // take-off case: shift phases until t lies in phase 1
  int shifts = 0;
  while (t - phase_start_t_ >= t_period_) {
    if (++shifts > kMaxShiftsPerUpdate) {
      out_.status = PlannerStatus::kInvalidInput;
      return out_.status;
    }
    shift_phase();
  }
  t_last_ = t;
  const double t_p = t - phase_start_t_;
  const bool stance = t_p >= params_.flight_time_s;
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
  // near take-off guard: keep the last plan (see PlannerParams::min_replan_stance_s)
  PlannerStatus status = PlannerStatus::kOk;
  const double remaining = t_period_ - t_p;
  const bool freeze = stance && have_plan_ && remaining < params_.min_replan_stance_s &&
                      plan_phase_count_ == phase_count_;
  out_.replanned = !freeze;
  if (!freeze) status = replan(t, state, stance);
  evaluate_outputs(t);
  out_.status = status;
  return status;
}

PlannerStatus RunningPlanner::replan(double t, const PlannerInput& state, bool stance) {
  const double g = params_.gravity, Tf = params_.flight_time_s, Ts = params_.stance_time_s;
  const double t_p = t - phase_start_t_;
  // touch-down state of phase 1 (thesis 3.3.1): measured in stance, ballistic (3.30) in flight
  Vec3 p1, v1, a1;
  double ts1, t_td1;
  if (stance) {
    p1 = state.com_pos;
    v1 = state.com_vel;
    a1 = state.com_acc;
    ts1 = t_period_ - t_p;
    t_td1 = t;
  } else {
    const double dTf = Tf - t_p;
    ballistic(state.com_pos, state.com_vel, dTf, g, p1, v1, a1);
    ts1 = Ts;
    t_td1 = t + dTf;
  }
  // vertical planning phase by phase (eqs. 3.5-3.8); results go to temporaries first so that a
  // failure keeps the previous plan intact
  std::array<PolyCoeffs<5>, kMaxPreview> pz;
  std::array<double, kMaxPreview> ts, t_td;
  std::array<Vec3, kMaxPreview> td_p, td_v, to_p, to_v;
  double z = p1.z(), zd = v1.z(), zdd = a1.z();
  double t_cur = t_td1;
  for (int i = 0; i < n_; ++i) {
    ts[i] = (i == 0) ? ts1 : Ts;
    t_td[i] = t_cur;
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
    t_cur += ts[i] + Tf;
  }
  // per-phase horizontal matrices (eqs. 3.10-3.18)
  for (int i = 0; i < n_; ++i) {
    if (!build_horizontal_phase(pz[i], ts[i], params_.z_floor_m, g, params_.n_focus_samples,
                                hphase_[i]))
      return PlannerStatus::kSingular;
  }
  // boundary data and the affine take-off map S_TO = G X_ft + h (eqs. 3.19-3.26)
  hin_.n = n_;
  hin_.s_td1.row(0) = p1.head<2>().transpose();
  hin_.s_td1.row(1) = v1.head<2>().transpose();
  hin_.a_td1 = a1.head<2>();
  hin_.a_ton = params_.chiddot_to_n_des;
  for (int i = 0; i < n_; ++i) hin_.tf[i] = Tf;
  horizon_affine(hphase_.data(), hin_, affine_);
  // footsteps: desired pattern, then targets (analytic or QP)
  desired_footsteps();
  PlannerStatus status = choose_targets(stance, state);
  // waypoints by forward propagation, then the horizontal coefficients p = E H (eq. 3.16)
  horizon_propagate(hphase_.data(), hin_, x_ft_.topRows(n_), s_to_.topRows(2 * n_),
                    s_td_.topRows(2 * n_));
  for (int i = 0; i < n_; ++i) {
    for (int a = 0; a < 2; ++a) {
      Eigen::Matrix<double, 5, 1> H;
      H << s_td_(2 * i, a), s_td_(2 * i + 1, a), (i == 0 ? hin_.a_td1(a) : 0.0),
          (i == n_ - 1 ? hin_.a_ton(a) : 0.0), x_ft_(i, a);
      PolyCoeffs<6>& pc = (a == 0) ? px_[i] : py_[i];
      pc.noalias() = hphase_[i].E * H;
      td_p[i](a) = s_td_(2 * i, a);
      td_v[i](a) = s_td_(2 * i + 1, a);
      to_p[i](a) = s_to_(2 * i, a);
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
  // landed: at the target, at rest
  if (te >= fs.t_land) {
    p << target, z_tgt;
    v.setZero();
    a.setZero();
    return;
  }
  // horizontal: quintic re-planned from the current reference state to the (moving) target
  const double T_rem = fs.t_land - fs.t_ref;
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
  const double T_ft = fs.t_land - fs.t_lo, half = 0.5 * T_ft;
  const double apex = std::max(fs.z_lo, z_tgt) + params_.swing_apex_height_m;
  const double s = std::clamp(te - fs.t_lo, 0.0, T_ft);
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

void RunningPlanner::evaluate_outputs(double t) {
  const double te = t + params_.dt_s;
  // CoM reference at t + dt (eqs. 3.28-3.29) and leg force F = m (a + [0, 0, g]) (errata 3.1/5.1)
  out_.subphase = eval_plan(te, out_.com_pos, out_.com_vel, out_.com_acc);
  out_.leg_force = params_.mass_kg * (out_.com_acc + Vec3(0.0, 0.0, params_.gravity));
  // feet: stance foot held, swing feet towards their targets
  const bool hop = params_.gait == Gait::kHopping;
  const double t_lift = phase_start_t_ + t_period_;  // take-off of phase 1
  for (int f = 0; f < 2; ++f) {
    Vec2 target;
    if (hop) {
      target = x_ft_.row(0).transpose() + lateral_offset(static_cast<Foot>(f));
    } else {
      // swinging stance foot of phase 1 lands at footstep 1; the other foot at footstep 2
      const int k = (f == idx(stance_foot_)) ? 0 : 1;
      target = x_ft_.row(k).transpose();
    }
    eval_foot(f, te, target, out_.foot_pos[f], out_.foot_vel[f], out_.foot_acc[f]);
    const FootState& fs = feet_[f];
    out_.foot_contact[f] = fs.planted ? (te < t_lift) : (te >= fs.t_land);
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
  out_.phase_time_s = t - phase_start_t_;
  out_.cop = x_ft_.row(0).transpose();
  out_.n = n_;
  for (int i = 0; i < n_; ++i) {
    out_.footstep_target.col(i) = x_ft_.row(i).transpose();
    out_.footstep_desired.col(i) = x_des_.row(i).transpose();
    out_.touch_down.col(i) << td_pos_[i], td_vel_[i];
    out_.take_off.col(i) << to_pos_[i], to_vel_[i];
  }
}

int RunningPlanner::log_row_size() const { return 39 + 16 * n_; }

std::vector<std::string> RunningPlanner::log_row_names() const {
  std::vector<std::string> names;
  names.reserve(log_row_size());
  const char* xyz[3] = {"x", "y", "z"};
  auto vec3 = [&](const std::string& base) {
    for (const char* c : xyz) names.push_back(base + "_" + c);
  };
  vec3("com_pos");
  vec3("com_vel");
  vec3("com_acc");
  vec3("leg_force");
  vec3("foot_pos_l");
  vec3("foot_pos_r");
  vec3("foot_vel_l");
  vec3("foot_vel_r");
  vec3("foot_acc_l");
  vec3("foot_acc_r");
  for (const char* s : {"contact_l", "contact_r", "subphase", "stance_foot", "phase_count",
                        "phase_time", "cop_x", "cop_y", "status"})
    names.push_back(s);
  const char* td[6] = {"x", "y", "z", "xd", "yd", "zd"};
  for (const char* q : {"target", "desired"})
    for (int i = 1; i <= n_; ++i)
      for (int c = 0; c < 2; ++c) names.push_back(std::string(q) + std::to_string(i) + "_" + xyz[c]);
  for (const char* q : {"td", "to"})
    for (int i = 1; i <= n_; ++i)
      for (const char* c : td) names.push_back(std::string(q) + std::to_string(i) + "_" + c);
  return names;
}

bool RunningPlanner::write_log_row(Eigen::Ref<Vec> out) const {
  if (out.size() != log_row_size()) return false;
  int k = 0;
  auto put3 = [&](const Vec3& v) {
    out.segment<3>(k) = v;
    k += 3;
  };
  put3(out_.com_pos);
  put3(out_.com_vel);
  put3(out_.com_acc);
  put3(out_.leg_force);
  put3(out_.foot_pos[0]);
  put3(out_.foot_pos[1]);
  put3(out_.foot_vel[0]);
  put3(out_.foot_vel[1]);
  put3(out_.foot_acc[0]);
  put3(out_.foot_acc[1]);
  out(k++) = out_.foot_contact[0] ? 1.0 : 0.0;
  out(k++) = out_.foot_contact[1] ? 1.0 : 0.0;
  out(k++) = static_cast<double>(out_.subphase);
  out(k++) = static_cast<double>(out_.stance_foot);
  out(k++) = static_cast<double>(out_.phase_count);
  out(k++) = out_.phase_time_s;
  out(k++) = out_.cop.x();
  out(k++) = out_.cop.y();
  out(k++) = static_cast<double>(out_.status);
  for (int i = 0; i < n_; ++i, k += 2) out.segment<2>(k) = out_.footstep_target.col(i);
  for (int i = 0; i < n_; ++i, k += 2) out.segment<2>(k) = out_.footstep_desired.col(i);
  for (int i = 0; i < n_; ++i, k += 6) out.segment<6>(k) = out_.touch_down.col(i);
  for (int i = 0; i < n_; ++i, k += 6) out.segment<6>(k) = out_.take_off.col(i);
  return true;
}

}  // namespace runsim::planner
