/// \file horizon_test.cpp
/// The n-phase solution: affine map G X + h, phase-by-phase propagation, and the thesis's matrix
/// forms 3.26 and 3.27 must all agree.
#include "runsim/planner/horizon.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

using namespace runsim;
using namespace runsim::planner;

namespace {

constexpr double g = kGravity;
/// Agreement of algebraically equal forms: a few hundred flops on O(1..10) numbers.
constexpr double kAgreeTol = 1e-9;

/// n phases of a plausible plan: vertical chained by the flight map, first phase shortened.
struct Fixture {
  int n;
  std::array<HorizontalPhase, kMaxPreview> ph;
  HorizonInputs in;
  explicit Fixture(int n_, double ts1 = 0.2) : n(n_) {
    const double Ts = 0.264, Tf = 0.136;
    double z = 0.86, zd = 0.1, zdd = -2.0;
    for (int i = 0; i < n; ++i) {
      const double ts = (i == 0) ? ts1 : Ts;
      PolyCoeffs<5> pz;
      EXPECT_TRUE(solve_vertical_phase(z, zd, zdd, ts, Tf, 0.83, g, pz));
      EXPECT_TRUE(build_horizontal_phase(pz, ts, 0.0, g, 10, ph[i]));
      double zt, zdt, zddt;
      eval_poly<5>(pz, ts, zt, zdt, zddt);
      vertical_flight(zt, zdt, Tf, g, z, zd);
      zdd = -g;
    }
    in.n = n;
    in.s_td1 << 0.02, -0.03, 0.45, -0.12;
    in.a_td1 << 0.7, -0.4;
    in.a_ton << 0.3, 0.1;
    for (int i = 0; i < n; ++i) in.tf[i] = Tf;
  }
};

Eigen::MatrixXd random_footsteps(int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  Eigen::MatrixXd X(n, 2);
  for (int i = 0; i < n; ++i) X.row(i) << 0.2 * i + u(rng), (i % 2 ? -0.15 : 0.1) + u(rng);
  return X;
}

}  // namespace

TEST(Horizon, AffineMapEqualsPhaseByPhasePropagation) {
  std::mt19937 rng(5);
  for (int n : {2, 3, 5, 10}) {
    Fixture f(n);
    HorizonAffine aff;
    horizon_affine(f.ph.data(), f.in, aff);
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::MatrixXd X = random_footsteps(n, rng);
      Eigen::MatrixXd s_to(2 * n, 2), s_td(2 * n, 2);
      horizon_propagate(f.ph.data(), f.in, X, s_to, s_td);
      for (int a = 0; a < 2; ++a) {
        const Eigen::VectorXd affine = aff.G.topLeftCorner(2 * n, n) * X.col(a) + aff.h.col(a).head(2 * n);
        const double err = (affine - s_to.col(a)).lpNorm<Eigen::Infinity>();
        EXPECT_LT(err, kAgreeTol * std::max(1.0, s_to.lpNorm<Eigen::Infinity>())) << "n " << n << " axis " << a;
      }
    }
    // G is block lower triangular: take-off i does not depend on later footsteps
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        EXPECT_EQ(aff.G(2 * i, j), 0.0);
        EXPECT_EQ(aff.G(2 * i + 1, j), 0.0);
      }
  }
}

TEST(Horizon, AffineMapMatchesFiniteDifferences) {
  // G's columns are the sensitivities of the propagated take-off states to each footstep
  const int n = 5;
  Fixture f(n);
  HorizonAffine aff;
  horizon_affine(f.ph.data(), f.in, aff);
  std::mt19937 rng(9);
  const Eigen::MatrixXd X = random_footsteps(n, rng);
  const double h = 1e-4;
  for (int j = 0; j < n; ++j) {
    Eigen::MatrixXd Xp = X, Xm = X;
    Xp(j, 0) += h;
    Xm(j, 0) -= h;
    Eigen::MatrixXd tp(2 * n, 2), tm(2 * n, 2), d(2 * n, 2);
    horizon_propagate(f.ph.data(), f.in, Xp, tp, d);
    horizon_propagate(f.ph.data(), f.in, Xm, tm, d);
    const Eigen::VectorXd fd = (tp.col(0) - tm.col(0)) / (2 * h);
    // the map is affine, so central differences are exact up to rounding (~eps/h)
    EXPECT_LT((fd - aff.G.col(j).head(2 * n)).lpNorm<Eigen::Infinity>(), 1e-8) << "column " << j;
  }
}

TEST(Horizon, MatrixFormEqualsPropagation) {
  std::mt19937 rng(13);
  for (int n : {2, 4, 5, 10}) {
    Fixture f(n);
    const Eigen::MatrixXd X = random_footsteps(n, rng);
    Eigen::MatrixXd s_to(2 * n, 2), s_td(2 * n, 2);
    horizon_propagate(f.ph.data(), f.in, X, s_to, s_td);
    for (int a = 0; a < 2; ++a) {
      // eq. 3.26
      const Eigen::VectorXd to = horizon_take_off_matrix_form(f.ph.data(), f.in, a, X.col(a));
      const double scale = std::max(1.0, s_to.lpNorm<Eigen::Infinity>());
      EXPECT_LT((to - s_to.col(a)).lpNorm<Eigen::Infinity>(), kAgreeTol * scale) << "3.26, n " << n;
      // eq. 3.27 against the flight map S_TD,i+1 = A_F S_TO,i
      const Eigen::VectorXd td = horizon_touch_down_matrix_form(f.ph.data(), f.in, a, X.col(a), to);
      EXPECT_LT((td - s_td.col(a)).lpNorm<Eigen::Infinity>(), kAgreeTol * scale) << "3.27, n " << n;
      EXPECT_NEAR(td(0), f.in.s_td1(0, a), kAgreeTol);
      EXPECT_NEAR(td(1), f.in.s_td1(1, a), kAgreeTol);
      for (int i = 1; i < n; ++i) {
        EXPECT_NEAR(s_td(2 * i, a), s_to(2 * i - 2, a) + f.in.tf[i] * s_to(2 * i - 1, a), kAgreeTol);
        EXPECT_NEAR(s_td(2 * i + 1, a), s_to(2 * i - 1, a), kAgreeTol) << "horizontal flight keeps velocity";
      }
    }
  }
}
