/// \file planner_no_alloc_test.cpp
/// reset() and update() allocate nothing: the planner sources are compiled into this test with
/// EIGEN_RUNTIME_NO_MALLOC and assertions on (any Eigen heap allocation aborts), and a counting
/// global operator new catches every other heap allocation (std containers, strings).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "runsim/planner/running_planner.hpp"
#include "runsim/planner/walking_planner.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocs{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_counting.load()) g_allocs.fetch_add(1);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace runsim;
using namespace runsim::planner;

namespace {
struct NoAllocScope {
  NoAllocScope() {
    g_allocs = 0;
    g_counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
  }
  ~NoAllocScope() {
    Eigen::internal::set_is_malloc_allowed(true);
    g_counting = false;
  }
};

void run_closed_loop(PlannerParams params, int ticks) {
  RunningPlanner p(params);  // set-up may allocate
  PlannerInput in;
  in.com_pos = Vec3(0.0, 0.0, 0.85);
  in.com_vel = Vec3(0.5, 0.0, 0.0);
  in.foot_pos[0] = Vec3(0.0, 0.1, 0.0);
  in.foot_pos[1] = Vec3(0.0, -0.1, 0.0);
  long allocs = 0;
  int ok = 0;
  {
    NoAllocScope guard;
    p.reset(0.0, in, Foot::kLeft);
    for (int k = 1; k <= ticks; ++k) {
      const PlannerOutput& o = p.output();
      in.com_pos = o.com_pos;
      in.com_vel = o.com_vel;
      in.com_acc = o.com_acc;
      in.foot_pos = o.foot_pos;
      ok += p.update(k * params.dt_s, in) == PlannerStatus::kOk;
      Vec3 a, b, c;
      p.sample_plan(0.1, a, b, c);
    }
    // a bad input is reported without allocating either
    in.com_pos.x() = NAN;
    p.update((ticks + 1) * params.dt_s, in);
    allocs = g_allocs.load();
  }
  EXPECT_EQ(allocs, 0) << "heap allocations inside reset/update";
  EXPECT_EQ(ok, ticks) << "every tick should succeed";
}
}  // namespace

TEST(PlannerNoAlloc, AnalyticRunningUpdateDoesNotAllocate) {
  PlannerParams params;
  params.footstep_mode = FootstepMode::kAnalytic;
  run_closed_loop(params, 1000);  // 2.5 phases: flight, stance, take-off and touch-down cases
}

TEST(PlannerNoAlloc, MaxPreviewAndSamplesDoNotAllocate) {
  PlannerParams params;
  params.n_preview = kMaxPreview;
  params.n_focus_samples = kMaxFocusSamples;
  params.desired_pattern = DesiredPattern::kReanchor;
  params.footstep_mode = FootstepMode::kAnalytic;
  run_closed_loop(params, 500);
}

TEST(PlannerNoAlloc, FootstepQpUpdateDoesNotAllocate) {
  // the QP solver source is compiled into this test too (same guard)
  for (bool cop : {true, false}) {
    PlannerParams params;
    params.footstep_mode = FootstepMode::kOptimal;
    params.cop_adaptation = cop;
    run_closed_loop(params, 1200);
  }
  PlannerParams hop;
  hop.footstep_mode = FootstepMode::kOptimal;
  hop.gait = Gait::kHopping;
  run_closed_loop(hop, 800);
}

TEST(PlannerNoAlloc, StepTimingSearchDoesNotAllocate) {
  // step timing searching on every stance tick (no cost threshold): the candidate re-plans and QPs
  PlannerParams params;
  params.step_timing = true;
  params.timing_cost_min = 0.0;
  params.timing_min_gain = 0.0;
  run_closed_loop(params, 1000);
}

TEST(PlannerNoAlloc, LateralRecoveryDoesNotAllocate) {
  // the lateral recovery on from the first phase after the reset (no cost threshold): the relaxed
  // regions and its step-timing search on every stance tick
  PlannerParams params;
  params.lateral_recovery = true;
  params.lateral_cost_min = 0.0;
  params.timing_min_gain = 0.0;
  run_closed_loop(params, 1200);
}

TEST(PlannerNoAlloc, WalkingPlannerDoesNotAllocate) {
  // DCM walking planner: start from standing, walk, speed change, stop, stand, hand-over reset,
  // bad input; ideal tracking (the reference at t + dt is the next measured state)
  WalkingParams params;
  params.n_preview_steps = kMaxWalkSteps - 1;
  WalkingPlanner p(params);  // set-up may allocate
  PlannerInput in;
  in.com_pos = Vec3(0.0, 0.0, 0.72);
  in.foot_pos[0] = Vec3(0.0, 0.125, 0.0);
  in.foot_pos[1] = Vec3(0.0, -0.125, 0.0);
  long allocs = 0;
  int ok = 0, ticks = 0;
  {
    NoAllocScope guard;
    ok += p.reset(0.0, in) == PlannerStatus::kOk;
    for (int k = 1; k <= 9000; ++k, ++ticks) {
      if (k == 2500) p.set_velocity(Vec3(0.3, 0.05, 0.0));
      if (k == 4000) p.request_stop();
      const WalkingOutput& o = p.output();
      in.com_pos = o.com_pos;
      in.com_vel = o.com_vel;
      in.foot_pos = o.foot_pos;
      ok += p.update(k * params.dt_s, in) == PlannerStatus::kOk;
      Vec2 a, b, c;
      p.sample_plan(0.3, a, b, c);
    }
    in.foot_pos[1].z() = 0.05;
    in.com_vel = Vec3(0.5, 0.0, -0.2);
    ok += p.reset_single_support(10.0, in, Foot::kLeft, Vec3(0.5, 0.0, 0.1)) == PlannerStatus::kOk;
    for (int k = 1; k <= 1000; ++k, ++ticks) {
      const WalkingOutput& o = p.output();
      in.com_pos = o.com_pos;
      in.com_vel = o.com_vel;
      in.foot_pos = o.foot_pos;
      ok += p.update(10.0 + k * params.dt_s, in) == PlannerStatus::kOk;
    }
    in.com_pos.x() = NAN;
    p.update(12.0, in);
    allocs = g_allocs.load();
  }
  EXPECT_EQ(allocs, 0) << "heap allocations inside the walking planner";
  EXPECT_EQ(ok, ticks + 2);
}

TEST(PlannerNoAlloc, GuardIsActive) {
  // the Eigen guard really is on in this build: a dynamic allocation would assert; check the flag
  Eigen::internal::set_is_malloc_allowed(false);
  EXPECT_FALSE(Eigen::internal::is_malloc_allowed());
  Eigen::internal::set_is_malloc_allowed(true);
  g_allocs = 0;
  g_counting = true;
  int* leak = new int(3);
  g_counting = false;
  delete leak;
  EXPECT_EQ(g_allocs.load(), 1) << "the counting operator new is installed";
}
