/// Tests of runsim::mujoco: the Kangaroo plant and the C++ closed loop on the shipped model.
/// The standing pose is built here as runsim.sim.robot.standing_qpos does it: legs of a given
/// length, the passive linkage closed by Gauss-Newton, the lowest sole corner 0.5 mm in the floor.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include <Eigen/Dense>

#include "runsim/mujoco/closed_loop.hpp"

#include "runsim/testing/counting_malloc.hpp"

using runsim::testing::g_allocs;
using runsim::testing::g_counting;

namespace runsim::mujoco {
namespace {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

std::unique_ptr<mjModel, ModelDeleter> load_model() {
  char err[1000] = "";
  mjModel* m = mj_loadXML(RUNSIM_MODEL_XML, nullptr, err, sizeof(err));
  if (!m) ADD_FAILURE() << "mj_loadXML: " << err;
  return std::unique_ptr<mjModel, ModelDeleter>(m);
}

int qadr(const mjModel* m, const char* joint) { return m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, joint)]; }
int dadr(const mjModel* m, const char* joint) { return m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, joint)]; }

/// Standing on both feet with legs of length L (see the file comment).
void standing_pose(const mjModel* m, mjData* d, double L) {
  mj_resetData(m, d);
  d->qpos[2] = 1.0;
  const char* side[2] = {"l", "r"};
  for (int k = 0; k < 2; ++k) {
    const std::string s = side[k];
    d->qpos[qadr(m, ("leg_length_" + s).c_str())] = L;
    const int qf = qadr(m, ("femur_" + s).c_str()), qk = qadr(m, ("knee_" + s).c_str());
    const int vf = dadr(m, ("femur_" + s).c_str()), vk = dadr(m, ("knee_" + s).c_str());
    d->qpos[qf] = 1.69435 * L - 0.096145;  // linear approximation of the linkage (kangaroo.md)
    d->qpos[qk] = 3.38877 * L - 0.19229;
    const int sa = mj_name2id(m, mjOBJ_SITE, ("link_shank_" + s).c_str());
    const int sb = mj_name2id(m, mjOBJ_SITE, ("link_ankle_" + s).c_str());
    Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor> ja(3, m->nv), jb(3, m->nv);
    for (int it = 0; it < 50; ++it) {
      mj_kinematics(m, d);
      mj_comPos(m, d);
      const Eigen::Map<const Eigen::Vector3d> pa(d->site_xpos + 3 * sa), pb(d->site_xpos + 3 * sb);
      const Eigen::Vector3d r = pa - pb;
      if (r.norm() < 1e-12) break;
      mj_jac(m, d, ja.data(), nullptr, pa.data(), m->site_bodyid[sa]);
      mj_jac(m, d, jb.data(), nullptr, pb.data(), m->site_bodyid[sb]);
      Eigen::Matrix<double, 3, 2> J;
      J.col(0) = ja.col(vf) - jb.col(vf);
      J.col(1) = ja.col(vk) - jb.col(vk);
      const Eigen::Vector2d step = J.colPivHouseholderQr().solve(-r);
      d->qpos[qf] += step[0];
      d->qpos[qk] += step[1];
    }
  }
  mj_kinematics(m, d);
  double zmin = 1e9;
  for (int k = 0; k < 2; ++k)
    for (int c = 1; c <= 4; ++c) {
      const std::string name = std::string("foot_") + side[k] + "_c" + std::to_string(c);
      zmin = std::min(zmin, d->site_xpos[3 * mj_name2id(m, mjOBJ_SITE, name.c_str()) + 2]);
    }
  d->qpos[2] -= zmin + 0.0005;
  mj_forward(m, d);
}

planner::PlannerParams running_params() {  // the chapter-7 run (configs/mujoco_run.toml)
  planner::PlannerParams p;
  p.mass_kg = 41.21;
  p.stance_time_s = 0.31;
  p.flight_time_s = 0.19;
  p.z_td_des_m = 0.76;
  p.chidot_to_n_des = Vec2(0.2, 0.0);
  p.footstep_mode = planner::FootstepMode::kOptimal;
  return p;
}

TEST(KangarooPlant, DescribesTheRobot) {
  auto m = load_model();
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  standing_pose(m.get(), d.get(), 0.56);
  KangarooPlant plant(m.get(), d.get());
  const wbc::WbcModel w = plant.wbc_model();
  EXPECT_EQ(w.nv, m->nv);
  EXPECT_EQ(static_cast<int>(w.actuated_dofs.size()), 12);
  EXPECT_EQ(w.n_links, 2);
  double mass = 0.0;
  for (int b = 0; b < m->nbody; ++b) mass += m->body_mass[b];
  EXPECT_DOUBLE_EQ(w.mass, mass);
  for (int k = 0; k < 2; ++k) {  // corners symmetric about the foot point, on the sole plane
    EXPECT_NEAR(w.corners[k].row(0).sum(), 0.0, 1e-12);
    EXPECT_NEAR(w.corners[k].row(1).sum(), 0.0, 1e-12);
  }
  control::Measurement meas(m->nv, plant.n_links());
  mj_step1(m.get(), d.get());
  plant.gather(meas);
  EXPECT_TRUE(meas.sole_contact[0] && meas.sole_contact[1]) << "standing on both soles";
  EXPECT_FALSE(plant.body_contact());
  EXPECT_NEAR(meas.foot_pos(0, 2), plant.foot_height(), 1e-3);
  // M is symmetric positive definite, the CoM the MuJoCo subtree CoM
  EXPECT_LT((meas.M - meas.M.transpose()).norm(), 1e-12);
  EXPECT_EQ(Eigen::LLT<Mat>(meas.M).info(), Eigen::Success);
  // the linkage rows are MuJoCo's connects: J_link qvel is the residual's rate (zero at rest too)
  EXPECT_LT((meas.J_link * meas.qvel).norm(), 1e-9);
}

TEST(ClosedLoop, RunsFromAStandstillAndAllocatesNothingAfterTheFirstTick) {
  auto m = load_model();
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  standing_pose(m.get(), d.get(), 0.56);
  wbc::WbcSettings ws;
  ws.w_swing_max = 1000.0;
  LoopSettings ls;
  const int n = 2500;
  ClosedLoop loop(m.get(), d.get(), running_params(), ws, control::ControllerSettings(), ls, n);
  EXPECT_EQ(loop.run(1), LoopStatus::kRunning);
  g_counting = true;
  const LoopStatus st = loop.run(n);
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_EQ(st, LoopStatus::kCompleted) << to_string(st) << " at tick " << loop.ticks();
  EXPECT_EQ(loop.ticks(), n);
  const RunLog& log = loop.log();
  EXPECT_EQ(log.rows(), n);
  // it runs forward: 2.5 s at a commanded 0.5 m/s from rest, and every command within the limits
  EXPECT_GT(log.com_pos(n - 1, 0), 0.5);
  const Vec tau_max = loop.controller().wbc().model().tau_max;
  for (int k = 0; k < n; ++k)
    for (int a = 0; a < 12; ++a) ASSERT_LE(std::abs(log.torques(k, a)), tau_max[a] * (1 + 1e-9)) << k << " " << a;
}

TEST(ClosedLoop, PushStartsAtMidStanceOfTheChosenFoot) {
  auto m = load_model();
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  standing_pose(m.get(), d.get(), 0.56);
  wbc::WbcSettings ws;
  ws.w_swing_max = 1000.0;
  LoopSettings ls;
  ls.push.force = Vec3(50.0, 0.0, 0.0);
  ls.push.duration_s = 0.2;
  ls.push.after_s = 1.0;
  ls.push.stance_foot = 1;
  ClosedLoop loop(m.get(), d.get(), running_params(), ws, control::ControllerSettings(), ls, 2000);
  loop.run(2000);
  ASSERT_GE(loop.push_start_tick(), 1000);
  const int k0 = loop.push_start_tick();
  const RunLog& log = loop.log();
  EXPECT_EQ(loop.push_ticks(), 200);
  EXPECT_EQ(log.stance_foot(k0, 0), 1.0);
  EXPECT_EQ(log.subphase(k0, 0), 1.0);
  EXPECT_GE(log.phase_time(k0, 0), 0.19 + 0.155 - 0.0005);
  EXPECT_LT(log.phase_time(k0 - 1, 0), 0.19 + 0.155 - 0.0005);
  for (int k = 0; k < loop.ticks(); ++k) {  // exactly its window, exactly its force
    const bool on = k >= k0 && k < k0 + 200;
    EXPECT_EQ(log.push_force(k, 0), on ? 50.0 : 0.0) << k;
  }
}

/// A push set on an unpushed run just before it may start gives the run built with that push,
/// bit for bit (every log channel), and set_push refuses once the push could have acted.
TEST(ClosedLoop, SetPushOnASharedPrefixEqualsTheStraightRun) {
  auto m = load_model();
  wbc::WbcSettings ws;
  ws.w_swing_max = 1000.0;
  LoopSettings pushed;
  pushed.push.force = Vec3(0.0, -60.0, 0.0);
  pushed.push.duration_s = 0.2;
  pushed.push.after_s = 1.0;
  pushed.push.stance_foot = 0;
  const int n = 1800;
  std::unique_ptr<mjData, DataDeleter> d1(mj_makeData(m.get())), d2(mj_makeData(m.get()));
  standing_pose(m.get(), d1.get(), 0.56);
  standing_pose(m.get(), d2.get(), 0.56);
  ClosedLoop straight(m.get(), d1.get(), running_params(), ws, control::ControllerSettings(), pushed, n);
  straight.run(n);
  ASSERT_GE(straight.push_start_tick(), 1000);

  LoopSettings unpushed = pushed;
  unpushed.push.force = Vec3::Zero();
  ClosedLoop shared(m.get(), d2.get(), running_params(), ws, control::ControllerSettings(), unpushed, n + 500);
  EXPECT_EQ(shared.push_earliest_tick(), 1000);
  shared.run(shared.push_earliest_tick());
  PushSettings bad = pushed.push;
  bad.duration_s = 0.0;
  EXPECT_EQ(shared.set_push(bad), SetPushStatus::kInvalid);
  PushSettings earlier = pushed.push;
  earlier.after_s = 0.9;  // ticks 900..999 have run without it: too late
  EXPECT_EQ(shared.set_push(earlier), SetPushStatus::kTooLate);
  ASSERT_EQ(shared.set_push(pushed.push), SetPushStatus::kOk);
  shared.run(n - shared.ticks());
  ASSERT_EQ(shared.ticks(), straight.ticks());
  EXPECT_EQ(shared.push_start_tick(), straight.push_start_tick());
  EXPECT_EQ(shared.push_ticks(), 200);
  const auto& a = straight.log().channels();
  const auto& b = shared.log().channels();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t c = 0; c < a.size(); ++c) {
    const RowMat& x = *a[c].second;
    const RowMat& y = *b[c].second;
    for (int k = 0; k < straight.ticks(); ++k)
      for (int j = 0; j < x.cols(); ++j) {
        const double u = x(k, j), v = y(k, j);
        ASSERT_TRUE(u == v || (std::isnan(u) && std::isnan(v))) << a[c].first << " row " << k << " col " << j;
      }
  }
  EXPECT_EQ(std::memcmp(d1->qpos, d2->qpos, sizeof(double) * m->nq), 0);
  // the push has started: no later change
  EXPECT_EQ(shared.set_push(pushed.push), SetPushStatus::kTooLate);
}

TEST(ClosedLoop, BadModelIsNamed) {
  auto m = load_model();
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  m->opt.cone = mjCONE_ELLIPTIC;
  try {
    KangarooPlant plant(m.get(), d.get());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pyramidal"), std::string::npos);
  }
}

// ---- the balance loop (runsim mujoco stand | push | swing) ----

wbc::WbcSettings balance_wbc() {  // Table A.5 defaults (StandConfig's [wbc])
  wbc::WbcSettings ws;
  ws.dt = 0.001;
  return ws;
}

TEST(BalanceLoop, StandsAndTakesAPushAllocatingNothingAfterTheFirstTick) {
  auto m = load_model();
  m->opt.timestep = 0.001;
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  standing_pose(m.get(), d.get(), 0.65);
  LoopSettings ls;
  ls.push.force = Vec3(50.0, 0.0, 0.0);
  ls.push.duration_s = 0.2;
  ls.push.after_s = 2.0;
  control::BalanceSettings bs;  // kStand
  const int n = 5000;
  ClosedLoop loop(m.get(), d.get(), bs, balance_wbc(), ls, n);
  EXPECT_EQ(loop.running_controller(), nullptr);
  ASSERT_NE(loop.balance_controller(), nullptr);
  EXPECT_EQ(loop.run(1), LoopStatus::kRunning);
  g_counting = true;
  const LoopStatus st = loop.run(n);
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  ASSERT_EQ(st, LoopStatus::kCompleted) << to_string(st) << " at tick " << loop.ticks();
  const RunLog& log = loop.log();
  // the push: exactly its window (at after_s: no phase clock), exactly its force
  EXPECT_EQ(loop.push_start_tick(), 2000);
  for (int k = 0; k < n; ++k) ASSERT_EQ(log.push_force(k, 0), (k >= 2000 && k < 2200) ? 50.0 : 0.0) << k;
  // the CoM reference is the middle of the two foot points at the CoM's own height, fixed
  const double xm = 0.5 * (log.foot_pos(0, 0) + log.foot_pos(0, 3)), ym = 0.5 * (log.foot_pos(0, 1) + log.foot_pos(0, 4));
  EXPECT_DOUBLE_EQ(log.ref_com_pos(n - 1, 0), xm);
  EXPECT_DOUBLE_EQ(log.ref_com_pos(n - 1, 1), ym);
  EXPECT_DOUBLE_EQ(log.ref_com_pos(n - 1, 2), log.com_pos(0, 2));
  double before = 0.0, during = 0.0;
  for (int k = 1000; k < 2000; ++k)  // settled after 1 s
    before = std::max(before, std::hypot(log.com_pos(k, 0) - xm, log.com_pos(k, 1) - ym));
  for (int k = 2000; k < n; ++k)
    during = std::max(during, std::hypot(log.com_pos(k, 0) - xm, log.com_pos(k, 1) - ym));
  EXPECT_LT(before, 1e-3) << "CoM held at the support-polygon centre";
  EXPECT_GT(during, 5e-3) << "the push moves the CoM";
  EXPECT_LT(during, 0.06) << "but it stays well inside the feet";
  EXPECT_LT(std::hypot(log.com_pos(n - 1, 0) - xm, log.com_pos(n - 1, 1) - ym), 2e-3) << "and it returns";
  for (int k = 0; k < n; ++k) {
    ASSERT_EQ(log.wbc_status(k, 0), 0.0) << k;
    ASSERT_EQ(log.wbc_stance(k, 0) + log.wbc_stance(k, 1), 2.0) << k;
    ASSERT_GT(log.mujoco_contact_fz(k, 0), 50.0) << k;  // both soles stay loaded
    ASSERT_GT(log.mujoco_contact_fz(k, 1), 50.0) << k;
    ASSERT_TRUE(std::isnan(log.footstep_target(k, 0)));  // no planner: no footsteps
    // the commanded acceleration is the PD law on the logged state
    const control::BalanceSettings& g = loop.balance_controller()->settings();
    for (int j = 0; j < 3; ++j)
      ASSERT_NEAR(log.ref_com_acc(k, j),
                  g.kp_com[j] * (log.ref_com_pos(k, j) - log.com_pos(k, j)) - g.kd_com[j] * log.com_vel(k, j), 1e-9);
  }
}

TEST(BalanceLoop, SwingsTheRightFootAlongTheQuinticAllocatingNothing) {
  auto m = load_model();
  m->opt.timestep = 0.001;
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  standing_pose(m.get(), d.get(), 0.65);
  control::BalanceSettings bs;
  bs.mode = control::BalanceMode::kSwing;  // shift 1.5 s, settle 0.5 s, swing 0.8 s, 8 cm step, 8 cm apex
  const int n = 3300, k_lift = 2000, k_td = 2800;
  ClosedLoop loop(m.get(), d.get(), bs, balance_wbc(), LoopSettings(), n);
  EXPECT_EQ(loop.balance_controller()->lift_tick(), k_lift);
  EXPECT_EQ(loop.balance_controller()->touchdown_tick(), k_td);
  loop.run(1);
  g_counting = true;
  const LoopStatus st = loop.run(n);
  g_counting = false;
  EXPECT_EQ(g_allocs.load(), 0);
  ASSERT_EQ(st, LoopStatus::kCompleted) << to_string(st) << " at tick " << loop.ticks();
  const RunLog& log = loop.log();
  // the CoM reference ends over the left foot point; the right foot's reference is the quintic:
  // its start, the apex at mid-swing, the target at touch-down
  EXPECT_NEAR(log.ref_com_pos(1600, 0), log.foot_pos(0, 0), 1e-12);
  EXPECT_NEAR(log.ref_com_pos(1600, 1), log.foot_pos(0, 1), 1e-12);
  const Vec3 p0(log.foot_pos(0, 3), log.foot_pos(0, 4), log.foot_pos(0, 5));
  EXPECT_NEAR(log.ref_foot_pos(k_lift, 3), p0.x(), 1e-12);
  EXPECT_NEAR(log.ref_foot_pos(k_lift + 400, 5), p0.z() + 0.08, 1e-12);
  EXPECT_NEAR(log.ref_foot_pos(k_td, 3), p0.x() + 0.08, 1e-12);
  double sum2 = 0.0, worst = 0.0, apex = -1.0;
  int cnt = 0;
  for (int k = k_lift + 50; k < k_td; ++k) {  // after the ramp (ramp_time 0.05 s)
    double e2 = 0.0;
    for (int j = 0; j < 3; ++j) e2 += std::pow(log.foot_pos(k, 3 + j) - log.ref_foot_pos(k, 3 + j), 2);
    sum2 += e2;
    worst = std::max(worst, std::sqrt(e2));
    apex = std::max(apex, log.foot_pos(k, 5) - p0.z());
    ++cnt;
    ASSERT_EQ(log.wbc_stance(k, 1), 0.0);
    ASSERT_EQ(log.foot_contact(k, 1), 0.0);
  }
  EXPECT_LT(std::sqrt(sum2 / cnt), 2e-3);
  EXPECT_LT(worst, 1e-2);
  EXPECT_NEAR(apex, 0.08, 5e-3);
  for (int k = k_lift + 100; k < k_td - 100; ++k) {  // in the air: no force on the right foot
    ASSERT_EQ(log.mujoco_contact_fz(k, 1), 0.0) << k;
    for (int c = 12; c < 24; ++c) ASSERT_EQ(log.contact_forces(k, c), 0.0) << k;
  }
  EXPECT_EQ(log.wbc_stance(n - 1, 1), 1.0);  // back in double stance at the target
  double e_end = 0.0;
  for (int j = 0; j < 3; ++j) e_end += std::pow(log.foot_pos(n - 1, 3 + j) - log.ref_foot_pos(n - 1, 3 + j), 2);
  EXPECT_LT(std::sqrt(e_end), 5e-3);
}

TEST(BalanceLoop, BadSettingsAreNamed) {
  auto m = load_model();
  m->opt.timestep = 0.001;
  std::unique_ptr<mjData, DataDeleter> d(mj_makeData(m.get()));
  standing_pose(m.get(), d.get(), 0.65);
  control::BalanceSettings bs;
  bs.swing_time_s = -1.0;
  try {
    ClosedLoop loop(m.get(), d.get(), bs, balance_wbc(), LoopSettings(), 10);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("BalanceSettings.swing_time_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace runsim::mujoco
