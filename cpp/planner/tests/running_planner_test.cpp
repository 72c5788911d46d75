/// \file running_planner_test.cpp
/// The online planner: plan continuity and ballistic flights, re-planning consistency, phase
/// bookkeeping, desired footsteps, swing feet, outputs, bad input.
#include "runsim/planner/running_planner.hpp"
#include "planner_test_util.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

using namespace runsim;
using namespace runsim::planner;
using runsim::planner::test::feed_back;
using runsim::planner::test::initial_state;
using runsim::planner::test::robot_timing_params;

namespace {

constexpr double g = kGravity;
/// Boundary conditions and exact identities: 1e-9 (the requirement).
constexpr double kBcTol = 1e-9;

/// State of the plan tau after the last update, as a measured input (feet from the output).
PlannerInput state_on_plan(const RunningPlanner& p, double tau) {
  PlannerInput in = feed_back(p.output());
  Vec3 a;
  p.sample_plan(tau, in.com_pos, in.com_vel, a);
  in.com_acc = a;
  return in;
}

void expect_near3(const Vec3& a, const Vec3& b, double tol, const std::string& what) {
  EXPECT_LE((a - b).lpNorm<Eigen::Infinity>(), tol)
      << what << ": " << a.transpose() << " vs " << b.transpose() << " (tol " << tol << ")";
}

}  // namespace

TEST(RunningPlanner, RejectsBadParametersByName) {
  auto expect_throw = [](auto mutate, const std::string& name) {
    PlannerParams p;
    mutate(p);
    try {
      RunningPlanner planner(p);
      ADD_FAILURE() << "no exception for " << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  expect_throw([](PlannerParams& p) { p.n_preview = 1; }, "n_preview");
  expect_throw([](PlannerParams& p) { p.n_preview = kMaxPreview + 1; }, "n_preview");
  expect_throw([](PlannerParams& p) { p.stance_time_s = 0.0; }, "stance_time_s");
  expect_throw([](PlannerParams& p) { p.mass_kg = NAN; }, "mass_kg");
  expect_throw([](PlannerParams& p) { p.n_focus_samples = 0; }, "n_focus_samples");
  expect_throw([](PlannerParams& p) { p.min_replan_stance_s = 1.0; }, "min_replan_stance_s");
  expect_throw([](PlannerParams& p) { p.step_width_max_m = 0.1; }, "step_width_max_m");
  expect_throw([](PlannerParams& p) { p.v_ref.x() = INFINITY; }, "v_ref");
}

TEST(RunningPlanner, PlanIsContinuousAndFlightIsBallistic) {
  PlannerParams params;
  RunningPlanner p(params);
  ASSERT_EQ(p.reset(0.0, initial_state(), Foot::kLeft), PlannerStatus::kOk);
  const int n = params.n_preview;
  const PlannerOutput& o = p.output();
  const Vec3 gv(0, 0, -g);
  for (int i = 0; i < n; ++i) {
    const double ts = p.plan_stance_time(i);
    // stance polynomials start at the touch-down waypoint and end at the take-off waypoint
    double x, xd, xdd, y, yd, ydd, z, zd, zdd;
    eval_poly<6>(p.px(i), 0.0, x, xd, xdd);
    eval_poly<6>(p.py(i), 0.0, y, yd, ydd);
    eval_poly<5>(p.pz(i), 0.0, z, zd, zdd);
    expect_near3(Vec3(x, y, z), o.touch_down.col(i).head<3>(), kBcTol, "TD position " + std::to_string(i + 1));
    expect_near3(Vec3(xd, yd, zd), o.touch_down.col(i).tail<3>(), kBcTol, "TD velocity " + std::to_string(i + 1));
    // zero leg force at touch-down for i > 1 (errata 3.5 / 3.8): acceleration = g vector
    if (i > 0) expect_near3(Vec3(xdd, ydd, zdd), gv, kBcTol, "TD acceleration " + std::to_string(i + 1));
    eval_poly<6>(p.px(i), ts, x, xd, xdd);
    eval_poly<6>(p.py(i), ts, y, yd, ydd);
    eval_poly<5>(p.pz(i), ts, z, zd, zdd);
    expect_near3(Vec3(x, y, z), o.take_off.col(i).head<3>(), kBcTol * std::max(1.0, std::abs(x)), "TO position " + std::to_string(i + 1));
    expect_near3(Vec3(xd, yd, zd), o.take_off.col(i).tail<3>(), kBcTol * std::max(1.0, std::abs(xd)), "TO velocity " + std::to_string(i + 1));
    // zero leg force at take-off, except the last phase's design input chiddot_TO,n (= 0 here)
    expect_near3(Vec3(xdd, ydd, zdd), gv, kBcTol * std::max(1.0, std::abs(xd)), "TO acceleration " + std::to_string(i + 1));
    if (i > 0) {
      EXPECT_NEAR(o.touch_down(2, i), params.z_td_des_m, kBcTol) << "desired TD height";
    }
    // flight after take-off: exactly ballistic from the take-off waypoint (eq. 3.3)
    const double to = p.plan_touch_down_time(i) + ts;
    const Vec3 to_p = o.take_off.col(i).head<3>(), to_v = o.take_off.col(i).tail<3>();
    for (double s : {0.01, 0.05, params.flight_time_s - 0.01}) {
      Vec3 pos, vel, acc;
      ASSERT_EQ(p.sample_plan(to + s, pos, vel, acc), Subphase::kFlight);
      expect_near3(acc, gv, 0.0, "flight acceleration");
      expect_near3(pos, to_p + to_v * s + 0.5 * gv * s * s, kBcTol, "flight position");
      expect_near3(vel, to_v + gv * s, kBcTol, "flight velocity");
    }
    // the flight ends at the next touch-down waypoint, on time
    if (i + 1 < n) {
      const double tf = params.flight_time_s;
      EXPECT_NEAR(p.plan_touch_down_time(i + 1), to + tf, 1e-12);
      expect_near3(o.touch_down.col(i + 1).head<3>(), to_p + to_v * tf + 0.5 * gv * tf * tf,
                   kBcTol * std::max(1.0, to_v.norm()), "touch-down waypoint");
      expect_near3(o.touch_down.col(i + 1).tail<3>(), to_v + gv * tf, kBcTol, "touch-down velocity");
    }
  }
}

TEST(RunningPlanner, OutputIsThePlanAtNextTickAndLegForce) {
  PlannerParams params;
  RunningPlanner p(params);
  p.reset(0.0, initial_state(), Foot::kLeft);
  PlannerInput in = initial_state();
  double t = 0.0;
  for (int k = 0; k < 600; ++k) {
    in = feed_back(p.output());
    t += params.dt_s;
    ASSERT_EQ(p.update(t, in), PlannerStatus::kOk) << "tick " << k;
    const PlannerOutput& o = p.output();
    if (!o.replanned) continue;  // the frozen plan is the earlier plan: compared the same way below
    Vec3 pos, vel, acc;
    p.sample_plan(params.dt_s, pos, vel, acc);
    expect_near3(o.com_pos, pos, 1e-15, "output position");
    expect_near3(o.com_acc, acc, 1e-15, "output acceleration");
    expect_near3(o.leg_force, params.mass_kg * (acc + Vec3(0, 0, g)), 1e-9, "F = m (a + g)");
  }
}

TEST(RunningPlanner, ReplanningFromStateOnPlanReproducesPlanInFlight) {
  // flight case: the ballistic touch-down prediction (3.30) of a state on the plan is the plan's
  // touch-down state, so the whole horizon is reproduced exactly
  PlannerParams params;
  params.footstep_mode = FootstepMode::kAnalytic;  // targets = desired footsteps
  RunningPlanner ref(params), p(params);
  ref.reset(0.0, initial_state(), Foot::kLeft);
  p.reset(0.0, initial_state(), Foot::kLeft);
  const double t_flight = ref.plan_touch_down_time(0) + ref.plan_stance_time(0) + 0.03;  // mid flight
  PlannerInput s1 = state_on_plan(ref, t_flight);
  // bring both planners to the same phase clock, then re-plan from a state on ref's plan
  ASSERT_EQ(p.update(t_flight, s1), PlannerStatus::kOk);
  EXPECT_EQ(p.output().subphase, Subphase::kFlight);
  // compare within ref's horizon (beyond it both extrapolate ballistically from different phases)
  for (double tau = 0.0; tau < ref.horizon_s() - t_flight; tau += 0.0137) {
    Vec3 pa, va, aa, pb, vb, ab;
    ref.sample_plan(t_flight + tau, pa, va, aa);
    p.sample_plan(tau, pb, vb, ab);
    expect_near3(pa, pb, kBcTol, "position at tau " + std::to_string(tau));
    expect_near3(va, vb, kBcTol, "velocity at tau " + std::to_string(tau));
    expect_near3(aa, ab, 1e-8, "acceleration at tau " + std::to_string(tau));
  }
  // and re-planning again later in the same flight changes nothing either
  const double t2 = t_flight + 0.05;
  ASSERT_EQ(p.update(t2, state_on_plan(p, 0.05)), PlannerStatus::kOk);
  Vec3 pa, va, aa, pb, vb, ab;
  ref.sample_plan(t2 + 0.3, pa, va, aa);
  p.sample_plan(0.3, pb, vb, ab);
  expect_near3(pa, pb, kBcTol, "second re-plan");
}

TEST(RunningPlanner, ReplanningAtTouchDownReproducesPlanAndStanceKeepsVertical) {
  PlannerParams params;
  params.footstep_mode = FootstepMode::kAnalytic;  // targets = desired footsteps
  params.min_replan_stance_s = 0.0;
  RunningPlanner ref(params), p(params);
  ref.reset(0.0, initial_state(), Foot::kLeft);
  // go to mid-flight of phase 2 so that ref's plan has a ballistic touch-down of phase 2
  const double t_flight = ref.plan_touch_down_time(0) + ref.plan_stance_time(0) + 0.03;
  p.reset(0.0, initial_state(), Foot::kLeft);
  p.update(t_flight, state_on_plan(ref, t_flight));
  ref.update(t_flight, state_on_plan(ref, t_flight));
  // at the planned touch-down, the measured state = plan state (acceleration -g): same stance problem
  const double t_td = ref.plan_touch_down_time(0);
  PlannerInput s_td = state_on_plan(ref, t_td - t_flight);
  s_td.com_acc = Vec3(0, 0, -g);  // the flight side of the touch-down (zero leg force)
  // the landing foot is on its target footstep (ideal foot tracking)
  const int sf = static_cast<int>(ref.output().stance_foot);
  s_td.foot_pos[sf] << ref.output().footstep_target.col(0), params.foot_height_m;
  ASSERT_EQ(p.update(t_td, s_td), PlannerStatus::kOk);
  EXPECT_EQ(p.output().subphase, Subphase::kStance);
  for (double tau = 0.0; tau < ref.horizon_s() - (t_td - t_flight); tau += 0.0131) {
    Vec3 pa, va, aa, pb, vb, ab;
    ref.sample_plan(t_td - t_flight + tau, pa, va, aa);
    p.sample_plan(tau, pb, vb, ab);
    expect_near3(pa, pb, 1e-8, "position at tau " + std::to_string(tau));
    expect_near3(va, vb, 1e-7, "velocity at tau " + std::to_string(tau));
  }
  // mid-stance: the vertical polynomial (five conditions, unique) is reproduced exactly; the
  // horizontal one is not, by design of 3.3.1: its focus-point mean is over the remaining stance
  const double t_mid = t_td + 0.1;
  PlannerInput s_mid = state_on_plan(p, 0.1);
  RunningPlanner q(params);
  q.reset(0.0, initial_state(), Foot::kLeft);
  q.update(t_flight, state_on_plan(ref, t_flight));
  q.update(t_td, s_td);
  ASSERT_EQ(q.update(t_mid, s_mid), PlannerStatus::kOk);
  for (double tau = 0.0; tau < p.horizon_s() - 0.1; tau += 0.0131) {
    Vec3 pa, va, aa, pb, vb, ab;
    p.sample_plan(0.1 + tau, pa, va, aa);
    q.sample_plan(tau, pb, vb, ab);
    EXPECT_NEAR(pa.z(), pb.z(), 1e-8) << "vertical position at tau " << tau;
    EXPECT_NEAR(va.z(), vb.z(), 1e-7) << "vertical velocity at tau " << tau;
  }
}

TEST(RunningPlanner, PhaseBookkeepingAndGridFootsteps) {
  PlannerParams params;
  RunningPlanner p(params);
  p.reset(0.0, initial_state(), Foot::kLeft);
  const double Tp = params.stance_time_s + params.flight_time_s, step = params.v_ref.x() * Tp;
  // reset: phase 1 in stance on the left foot, t_p = T_f
  EXPECT_EQ(p.output().stance_foot, Foot::kLeft);
  EXPECT_EQ(p.output().subphase, Subphase::kStance);
  EXPECT_NEAR(p.output().phase_time_s, params.flight_time_s, 1e-15);
  EXPECT_TRUE(p.output().foot_contact[0]);
  EXPECT_FALSE(p.output().foot_contact[1]);
  double t = 0.0;
  int shifts = 0;
  Foot last = Foot::kLeft;
  for (int k = 0; k < 2000; ++k) {
    t = (k + 1) * params.dt_s;
    ASSERT_EQ(p.update(t, feed_back(p.output())), PlannerStatus::kOk);
    const PlannerOutput& o = p.output();
    if (o.phase_count != shifts) {
      ++shifts;
      EXPECT_EQ(o.phase_count, shifts);
      EXPECT_NE(o.stance_foot, last) << "stance foot alternates";
      last = o.stance_foot;
    }
    // phase time and subphase agree
    EXPECT_GE(o.phase_time_s, 0.0);
    EXPECT_LT(o.phase_time_s, Tp);
    // grid (errata): step j at x0 + j v T_p, left feet at y = 0.1, right feet at 0.1 - W_nom
    for (int i = 0; i < o.n; ++i) {
      const int j = o.phase_count + i;
      const double y = (j % 2 == 0) ? 0.1 : 0.1 - params.step_width_nominal_m;
      EXPECT_NEAR(o.footstep_desired(0, i), j * step, 1e-12);
      EXPECT_NEAR(o.footstep_desired(1, i), y, 1e-12);
    }
  }
  EXPECT_EQ(shifts, static_cast<int>(std::floor((t + params.flight_time_s) / Tp)));
}

TEST(RunningPlanner, SetVelocityRebasesTheGridWithoutAJump) {
  // a speed change keeps the desired footstep of the current phase and continues the grid from
  // it with the new step v_new T_p; the fixed grid of the reset foot would jump by
  // (v_new - v_old) T_p per completed phase
  PlannerParams params;
  RunningPlanner p(params);
  p.reset(0.0, initial_state(), Foot::kLeft);
  const double Tp = params.stance_time_s + params.flight_time_s;
  const double v0 = params.v_ref.x(), v1 = 1.1;
  auto run_until_phase = [&](int phases, double& t) {
    while (p.output().phase_count < phases) {
      t += params.dt_s;
      ASSERT_EQ(p.update(t, feed_back(p.output())), PlannerStatus::kOk);
    }
  };
  double t = 0.0;
  run_until_phase(3, t);
  const double x_now = p.output().footstep_desired(0, 0);
  EXPECT_NEAR(x_now, 3 * v0 * Tp, 1e-12);
  EXPECT_FALSE(p.set_velocity(Vec3(NAN, 0.0, 0.0))) << "non-finite speeds are refused";
  EXPECT_DOUBLE_EQ(p.params().v_ref.x(), v0);
  ASSERT_TRUE(p.set_velocity(Vec3(v1, 0.0, 0.0)));
  EXPECT_DOUBLE_EQ(p.params().v_ref.x(), v1);
  t += params.dt_s;
  ASSERT_EQ(p.update(t, feed_back(p.output())), PlannerStatus::kOk);
  const PlannerOutput& o = p.output();
  ASSERT_EQ(o.phase_count, 3);
  for (int i = 0; i < o.n; ++i) {
    EXPECT_NEAR(o.footstep_desired(0, i), x_now + i * v1 * Tp, 1e-12) << "footstep " << i;
    // the lateral pattern is the reset foot's parity, unchanged
    const double y = ((3 + i) % 2 == 0) ? 0.1 : 0.1 - params.step_width_nominal_m;
    EXPECT_NEAR(o.footstep_desired(1, i), y, 1e-12);
  }
  // and two phases on the grid still has the new spacing from the re-based origin
  run_until_phase(5, t);
  EXPECT_NEAR(p.output().footstep_desired(0, 0), x_now + 2 * v1 * Tp, 1e-12);
}

TEST(RunningPlanner, SwingFootLandsOnTargetAtRest) {
  PlannerParams params;
  params.footstep_mode = FootstepMode::kAnalytic;  // targets = desired footsteps
  RunningPlanner p(params);
  p.reset(0.0, initial_state(), Foot::kLeft);
  // the right foot lifts at t0 and lands at the touch-down of phase 2 on target footstep 2
  const Vec2 target2 = p.output().footstep_target.col(1);
  const double t_land = params.stance_time_s + params.flight_time_s;
  double max_z = -1.0, t = 0.0;
  Vec3 last_pos = p.output().foot_pos[1];
  for (int k = 0; t < t_land + 0.05; ++k) {
    t = (k + 1) * params.dt_s;
    p.update(t, feed_back(p.output()));
    const PlannerOutput& o = p.output();
    max_z = std::max(max_z, o.foot_pos[1].z());
    // the reference moves continuously (no jumps): bounded by v_max dt with a generous v_max
    EXPECT_LT((o.foot_pos[1] - last_pos).norm(), 10.0 * params.dt_s) << "t " << t;
    last_pos = o.foot_pos[1];
    // left (stance) foot held until its take-off
    if (t + params.dt_s < params.stance_time_s) {
      expect_near3(o.foot_pos[0], Vec3(0, 0.1, 0), 0.0, "stance foot held");
      expect_near3(o.foot_vel[0], Vec3::Zero(), 0.0, "stance foot at rest");
    }
    if (t + params.dt_s >= t_land - 1e-12) {
      expect_near3(o.foot_pos[1], Vec3(target2.x(), target2.y(), params.foot_height_m), kBcTol, "landed on target");
      expect_near3(o.foot_vel[1], Vec3::Zero(), kBcTol, "landing velocity");
      EXPECT_TRUE(o.foot_contact[1]);
    }
  }
  EXPECT_NEAR(max_z, params.swing_apex_height_m, 1e-4) << "apex height (sampled at 1 ms)";
}

TEST(RunningPlanner, InvalidInputIsReportedAndPlanKept) {
  PlannerParams params;
  RunningPlanner p(params);
  p.reset(0.0, initial_state(), Foot::kLeft);
  const PlannerOutput before = p.output();
  PlannerInput bad = feed_back(before);
  bad.com_vel.y() = NAN;
  EXPECT_EQ(p.update(0.001, bad), PlannerStatus::kInvalidInput);
  EXPECT_EQ(p.output().status, PlannerStatus::kInvalidInput);
  expect_near3(p.output().com_pos, before.com_pos, 0.0, "output unchanged");
  EXPECT_TRUE(p.output().com_pos.allFinite());
  // time going backwards is invalid too
  EXPECT_EQ(p.update(-1.0, feed_back(before)), PlannerStatus::kInvalidInput);
  // and the planner recovers on good input
  EXPECT_EQ(p.update(0.001, feed_back(before)), PlannerStatus::kOk);
}

TEST(RunningPlanner, NearTakeOffGuardFreezesPlan) {
  PlannerParams params;
  params.min_replan_stance_s = 0.01;
  RunningPlanner p(params);
  p.reset(0.0, initial_state(), Foot::kLeft);
  double t = 0.0;
  int frozen = 0;
  for (int k = 0; k < 400; ++k) {
    t = (k + 1) * params.dt_s;
    ASSERT_EQ(p.update(t, feed_back(p.output())), PlannerStatus::kOk);
    const double remaining = params.stance_time_s + params.flight_time_s - p.output().phase_time_s;
    const bool stance = p.output().phase_time_s >= params.flight_time_s;
    EXPECT_EQ(p.output().replanned, !(stance && remaining < params.min_replan_stance_s)) << "t " << t;
    frozen += !p.output().replanned;
  }
  EXPECT_GE(frozen, 9);
}

TEST(RunningPlanner, PhaseTimesMustBeWholeTicks) {
  // T_f = (1 - 0.66) / 2.5 = 0.13599999999999998 is 136 ticks up to rounding: accepted, and the
  // planner works with exactly 136 ticks; 0.1365 s is not a whole number of 1 ms ticks
  PlannerParams p;
  p.flight_time_s = (1.0 - 0.66) / 2.5;
  ASSERT_NE(p.flight_time_s, 0.136);
  RunningPlanner planner(p);
  EXPECT_EQ(planner.params().flight_time_s, 136 * p.dt_s);
  EXPECT_EQ(p.flight_ticks(), 136);
  for (const char* name : {"flight_time_s", "stance_time_s"}) {
    PlannerParams q;
    (std::string(name) == "flight_time_s" ? q.flight_time_s : q.stance_time_s) = 0.1365;
    try {
      RunningPlanner bad(q);
      ADD_FAILURE() << "no exception for " << name << " = 0.1365 s";
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string("PlannerParams.") + name), std::string::npos) << what;
      EXPECT_NE(what.find("whole number of ticks"), std::string::npos) << what;
    }
  }
}

TEST(RunningPlanner, PhaseDurationsAreWholeTicksOver60s) {
  // 60 s of point-mass running (ideal tracking, optimal footsteps, re-planning every tick) with
  // the config's T_f = (1 - 0.66) / 2.5 s and T_s = 0.66 / 2.5 s: every flight lasts exactly 136
  // ticks and every stance 264 (the floating-point phase clock gave 135 or 137 and 264 or 265,
  // and with re-planning at the end of stance the remaining time 1e-16 s was singular at 1.464 s)
  PlannerParams params;
  params.stance_time_s = 0.66 / 2.5;
  params.flight_time_s = (1.0 - 0.66) / 2.5;
  ASSERT_EQ(params.min_replan_stance_s, 0.0);
  RunningPlanner p(params);
  ASSERT_EQ(p.reset(0.0, initial_state(), Foot::kLeft), PlannerStatus::kOk);
  const int n_ticks = 60000;
  std::map<int, int> flights, stances;  // run length -> count
  Subphase cur = p.output().subphase;
  bool first_run = true;  // the stance begun by the reset is counted from tick 1
  int run = 1, last_tick_replans = 0, max_td_err_count = 0;
  double max_td_err = 0.0;
  PlannerInput in = feed_back(p.output());
  for (int k = 1; k <= n_ticks; ++k) {
    const double t = k * params.dt_s;
    ASSERT_EQ(p.update(t, in), PlannerStatus::kOk) << "t " << t;
    const PlannerOutput& o = p.output();
    EXPECT_TRUE(o.replanned);
    EXPECT_EQ(o.tick, k);
    EXPECT_EQ(o.phase_time_s, o.phase_tick * params.dt_s + (t - k * params.dt_s));
    if (o.phase_tick == 399) ++last_tick_replans;  // the last stance tick: one tick remains
    // the subphase at t + dt follows the tick clock of tick k + 1
    const int u_next = (o.phase_tick + 1) % 400;
    EXPECT_EQ(o.subphase, u_next >= 136 ? Subphase::kStance : Subphase::kFlight) << "t " << t;
    // touch-down (first stance tick of a phase after the first few): at z_TD,des
    if (o.phase_tick == 136 && o.phase_count >= 3) {
      max_td_err = std::max(max_td_err, std::abs(in.com_pos.z() - params.z_td_des_m));
      ++max_td_err_count;
    }
    if (o.subphase == cur) {
      ++run;
    } else {
      if (!first_run) (cur == Subphase::kFlight ? flights : stances)[run]++;
      first_run = false;
      cur = o.subphase;
      run = 1;
    }
    in = feed_back(o);
  }
  ASSERT_EQ(flights.size(), 1u) << "flight lengths: " << flights.begin()->first << " ...";
  EXPECT_EQ(flights.begin()->first, 136);
  ASSERT_EQ(stances.size(), 1u) << "stance lengths: " << stances.begin()->first << " ...";
  EXPECT_EQ(stances.begin()->first, 264);
  EXPECT_EQ(flights.begin()->second, 150);  // 60 s at 2.5 Hz
  EXPECT_EQ(stances.begin()->second, 149);  // the last one runs past 60 s
  EXPECT_EQ(last_tick_replans, 150);
  EXPECT_GE(max_td_err_count, 140);
  EXPECT_LT(max_td_err, 1e-6) << "touch-down height error, m";
}

TEST(RunningPlanner, ResetAtEveryTickStartsInStance) {
  // a reset at any tick time is phase 1's touch-down: the reset tick plans stance (footstep 1 =
  // the stance foot), whatever t0 - T_f rounds to
  const PlannerParams params = robot_timing_params();
  RunningPlanner p(params);
  for (int k = 0; k < 3000; k += 7) {
    const double t0 = k * params.dt_s;
    ASSERT_EQ(p.reset(t0, initial_state(), Foot::kLeft), PlannerStatus::kOk) << "t0 " << t0;
    EXPECT_EQ(p.output().phase_tick, 190) << "t0 " << t0;
    EXPECT_EQ(p.output().subphase, Subphase::kStance) << "t0 " << t0;
    EXPECT_EQ(p.plan_touch_down_time(0), t0);
    EXPECT_NEAR(p.plan_stance_time(0), 0.31, 1e-12);
  }
}

TEST(RunningPlanner, FieldTableDescribesEveryParameter) {
  const auto& fields = PlannerParams::fields();
  std::map<std::string, int> seen;
  for (const auto& f : fields) {
    EXPECT_EQ(seen[f.name]++, 0) << "duplicate field " << f.name;
    EXPECT_FALSE(f.doc.empty()) << f.name;
  }
  // the defaults are the struct's initialisers, read through the table
  const PlannerParams def;
  double v[kMaxFieldSize];
  auto get = [&](const std::string& name) {
    for (const auto& f : fields)
      if (f.name == name) {
        f.get(def, v);
        return v[0];
      }
    ADD_FAILURE() << "no field " << name;
    return static_cast<double>(NAN);
  };
  EXPECT_EQ(get("mass_kg"), 40.0);
  EXPECT_EQ(get("footstep_mode"), static_cast<double>(FootstepMode::kOptimal));  // thesis ch. 4
  EXPECT_EQ(get("min_replan_stance_s"), 0.0);
  EXPECT_EQ(get("v_ref"), 0.5);
  // every field's range is enforced by validate(), naming the field
  for (const auto& f : fields) {
    PlannerParams p;
    f.get(p, v);
    const double bad = std::isfinite(f.hi) ? f.hi + 1.0 : (std::isfinite(f.lo) ? f.lo - 1.0 : NAN);
    if (f.type == FieldType::kBool) continue;  // every value is admissible
    for (int i = 0; i < f.size; ++i) v[i] = bad;
    f.set(p, v);
    try {
      p.validate();
      ADD_FAILURE() << "no exception for " << f.name << " = " << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("PlannerParams." + f.name + ":", 0), 0u) << e.what();
    }
  }
}

TEST(RunningPlanner, StepTimingAdaptsOnlyTheKickedStanceOnWholeTicks) {
  // robot timing (T_f 0.19 s, T_s 0.31 s), ideal tracking; a lateral velocity kick of 0.6 m/s in
  // the middle of a stance. A twin with step timing off gets the same inputs: until the kick
  // both are bit-identical (the quiet gait's cost is below timing_cost_min, no search); at the
  // first tick with another stance duration the chosen plan's cost is below (1 - gain) of the
  // nominal one's (the twin's); every stance is a whole number of ticks T_s + j timing_step in
  // [min, max], every flight stays 190 ticks, and the foot in the air lands at phase 2's
  // (moved) touch-down, on its target
  PlannerParams off = robot_timing_params();
  PlannerParams on = off;
  on.step_timing = true;
  RunningPlanner a(on), b(off);
  ASSERT_EQ(a.reset(0.0, initial_state(), Foot::kLeft), PlannerStatus::kOk);
  ASSERT_EQ(b.reset(0.0, initial_state(), Foot::kLeft), PlannerStatus::kOk);
  const int n_f = 190, n_s = 310, n_step = 40;
  // the reset tick 0 is phase 1's touch-down: phase j's stance starts at tick 500 (j - 1)
  const int k_kick = 2500 + n_s / 2;  // mid-stance of phase 6
  PlannerInput in = feed_back(a.output());
  bool changed = false, first_checked = false;
  std::map<int, int> stances, flights;
  Subphase cur = a.output().subphase;
  int run = 1;
  bool first_run = true;
  int landings = 0;
  std::int64_t expect_td[2] = {-1, -1};
  bool contact_prev[2] = {a.output().foot_contact[0], a.output().foot_contact[1]};
  for (int k = 1; k <= 6000; ++k) {
    const double t = k * on.dt_s;
    if (k == k_kick) in.com_vel.y() += 0.6;
    ASSERT_EQ(a.update(t, in), PlannerStatus::kOk) << "t " << t;
    const PlannerOutput& o = a.output();
    if (!changed) {
      ASSERT_EQ(b.update(t, in), PlannerStatus::kOk);
      const PlannerOutput& ob = b.output();
      if (o.phase_ticks != n_f + n_s) {
        changed = true;
        EXPECT_GE(k, k_kick) << "the quiet gait keeps its timing";
        EXPECT_GT(ob.timing_cost, on.timing_cost_min);
        EXPECT_LE(o.timing_cost, (1.0 - on.timing_min_gain) * ob.timing_cost);
        first_checked = true;
      } else if (k < k_kick) {
        EXPECT_EQ(o.com_pos, ob.com_pos) << "t " << t;
        EXPECT_EQ(o.foot_pos[0], ob.foot_pos[0]) << "t " << t;
        EXPECT_EQ(o.foot_pos[1], ob.foot_pos[1]) << "t " << t;
      }
    }
    // the foot in the air lands at phase 2's touch-down tick (stance of phase 1)
    if (o.subphase == Subphase::kStance && o.phase_tick >= n_f) {
      EXPECT_EQ(o.next_touchdown_tick, o.tick - o.phase_tick + o.phase_ticks + n_f);
      expect_td[1 - static_cast<int>(o.stance_foot)] = o.next_touchdown_tick;
    }
    for (int f = 0; f < 2; ++f) {
      if (o.foot_contact[f] && !contact_prev[f] && expect_td[f] >= 0) {
        ++landings;
        EXPECT_EQ(o.tick + 1, expect_td[f]) << "foot " << f << " lands at its (moved) touch-down, t " << t;
      }
      contact_prev[f] = o.foot_contact[f];
    }
    EXPECT_GE(o.phase_ticks - n_f, static_cast<int>(std::lround(on.stance_time_min_s / on.dt_s)));
    EXPECT_LE(o.phase_ticks - n_f, static_cast<int>(std::lround(on.stance_time_max_s / on.dt_s)));
    EXPECT_EQ((o.phase_ticks - n_f - n_s) % n_step, 0) << "t " << t;
    if (o.subphase == cur) {
      ++run;
    } else {
      if (!first_run) (cur == Subphase::kFlight ? flights : stances)[run]++;
      first_run = false;
      cur = o.subphase;
      run = 1;
    }
    in = feed_back(o);
  }
  EXPECT_TRUE(changed && first_checked) << "the kick should change a stance duration";
  ASSERT_EQ(flights.size(), 1u);
  EXPECT_EQ(flights.begin()->first, n_f);
  EXPECT_GE(stances.size(), 2u) << "an adapted stance besides the nominal one";
  for (const auto& [len, count] : stances) {
    EXPECT_EQ((len - n_s) % n_step, 0) << "stance of " << len << " ticks";
    EXPECT_GE(len, 200);
    EXPECT_LE(len, 450);
  }
  EXPECT_GE(landings, 10);
  // still running: the CoM height stays near the touch-down height
  EXPECT_NEAR(in.com_pos.z(), on.z_td_des_m, 0.15);
}

TEST(RunningPlanner, StepTimingBoundsAreCheckedOnlyWhenOn) {
  PlannerParams p;
  p.stance_time_max_s = 0.2;  // below T_s: refused only with step timing on
  EXPECT_NO_THROW(p.validate());
  p.step_timing = true;
  try {
    p.validate();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("PlannerParams.stance_time_max_s:", 0), 0u) << e.what();
  }
  p.stance_time_max_s = 0.4505;  // not whole ticks
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

namespace {
struct LateralKickRun {
  bool identical_before = true;  ///< bit-identical to the twin without the lateral recovery until the kick
  bool identical_all = true;     ///< ... over the whole run
  int first_on_tick = -1, last_on_tick = -1;  ///< ticks with the recovery on
  double max_vy_on = 0.0, max_vy_off = 0.0;   ///< largest |CoM vy| after the kick (the twin: until it exceeds 10 m/s)
  int shortened = 0;             ///< stances shorter than T_s (recovery on)
  int nominal_after = 0;         ///< nominal stances after the recovery went off
};

// robot timing (T_f 0.19 s, T_s 0.31 s, shorten only), ideal tracking; a CoM velocity kick in the
// middle of phase 5's left stance (tick 2155); planners with the lateral recovery on and off, each
// fed back its own reference
LateralKickRun lateral_kick_run(const Vec2& kick, bool timing) {
  PlannerParams off = robot_timing_params();
  off.stance_time_max_s = 0.31;
  PlannerParams on = off;
  on.lateral_recovery = true;
  on.lateral_timing = timing;
  RunningPlanner a(on), b(off);
  LateralKickRun r;
  EXPECT_EQ(a.reset(0.0, initial_state(), Foot::kLeft), PlannerStatus::kOk);
  EXPECT_EQ(b.reset(0.0, initial_state(), Foot::kLeft), PlannerStatus::kOk);
  const int k_kick = 2155;
  PlannerInput ia = feed_back(a.output()), ib = feed_back(b.output());
  bool twin = true;
  for (int k = 1; k <= 6000; ++k) {
    const double t = k * on.dt_s;
    if (k == k_kick) {
      ia.com_vel.head<2>() += kick;
      ib.com_vel.head<2>() += kick;
    }
    EXPECT_EQ(a.update(t, ia), PlannerStatus::kOk) << "t " << t;
    const PlannerOutput& oa = a.output();
    if (twin) {
      EXPECT_EQ(b.update(t, ib), PlannerStatus::kOk) << "t " << t;
      const PlannerOutput& ob = b.output();
      const bool same = oa.com_pos == ob.com_pos && oa.foot_pos[0] == ob.foot_pos[0] &&
                        oa.foot_pos[1] == ob.foot_pos[1] && oa.phase_ticks == ob.phase_ticks;
      if (!same) {
        r.identical_all = false;
        if (k < k_kick) r.identical_before = false;
      }
      if (k > k_kick) r.max_vy_off = std::max(r.max_vy_off, std::abs(ob.com_vel.y()));
      ib = feed_back(ob);
      twin = r.max_vy_off < 10.0;
    }
    if (oa.lateral_recovery) {
      if (r.first_on_tick < 0) r.first_on_tick = k;
      r.last_on_tick = k;
    }
    if (oa.phase_tick == oa.phase_ticks - 1 && oa.phase_ticks < 500) ++r.shortened;  // a phase's last tick
    if (r.last_on_tick > 0 && !oa.lateral_recovery && oa.phase_tick == 499 && oa.phase_ticks == 500) ++r.nominal_after;
    if (k > k_kick) r.max_vy_on = std::max(r.max_vy_on, std::abs(oa.com_vel.y()));
    ia = feed_back(oa);
  }
  return r;
}
}  // namespace

TEST(RunningPlanner, LateralRecoveryCatchesASidewaysKickAndLeavesAForwardOneAlone) {
  // 0.8 m/s to the left mid left stance: without the lateral recovery the next (right) foot may not
  // land left of W_min from the stance foot and every right stance adds lateral speed: the point
  // mass diverges (|vy| > 3 m/s); with it (width -0.05 m, with and without the timing search) |vy| stays
  // below 1.5 m/s and the gait returns to nominal stances with the recovery off. Until the kick,
  // and for a forward kick of the same size throughout, the plan is bit-identical to the off one.
  for (bool timing : {false, true}) {
    SCOPED_TRACE(timing ? "with lateral timing" : "width only");
    const LateralKickRun r = lateral_kick_run(Vec2(0.0, 0.8), timing);
    EXPECT_TRUE(r.identical_before);
    EXPECT_GE(r.first_on_tick, 2155);
    EXPECT_LE(r.first_on_tick, 2156);
    EXPECT_LT(r.last_on_tick, 5000) << "off again at least a second before the end";
    EXPECT_GE(r.nominal_after, 2);
    EXPECT_LT(r.max_vy_on, 1.5);
    EXPECT_GT(r.max_vy_off, 3.0);
    if (timing) {
      EXPECT_GE(r.shortened, 1);
    } else {
      EXPECT_EQ(r.shortened, 0);
    }
  }
  const LateralKickRun f = lateral_kick_run(Vec2(0.8, 0.0), true);
  EXPECT_TRUE(f.identical_all);
  EXPECT_EQ(f.first_on_tick, -1);
  EXPECT_EQ(f.shortened, 0);
}

TEST(RunningPlanner, ReanchoringTakesTheMeasuredSpeedAndRampsBack) {
  // robot timing, ideal tracking; a forward velocity kick of 1.2 m/s in the middle of phase 6's
  // stance. A twin with re-anchoring off gets the same inputs: until the kick both are
  // bit-identical (the quiet gait never differs from its command by reanchor_dv_mps). At the kick
  // the effective command becomes the measured forward speed (the lateral one stays the
  // command's), the desired footsteps restart at the stance foot with the new step v T_p, the
  // command of set_velocity() is unchanged, and the effective command returns to it at no more
  // than reanchor_decel_mps2 on the ticks that do not re-anchor
  PlannerParams off = robot_timing_params();
  PlannerParams on = off;
  on.reanchor_on_error = true;
  RunningPlanner a(on), b(off);
  ASSERT_EQ(a.reset(0.0, initial_state(), Foot::kLeft), PlannerStatus::kOk);
  ASSERT_EQ(b.reset(0.0, initial_state(), Foot::kLeft), PlannerStatus::kOk);
  const double Tp = 0.5, v0 = on.v_ref.x(), dv_max = on.reanchor_decel_mps2 * on.dt_s;
  const int k_kick = 2500 + 155;
  PlannerInput in = feed_back(a.output());
  double v_prev = v0;
  int count_prev = 0;
  bool back = false;
  for (int k = 1; k <= 12000; ++k) {
    const double t = k * on.dt_s;
    if (k == k_kick) in.com_vel.x() += 1.2;
    ASSERT_EQ(a.update(t, in), PlannerStatus::kOk) << "t " << t;
    const PlannerOutput& o = a.output();
    const double v = a.params().v_ref.x();
    EXPECT_EQ(a.params().v_ref.y(), 0.0) << "the lateral command stays, t " << t;
    EXPECT_EQ(a.commanded_velocity().x(), v0);
    if (k < k_kick) {
      ASSERT_EQ(b.update(t, in), PlannerStatus::kOk);
      EXPECT_EQ(o.com_pos, b.output().com_pos) << "t " << t;
      EXPECT_EQ(o.footstep_target, b.output().footstep_target) << "t " << t;
      EXPECT_EQ(a.reanchor_count(), 0);
    } else if (k == k_kick) {
      EXPECT_EQ(a.reanchor_count(), 1);
      EXPECT_TRUE(a.reanchored());
      EXPECT_DOUBLE_EQ(v, in.com_vel.x());
      // re-anchored at the stance foot (phase 1 in stance), steps of the new speed
      ASSERT_EQ(o.subphase, Subphase::kStance);
      const Vec3 foot = in.foot_pos[static_cast<int>(o.stance_foot)];
      EXPECT_NEAR(o.footstep_desired(0, 0), foot.x(), 1e-12);
      EXPECT_NEAR(o.footstep_desired(1, 0), foot.y(), 1e-12);
      for (int i = 1; i < o.n; ++i) {
        EXPECT_NEAR(o.footstep_desired(0, i) - o.footstep_desired(0, i - 1), v * Tp, 1e-12) << i;
        EXPECT_NEAR(std::abs(o.footstep_desired(1, i) - o.footstep_desired(1, i - 1)), on.step_width_nominal_m, 1e-12);
      }
    } else if (a.reanchor_count() == count_prev) {
      EXPECT_LE(std::abs(v - v_prev), dv_max + 1e-12) << "t " << t;
      if (!a.reanchored() && !back) {
        back = true;
        EXPECT_EQ(v, v0) << "back at the command exactly";
      }
    }
    if (back) {
      EXPECT_FALSE(a.reanchored()) << "t " << t;
    }
    v_prev = v;
    count_prev = a.reanchor_count();
    in = feed_back(o);
  }
  EXPECT_TRUE(back) << "the effective command returns to the command";
  // still running at the command
  EXPECT_NEAR(in.com_pos.z(), on.z_td_des_m, 0.15);
  EXPECT_NEAR(in.com_vel.x(), v0, 0.3);
}
