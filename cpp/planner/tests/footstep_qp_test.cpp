/// \file footstep_qp_test.cpp
/// Footstep/CoP QP (thesis ch. 4) inside the planner: targets in their regions (checked against
/// the exact half-ellipse, not the polygon), CoP in the foot, take-off states satisfy 3.26,
/// consistent desired footsteps are kept, the point-mass run from standstill converges.
#include "runsim/planner/footstep_qp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>

#include "runsim/planner/running_planner.hpp"
#include "planner_test_util.hpp"

using namespace runsim;
using namespace runsim::planner;
using runsim::planner::test::feed_back;
using runsim::planner::test::initial_state;

namespace {

/// QP feasibility is 1e-9 on rows with unit normals; the polygon is inscribed in the ellipse.
constexpr double kRegionTol = 1e-7;

struct RunStats {
  int ticks = 0, not_ok = 0, region_checks = 0;
  double worst_region = 0.0, worst_cop = 0.0, worst_326 = 0.0;
  double last_err1 = 0.0;     ///< |target 2 - desired 2| at the last take-off of the run, m
  double mean_vx_last = 0.0;  ///< mean CoM x velocity over the last two phases
};

/// Ideal-tracking run; checks the regions, the CoP and eq. 3.26 on every tick.
RunStats run(const PlannerParams& params, const PlannerInput& init, double duration) {
  RunningPlanner p(params);
  RunStats st;
  PlannerInput in = init;
  p.reset(0.0, in, Foot::kLeft);
  const double Tf = params.flight_time_s, Tp = Tf + params.stance_time_s;
  const bool hop = params.gait == Gait::kHopping;
  Vec2 captured = hop ? Vec2(0.5 * (in.foot_pos[0] + in.foot_pos[1]).head<2>()) : Vec2(in.foot_pos[0].head<2>());
  int captured_phase = 0;
  const int n_ticks = static_cast<int>(duration / params.dt_s);
  double vx_sum = 0.0;
  int vx_count = 0;
  for (int k = 0; k <= n_ticks; ++k) {
    const double t = k * params.dt_s;
    if (k > 0) {
      in = feed_back(p.output());
      st.not_ok += p.update(t, in) != PlannerStatus::kOk;
    }
    ++st.ticks;
    const PlannerOutput& o = p.output();
    const bool stance = o.phase_time_s >= Tf;
    if (stance && captured_phase != o.phase_count) {
      // the planner captures the physical stance foot at the first stance tick
      captured = hop ? Vec2(0.5 * (in.foot_pos[0] + in.foot_pos[1]).head<2>())
                     : Vec2(in.foot_pos[static_cast<int>(o.stance_foot)].head<2>());
      captured_phase = o.phase_count;
    }
    if (t > duration - 2 * Tp) {
      vx_sum += o.com_vel.x();
      ++vx_count;
    }
    // CoP in the support polygon in stance
    if (stance) {
      Vec2 lo, hi;
      const Vec2 half(0.5 * params.foot_length_m, 0.5 * params.foot_width_m);
      if (hop) {
        lo = in.foot_pos[0].head<2>().cwiseMin(in.foot_pos[1].head<2>()) - half;
        hi = in.foot_pos[0].head<2>().cwiseMax(in.foot_pos[1].head<2>()) + half;
      } else {
        lo = captured - half;
        hi = captured + half;
      }
      const double v = std::max({(lo - o.cop).maxCoeff(), (o.cop - hi).maxCoeff(), 0.0});
      st.worst_cop = std::max(st.worst_cop, v);
      if (!params.cop_adaptation)
        st.worst_cop = std::max(st.worst_cop, (o.cop - captured).lpNorm<Eigen::Infinity>());
    }
    // every target in its region (exact geometry)
    const bool right_first = o.stance_foot == Foot::kRight;
    for (int i = stance ? 1 : 0; i < o.n; ++i) {
      const Vec2 X = o.footstep_target.col(i);
      const Vec2 P = (i == 0 || (i == 1 && stance)) ? captured : Vec2(o.footstep_target.col(i - 1));
      const Vec2 shift = (i == 0) ? Vec2(Tf * in.com_vel.head<2>()) : Vec2(Tf * o.take_off.block<2, 1>(3, i - 1));
      const Vec2 d = X - P - shift;
      double viol;
      if (hop) {
        viol = std::max(std::abs(d.x()) - params.step_length_max_m, std::abs(d.y()) - params.step_width_max_m);
      } else {
        const bool prev_right = (i == 0) ? !right_first : (((i - 1) % 2 == 0) == right_first);
        const double kk = prev_right ? 1.0 : -1.0;
        const double ex = d.x() / params.step_length_max_m;
        const double ey = (d.y() - kk * params.step_width_min_m) / (params.step_width_max_m - params.step_width_min_m);
        viol = std::max(ex * ex + ey * ey - 1.0, params.step_width_min_m - kk * d.y());
      }
      st.worst_region = std::max(st.worst_region, viol);
      ++st.region_checks;
    }
    // take-off states satisfy eq. 3.26 with the QP's footsteps (positions relative to the
    // horizon's origin)
    for (int a = 0; a < 2; ++a) {
      const double org = p.horizon_inputs().origin(a);
      const Eigen::VectorXd x_ft = (o.footstep_target.row(a).head(o.n).array() - org).matrix().transpose();
      const Eigen::VectorXd s_to = horizon_take_off_matrix_form(&p.horizontal_phase(0), p.horizon_inputs(), a, x_ft);
      for (int i = 0; i < o.n; ++i) {
        const double e = std::max(std::abs(s_to(2 * i) + org - o.take_off(a, i)), std::abs(s_to(2 * i + 1) - o.take_off(3 + a, i)));
        st.worst_326 = std::max(st.worst_326, e);
      }
    }
    if (o.phase_time_s + params.dt_s >= Tp) st.last_err1 = (o.footstep_target.col(1) - o.footstep_desired.col(1)).norm();
  }
  st.mean_vx_last = vx_sum / std::max(1, vx_count);
  return st;
}

void expect_good_run(const RunStats& st, const PlannerParams& params, const char* what) {
  EXPECT_EQ(st.not_ok, 0) << what;
  EXPECT_LE(st.worst_region, kRegionTol) << what << ": worst region violation over " << st.region_checks << " checks";
  EXPECT_LE(st.worst_cop, 1e-9) << what << ": CoP outside the support polygon";
  EXPECT_LE(st.worst_326, 1e-9) << what << ": take-off states vs eq. 3.26";
}

}  // namespace

TEST(FootstepQp, StandstillStartConvergesWithCopAdaptation) {
  PlannerParams params;
  params.footstep_mode = FootstepMode::kOptimal;
  const RunStats st = run(params, initial_state(0.0, 0.0), 6.0);
  expect_good_run(st, params, "standstill, CoP adaptation");
  // converged: footstep adjustment of a few mm (thesis Fig. 5.12: ~1.8 mm) and running at ~v_ref
  EXPECT_LT(st.last_err1, 0.005) << "footstep adjustment after 15 phases";
  EXPECT_NEAR(st.mean_vx_last, params.v_ref.x(), 0.05);
}

TEST(FootstepQp, ChallengingStartsConvergeWithAndWithoutCopAdaptation) {
  // thesis Figs. 5.9-5.11 initial velocities
  for (bool cop : {true, false}) {
    for (const Vec2& v : {Vec2(0.0, 0.0), Vec2(-0.1, 0.1), Vec2(-0.5, -0.4)}) {
      PlannerParams params;
      params.footstep_mode = FootstepMode::kOptimal;
      params.cop_adaptation = cop;
      const RunStats st = run(params, initial_state(v.x(), v.y()), 6.0);
      const std::string what = std::string(cop ? "CoP on" : "CoP off") + ", v_ini " +
                               std::to_string(v.x()) + " " + std::to_string(v.y());
      expect_good_run(st, params, what.c_str());
      EXPECT_LT(st.last_err1, 0.03) << what;
      EXPECT_NEAR(st.mean_vx_last, params.v_ref.x(), 0.1) << what;
    }
  }
}

TEST(FootstepQp, ConsistentDesiredFootstepsAreKept) {
  // a touch-down state of a converged run (QP, 4 s from standstill): close to the periodic gait
  PlannerParams params;
  params.footstep_mode = FootstepMode::kOptimal;
  RunningPlanner conv(params);
  PlannerInput in = initial_state(0.0, 0.0);
  conv.reset(0.0, in, Foot::kLeft);
  int phase = 0;
  Foot td_foot = Foot::kLeft;
  for (int k = 1; k < 5000; ++k) {
    in = feed_back(conv.output());
    conv.update(k * params.dt_s, in);
    if (conv.output().phase_count != phase && conv.output().phase_time_s >= params.flight_time_s) {
      phase = conv.output().phase_count;
      td_foot = conv.output().stance_foot;
      if (k > 4000) break;
    }
  }
  // the analytic plan from there with the grid anchored at the stance foot
  PlannerParams pa = params;
  pa.footstep_mode = FootstepMode::kAnalytic;
  RunningPlanner analytic(pa);
  ASSERT_EQ(analytic.reset(0.0, in, td_foot), PlannerStatus::kOk);
  const PlannerOutput& oa = analytic.output();
  // choose the final take-off velocity that plan reaches: X_des then has zero cost, is feasible
  // (checked: the QP finds zero cost), and is the unique optimum (H positive definite)
  params.chidot_to_n_des = oa.take_off.block<2, 1>(3, oa.n - 1);
  for (bool cop : {true, false}) {
    params.cop_adaptation = cop;
    RunningPlanner opt(params);
    ASSERT_EQ(opt.reset(0.0, in, td_foot), PlannerStatus::kOk);
    const PlannerOutput& o = opt.output();
    const double err = (o.footstep_target.leftCols(o.n) - o.footstep_desired.leftCols(o.n)).lpNorm<Eigen::Infinity>();
    // ~1e-8 from the zero-weight ridge of footstep 1 and the QP tolerances
    EXPECT_LT(err, 1e-6) << "targets vs desired, CoP " << cop;
    EXPECT_LT((o.take_off.leftCols(o.n) - oa.take_off.leftCols(oa.n)).lpNorm<Eigen::Infinity>(), 1e-5);
  }
}

TEST(FootstepQp, CopAdaptationOffFixesFirstFootstep) {
  PlannerParams params;
  params.footstep_mode = FootstepMode::kOptimal;
  params.cop_adaptation = false;
  RunningPlanner p(params);
  p.reset(0.0, initial_state(0.0, 0.0), Foot::kLeft);
  EXPECT_LT((p.output().cop - Vec2(0.0, 0.1)).norm(), 1e-9);
  // with adaptation the CoP moves inside the foot (standstill start: towards the back edge)
  params.cop_adaptation = true;
  RunningPlanner q(params);
  q.reset(0.0, initial_state(0.0, 0.0), Foot::kLeft);
  EXPECT_GT((q.output().cop - Vec2(0.0, 0.1)).norm(), 1e-3);
}

TEST(FootstepQp, HoppingStaysInRegionsAndBothFeetSupport) {
  PlannerParams params;
  params.footstep_mode = FootstepMode::kOptimal;
  params.gait = Gait::kHopping;
  const RunStats st = run(params, initial_state(0.0, 0.0), 4.0);
  expect_good_run(st, params, "hopping");
  EXPECT_NEAR(st.mean_vx_last, params.v_ref.x(), 0.1);
  // both feet land and stand together
  RunningPlanner p(params);
  p.reset(0.0, initial_state(0.0, 0.0), Foot::kLeft);
  EXPECT_TRUE(p.output().foot_contact[0] && p.output().foot_contact[1]);
}

TEST(FootstepQp, ResetMidRunIsATouchDownAtEveryTickTime) {
  // A reset at t0 > 0 is phase 1's touch-down: stance from its first tick. With phase_start =
  // t0 - T_f, t0 - phase_start rounds below T_f for many t0 (2.0 - (2.0 - 0.19) < 0.19), which made
  // the reset tick a flight tick whose free footstep 1 was put W_min beside the stance foot (the
  // MuJoCo planner switch at 2.0 s: CoP 0.15 m off the left foot for one tick).
  // State: a left touch-down of the robot's 2 Hz gait (mujoco_run.toml at 2.0 s): the CoM beside
  // and behind the stance foot, the right foot in the air behind.
  PlannerInput in;
  in.com_pos = Vec3(0.952, 0.114, 0.760);
  in.com_vel = Vec3(0.468, 0.161, -0.946);
  in.com_acc = Vec3(0.0, 0.0, -kGravity);
  in.foot_pos[0] = Vec3(1.015, 0.175, 0.0);
  in.foot_pos[1] = Vec3(0.751, 0.058, 0.043);
  const Vec2 stance = in.foot_pos[0].head<2>();
  for (bool cop : {false, true}) {
    PlannerParams params;
    params.stance_time_s = 0.31;  // Table A.3: 2 Hz, 62 % stance
    params.flight_time_s = 0.19;
    params.z_td_des_m = 0.76;
    params.footstep_mode = FootstepMode::kOptimal;
    params.alpha_ft_first_stance = 0.0;
    params.cop_adaptation = cop;
    const Vec2 half(0.5 * params.foot_length_m, 0.5 * params.foot_width_m);
    int bad = 0;
    for (int k = 0; k <= 10000; ++k) {  // every 1 kHz tick time of a 10 s run
      const double t0 = k * params.dt_s;
      RunningPlanner p(params);
      ASSERT_EQ(p.reset(t0, in, Foot::kLeft), PlannerStatus::kOk) << "t0 " << t0;
      const PlannerOutput& o = p.output();
      // exact: the phase clock starts at T_f and footstep 1 is the captured stance foot (CoP off)
      // or inside its support rectangle (CoP on; the QP's bound, up to its feasibility tolerance)
      const double off = cop ? std::max({(stance - half - o.cop).maxCoeff(), (o.cop - stance - half).maxCoeff(), 0.0})
                             : (o.cop - stance).lpNorm<Eigen::Infinity>();
      constexpr double kCopTol = 1e-9;  // the equality / bound is held by the QP to ~1e-12
      const bool ok = o.phase_time_s >= params.flight_time_s && off <= kCopTol;
      if (!ok && bad++ < 5)
        ADD_FAILURE() << "CoP " << (cop ? "on" : "off") << ", reset at t0 = " << t0
                      << ": phase time " << o.phase_time_s << " (T_f " << params.flight_time_s
                      << "), CoP " << o.cop.transpose() << " vs stance foot " << stance.transpose()
                      << ", outside by " << off << " (tol " << kCopTol << ")";
      // the touch-down state of phase 1 is the measured one (stance case), not a flight prediction
      EXPECT_LE((o.touch_down.col(0).head<3>() - in.com_pos).lpNorm<Eigen::Infinity>(), 1e-12) << "t0 " << t0;
    }
    EXPECT_EQ(bad, 0) << "resets with a flight tick, CoP " << (cop ? "on" : "off");
  }
}

TEST(FootstepQp, TranslatedRunGivesTheSameRelativeFootsteps) {
  // origin independence: the same point-mass run 100 m further along x (CoM and feet shifted)
  // gives the same footsteps and CoP relative to the shift. The zero-weight ridge on footstep 1
  // in stance pulled it towards the world origin (1.6e-5 m at x = 100 m); it now pulls towards
  // the stance foot.
  const Vec3 shift(100.0, 0.0, 0.0);
  for (bool cop : {true, false}) {
    PlannerParams params;
    params.footstep_mode = FootstepMode::kOptimal;
    params.cop_adaptation = cop;
    RunningPlanner a(params), b(params);
    PlannerInput ia = initial_state(), ib = initial_state();
    ib.com_pos += shift;
    for (auto& f : ib.foot_pos) f += shift;
    ASSERT_EQ(a.reset(0.0, ia, Foot::kLeft), PlannerStatus::kOk);
    ASSERT_EQ(b.reset(0.0, ib, Foot::kLeft), PlannerStatus::kOk);
    double worst_step = 0.0, worst_cop = 0.0, worst_com = 0.0;
    for (int k = 1; k <= 4000; ++k) {  // 10 phases
      const double t = k * params.dt_s;
      ASSERT_EQ(a.update(t, feed_back(a.output())), PlannerStatus::kOk);
      ASSERT_EQ(b.update(t, feed_back(b.output())), PlannerStatus::kOk);
      const PlannerOutput &oa = a.output(), &ob = b.output();
      for (int i = 0; i < oa.n; ++i)
        worst_step = std::max(worst_step, (ob.footstep_target.col(i) - shift.head<2>() - oa.footstep_target.col(i))
                                              .lpNorm<Eigen::Infinity>());
      worst_cop = std::max(worst_cop, (ob.cop - shift.head<2>() - oa.cop).lpNorm<Eigen::Infinity>());
      worst_com = std::max(worst_com, (ob.com_pos - shift - oa.com_pos).lpNorm<Eigen::Infinity>());
    }
    // what is left is rounding: positions near x = 100 m carry ~1.4e-14 m, which the QP's nearly
    // free CoP direction (weight alpha_ft,1 = 0 plus the 1e-8 alpha_ft ridge) amplifies to a few
    // 1e-9 m with CoP adaptation (measured 5.5e-9; 9e-12 without it)
    const double tol = cop ? 1e-8 : 1e-10;
    EXPECT_LT(worst_step, tol) << "footsteps, CoP " << (cop ? "on" : "off");
    EXPECT_LT(worst_cop, tol) << "CoP, CoP adaptation " << (cop ? "on" : "off");
    EXPECT_LT(worst_com, 1e-10) << "CoM reference";
    std::printf("shift 100 m, CoP %s: worst footstep %.3g m, CoP %.3g m, CoM %.3g m\n", cop ? "on" : "off",
                worst_step, worst_cop, worst_com);
  }
}
