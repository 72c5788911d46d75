/// \file qp_solver_test.cpp
/// Tests of the Goldfarb-Idnani QP solver against truths independent of it: hand-solved QPs,
/// problems with a known optimum by construction, KKT certificates computed here from the raw
/// data, a direct KKT solve for equality-only problems, and Farkas certificates for infeasible
/// problems.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <random>

#include "qp_test_problems.hpp"
#include "runsim/qp/qp_solver.hpp"

namespace runsim::qp {
namespace {

using testing::inf;
using testing::KnownProblem;
using testing::QpProblem;

/// KKT tolerance demanded by the issue (1e-8), applied to residuals scaled by the data's size
/// max(1, ||f||, ||H x||) for stationarity and max(1, |bound|) for primal feasibility, so that
/// problems with weights of 1e4 (footstep QP) and forces of 1e3 N (WBC QP) are held to the same
/// relative accuracy as O(1) problems.
constexpr double kKktTol = 1e-8;

QpStatus run(QpSolver& s, const QpProblem& p) {
  return s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub);
}

struct Kkt {
  double stat = 0, primal = 0, dual = 0, comp = 0;
  double worst() const { return std::max({stat, primal, dual, comp}); }
};

/// KKT residuals of the solver's (x, y, z) computed here from the raw data, scaled as kKktTol says.
Kkt kkt_of(const QpSolver& s, const QpProblem& p) {
  const int n = p.n();
  const Vec x = s.x();
  Kkt k;
  Vec g = p.H * x + p.f;
  const double scale = std::max({1.0, p.f.lpNorm<Eigen::Infinity>(), (p.H * x).lpNorm<Eigen::Infinity>()});
  if (p.A_eq.rows() > 0) g += p.A_eq.transpose() * s.y_eq();
  if (p.A.rows() > 0) g += p.A.transpose() * s.z_in();
  if (p.lb.size() > 0) g += s.z_box();
  k.stat = g.lpNorm<Eigen::Infinity>() / scale;
  for (int i = 0; i < p.A_eq.rows(); ++i)
    k.primal = std::max(k.primal, std::abs(p.A_eq.row(i).dot(x) - p.b_eq[i]) / std::max(1.0, std::abs(p.b_eq[i])));
  auto side = [&](double v, double lo, double hi, double z) {
    if (std::isfinite(lo)) k.primal = std::max(k.primal, (lo - v) / std::max(1.0, std::abs(lo)));
    if (std::isfinite(hi)) k.primal = std::max(k.primal, (v - hi) / std::max(1.0, std::abs(hi)));
    if (lo == hi) return;
    const double zs = z / scale;
    if (zs > 0) {
      if (!std::isfinite(hi)) k.dual = std::max(k.dual, zs);
      else k.comp = std::max(k.comp, zs * std::abs(hi - v));
    } else if (zs < 0) {
      if (!std::isfinite(lo)) k.dual = std::max(k.dual, -zs);
      else k.comp = std::max(k.comp, -zs * std::abs(v - lo));
    }
  };
  for (int i = 0; i < p.A.rows(); ++i) side(p.A.row(i).dot(x), p.l[i], p.u[i], s.z_in()[i]);
  for (int j = 0; j < p.lb.size(); ++j) side(x[j], p.lb[j], p.ub[j], s.z_box()[j]);
  (void)n;
  return k;
}

#define EXPECT_KKT(solver, prob)                                                          \
  do {                                                                                    \
    const Kkt k_ = kkt_of(solver, prob);                                                  \
    EXPECT_LE(k_.worst(), kKktTol) << "stationarity " << k_.stat << " primal " << k_.primal \
                                   << " dual " << k_.dual << " complementarity " << k_.comp \
                                   << " threshold " << kKktTol;                           \
  } while (0)

/// Check a Farkas certificate of infeasibility (header: infeasibility_certificate()).
void expect_certificate(const QpSolver& s, const QpProblem& p) {
  const int n = p.n();
  ASSERT_GT(s.num_conflicting(), 0);
  Vec sum_n = Vec::Zero(n);
  double sum_c = 0.0, nscale = 0.0;
  for (int k = 0; k < s.num_conflicting(); ++k) {
    const ConstraintId id = s.conflicting()[k];
    const double lam = s.infeasibility_certificate()[k];
    Vec a = Vec::Zero(n);
    double lo = 0, hi = 0;
    switch (id.kind) {
      case ConstraintKind::kEquality: a = p.A_eq.row(id.index).transpose(); lo = hi = p.b_eq[id.index]; break;
      case ConstraintKind::kInequality: a = p.A.row(id.index).transpose(); lo = p.l[id.index]; hi = p.u[id.index]; break;
      case ConstraintKind::kBound: a[id.index] = 1.0; lo = p.lb[id.index]; hi = p.ub[id.index]; break;
    }
    Vec nk = a;
    double ck = lo;
    if (id.side == ConstraintSide::kUpper) { nk = -a; ck = -hi; }
    if (id.side == ConstraintSide::kBoth) EXPECT_EQ(lo, hi) << "side kBoth on a non-equality";
    else EXPECT_GE(lam, 0.0) << "negative certificate weight on an inequality";
    sum_n += lam * nk;
    sum_c += lam * ck;
    nscale = std::max(nscale, std::abs(lam) * nk.lpNorm<Eigen::Infinity>());
  }
  // rounding of sum lambda n: relative 1e-9 of the largest term
  constexpr double kCertTol = 1e-9;
  EXPECT_LE(sum_n.lpNorm<Eigen::Infinity>(), kCertTol * std::max(1.0, nscale))
      << "certificate: ||sum lambda n|| " << sum_n.lpNorm<Eigen::Infinity>();
  EXPECT_GT(sum_c, 0.0) << "certificate: sum lambda c must be positive";
}

TEST(QpSolver, ConstructorRejectsBadMaxima) {
  EXPECT_THROW(QpSolver(0, 0, 0), std::invalid_argument);
  EXPECT_THROW(QpSolver(3, -1, 0), std::invalid_argument);
  EXPECT_THROW(QpSolver(3, 0, -2), std::invalid_argument);
}

// min 1/2 (x1^2 + x2^2) - x1 - x2  s.t.  x1 + x2 <= 1: by hand x = (1/2, 1/2), z = 1/2 (upper side).
TEST(QpSolver, HandSolvedTwoVariables) {
  QpSolver s(2, 0, 1);
  Mat H = Mat::Identity(2, 2);
  Vec f = -Vec::Ones(2);
  Mat A(1, 2);
  A << 1, 1;
  Vec l(1), u(1);
  l << -inf();
  u << 1;
  ASSERT_EQ(s.solve(H, f, Mat(0, 2), Vec(0), A, l, u, Vec(0), Vec(0)), QpStatus::kOptimal);
  EXPECT_NEAR(s.x()[0], 0.5, 1e-14);
  EXPECT_NEAR(s.x()[1], 0.5, 1e-14);
  EXPECT_NEAR(s.z_in()[0], 0.5, 1e-14);
  EXPECT_EQ(s.active_in()[0], 1);
  // same with the bound x1 >= 0.8: x = (0.8, 0.2), from x2 = 1 - x1 and
  // H x + f + z a + zb e1 = 0 -> z = 0.8, zb = -(0.8 - 1 + 0.8) = -0.6
  Vec lb(2), ub(2);
  lb << 0.8, -inf();
  ub << inf(), inf();
  ASSERT_EQ(s.solve(H, f, Mat(0, 2), Vec(0), A, l, u, lb, ub), QpStatus::kOptimal);
  EXPECT_NEAR(s.x()[0], 0.8, 1e-14);
  EXPECT_NEAR(s.x()[1], 0.2, 1e-14);
  EXPECT_NEAR(s.z_in()[0], 0.8, 1e-14);
  EXPECT_NEAR(s.z_box()[0], -0.6, 1e-14);
  EXPECT_EQ(s.active_box()[0], -1);
}

TEST(QpSolver, NoConstraintsIsNewtonStep) {
  std::mt19937 rng(1);
  for (int n : {1, 7, 30, 48}) {
    QpSolver s(n, 0, 0);
    Mat H = testing::random_spd(n, 1e3, rng);
    Vec f = testing::random_vec(n, rng);
    ASSERT_EQ(s.solve(H, f, Mat(0, n), Vec(0), Mat(0, n), Vec(0), Vec(0), Vec(0), Vec(0)), QpStatus::kOptimal);
    const Vec x_ref = -H.llt().solve(f);
    EXPECT_LE((s.x() - x_ref).lpNorm<Eigen::Infinity>(), 1e-10 * std::max(1.0, x_ref.lpNorm<Eigen::Infinity>()));
    EXPECT_EQ(s.iterations(), 0);
  }
}

// equality-only problems against a direct (LU) solve of the KKT system [H A'; A 0]
TEST(QpSolver, EqualityOnlyMatchesDirectKktSolve) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 5 + trial % 44;
    const int n_eq = trial % std::min(n, 21);
    QpSolver s(n, n_eq, 0);
    Mat H = testing::random_spd(n, 1e4, rng);
    Vec f = testing::random_vec(n, rng);
    Mat Aeq = testing::random_mat(n_eq, n, rng);
    Vec beq = testing::random_vec(n_eq, rng);
    ASSERT_EQ(s.solve(H, f, Aeq, beq, Mat(0, n), Vec(0), Vec(0), Vec(0), Vec(0)), QpStatus::kOptimal);
    Mat K = Mat::Zero(n + n_eq, n + n_eq);
    K.topLeftCorner(n, n) = H;
    K.topRightCorner(n, n_eq) = Aeq.transpose();
    K.bottomLeftCorner(n_eq, n) = Aeq;
    Vec rhs(n + n_eq);
    rhs << -f, beq;
    const Vec sol = K.fullPivLu().solve(rhs);
    // both solves are backward stable, so they agree to about cond(K) * eps * ||sol||;
    // tolerance 100 cond(K) eps (cond(K) from the singular values)
    const Eigen::JacobiSVD<Mat> svd(K);
    const double cond_k = svd.singularValues()(0) / svd.singularValues().tail(1)(0);
    const double tol = 100.0 * cond_k * 2.2e-16 * std::max(1.0, sol.lpNorm<Eigen::Infinity>());
    EXPECT_LE((s.x() - sol.head(n)).lpNorm<Eigen::Infinity>(), tol) << "trial " << trial << " cond " << cond_k;
    EXPECT_LE((s.y_eq() - sol.tail(n_eq)).lpNorm<Eigen::Infinity>(), tol) << "trial " << trial << " cond " << cond_k;
    QpProblem p{H, f, Aeq, beq, Mat(0, n), Vec(0), Vec(0), Vec(0), Vec(0)};
    EXPECT_KKT(s, p);
  }
}

// thousands of random problems of our sizes with a known optimum, multipliers and active set
TEST(QpSolver, KnownSolutionSweep) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, 1 << 30);
  int worst_trial = -1;
  double worst = 0.0;
  const int trials = 3000;
  for (int trial = 0; trial < trials; ++trial) {
    const int n = 10 + pick(rng) % 39;        // 10..48 variables
    const int n_eq = pick(rng) % std::min(21, n / 2);
    const int n_in = pick(rng) % 90;
    const bool box = pick(rng) % 2 == 0;
    const int room = n - n_eq;
    const int n_act_in = std::min(n_in, pick(rng) % (room / 2 + 1));
    const int n_act_box = box ? pick(rng) % (room - n_act_in + 1) : 0;
    const double cond = std::pow(10.0, (pick(rng) % 400) / 100.0);  // 1 .. 1e4
    const KnownProblem k = testing::known_solution(n, n_eq, n_in, n_act_in, n_act_box, box, cond, rng);
    QpSolver s(48, 20, 90);
    s.settings().warm_start = false;
    ASSERT_EQ(run(s, k.qp), QpStatus::kOptimal) << "trial " << trial;
    // x* is unique (H > 0); with independent active rows and strict complementarity the
    // multipliers and active set are too. Tolerance: cond(H) * 1e-12 (rounding amplified by cond).
    const double tol_x = 1e-12 * cond * 10.0;
    const double ex = (s.x() - k.x).lpNorm<Eigen::Infinity>();
    ASSERT_LE(ex, tol_x) << "trial " << trial << " n " << n << " cond " << cond;
    const double ez = std::max({(s.z_in() - k.z_in).lpNorm<Eigen::Infinity>(),
                                box ? (s.z_box() - k.z_box).lpNorm<Eigen::Infinity>() : 0.0,
                                (s.y_eq() - k.y_eq).lpNorm<Eigen::Infinity>()});
    // The multipliers solve N z = -(H x + f) over the active normals N (A_eq rows, active rows
    // and bounds), so the rounding error of x (tol_x) reaches them amplified by cond(N): the
    // tolerance is tol_x * max(100, cond(N)). cond(N) is only computed when the error exceeds
    // the cheap bound (rare: trial 2401 is a vertex, 17 active in 17 variables, cond(N) 6.6e3).
    if (ez > 100 * tol_x) {
      Mat N(n, 0);
      auto add_col = [&N](const Vec& c) {
        N.conservativeResize(Eigen::NoChange, N.cols() + 1);
        N.col(N.cols() - 1) = c;
      };
      for (int i = 0; i < n_eq; ++i) add_col(k.qp.A_eq.row(i).transpose());
      for (int i = 0; i < n_in; ++i)
        if (k.active_in[i] != 0) add_col(k.qp.A.row(i).transpose());
      if (box)
        for (int j = 0; j < n; ++j)
          if (k.active_box[j] != 0) add_col(Vec::Unit(n, j));
      const Vec sv = Eigen::JacobiSVD<Mat>(N).singularValues();
      const double cond_n = sv[0] / sv[sv.size() - 1];
      ASSERT_LE(ez, tol_x * std::max(100.0, cond_n)) << "multipliers, trial " << trial << ", cond(N) " << cond_n;
    }
    ASSERT_TRUE(s.active_in() == k.active_in) << "active rows, trial " << trial;
    if (box) {
      ASSERT_TRUE(s.active_box() == k.active_box) << "active bounds, trial " << trial;
    }
    const Kkt kk = kkt_of(s, k.qp);
    if (kk.worst() > worst) { worst = kk.worst(); worst_trial = trial; }
    ASSERT_LE(kk.worst(), kKktTol) << "trial " << trial;
    // the solver's own residual report agrees with ours (same quantities, unscaled)
    EXPECT_LE(s.kkt().primal, 1e-8 * std::max(1.0, k.qp.b_eq.size() ? k.qp.b_eq.lpNorm<Eigen::Infinity>() : 1.0) + 1e-8);
  }
  std::printf("known-solution sweep: %d problems, worst scaled KKT residual %.2e (trial %d)\n", trials, worst, worst_trial);
}

// footstep-like and WBC-like families: KKT certificates on thousands of problems
TEST(QpSolver, FootstepAndWbcFamiliesSatisfyKkt) {
  std::mt19937 rng(4);
  QpSolver s(48, 20, 90);
  int active_max = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const QpProblem p = testing::footstep_like(5, (trial % 200) / 200.0, rng, 0.08);
    const QpStatus st = run(s, p);
    ASSERT_EQ(st, QpStatus::kOptimal) << "footstep trial " << trial;
    EXPECT_KKT(s, p);
    active_max = std::max(active_max, static_cast<int>((s.active_in().array() != 0).count()));
  }
  std::printf("footstep family: up to %d active region rows\n", active_max);
  for (int n : {36, 48}) {
    for (int seq = 0; seq < 5; ++seq) {
      const testing::WbcSeed seed = testing::wbc_seed(n, rng);
      for (int trial = 0; trial < 200; ++trial) {
        const QpProblem p = testing::wbc_like(n, trial / 200.0, seed.D0, seed.D1, seed.ud, rng);
        ASSERT_EQ(run(s, p), QpStatus::kOptimal) << "wbc n " << n << " trial " << trial;
        EXPECT_KKT(s, p);
      }
    }
  }
}

// degenerate problems: more constraints active at x* than variables (primal degeneracy), weakly
// active constraints (zero multiplier at the bound), duplicated active rows
TEST(QpSolver, DegenerateProblemsReachKkt) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = 10 + trial % 30;
    const int n_act = n / 3;
    KnownProblem k = testing::known_solution(n, 0, 2 * n, n_act, 0, true, 1e2, rng);
    QpProblem p = k.qp;
    const Vec ax = p.A * k.x;
    // add n + 3 extra rows through x* with zero multiplier (weakly active): degenerate vertex
    const int extra = n + 3;
    Mat A2(p.A.rows() + extra + 3, n);
    Vec l2(A2.rows()), u2(A2.rows());
    A2.topRows(p.A.rows()) = p.A;
    l2.head(p.A.rows()) = p.l;
    u2.head(p.A.rows()) = p.u;
    for (int e = 0; e < extra; ++e) {
      const Vec a = testing::random_vec(n, rng);
      A2.row(p.A.rows() + e) = a.transpose();
      l2[p.A.rows() + e] = -inf();
      u2[p.A.rows() + e] = a.dot(k.x) + (e % 2 ? 0.0 : 1e-14);
    }
    // duplicate three active rows (if any)
    int dup = 0;
    for (int i = 0; i < p.A.rows() && dup < 3; ++i) {
      if (k.active_in[i] == 0) continue;
      const int r = p.A.rows() + extra + dup;
      A2.row(r) = p.A.row(i);
      l2[r] = p.l[i];
      u2[r] = p.u[i];
      ++dup;
    }
    for (; dup < 3; ++dup) {  // pad with duplicates of an inactive row
      const int r = p.A.rows() + extra + dup;
      A2.row(r) = p.A.row(0);
      l2[r] = p.l[0];
      u2[r] = p.u[0];
    }
    p.A = A2;
    p.l = l2;
    p.u = u2;
    (void)ax;
    QpSolver s(n, 0, static_cast<int>(A2.rows()));
    ASSERT_EQ(run(s, p), QpStatus::kOptimal) << "trial " << trial;
    EXPECT_KKT(s, p);
    // x* still optimal (the added rows are satisfied at x* and cannot improve it)
    EXPECT_LE((s.x() - k.x).lpNorm<Eigen::Infinity>(), 1e-8) << "trial " << trial;
  }
}

// Anti-cycling (class comment of QpSolver): Beale's classical cycling example (E. M. L. Beale,
// "Cycling in the dual simplex algorithm", 1955: the simplex method with the most-negative
// reduced-cost rule cycles at its degenerate origin), written as a QP with a small Hessian eps I,
// solved cold and warm from every guess of its three general rows, and a highly degenerate
// vertex family (2n rows through x*, most with zero multiplier, duplicated rows) solved from
// wrong warm guesses. Each solve must be optimal (KKT from the raw data) well inside the
// iteration limit, and the sweep must contain zero-length steps, so the rules are exercised.
TEST(QpSolver, DegenerateStepsDoNotCycle) {
  // Beale: min -3/4 x1 + 150 x2 - 1/50 x3 + 6 x4
  //   s.t. 1/4 x1 - 60 x2 - 1/25 x3 + 9 x4 <= 0,  1/2 x1 - 90 x2 - 1/50 x3 + 3 x4 <= 0,  x3 <= 1,
  //        x >= 0.  LP optimum x = (1/25, 0, 1, 0), objective -1/20.
  const int n = 4;
  Mat A(3, n);
  A << 0.25, -60.0, -1.0 / 25.0, 9.0,  //
      0.5, -90.0, -1.0 / 50.0, 3.0,    //
      0.0, 0.0, 1.0, 0.0;
  const Vec l = Vec::Constant(3, -inf());
  const Vec u = (Vec(3) << 0.0, 0.0, 1.0).finished();
  const Vec c = (Vec(4) << -0.75, 150.0, -1.0 / 50.0, 6.0).finished();
  const Vec lb = Vec::Zero(n), ub = Vec::Constant(n, inf());
  const int limit = 50;  // generous: the working set has at most 4 members, 7 constraints exist
  int degenerate = 0;
  // eps >= 1e-3: the dual method starts from x0 = -c / eps (|x0| <= 1.5e5), whose rounding
  // (|x0| * 1e-16) must stay below the 1e-8 KKT tolerance; at eps = 1e-6 it is 3e-8
  for (const double eps : {1e-3, 1e-2, 1e-1}) {
    const QpProblem p{eps * Mat::Identity(n, n), c, Mat(0, n), Vec(0), A, l, u, lb, ub};
    for (int guess = -1; guess < 27; ++guess) {
      QpSolver s(n, 0, 3);
      s.settings().max_iterations = limit;
      if (guess >= 0) {
        Eigen::VectorXi gi(3);
        for (int i = 0, g = guess; i < 3; ++i, g /= 3) gi[i] = g % 3 - 1;
        s.set_warm_start(gi, Eigen::VectorXi::Constant(n, -1));  // all x >= 0 active: the origin
      }
      ASSERT_EQ(run(s, p), QpStatus::kOptimal) << "eps " << eps << " guess " << guess;
      EXPECT_KKT(s, p);
      EXPECT_LT(s.iterations(), limit);
      degenerate += s.degenerate_steps();
      // the QP optimum tends to the LP optimum as eps -> 0: objective within eps * ||x||^2 / 2
      // of -1/20 (the QP objective is at most the LP optimum's plus eps/2 ||x_LP||^2)
      const double lp = c.dot(s.x());
      EXPECT_LE(lp, -0.05 + eps * 0.5 * (1.0 + 1.0 / 625.0) + 1e-12) << "eps " << eps;
    }
  }
  // degenerate vertices with wrong warm guesses
  std::mt19937 rng(17);
  for (int trial = 0; trial < 300; ++trial) {
    const int m = 8 + trial % 12;
    KnownProblem k = testing::known_solution(m, 0, m, m / 4, 0, true, 1e2, rng);
    QpProblem p = k.qp;
    const int base = static_cast<int>(p.A.rows()), extra = 2 * m;
    Mat A2(base + extra, m);
    Vec l2(base + extra), u2(base + extra);
    A2.topRows(base) = p.A;
    l2.head(base) = p.l;
    u2.head(base) = p.u;
    for (int e = 0; e < extra; ++e) {
      // rows through x* (zero multiplier), every third one a copy of an earlier one
      const Vec a = e % 3 == 2 ? Vec(A2.row(base + e - 1).transpose()) : testing::random_vec(m, rng);
      A2.row(base + e) = a.transpose();
      l2[base + e] = -inf();
      u2[base + e] = a.dot(k.x);
    }
    p.A = A2;
    p.l = l2;
    p.u = u2;
    QpSolver s(m, 0, base + extra);
    const int limit2 = 10 * (m + base + extra);
    s.settings().max_iterations = limit2;
    Eigen::VectorXi gi(base + extra);
    for (int i = 0; i < gi.size(); ++i) gi[i] = static_cast<int>(rng() % 3) - 1;
    s.set_warm_start(gi, Eigen::VectorXi::Zero(m));
    ASSERT_EQ(run(s, p), QpStatus::kOptimal) << "trial " << trial;
    EXPECT_KKT(s, p);
    EXPECT_LE((s.x() - k.x).lpNorm<Eigen::Infinity>(), 1e-8) << "trial " << trial;
    EXPECT_LT(s.iterations(), limit2);
    degenerate += s.degenerate_steps();
  }
  EXPECT_GT(degenerate, 0) << "no zero-length step occurred: the test does not exercise the rules";
  std::printf("degenerate-step sweep: %d zero-length steps in total\n", degenerate);
}

TEST(QpSolver, AllBoundsActive) {
  std::mt19937 rng(6);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 5 + trial % 44;
    const KnownProblem k = testing::known_solution(n, 0, 10, 0, n, true, 1e3, rng);
    QpSolver s(n, 0, 10);
    ASSERT_EQ(run(s, k.qp), QpStatus::kOptimal);
    EXPECT_LE((s.x() - k.x).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_TRUE(s.active_box() == k.active_box);
    EXPECT_KKT(s, k.qp);
  }
}

TEST(QpSolver, ZeroRows) {
  QpSolver s(3, 1, 3);
  Mat H = Mat::Identity(3, 3);
  Vec f(3);
  f << 1, -2, 3;
  Mat A = Mat::Zero(3, 3);
  A(1, 0) = 1.0;  // row 1: x0 <= -2 (active)
  Vec l(3), u(3);
  l << -1, -inf(), 0;  // rows 0 and 2 are zero rows with l <= 0 <= u: feasible, ignored
  u << 1, -2, 0;
  Mat Aeq = Mat::Zero(1, 3);  // zero equality row with b = 0: consistent
  Vec beq = Vec::Zero(1);
  ASSERT_EQ(s.solve(H, f, Aeq, beq, A, l, u, Vec(0), Vec(0)), QpStatus::kOptimal);
  EXPECT_NEAR(s.x()[0], -2.0, 1e-14);
  EXPECT_NEAR(s.x()[1], 2.0, 1e-14);
  EXPECT_NEAR(s.x()[2], -3.0, 1e-14);
  EXPECT_NEAR(s.z_in()[1], 1.0, 1e-14);  // H x + f + z a = 0 -> -2 + 1 + z = 0
  // a zero row with 0 < l: infeasible, named alone
  l[0] = 0.5;
  ASSERT_EQ(s.solve(H, f, Aeq, beq, A, l, u, Vec(0), Vec(0)), QpStatus::kInfeasible);
  ASSERT_EQ(s.num_conflicting(), 1);
  EXPECT_EQ(s.conflicting()[0].kind, ConstraintKind::kInequality);
  EXPECT_EQ(s.conflicting()[0].index, 0);
  EXPECT_EQ(s.conflicting()[0].side, ConstraintSide::kLower);
  EXPECT_TRUE(s.x().allFinite());
  // a zero equality row with b != 0: infeasible
  l[0] = -1;
  beq[0] = 1e-3;
  ASSERT_EQ(s.solve(H, f, Aeq, beq, A, l, u, Vec(0), Vec(0)), QpStatus::kInfeasible);
  ASSERT_EQ(s.num_conflicting(), 1);
  EXPECT_EQ(s.conflicting()[0].kind, ConstraintKind::kEquality);
}

// l = u rows and lb = ub bounds are equalities: same answer as writing them in A_eq
TEST(QpSolver, EqualRowsActAsEqualities) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 8 + trial % 30;
    const int m = 1 + trial % 5;
    KnownProblem k = testing::known_solution(n, 0, 20, 3, 0, false, 1e2, rng);
    QpProblem p = k.qp;
    QpProblem pe = p;
    // make rows 0..m-1 equalities l = u = a'x_t at some value, both ways
    const Vec xt = testing::random_vec(n, rng);
    pe.A_eq = p.A.topRows(m);
    pe.b_eq = p.A.topRows(m) * xt;
    pe.A = p.A.bottomRows(20 - m);
    pe.l = p.l.tail(20 - m);
    pe.u = p.u.tail(20 - m);
    p.l.head(m) = pe.b_eq;
    p.u.head(m) = pe.b_eq;
    QpSolver s1(n, 0, 20), s2(n, m, 20);
    const QpStatus st1 = run(s1, p), st2 = run(s2, pe);
    ASSERT_EQ(st1, st2);
    if (st1 != QpStatus::kOptimal) continue;
    EXPECT_LE((s1.x() - s2.x()).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_LE((s1.z_in().head(m) - s2.y_eq()).lpNorm<Eigen::Infinity>(), 1e-8);
    for (int i = 0; i < m; ++i) EXPECT_EQ(s1.active_in()[i], 2);
    EXPECT_KKT(s1, p);
  }
  // lb = ub fixes the variable
  QpSolver s(3, 0, 0);
  Mat H = Mat::Identity(3, 3);
  Vec f = Vec::Ones(3), lb(3), ub(3);
  lb << 0.25, -inf(), -1;
  ub << 0.25, inf(), 1;
  ASSERT_EQ(s.solve(H, f, Mat(0, 3), Vec(0), Mat(0, 3), Vec(0), Vec(0), lb, ub), QpStatus::kOptimal);
  EXPECT_EQ(s.x()[0], 0.25);
  EXPECT_NEAR(s.z_box()[0], -1.25, 1e-14);
  EXPECT_EQ(s.active_box()[0], 2);
}

// redundant (dependent, consistent) equalities are skipped; inconsistent ones are infeasible
TEST(QpSolver, RedundantAndInconsistentEqualities) {
  std::mt19937 rng(8);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 10 + trial % 20;
    Mat H = testing::random_spd(n, 1e2, rng);
    Vec f = testing::random_vec(n, rng);
    Mat A0 = testing::random_mat(4, n, rng);
    Vec x0 = testing::random_vec(n, rng);
    Mat Aeq(6, n);
    Aeq.topRows(4) = A0;
    Aeq.row(4) = A0.row(0) + 2.0 * A0.row(2);
    Aeq.row(5) = A0.row(1);
    Vec beq = Aeq * x0;
    QpSolver s(n, 6, 0);
    ASSERT_EQ(s.solve(H, f, Aeq, beq, Mat(0, n), Vec(0), Vec(0), Vec(0), Vec(0)), QpStatus::kOptimal);
    EXPECT_LE((Aeq * s.x() - beq).lpNorm<Eigen::Infinity>(), 1e-10);
    // reference: solve with the 4 independent rows
    QpSolver s4(n, 4, 0);
    ASSERT_EQ(s4.solve(H, f, A0, beq.head(4), Mat(0, n), Vec(0), Vec(0), Vec(0), Vec(0)), QpStatus::kOptimal);
    EXPECT_LE((s.x() - s4.x()).lpNorm<Eigen::Infinity>(), 1e-9);
    QpProblem p{H, f, Aeq, beq, Mat(0, n), Vec(0), Vec(0), Vec(0), Vec(0)};
    EXPECT_KKT(s, p);
    // inconsistent: perturb the dependent row's right-hand side
    beq[4] += 1e-3;
    p.b_eq = beq;
    ASSERT_EQ(s.solve(H, f, Aeq, beq, Mat(0, n), Vec(0), Vec(0), Vec(0), Vec(0)), QpStatus::kInfeasible);
    expect_certificate(s, p);
    EXPECT_EQ(s.num_conflicting(), 3);  // rows 4, 0 and 2
  }
}

// The initial working set (equality-type rows, then the warm guess) is factorised as one
// blocked QR with J formed lazily: with a warm guess present, dependent equalities (A_eq rows
// and an l = u row dependent on them), a dependent guessed row and lb = ub bounds must give the
// cold answer, and an inconsistent dependent equality must be reported with a certificate that
// names equality-type rows only (the guess is not part of the conflict).
TEST(QpSolver, InitialWorkingSetWithWarmGuessAndDependentRows) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 12 + trial % 20;
    const int n_in = 30;
    Mat H = testing::random_spd(n, 1e2, rng);
    Vec f = 10.0 * testing::random_vec(n, rng);
    Mat A0 = testing::random_mat(4, n, rng);
    Vec x0 = testing::random_vec(n, rng);
    Mat Aeq(5, n);
    Aeq.topRows(4) = A0;
    Aeq.row(4) = A0.row(0) - A0.row(3);
    Vec beq = Aeq * x0;
    Mat A = testing::random_mat(n_in, n, rng);
    A.row(0) = A0.row(1) + A0.row(2);  // an l = u row dependent on A_eq
    A.row(1) = A.row(2);               // a duplicated row (guessed twice below)
    Vec ax = A * x0;
    Vec l = ax - Vec::Constant(n_in, 0.3), u = ax + Vec::Constant(n_in, 0.2);
    l[0] = u[0] = ax[0];
    Vec lb = x0 - Vec::Constant(n, 0.5), ub = x0 + Vec::Constant(n, 0.5);
    lb[3] = ub[3] = x0[3];  // a fixed variable
    QpProblem p{H, f, Aeq, beq, A, l, u, lb, ub};
    QpSolver cold(n, 5, n_in);
    cold.settings().warm_start = false;
    ASSERT_EQ(run(cold, p), QpStatus::kOptimal) << "trial " << trial;
    QpSolver warm(n, 5, n_in);
    Eigen::VectorXi g_in = Eigen::VectorXi::Zero(n_in), g_box = Eigen::VectorXi::Zero(n);
    for (int i = 1; i < n_in; ++i) g_in[i] = static_cast<int>(rng() % 3) - 1;  // a wrong guess
    g_in[1] = g_in[2] = 1;
    for (int j = 0; j < n; ++j) g_box[j] = static_cast<int>(rng() % 3) - 1;
    warm.set_warm_start(g_in, g_box);
    ASSERT_EQ(run(warm, p), QpStatus::kOptimal) << "trial " << trial;
    EXPECT_KKT(warm, p);
    // unique optimum (H > 0); 1e-9: cond(H) 1e2 times the rounding of two solution paths
    EXPECT_LE((warm.x() - cold.x()).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
    // the same problem again from the optimal active set: no iterations
    ASSERT_EQ(run(warm, p), QpStatus::kOptimal);
    EXPECT_EQ(warm.iterations(), 0) << "trial " << trial;
    // inconsistent dependent equality, still with the warm guess of the previous solve
    p.b_eq[4] += 1e-3;
    ASSERT_EQ(run(warm, p), QpStatus::kInfeasible) << "trial " << trial;
    expect_certificate(warm, p);
    for (int k = 0; k < warm.num_conflicting(); ++k)
      EXPECT_EQ(warm.conflicting()[k].side, ConstraintSide::kBoth) << "trial " << trial;
    EXPECT_EQ(warm.num_conflicting(), 3);  // A_eq rows 4, 0 and 3
  }
}

// infeasible problems: reported, with a verified Farkas certificate naming the conflicting rows
TEST(QpSolver, InfeasibleProblemsAreReportedWithCertificate) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int count = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const int n = 5 + trial % 40;
    const int n_in = 10 + trial % 60;
    KnownProblem k = testing::known_solution(n, trial % 4, n_in, 2, 0, true, 1e2, rng);
    QpProblem p = k.qp;
    // a conflicting pair: a'x >= c + delta and a combination of rows forcing a'x <= c
    const int mode = trial % 3;
    const Vec a = testing::random_vec(n, rng);
    const double c = a.dot(k.x);
    const int r = static_cast<int>(p.A.rows());
    p.A.conservativeResize(r + 3, n);
    p.l.conservativeResize(r + 3);
    p.u.conservativeResize(r + 3);
    if (mode == 0) {  // two parallel rows with disjoint ranges
      p.A.row(r) = a.transpose();
      p.l[r] = c + 0.1;
      p.u[r] = inf();
      p.A.row(r + 1) = -2.0 * a.transpose();
      p.l[r + 1] = -inf();
      p.u[r + 1] = -2.0 * c - 0.5;  // -2 a'x <= -2c - .5  <=> a'x >= c + .25: consistent
      p.A.row(r + 2) = a.transpose();
      p.l[r + 2] = -inf();
      p.u[r + 2] = c;  // a'x <= c contradicts a'x >= c + 0.1
    } else {  // a row contradicting a sum of two others
      const Vec b = testing::random_vec(n, rng);
      p.A.row(r) = a.transpose();
      p.l[r] = c;
      p.u[r] = inf();
      p.A.row(r + 1) = b.transpose();
      p.l[r + 1] = b.dot(k.x);
      p.u[r + 1] = inf();
      p.A.row(r + 2) = (a + b).transpose();
      p.l[r + 2] = -inf();
      p.u[r + 2] = a.dot(k.x) + b.dot(k.x) - (mode == 1 ? 0.2 : 1e-4);
    }
    QpSolver s(n, 4, r + 3);
    const QpStatus st = run(s, p);
    ASSERT_EQ(st, QpStatus::kInfeasible) << "trial " << trial;
    expect_certificate(s, p);
    EXPECT_TRUE(s.x().allFinite());
    ++count;
  }
  // bounds against a row: x0 + x1 >= 3 with x0, x1 <= 1
  QpSolver s(2, 0, 1);
  Mat A(1, 2);
  A << 1, 1;
  Vec l(1), u(1), lb = Vec::Constant(2, -inf()), ub = Vec::Ones(2);
  l << 3;
  u << inf();
  QpProblem p{Mat::Identity(2, 2), Vec::Zero(2), Mat(0, 2), Vec(0), A, l, u, lb, ub};
  ASSERT_EQ(run(s, p), QpStatus::kInfeasible);
  expect_certificate(s, p);
  EXPECT_EQ(s.num_conflicting(), 3);
  EXPECT_GT(count, 0);
}

TEST(QpSolver, InvalidInputIsReported) {
  QpSolver s(3, 1, 2);
  Mat H = Mat::Identity(3, 3);
  Vec f = Vec::Ones(3);
  Mat A = Mat::Ones(2, 3);
  Vec l = -Vec::Ones(2), u = Vec::Ones(2);
  auto check = [&](const Mat& H_, const Vec& f_, const Mat& A_, const Vec& l_, const Vec& u_, QpStatus want) {
    EXPECT_EQ(s.solve(H_, f_, Mat(0, 3), Vec(0), A_, l_, u_, Vec(0), Vec(0)), want);
    EXPECT_TRUE(s.x().allFinite());
  };
  Mat Hn = H;
  Hn(1, 2) = std::nan("");
  check(Hn, f, A, l, u, QpStatus::kInvalidInput);
  // in the unread lower triangle too (the upper one of a C-order H passed as its transpose),
  // and Inf on and off the diagonal
  for (const auto& [r, c] : {std::pair{2, 1}, std::pair{0, 0}, std::pair{0, 2}}) {
    for (const double bad : {std::nan(""), inf(), -inf()}) {
      Mat Hb = H;
      Hb(r, c) = bad;
      check(Hb, f, A, l, u, QpStatus::kInvalidInput);
    }
  }
  Vec fn = f;
  fn[0] = inf();
  check(H, fn, A, l, u, QpStatus::kInvalidInput);
  Vec ln = l;
  ln[1] = std::nan("");
  check(H, f, A, ln, u, QpStatus::kInvalidInput);
  Vec lbig = l;
  lbig[0] = 2.0;  // l > u
  check(H, f, A, lbig, u, QpStatus::kInvalidInput);
  check(Mat::Identity(2, 2), f, A, l, u, QpStatus::kInvalidInput);  // size mismatch
  check(Mat::Identity(4, 4), Vec::Ones(4), Mat::Ones(2, 4), l, u, QpStatus::kInvalidInput);  // above max_n
  // NaN / Inf in A (checked through A x, so also where x = 0 and the row is an l = u row) and
  // in A_eq, cold and warm, H unchanged (so not re-checked) and changed
  for (const double bad : {std::nan(""), inf(), -inf()}) {
    for (int warm = 0; warm < 2; ++warm) {
      s.settings().warm_start = warm == 1;
      Mat An = A;
      An(1, 2) = bad;
      check(H, f, An, l, u, QpStatus::kInvalidInput);
      check(H, Vec::Zero(3), An, l, u, QpStatus::kInvalidInput);  // x0 = 0: Inf * 0
      Vec le = l, ue = u;
      le[1] = ue[1] = 0.5;  // the bad row as an equality-type row
      check(H, f, An, le, ue, QpStatus::kInvalidInput);
      check(2.0 * H, f, An, le, ue, QpStatus::kInvalidInput);
      Mat Ae = Mat::Ones(1, 3);
      Ae(0, 0) = bad;
      EXPECT_EQ(s.solve(H, f, Ae, Vec::Ones(1), A, l, u, Vec(0), Vec(0)), QpStatus::kInvalidInput);
      EXPECT_TRUE(s.x().allFinite());
      // and the solver recovers on good data
      check(H, f, A, l, u, QpStatus::kOptimal);
    }
  }
  s.settings().warm_start = true;
  Mat Hs = Mat::Zero(3, 3);
  Hs(0, 0) = 1.0;
  check(Hs, f, A, l, u, QpStatus::kNotPositiveDefinite);
  Mat Hneg = -H;
  check(Hneg, f, A, l, u, QpStatus::kNotPositiveDefinite);
  // regularisation makes the semi-definite H usable
  s.settings().regularization = 1e-6;
  check(Hs, f, A, l, u, QpStatus::kOptimal);
  EXPECT_STREQ(to_string(QpStatus::kInfeasible), "infeasible");
}

TEST(QpSolver, WarmStartFromWrongActiveSetReachesOptimum) {
  std::mt19937 rng(10);
  std::uniform_int_distribution<int> pick(-1, 1);
  for (int trial = 0; trial < 500; ++trial) {
    const int n = 10 + trial % 39;
    const int n_in = 20 + trial % 60;
    const KnownProblem k = testing::known_solution(n, trial % 8, n_in, n / 4, n / 4, true, 1e3, rng);
    QpSolver s(n, 8, n_in);
    Eigen::VectorXi wa(n_in), wb(n);
    for (int i = 0; i < n_in; ++i) wa[i] = pick(rng);
    for (int j = 0; j < n; ++j) wb[j] = pick(rng);
    s.set_warm_start(wa, wb);
    ASSERT_EQ(run(s, k.qp), QpStatus::kOptimal) << "trial " << trial;
    EXPECT_LE((s.x() - k.x).lpNorm<Eigen::Infinity>(), 1e-8);
    EXPECT_TRUE(s.active_in() == k.active_in);
    EXPECT_KKT(s, k.qp);
    // re-solving the same problem warm takes no iterations
    ASSERT_EQ(run(s, k.qp), QpStatus::kOptimal);
    EXPECT_EQ(s.iterations(), 0);
    EXPECT_LE((s.x() - k.x).lpNorm<Eigen::Infinity>(), 1e-8);
  }
}

// along slowly varying sequences, warm solves take no more iterations than cold ones
TEST(QpSolver, WarmStartAlongSequencesIsCheap) {
  std::mt19937 rng(11);
  QpSolver warm(48, 20, 90), cold(48, 20, 90);
  cold.settings().warm_start = false;
  long it_warm = 0, it_cold = 0;
  int solves = 0, over2 = 0;
  for (int seq = 0; seq < 4; ++seq) {
    const testing::WbcSeed seed = testing::wbc_seed(36 + 12 * (seq % 2), rng);
    std::mt19937 rng_f(100 + seq);
    for (int t = 0; t < 200; ++t) {
      const QpProblem p = seq < 2 ? testing::wbc_like(36 + 12 * (seq % 2), t / 200.0, seed.D0, seed.D1, seed.ud, rng)
                                  : [&] { std::mt19937 r2(seq); return testing::footstep_like(5, t / 200.0, r2, 0.1); }();
      ASSERT_EQ(run(warm, p), QpStatus::kOptimal);
      ASSERT_EQ(run(cold, p), QpStatus::kOptimal);
      EXPECT_LE((warm.x() - cold.x()).lpNorm<Eigen::Infinity>(), 1e-8 * std::max(1.0, cold.x().lpNorm<Eigen::Infinity>()));
      EXPECT_KKT(warm, p);
      if (t > 0) {
        it_warm += warm.iterations();
        it_cold += cold.iterations();
        over2 += warm.iterations() > 2;
        ++solves;
      }
    }
  }
  std::printf("sequences: mean iterations warm %.2f cold %.2f, warm > 2 iterations in %d of %d\n",
              double(it_warm) / solves, double(it_cold) / solves, over2, solves);
  EXPECT_LE(it_warm, it_cold);
  // "a warm solve should usually take 0-2 iterations": at least 90 % of them
  EXPECT_LE(over2, solves / 10);
}

// the iteration limit stops with a finite iterate that still satisfies stationarity
// (the dual method keeps H x + f = N u along every step)
TEST(QpSolver, IterationLimit) {
  std::mt19937 rng(12);
  const KnownProblem k = testing::known_solution(30, 0, 60, 12, 6, true, 10.0, rng);
  QpSolver s(30, 0, 60);
  s.settings().max_iterations = 3;
  ASSERT_EQ(run(s, k.qp), QpStatus::kMaxIterations);
  EXPECT_EQ(s.iterations(), 3);
  EXPECT_TRUE(s.x().allFinite());
  const Kkt kk = kkt_of(s, k.qp);
  EXPECT_LE(kk.stat, kKktTol);
  EXPECT_GT(kk.primal, kKktTol);  // not yet feasible
  s.settings().max_iterations = 1000;
  ASSERT_EQ(run(s, k.qp), QpStatus::kOptimal);  // warm from the partial working set
  EXPECT_LE((s.x() - k.x).lpNorm<Eigen::Infinity>(), 1e-9);
}

// kkt() is the solver's own report, from passes that visit only the working set (and the candidate
// of an interrupted step 2) and that skip the primal pass where step 1 saw no side violated at the
// same x: it must equal the residuals computed here from the raw data and the solver's (x, y, z),
// unscaled, at the optimum (cold and warm, with equality-type rows l = u and bounds lb = ub among
// the constraints) and at the iteration limit (infeasible x, the candidate's multiplier outside the
// working set)
TEST(QpSolver, KktReportEqualsTheResidualsOfTheData) {
  std::mt19937 rng(31);
  auto expect_report = [](const QpSolver& s, const QpProblem& p, const std::string& what) {
    const Vec x = s.x();
    Vec g = p.H * x + s.settings().regularization * x + p.f;
    const double scale = std::max({1.0, (p.H * x).lpNorm<Eigen::Infinity>(), p.f.lpNorm<Eigen::Infinity>()});
    if (p.A_eq.rows() > 0) g += p.A_eq.transpose() * s.y_eq();
    if (p.A.rows() > 0) g += p.A.transpose() * s.z_in();
    if (p.lb.size() > 0) g += s.z_box();
    double primal = 0.0, dual = 0.0, comp = 0.0;
    for (int i = 0; i < p.A_eq.rows(); ++i) primal = std::max(primal, std::abs(p.A_eq.row(i).dot(x) - p.b_eq[i]));
    auto side = [&](double v, double lo, double hi, double z) {
      if (std::isfinite(lo)) primal = std::max(primal, lo - v);
      if (std::isfinite(hi)) primal = std::max(primal, v - hi);
      if (lo == hi) return;  // equality-type: a multiplier of either sign
      if (z > 0.0) {
        if (!std::isfinite(hi)) dual = std::max(dual, z);
        else comp = std::max(comp, z * std::abs(hi - v));
      } else if (z < 0.0) {
        if (!std::isfinite(lo)) dual = std::max(dual, -z);
        else comp = std::max(comp, -z * std::abs(v - lo));
      }
    };
    for (int i = 0; i < p.A.rows(); ++i) side(p.A.row(i).dot(x), p.l[i], p.u[i], s.z_in()[i]);
    for (int j = 0; j < p.lb.size(); ++j) side(x[j], p.lb[j], p.ub[j], s.z_box()[j]);
    const KktResiduals& k = s.kkt();
    // the same sums in another order: rounding of the O(scale) terms only
    EXPECT_NEAR(k.stationarity, g.lpNorm<Eigen::Infinity>(), 1e-12 * scale) << what;
    EXPECT_NEAR(k.primal, primal, 1e-12 * scale) << what;
    EXPECT_NEAR(k.dual, dual, 1e-12 * scale) << what;
    EXPECT_NEAR(k.complementarity, comp, 1e-12 * scale) << what;
  };
  int limited = 0, candidate = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const std::string what = "trial " + std::to_string(trial);
    KnownProblem k = testing::known_solution(20, trial % 3, 40, 6, 3, true, 10.0, rng);
    QpProblem& p = k.qp;
    // two inactive rows and one inactive bound made equality-type at x* (the optimum stays x*,
    // their multipliers 0): the l = u / lb = ub searches of the solve run
    int made = 0;
    for (int i = 0; i < p.A.rows() && made < 2; ++i)
      if (k.active_in[i] == 0) {
        p.l[i] = p.u[i] = p.A.row(i).dot(k.x);
        ++made;
      }
    for (int j = 0; j < p.lb.size(); ++j)
      if (k.active_box[j] == 0) {
        p.lb[j] = p.ub[j] = k.x[j];
        break;
      }
    QpSolver s(20, p.A_eq.rows(), 40);
    ASSERT_EQ(run(s, p), QpStatus::kOptimal) << what;
    ASSERT_LE((s.x() - k.x).lpNorm<Eigen::Infinity>(), 1e-8) << what;
    expect_report(s, p, what + " cold");
    ASSERT_EQ(run(s, p), QpStatus::kOptimal) << what;  // warm: the working set from the start
    expect_report(s, p, what + " warm");
    // the plain problem (no equality-type rows) stopped after 1, 2, ... iterations: x infeasible,
    // and where the limit came after a partial step the candidate carries a multiplier (its row
    // inactive: a complementarity term) from outside the working set
    const KnownProblem plain = testing::known_solution(20, 0, 40, 12, 6, true, 10.0, rng);
    for (int limit = 1; limit <= 12; ++limit) {
      QpSolver t(20, 0, 40);
      t.settings().max_iterations = limit;
      if (run(t, plain.qp) != QpStatus::kMaxIterations) continue;
      ++limited;
      candidate += t.kkt().complementarity > 1e-9;
      expect_report(t, plain.qp, what + " at the iteration limit " + std::to_string(limit));
      EXPECT_GT(t.kkt().primal, 1e-6) << what;  // not yet feasible: the primal pass ran
    }
  }
  EXPECT_GE(limited, 300);
  EXPECT_GE(candidate, 1);  // measured: 480 limited solves, 19 with the candidate's multiplier
}

TEST(QpSolver, RowMajorMatchesColumnMajor) {
  std::mt19937 rng(13);
  for (int trial = 0; trial < 100; ++trial) {
    const KnownProblem k = testing::known_solution(20, 5, 40, 5, 3, true, 1e2, rng);
    const QpProblem& p = k.qp;
    QpSolver a(20, 5, 40), b(20, 5, 40);
    ASSERT_EQ(run(a, p), QpStatus::kOptimal);
    const RowMat Aeq = p.A_eq, A = p.A;
    const RowMat Hr = p.H;
    ASSERT_EQ(b.solve_row_major(Hr.transpose(), p.f, Aeq, p.b_eq, A, p.l, p.u, p.lb, p.ub), QpStatus::kOptimal);
    EXPECT_LE((a.x() - b.x()).lpNorm<Eigen::Infinity>(), 1e-12);
    EXPECT_EQ(a.iterations(), b.iterations());
  }
}

// the Hessian cache must notice a changed H (same size) and a changed regularisation
TEST(QpSolver, HessianCacheFollowsChanges) {
  std::mt19937 rng(14);
  QpSolver s(10, 0, 0);
  for (int trial = 0; trial < 20; ++trial) {
    Mat H = testing::random_spd(10, 10.0, rng);
    const Vec f = testing::random_vec(10, rng);
    ASSERT_EQ(s.solve(H, f, Mat(0, 10), Vec(0), Mat(0, 10), Vec(0), Vec(0), Vec(0), Vec(0)), QpStatus::kOptimal);
    EXPECT_LE((H * s.x() + f).lpNorm<Eigen::Infinity>(), 1e-12);
    H(3, 3) += 0.5;
    ASSERT_EQ(s.solve(H, f, Mat(0, 10), Vec(0), Mat(0, 10), Vec(0), Vec(0), Vec(0), Vec(0)), QpStatus::kOptimal);
    EXPECT_LE((H * s.x() + f).lpNorm<Eigen::Infinity>(), 1e-12);
    s.settings().regularization = 0.25;
    ASSERT_EQ(s.solve(H, f, Mat(0, 10), Vec(0), Mat(0, 10), Vec(0), Vec(0), Vec(0), Vec(0)), QpStatus::kOptimal);
    EXPECT_LE(((H + 0.25 * Mat::Identity(10, 10)) * s.x() + f).lpNorm<Eigen::Infinity>(), 1e-12);
    s.settings().regularization = 0.0;
  }
}

// A new H every solve (the WBC): after a run of misses factorize() keeps a copy of H only every
// few solves, and put_multipliers() skips zeroing results it left zero. Neither may hand out a
// stale answer: three problems of one size with their known solutions (different H; one with
// active rows and bounds, two with an empty working set) cycled so that every compare misses,
// then held still (the cache hits again) and mixed at random, cold and warm. Fails if a solve
// after a skipped copy is let compare against the stale copy, or if a working set's multipliers
// or active flags survive into an empty one's results (checked by mutation).
TEST(QpSolver, HessianCacheAndZeroResultsStayCorrectWhenHChangesEverySolve) {
  std::mt19937 rng(21);
  const int n = 12, n_in = 20;
  const KnownProblem ks[3] = {testing::known_solution(n, 0, n_in, 3, 2, true, 1e3, rng),
                              testing::known_solution(n, 0, n_in, 0, 0, true, 1e2, rng),
                              testing::known_solution(n, 0, n_in, 0, 0, true, 1e3, rng)};
  std::uniform_int_distribution<int> pick(0, 2);
  std::vector<int> order;
  for (int rep = 0; rep < 4; ++rep) {
    for (int k = 0; k < 30; ++k) order.push_back(k % 3);  // every compare misses
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) order.push_back(i);  // held still: hits
    for (int k = 0; k < 30; ++k) order.push_back(pick(rng));
  }
  for (int warm = 0; warm < 2; ++warm) {
    QpSolver s(n, 0, n_in);
    s.settings().warm_start = warm == 1;
    for (std::size_t t = 0; t < order.size(); ++t) {
      const KnownProblem& k = ks[order[t]];
      ASSERT_EQ(run(s, k.qp), QpStatus::kOptimal) << "solve " << t;
      ASSERT_LE((s.x() - k.x).lpNorm<Eigen::Infinity>(), 1e-9) << "solve " << t << " problem " << order[t];
      ASSERT_LE((s.z_in() - k.z_in).lpNorm<Eigen::Infinity>(), 1e-8) << "solve " << t;
      ASSERT_LE((s.z_box() - k.z_box).lpNorm<Eigen::Infinity>(), 1e-8) << "solve " << t;
      ASSERT_TRUE(s.active_in() == k.active_in) << "solve " << t;
      ASSERT_TRUE(s.active_box() == k.active_box) << "solve " << t;
    }
  }
}

}  // namespace
}  // namespace runsim::qp
