/// Tests of runsim::control: the one quintic, the contact switch, the swing-foot reference
/// (landing profile, blend, rebase) and the running controller on a synthetic robot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "runsim/common/quintic.hpp"
#include <random>

#include "runsim/control/com_estimator.hpp"
#include "runsim/control/contact_switch.hpp"
#include "runsim/control/friction_observer.hpp"
#include "runsim/control/running_controller.hpp"
#include "runsim/control/swing_reference.hpp"
#include "synthetic_measurement.hpp"

namespace runsim::control {
namespace {

// ---- ComEstimator ----------------------------------------------------------------------------

ComEstimatorSettings est_settings(double tau_v, double tau_p) {
  ComEstimatorSettings s;
  s.enabled = true;
  s.vel_time_constant_s = tau_v;
  s.pos_time_constant_s = tau_p;
  return s;
}

TEST(ComEstimator, ExactPredictionAndMeasurementIsExact) {
  // a constant-acceleration trajectory: the prediction is exact, so the estimate is the truth
  const double dt = 1e-3;
  ComEstimator e(est_settings(0.03, 0.02), dt);
  const Vec3 p0(0.1, -0.2, 0.8), v0(0.5, 0.1, -0.3), a(1.5, -2.0, -9.81);
  e.reset(p0, v0);
  for (int k = 1; k <= 500; ++k) {
    const double t = k * dt;
    const Vec3 p = p0 + v0 * t + 0.5 * a * t * t, v = v0 + a * t;
    e.update(p, v, a);
    ASSERT_LT((e.pos() - p).norm(), 1e-12);
    ASSERT_LT((e.vel() - v).norm(), 1e-12);
  }
}

TEST(ComEstimator, ZeroTimeConstantPassesTheMeasurement) {
  ComEstimator e(est_settings(0.0, 0.0), 1e-3);
  e.reset(Vec3::Zero(), Vec3::Zero());
  e.update(Vec3(1.0, 2.0, 3.0), Vec3(-1.0, 0.5, 0.25), Vec3(100.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(e.pos().x(), 1.0);
  EXPECT_DOUBLE_EQ(e.vel().x(), -1.0);
  EXPECT_DOUBLE_EQ(e.vel().z(), 0.25);
}

TEST(ComEstimator, AccelerationErrorLeavesTheBiasTauTimesTheError) {
  // e_{k+1} = (1 - k)(e_k + e_a dt) has the fixed point e = e_a (1 - k) dt / k = e_a tau
  const double dt = 1e-3, tau = 0.025, ea = 0.8;
  ComEstimator e(est_settings(tau, 0.0), dt);
  e.reset(Vec3::Zero(), Vec3::Zero());
  for (int k = 0; k < 2000; ++k) e.update(Vec3::Zero(), Vec3::Zero(), Vec3(ea, 0.0, 0.0));
  EXPECT_NEAR(e.vel().x(), ea * tau, 1e-9);
  EXPECT_NEAR(e.vel().y(), 0.0, 1e-15);
}

TEST(ComEstimator, WhiteNoiseIsReducedAsTheFirstOrderFilterPredicts) {
  // exact prediction (a = 0, constant velocity), white noise of std s on the velocity: the
  // estimate's error is an AR(1) process with std s sqrt(k / (2 - k))
  const double dt = 1e-3, tau = 0.03, s = 0.05;
  ComEstimator e(est_settings(tau, 0.0), dt);
  const Vec3 v(0.5, 0.0, 0.0);
  e.reset(Vec3::Zero(), v);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, s);
  double sum2 = 0.0;
  const int N = 200000, skip = 1000;
  for (int k = 0; k < N; ++k) {
    e.update(Vec3::Zero(), v + Vec3(n(rng), n(rng), n(rng)), Vec3::Zero());
    if (k >= skip) sum2 += (e.vel() - v).squaredNorm() / 3.0;
  }
  const double sd = std::sqrt(sum2 / (N - skip)), kv = e.vel_gain();
  EXPECT_NEAR(kv, dt / (tau + dt), 1e-15);
  EXPECT_NEAR(sd, s * std::sqrt(kv / (2.0 - kv)), 0.03 * s * std::sqrt(kv / (2.0 - kv)));
  EXPECT_LT(sd, 0.2 * s);
}

TEST(ComEstimator, NonFiniteInputsKeepTheEstimateFinite) {
  ComEstimator e(est_settings(0.03, 0.03), 1e-3);
  e.reset(Vec3(0.0, 0.0, 0.8), Vec3(0.5, 0.0, 0.0));
  const double nan = std::nan("");
  e.update(Vec3(nan, 0.0, 0.8), Vec3(0.5, nan, 0.0), Vec3(nan, 0.0, 0.0));
  EXPECT_TRUE(e.pos().allFinite());
  EXPECT_TRUE(e.vel().allFinite());
  EXPECT_NEAR(e.pos().x(), 0.5e-3, 1e-15);  // the prediction (a non-finite acceleration counts as 0)
}

TEST(ComEstimator, BadSettingsNameTheField) {
  ComEstimatorSettings s;
  s.vel_time_constant_s = -0.1;
  try {
    s.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("vel_time_constant_s"), std::string::npos) << ex.what();
  }
}

// ---- FrictionObserver --------------------------------------------------------------------------

FrictionObserverSettings fo_settings() {
  FrictionObserverSettings s;
  s.enabled = true;
  s.slip_speed_mps = 0.1;
  s.slip_time_s = 0.005;  // 5 ticks at 1 kHz
  s.min_normal_force_n = 100.0;
  s.min_corner_share = 0.1;
  s.ratio_factor = 1.0;
  s.mu_min = 0.3;
  s.max_pyramid_share = 0.99;
  s.step_factor = 0.05;  // the smallest: straight to the ratio (the step cap: its own test)
  return s;
}

// the left foot loaded, 100 N per corner with tangential forces (tx, ty) fz each, its corners
// moving at speed v along x; the right foot in the air
FrictionObserverInput fo_input(double tx, double ty, double v) {
  FrictionObserverInput in;
  in.contact_scale = {1.0, 0.0};
  in.sole_contact = {true, false};
  for (int j = 0; j < 4; ++j) {
    in.force.col(j) = Vec3(tx * 100.0, ty * 100.0, 100.0);
    in.point_vel.col(j) = Vec3(v, 0.0, 0.0);
  }
  return in;
}

TEST(FrictionObserver, ASlideOfSlipTimeLowersMuToTheLargestPlannedDiamondRatio) {
  FrictionObserver o(fo_settings(), 1e-3, 1.0);
  ASSERT_EQ(o.slip_ticks(), 5);
  const FrictionObserverInput in = fo_input(0.3, -0.25, 0.2);  // |f_x| + |f_y| = 0.55 f_z
  for (int i = 0; i < 4; ++i) {
    EXPECT_FALSE(o.update(in, 1e-3 * i).changed);
    EXPECT_TRUE(o.output().sliding[0]);
    EXPECT_EQ(o.mu(), 1.0);
  }
  EXPECT_TRUE(o.update(in, 0.004).changed);
  EXPECT_DOUBLE_EQ(o.mu(), 0.55);
  EXPECT_EQ(o.output().events, 1);
  EXPECT_DOUBLE_EQ(o.output().first_event_s, 0.004);
  // the slide goes on: another 5 ticks are a second event, at the same ratio nothing changes
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(o.update(in, 0.005 + 1e-3 * i).changed);
  EXPECT_EQ(o.output().events, 2);
  EXPECT_DOUBLE_EQ(o.mu(), 0.55);
}

TEST(FrictionObserver, TheRatioFactorScalesAndMuMinBoundsTheEstimate) {
  FrictionObserverSettings s = fo_settings();
  s.ratio_factor = 0.8;
  FrictionObserver o(s, 1e-3, 1.0);
  for (int i = 0; i < 5; ++i) o.update(fo_input(0.5, 0.0, 0.2), 1e-3 * i);
  EXPECT_DOUBLE_EQ(o.mu(), 0.4);
  for (int i = 0; i < 5; ++i) o.update(fo_input(0.1, 0.1, 0.2), 0.01 + 1e-3 * i);  // 0.8 x 0.2 < mu_min
  EXPECT_DOUBLE_EQ(o.mu(), 0.3);
  // a slide at a larger ratio never raises it
  for (int i = 0; i < 5; ++i) o.update(fo_input(0.9, 0.0, 0.2), 0.02 + 1e-3 * i);
  EXPECT_DOUBLE_EQ(o.mu(), 0.3);
  o.reset();
  EXPECT_EQ(o.mu(), 1.0);
  EXPECT_EQ(o.output().events, 0);
}

TEST(FrictionObserver, NoEventWithoutALoadedSustainedSlide) {
  FrictionObserver o(fo_settings(), 1e-3, 1.0);
  for (int i = 0; i < 100; ++i) o.update(fo_input(0.5, 0.0, 0.099), 1e-3 * i);  // below slip_speed_mps
  FrictionObserverInput ramp = fo_input(0.5, 0.0, 0.5);
  ramp.contact_scale[0] = 0.99;  // not fully loaded (a ramp)
  for (int i = 0; i < 100; ++i) o.update(ramp, 0.1 + 1e-3 * i);
  FrictionObserverInput air = fo_input(0.5, 0.0, 0.5);
  air.sole_contact[0] = false;
  for (int i = 0; i < 100; ++i) o.update(air, 0.2 + 1e-3 * i);
  FrictionObserverInput light = fo_input(0.5, 0.0, 0.5);
  light.force.row(2).head<4>().setConstant(24.0);  // 96 N < min_normal_force_n
  light.force.row(0).head<4>().setConstant(12.0);
  for (int i = 0; i < 100; ++i) o.update(light, 0.3 + 1e-3 * i);
  // slides of 4 ticks with a still tick between them never add up to 5
  for (int i = 0; i < 100; ++i) o.update(fo_input(0.5, 0.0, i % 5 == 4 ? 0.0 : 0.5), 0.4 + 1e-3 * i);
  EXPECT_EQ(o.mu(), 1.0);
  EXPECT_EQ(o.output().events, 0);
  FrictionObserverSettings off = fo_settings();
  off.enabled = false;
  FrictionObserver d(off, 1e-3, 1.0);
  for (int i = 0; i < 100; ++i) d.update(fo_input(0.5, 0.0, 0.5), 1e-3 * i);
  EXPECT_EQ(d.mu(), 1.0);
}

TEST(FrictionObserver, ASpinningSoleSlidesAtItsCornersAndLightCornersGiveNoRatio) {
  FrictionObserver o(fo_settings(), 1e-3, 0.9);
  FrictionObserverInput in = fo_input(0.2, 0.0, 0.0);
  // the foot point still, the sole spinning at 2 rad/s: corners 0.1 m out move at 0.2 m/s
  const Eigen::Matrix<double, 3, 4> r = (Eigen::Matrix<double, 3, 4>() << 0.1, 0.1, -0.1, -0.1, 0.05, -0.05, 0.05,
                                         -0.05, 0.0, 0.0, 0.0, 0.0).finished();
  for (int j = 0; j < 4; ++j) in.point_vel.col(j) = Vec3(0.0, 0.0, 2.0).cross(Vec3(r.col(j)));
  // a corner with 5 % of the foot's load (below min_corner_share) and a ratio of 3 is left out
  in.force.col(3) = Vec3(0.0, 3.0 * 16.0, 16.0);
  for (int i = 0; i < 5; ++i) o.update(in, 1e-3 * i);
  EXPECT_EQ(o.output().events, 1);
  EXPECT_DOUBLE_EQ(o.mu(), 0.3);  // max(mu_min 0.3, 0.2): the loaded corners' ratio
}

TEST(FrictionObserver, ASlideAtThePyramidsEdgeIsCreepNotEvidence) {
  FrictionObserver o(fo_settings(), 1e-3, 1.0);  // max_pyramid_share 0.99 (the default)
  ASSERT_EQ(o.settings().max_pyramid_share, FrictionObserverSettings().max_pyramid_share);
  FrictionObserverInput edge = fo_input(0.4, 0.4, 0.3);  // 0.8: on the pyramid 0.8 x 1 the WBC planned in
  edge.pyramid_mu = 0.8;
  for (int i = 0; i < 10; ++i) o.update(edge, 1e-3 * i);
  EXPECT_EQ(o.mu(), 1.0);
  EXPECT_EQ(o.output().events, 0);
  EXPECT_EQ(o.output().ignored, 2);
  FrictionObserverInput inside = fo_input(0.4, 0.38, 0.3);  // 0.78 < 0.99 x 0.8
  inside.pyramid_mu = 0.8;
  for (int i = 0; i < 5; ++i) o.update(inside, 0.01 + 1e-3 * i);
  EXPECT_DOUBLE_EQ(o.mu(), 0.78);
  EXPECT_DOUBLE_EQ(o.output().first_ratio, 0.78);
  EXPECT_EQ(o.output().events, 1);
}

TEST(FrictionObserver, OneEventLowersTheEstimateByAtMostTheStepFactor) {
  FrictionObserverSettings s = fo_settings();
  s.step_factor = 0.85;
  FrictionObserver o(s, 1e-3, 1.0);
  for (int e = 1; e <= 4; ++e) {  // slides at ratio 0.35: 1 -> 0.85 -> 0.7225 -> 0.614125 -> 0.52200625
    for (int i = 0; i < 5; ++i) o.update(fo_input(0.35, 0.0, 0.2), 0.01 * e + 1e-3 * i);
    EXPECT_DOUBLE_EQ(o.mu(), std::pow(0.85, e)) << e;
  }
  for (int i = 0; i < 5; ++i) o.update(fo_input(0.35, 0.0, 0.2), 0.1 + 1e-3 * i);
  EXPECT_DOUBLE_EQ(o.mu(), 0.85 * std::pow(0.85, 4));  // 0.4437 > mu_min 0.3 and > the ratio 0.35
  for (int i = 0; i < 5; ++i) o.update(fo_input(0.5, 0.0, 0.2), 0.2 + 1e-3 * i);  // a ratio above mu: no change
  EXPECT_DOUBLE_EQ(o.mu(), 0.85 * std::pow(0.85, 4));
  EXPECT_EQ(o.output().events, 6);
}

TEST(FrictionObserver, BadSettingsNameTheField) {
  FrictionObserverSettings s = fo_settings();
  s.ratio_factor = 0.0;
  try {
    s.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("ratio_factor"), std::string::npos) << ex.what();
  }
  EXPECT_THROW(FrictionObserver(fo_settings(), 1e-3, 0.0), std::invalid_argument);
}

// ---- Quintic -------------------------------------------------------------------------------

TEST(Quintic, MeetsItsSixBoundaryConditions) {
  const double T = 0.37;
  const Quintic q = Quintic::through(0.3, -1.2, 4.0, -0.7, 0.5, -2.5, T);
  double p, v, a;
  q.eval(0.0, p, v, a);
  EXPECT_NEAR(p, 0.3, 1e-14);
  EXPECT_NEAR(v, -1.2, 1e-14);
  EXPECT_NEAR(a, 4.0, 1e-14);
  q.eval(T, p, v, a);
  EXPECT_NEAR(p, -0.7, 1e-12);
  EXPECT_NEAR(v, 0.5, 1e-11);
  EXPECT_NEAR(a, -2.5, 1e-10);
  // velocity and acceleration are the derivatives of the position (central differences)
  const double h = 1e-6;
  for (double s = 0.02; s < T; s += 0.05) {
    double pm, vm, am, pp, vp, ap;
    q.eval(s - h, pm, vm, am);
    q.eval(s + h, pp, vp, ap);
    q.eval(s, p, v, a);
    EXPECT_NEAR((pp - pm) / (2 * h), v, 1e-7);
    EXPECT_NEAR((vp - vm) / (2 * h), a, 1e-5);
  }
}

// ---- ContactSwitch ---------------------------------------------------------------------------

ContactSettings contact_settings(bool early = true) {
  ContactSettings s;
  s.early_touchdown = early;
  s.early_fraction = 0.5;
  s.late_timeout_s = 0.05;
  return s;
}

TEST(ContactSwitch, LiftOffContactIgnoredThenEarlyTouchdown) {
  ContactSwitch sw(contact_settings(), 0.001);
  sw.lift(1.0, 0.4);
  EXPECT_FALSE(sw.step(1.1, false, true)) << "contact in the lifting half must not count";
  EXPECT_TRUE(sw.step(1.3, false, true));
  EXPECT_EQ(sw.stats().early, 1);
  EXPECT_EQ(sw.stats().late, 0);
  EXPECT_EQ(sw.stats().forced, 0);
  EXPECT_NEAR(sw.stats().offset_sum_s, -0.1, 1e-12);
}

TEST(ContactSwitch, LateTouchdownWithinTimeout) {
  ContactSwitch sw(contact_settings(), 0.001);
  sw.lift(0.0, 0.4);
  EXPECT_FALSE(sw.step(0.42, true, false));
  EXPECT_TRUE(sw.step(0.43, true, true));
  EXPECT_EQ(sw.stats().late, 1);
  EXPECT_NEAR(sw.stats().offset_max_s, 0.03, 1e-12);
}

TEST(ContactSwitch, TimeoutForcesStance) {
  ContactSwitch sw(contact_settings(), 0.001);
  sw.lift(0.0, 0.4);
  EXPECT_FALSE(sw.step(0.449, true, false));
  EXPECT_TRUE(sw.step(0.45, true, false));
  EXPECT_EQ(sw.stats().forced, 1);
}

TEST(ContactSwitch, WithoutEarlyTouchdownWaitsForThePlan) {
  ContactSwitch sw(contact_settings(false), 0.001);
  sw.lift(0.0, 0.4);
  EXPECT_FALSE(sw.step(0.35, false, true));
  EXPECT_TRUE(sw.step(0.4, true, true));
}

TEST(ContactSwitch, Progress) {
  ContactSwitch sw(contact_settings(), 0.001);
  sw.lift(2.0, 0.5);
  EXPECT_NEAR(sw.progress(2.25), 0.5, 1e-12);
  EXPECT_EQ(sw.progress(3.0), 1.0);
  EXPECT_EQ(sw.progress(1.0), 0.0);
}

TEST(ContactSwitch, UnloadStartsSoThatTheRampsLastStepIsTheTakeOffTick) {
  ContactSettings s = contact_settings();
  s.unload_lead_s = 0.03;
  ContactSwitch sw(s, 0.001);
  sw.reset_stance();
  const double t_lift = 1.0;  // the tick of lift(); ramp steps at 0.971, 0.972, ..., 1.000: 30
  EXPECT_FALSE(sw.begin_unload(0.970, t_lift));
  EXPECT_FALSE(sw.unloading());
  EXPECT_TRUE(sw.begin_unload(0.971, t_lift));
  EXPECT_TRUE(sw.unloading());
  EXPECT_TRUE(sw.stance()) << "an unloading foot is still in stance";
  EXPECT_FALSE(sw.begin_unload(0.972, t_lift)) << "true once per stance";
  sw.lift(t_lift, 0.69);
  EXPECT_FALSE(sw.unloading());
  EXPECT_FALSE(sw.begin_unload(1.5, 1.5)) << "a swing foot is not unloaded";
  s.unload_lead_s = 0.0;
  ContactSwitch off(s, 0.001);
  off.reset_stance();
  EXPECT_FALSE(off.begin_unload(1.0, 1.0)) << "lead 0: the ramp starts at lift()";
}

TEST(ContactSwitch, BadSettingsNameTheField) {
  ContactSettings s;
  s.early_fraction = 2.0;
  try {
    s.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("early_fraction"), std::string::npos);
  }
}

// ---- SwingReference --------------------------------------------------------------------------

constexpr double kDt = 0.001;
constexpr double kZLand = -0.0005, kZApex = kZLand + 0.1;

SwingSettings swing_settings(SwingXy mode, double lead, double v_land) {
  SwingSettings s;
  s.swing_xy = mode;
  s.swing_xy_lead_s = lead;
  s.landing_velocity_mps = v_land;
  s.lift_velocity_mps = 0.0;  // each profile on its own
  return s;
}

/// The z reference of the landing profile alone (x, y mode: planner) at tick time t.
Vec3 landing(SwingReference& ref, const ContactSwitch& sw, double t) {
  planner::PlannerOutput plan;
  Measurement meas(3, 0);
  Vec3 p(0.0, 0.0, -1.0), v = Vec3::Zero(), a = Vec3::Zero();  // z = -1: untouched
  ref.update(t, sw, plan, meas, p, v, a);
  return Vec3(p.z(), v.z(), a.z());
}

class LandingProfile : public ::testing::TestWithParam<double> {};

TEST_P(LandingProfile, ReachesTheFloorAtThePlanWithItsSpeed) {
  const double v = GetParam();
  const SwingSettings s = swing_settings(SwingXy::kPlanner, 0.0, v);
  SwingReference ref(s, 1, kDt, kZLand, kZApex);
  ContactSwitch sw(contact_settings(), kDt);
  sw.lift(0.0, 0.69);
  const double H = 0.5 * sw.swing_time();
  const double te_land = sw.planned_touchdown_time();  // the tick whose reference time is the landing
  EXPECT_EQ(landing(ref, sw, te_land - H - 0.01)[0], -1.0) << "the ascending half is the planner's";
  const Vec3 z0 = landing(ref, sw, te_land - H + 1e-9);
  EXPECT_NEAR(z0[0], kZApex, 1e-6);
  EXPECT_NEAR(z0[1], 0.0, 1e-6);
  EXPECT_NEAR(z0[2], 0.0, 1e-6);
  const Vec3 z1 = landing(ref, sw, te_land);
  EXPECT_NEAR(z1[0], kZLand, 1e-12);
  EXPECT_NEAR(z1[1], -v, 1e-12);
  EXPECT_NEAR(z1[2], 0.0, 1e-9);
  const double h = 1e-6;
  for (double t = te_land - H + 1e-3; t < te_land - 1e-3; t += 0.01) {
    const Vec3 z = landing(ref, sw, t);
    EXPECT_GT(z[0], kZLand) << "the reference dips below the floor before touch-down, t = " << t;
    const Vec3 zm = landing(ref, sw, t - h), zp = landing(ref, sw, t + h);
    EXPECT_NEAR((zp[0] - zm[0]) / (2 * h), z[1], 1e-6);
    EXPECT_NEAR((zp[1] - zm[1]) / (2 * h), z[2], 1e-4);
  }
  // 20 ms before the landing the foot is still about v * 20 ms above the floor
  EXPECT_GT(landing(ref, sw, te_land - 0.02)[0] - kZLand, 0.8 * v * 0.02);
  // a late foot keeps descending at max(late_descent, landing velocity), no velocity jump
  const Vec3 zl = landing(ref, sw, te_land + 0.01);
  EXPECT_NEAR(zl[1], -std::max(s.late_descent_mps, v), 1e-12);
  EXPECT_NEAR(zl[0], kZLand - std::max(s.late_descent_mps, v) * 0.01, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Speeds, LandingProfile, ::testing::Values(0.3, 0.8));

class LiftProfile : public ::testing::TestWithParam<double> {};

TEST_P(LiftProfile, LeavesTheFloorWithItsSpeedAndEndsAtRestAtTheApex) {
  const double v = GetParam();
  SwingSettings s = swing_settings(SwingXy::kPlanner, 0.0, 0.0);
  s.lift_velocity_mps = v;
  SwingReference ref(s, 1, kDt, kZLand, kZApex);
  ContactSwitch sw(contact_settings(), kDt);
  const double t_lo = 2.0;
  sw.lift(t_lo, 0.69);
  const double H = 0.5 * sw.swing_time();
  // landing() hands in the planner's z = -1 at rest: what comes back is -1 + the lift offset
  const Vec3 z0 = landing(ref, sw, t_lo);
  EXPECT_NEAR(z0[0], -1.0, 1e-15) << "the offset starts at the planner's position";
  EXPECT_NEAR(z0[1], v, 1e-12) << "with the lift-off speed";
  EXPECT_NEAR(z0[2], 0.0, 1e-9);
  const Vec3 zH = landing(ref, sw, t_lo + H - 1e-9);
  EXPECT_NEAR(zH[0], -1.0, 1e-9) << "the apex is the planner's";
  EXPECT_NEAR(zH[1], 0.0, 1e-7);
  EXPECT_NEAR(zH[2], 0.0, 1e-5);
  EXPECT_EQ(landing(ref, sw, t_lo + H + 0.01)[0], -1.0) << "the descending half is untouched";
  EXPECT_EQ(landing(ref, sw, t_lo - 0.001)[0], -1.0) << "nothing before the take-off tick";
  const double h = 1e-6;
  for (double t = t_lo + 1e-3; t < t_lo + H - 1e-3; t += 0.01) {
    const Vec3 z = landing(ref, sw, t);
    // b(x) = x (1 - x)^3 (1 + 3 x) >= 0: the foot is never sent below the planner's reference
    const double x = (t - t_lo) / H;
    EXPECT_NEAR(z[0] + 1.0, v * H * x * std::pow(1.0 - x, 3) * (1.0 + 3.0 * x), 1e-12) << t;
    EXPECT_GE(z[0], -1.0);
    const Vec3 zm = landing(ref, sw, t - h), zp = landing(ref, sw, t + h);
    EXPECT_NEAR((zp[0] - zm[0]) / (2 * h), z[1], 1e-6);
    EXPECT_NEAR((zp[1] - zm[1]) / (2 * h), z[2], 1e-4);
  }
  // 20 ms after the take-off the reference is about v * 20 ms above the planner's
  EXPECT_GT(landing(ref, sw, t_lo + 0.02)[0] + 1.0, 0.9 * v * 0.02);
}

INSTANTIATE_TEST_SUITE_P(Speeds, LiftProfile, ::testing::Values(0.05, 0.5));

/// A smooth made-up planner reference (x, y) at reference time te, and its derivatives.
void planner_ref(double te, Vec3& p, Vec3& v, Vec3& a) {
  const double w[2] = {3.0, 5.0};
  p = Vec3(0.2 + 0.4 * te + 0.01 * std::sin(w[0] * te), 0.1 + 0.01 * std::sin(w[1] * te), 0.05);
  v = Vec3(0.4 + 0.01 * w[0] * std::cos(w[0] * te), 0.01 * w[1] * std::cos(w[1] * te), 0.0);
  a = Vec3(-0.01 * w[0] * w[0] * std::sin(w[0] * te), -0.01 * w[1] * w[1] * std::sin(w[1] * te), 0.0);
}

/// The right foot (index 1) measured at p_m moving at v_m: J_feet rows 6..7 = [I 0], qvel = [v_m, 0].
Measurement measured_right_foot(const Vec2& p_m, const Vec2& v_m) {
  Measurement meas(3, 0);
  meas.foot_pos.row(1).head<2>() = p_m.transpose();
  meas.J_feet.setZero();
  meas.J_feet.block<2, 2>(6, 0).setIdentity();
  meas.qvel << v_m, 0.0;
  return meas;
}

struct Xy {
  Vec2 p, v, a;
};

Xy swing_xy(SwingReference& ref, const ContactSwitch& sw, const planner::PlannerOutput& plan,
            const Measurement& meas, double t, bool with_planner = true) {
  Vec3 p = Vec3::Zero(), v = Vec3::Zero(), a = Vec3::Zero();
  if (with_planner) planner_ref(t + kDt, p, v, a);
  ref.update(t, sw, plan, meas, p, v, a);
  return {p.head<2>(), v.head<2>(), a.head<2>()};
}

class Blend : public ::testing::TestWithParam<double> {};

TEST_P(Blend, StartsAtTheMeasuredFootAndReturnsToThePlanner) {
  const double lead = GetParam();
  SwingReference ref(swing_settings(SwingXy::kBlend, lead, 0.0), 1, kDt, kZLand, kZApex);
  ContactSwitch sw(contact_settings(), kDt);
  sw.lift(0.0, 0.69);
  planner::PlannerOutput plan;
  plan.foot_contact = {false, false};
  const Vec2 p_m(0.1, 0.08), v_m(-0.27, 0.05);
  Measurement meas = measured_right_foot(p_m, v_m);
  Vec3 pr, vr, ar;
  for (double t : {0.0, 0.1, 0.189}) {  // untouched before the other foot's planned contact
    const Xy r = swing_xy(ref, sw, plan, meas, t);
    planner_ref(t + kDt, pr, vr, ar);
    EXPECT_EQ(r.p, pr.head<2>());
    EXPECT_EQ(r.v, vr.head<2>());
  }
  plan.foot_contact = {true, false};  // the left foot's planned contact begins
  const double t_r = 0.19;
  const Xy r0 = swing_xy(ref, sw, plan, meas, t_r);
  planner_ref(t_r + kDt, pr, vr, ar);
  EXPECT_LT((r0.p - p_m).norm(), 1e-15);
  EXPECT_LT((r0.v - v_m).norm(), 1e-15);
  EXPECT_LT((r0.a - ar.head<2>()).norm(), 1e-15);  // offset acceleration 0
  meas = measured_right_foot(Vec2::Zero(), Vec2::Zero());  // later measurements are not read
  const double t_end = sw.planned_touchdown_time() - lead;
  for (double t : {t_end, t_end + 0.003, sw.planned_touchdown_time() - 1e-9}) {
    const Xy r = swing_xy(ref, sw, plan, meas, t);
    planner_ref(t + kDt, pr, vr, ar);
    EXPECT_LT((r.p - pr.head<2>()).norm(), 1e-12);
    EXPECT_LT((r.v - vr.head<2>()).norm(), 1e-12);
  }
  auto offset = [&](double t) {
    const Xy r = swing_xy(ref, sw, plan, meas, t);
    Vec3 p, v, a;
    planner_ref(t + kDt, p, v, a);
    return Xy{r.p - p.head<2>(), r.v - v.head<2>(), r.a - a.head<2>()};
  };
  const double h = 1e-6;
  for (int i = 0; i < 9; ++i) {  // the offset is C2: central differences against its derivatives
    const double t = t_r + 0.01 + i * (t_end - t_r - 0.02) / 8.0;
    const Xy d0 = offset(t), dm = offset(t - h), dp = offset(t + h);
    EXPECT_LT(((dp.p - dm.p) / (2 * h) - d0.v).norm(), 1e-6);
    EXPECT_LT(((dp.v - dm.v) / (2 * h) - d0.a).norm(), 1e-4);
  }
  EXPECT_LT(offset(0.5 * (t_r + t_end)).p.norm(), offset(t_r).p.norm()) << "the offset decays";
}

INSTANTIATE_TEST_SUITE_P(Leads, Blend, ::testing::Values(0.0, 0.19));

TEST(Rebase, ReplansOneQuinticToTheTarget) {
  // with a fixed target the tick-by-tick re-planning from its own state is one quintic from the
  // measured state (at t_r) to the target at rest at t_td - lead (solved here from its six
  // boundary conditions), then the target at rest
  const double lead = 0.05;
  SwingReference ref(swing_settings(SwingXy::kRebase, lead, 0.0), 1, kDt, kZLand, kZApex);
  ContactSwitch sw(contact_settings(), kDt);
  sw.lift(0.0, 0.69);
  planner::PlannerOutput plan;
  plan.foot_contact = {true, false};
  plan.stance_foot = planner::Foot::kLeft;  // phase 1's stance foot is the left: the right goes to footstep 2
  const Vec2 tgt(0.62, -0.09);
  plan.footstep_target.col(1) = tgt;
  const Vec2 p_m(0.1, 0.08), v_m(-0.27, 0.05);
  const Measurement meas = measured_right_foot(p_m, v_m);
  const double t_r = 0.19;
  const double T = sw.planned_touchdown_time() - lead - t_r + kDt;
  auto row = [](double s, int d) {
    Eigen::Matrix<double, 1, 6> r = Eigen::Matrix<double, 1, 6>::Zero();
    for (int k = d; k < 6; ++k) {
      double f = 1.0;
      for (int j = 0; j < d; ++j) f *= (k - j);
      r[k] = f * std::pow(s, k - d);
    }
    return r;
  };
  Eigen::Matrix<double, 6, 6> A;
  A << row(0, 0), row(0, 1), row(0, 2), row(T, 0), row(T, 1), row(T, 2);
  Eigen::Matrix<double, 6, 2> B;
  B << p_m.transpose(), v_m.transpose(), 0, 0, tgt.transpose(), 0, 0, 0, 0;
  const Eigen::Matrix<double, 6, 2> C = A.lu().solve(B);
  const int n = static_cast<int>(std::lround((sw.planned_touchdown_time() - t_r) / kDt)) + 3;
  for (int j = 0; j < n; ++j) {
    const double t = t_r + j * kDt;
    const Xy r = swing_xy(ref, sw, plan, meas, t, false);
    const double s = t + kDt - t_r;
    if (s < T - 1e-9) {
      EXPECT_LT((r.p.transpose() - row(s, 0) * C).norm(), 1e-9) << j;
      EXPECT_LT((r.v.transpose() - row(s, 1) * C).norm(), 1e-8) << j;
      EXPECT_LT((r.a.transpose() - row(s, 2) * C).norm(), 1e-6) << j;
    } else {
      EXPECT_EQ(r.p, tgt);
      EXPECT_EQ(r.v, Vec2::Zero());
      EXPECT_EQ(r.a, Vec2::Zero());
    }
  }
}

// ---- RunningController ----------------------------------------------------------------------

/// A synthetic robot (Kangaroo's sizes, random well-conditioned dynamics) tracking the planner
/// ideally: n ticks, returns every tick's torques.
Eigen::MatrixXd ideal_run(RunningController& ctrl, int n) {
  Measurement meas = test::synthetic_measurement();
  Eigen::MatrixXd tau(n, 12);
  for (int k = 0; k < n; ++k) {
    ctrl.step(meas);
    tau.row(k) = ctrl.command().tau.transpose();
    meas.com_pos = ctrl.plan().com_pos;
    meas.com_vel = ctrl.plan().com_vel;
    meas.sole_contact = ctrl.plan().foot_contact;
  }
  return tau;
}

planner::PlannerParams chapter7_params() {
  planner::PlannerParams p;
  p.footstep_mode = planner::FootstepMode::kOptimal;
  p.stance_time_s = 0.31;
  p.flight_time_s = 0.19;
  p.z_td_des_m = 0.76;
  return p;
}

TEST(RunningController, ResetRepeatsTheRunAndUndoesThePlannerSwitch) {
  ControllerSettings cs;
  cs.planner_switch.enabled = true;
  cs.planner_switch.after_s = 0.6;
  RunningController ctrl(wbc::test::kangaroo_like_model(), chapter7_params(), wbc::WbcSettings(), cs);
  const Eigen::MatrixXd a = ideal_run(ctrl, 1500);
  ASSERT_FALSE(std::isnan(ctrl.planner_switch_time())) << "the first run switched planners";
  EXPECT_FALSE(ctrl.planner().params().cop_adaptation);
  ctrl.reset();
  EXPECT_TRUE(std::isnan(ctrl.planner_switch_time()));
  EXPECT_TRUE(ctrl.planner().params().cop_adaptation) << "the first planner again";
  EXPECT_EQ(ctrl.contact_switch(0).stats().count, 0);
  const Eigen::MatrixXd b = ideal_run(ctrl, 1500);
  // the same run again: to the QP's tolerance, not bit for bit, because the planner's footstep QP
  // keeps its warm start across a reset (a different start of the same strictly convex QP) and
  // 1500 ticks of ideal tracking feed its round-off back (observed 2e-8 N m)
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-6) << "a reset controller repeats its run";
  EXPECT_FALSE(std::isnan(ctrl.planner_switch_time())) << "and switches again";
}

TEST(RunningController, LiftOffAtThePlannedTakeOffAndSwingWeightFromTheSwitch) {
  RunningController ctrl(wbc::test::kangaroo_like_model(), chapter7_params(), wbc::WbcSettings(), ControllerSettings());
  ideal_run(ctrl, 1);
  // tick 0: the planner starts at the left touch-down with the right foot lifting (planned swing
  // T_s + T_f), the left foot stays in stance
  EXPECT_TRUE(ctrl.contact_switch(0).stance());
  EXPECT_FALSE(ctrl.contact_switch(1).stance());
  EXPECT_NEAR(ctrl.contact_switch(1).swing_time(), 0.31 + 0.19, 1e-12);
  EXPECT_EQ(ctrl.wbc().foot_mode(wbc::Foot::kRight), wbc::FootMode::kSwing);
  EXPECT_EQ(ctrl.wbc().foot_mode(wbc::Foot::kLeft), wbc::FootMode::kStance);
}

TEST(GaitSchedule, ValidateNamesTheProblem) {
  auto expect_throw = [](const GaitSchedule& g, const std::string& what) {
    try {
      g.validate();
      ADD_FAILURE() << "no exception for " << what;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  GaitSchedule g;
  g.validate();  // empty: fine
  g.add({0.5, GaitKind::kRunning, Vec3(0.5, 0, 0)});
  expect_throw(g, "t_s = 0");
  g = GaitSchedule();
  g.add({0.0, GaitKind::kWalking, Vec3(0.4, 0, 0)});
  g.add({0.0, GaitKind::kRunning, Vec3(1.0, 0, 0)});
  expect_throw(g, "increase");
  g = GaitSchedule();
  g.add({0.0, GaitKind::kHopping, Vec3(0.3, 0, 0)});
  g.add({2.0, GaitKind::kRunning, Vec3(0.3, 0, 0)});
  expect_throw(g, "hopping cannot be mixed");
  g = GaitSchedule();
  g.add({0.0, GaitKind::kWalking, Vec3(0.4, 0, 0)});
  g.add({2.0, GaitKind::kStanding, Vec3::Zero()});
  g.add({3.0, GaitKind::kWalking, Vec3(0.4, 0, 0)});
  expect_throw(g, "standing ends the schedule");
  g = GaitSchedule();
  g.add({0.0, GaitKind::kRunning, Vec3(NAN, 0, 0)});
  expect_throw(g, "v_ref must be finite");
  g = GaitSchedule();
  g.acc_mps2 = -1.0;
  expect_throw(g, "acc_mps2");
  g = GaitSchedule();
  for (int i = 0; i < kMaxGaitSegments; ++i) EXPECT_TRUE(g.add({0.1 * i, GaitKind::kRunning, Vec3::Zero()}));
  EXPECT_FALSE(g.add({9.0, GaitKind::kRunning, Vec3::Zero()})) << "fixed capacity";
  EXPECT_EQ(g.active(0.05), 0);
  EXPECT_EQ(g.active(0.1), 1);
  EXPECT_EQ(g.active(10.0), kMaxGaitSegments - 1);
}

TEST(RunningController, ScheduleRampsTheCommandedSpeedAtItsRateLimit) {
  // from a standstill the commanded speed starts at zero and rises by acc dt per tick to the
  // segment's speed; a later segment's speed is approached the same way
  ControllerSettings cs;
  cs.schedule.acc_mps2 = 0.8;
  cs.schedule.add({0.0, GaitKind::kRunning, Vec3(0.5, 0.0, 0.0)});
  cs.schedule.add({1.0, GaitKind::kRunning, Vec3(0.3, 0.2, 0.0)});
  RunningController ctrl(wbc::test::kangaroo_like_model(), chapter7_params(), wbc::WbcSettings(), cs);
  Measurement meas = test::synthetic_measurement();
  const double dt = ctrl.dt();
  Vec3 prev = Vec3::Zero();
  for (int k = 0; k < 1600; ++k) {
    ctrl.step(meas);
    meas.com_pos = ctrl.plan().com_pos;
    meas.com_vel = ctrl.plan().com_vel;
    meas.sole_contact = ctrl.plan().foot_contact;
    const Vec3 v = ctrl.reference().v_cmd;
    const double t = k * dt;
    const Vec3 target = t < 1.0 - 1e-9 ? Vec3(0.5, 0.0, 0.0) : Vec3(0.3, 0.2, 0.0);
    const double dist_prev = (target - prev).norm();
    // each tick moves straight towards the target by min(acc dt, remaining distance)
    EXPECT_NEAR((target - v).norm(), std::max(0.0, dist_prev - 0.8 * dt), 1e-12) << "tick " << k;
    EXPECT_DOUBLE_EQ(ctrl.planner().params().v_ref.x(), v.x()) << "the planner runs at the command";
    EXPECT_EQ(ctrl.gait(), GaitKind::kRunning);
    prev = v;
  }
  EXPECT_NEAR((prev - Vec3(0.3, 0.2, 0.0)).norm(), 0.0, 1e-12) << "reached by t = 1.6 s";
}

TEST(RunningController, HoppingStartsInDoubleStanceAndBothFeetSwingOneFlight) {
  ControllerSettings cs;
  cs.schedule.add({0.0, GaitKind::kHopping, Vec3(0.3, 0.0, 0.0)});
  RunningController ctrl(wbc::test::kangaroo_like_model(), chapter7_params(), wbc::WbcSettings(), cs);
  EXPECT_EQ(ctrl.planner().params().gait, planner::Gait::kHopping) << "the schedule's first gait decides";
  Measurement meas = test::synthetic_measurement();
  bool lifted = false;
  for (int k = 0; k < 400 && !lifted; ++k) {
    ctrl.step(meas);
    meas.com_pos = ctrl.plan().com_pos;
    meas.com_vel = ctrl.plan().com_vel;
    meas.sole_contact = ctrl.plan().foot_contact;
    EXPECT_EQ(ctrl.gait(), GaitKind::kHopping);
    EXPECT_EQ(ctrl.contact_switch(0).stance(), ctrl.contact_switch(1).stance()) << "the feet move together";
    if (!ctrl.contact_switch(0).stance()) {
      lifted = true;
      // both lift at the planned take-off (end of the first stance) and land one flight later
      EXPECT_NEAR(ctrl.contact_switch(0).swing_time(), 0.19, 1e-12);
      EXPECT_NEAR(ctrl.contact_switch(1).swing_time(), 0.19, 1e-12);
      EXPECT_NEAR(ctrl.contact_switch(0).lift_off_time(), 0.31 - 0.001, 0.0015);
    }
  }
  EXPECT_TRUE(lifted);
}

/// Ideal tracking of whatever gait is active (the reference at t + dt is the next measured state)
/// for n ticks; records the CoM reference, the gait and the walking planner's standing flag.
struct GaitRun {
  std::vector<Vec3> pos, vel;
  std::vector<GaitKind> gait;
  bool standing = false;
};
GaitRun ideal_gait_run(RunningController& ctrl, int n) {
  Measurement meas = test::synthetic_measurement();
  GaitRun r;
  for (int k = 0; k < n; ++k) {
    ctrl.step(meas);
    const GaitReference& ref = ctrl.reference();
    EXPECT_EQ(ctrl.command().planner_status, planner::PlannerStatus::kOk) << "tick " << k;
    meas.com_pos = ref.com_pos;
    meas.com_vel = ref.com_vel;
    meas.sole_contact = ref.foot_contact;
    for (int f = 0; f < 2; ++f) meas.foot_pos.row(f) = ref.foot_pos[static_cast<std::size_t>(f)].transpose();
    r.pos.push_back(ref.com_pos);
    r.vel.push_back(ref.com_vel);
    r.gait.push_back(ctrl.gait());
    if (ctrl.walking_planner()) r.standing = ctrl.walking_planner()->output().standing;
  }
  return r;
}

/// Per tick of an ideal run: the left foot's contact scale after the step, and whether its
/// contact switch is in stance.
struct LeftRamp {
  std::vector<double> scale;
  std::vector<bool> stance;
  std::vector<double> fz;  ///< the WBC's summed normal force on the left corners
};

LeftRamp left_ramp(double unload_lead_s, int n) {
  ControllerSettings cs;
  cs.contact.unload_lead_s = unload_lead_s;
  RunningController ctrl(wbc::test::kangaroo_like_model(), chapter7_params(), wbc::WbcSettings(), cs);
  Measurement meas = test::synthetic_measurement();
  LeftRamp r;
  for (int k = 0; k < n; ++k) {
    ctrl.step(meas);
    r.scale.push_back(ctrl.wbc().contact_scale(wbc::Foot::kLeft));
    r.stance.push_back(ctrl.contact_switch(0).stance());
    double fz = 0.0;
    for (int j = 0; j < 4; ++j) fz += ctrl.wbc().contact_forces()(3 * j + 2);
    r.fz.push_back(fz);
    meas.com_pos = ctrl.plan().com_pos;
    meas.com_vel = ctrl.plan().com_vel;
    meas.sole_contact = ctrl.plan().foot_contact;
  }
  return r;
}

/// The CoM reference is continuous at every change of gait: the position moves by its velocity
/// over the tick within 1 mm, the velocity jumps by less than 0.05 m/s (issue: every gait).
void expect_continuous_at_switches(const GaitRun& r, double dt, int expected_switches) {
  int switches = 0;
  for (std::size_t k = 1; k < r.gait.size(); ++k) {
    if (r.gait[k] == r.gait[k - 1]) continue;
    ++switches;
    const Vec3 dp = r.pos[k] - r.pos[k - 1] - 0.5 * dt * (r.vel[k] + r.vel[k - 1]);
    EXPECT_LT(dp.norm(), 1e-3) << "position jump at tick " << k;
    EXPECT_LT((r.vel[k] - r.vel[k - 1]).norm(), 0.05) << "velocity jump at tick " << k;
  }
  EXPECT_EQ(switches, expected_switches);
}

TEST(RunningController, WalkToRunHandsOverAtALeftSingleSupportContinuously) {
  ControllerSettings cs;
  cs.schedule.acc_mps2 = 0.5;
  cs.schedule.add({0.0, GaitKind::kWalking, Vec3(0.4, 0.0, 0.0)});
  cs.schedule.add({4.0, GaitKind::kRunning, Vec3(1.0, 0.0, 0.0)});
  RunningController ctrl(wbc::test::kangaroo_like_model(), chapter7_params(), wbc::WbcSettings(), cs);
  ASSERT_NE(ctrl.walking_planner(), nullptr);
  const GaitRun r = ideal_gait_run(ctrl, 7000);
  EXPECT_EQ(r.gait.front(), GaitKind::kWalking);
  EXPECT_EQ(r.gait.back(), GaitKind::kRunning);
  const double ts = ctrl.gait_switch_time();
  EXPECT_GE(ts, 4.0) << "the hand-over waits for the segment";
  EXPECT_LT(ts, 4.0 + 0.4 + 0.1 + 0.4 + 0.1) << "and takes the next left single support";
  expect_continuous_at_switches(r, ctrl.dt(), 1);
  // the running planner took over at the walking speed and ramps on to 1.0 m/s
  EXPECT_NEAR(ctrl.reference().v_cmd.x(), 1.0, 1e-12);
  EXPECT_GT(r.vel.back().x(), 0.7);
}

TEST(RunningController, RunToWalkToStandEndsStandingContinuously) {
  ControllerSettings cs;
  cs.schedule.acc_mps2 = 0.5;
  cs.schedule.add({0.0, GaitKind::kRunning, Vec3(0.8, 0.0, 0.0)});
  cs.schedule.add({3.0, GaitKind::kWalking, Vec3(0.3, 0.0, 0.0)});
  cs.schedule.add({6.0, GaitKind::kStanding, Vec3::Zero()});
  RunningController ctrl(wbc::test::kangaroo_like_model(), chapter7_params(), wbc::WbcSettings(), cs);
  const GaitRun r = ideal_gait_run(ctrl, 10000);
  EXPECT_EQ(r.gait.back(), GaitKind::kStanding);
  expect_continuous_at_switches(r, ctrl.dt(), 2);
  EXPECT_TRUE(r.standing) << "the walking planner came to a stand";
  EXPECT_LT(r.vel.back().head<2>().norm(), 0.01);
  EXPECT_TRUE(ctrl.contact_switch(0).stance() && ctrl.contact_switch(1).stance()) << "both feet down";
}

int first_lift(const LeftRamp& r) {
  for (std::size_t k = 1; k < r.stance.size(); ++k)
    if (r.stance[k - 1] && !r.stance[k]) return static_cast<int>(k);
  return -1;
}

TEST(RunningController, ContactRampEndsAtThePlannedTakeOffTick) {
  // the left foot, in stance from the start (the planner's left touch-down, t_p = T_f), takes off
  // at the end of its stance: T_s = 0.31 s after the start, tick 309 (its plan at t + dt is flight)
  const double ramp = wbc::WbcSettings().ramp_time;  // 0.03 s: 30 steps of 1/30
  const LeftRamp on = left_ramp(ramp, 400), off = left_ramp(0.0, 400);
  const int k_lo = first_lift(on);
  ASSERT_GT(k_lo, 30);
  EXPECT_EQ(k_lo, first_lift(off)) << "the take-off tick does not move";
  EXPECT_EQ(k_lo, 309);
  EXPECT_EQ(on.scale[k_lo - 30], 1.0) << "full contact before the ramp";
  EXPECT_NEAR(on.scale[k_lo - 29], 29.0 / 30.0, 1e-12) << "the ramp's first step, 30 ticks before";
  EXPECT_GT(on.scale[k_lo - 1], 0.0);
  EXPECT_EQ(on.scale[k_lo], 0.0) << "exactly 0 at the take-off tick: the foot's forces leave the QP";
  EXPECT_EQ(on.fz[k_lo], 0.0);
  // lead 0: the ramp starts at the take-off tick (the behaviour before) and ends 29 ticks later
  EXPECT_EQ(off.scale[k_lo - 1], 1.0);
  EXPECT_NEAR(off.scale[k_lo], 29.0 / 30.0, 1e-12);
  EXPECT_EQ(off.scale[k_lo + 29], 0.0);
  // a half lead: half-way down at the take-off
  const LeftRamp half = left_ramp(0.5 * ramp, 400);
  EXPECT_NEAR(half.scale[k_lo], 0.5, 1e-12);
}

// ---- the push state (PushGateSettings) ----------------------------------------------------------

struct GateRun {
  std::vector<double> dv;
  std::vector<bool> lat, push;
};

/// The ideal run of ideal_run() with the lateral recovery on and the measured lateral CoM velocity
/// kicked by kick_mps at tick kick_tick (a sideways push the WBC's forces do not explain). The
/// prediction is the reference acceleration (use_wbc_forces off: the synthetic robot's random
/// dynamics are not the planner's point mass).
GateRun gate_run(const PushGateSettings& g, double kick_mps, int kick_tick, int n) {
  ControllerSettings cs;
  cs.com_estimator.use_wbc_forces = false;
  cs.push_gate = g;
  planner::PlannerParams p = chapter7_params();
  p.lateral_recovery = true;
  RunningController ctrl(wbc::test::kangaroo_like_model(), p, wbc::WbcSettings(), cs);
  Measurement meas = test::synthetic_measurement();
  GateRun r;
  for (int k = 0; k < n; ++k) {
    if (k == kick_tick) meas.com_vel.y() += kick_mps;
    ctrl.step(meas);
    r.dv.push_back(ctrl.lateral_push_dv());
    r.lat.push_back(ctrl.plan().lateral_recovery);
    r.push.push_back(ctrl.push_state());
    EXPECT_EQ(ctrl.push_state(), ctrl.wbc().push_recovery()) << "the WBC is told the push state";
    meas.com_pos = ctrl.plan().com_pos;
    meas.com_vel = ctrl.plan().com_vel;
    meas.sole_contact = ctrl.plan().foot_contact;
  }
  return r;
}

TEST(RunningController, PushStateOpensOnlyAfterAMeasuredSidewaysPush) {
  PushGateSettings g;  // 0.2 m/s over 0.2 s, held 0.5 s
  g.lateral_share_min = 0.5;  // as a sideways push's (the synthetic run's switch-on share is above it)
  const int n = 2200, kick = 1200, win = static_cast<int>(std::lround(g.window_s / kDt));
  auto at = [](const auto& v, int k) { return v[static_cast<std::size_t>(k)]; };
  // unpushed: the ideal run's velocity changes are its reference accelerations (up to 0.046 m/s
  // over a window, observed), and yet its own lateral footstep errors switch the lateral recovery
  // on at the first phase after the start (tick 500) with a mostly lateral footstep cost, as the
  // 2.75 m/s MuJoCo run's do: the footstep-cost gate alone (lateral_dv_min_mps = 0, the gate
  // before) opens there, the measured push keeps it shut
  const GateRun calm = gate_run(g, 0.0, kick, n);
  PushGateSettings cost_only = g;
  cost_only.lateral_dv_min_mps = 0.0;
  const GateRun calm_cost = gate_run(cost_only, 0.0, kick, n);
  double calm_max = 0.0;
  int lat_on = -1;
  for (int k = 0; k < n; ++k) {
    calm_max = std::max(calm_max, std::abs(at(calm.dv, k)));
    if (lat_on < 0 && at(calm.lat, k)) lat_on = k;
    EXPECT_FALSE(at(calm.push, k)) << k;
    EXPECT_EQ(at(calm_cost.push, k), static_cast<bool>(at(calm_cost.lat, k))) << k;
  }
  EXPECT_LT(calm_max, 0.5 * g.lateral_dv_min_mps);
  ASSERT_GT(lat_on, 0) << "the unpushed run enters the lateral recovery";
  ASSERT_LT(lat_on, kick);
  for (int k = lat_on; k < n; ++k) ASSERT_TRUE(at(calm.lat, k)) << "and stays in it (the kick cannot switch it on)";
  // a 0.5 m/s kick to the left: measured as 0.5 m/s for one window after it, then gone; the push
  // state is on from the kick (the recovery is on, its share was lateral) to the end (latched)
  const GateRun kicked = gate_run(g, 0.5, kick, n);
  for (int k = 0; k < kick; ++k) ASSERT_EQ(at(kicked.dv, k), at(calm.dv, k)) << k;
  for (int k = kick; k < kick + win; ++k) EXPECT_NEAR(at(kicked.dv, k), 0.5, 0.02) << k;
  for (int k = kick + win; k < kick + 2 * win; ++k) EXPECT_LT(std::abs(at(kicked.dv, k)), 0.1) << k;
  for (int k = 0; k < n; ++k) EXPECT_EQ(static_cast<bool>(at(kicked.push, k)), k >= kick) << k;
  // the same kick below the threshold: the push state stays off
  PushGateSettings high = g;
  high.lateral_dv_min_mps = 0.6;
  const GateRun small = gate_run(high, 0.5, kick, n);
  for (int k = 0; k < n; ++k) EXPECT_FALSE(at(small.push, k)) << k;
  // a kick to the right opens it too (|dv|); the lateral share asked for, 1 (> the run's share): never
  EXPECT_TRUE(at(gate_run(g, -0.5, kick, n).push, n - 1));
  PushGateSettings share = g;
  share.lateral_share_min = 1.0;
  const GateRun no_share = gate_run(share, 0.5, kick, n);
  for (int k = 0; k < n; ++k) EXPECT_FALSE(at(no_share.push, k)) << k;
}

// hold_s: a kick while the lateral recovery is still off, measured until tick `last`, and the
// recovery switching on later (tick `on`, the kick's re-plan): the push state opens there if a
// measured push lies within the last hold_s, (on - last) dt <= hold_s, and stays shut otherwise
TEST(RunningController, PushStateHoldsAMeasuredPushForHoldS) {
  const PushGateSettings g;  // hold 0.5 s
  const int n = 900, kick = 50;
  const GateRun held = gate_run(g, 0.5, kick, n);
  auto at = [](const auto& v, int k) { return v[static_cast<std::size_t>(k)]; };
  int on = -1, last = -1;
  for (int k = 0; k < n && on < 0; ++k) {
    if (at(held.lat, k)) on = k;
    else if (std::abs(at(held.dv, k)) >= g.lateral_dv_min_mps) last = k;
  }
  ASSERT_GT(last, kick) << "the kick is measured before the recovery switches on";
  ASSERT_GT(on - last, 10) << "and the recovery switches on after the measured push ended";
  ASSERT_LT((on - last) * kDt, g.hold_s);
  for (int k = 0; k < n; ++k) EXPECT_EQ(static_cast<bool>(at(held.push, k)), k >= on) << k;
  PushGateSettings just = g;
  just.hold_s = (on - last) * kDt;
  const GateRun r_just = gate_run(just, 0.5, kick, n);
  EXPECT_TRUE(at(r_just.push, on));
  PushGateSettings shorter = g;
  shorter.hold_s = (on - last - 1) * kDt;
  const GateRun r_short = gate_run(shorter, 0.5, kick, n);
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(at(r_short.lat, k), at(held.lat, k)) << "the same run, " << k;
    EXPECT_FALSE(at(r_short.push, k)) << k;
  }
}

TEST(PushGateSettings, BadSettingsNameTheField) {
  PushGateSettings g;
  g.lateral_share_min = 1.5;
  try {
    g.validate();
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("lateral_share_min"), std::string::npos) << e.what();
  }
  ControllerSettings cs;
  cs.push_gate.window_s = 0.0;
  EXPECT_THROW(cs.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace runsim::control
