/// \file walking_planner_test.cpp
/// DCM walking planner: parameters, the footstep plan, the DCM reference (ODE, end-of-step
/// recursion, continuity), swing feet, and closed loops on the ideal linear inverted pendulum
/// (walk from standing, stop, push, hand-over from running).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "runsim/planner/walking_planner.hpp"

using namespace runsim;
using namespace runsim::planner;

namespace {

PlannerInput standing_state(double z = 0.72) {
  PlannerInput in;
  in.com_pos = Vec3(0.0, 0.0, z);
  in.foot_pos[0] = Vec3(0.0, 0.125, 0.0);
  in.foot_pos[1] = Vec3(0.0, -0.125, 0.0);
  return in;
}

/// Ideal LIPM point mass: the CMP of the output acts over the tick (exact hyperbolic solution),
/// z follows the commanded vertical acceleration; the feet follow their references.
struct Lipm {
  Vec3 x = Vec3(0.0, 0.0, 0.72), v = Vec3::Zero();
  void step(const WalkingOutput& o, double dt) {
    const double w = o.omega;
    const Vec2 cmp = x.head<2>() - o.com_acc.head<2>() / (w * w);
    const Vec2 e = x.head<2>() - cmp;
    const double c = std::cosh(w * dt), s = std::sinh(w * dt);
    const Vec2 xn = cmp + e * c + v.head<2>() / w * s;
    const Vec2 vn = e * w * s + v.head<2>() * c;
    x.head<2>() = xn;
    v.head<2>() = vn;
    x.z() += v.z() * dt + 0.5 * o.com_acc.z() * dt * dt;
    v.z() += o.com_acc.z() * dt;
  }
  PlannerInput input(const WalkingOutput& o) const {
    PlannerInput in;
    in.com_pos = x;
    in.com_vel = v;
    in.foot_pos = o.foot_pos;
    return in;
  }
};

/// p inside the convex hull of two axis-aligned rectangles (half sizes hl, hw) centred at a, b:
/// p = a + s (b - a) + u with s in [0, 1] and |u| inside the rectangle (interval intersection).
bool in_hull(const Vec2& p, const Vec2& a, const Vec2& b, double hl, double hw, double tol = 1e-9) {
  double lo = 0.0, hi = 1.0;
  const Vec2 d = b - a;
  const double h[2] = {hl + tol, hw + tol};
  for (int i = 0; i < 2; ++i) {
    const double q = p(i) - a(i);
    if (std::abs(d(i)) < 1e-15) {
      if (std::abs(q) > h[i]) return false;
    } else {
      double s0 = (q - h[i]) / d(i), s1 = (q + h[i]) / d(i);
      if (s0 > s1) std::swap(s0, s1);
      lo = std::max(lo, s0);
      hi = std::min(hi, s1);
    }
  }
  return lo <= hi;
}

bool in_rect(const Vec2& p, const Vec2& c, double hl, double hw, double tol = 1e-9) {
  return std::abs(p.x() - c.x()) <= hl + tol && std::abs(p.y() - c.y()) <= hw + tol;
}

/// Support polygon of the contacts in force both at t (prev output) and at t + dt (this output).
bool cmp_in_support(const WalkingOutput& prev, const WalkingOutput& o, const WalkingParams& p) {
  const bool l = prev.foot_contact[0] && o.foot_contact[0];
  const bool r = prev.foot_contact[1] && o.foot_contact[1];
  const double hl = 0.5 * p.foot_length_m, hw = 0.5 * p.foot_width_m;
  const Vec2 a = prev.foot_pos[0].head<2>(), b = prev.foot_pos[1].head<2>();
  if (l && r) return in_hull(o.cmp, a, b, hl, hw);
  if (l) return in_rect(o.cmp, a, hl, hw);
  if (r) return in_rect(o.cmp, b, hl, hw);
  return false;
}

/// DCM offset at the start of single support on a footstep of a periodic pattern (step L along x,
/// lateral W alternating; `next_dy` = lateral step to the next footstep), by an explicit long sum
/// of the per-step recursion o_j = b k D_j + b g o_{j+1}, computed from the DCM ODE's
/// constant/linear CMP solutions.
Vec2 periodic_offset(const WalkingParams& p, double L, double next_dy) {
  const double w = p.omega();
  const double b = std::exp(-w * p.single_support_s), g = std::exp(-w * p.double_support_s);
  const double k = (1.0 - g) / (w * p.double_support_s);
  Vec2 o = Vec2::Zero();
  const int M = 400;
  for (int m = M - 1; m >= 0; --m) {
    const Vec2 D(L, (m % 2 == 0) ? next_dy : -next_dy);
    o = b * k * D + b * g * o;
  }
  return o;
}

}  // namespace

TEST(WalkingParams, ValidatesFieldsAndTicks) {
  WalkingParams p;
  EXPECT_NO_THROW(p.validate());
  p.k_dcm = 1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = WalkingParams{};
  p.double_support_s = 0.1005;  // not whole ticks
  try {
    p.validate();
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("WalkingParams.double_support_s"), std::string::npos);
  }
  p = WalkingParams{};
  p.n_preview_steps = kMaxWalkSteps;
  EXPECT_THROW(WalkingPlanner{p}, std::invalid_argument);
  // every field has a unit-bearing entry in the table, defaults admissible
  EXPECT_GE(WalkingParams::fields().size(), 20u);
}

TEST(WalkingPlanner, FootstepPlanLengthWidthAndClamp) {
  for (double v : {0.4, 0.2, 1.0, -0.3}) {
    WalkingParams p;
    p.v_ref = Vec3(v, 0.0, 0.0);
    WalkingPlanner wp(p);
    PlannerInput in = standing_state();
    in.com_vel = Vec3(v, 0.0, 0.0);  // the ramp starts at the measured speed = target: constant steps
    in.foot_pos[1] = Vec3(0.1, -0.125, 0.05);
    ASSERT_EQ(wp.reset_single_support(0.0, in, Foot::kLeft, Vec3::Zero()), PlannerStatus::kOk);
    const WalkingOutput& o = wp.output();
    ASSERT_EQ(o.n_steps, p.n_preview_steps + 1);
    const double T = p.single_support_s + p.double_support_s;
    const double vmax_ramp = std::min(std::abs(v), p.step_length_max_m / T);  // start speed is clamped
    const double L = std::copysign(std::min(vmax_ramp * T, p.step_length_max_m), v);
    EXPECT_NEAR(o.footsteps(0, 0), 0.0, 1e-15);
    EXPECT_NEAR(o.footsteps(1, 0), 0.125, 1e-15);
    for (int j = 1; j < o.n_steps; ++j) {
      EXPECT_NEAR(o.footsteps(0, j) - o.footsteps(0, j - 1), L, 1e-12) << "v " << v << " step " << j;
      EXPECT_NEAR(std::abs(o.footsteps(1, j) - o.footsteps(1, j - 1)), p.step_width_m, 1e-12);
      // alternating +-W/2 about the CoM path (y = 0)
      EXPECT_NEAR(o.footsteps(1, j), (j % 2 == 0 ? 0.125 : -0.125), 1e-12);
    }
    EXPECT_LE(std::abs(L), p.step_length_max_m + 1e-12);
  }
}

TEST(WalkingPlanner, RampedStepLengthsFollowTheCommandIntegral) {
  // from standing, step j's length is the integral of the ramp v(t) = min(a t, v) over one step
  WalkingParams p;
  WalkingPlanner wp(p);
  ASSERT_EQ(wp.reset(0.0, standing_state()), PlannerStatus::kOk);
  const WalkingOutput& o = wp.output();
  ASSERT_EQ(o.phase, WalkPhase::kDoubleSupport);
  const double T = p.single_support_s + p.double_support_s;
  auto P = [&](double t) {  // integral of the ramp from 0
    const double ts = p.v_ref.x() / p.acc_max_mps2;
    if (t <= 0) return 0.0;
    if (t < ts) return 0.5 * p.acc_max_mps2 * t * t;
    return 0.5 * p.acc_max_mps2 * ts * ts + p.v_ref.x() * (t - ts);
  };
  for (int j = 1; j < o.n_steps; ++j) {
    const double a = p.start_double_support_s + (j - 1) * T + p.single_support_s + 0.5 * p.double_support_s - 0.5 * T;
    EXPECT_NEAR(o.footsteps(0, j) - o.footsteps(0, j - 1), P(a + T) - P(a), 1e-12) << j;
  }
}

TEST(WalkingPlanner, DcmReferenceSolvesTheDcmOdeAndMeetsTheEndOfStepCondition) {
  WalkingParams p;
  WalkingPlanner wp(p);
  PlannerInput in = standing_state();
  in.com_vel = Vec3(0.4, 0.0, 0.0);
  in.foot_pos[1] = Vec3(-0.1, -0.125, 0.05);
  ASSERT_EQ(wp.reset_single_support(0.0, in, Foot::kLeft, Vec3::Zero()), PlannerStatus::kOk);
  // advance into the single support of a later step
  Lipm lipm;
  lipm.x = in.com_pos;
  lipm.v = in.com_vel;
  const double dt = p.dt_s;
  int k = 0;
  for (; k < 1234; ++k) {
    lipm.step(wp.output(), dt);
    ASSERT_EQ(wp.update((k + 1) * dt, lipm.input(wp.output())), PlannerStatus::kOk);
  }
  const WalkingOutput& o = wp.output();
  ASSERT_EQ(o.phase, WalkPhase::kSingleSupport);
  const double w = p.omega();
  const double T = p.single_support_s + p.double_support_s;
  // 1) the reference obeys xi' = omega (xi - r_ref): RK4 from the plan's xi at t across 4 steps
  {
    Vec2 xi, xid, r;
    ASSERT_TRUE(wp.sample_plan(0.0, xi, xid, r));
    const double h = 1e-4;
    Vec2 y = xi;
    for (int i = 0; i < static_cast<int>(std::lround(1.6 / h)); ++i) {
      const double t0 = i * h;
      auto f = [&](double t, const Vec2& z) {
        Vec2 a, b, c;
        wp.sample_plan(t, a, b, c);
        return Vec2(w * (z - c));
      };
      const Vec2 k1 = f(t0, y), k2 = f(t0 + 0.5 * h, y + 0.5 * h * k1), k3 = f(t0 + 0.5 * h, y + 0.5 * h * k2),
                 k4 = f(t0 + h, y + h * k3);
      y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    Vec2 xe, xde, re;
    wp.sample_plan(1.6, xe, xde, re);
    EXPECT_LT((y - xe).norm(), 1e-7) << "forward DCM dynamics vs the plan";
  }
  // 2) end-of-step condition: at the start of each later single support the reference DCM equals
  //    F_j + o_j from the recursion o_j = b k (F_{j+1} - F_j) + b g o_{j+1} over the plan's own
  //    footsteps, ended at F_N by the offset of the periodic pattern (steps of 0.4 m/s x T) beyond
  const double tp = o.phase_time_s;  // phase time at t
  const double bb = std::exp(-w * p.single_support_s), gg = std::exp(-w * p.double_support_s);
  const double kk = (1.0 - gg) / (w * p.double_support_s);
  const int N = o.n_steps - 1;
  std::vector<Vec2> off(o.n_steps);
  {
    const double side0 = o.stance_foot == Foot::kLeft ? 1.0 : -1.0;  // F_0 is the stance foot
    const double sideN = (N % 2 == 0) ? side0 : -side0;
    off[N] = periodic_offset(p, 0.4 * T, -sideN * p.step_width_m);
    for (int j = N - 1; j >= 0; --j)
      off[j] = bb * kk * (o.footsteps.col(j + 1) - o.footsteps.col(j)) + bb * gg * off[j + 1];
  }
  for (int j = 1; j < o.n_steps; ++j) {
    const double tau = j * T - tp;  // start of SS on F_j
    Vec2 xi, xid, r;
    wp.sample_plan(tau, xi, xid, r);
    const Vec2 F = o.footsteps.col(j);
    const Vec2 expect = F + off[j];
    EXPECT_LT((xi - expect).norm(), 1e-12) << "step " << j;
    EXPECT_LT((r - F).norm(), 1e-12) << "CMP at the foot in single support " << j;
    // the end of the DS before it, evaluated from the left, is the same value (continuity)
    Vec2 xl, xdl, rl;
    wp.sample_plan(tau - 1e-10, xl, xdl, rl);
    EXPECT_LT((xl - xi).norm(), 1e-9);
    EXPECT_LT((rl - r).norm(), 1e-8);
  }
  // and the current single support: xi_ref(t) = F_0 + e^{omega (tp - T_ss)} (xi(end of SS_0) - F_0)
  {
    Vec2 xe, xde, re;
    wp.sample_plan(p.single_support_s - tp, xe, xde, re);
    const Vec2 F0 = o.footsteps.col(0);
    EXPECT_LT((o.dcm_ref.head<2>() - (F0 + std::exp(w * (tp - p.single_support_s)) * (xe - F0))).norm(), 1e-12);
  }
}

TEST(WalkingPlanner, ReferencesContinuousAcrossTicksAndPhaseBoundaries) {
  // the plan of tick k - 1 evaluated at t_k equals the plan of tick k (to round-off) at every
  // tick: standing -> start, ramps, SS/DS boundaries; also after a stop request, to standing
  WalkingParams p;
  WalkingPlanner wp(p);
  ASSERT_EQ(wp.reset(0.0, standing_state()), PlannerStatus::kOk);
  Lipm lipm;
  const double dt = p.dt_s;
  double max_xi = 0.0, max_r = 0.0;
  int boundaries = 0;
  WalkPhase last = wp.output().phase;
  const int stop_tick = 5000;
  for (int k = 1; k <= 9000; ++k) {
    Vec2 xi_p, xid_p, r_p;
    wp.sample_plan(dt, xi_p, xid_p, r_p);
    if (k == stop_tick) wp.request_stop();
    lipm.step(wp.output(), dt);
    ASSERT_EQ(wp.update(k * dt, lipm.input(wp.output())), PlannerStatus::kOk);
    const WalkingOutput& o = wp.output();
    if (k != stop_tick) {  // the stop request changes the plan (a new command)
      max_xi = std::max(max_xi, (o.dcm_ref.head<2>() - xi_p).norm());
      max_r = std::max(max_r, (o.cmp_ref - r_p).norm());
    }
    boundaries += o.phase != last;
    last = o.phase;
  }
  EXPECT_GT(boundaries, 18);
  EXPECT_LT(max_xi, 1e-10);
  EXPECT_LT(max_r, 1e-10);
  EXPECT_TRUE(wp.output().standing);
}

TEST(WalkingPlanner, SwingFootStartsAndLandsAtRest) {
  WalkingParams p;
  WalkingPlanner wp(p);
  ASSERT_EQ(wp.reset(0.0, standing_state()), PlannerStatus::kOk);
  Lipm lipm;
  const double dt = p.dt_s;
  WalkingOutput prev = wp.output();
  int lifts = 0, lands = 0;
  double zmax = 0.0;
  for (int k = 1; k <= 4000; ++k) {
    lipm.step(wp.output(), dt);
    ASSERT_EQ(wp.update(k * dt, lipm.input(wp.output())), PlannerStatus::kOk);
    const WalkingOutput& o = wp.output();
    for (int f = 0; f < 2; ++f) {
      // velocity consistent with position (trapezoid), accelerations finite
      const Vec3 fd = (o.foot_pos[f] - prev.foot_pos[f]) / dt;
      EXPECT_LT((fd - 0.5 * (o.foot_vel[f] + prev.foot_vel[f])).norm(), 2e-3) << k;
      if (prev.foot_contact[f] && !o.foot_contact[f]) {  // lift-off: at rest on the ground
        ++lifts;
        EXPECT_LT(prev.foot_vel[f].norm() + prev.foot_acc[f].norm(), 1e-12);
        EXPECT_NEAR(prev.foot_pos[f].z(), p.z_floor_m + p.foot_height_m, 1e-12);
      }
      if (!prev.foot_contact[f] && o.foot_contact[f]) {  // touch-down at the planned footstep
        ++lands;
        EXPECT_LT(o.foot_vel[f].norm() + o.foot_acc[f].norm(), 1e-12);
        EXPECT_NEAR(o.foot_pos[f].z(), p.z_floor_m + p.foot_height_m, 1e-12);
        // the feet are world aligned and flat: landing xy = footstep F_1 of the plan one tick earlier
        EXPECT_LT((o.foot_pos[f].head<2>() - prev.footsteps.col(1)).norm(), 1e-12);
      }
      if (!o.foot_contact[f]) zmax = std::max(zmax, o.foot_pos[f].z());
      if (o.foot_contact[f] && prev.foot_contact[f]) {
        EXPECT_LT((o.foot_pos[f] - prev.foot_pos[f]).norm(), 1e-15) << "a planted foot is held";
      }
    }
    prev = o;
  }
  EXPECT_GE(lifts, 6);
  EXPECT_GE(lands, 6);
  EXPECT_NEAR(zmax, p.z_floor_m + p.foot_height_m + p.swing_apex_height_m, 1e-6);
}

TEST(WalkingPlanner, ClosedLoopLipmWalksFromStandingAndStops) {
  WalkingParams p;  // v_ref = 0.4 m/s
  WalkingPlanner wp(p);
  ASSERT_EQ(wp.reset(0.0, standing_state()), PlannerStatus::kOk);
  Lipm lipm;
  const double dt = p.dt_s;
  WalkingOutput prev = wp.output();
  double x6 = 0.0;
  int outside = 0, steps_before_stop = 0;
  const int n_walk = 10000;
  for (int k = 1; k <= n_walk + 6000; ++k) {
    if (k == n_walk) {
      steps_before_stop = wp.output().step_count;
      wp.request_stop();
    }
    lipm.step(wp.output(), dt);
    if (k == 6000) x6 = lipm.x.x();
    if (k == n_walk) {
      EXPECT_NEAR((lipm.x.x() - x6) / 4.0, 0.4, 0.02) << "mean speed over 6..10 s";
    }
    ASSERT_EQ(wp.update(k * dt, lipm.input(wp.output())), PlannerStatus::kOk);
    const WalkingOutput& o = wp.output();
    outside += !cmp_in_support(prev, o, p);
    // the commanded acceleration is the LIPM's for the commanded CMP
    ASSERT_LT((o.com_acc.head<2>() - o.omega * o.omega * (lipm.x.head<2>() - o.cmp)).norm(), 1e-9);
    prev = o;
  }
  EXPECT_EQ(outside, 0) << "ticks with the CMP outside the support polygon";
  EXPECT_GT(steps_before_stop, 15);
  const WalkingOutput& o = wp.output();
  EXPECT_TRUE(o.standing);
  EXPECT_EQ(o.phase, WalkPhase::kStanding);
  EXPECT_TRUE(o.foot_contact[0] && o.foot_contact[1]);
  EXPECT_LT(lipm.v.head<2>().norm(), 0.01);
  EXPECT_TRUE(in_hull(o.dcm.head<2>(), o.foot_pos[0].head<2>(), o.foot_pos[1].head<2>(), 0.5 * p.foot_length_m,
                      0.5 * p.foot_width_m));
  // feet side by side at the stop
  EXPECT_NEAR(o.foot_pos[0].x(), o.foot_pos[1].x(), 1e-9);
  EXPECT_NEAR(o.foot_pos[0].y() - o.foot_pos[1].y(), p.step_width_m, 1e-9);
  EXPECT_NEAR(lipm.x.z(), p.com_height_m, 1e-6);
}

namespace {
struct PushResult {
  int outside = 0;       ///< ticks with the CMP outside the support polygon
  double err_end = 0.0;  ///< largest |xi - xi_ref| over the last 2 s (10-12 s after the push)
  double speed = 0.0;    ///< mean forward speed over the 12 s after the push
  bool diverged = false;
  bool status_diverged = false;  ///< update() reported kDiverged
};
PushResult push_run(const WalkingParams& p, const Vec2& kick) {
  WalkingPlanner wp(p);
  PushResult res;
  if (wp.reset(0.0, standing_state()) != PlannerStatus::kOk) return res;
  Lipm lipm;
  const double dt = p.dt_s;
  WalkingOutput prev = wp.output();
  double x_push = 0.0;
  for (int k = 1; k <= 17000; ++k) {
    lipm.step(wp.output(), dt);
    if (k == 5000) {
      lipm.v.head<2>() += kick;
      x_push = lipm.x.x();
    }
    const PlannerStatus st = wp.update(k * dt, lipm.input(wp.output()));
    if (st != PlannerStatus::kOk) res.diverged = true;
    if (st == PlannerStatus::kDiverged) res.status_diverged = true;
    const WalkingOutput& o = wp.output();
    res.outside += !cmp_in_support(prev, o, p);
    const double err = (o.dcm - o.dcm_ref).head<2>().norm();
    if (!(err < 10.0)) {
      res.diverged = true;
      break;
    }
    if (k > 15000) res.err_end = std::max(res.err_end, err);
    prev = o;
  }
  res.speed = (lipm.x.x() - x_push) / 12.0;
  return res;
}
}  // namespace

TEST(WalkingPlanner, PushedLipmRecovers) {
  // velocity kicks at 5 s (mid double support / start of a single support); >= 10 s after: the
  // DCM tracks its reference and the walk goes on at the commanded speed
  const WalkingParams p;
  for (const Vec2& kick : {Vec2(0.25, 0.0), Vec2(-0.2, 0.0), Vec2(0.0, 0.15), Vec2(0.0, -0.15), Vec2(0.6, 0.0),
                           Vec2(-0.5, 0.0), Vec2(0.0, 0.4), Vec2(0.0, -0.3)}) {
    const PushResult r = push_run(p, kick);
    EXPECT_FALSE(r.diverged) << kick.transpose();
    EXPECT_EQ(r.outside, 0) << kick.transpose();
    EXPECT_LT(r.err_end, 1e-3) << kick.transpose();
    EXPECT_NEAR(r.speed, 0.4, 0.03) << kick.transpose();
  }
  // the large ones need the step adjustment: without it the CMP saturates and the DCM runs away
  WalkingParams off = p;
  off.step_adjust_max_m = 0.0;
  for (const Vec2& kick : {Vec2(0.6, 0.0), Vec2(0.0, 0.4)}) {
    const PushResult r = push_run(off, kick);
    EXPECT_TRUE(r.diverged || r.err_end > 1e-3) << kick.transpose();
    EXPECT_TRUE(r.status_diverged) << "a runaway DCM is reported, not silent";
  }
}

TEST(WalkingPlanner, HandOverFromRunningSettlesHeightAndSpeed) {
  WalkingParams p;
  WalkingPlanner wp(p);
  PlannerInput in;
  in.com_pos = Vec3(0.0, 0.0, 0.83);
  in.com_vel = Vec3(0.6, 0.05, -0.3);
  in.foot_pos[0] = Vec3(0.08, 0.12, 0.0);   // left just touched down
  in.foot_pos[1] = Vec3(-0.2, -0.12, 0.06); // right in the air
  ASSERT_EQ(wp.reset_single_support(0.0, in, Foot::kLeft, Vec3(0.8, 0.0, 0.3)), PlannerStatus::kOk);
  const WalkingOutput& o0 = wp.output();
  EXPECT_EQ(o0.phase, WalkPhase::kSingleSupport);
  EXPECT_TRUE(o0.foot_contact[0]);
  EXPECT_FALSE(o0.foot_contact[1]);
  EXPECT_NEAR(o0.dcm_ref.z(), 0.83, 1e-12);
  Lipm lipm;
  lipm.x = in.com_pos;
  lipm.v = in.com_vel;
  const double dt = p.dt_s;
  WalkingOutput prev = o0;
  int outside = 0;
  double x4 = 0.0;
  for (int k = 1; k <= 8000; ++k) {
    lipm.step(wp.output(), dt);
    if (k == 4000) x4 = lipm.x.x();
    ASSERT_EQ(wp.update(k * dt, lipm.input(wp.output())), PlannerStatus::kOk);
    outside += !cmp_in_support(prev, wp.output(), p);
    prev = wp.output();
  }
  EXPECT_EQ(outside, 0);
  EXPECT_NEAR(lipm.x.z(), p.com_height_m, 1e-6);
  EXPECT_NEAR((lipm.x.x() - x4) / 4.0, 0.4, 0.02);
}

TEST(WalkingPlanner, SpeedChangeAndRestartAfterStop) {
  WalkingParams p;
  WalkingPlanner wp(p);
  ASSERT_EQ(wp.reset(0.0, standing_state()), PlannerStatus::kOk);
  Lipm lipm;
  const double dt = p.dt_s;
  double xa = 0.0;
  WalkingOutput prev = wp.output();
  int outside = 0;
  for (int k = 1; k <= 22000; ++k) {
    if (k == 3000) wp.set_velocity(Vec3(0.2, 0.1, 0.0));
    if (k == 9000) wp.request_stop();
    if (k == 15000) {
      EXPECT_TRUE(wp.output().standing);
      wp.set_velocity(Vec3(0.3, 0.0, 0.0));
    }
    lipm.step(wp.output(), dt);
    if (k == 6000) xa = lipm.x.y();
    if (k == 8000) {
      EXPECT_NEAR((lipm.x.y() - xa) / 2.0, 0.1, 0.02) << "lateral command";
    }
    if (k == 18000) xa = lipm.x.x();
    ASSERT_EQ(wp.update(k * dt, lipm.input(wp.output())), PlannerStatus::kOk);
    outside += !cmp_in_support(prev, wp.output(), p);
    prev = wp.output();
  }
  EXPECT_EQ(outside, 0);
  EXPECT_NEAR((lipm.x.x() - xa) / 4.0, 0.3, 0.02);
  EXPECT_FALSE(wp.output().standing);
}

TEST(WalkingPlanner, RejectsBadInputWithoutChangingThePlan) {
  WalkingParams p;
  WalkingPlanner wp(p);
  PlannerInput in = standing_state();
  EXPECT_EQ(wp.update(0.0, in), PlannerStatus::kInvalidInput) << "update before reset";
  ASSERT_EQ(wp.reset(0.0, in), PlannerStatus::kOk);
  ASSERT_EQ(wp.update(0.001, in), PlannerStatus::kOk);
  const Vec3 acc = wp.output().com_acc;
  PlannerInput bad = in;
  bad.com_vel.x() = NAN;
  EXPECT_EQ(wp.update(0.002, bad), PlannerStatus::kInvalidInput);
  EXPECT_EQ(wp.output().com_acc, acc);
  EXPECT_EQ(wp.update(-0.5, in), PlannerStatus::kInvalidInput) << "time going back";
  EXPECT_EQ(wp.update(0.002, in), PlannerStatus::kOk);
  WalkingParams neg;
  neg.mass_kg = -1.0;
  EXPECT_THROW(WalkingPlanner{neg}, std::invalid_argument);
}
