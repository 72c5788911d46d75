/// \file planner_no_alloc_test.cpp
/// reset() and update() allocate nothing: the planner sources are compiled into this test with
/// EIGEN_RUNTIME_NO_MALLOC and assertions on (any Eigen heap allocation aborts), and a counting
/// global operator new catches every other heap allocation (std containers, strings).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "runsim/planner/running_planner.hpp"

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
