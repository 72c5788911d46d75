/// \file walking_planner.cpp
/// DCM walking planner: footstep plan from the ramped command, DCM reference by backward
/// recursion over CMP segments, DCM feedback with the CMP clamped to the support polygon, swing
/// feet on quintics. See walking_planner.hpp for the equations.
#include "runsim/planner/walking_planner.hpp"
#include "runsim/planner/ticks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace runsim::planner {

const char* to_string(WalkPhase phase) {
  switch (phase) {
    case WalkPhase::kStanding: return "standing";
    case WalkPhase::kDoubleSupport: return "double_support";
    case WalkPhase::kSingleSupport: return "single_support";
  }
  return "unknown";
}

namespace {

/// Largest number of phase transitions one update() may perform (a larger time jump is invalid).
constexpr int kMaxTransitionsPerUpdate = 64;

inline Foot other(Foot f) { return f == Foot::kLeft ? Foot::kRight : Foot::kLeft; }
inline int idx(Foot f) { return static_cast<int>(f); }
inline double side(Foot f) { return f == Foot::kLeft ? 1.0 : -1.0; }
inline double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

void require(bool ok, const char* name, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("WalkingParams.") + name + ": " + what);
}


}  // namespace

const std::vector<FieldInfo<WalkingParams>>& WalkingParams::fields() {
  static const std::vector<FieldInfo<WalkingParams>> table = [] {
    FieldTable<WalkingParams> t;
    RUNSIM_FIELD(t, mass_kg, "kg", "robot mass (leg force output)").gt(0.0);
    RUNSIM_FIELD(t, gravity, "m/s^2", "g (gravity vector [0, 0, -g])").gt(0.0);
    RUNSIM_FIELD(t, dt_s, "s", "sampling time = one tick; references are at t + dt").gt(0.0);
    RUNSIM_FIELD(t, com_height_m, "m", "constant CoM height above the floor (omega = sqrt(g / z))").gt(0.0).max(3.0);
    RUNSIM_FIELD(t, single_support_s, "s", "single-support time T_ss (whole ticks, >= 2)").gt(0.0).max(10.0);
    RUNSIM_FIELD(t, double_support_s, "s", "double-support time T_ds (whole ticks)").gt(0.0).max(10.0);
    RUNSIM_FIELD(t, start_double_support_s, "s", "initial weight shift from standing (whole ticks)").gt(0.0).max(10.0);
    RUNSIM_FIELD(t, final_double_support_s, "s", "final CMP shift to the centre of the feet at a stop (whole ticks)")
        .gt(0.0)
        .max(10.0);
    RUNSIM_FIELD(t, step_width_m, "m", "nominal lateral distance W between the feet").range(0.0, 1.0);
    RUNSIM_FIELD(t, step_length_max_m, "m", "largest path displacement per step").gt(0.0).max(2.0);
    RUNSIM_FIELD(t, v_ref, "m/s", "commanded CoM speed (z ignored)").range(-3.0, 3.0).config_key("v_ref_mps");
    RUNSIM_FIELD(t, acc_max_mps2, "m/s^2", "the command ramps to its target at this rate").gt(0.0).max(100.0);
    RUNSIM_FIELD(t, swing_apex_height_m, "m", "swing apex above max(lift-off, landing height)").range(0.0, 0.5);
    RUNSIM_FIELD(t, foot_height_m, "m", "foot reference point above the floor in contact").range(-0.5, 0.5);
    RUNSIM_FIELD(t, z_floor_m, "m", "floor height");
    RUNSIM_FIELD(t, n_preview_steps, "", "planned footsteps after the current stance foot").range(1, kMaxWalkSteps - 1);
    RUNSIM_FIELD(t, k_dcm, "", "DCM gain: r_cmp = r_ref + k_dcm (xi - xi_ref), > 1").gt(1.0).max(100.0);
    RUNSIM_FIELD(t, kp_z, "1/s^2", "vertical CoM PD, position gain").min(0.0);
    RUNSIM_FIELD(t, kd_z, "1/s", "vertical CoM PD, velocity gain").min(0.0);
    RUNSIM_FIELD(t, foot_length_m, "m", "foot support rectangle (CMP clamp), x").gt(0.0).max(1.0);
    RUNSIM_FIELD(t, foot_width_m, "m", "foot support rectangle (CMP clamp), y").gt(0.0).max(1.0);
    RUNSIM_FIELD(t, height_settle_s, "s", "CoM height quintic after a reset").gt(0.0).max(10.0);
    RUNSIM_FIELD(t, step_adjust_max_m, "m",
                 "step adjustment: largest move of the swing target when the CMP is clamped (0: off)")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, step_adjust_window, "", "share of the single support in which the swing target may move")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, step_width_min_m, "m", "an adjusted footstep stays this far lateral of the stance foot")
        .range(0.0, 1.0);
    RUNSIM_FIELD(t, dcm_error_max_m, "m", "status diverged while the DCM error exceeds this").gt(0.0);
    RUNSIM_FIELD(t, stand_dcm_tol_m, "m", "standing once the DCM error is below this ...").gt(0.0);
    RUNSIM_FIELD(t, stand_vel_tol_mps, "m/s", "... and the horizontal CoM speed below this").gt(0.0);
    return t.take();
  }();
  return table;
}

void WalkingParams::validate() const {
  validate_fields(*this, fields(), "WalkingParams");
  for (const auto& [name, T] : {std::pair<const char*, double>{"single_support_s", single_support_s},
                                std::pair<const char*, double>{"double_support_s", double_support_s},
                                std::pair<const char*, double>{"start_double_support_s", start_double_support_s},
                                std::pair<const char*, double>{"final_double_support_s", final_double_support_s}}) {
    char buf[160];
    const char* err = whole_ticks_error(T, dt_s, buf, sizeof buf);
    require(err == nullptr, name, err);
    require(whole_ticks(T, dt_s) >= 1, name, "must be at least one tick of dt_s");
  }
  require(whole_ticks(single_support_s, dt_s) >= 2, "single_support_s", "must be at least two ticks of dt_s");
}

double WalkingParams::omega() const { return std::sqrt(gravity / com_height_m); }

WalkingPlanner::WalkingPlanner(const WalkingParams& p) : params_(p) {
  p.validate();
  const double dt = p.dt_s;
  n_ss_ = whole_ticks(p.single_support_s, dt);
  n_ds_ = whole_ticks(p.double_support_s, dt);
  n_start_ = whole_ticks(p.start_double_support_s, dt);
  n_final_ = whole_ticks(p.final_double_support_s, dt);
  n_step_ = n_ss_ + n_ds_;
  T_ss_ = n_ss_ * dt;
  T_ds_ = n_ds_ * dt;
  T_start_ = n_start_ * dt;
  T_final_ = n_final_ * dt;
  T_step_ = n_step_ * dt;
  params_.single_support_s = T_ss_;
  params_.double_support_s = T_ds_;
  params_.start_double_support_s = T_start_;
  params_.final_double_support_s = T_final_;
  omega_ = p.omega();
  beta_ = std::exp(-omega_ * T_ss_);
  gamma_ = std::exp(-omega_ * T_ds_);
  kappa_ = (1.0 - gamma_) / (omega_ * T_ds_);
  kappa_final_ = (1.0 - std::exp(-omega_ * T_final_)) / (omega_ * T_final_);
  target_ = p.v_ref.head<2>();
  out_.omega = omega_;
}

bool WalkingPlanner::input_finite(const PlannerInput& s) const {
  return s.com_pos.allFinite() && s.com_vel.allFinite() && s.foot_pos[0].allFinite() &&
         s.foot_pos[1].allFinite();
}

int WalkingPlanner::duration_ticks(Mode m) const {
  switch (m) {
    case Mode::kStart: return n_start_;
    case Mode::kSingle: return n_ss_;
    case Mode::kDouble: return n_ds_;
    case Mode::kFinal: return n_final_;
    case Mode::kStanding: break;
  }
  return 0;
}

// ---------------------------------------------------------------- command ramp

Vec2 WalkingPlanner::command_at(double t) const {
  const double tau = t - t_cmd_;
  const Vec2 diff = target_ - v0_;
  const double dn = diff.norm();
  if (tau <= 0.0 || dn == 0.0) return v0_;
  const double Ts = dn / params_.acc_max_mps2;
  if (tau >= Ts) return target_;
  return v0_ + diff * (params_.acc_max_mps2 * tau / dn);
}

double WalkingPlanner::path_integral(double a, double b, Vec2& out) const {
  // P(tau) = int_{t_cmd}^{tau} v; v = v0 before t_cmd, linear ramp, then the target
  const Vec2 diff = target_ - v0_;
  const double dn = diff.norm();
  const double Ts = dn / params_.acc_max_mps2;
  auto P = [&](double t) -> Vec2 {
    const double tau = t - t_cmd_;
    if (tau <= 0.0 || dn == 0.0) return v0_ * tau;
    if (tau < Ts) return v0_ * tau + diff * (0.5 * params_.acc_max_mps2 * tau * tau / dn);
    return v0_ * Ts + diff * (0.5 * Ts) + target_ * (tau - Ts);
  };
  out = P(b) - P(a);
  return t_cmd_ + Ts;
}

Vec2 WalkingPlanner::step_length(double a) const {
  Vec2 L;
  path_integral(a, a + T_step_, L);
  const double n = L.norm();
  if (n > params_.step_length_max_m) L *= params_.step_length_max_m / n;
  return L;
}

void WalkingPlanner::set_velocity(const Vec3& v_ref) {
  pending_ = true;
  pending_stop_ = false;
  pending_target_ = v_ref.head<2>();
}

void WalkingPlanner::request_stop() {
  pending_ = true;
  pending_stop_ = true;
  pending_target_.setZero();
}

void WalkingPlanner::apply_pending(double t) {
  if (!pending_) return;
  if (!pending_target_.allFinite()) {  // a non-finite command is ignored
    pending_ = false;
    return;
  }
  v0_ = command_at(t);
  t_cmd_ = t;
  target_ = pending_target_;
  if (pending_stop_) {
    stopping_ = true;
  } else if (mode_ != Mode::kFinal) {
    stopping_ = false;  // the last foot of a stop has landed: the stop completes first
  }
  pending_ = false;
  pending_stop_ = false;
}

// ---------------------------------------------------------------- phase machine

void WalkingPlanner::enter(Mode m, std::int64_t k) {
  mode_ = m;
  phase_start_ = k;
}

void WalkingPlanner::start_swing(int f, std::int64_t k, const Vec3& p, const Vec3& v) {
  SwingFoot& s = swing_[f];
  swinging_[f] = true;
  s.lo_tick = k;
  s.land_tick = k + n_ss_;
  s.up_ticks = std::max(1, n_ss_ / 2);
  const double dt = params_.dt_s;
  const double z_land = params_.z_floor_m + params_.foot_height_m;
  const double apex = std::max(p.z(), z_land) + params_.swing_apex_height_m;
  s.z_up = Quintic::through(p.z(), v.z(), 0.0, apex, 0.0, 0.0, s.up_ticks * dt);
  s.z_down = Quintic::through(apex, 0.0, 0.0, z_land, 0.0, 0.0, (n_ss_ - s.up_ticks) * dt);
  s.target = p.head<2>();
  adjust_.setZero();
  fpos_[f] = p;
  fvel_[f] = Vec3(v.x(), v.y(), v.z());
  facc_[f].setZero();
}

void WalkingPlanner::advance_to(std::int64_t k) {
  int guard = 0;
  while (mode_ != Mode::kStanding && k - phase_start_ >= duration_ticks(mode_)) {
    if (++guard > kMaxTransitionsPerUpdate) return;
    const std::int64_t kb = phase_start_ + duration_ticks(mode_);
    switch (mode_) {
      case Mode::kStart: {
        enter(Mode::kSingle, kb);
        const int f = idx(other(stance_));
        start_swing(f, kb, planted_[f], Vec3::Zero());
        break;
      }
      case Mode::kSingle: {
        const int f = idx(other(stance_));
        const Vec2 xy = swing_[f].target;
        planted_[f] = Vec3(xy.x(), xy.y(), params_.z_floor_m + params_.foot_height_m);
        swinging_[f] = false;
        fpos_[f] = planted_[f];
        fvel_[f].setZero();
        facc_[f].setZero();
        ++step_count_;
        enter(swing_final_ ? Mode::kFinal : Mode::kDouble, kb);
        break;
      }
      case Mode::kDouble: {
        const Foot trailing = stance_;
        stance_ = other(stance_);
        enter(Mode::kSingle, kb);
        start_swing(idx(trailing), kb, planted_[idx(trailing)], Vec3::Zero());
        break;
      }
      case Mode::kFinal: {
        centre_ = 0.5 * (planted_[0].head<2>() + planted_[1].head<2>());
        stance_ = other(stance_);
        enter(Mode::kStanding, kb);
        stopping_ = false;
        standing_ = false;
        swing_final_ = false;
        break;
      }
      case Mode::kStanding: break;
    }
  }
  if (mode_ == Mode::kStanding && target_.squaredNorm() > 0.0 && !stopping_) {
    // begin stepping: weight shift to the left foot, the right foot swings first
    stance_ = Foot::kLeft;
    v0_.setZero();
    t_cmd_ = static_cast<double>(k) * params_.dt_s;
    enter(Mode::kStart, k);
    start_seg_ = WalkSegment{};
    start_seg_.t0 = static_cast<double>(k) * params_.dt_s;
    start_seg_.T = T_start_;
    start_seg_.c0 = centre_;
    solve_start_ = true;
    standing_ = false;
  }
}

void WalkingPlanner::phase_after(std::int64_t k1, Mode& m, std::int64_t& start, Foot& stance,
                                 int& steps) const {
  m = mode_;
  start = phase_start_;
  stance = stance_;
  steps = step_count_;
  if (m == Mode::kStanding || k1 - start < duration_ticks(m)) return;
  start += duration_ticks(m);
  switch (m) {
    case Mode::kStart: m = Mode::kSingle; break;
    case Mode::kSingle: m = swing_final_ ? Mode::kFinal : Mode::kDouble; ++steps; break;
    case Mode::kDouble: m = Mode::kSingle; stance = other(stance); break;
    case Mode::kFinal: m = Mode::kStanding; stance = other(stance); break;
    case Mode::kStanding: break;
  }
}

// ---------------------------------------------------------------- plan

void WalkingPlanner::eval_segment(const WalkSegment& s, double tau, Vec2& xi, Vec2& r) const {
  const double w = omega_;
  r = s.c0 + tau * (s.c1 + tau * s.c2);
  const Vec2 rd = s.c1 + 2.0 * tau * s.c2;
  const Vec2 k2 = 2.0 * s.c2 / (w * w);
  const Vec2 xp = r + rd / w + k2;
  const Vec2 rT = s.c0 + s.T * (s.c1 + s.T * s.c2);
  const Vec2 xpT = rT + (s.c1 + 2.0 * s.T * s.c2) / w + k2;
  xi = xp + std::exp(w * (tau - s.T)) * (s.xi_end - xpT);
}

void WalkingPlanner::build_plan(std::int64_t k) {
  const double dt = params_.dt_s;
  const double halfW = 0.5 * params_.step_width_m;
  n_seg_ = 0;
  plan_final_ = false;
  if (mode_ == Mode::kStanding) {
    n_fs_ = 0;
    return;
  }
  (void)k;
  const double s0 = side(stance_);
  auto side_of = [&](int j) { return (j % 2 == 0) ? s0 : -s0; };
  auto lateral = [&](double s) { return Vec2(0.0, s * halfW); };

  fs_[0] = planted_[idx(stance_)].head<2>();
  int placed = 1;
  if (mode_ == Mode::kDouble || mode_ == Mode::kFinal) {
    fs_[1] = planted_[idx(other(stance_))].head<2>();
    placed = 2;
  }
  double t_ss0 = 0.0;  // start of single support on F_0
  switch (mode_) {
    case Mode::kStart: t_ss0 = static_cast<double>(phase_start_ + n_start_) * dt; break;
    case Mode::kSingle: t_ss0 = static_cast<double>(phase_start_) * dt; break;
    default: t_ss0 = static_cast<double>(phase_start_ - n_ss_) * dt; break;
  }
  // interval of step j's path displacement: centred on the middle of DS_{j-1}
  auto interval_start = [&](int j) { return t_ss0 + (j - 1) * T_step_ + T_ss_ + 0.5 * T_ds_ - 0.5 * T_step_; };
  Vec2 dummy;
  const double t_end = path_integral(0.0, 0.0, dummy);  // end of the command ramp

  int N = params_.n_preview_steps;
  int jf = -1;  // index of the last footstep of a stop
  if (mode_ == Mode::kFinal) {
    jf = 1;
    N = 1;
  }
  Vec2 path = fs_[placed - 1] - lateral(side_of(placed - 1));
  for (int j = placed; j <= N && jf < 0; ++j) {
    const double a = interval_start(j);
    if (stopping_ && a >= t_end) {  // zero step: the last foot lands beside the previous one
      fs_[j] = path + lateral(side_of(j));
      jf = j;
      N = j;
      break;
    }
    path += step_length(a);
    fs_[j] = path + lateral(side_of(j));
  }
  plan_final_ = jf > 0;
  n_fs_ = N + 1;
  if (mode_ == Mode::kSingle) fs_[1] += adjust_;  // step adjustment of the swing target

  // terminal condition: DCM offset at the start of single support on F_N
  if (!plan_final_) {
    std::array<Vec2, kMaxWalkTailSteps> D;
    int m = 0;
    Vec2 o = Vec2::Zero();
    const double a_geo = beta_ * gamma_;
    for (;;) {
      const int j = N + 1 + m;  // footstep index of the tail step
      const double a = interval_start(j);
      const Vec2 w = lateral(side_of(j)) - lateral(side_of(j - 1));
      if (stopping_ && a >= t_end) {  // the tail ends in a stop: DS to the centre, then stand
        o = beta_ * kappa_final_ * 0.5 * w;
        break;
      }
      if (a >= t_end || m == kMaxWalkTailSteps) {  // constant steps from here: geometric sums
        const Vec2 L = step_length(a);
        o = beta_ * kappa_ * (L / (1.0 - a_geo) + w / (1.0 + a_geo));
        break;
      }
      D[m++] = step_length(a) + w;
    }
    for (int i = m - 1; i >= 0; --i) o = beta_ * kappa_ * D[i] + a_geo * o;
    o_terminal_ = o;
  }

  // segments from the current phase on
  if (mode_ == Mode::kStart) seg_[n_seg_++] = start_seg_;
  for (int j = 0; j < N; ++j) {
    const double tj = t_ss0 + j * T_step_;
    if (!(j == 0 && placed == 2)) {
      WalkSegment& s = seg_[n_seg_++];
      s = WalkSegment{};
      s.t0 = tj;
      s.T = T_ss_;
      s.c0 = fs_[j];
      s.single_support = true;
    }
    WalkSegment& d = seg_[n_seg_++];
    d = WalkSegment{};
    d.t0 = tj + T_ss_;
    d.c0 = fs_[j];
    if (j + 1 == jf) {
      final_centre_ = 0.5 * (fs_[j] + fs_[j + 1]);
      d.T = T_final_;
      d.c1 = (final_centre_ - fs_[j]) / T_final_;
    } else {
      d.T = T_ds_;
      d.c1 = (fs_[j + 1] - fs_[j]) / T_ds_;
    }
  }
  // backward recursion
  const double w = omega_;
  Vec2 xi_e = plan_final_ ? final_centre_ : Vec2(fs_[N] + o_terminal_);
  for (int i = n_seg_ - 1; i >= 0; --i) {
    WalkSegment& s = seg_[i];
    s.xi_end = xi_e;
    const double E = std::exp(-w * s.T);
    if (i == 0 && mode_ == Mode::kStart && solve_start_) {
      // r(0) = centre, r(T) = F_0, and the bulge c2 (s^2 - s T) makes xi(0) = the standing DCM ref
      const double T = s.T;
      const Vec2 Dl = (fs_[0] - s.c0) / T;
      const Vec2 base = s.c0 + Dl / w + E * (xi_e - fs_[0] - Dl / w);
      const double coef = -T / w + 2.0 / (w * w) - E * (T / w + 2.0 / (w * w));
      s.c2 = (centre_ - base) / coef;
      s.c1 = Dl - s.c2 * T;
      start_seg_.c1 = s.c1;
      start_seg_.c2 = s.c2;
      solve_start_ = false;
    }
    const Vec2 k2 = 2.0 * s.c2 / (w * w);
    const Vec2 xp0 = s.c0 + s.c1 / w + k2;
    const Vec2 rT = s.c0 + s.T * (s.c1 + s.T * s.c2);
    const Vec2 xpT = rT + (s.c1 + 2.0 * s.T * s.c2) / w + k2;
    xi_e = xp0 + E * (xi_e - xpT);
  }
}

bool WalkingPlanner::sample_plan(double tau, Vec2& xi, Vec2& xi_dot, Vec2& cmp) const {
  if (!started_) return false;
  const double t = t_last_ + tau;
  if (n_seg_ == 0) {
    xi = centre_;
    cmp = centre_;
  } else {
    int i = 0;
    while (i < n_seg_ && t >= seg_[i].t0 + seg_[i].T) ++i;
    if (i < n_seg_) {
      eval_segment(seg_[i], t - seg_[i].t0, xi, cmp);
    } else if (plan_final_) {
      xi = final_centre_;
      cmp = final_centre_;
    } else {
      const WalkSegment& last = seg_[n_seg_ - 1];
      const Vec2 F = fs_[n_fs_ - 1];
      cmp = F;
      xi = F + o_terminal_ * std::exp(omega_ * (t - last.t0 - last.T));
    }
  }
  xi_dot = omega_ * (xi - cmp);
  return true;
}

// ---------------------------------------------------------------- CMP clamp

Vec2 WalkingPlanner::clamp_cmp(const Vec2& r, bool left, bool right, bool& clamped) const {
  const double hl = 0.5 * params_.foot_length_m, hw = 0.5 * params_.foot_width_m;
  clamped = false;
  if (left != right) {
    const Vec2 c = planted_[left ? 0 : 1].head<2>();
    const Vec2 q(std::clamp(r.x(), c.x() - hl, c.x() + hl), std::clamp(r.y(), c.y() - hw, c.y() + hw));
    clamped = q != r;
    return q;
  }
  if (!left) return r;
  // convex hull of the two foot rectangles (Andrew's monotone chain on 8 corners)
  std::array<Vec2, 8> p;
  for (int f = 0; f < 2; ++f) {
    const Vec2 c = planted_[f].head<2>();
    p[4 * f + 0] = c + Vec2(-hl, -hw);
    p[4 * f + 1] = c + Vec2(hl, -hw);
    p[4 * f + 2] = c + Vec2(hl, hw);
    p[4 * f + 3] = c + Vec2(-hl, hw);
  }
  for (int i = 1; i < 8; ++i) {  // insertion sort by (x, y)
    const Vec2 v = p[i];
    int j = i - 1;
    while (j >= 0 && (p[j].x() > v.x() || (p[j].x() == v.x() && p[j].y() > v.y()))) {
      p[j + 1] = p[j];
      --j;
    }
    p[j + 1] = v;
  }
  std::array<Vec2, 17> h;
  int n = 0;
  for (int i = 0; i < 8; ++i) {
    while (n >= 2 && cross(h[n - 2], h[n - 1], p[i]) <= 0.0) --n;
    h[n++] = p[i];
  }
  for (int i = 6, lo = n + 1; i >= 0; --i) {
    while (n >= lo && cross(h[n - 2], h[n - 1], p[i]) <= 0.0) --n;
    h[n++] = p[i];
  }
  --n;  // the last point repeats the first
  bool inside = true;
  for (int i = 0; i < n && inside; ++i) inside = cross(h[i], h[i + 1], r) >= 0.0;
  if (inside) return r;
  Vec2 best = r;
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const Vec2 a = h[i], e = h[i + 1] - h[i];
    const double l2 = e.squaredNorm();
    const double s = l2 > 0.0 ? std::clamp((r - a).dot(e) / l2, 0.0, 1.0) : 0.0;
    const Vec2 q = a + s * e;
    const double d = (q - r).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  clamped = true;
  return best;
}

// ---------------------------------------------------------------- feet

void WalkingPlanner::eval_swing(int f, std::int64_t k) {
  const SwingFoot& s = swing_[f];
  const double dt = params_.dt_s;
  const std::int64_t rem = s.land_tick - k;
  Vec3 p, v, a;
  if (rem <= 1) {
    p.head<2>() = s.target;
    v.head<2>().setZero();
    a.head<2>().setZero();
  } else {
    const double T = static_cast<double>(rem) * dt;
    for (int i = 0; i < 2; ++i) {
      const Quintic q = Quintic::through(fpos_[f](i), fvel_[f](i), facc_[f](i), s.target(i), 0.0, 0.0, T);
      q.eval(dt, p(i), v(i), a(i));
    }
  }
  const std::int64_t sk = k + 1 - s.lo_tick;
  if (sk >= n_ss_) {
    p.z() = params_.z_floor_m + params_.foot_height_m;
    v.z() = 0.0;
    a.z() = 0.0;
  } else if (sk < s.up_ticks) {
    s.z_up.eval(static_cast<double>(sk) * dt, p.z(), v.z(), a.z());
  } else {
    s.z_down.eval(static_cast<double>(sk - s.up_ticks) * dt, p.z(), v.z(), a.z());
  }
  fpos_[f] = p;
  fvel_[f] = v;
  facc_[f] = a;
}

// ---------------------------------------------------------------- resets and update

PlannerStatus WalkingPlanner::reset(double t0, const PlannerInput& state) {
  const double k0d = t0 / params_.dt_s;
  if (!std::isfinite(k0d) || std::abs(k0d) > 1e15 || !input_finite(state)) {
    out_.status = PlannerStatus::kInvalidInput;
    return out_.status;
  }
  const std::int64_t k0 = std::llround(k0d);
  const double tk = static_cast<double>(k0) * params_.dt_s;
  started_ = true;
  last_tick_ = k0 - 1;
  planted_ = state.foot_pos;
  swinging_ = {false, false};
  for (int f = 0; f < 2; ++f) {
    fpos_[f] = planted_[f];
    fvel_[f].setZero();
    facc_[f].setZero();
  }
  centre_ = 0.5 * (planted_[0].head<2>() + planted_[1].head<2>());
  stance_ = Foot::kLeft;
  adjust_.setZero();
  enter(Mode::kStanding, k0);
  step_count_ = 0;
  standing_ = false;
  swing_final_ = false;
  stopping_ = false;
  solve_start_ = false;
  v0_.setZero();
  t_cmd_ = tk;
  z_goal_ = params_.z_floor_m + params_.com_height_m;
  zq_ = Quintic::through(state.com_pos.z(), state.com_vel.z(), 0.0, z_goal_, 0.0, 0.0, params_.height_settle_s);
  t_z0_ = tk;
  return update(t0, state);
}

PlannerStatus WalkingPlanner::reset_single_support(double t0, const PlannerInput& state, Foot stance_foot,
                                                   const Vec3& swing_foot_vel) {
  const double k0d = t0 / params_.dt_s;
  if (!std::isfinite(k0d) || std::abs(k0d) > 1e15 || !input_finite(state) || !swing_foot_vel.allFinite()) {
    out_.status = PlannerStatus::kInvalidInput;
    return out_.status;
  }
  const std::int64_t k0 = std::llround(k0d);
  const double tk = static_cast<double>(k0) * params_.dt_s;
  started_ = true;
  last_tick_ = k0 - 1;
  const int s = idx(stance_foot), o = 1 - s;
  planted_ = state.foot_pos;
  swinging_ = {false, false};
  fpos_[s] = planted_[s];
  fvel_[s].setZero();
  facc_[s].setZero();
  stance_ = stance_foot;
  enter(Mode::kSingle, k0);
  start_swing(o, k0, state.foot_pos[o], swing_foot_vel);
  centre_ = 0.5 * (planted_[0].head<2>() + planted_[1].head<2>());
  step_count_ = 0;
  standing_ = false;
  swing_final_ = false;
  stopping_ = false;
  solve_start_ = false;
  // the command ramp starts at the measured speed (at most what the step length allows)
  v0_ = state.com_vel.head<2>();
  const double vmax = params_.step_length_max_m / T_step_;
  if (v0_.norm() > vmax) v0_ *= vmax / v0_.norm();
  t_cmd_ = tk;
  z_goal_ = params_.z_floor_m + params_.com_height_m;
  zq_ = Quintic::through(state.com_pos.z(), state.com_vel.z(), 0.0, z_goal_, 0.0, 0.0, params_.height_settle_s);
  t_z0_ = tk;
  return update(t0, state);
}

PlannerStatus WalkingPlanner::update(double t, const PlannerInput& state) {
  const double dt = params_.dt_s;
  const double kd = t / dt;
  if (!started_ || !std::isfinite(kd) || std::abs(kd) > 1e15 || !input_finite(state)) {
    out_.status = PlannerStatus::kInvalidInput;
    return out_.status;
  }
  const std::int64_t k = std::llround(kd);
  if (k < last_tick_ || k - last_tick_ > static_cast<std::int64_t>(kMaxTransitionsPerUpdate) * n_ss_) {
    out_.status = PlannerStatus::kInvalidInput;
    return out_.status;
  }
  if (k == last_tick_) {  // the same tick again: evaluate from the foot references of that tick
    fpos_ = fprev_pos_;
    fvel_ = fprev_vel_;
    facc_ = fprev_acc_;
  } else {
    fprev_pos_ = fpos_;
    fprev_vel_ = fvel_;
    fprev_acc_ = facc_;
  }
  last_tick_ = k;
  const double tk = static_cast<double>(k) * dt;
  t_last_ = tk;

  apply_pending(tk);
  advance_to(k);
  build_plan(k);

  // references at t
  Vec2 xi_ref, r_ref;
  if (n_seg_ == 0) {
    xi_ref = centre_;
    r_ref = centre_;
  } else {
    eval_segment(seg_[0], tk - seg_[0].t0, xi_ref, r_ref);
  }
  const double w = omega_;
  const Vec2 x = state.com_pos.head<2>(), xd = state.com_vel.head<2>();
  const Vec2 xi = x + xd / w;

  // contacts at t (tick k) and at t + dt (tick k + 1)
  Mode m1;
  std::int64_t start1;
  Foot stance1;
  int steps1;
  phase_after(k + 1, m1, start1, stance1, steps1);
  auto contact = [](Mode m, Foot st, int f) { return m != Mode::kSingle || idx(st) == f; };
  const bool cl = contact(mode_, stance_, 0) && contact(m1, stance1, 0);
  const bool cr = contact(mode_, stance_, 1) && contact(m1, stance1, 1);

  // DCM feedback, CMP clamp
  const Vec2 r_fb = r_ref + params_.k_dcm * (xi - xi_ref);
  bool clamped = false;
  const Vec2 r = clamp_cmp(r_fb, cl, cr, clamped);
  const Vec2 acc_xy = w * w * (x - r);

  // step adjustment: move the swing target so that the reference absorbs the residual error
  // e_res = (r_fb - r) / k_dcm; d xi_ref(t) / d F_1 = e^{omega (tau - T_ss)} k (1 - b g) (a step),
  // e^{omega (tau - T_ss)} k_f / 2 (the last step of a stop: the DS ends at the centre)
  if (mode_ == Mode::kSingle && clamped && params_.step_adjust_max_m > 0.0 &&
      k - phase_start_ < static_cast<std::int64_t>(params_.step_adjust_window * n_ss_)) {
    const double tau = static_cast<double>(k - phase_start_) * dt;
    const double S = std::exp(w * (tau - T_ss_)) *
                     ((plan_final_ && n_fs_ == 2) ? 0.5 * kappa_final_ : kappa_ * (1.0 - beta_ * gamma_));
    const Vec2 nominal = fs_[1] - adjust_;
    Vec2 adj = adjust_ + (r_fb - r) / (params_.k_dcm * S);
    const double n = adj.norm();
    if (n > params_.step_adjust_max_m) adj *= params_.step_adjust_max_m / n;
    // keep the swing foot lateral of the stance foot
    const double sw = side(other(stance_));
    const double dy = (nominal.y() + adj.y() - fs_[0].y()) * sw;
    if (dy < params_.step_width_min_m) adj.y() += (params_.step_width_min_m - dy) * sw;
    adjust_ = adj;
  }

  // vertical
  double zr = z_goal_, zdr = 0.0, zddr = 0.0;
  const double tz = tk - t_z0_;
  if (tz < params_.height_settle_s) zq_.eval(std::max(0.0, tz), zr, zdr, zddr);
  const double acc_z = zddr + params_.kp_z * (zr - state.com_pos.z()) + params_.kd_z * (zdr - state.com_vel.z());

  WalkingOutput& o = out_;
  o.com_acc = Vec3(acc_xy.x(), acc_xy.y(), acc_z);
  o.com_pos = state.com_pos + state.com_vel * dt + 0.5 * o.com_acc * dt * dt;
  o.com_vel = state.com_vel + o.com_acc * dt;
  o.leg_force = params_.mass_kg * (o.com_acc + Vec3(0.0, 0.0, params_.gravity));
  o.dcm = Vec3(xi.x(), xi.y(), state.com_pos.z());
  o.dcm_ref = Vec3(xi_ref.x(), xi_ref.y(), zr);
  o.dcm_dot_ref = w * (xi_ref - r_ref);
  o.cmp = r;
  o.cmp_ref = r_ref;
  o.cmp_clamped = clamped;
  o.step_adjust = mode_ == Mode::kSingle ? adjust_ : Vec2::Zero();

  // feet: the swing target is footstep F_1 of this plan
  if (mode_ == Mode::kSingle) {
    const int f = idx(other(stance_));
    swing_[f].target = fs_[1];
    swing_final_ = plan_final_ && n_fs_ == 2;
  }
  for (int f = 0; f < 2; ++f) {
    if (swinging_[f]) {
      eval_swing(f, k);
    } else {
      fpos_[f] = planted_[f];
      fvel_[f].setZero();
      facc_[f].setZero();
    }
    o.foot_pos[f] = fpos_[f];
    o.foot_vel[f] = fvel_[f];
    o.foot_acc[f] = facc_[f];
  }

  // phase at t + dt (swing_final_ may have changed: evaluate again)
  phase_after(k + 1, m1, start1, stance1, steps1);
  o.phase = m1 == Mode::kSingle ? WalkPhase::kSingleSupport
            : m1 == Mode::kStanding ? WalkPhase::kStanding
                                    : WalkPhase::kDoubleSupport;
  o.stance_foot = (m1 == Mode::kDouble || m1 == Mode::kFinal) ? other(stance1) : stance1;
  o.foot_contact = {contact(m1, stance1, 0), contact(m1, stance1, 1)};
  o.step_count = step_count_;
  o.phase_time_s = static_cast<double>(k - phase_start_) * dt;
  o.tick = k;
  o.v_cmd = command_at(tk);
  o.omega = w;
  o.n_steps = std::min(n_fs_, kMaxWalkSteps);
  for (int j = 0; j < o.n_steps; ++j) o.footsteps.col(j) = fs_[j];
  for (int j = o.n_steps; j < kMaxWalkSteps; ++j) o.footsteps.col(j).setZero();
  o.stopping = stopping_;

  if (mode_ == Mode::kStanding && !standing_) {
    standing_ = (xi - xi_ref).norm() < params_.stand_dcm_tol_m && xd.norm() < params_.stand_vel_tol_mps;
  }
  o.standing = mode_ == Mode::kStanding && standing_;
  o.status = (xi - xi_ref).norm() > params_.dcm_error_max_m ? PlannerStatus::kDiverged : PlannerStatus::kOk;
  return o.status;
}

}  // namespace runsim::planner
