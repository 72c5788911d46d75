/// \file planner_bench.cpp
/// One planner tick (RunningPlanner::update, n = 5 unless stated) on a recorded ideal-tracking
/// run (thesis ch. 5 point mass: the reference at t + dt is the next input), so the ticks cover
/// the flight, stance, take-off and touch-down cases in their natural proportions.
/// Reports per-tick median and p99 (counters median_us, p99_us) besides Google Benchmark's mean.
///
/// BM_WalkingTick: one WalkingPlanner::update (DCM walking) on a recorded closed loop of the ideal
/// linear inverted pendulum: start from standing, walk 0 -> 0.4 m/s, stop, stand (12 s).
///
/// Run: build/<dir>/benchmarks/cpp/planner_bench --benchmark_min_time=2  (pin with taskset -c 1)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "runsim/planner/running_planner.hpp"
#include "runsim/planner/walking_planner.hpp"

using namespace runsim;
using namespace runsim::planner;

namespace {

PlannerInput initial_state() {
  PlannerInput in;
  in.com_pos = Vec3(0.0, 0.0, 0.85);
  in.com_vel = Vec3(0.5, 0.0, 0.0);
  in.foot_pos[0] = Vec3(0.0, 0.1, 0.0);
  in.foot_pos[1] = Vec3(0.0, -0.1, 0.0);
  return in;
}

/// Record `ticks` inputs of an ideal-tracking run (set-up, not timed).
std::vector<PlannerInput> record(const PlannerParams& params, int ticks) {
  RunningPlanner p(params);
  std::vector<PlannerInput> states;
  states.reserve(ticks);
  p.reset(0.0, initial_state(), Foot::kLeft);
  for (int k = 1; k <= ticks; ++k) {
    PlannerInput in;
    const PlannerOutput& o = p.output();
    in.com_pos = o.com_pos;
    in.com_vel = o.com_vel;
    in.com_acc = o.com_acc;
    in.foot_pos = o.foot_pos;
    states.push_back(in);
    p.update(k * params.dt_s, in);
  }
  return states;
}

void run(benchmark::State& state, PlannerParams params, int ticks_per_run) {
  const std::vector<PlannerInput> states = record(params, ticks_per_run);
  RunningPlanner p(params);
  p.reset(0.0, initial_state(), Foot::kLeft);
  std::vector<double> us;
  us.reserve(1 << 22);
  int k = 0, bad = 0;
  for (auto _ : state) {
    if (k == ticks_per_run) {
      // start the recorded run again (not timed)
      state.PauseTiming();
      p.reset(0.0, initial_state(), Foot::kLeft);
      k = 0;
      state.ResumeTiming();
    }
    const auto t0 = std::chrono::steady_clock::now();
    const PlannerStatus s = p.update((k + 1) * params.dt_s, states[k]);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(p.output().com_acc.data());
    bad += s != PlannerStatus::kOk;
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++k;
  }
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p25_us"] = us[us.size() / 4];
    state.counters["p75_us"] = us[(3 * us.size()) / 4];
    state.counters["p99_us"] = us[static_cast<size_t>(0.99 * (us.size() - 1))];
    state.counters["max_us"] = us.back();
  }
  state.counters["n"] = params.n_preview;
  state.counters["not_ok_ticks"] = bad;
}

void BM_PlannerTickAnalytic(benchmark::State& state) {
  PlannerParams params;
  params.n_preview = static_cast<int>(state.range(0));
  // analytic targets diverge from this start after a few phases (thesis 5.1): replay 2 phases
  run(state, params, 800);
}
BENCHMARK(BM_PlannerTickAnalytic)->Arg(5)->Arg(2)->Arg(10)->Unit(benchmark::kMicrosecond);

void BM_PlannerTickOptimal(benchmark::State& state) {
  // footstep/CoP QP (ch. 4) every tick; the run converges from v = 0.5 m/s, replay 10 phases
  PlannerParams params;
  params.footstep_mode = FootstepMode::kOptimal;
  params.n_preview = static_cast<int>(state.range(0));
  params.cop_adaptation = state.range(1) != 0;
  run(state, params, 4000);
}
BENCHMARK(BM_PlannerTickOptimal)->Args({5, 1})->Args({5, 0})->Args({10, 1})->Unit(benchmark::kMicrosecond);

void BM_PlannerTickHopping(benchmark::State& state) {
  PlannerParams params;
  params.footstep_mode = FootstepMode::kOptimal;
  params.gait = Gait::kHopping;
  run(state, params, 4000);
}
BENCHMARK(BM_PlannerTickHopping)->Unit(benchmark::kMicrosecond);

PlannerInput walking_start() {
  PlannerInput in;
  in.com_pos = Vec3(0.0, 0.0, 0.72);
  in.foot_pos[0] = Vec3(0.0, 0.125, 0.0);
  in.foot_pos[1] = Vec3(0.0, -0.125, 0.0);
  return in;
}

/// Inputs of a closed loop on the ideal LIPM (the commanded CMP acts over each tick; set-up).
std::vector<PlannerInput> record_walk(const WalkingParams& params, int ticks, int stop_tick) {
  WalkingPlanner p(params);
  std::vector<PlannerInput> states;
  states.reserve(ticks);
  PlannerInput in = walking_start();
  p.reset(0.0, in);
  const double dt = params.dt_s;
  for (int k = 1; k <= ticks; ++k) {
    if (k == stop_tick) p.request_stop();
    const WalkingOutput& o = p.output();
    const double w = o.omega;
    const Vec2 cmp = o.cmp, e = in.com_pos.head<2>() - cmp;
    const double c = std::cosh(w * dt), s = std::sinh(w * dt);
    const Vec2 v = in.com_vel.head<2>();
    in.com_pos.head<2>() = cmp + e * c + v / w * s;
    in.com_vel.head<2>() = e * w * s + v * c;
    in.com_pos.z() += in.com_vel.z() * dt + 0.5 * o.com_acc.z() * dt * dt;
    in.com_vel.z() += o.com_acc.z() * dt;
    in.foot_pos = o.foot_pos;
    states.push_back(in);
    p.update(k * dt, in);
  }
  return states;
}

void BM_WalkingTick(benchmark::State& state) {
  WalkingParams params;
  params.n_preview_steps = static_cast<int>(state.range(0));
  const int ticks = 12000, stop_tick = 9000;
  const std::vector<PlannerInput> states = record_walk(params, ticks, stop_tick);
  WalkingPlanner p(params);
  p.reset(0.0, walking_start());
  std::vector<double> us;
  us.reserve(1 << 22);
  int k = 0, bad = 0;
  long single = 0, timed = 0;
  for (auto _ : state) {
    if (k == ticks) {
      state.PauseTiming();
      p.set_velocity(params.v_ref);  // the stop's zero command persists over a reset
      p.reset(0.0, walking_start());
      k = 0;
      state.ResumeTiming();
    }
    if (k + 1 == stop_tick) p.request_stop();
    const auto t0 = std::chrono::steady_clock::now();
    const PlannerStatus s = p.update((k + 1) * params.dt_s, states[k]);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(p.output().com_acc.data());
    bad += s != PlannerStatus::kOk;
    single += p.output().phase == WalkPhase::kSingleSupport;
    ++timed;
    if (us.size() < us.capacity()) us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    ++k;
  }
  state.counters["single_support_share"] = static_cast<double>(single) / static_cast<double>(std::max(1L, timed));
  std::sort(us.begin(), us.end());
  if (!us.empty()) {
    state.counters["median_us"] = us[us.size() / 2];
    state.counters["p25_us"] = us[us.size() / 4];
    state.counters["p75_us"] = us[(3 * us.size()) / 4];
    state.counters["p99_us"] = us[static_cast<size_t>(0.99 * (us.size() - 1))];
    state.counters["max_us"] = us.back();
  }
  state.counters["n"] = params.n_preview_steps;
  state.counters["not_ok_ticks"] = bad;
}
BENCHMARK(BM_WalkingTick)->Arg(4)->Arg(15)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
