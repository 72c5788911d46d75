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
  cs.schedule.acc_mps2 = 1.0;
  cs.schedule.add({0.0, GaitKind::kRunning, Vec3(0.5, 0.0, 0.0)});
  cs.schedule.add({1.5, GaitKind::kRunning, Vec3(0.8, 0.1, 0.0)});
  RunningController ctrl(model, pp, ws, cs);
  Measurement meas = test::synthetic_measurement();
  const int n_ticks = 3000;
  int lifts = 0, landings = 0;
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
  EXPECT_FALSE(std::isnan(ctrl.planner_switch_time())) << "and the planner switch";
  for (int i = 0; i < ctrl.command().tau.size(); ++i) EXPECT_TRUE(std::isfinite(ctrl.command().tau[i]));
}

}  // namespace
}  // namespace runsim::control
