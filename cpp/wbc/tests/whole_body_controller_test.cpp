/// \file whole_body_controller_test.cpp
/// Tests of the whole-body controller's QP (thesis ch. 6) against independent computations:
/// the equation of motion (6.5-6.6) rebuilt column by column, the cost (6.16) evaluated from
/// the physical task definitions, KKT certificates of the solution, the constraints, the
/// contact ramps and the fallback on bad input.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "runsim/qp/qp_solver.hpp"
#include "runsim/wbc/centroidal_momentum.hpp"
#include "runsim/wbc/whole_body_controller.hpp"
#include "wbc_test_problem.hpp"

namespace runsim::wbc {
namespace {

using test::kangaroo_like_model;
using test::random_tick;
using test::TickData;

constexpr int kNv = 22;
constexpr int kAct = 12;
constexpr int kOffF = kAct;
constexpr int kOffL = kAct + 24;
constexpr int kNu = kAct + 24 + 6;

// A_u = [S' | Jc' | J_link'] built independently: Jc columns from v_c = v + omega x r.
Mat build_Au(const WbcModel& model, const TickData& t) {
  Mat A = Mat::Zero(kNv, kNu);
  for (int i = 0; i < kAct; ++i) A(model.actuated_dofs[static_cast<std::size_t>(i)], i) = 1.0;
  for (int k = 0; k < 2; ++k) {
    const Mat3 R = t.foot_rot.middleRows<3>(3 * k);
    for (int j = 0; j < 4; ++j) {
      const Vec3 r = R * model.corners[static_cast<std::size_t>(k)].col(j);
      Eigen::Matrix<double, 3, Eigen::Dynamic> Jc(3, kNv);
      for (int i = 0; i < kNv; ++i) {
        const Vec3 v = t.J_feet.block<3, 1>(6 * k, i);
        const Vec3 w = t.J_feet.block<3, 1>(6 * k + 3, i);
        Jc.col(i) = v + w.cross(r);
      }
      A.middleCols<3>(kOffF + 3 * (4 * k + j)) = Jc.transpose();
    }
  }
  A.rightCols(6) = t.J_link.transpose();
  return A;
}

// rotation vector of R_ref R' through quaternions (independent of the AngleAxis path)
Vec3 rotvec(const Mat3& R_ref, const Mat3& R) {
  Eigen::Quaterniond q(Mat3(R_ref * R.transpose()));
  if (q.w() < 0) q.coeffs() *= -1.0;
  const double s = q.vec().norm();
  if (s < 1e-15) return 2.0 * q.vec();
  return 2.0 * std::atan2(s, q.w()) * q.vec() / s;
}

struct Refs {
  Vec3 com_acc{0.3, -0.2, 0.5};
  Mat3 torso_rot = Mat3(Eigen::AngleAxisd(0.05, Vec3(0.3, 1.0, -0.2).normalized()));
  Vec3 torso_omega{0.1, 0.0, -0.1};
  Vec3 torso_domega{0.5, -0.5, 0.2};
  Vec3 foot_pos{0.05, -0.1, 0.08};
  Vec3 foot_vel{0.4, 0.0, 0.3};
  Vec3 foot_acc{1.0, 0.5, -2.0};
  Mat3 foot_rot = Mat3(Eigen::AngleAxisd(0.03, Vec3(0.0, 0.0, 1.0)));
  double progress = 0.25;
  Vec3 com_pos{0.03, -0.02, 0.9};
  bool push_recovery = false;

  void apply(WholeBodyController& c) const {
    c.set_push_recovery(push_recovery);
    c.set_com_acceleration(com_acc);
    c.set_com_position(com_pos);
    c.set_torso_reference(torso_rot, torso_omega, torso_domega);
    c.set_foot_reference(Foot::kRight, foot_pos, foot_vel, foot_acc, foot_rot, progress);
    c.set_foot_reference(Foot::kLeft, foot_pos, foot_vel, foot_acc, foot_rot, progress);
  }
};

// the cost (6.16) of u from the task definitions of Table 6.1 (with the errata in the header)
double cost(const WbcModel& model, const WbcSettings& s, const TickData& t, const Refs& ref,
            const double scale[2], const Vec& u) {
  const Mat A = build_Au(model, t);
  const Vec qdd = Eigen::MatrixXd(t.M).ldlt().solve(A * u - t.h);
  double G = 0.0;
  // CoM: sum of contact forces against m (xdd_des - g), g = [0 0 -9.81]
  Vec3 fsum = Vec3::Zero();
  for (int c = 0; c < 8; ++c) fsum += u.segment<3>(kOffF + 3 * c);
  const Vec3 e_com = fsum - model.mass * (ref.com_acc - Vec3(0, 0, -kGravity));
  G += 0.5 * (s.w_com.array() * e_com.array().square()).sum();
  // torso orientation
  const Vec3 omega_t = t.J_torso * t.qdot;
  const Vec3 e_t = rotvec(ref.torso_rot, t.torso_rot);
  Vec3 kp_t = s.kp_torso;  // a forward lean (e_y < 0) takes kp_torso_pitch_forward when set
  if (s.kp_torso_pitch_forward > 0.0 && e_t.y() < 0.0) kp_t.y() = s.kp_torso_pitch_forward;
  Vec3 kd_t = s.kd_torso;  // while a push is recovered, kp/kd_torso_push's non-zero axes
  if (ref.push_recovery)
    for (int i = 0; i < 3; ++i) {
      if (s.kp_torso_push(i) > 0.0) kp_t(i) = s.kp_torso_push(i);
      if (s.kd_torso_push(i) > 0.0) kd_t(i) = s.kd_torso_push(i);
    }
  const Vec3 a_t = ref.torso_domega + kp_t.cwiseProduct(e_t) + kd_t.cwiseProduct(ref.torso_omega - omega_t);
  G += 0.5 * s.w_torso * (t.J_torso * qdd + t.dJqd_torso - a_t).squaredNorm();
  // feet: stance share s, swing share 1 - s with the PD law (sign erratum of 6.11)
  for (int k = 0; k < 2; ++k) {
    const RowMat Jf = t.J_feet.middleRows<6>(6 * k);
    const Vec acc = Jf * qdd + t.dJqd_feet.segment<6>(6 * k);
    const Vec v = Jf * t.qdot;
    const Vec3 p = t.foot_pos.row(k).transpose();
    const Mat3 R = t.foot_rot.middleRows<3>(3 * k);
    const Vec3 a_lin = ref.foot_acc + s.kd_foot.cwiseProduct(ref.foot_vel - v.head<3>()) +
                       s.kp_foot.cwiseProduct(ref.foot_pos - p);
    const Vec3 a_ang = s.kp_foot_rot.cwiseProduct(rotvec(ref.foot_rot, R)) -
                       s.kd_foot_rot.cwiseProduct(v.tail<3>());
    const double w_lin = s.w_swing_min + (s.w_swing_max - s.w_swing_min) * ref.progress;
    const double w_ang = s.w_foot_rot_min + (s.w_foot_rot_max - s.w_foot_rot_min) * ref.progress;
    G += 0.5 * scale[k] * s.w_stance * acc.squaredNorm();
    G += 0.5 * (1.0 - scale[k]) * (w_lin * (acc.head<3>() - a_lin).squaredNorm() +
                                   w_ang * (acc.tail<3>() - a_ang).squaredNorm());
  }
  // closed linkage: zero constraint acceleration
  G += 0.5 * s.w_link * (t.J_link * qdd + t.dJqd_link).squaredNorm();
  // vertical angular momentum (centroidal_momentum.hpp): the contact moment about the CoM's
  // vertical against -kd L_z, L_z through the CMM row (not the WBC's path)
  if (s.yaw_momentum_weight() > 0.0) {
    Vec a(kNv);
    centroidal_momentum_row_z(t.M, t.J_torso.block<3, 3>(0, 3), a);
    const double lz = a.dot(t.qdot);
    double mz = 0.0;
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < 4; ++j) {
        const Vec3 r = t.foot_pos.row(k).transpose() +
                       Mat3(t.foot_rot.middleRows<3>(3 * k)) * model.corners[static_cast<std::size_t>(k)].col(j) -
                       ref.com_pos;
        const Vec3 f = u.segment<3>(kOffF + 3 * (4 * k + j));
        mz += r.cross(f).z();
      }
    G += 0.5 * s.yaw_momentum_weight() * std::pow(mz + s.yaw_momentum_damping() * lz, 2);
  }
  // regularisation
  G += 0.5 * s.w_reg_tau * u.head(kAct).squaredNorm();
  G += 0.5 * s.w_reg_force * u.segment(kOffF, 24).squaredNorm();
  G += 0.5 * s.w_reg_link * u.tail(6).squaredNorm();
  return G;
}

TEST(WbcModel, InvalidParametersThrowNamingThem) {
  auto expect_throw = [](WbcModel m, const std::string& name) {
    try {
      WholeBodyController c(m);
      ADD_FAILURE() << "no throw for " << name;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  WbcModel m = kangaroo_like_model();
  m.mass = -1.0;
  expect_throw(m, "mass");
  m = kangaroo_like_model();
  m.tau_max.resize(3);
  expect_throw(m, "tau_max");
  m = kangaroo_like_model();
  m.actuated_dofs[0] = 2;
  expect_throw(m, "actuated_dofs");
  m = kangaroo_like_model();
  m.n_links = 3;
  expect_throw(m, "n_links");

  WbcSettings s;
  s.mu = 0.0;
  EXPECT_THROW(WholeBodyController(kangaroo_like_model(), s), std::invalid_argument);
  s = WbcSettings();
  s.w_swing_min = 1e4;
  try {
    WholeBodyController c(kangaroo_like_model(), s);
    ADD_FAILURE();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("w_swing_min"), std::string::npos);
  }
}

TEST(WholeBodyController, EquationOfMotionMapping) {
  // M Q = A_u and M qdd_MB = -h (6.6), A_u rebuilt from v_c = v + omega x r
  const WbcModel model = kangaroo_like_model();
  WholeBodyController c(model);
  const TickData t = random_tick(1);
  Refs().apply(c);
  ASSERT_EQ(t.run(c), WbcStatus::kOk) << to_string(c.status());
  const Mat A = build_Au(model, t);
  const double tol = 1e-10;  // double-precision Cholesky of a matrix with cond(M) ~ 1e3
  const double err_Q = (Mat(t.M) * c.Q() - A).lpNorm<Eigen::Infinity>();
  EXPECT_LT(err_Q, tol) << "||M Q - A_u|| = " << err_Q;
  const double err_mb = (Mat(t.M) * c.qdd_mb() + t.h).lpNorm<Eigen::Infinity>();
  EXPECT_LT(err_mb, tol * t.h.lpNorm<Eigen::Infinity>()) << err_mb;
  // predicted acceleration: M qdd + h = A_u u
  const double err_qdd = (Mat(t.M) * c.qdd() + t.h - A * c.u()).lpNorm<Eigen::Infinity>();
  EXPECT_LT(err_qdd, tol * (1.0 + (A * c.u()).lpNorm<Eigen::Infinity>())) << err_qdd;
  // the reported corner positions are p + R c
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 4; ++j) {
      const Vec3 pc = t.foot_pos.row(k).transpose() +
                      Mat3(t.foot_rot.middleRows<3>(3 * k)) * model.corners[static_cast<std::size_t>(k)].col(j);
      EXPECT_LT((c.contact_points().col(4 * k + j) - pc).norm(), 1e-14);
    }
}

void check_cost_matches(const double scale[2], unsigned seed, const WbcSettings& s = WbcSettings(),
                        const Refs& ref = Refs()) {
  const WbcModel model = kangaroo_like_model();
  WholeBodyController c(model, s);
  const TickData t = random_tick(seed);
  ref.apply(c);
  for (int k = 0; k < 2; ++k) {
    if (scale[k] == 0.0) c.set_foot_mode(static_cast<Foot>(k), FootMode::kSwing, true);
  }
  ASSERT_EQ(t.run(c), WbcStatus::kOk);
  ASSERT_EQ(c.contact_scale(Foot::kLeft), scale[0]);
  ASSERT_EQ(c.contact_scale(Foot::kRight), scale[1]);
  // G(u) - G(0) = 1/2 u'Hu + f'u for any u: the quadratic model is exactly the task cost
  std::mt19937 gen(seed + 100);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double G0 = cost(model, s, t, ref, scale, Vec::Zero(kNu));
  // the task QP is over the free variables: torques, the forces of loaded feet, linkage forces
  // (the QP solved has the linkage forces condensed out: CondensedQpIsTheTaskQpMinimisedOverLambda)
  const auto fv = c.task_qp_variables();
  const int n_loaded = (scale[0] > 0.0) + (scale[1] > 0.0);
  ASSERT_EQ(c.task_qp_n(), kAct + 12 * n_loaded + 6);
  ASSERT_EQ(c.qp_n(), kAct + 12 * n_loaded);
  ASSERT_EQ(c.qp_n_in(), 16 * n_loaded);
  const Mat H = c.task_qp_hessian();
  for (int trial = 0; trial < 5; ++trial) {
    // any u with the unloaded feet's forces at zero (the feasible set of those variables)
    Vec u = Vec::Zero(kNu);
    Vec ur(c.task_qp_n());
    for (int i = 0; i < c.task_qp_n(); ++i) {
      ur(i) = (fv(i) < kAct ? 20.0 : 50.0) * n01(gen);
      u(fv(i)) = ur(i);
    }
    const double lhs = cost(model, s, t, ref, scale, u) - G0;
    const double rhs = 0.5 * ur.dot(H * ur) + c.task_qp_gradient().dot(ur);
    // relative 1e-9: both sides are sums of ~1e6-1e9 sized terms in double precision
    const double tol = 1e-9 * (std::abs(lhs) + std::abs(G0) + 1.0);
    EXPECT_NEAR(lhs, rhs, tol) << "trial " << trial << " residual " << lhs - rhs << " tol " << tol;
  }
}

TEST(WholeBodyController, CostMatchesTaskDefinitionsDoubleStance) {
  const double scale[2] = {1.0, 1.0};
  check_cost_matches(scale, 2);
}

TEST(WholeBodyController, CostMatchesTaskDefinitionsRightSwing) {
  const double scale[2] = {1.0, 0.0};
  check_cost_matches(scale, 3);
}

TEST(WholeBodyController, CostMatchesTaskDefinitionsWithYawMomentumTask) {
  WbcSettings s;
  s.w_yaw_momentum = 0.5;
  s.kd_yaw_momentum = 7.0;
  const double both[2] = {1.0, 1.0};
  check_cost_matches(both, 4, s);
  const double left[2] = {1.0, 0.0};
  check_cost_matches(left, 5, s);
}

TEST(WholeBodyController, LowFrictionFloorSwitchesTheYawMomentumTaskToItsOwnPair) {
  // below low_friction_mu the task's weight and damping are the low-friction pair, above it the
  // plain pair (here off); the cost still equals the tasks' definition with the pair in force
  WbcSettings s;
  s.w_yaw_momentum = 0.0;
  s.w_yaw_momentum_low_friction = 0.7;
  s.kd_yaw_momentum_low_friction = 12.0;
  s.mu = 0.5;
  ASSERT_TRUE(s.low_friction());
  EXPECT_EQ(s.yaw_momentum_weight(), 0.7);
  EXPECT_EQ(s.yaw_momentum_damping(), 12.0);
  const double both[2] = {1.0, 1.0};
  check_cost_matches(both, 8, s);
  const double left[2] = {1.0, 0.0};
  check_cost_matches(left, 9, s);
  // the same floor told as mu = low_friction_mu is not a low-friction one (strict <), nor any with
  // low_friction_mu = 0; then the task is off and the solution is the one without it
  WbcSettings at = s, never = s, off = s;
  at.mu = at.low_friction_mu;
  never.low_friction_mu = 0.0;
  off.w_yaw_momentum_low_friction = 0.0;
  EXPECT_FALSE(at.low_friction());
  EXPECT_FALSE(never.low_friction());
  EXPECT_EQ(never.yaw_momentum_weight(), 0.0);
  const WbcModel model = kangaroo_like_model();
  const TickData t = random_tick(10);
  const Refs ref;
  WholeBodyController c_never(model, never), c_off(model, off), c_low(model, s);
  for (WholeBodyController* c : {&c_never, &c_off, &c_low}) {
    ref.apply(*c);
    ASSERT_EQ(t.run(*c), WbcStatus::kOk);
  }
  EXPECT_EQ((c_never.contact_forces() - c_off.contact_forces()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT((c_low.contact_forces() - c_off.contact_forces()).cwiseAbs().maxCoeff(), 1e-6);
  // and the low-friction solution damps L_z more than the one without the task
  auto err = [&](const WholeBodyController& c) {
    double mz = 0.0;
    for (int j = 0; j < 8; ++j)
      mz += (c.contact_points().col(j) - ref.com_pos).cross(Vec3(c.contact_forces().segment<3>(3 * j))).z();
    return std::abs(mz + s.kd_yaw_momentum_low_friction * c.yaw_momentum());
  };
  EXPECT_LT(err(c_low), err(c_off));
}

TEST(WholeBodyController, AFrictionEstimateRewritesThePyramidAndOptionallyTheSwitch) {
  // set_friction_coefficient(mu): the pyramid rows become friction_margin mu at the next update and the
  // solution is the one of a controller told mu; without the switch the yaw task stays on the told pair
  WbcSettings told1;
  told1.w_yaw_momentum = 0.0;
  told1.w_yaw_momentum_low_friction = 0.7;
  WbcSettings told05 = told1;
  told05.mu = 0.5;
  const WbcModel model = kangaroo_like_model();
  const TickData t = random_tick(11);
  const Refs ref;
  WholeBodyController c_est(model, told1), c_pyr(model, told1), c_told(model, told05), c_one(model, told1);
  for (WholeBodyController* c : {&c_est, &c_pyr, &c_told, &c_one}) {
    ref.apply(*c);
    ASSERT_EQ(t.run(*c), WbcStatus::kOk);
  }
  c_est.set_friction_coefficient(0.5, true);
  c_pyr.set_friction_coefficient(0.5, false);
  EXPECT_EQ(c_est.friction_coefficient(), 0.5);
  EXPECT_EQ(c_est.switch_friction_coefficient(), 0.5);
  EXPECT_EQ(c_pyr.friction_coefficient(), 0.5);
  EXPECT_EQ(c_pyr.switch_friction_coefficient(), 1.0);
  for (WholeBodyController* c : {&c_est, &c_pyr, &c_told, &c_one}) {
    c->reset();  // the same (cold) start for every controller
    ASSERT_EQ(t.run(*c), WbcStatus::kOk);
  }
  const double mu_qp = told1.friction_margin * 0.5;
  // the solution is the one of a controller told 0.5 (pyramid and switch), to rounding
  EXPECT_LT((c_est.contact_forces() - c_told.contact_forces()).cwiseAbs().maxCoeff(), 1e-9);
  // the estimate is inside every loaded corner's diamond: |f_x| + |f_y| <= 0.4 f_z
  for (int j = 0; j < 8; ++j) {
    const Vec3 f = c_pyr.contact_forces().segment<3>(3 * j);
    EXPECT_LE(std::abs(f.x()) + std::abs(f.y()), mu_qp * f.z() + 1e-6) << j;
  }
  // the pyramid alone differs from the told 0.5 (no yaw task) and from the told 1 solution
  EXPECT_GT((c_pyr.contact_forces() - c_told.contact_forces()).cwiseAbs().maxCoeff(), 1e-6);
  // a non-finite or non-positive estimate is ignored
  c_pyr.set_friction_coefficient(std::nan(""));
  c_pyr.set_friction_coefficient(-1.0);
  EXPECT_EQ(c_pyr.friction_coefficient(), 0.5);
}

TEST(WholeBodyController, ForwardPitchStiffnessActsOnlyOnAForwardLean) {
  // the torso task's pitch stiffness is kp_torso_pitch_forward while e_y < 0 (a forward lean) and
  // kp_torso's y otherwise: the cost equals the task definitions with that rule, and a torso
  // leaning backward gets exactly the solution without the field
  WbcSettings s;
  s.kp_torso_pitch_forward = 3.0 * s.kp_torso.y();
  int fwd = 0, back = 0;
  for (unsigned seed = 2; seed < 12; ++seed) {
    const TickData t = random_tick(seed);
    const Refs ref;
    const bool forward = rotvec(ref.torso_rot, t.torso_rot).y() < 0.0;
    (forward ? fwd : back) += 1;
    const double both[2] = {1.0, 1.0};
    check_cost_matches(both, seed, s);
    WholeBodyController c0(kangaroo_like_model()), c1(kangaroo_like_model(), s);
    ref.apply(c0);
    ref.apply(c1);
    ASSERT_EQ(t.run(c0), WbcStatus::kOk);
    ASSERT_EQ(t.run(c1), WbcStatus::kOk);
    if (forward) {
      EXPECT_NE(c0.u(), c1.u()) << "seed " << seed;
    } else {
      EXPECT_EQ(c0.u(), c1.u()) << "seed " << seed;
    }
  }
  EXPECT_GT(fwd, 0);
  EXPECT_GT(back, 0);
}

TEST(WholeBodyController, TorsoPushGainsActOnlyWhileAPushIsRecovered) {
  // kp/kd_torso_push replace kp/kd_torso on their non-zero axes while set_push_recovery(true): the cost
  // equals the task definitions with that rule; without the push state, or with the field at 0,
  // the solution is exactly the default's; reset() clears the push state
  WbcSettings s;
  s.kd_torso_push = Vec3(60.0, 0.0, 0.0);  // roll only
  s.kp_torso_push = Vec3(0.0, 0.0, 120.0);  // yaw only
  Refs pushed;
  pushed.push_recovery = true;
  for (unsigned seed = 2; seed < 6; ++seed) {
    const double both[2] = {1.0, 1.0}, left[2] = {1.0, 0.0};
    check_cost_matches(both, seed, s, pushed);
    check_cost_matches(left, seed, s, pushed);
    const TickData t = random_tick(seed);
    WholeBodyController c0(kangaroo_like_model()), c_off(kangaroo_like_model(), s),
        c_on(kangaroo_like_model(), s), c_zero(kangaroo_like_model());
    Refs().apply(c0);
    Refs().apply(c_off);
    pushed.apply(c_on);
    pushed.apply(c_zero);
    EXPECT_TRUE(c_on.push_recovery());
    for (WholeBodyController* c : {&c0, &c_off, &c_on, &c_zero}) ASSERT_EQ(t.run(*c), WbcStatus::kOk);
    EXPECT_EQ(c0.u(), c_off.u()) << "seed " << seed;   // the field acts only in the push state
    EXPECT_EQ(c0.u(), c_zero.u()) << "seed " << seed;  // the push state alone changes nothing
    EXPECT_NE(c0.u(), c_on.u()) << "seed " << seed;
    c_on.reset();
    EXPECT_FALSE(c_on.push_recovery());
  }
}

TEST(WholeBodyController, YawMomentumRowIsTheMomentumsZ) {
  const TickData t = random_tick(6);
  const Mat3 R = t.J_torso.block<3, 3>(0, 3);
  Vec a(kNv);
  centroidal_momentum_row_z(t.M, R, a);
  EXPECT_NEAR(a.dot(t.qdot), centroidal_angular_momentum(t.M, t.qdot, R).z(), 1e-12);
  WholeBodyController c(kangaroo_like_model());
  Refs().apply(c);
  ASSERT_EQ(t.run(c), WbcStatus::kOk);
  EXPECT_NEAR(c.yaw_momentum(), a.dot(t.qdot), 1e-12);
}

TEST(WholeBodyController, YawMomentumTaskMakesTheContactMomentDampLz) {
  // the solution's moment of the contact forces about the CoM's vertical follows -kd L_z closer
  // as the weight grows (the other tasks pull elsewhere); the moment is the one the solution's
  // forces give, recomputed here
  const WbcModel model = kangaroo_like_model();
  const TickData t = random_tick(7);
  const Refs ref;
  double prev_err = std::numeric_limits<double>::infinity(), err0 = 0.0;
  for (double w : {0.0, 1.0, 1e2, 1e4, 1e6, 1e8}) {
    WbcSettings s;
    s.w_yaw_momentum = w;
    s.kd_yaw_momentum = 10.0;
    WholeBodyController c(model, s);
    ref.apply(c);
    ASSERT_EQ(t.run(c), WbcStatus::kOk) << "w " << w;
    double mz = 0.0;
    for (int j = 0; j < 8; ++j)
      mz += (c.contact_points().col(j) - ref.com_pos).cross(Vec3(c.contact_forces().segment<3>(3 * j))).z();
    EXPECT_NEAR(mz, c.yaw_momentum_rate(), 1e-9 * (1.0 + std::abs(mz)));
    const double err = std::abs(mz + s.kd_yaw_momentum * c.yaw_momentum());
    EXPECT_LT(err, prev_err) << "w " << w;
    prev_err = err;
    if (w == 0.0) err0 = err;
  }
  EXPECT_LT(prev_err, 0.02 * err0);  // at the largest weight
}

TEST(WholeBodyController, SwingPdLawPullsTowardsReference) {
  // erratum of 6.11: a swing foot at rest 5 cm below (above) its reference must be accelerated
  // up (down); with the printed sign it would be pushed away. The swing weight is raised so
  // that the foot task dominates the random competing tasks.
  const WbcModel model = kangaroo_like_model();
  WbcSettings s;
  s.w_swing_min = s.w_swing_max = 3000.0;
  for (const double dz : {0.05, -0.05}) {
    WholeBodyController c(model, s);
    TickData t = random_tick(4);
    t.qdot.setZero();
    t.dJqd_feet.setZero();
    Refs ref;
    ref.foot_vel.setZero();
    ref.foot_acc.setZero();
    ref.foot_pos = Vec3(0.0, -0.1, dz);
    ref.foot_rot = t.foot_rot.bottomRows<3>();
    ref.apply(c);
    c.set_foot_mode(Foot::kRight, FootMode::kSwing, true);
    ASSERT_EQ(t.run(c), WbcStatus::kOk) << qp::to_string(c.qp_status());
    const RowMat Jf = t.J_feet.middleRows<6>(6);
    const Vec acc = Jf * c.qdd();
    // expected kp_z * dz = +-200 m/s^2; the sign is the test, the size within a factor 2
    const double expected = s.kp_foot.z() * dz;
    EXPECT_GT(acc(2) * dz, 0.0) << "foot z-acceleration " << acc(2) << " for dz " << dz;
    EXPECT_NEAR(acc(2), expected, 0.5 * std::abs(expected));
  }
}

// The QP solved has the linkage forces condensed out (header: condensed linkage forces). Its
// solution, with lambda recovered, must be the task QP's: solve the task QP itself (lambda among
// the variables, unbounded, zero columns in the pyramid rows) with a second solver, cold, and
// compare u and the cost; the task QP's KKT conditions must hold at the controller's u with the
// controller's multipliers (lambda's rows: H_lx x + H_ll lambda + g_l = 0).
void check_condensed_equals_task_qp(WholeBodyController& c, const TickData& t, const std::string& what) {
  ASSERT_EQ(t.run(c), WbcStatus::kOk) << what;
  const int nq = c.qp_n(), n = c.task_qp_n(), nl = n - nq, m = c.qp_n_in();
  ASSERT_EQ(nl, 6) << what;
  const Mat H = c.task_qp_hessian();
  const Vec g = c.task_qp_gradient();
  const auto fv = c.task_qp_variables();
  for (int i = 0; i < nq; ++i) ASSERT_EQ(fv(i), c.free_variables()(i)) << what;
  Mat A = Mat::Zero(m, n);
  A.leftCols(nq) = c.inequality_matrix();
  Vec lb = Vec::Constant(n, -std::numeric_limits<double>::infinity());
  Vec ub = Vec::Constant(n, std::numeric_limits<double>::infinity());
  lb.head(nq) = c.lower_bounds();
  ub.head(nq) = c.upper_bounds();
  qp::QpSolver full(n, 0, m);
  full.settings().warm_start = false;
  ASSERT_EQ(full.solve(H, g, Mat::Zero(0, n), Vec::Zero(0), A, c.inequality_lower(), c.inequality_upper(), lb, ub),
            qp::QpStatus::kOptimal) << what;
  Vec v(n);
  for (int i = 0; i < n; ++i) v(i) = c.u()(fv(i));
  const Vec w = full.x();
  const double un = v.lpNorm<Eigen::Infinity>();
  // the forces that matter: torques and corner forces (lambda's redundant directions are set by
  // w_reg_link alone, ~1e11 times flatter than the rest, so the task QP's own solve carries ~1e-7 N there)
  EXPECT_LT((v.head(nq) - w.head(nq)).lpNorm<Eigen::Infinity>(), 1e-9 * un) << what;
  EXPECT_LT((H.topRightCorner(nq, nl) * (v.tail(nl) - w.tail(nl))).lpNorm<Eigen::Infinity>(),
            1e-9 * H.lpNorm<Eigen::Infinity>() * un) << what;
  EXPECT_LT((v.tail(nl) - w.tail(nl)).lpNorm<Eigen::Infinity>(), 1e-6 * un) << what;
  const double cv = 0.5 * v.dot(H * v) + g.dot(v), cw = 0.5 * w.dot(H * w) + g.dot(w);
  EXPECT_LE(std::abs(cv - cw), 1e-9 * (std::abs(cw) + 1.0)) << what << " cost " << cv << " vs " << cw;
  // KKT of the task QP: stationarity with the condensed QP's multipliers (zero on lambda)
  Vec zb = Vec::Zero(n);
  zb.head(nq) = c.solver().z_box();
  const Vec grad = H * v + g + A.transpose() * c.solver().z_in() + zb;
  const double scale = 1.0 + H.lpNorm<Eigen::Infinity>() * un;
  EXPECT_LT(grad.head(nq).lpNorm<Eigen::Infinity>(), 1e-9 * scale) << what;
  EXPECT_LT(grad.tail(nl).lpNorm<Eigen::Infinity>(), 1e-9 * scale) << what << " (lambda rows)";
  // primal feasibility and complementarity of the pyramid rows
  const Vec Av = A * v;
  for (int r = 0; r < m; ++r) {
    EXPECT_LE(Av(r), c.inequality_upper()(r) + 1e-8) << what;
    const double z = c.solver().z_in()(r);
    EXPECT_GE(z, -1e-9) << what;
    if (z > 1e-9) {
      EXPECT_NEAR(Av(r), c.inequality_upper()(r), 1e-7) << what;
    }
  }
  for (int i = 0; i < nq; ++i) {
    EXPECT_GE(v(i), lb(i) - 1e-8) << what;
    EXPECT_LE(v(i), ub(i) + 1e-8) << what;
  }
}

TEST(WholeBodyController, CondensedQpIsTheTaskQpMinimisedOverLambda) {
  const WbcModel model = kangaroo_like_model();
  WbcSettings s;
  s.mu = 0.4;  // friction rows active
  for (unsigned seed = 30; seed < 36; ++seed) {
    for (int phase = 0; phase < 3; ++phase) {  // double stance, right swing, flight
      WholeBodyController c(model, s);
      Refs ref;
      ref.com_acc = Vec3(2.0 * std::sin(seed), 1.0, phase == 2 ? -9.81 : 3.0);
      ref.apply(c);
      if (phase >= 1) c.set_foot_mode(Foot::kRight, FootMode::kSwing, true);
      if (phase == 2) c.set_foot_mode(Foot::kLeft, FootMode::kSwing, true);
      const TickData t = random_tick(seed);
      const std::string what = "seed " + std::to_string(seed) + " phase " + std::to_string(phase);
      check_condensed_equals_task_qp(c, t, what);
      EXPECT_EQ(c.qp_n(), kAct + 12 * (2 - phase)) << what;
      // and warm-started from that solve, on the next tick
      check_condensed_equals_task_qp(c, t, what + " (warm)");
    }
  }
}

TEST(WholeBodyController, SolutionSatisfiesConstraintsAndKkt) {
  const WbcModel model = kangaroo_like_model();
  WbcSettings s;
  s.mu = 0.4;
  WholeBodyController c(model, s);
  for (unsigned seed = 10; seed < 20; ++seed) {
    const TickData t = random_tick(seed);
    Refs().apply(c);
    c.set_foot_mode(Foot::kRight, (seed % 2) ? FootMode::kSwing : FootMode::kStance, true);
    ASSERT_EQ(t.run(c), WbcStatus::kOk) << seed;
    const Vec& u = c.u();
    const double tol = 1e-8;  // QP feasibility tolerance 1e-9 plus round-off on 1e3-sized forces
    for (int i = 0; i < kAct; ++i) EXPECT_LE(std::abs(u(i)), model.tau_max(i) + tol);
    for (int ct = 0; ct < 8; ++ct) {
      const Vec3 f = u.segment<3>(kOffF + 3 * ct);
      EXPECT_GE(f.z(), -tol);
      EXPECT_LE(f.z(), s.fz_max + tol);
      // MuJoCo's pyramidal cone (the diamond): |f_x| + |f_y| <= mu_qp f_z
      EXPECT_LE(std::abs(f.x()) + std::abs(f.y()), s.mu_qp() * f.z() + tol) << "contact " << ct;
      if (ct >= 4 && (seed % 2)) {
        EXPECT_EQ(f.norm(), 0.0) << "swing force not zero";
      }
    }
    // stationarity over the QP's (free) variables from the solver's multipliers:
    // H u_r + f + A' z + z_box = 0, u_r = u at the free indices (the rest of u is zero)
    const auto fv = c.free_variables();
    ASSERT_EQ(c.qp_n(), (seed % 2) ? kNu - 18 : kNu - 6);  // the linkage forces condensed out
    Vec ur(c.qp_n());
    for (int i = 0; i < c.qp_n(); ++i) ur(i) = u(fv(i));
    const Vec grad = c.hessian() * ur + c.gradient() + c.inequality_matrix().transpose() *
                     c.solver().z_in() + c.solver().z_box();
    const double scale = 1.0 + c.hessian().lpNorm<Eigen::Infinity>() * u.lpNorm<Eigen::Infinity>();
    EXPECT_LT(grad.lpNorm<Eigen::Infinity>(), 1e-9 * scale) << "stationarity " << grad.lpNorm<Eigen::Infinity>();
    // multiplier signs: z >= 0 on active upper sides, <= 0 on active lower sides
    const Vec A_u = c.inequality_upper();
    for (int r = 0; r < c.qp_n_in(); ++r) {
      const double z = c.solver().z_in()(r);
      EXPECT_GE(z, -1e-9);  // all pyramid rows are upper-sided (row <= 0)
      if (z > 1e-9) {
        EXPECT_NEAR((c.inequality_matrix().row(r) * ur)(0), A_u(r), 1e-7);
      }
    }
  }
}

// MuJoCo's pyramidal friction cone of a condim-3 contact with normal n, tangents t1, t2 and
// coefficient mu is the set of nonnegative combinations of its 4 edges n +- mu t1, n +- mu t2
// (MuJoCo's "Contact" computation chapter). For the floor plane MuJoCo's contact frame is
// n = z, t1 = y, t2 = -x (tests/python/test_friction.py checks this on the model).
std::array<Vec3, 4> mujoco_pyramid_edges(double mu) {
  const Vec3 n(0, 0, 1), t1(0, 1, 0), t2(-1, 0, 0);
  return {Vec3(n + mu * t1), Vec3(n - mu * t1), Vec3(n + mu * t2), Vec3(n - mu * t2)};
}

TEST(WholeBodyController, FrictionRowsAreMujocosPyramidalCone) {
  // the 4 rows of every loaded contact describe exactly the cone MuJoCo builds from its edges:
  // every edge is feasible with exactly two rows active (it is an edge of the QP's pyramid), and
  // a point just outside any face of MuJoCo's cone violates a row; the square pyramid's corner
  // (mu, mu, 1) lies outside both
  const WbcModel model = kangaroo_like_model();
  WbcSettings s;
  s.mu = 0.5;
  s.friction_margin = 0.8;
  WholeBodyController c(model, s);
  Refs().apply(c);
  const TickData t = random_tick(3);
  ASSERT_EQ(t.run(c), WbcStatus::kOk);
  ASSERT_EQ(c.qp_n_in(), kFrictionRowsPerContact * 8);
  const Mat A = c.inequality_matrix();
  const double mu = s.mu_qp();
  EXPECT_DOUBLE_EQ(mu, 0.4);
  const auto edges = mujoco_pyramid_edges(mu);
  for (int ct = 0; ct < 8; ++ct) {
    const int col = kAct + 3 * ct;  // both feet loaded: the QP's forces start after the torques
    const Eigen::Matrix<double, 4, 3> rows = A.block(4 * ct, col, 4, 3);
    // the rows touch no other variable
    EXPECT_DOUBLE_EQ(A.middleRows(4 * ct, 4).cwiseAbs().sum(), rows.cwiseAbs().sum()) << ct;
    EXPECT_TRUE((c.inequality_upper().segment(4 * ct, 4).array() == 0.0).all());
    for (const Vec3& e : edges) {
      const Eigen::Vector4d g = rows * e;
      EXPECT_LE(g.maxCoeff(), 1e-15) << "edge outside the QP's pyramid, contact " << ct;
      EXPECT_EQ((g.array().abs() < 1e-15).count(), 2) << "edge not on two faces, contact " << ct;
    }
    // each face of MuJoCo's cone through two neighbouring edges e_a, e_b (outward normal
    // (e_a x e_b) oriented away from the axis): a point beyond it violates some row
    for (int a = 0; a < 2; ++a) {
      for (int b = 2; b < 4; ++b) {
        Vec3 normal = edges[a].cross(edges[b]);
        if (normal.dot(Vec3(0, 0, 1)) > 0) normal = -normal;
        const Vec3 mid = 0.5 * (edges[a] + edges[b]);
        EXPECT_GT((rows * Vec3(mid + 1e-6 * normal)).maxCoeff(), 0.0) << "face " << a << b;
        EXPECT_LE((rows * Vec3(mid - 1e-6 * normal)).maxCoeff(), 0.0) << "face " << a << b;
      }
    }
    EXPECT_GT((rows * Vec3(mu, mu, 1.0)).maxCoeff(), 0.0) << "square corner accepted";
  }
}

TEST(WholeBodyController, FrictionLimitBindsAtTheDiamond) {
  // a horizontal CoM demand far beyond the friction cone: the total tangential force saturates
  // at the pyramid, mu_qp sum f_z along an axis and mu_qp sum f_z / sqrt(2) along a diagonal
  // (the square pyramid would allow mu_qp sum f_z there), every corner's rows hold, the active
  // rows carry nonnegative multipliers and the stationarity residual vanishes (KKT)
  const WbcModel model = kangaroo_like_model();
  WbcSettings s;
  s.mu = 0.5;
  s.friction_margin = 0.9;
  s.w_com = Vec3(1e4, 1e4, 1e4);
  const double mu = s.mu_qp();
  for (int dir = 0; dir < 2; ++dir) {
    WholeBodyController c(model, s);
    Refs ref;
    const Vec3 h = dir == 0 ? Vec3(1, 0, 0) : Vec3(1, 1, 0).normalized();
    ref.com_acc = 30.0 * h;
    ref.apply(c);
    const TickData t = random_tick(7);
    ASSERT_EQ(t.run(c), WbcStatus::kOk) << dir;
    Vec3 F = Vec3::Zero();
    for (int ct = 0; ct < 8; ++ct) {
      const Vec3 f = c.contact_forces().segment<3>(3 * ct);
      EXPECT_LE(std::abs(f.x()) + std::abs(f.y()), mu * f.z() + 1e-8) << ct;
      F += f;
    }
    const double bound = (dir == 0 ? 1.0 : 1.0 / std::sqrt(2.0)) * mu * F.z();
    EXPECT_LE(F.dot(h), bound + 1e-6) << dir;
    EXPECT_GT(F.dot(h), 0.99 * bound) << "friction not binding, direction " << dir;
    int active = 0;
    for (int r = 0; r < c.qp_n_in(); ++r) {
      const double z = c.solver().z_in()(r);
      EXPECT_GE(z, -1e-9);
      active += z > 1e-9;
    }
    EXPECT_GE(active, 4) << dir;
    const auto fv = c.free_variables();
    Vec ur(c.qp_n());
    for (int i = 0; i < c.qp_n(); ++i) ur(i) = c.u()(fv(i));
    const Vec grad = c.hessian() * ur + c.gradient() +
                     c.inequality_matrix().transpose() * c.solver().z_in() + c.solver().z_box();
    const double scale = 1.0 + c.hessian().lpNorm<Eigen::Infinity>() * ur.lpNorm<Eigen::Infinity>();
    EXPECT_LT(grad.lpNorm<Eigen::Infinity>(), 1e-9 * scale) << dir;
  }
}

TEST(WholeBodyController, ContactForcesRampAtLiftOffAndTouchDown) {
  const WbcModel model = kangaroo_like_model();
  WbcSettings s;
  s.ramp_time = 0.02;
  s.dt = 0.001;
  s.fz_max = 300.0;  // small enough that the ramp bound binds
  WholeBodyController c(model, s);
  const TickData t = random_tick(5);
  Refs ref;
  ref.com_acc = Vec3(0, 0, 5.0);  // ask for a large leg force so that the bounds are active
  ref.apply(c);
  ASSERT_EQ(t.run(c), WbcStatus::kOk);
  auto fz_right = [&]() {
    double sz = 0.0;
    for (int ct = 4; ct < 8; ++ct) sz += c.contact_forces()(3 * ct + 2);
    return sz;
  };
  const int n_ramp = static_cast<int>(std::lround(s.ramp_time / s.dt));
  // lift-off: s decreases by dt / ramp_time per tick, right forces bounded by 4 s fz_max
  c.set_foot_mode(Foot::kRight, FootMode::kSwing);
  for (int i = 1; i <= n_ramp + 2; ++i) {
    ASSERT_EQ(t.run(c), WbcStatus::kOk);
    const double sk = std::max(0.0, 1.0 - i * s.dt / s.ramp_time);
    EXPECT_NEAR(c.contact_scale(Foot::kRight), sk, 1e-12);
    EXPECT_LE(fz_right(), 4.0 * sk * s.fz_max + 1e-8) << "tick " << i;
  }
  EXPECT_EQ(c.contact_scale(Foot::kRight), 0.0);
  EXPECT_EQ(fz_right(), 0.0);
  // touch-down: the bound grows linearly from zero; no jump in the first tick
  c.set_foot_mode(Foot::kRight, FootMode::kStance);
  double prev = 0.0;
  for (int i = 1; i <= n_ramp + 2; ++i) {
    ASSERT_EQ(t.run(c), WbcStatus::kOk);
    const double sk = std::min(1.0, i * s.dt / s.ramp_time);
    EXPECT_NEAR(c.contact_scale(Foot::kRight), sk, 1e-12);
    const double fz = fz_right();
    EXPECT_LE(fz, 4.0 * sk * s.fz_max + 1e-8);
    EXPECT_LE(fz - prev, 4.0 * s.fz_max * s.dt / s.ramp_time + 1e-8) << "jump at tick " << i;
    prev = fz;
  }
}

TEST(WholeBodyController, BadInputGivesStatusAndFiniteFallback) {
  const WbcModel model = kangaroo_like_model();
  WbcSettings s;
  s.fallback_decay = 0.5;
  WholeBodyController c(model, s);
  const TickData good = random_tick(6);
  Refs().apply(c);
  ASSERT_EQ(good.run(c), WbcStatus::kOk);
  const Vec tau0 = c.tau();
  ASSERT_GT(tau0.norm(), 0.0);

  TickData bad = good;
  bad.h(3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(bad.run(c), WbcStatus::kInvalidInput);
  EXPECT_TRUE(c.tau().allFinite());
  EXPECT_LT((c.tau() - 0.5 * tau0).norm(), 1e-12);
  EXPECT_TRUE(c.qdd().allFinite());

  bad = good;
  bad.M(0, 0) = -100.0;  // not positive definite
  EXPECT_EQ(bad.run(c), WbcStatus::kMassMatrixNotPd);
  EXPECT_LT((c.tau() - 0.25 * tau0).norm(), 1e-12);

  bad = good;
  bad.J_link.resize(3, kNv);  // wrong size
  bad.J_link.setZero();
  EXPECT_EQ(bad.run(c), WbcStatus::kInvalidInput);

  c.set_com_acceleration(Vec3(std::numeric_limits<double>::infinity(), 0, 0));
  EXPECT_EQ(good.run(c), WbcStatus::kInvalidInput);
  EXPECT_TRUE(c.tau().allFinite());
  Refs().apply(c);
  EXPECT_EQ(good.run(c), WbcStatus::kOk);  // recovers once the input is clean again
}

TEST(WholeBodyController, WarmStartNeedsNoMoreIterations) {
  const WbcModel model = kangaroo_like_model();
  WholeBodyController c(model);
  const TickData t = random_tick(7);
  Refs ref;
  ref.com_acc = Vec3(1.0, 0.0, 4.0);
  ref.apply(c);
  ASSERT_EQ(t.run(c), WbcStatus::kOk);
  const int cold = c.qp_iterations();
  ASSERT_EQ(t.run(c), WbcStatus::kOk);
  EXPECT_LE(c.qp_iterations(), cold);
  const Vec u1 = c.u();
  c.reset();
  ASSERT_EQ(t.run(c), WbcStatus::kOk);
  EXPECT_EQ(c.qp_iterations(), cold);
  EXPECT_LT((c.u() - u1).lpNorm<Eigen::Infinity>(), 1e-8);  // same optimum, warm or cold
}


// M of a kinematic tree (WbcModel::dof_parent: Kangaroo's dof tree, a free base then two legs
// with a linkage branch each) is non-zero only between a dof and its ancestors; the controller
// factors M = L' D L on that pattern. Built as L' D L from a random L on the pattern, M has that
// pattern exactly; the controller told the tree must give the controller told nothing (M dense,
// the whole lower triangle factored) the same u to rounding, and a wrong M still fails as not PD.
TEST(WholeBodyController, TreeSparseMassFactorizationEqualsDense) {
  const std::vector<int> parent = test::kangaroo_dof_parent();
  WbcModel dense = kangaroo_like_model();
  WbcModel tree = dense;
  tree.dof_parent = parent;
  WbcSettings s;
  s.mu = 0.4;
  for (unsigned seed = 40; seed < 46; ++seed) {
    TickData t = random_tick(seed);
    t.M = test::tree_mass_matrix(seed, parent);
    int zeros = 0;  // the pattern: zero wherever neither dof is an ancestor of the other
    for (int k = 0; k < 22; ++k)
      for (int j = 0; j < k; ++j) {
        bool anc = false;
        for (int i = parent[static_cast<std::size_t>(k)]; i >= 0; i = parent[static_cast<std::size_t>(i)]) anc = anc || i == j;
        if (!anc) {
          ASSERT_EQ(t.M(k, j), 0.0);
          ++zeros;
        }
      }
    ASSERT_EQ(zeros, 253 - 177);  // MuJoCo's nM = 177 for Kangaroo
    for (int phase = 0; phase < 3; ++phase) {
      WholeBodyController a(dense, s), b(tree, s);
      for (WholeBodyController* c : {&a, &b}) {
        Refs ref;
        ref.com_acc = Vec3(1.0, -0.5, phase == 2 ? -9.81 : 2.0);
        ref.apply(*c);
        if (phase >= 1) c->set_foot_mode(Foot::kRight, FootMode::kSwing, true);
        if (phase == 2) c->set_foot_mode(Foot::kLeft, FootMode::kSwing, true);
        ASSERT_EQ(t.run(*c), WbcStatus::kOk) << "seed " << seed << " phase " << phase;
      }
      const double un = a.u().lpNorm<Eigen::Infinity>();
      EXPECT_LT((a.u() - b.u()).lpNorm<Eigen::Infinity>(), 1e-9 * un) << "seed " << seed << " phase " << phase;
      EXPECT_LT((a.qdd() - b.qdd()).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + a.qdd().lpNorm<Eigen::Infinity>()));
      // the diagnostics solve with the same factorization: Q = M^-1 A_u
      EXPECT_LT((t.M * b.Q() - (t.M * a.Q())).lpNorm<Eigen::Infinity>(), 1e-9 * (1.0 + (t.M * a.Q()).lpNorm<Eigen::Infinity>()));
    }
    // indefinite: one negative pivot
    TickData bad = t;
    bad.M(21, 21) = -1.0;
    WholeBodyController c(tree, s);
    EXPECT_EQ(bad.run(c), WbcStatus::kMassMatrixNotPd);
  }
  // an M with an entry outside the pattern (dof 21's coupling with dof 7, not its ancestor, as a
  // dof_parent that does not fit the model would give) is refused on the first update with its
  // own status, before the factorisation that reads the pattern only; the dense controller
  // (no tree) takes it
  {
    TickData t = random_tick(40);
    t.M = test::tree_mass_matrix(40, parent);
    bool anc = false;
    for (int i = parent[21]; i >= 0; i = parent[static_cast<std::size_t>(i)]) anc = anc || i == 7;
    ASSERT_FALSE(anc);
    t.M(21, 7) = t.M(7, 21) = 0.01 * std::sqrt(t.M(21, 21) * t.M(7, 7));
    WholeBodyController a(dense, s), b(tree, s);
    EXPECT_EQ(t.run(b), WbcStatus::kMassMatrixNotTree);
    EXPECT_TRUE(b.tau().allFinite());
    EXPECT_STREQ(to_string(WbcStatus::kMassMatrixNotTree), "mass matrix outside the dof tree's pattern");
    EXPECT_EQ(t.run(a), WbcStatus::kOk);
    t.M(21, 7) = t.M(7, 21) = 0.0;  // the same M on the pattern: the tree controller takes it
    WholeBodyController c(tree, s);
    EXPECT_EQ(t.run(c), WbcStatus::kOk);
  }
  WbcModel wrong = dense;
  wrong.dof_parent = parent;
  wrong.dof_parent[3] = 3;  // not before its child
  EXPECT_THROW(wrong.validate(), std::invalid_argument);
  wrong.dof_parent.resize(21);
  EXPECT_THROW(wrong.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace runsim::wbc
