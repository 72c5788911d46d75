/// \file control_no_alloc_test.cpp
/// Real-time contract: RunningController::step() performs no heap allocation, over every phase
/// of running (stance, flight, lift-off, touch-down, the planner switch, a ramped speed schedule).
///
/// Two guards, as in the WBC's test: this target compiles the planner, QP, WBC and controller
/// sources with EIGEN_RUNTIME_NO_MALLOC and eigen_assert on, and a counting interposer of
/// malloc/calloc/realloc sees every allocation, Eigen's or not.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "runsim/control/balance_controller.hpp"
#include "runsim/control/running_controller.hpp"
#include "synthetic_measurement.hpp"

#include "runsim/testing/counting_malloc.hpp"

using runsim::testing::g_allocs;
using runsim::testing::g_counting;

namespace runsim::control {
namespace {

TEST(RunningControllerNoAlloc, StepDoesNotAllocate) {
  // a synthetic robot (Kangaroo's sizes, random well-conditioned dynamics) tracking the planner
  // ideally: the measured CoM is the reference of the previous tick, the soles touch the ground
  // when the plan says so
  const wbc::WbcModel model = wbc::test::kangaroo_like_model();
  planner::PlannerParams pp;
  pp.footstep_mode = planner::FootstepMode::kOptimal;
  pp.stance_time_s = 0.31;
  pp.flight_time_s = 0.19;
  pp.z_td_des_m = 0.76;
  wbc::WbcSettings ws;
  ControllerSettings cs;
  cs.planner_switch.enabled = true;
  cs.planner_switch.after_s = 1.0;
  // a speed schedule: the command ramps every tick and the planner re-bases its grid
  cs.com_estimator.enabled = true;  // the filtered CoM path (com_estimator.hpp) too
  // the friction observer's path, set to fire (friction_observer.hpp): a lower mu rebuilds the pyramid
  cs.friction_observer.enabled = true;
  cs.friction_observer.slip_speed_mps = 1e-3;
  cs.friction_observer.slip_time_s = 0.0;
  cs.friction_observer.min_normal_force_n = 0.0;
  cs.friction_observer.mu_min = 0.05;
  cs.schedule.acc_mps2 = 1.0;
  cs.schedule.add({0.0, GaitKind::kRunning, Vec3(0.5, 0.0, 0.0)});
  cs.schedule.add({1.5, GaitKind::kRunning, Vec3(0.8, 0.1, 0.0)});
  RunningController ctrl(model, pp, ws, cs);
  Measurement meas = test::synthetic_measurement();
  const int n_ticks = 3000;
  int lifts = 0, landings = 0, unloading = 0;
  std::array<bool, 2> stance_prev{true, true};
  Eigen::internal::set_is_malloc_allowed(false);  // from the very first step (start, reset, first solve)
  g_counting = true;
  for (int k = 0; k < n_ticks; ++k) {
    ctrl.step(meas);
    const planner::PlannerOutput& plan = ctrl.plan();
    meas.com_pos = plan.com_pos;
    meas.com_vel = plan.com_vel;
    meas.sole_contact = plan.foot_contact;
    for (int f = 0; f < 2; ++f) {
      const bool st = ctrl.contact_switch(f).stance();
      lifts += stance_prev[f] && !st;
      unloading += ctrl.contact_switch(f).unloading();
      landings += !stance_prev[f] && st;
      stance_prev[f] = st;
      meas.foot_pos.row(f) = ctrl.foot_reference(f).transpose();
    }
  }
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_GE(lifts, 5) << "the run went through lift-offs (one per 0.5 s phase)";
  EXPECT_GE(landings, 4) << "and touch-downs";
  EXPECT_GE(unloading, 5 * 29) << "and the contact ramps before the take-offs";
  EXPECT_FALSE(std::isnan(ctrl.planner_switch_time())) << "and the planner switch";
  // and the friction observer's path to an event that lowered the WBC's pyramid (a rebuild of its rows)
  EXPECT_GE(ctrl.friction_observer().output().events, 1) << "the friction observer's path ran";
  EXPECT_LT(ctrl.friction_observer().mu(), ws.mu);
  EXPECT_EQ(ctrl.wbc().friction_coefficient(), ctrl.friction_observer().mu()) << "the WBC took the estimate";
  for (int i = 0; i < ctrl.command().tau.size(); ++i) EXPECT_TRUE(std::isfinite(ctrl.command().tau[i]));
  // reset() starts the estimate again from the told friction, in the WBC too
  ctrl.reset();
  EXPECT_EQ(ctrl.friction_observer().mu(), ws.mu);
  EXPECT_EQ(ctrl.wbc().friction_coefficient(), ws.mu);
  EXPECT_EQ(ctrl.wbc().switch_friction_coefficient(), ws.mu);
}

TEST(RunningControllerNoAlloc, GaitHandOversDoNotAllocate) {
  // walk from standing, run, walk again, stop: every hand-over and both planners under the guard
  const wbc::WbcModel model = wbc::test::kangaroo_like_model();
  planner::PlannerParams pp;
  pp.stance_time_s = 0.31;
  pp.flight_time_s = 0.19;
  pp.z_td_des_m = 0.76;
  ControllerSettings cs;
  cs.schedule.acc_mps2 = 0.5;
  cs.schedule.add({0.0, GaitKind::kWalking, Vec3(0.4, 0.0, 0.0)});
  cs.schedule.add({2.5, GaitKind::kRunning, Vec3(0.6, 0.0, 0.0)});
  cs.schedule.add({5.0, GaitKind::kWalking, Vec3(0.3, 0.0, 0.0)});
  cs.schedule.add({7.0, GaitKind::kStanding, Vec3::Zero()});
  RunningController ctrl(model, pp, wbc::WbcSettings(), cs);
  Measurement meas = test::synthetic_measurement();
  std::array<bool, 4> seen{};
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
  for (int k = 0; k < 9500; ++k) {
    ctrl.step(meas);
    const GaitReference& r = ctrl.reference();
    meas.com_pos = r.com_pos;
    meas.com_vel = r.com_vel;
    meas.sole_contact = r.foot_contact;
    for (int f = 0; f < 2; ++f) meas.foot_pos.row(f) = r.foot_pos[static_cast<std::size_t>(f)].transpose();
    seen[static_cast<std::size_t>(ctrl.gait())] = true;
  }
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_TRUE(seen[0] && seen[2] && seen[3]) << "running, walking and standing were all run";
}

TEST(BalanceControllerNoAlloc, StandAndSwingStepsDoNotAllocate) {
  // the swing mode goes through every branch of the stand mode plus the CoM shift, lift-off,
  // the swing quintics and touch-down; the measured CoM and feet follow the references
  const wbc::WbcModel model = wbc::test::kangaroo_like_model();
  wbc::WbcSettings ws;
  BalanceSettings bs;
  bs.mode = BalanceMode::kSwing;
  BalanceController ctrl(model, ws, bs);
  Measurement meas = test::synthetic_measurement();
  int swing_ticks = 0;
  Eigen::internal::set_is_malloc_allowed(false);
  g_counting = true;
  for (int k = 0; k < 3300; ++k) {
    ctrl.step(meas);
    const GaitReference& r = ctrl.reference();
    meas.com_pos = r.com_pos;
    meas.com_vel = r.com_vel;
    meas.sole_contact = r.foot_contact;
    meas.foot_pos.row(1) = r.foot_pos[1].transpose();
    swing_ticks += !ctrl.stance(1);
  }
  g_counting = false;
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_EQ(swing_ticks, 800) << "the right foot swung for swing_time_s";
  for (int i = 0; i < ctrl.command().tau.size(); ++i) EXPECT_TRUE(std::isfinite(ctrl.command().tau[i]));
}

}  // namespace
}  // namespace runsim::control
