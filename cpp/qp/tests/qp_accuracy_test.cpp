/// \file qp_accuracy_test.cpp
/// The accuracy guarantee of QpStatus::kOptimal (docs/qp.md) on ill-conditioned problems with
/// a known optimum: >= 1000 random QPs per family, Hessian condition 1e2, 1e6, 1e10, 1e12
/// and 1e14 (solved, never rejected as not positive definite), dense and diagonal, 36 variables, 72 rows (0-15 active) and, in every other problem, box
/// bounds. Truth: the exact optimum of the stored data for the active set known by
/// construction (testing::exact_optimum, double-double residuals), not the solver's output.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "qp_test_problems.hpp"
#include "runsim/qp/qp_solver.hpp"

namespace runsim::qp {
namespace {

using testing::KnownProblem;

/// A wrong answer (issue 10): a constraint violated by more than 1e-6, or x farther than 1e-6
/// from the exact optimum, relative to max(1, ||x_exact||inf).
constexpr double kWrongViolation = 1e-6;
constexpr double kWrongError = 1e-6;
constexpr int kProblemsPerFamily = 1000;

struct FamilyResult {
  int optimal = 0, inaccurate = 0, other = 0, wrong_optimal = 0, invalid_truth = 0;
  double worst_error = 0.0, worst_violation = 0.0;
};

double violation(const KnownProblem& k, const Eigen::Ref<const Vec>& x) {
  const auto& p = k.qp;
  double v = 0.0;
  const Vec ax = p.A * x;
  for (int i = 0; i < p.A.rows(); ++i) v = std::max({v, p.l[i] - ax[i], ax[i] - p.u[i]});
  for (int j = 0; j < p.lb.size(); ++j) v = std::max({v, p.lb[j] - x[j], x[j] - p.ub[j]});
  return v;
}

/// Stationarity ||H x + f + A' z + z_box||inf / max(1, ||f||inf, ||H x||inf) of the solver's
/// point and multipliers, with wrong-sign multipliers counted as residual too; computed from
/// the raw data. Tolerance: the solver's stationarity_tol (1e-9) with a factor 10 for the
/// different summation order.
constexpr double kStationarityTol = 1e-8;
double stationarity_of(const KnownProblem& k, const QpSolver& s) {
  const auto& p = k.qp;
  const Vec hx = p.H * s.x();
  const double scale = std::max({1.0, p.f.lpNorm<Eigen::Infinity>(), hx.lpNorm<Eigen::Infinity>()});
  Vec g = hx + p.f + p.A.transpose() * s.z_in();
  if (p.lb.size() > 0) g += s.z_box();
  double wrong_sign = 0.0;
  for (int i = 0; i < p.A.rows(); ++i) {
    if (s.z_in()[i] > 0 && !std::isfinite(p.u[i])) wrong_sign = std::max(wrong_sign, s.z_in()[i]);
    if (s.z_in()[i] < 0 && !std::isfinite(p.l[i])) wrong_sign = std::max(wrong_sign, -s.z_in()[i]);
  }
  return std::max(g.lpNorm<Eigen::Infinity>(), wrong_sign) / scale;
}

FamilyResult run_family(double cond, bool diagonal, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, 1 << 30);
  QpSolver s(36, 0, 72);
  s.settings().warm_start = false;
  FamilyResult r;
  for (int t = 0; t < kProblemsPerFamily; ++t) {
    const bool box = t % 2 == 1;
    const bool low = t % 4 < 2;  // eigenvalues in [1/cond, 1] or [1, cond]
    const int n_act_in = pick(rng) % 16;
    const int n_act_box = box ? pick(rng) % 6 : 0;
    const KnownProblem k =
        testing::ill_conditioned(36, 72, n_act_in, box, n_act_box, cond, diagonal, low, rng);
    bool valid = false;
    const Vec xe = testing::exact_optimum(k, &valid);
    // the construction: rounding f and H moves the optimum by ~cond * eps (times |f| ~ 1);
    // up to cond 1e12 the known active set stays the optimal one (asserted); at 1e14 a
    // problem whose known active set is no longer optimal is judged by feasibility only
    if (cond <= 1e12) {
      EXPECT_TRUE(valid) << "construction, trial " << t;
      EXPECT_LE((xe - k.x).lpNorm<Eigen::Infinity>(), 1e-13 * std::max(1.0, cond)) << "construction, trial " << t;
    }
    if (!valid) ++r.invalid_truth;
    // beyond cond 1e12 the KKT tolerances (1e-9) themselves admit points ~1e-9 cond apart
    // (the optimum moves by ~0.1 under an eps-level change of f): x is not compared there,
    // OPTIMAL is judged by KKT residuals computed here (stationarity_of) and feasibility
    const bool compare_x = valid && cond <= 1e12;
    const auto& p = k.qp;
    const QpStatus st = s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub);
    const double err = (s.x() - xe).lpNorm<Eigen::Infinity>() / std::max(1.0, xe.lpNorm<Eigen::Infinity>());
    const double viol = violation(k, s.x());
    if (st == QpStatus::kOptimal) {
      ++r.optimal;
      if (compare_x) r.worst_error = std::max(r.worst_error, err);
      r.worst_violation = std::max(r.worst_violation, viol);
      const double stat = stationarity_of(k, s);
      EXPECT_LE(stat, kStationarityTol) << "stationarity, trial " << t;
      if ((compare_x && err > kWrongError) || viol > kWrongViolation) {
        ++r.wrong_optimal;
        ADD_FAILURE() << "wrong OPTIMAL: cond " << cond << (diagonal ? " diagonal" : " dense") << " trial " << t
                      << ": error " << err << " (threshold " << kWrongError << "), violation " << viol
                      << " (threshold " << kWrongViolation << "), solver estimate " << s.kkt().error_estimate;
      }
      // OPTIMAL's own promise (QpSettings), checked on the reported residuals
      EXPECT_LE(s.kkt().primal, s.settings().feasibility_tol);
      EXPECT_LE(s.kkt().error_estimate, s.settings().accuracy_tol);
      // with strict complementarity (multipliers >= 0.1, slacks >= 0.1) the active set is unique
      if (compare_x) EXPECT_TRUE(s.active_in() == k.active_in) << "active rows, trial " << t;
    } else if (st == QpStatus::kInaccurate) {
      ++r.inaccurate;
      // an INACCURATE carries its residuals: at least one of them misses its tolerance
      const KktResiduals& kk = s.kkt();
      const bool carries = kk.primal > s.settings().feasibility_tol ||
                           kk.error_estimate > s.settings().accuracy_tol ||
                           kk.stationarity > 0.0;
      EXPECT_TRUE(carries && kk.refinement_steps > 0 && std::isfinite(kk.error_estimate))
          << "INACCURATE without residuals, trial " << t;
      EXPECT_TRUE(s.x().allFinite());
    } else {
      ++r.other;
      ADD_FAILURE() << "status " << to_string(st) << ", cond " << cond << (diagonal ? " diagonal" : " dense")
                    << " trial " << t;
    }
  }
  std::printf("cond %.0e %-8s: %d optimal, %d inaccurate, %d other, %d wrong optimal (%d without a valid "
              "truth); worst error %.1e, worst violation %.1e (thresholds %.0e, %.0e)\n",
              cond, diagonal ? "diagonal" : "dense", r.optimal, r.inaccurate, r.other, r.wrong_optimal, r.invalid_truth,
              r.worst_error, r.worst_violation, kWrongError, kWrongViolation);
  return r;
}

class IllConditioned : public ::testing::TestWithParam<std::tuple<double, bool>> {};

TEST_P(IllConditioned, NoWrongOptimal) {
  const auto [cond, diagonal] = GetParam();
  const FamilyResult r = run_family(cond, diagonal, 1000u + static_cast<unsigned>(std::log10(cond)) + (diagonal ? 77u : 0u));
  EXPECT_EQ(r.wrong_optimal, 0);
  EXPECT_EQ(r.other, 0);
  EXPECT_EQ(r.optimal + r.inaccurate, kProblemsPerFamily);
}

INSTANTIATE_TEST_SUITE_P(Families, IllConditioned,
                         ::testing::Combine(::testing::Values(1e2, 1e6, 1e10, 1e12, 1e14), ::testing::Bool()),
                         [](const ::testing::TestParamInfo<std::tuple<double, bool>>& info) {
                           return std::string(std::get<1>(info.param) ? "diagonal" : "dense") + "_cond1e" +
                                  std::to_string(static_cast<int>(std::round(std::log10(std::get<0>(info.param)))));
                         });

// OPTIMAL without refinement (verify()'s fast path) reports a rigorous forward-error bound: the
// error against the exact solution of the stored data for the working set (testing::
// exact_optimum) never exceeds kkt().error_estimate, cold (J formed by the iterations) and on a
// warm re-solve of the same data (J lazy, the active rows' residual term from R alone)
TEST(QpAccuracy, FastPathEstimateBoundsTheForwardError) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> pick(0, 1 << 30);
  QpSolver s(36, 0, 72);
  int fast = 0, fast_active = 0;
  for (const double cond : {1e2, 1e6, 1e9}) {
    for (int t = 0; t < 200; ++t) {
      const bool box = t % 2 == 1, diagonal = t % 3 == 0, low = t % 4 < 2;
      const KnownProblem k = testing::ill_conditioned(36, 72, pick(rng) % 16, box, box ? pick(rng) % 6 : 0, cond,
                                                      diagonal, low, rng);
      bool valid = false;
      const Vec xe = testing::exact_optimum(k, &valid);
      if (!valid) continue;
      const auto& p = k.qp;
      s.reset_warm_start();
      for (int round = 0; round < 2; ++round) {  // cold, then warm on the same data
        s.settings().warm_start = round == 1;
        const QpStatus st = s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub);
        if (st != QpStatus::kOptimal || s.kkt().refinement_steps != 0 || !(s.active_in() == k.active_in)) continue;
        ++fast;
        if (k.active_in.cwiseAbs().sum() + k.active_box.cwiseAbs().sum() > 0) ++fast_active;
        const double err = (s.x() - xe).lpNorm<Eigen::Infinity>() / std::max(1.0, s.x().lpNorm<Eigen::Infinity>());
        // slack: exact_optimum's own rounding (~eps |x|)
        EXPECT_LE(err, s.kkt().error_estimate + 4e-16) << "cond " << cond << " trial " << t << " round " << round;
      }
    }
  }
  EXPECT_GT(fast, 100);        // the fast path is taken, cold and warm,
  EXPECT_GT(fast_active, 50);  // also with active rows and bounds (the r_c term)
}

// a tolerance that cannot be met gives INACCURATE with the residuals and the estimate that
// missed it, and the refined point (the same x as with the default tolerance, to rounding)
TEST(QpAccuracy, UnreachableToleranceIsInaccurateWithResiduals) {
  std::mt19937 rng(5);
  const KnownProblem k = testing::ill_conditioned(36, 72, 8, false, 0, 1e10, false, true, rng);
  const Vec xe = testing::exact_optimum(k);
  const auto& p = k.qp;
  QpSolver s(36, 0, 72);
  s.settings().accuracy_tol = 0.0;
  ASSERT_EQ(s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub), QpStatus::kInaccurate);
  EXPECT_GT(s.kkt().error_estimate, 0.0);
  EXPECT_TRUE(s.kkt().refactorized);
  // both rounds ran (each until stagnation or max_refinement_steps)
  EXPECT_GE(s.kkt().refinement_steps, 2);
  EXPECT_LE(s.kkt().refinement_steps, 2 * s.settings().max_refinement_steps);
  EXPECT_LE((s.x() - xe).lpNorm<Eigen::Infinity>(), kWrongError);
  // the status is distinct and named
  EXPECT_STREQ(to_string(QpStatus::kInaccurate), "inaccurate");
  // and with no refinement allowed the unrefined GI point is reported, residuals included
  s.settings().accuracy_tol = 1e-7;
  s.settings().max_refinement_steps = 0;
  s.reset_warm_start();
  const QpStatus st = s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub);
  if (st == QpStatus::kInaccurate) {
    EXPECT_EQ(s.kkt().refinement_steps, 0);
    EXPECT_FALSE(std::isfinite(s.kkt().error_estimate) && s.kkt().error_estimate <= 1e-7);
  } else {
    // the fast path's bound held without refinement
    EXPECT_EQ(st, QpStatus::kOptimal);
    EXPECT_LE((s.x() - xe).lpNorm<Eigen::Infinity>(), kWrongError);
  }
}

// a positive-diagonal Hessian whose Cholesky loses a pivot (H = B B', B 20 x 15: rank 15, so
// its last pivot is at the rounding level) is factorised with the proximal shift, refined
// against the unshifted H, and not rejected
TEST(QpAccuracy, LostPivotUsesProximalShift) {
  std::mt19937 rng(9);
  KnownProblem k = testing::ill_conditioned(20, 30, 5, false, 0, 1.0, false, true, rng);
  const Mat B = testing::random_mat(20, 15, rng);
  k.qp.H = B * B.transpose();
  k.qp.f = -(k.qp.H * k.x + k.qp.A.transpose() * k.z_in);
  const auto& p = k.qp;
  QpSolver s(20, 0, 30);
  const QpStatus st = s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub);
  EXPECT_TRUE(st == QpStatus::kOptimal || st == QpStatus::kInaccurate) << to_string(st);
  EXPECT_GT(s.kkt().proximal_shift, 0.0);
  EXPECT_GT(s.kkt().refinement_steps, 0);
  EXPECT_LE(violation(k, s.x()), st == QpStatus::kOptimal ? s.settings().feasibility_tol : 1e-3);
  // a non-positive diagonal entry is still rejected
  Mat Hbad = p.H;
  Hbad(3, 3) = 0.0;
  EXPECT_EQ(s.solve(Hbad, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub), QpStatus::kNotPositiveDefinite);
  // and an indefinite H with a positive diagonal too
  Mat Hind = Mat::Identity(20, 20);
  Hind(0, 1) = Hind(1, 0) = 2.0;
  EXPECT_EQ(s.solve(Hind, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub), QpStatus::kNotPositiveDefinite);
}

}  // namespace
}  // namespace runsim::qp
