/// \file phase_test.cpp
/// Per-phase spline algebra: boundary conditions, null space, force-focus optimality, and the
/// equivalence of the implementation's E = Omega [B_sq^-1; 0] with the thesis's Omega B^+.
#include "runsim/planner/phase.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

using namespace runsim;
using namespace runsim::planner;

namespace {

/// Boundary conditions hold to this (the requirement), for O(1) data in SI units.
constexpr double kBcTol = 1e-9;
constexpr double g = kGravity;

/// A vertical polynomial of a typical phase (touch-down from flight, Table A.1 timing).
PolyCoeffs<5> typical_pz(double ts = 0.264, double z_td = 0.83, double zd_td = -0.9,
                         double zdd_td = -g) {
  PolyCoeffs<5> pz;
  EXPECT_TRUE(solve_vertical_phase(z_td, zd_td, zdd_td, ts, 0.136, 0.83, g, pz));
  return pz;
}

/// Mean-square focus deviation (eq. 3.15 by the midpoint rule) of a coefficient vector p,
/// computed directly from the sampled focus points chi_int(t_k) = d(t_k)' p.
double focus_ms(const PolyCoeffs<5>& pz, double ts, int n_f, const Vec6& p) {
  double mean = 0.0, ms = 0.0;
  std::vector<double> v(n_f);
  for (int k = 0; k < n_f; ++k) {
    const double t = (k + 0.5) * ts / n_f;
    // the line from the CoM along the leg force F = m (a + [0 0 g]) to the floor (z = 0)
    const double x = t_pos<6>(t) * p, xdd = t_acc<6>(t) * p;
    const double z = t_pos<5>(t) * pz, zdd = t_acc<5>(t) * pz;
    v[k] = x - xdd / (zdd + g) * z;
    mean += v[k] / n_f;
  }
  for (double x : v) ms += (x - mean) * (x - mean) * ts / n_f;
  return ms;
}

}  // namespace

TEST(VerticalPhase, MeetsFiveBoundaryConditions) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double z = 0.8 + 0.1 * u(rng), zd = u(rng), zdd = -g + 5.0 * u(rng);
    const double ts = 0.2 + 0.1 * (u(rng) + 1.0), tf = 0.1 + 0.05 * (u(rng) + 1.0);
    const double zn = 0.83 + 0.05 * u(rng);
    PolyCoeffs<5> pz;
    ASSERT_TRUE(solve_vertical_phase(z, zd, zdd, ts, tf, zn, g, pz));
    double z0, zd0, zdd0, zT, zdT, zddT;
    eval_poly<5>(pz, 0.0, z0, zd0, zdd0);
    eval_poly<5>(pz, ts, zT, zdT, zddT);
    EXPECT_NEAR(z0, z, kBcTol);
    EXPECT_NEAR(zd0, zd, kBcTol);
    EXPECT_NEAR(zdd0, zdd, kBcTol);
    EXPECT_NEAR(zddT, -g, kBcTol) << "take-off acceleration must be -g (zero leg force)";
    // ballistic flight after take-off lands at the desired touch-down height (eq. 3.6/3.8)
    double z_td_next, zd_td_next;
    vertical_flight(zT, zdT, tf, g, z_td_next, zd_td_next);
    EXPECT_NEAR(z_td_next, zn, kBcTol);
    EXPECT_NEAR(zd_td_next, zdT - g * tf, kBcTol);
  }
}

TEST(VerticalPhase, RejectsZeroStanceTime) {
  PolyCoeffs<5> pz;
  EXPECT_FALSE(solve_vertical_phase(0.83, 0.0, 0.0, 0.0, 0.1, 0.83, g, pz));
  EXPECT_FALSE(solve_vertical_phase(0.83, 0.0, 0.0, -0.1, 0.1, 0.83, g, pz));
}

TEST(Quintic, MeetsSixBoundaryConditions) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const double x0 = u(rng), v0 = u(rng), a0 = 3 * u(rng), x1 = u(rng), v1 = u(rng),
                 a1 = 3 * u(rng), T = 0.05 + 0.5 * (u(rng) + 1.0);
    const PolyCoeffs<6> c = quintic_bvp(x0, v0, a0, x1, v1, a1, T);
    double p, v, a;
    eval_poly<6>(c, 0.0, p, v, a);
    EXPECT_NEAR(p, x0, kBcTol);
    EXPECT_NEAR(v, v0, kBcTol);
    EXPECT_NEAR(a, a0, kBcTol);
    eval_poly<6>(c, T, p, v, a);
    EXPECT_NEAR(p, x1, kBcTol);
    EXPECT_NEAR(v, v1, kBcTol);
    EXPECT_NEAR(a, a1, kBcTol);
  }
}

TEST(HorizontalPhase, BoundaryConditionsNullSpaceAndMeanFocus) {
  const double ts = 0.264;
  const int n_f = 10;
  const PolyCoeffs<5> pz = typical_pz(ts);
  HorizontalPhase hp;
  ASSERT_TRUE(build_horizontal_phase(pz, ts, 0.0, g, n_f, hp));
  const Mat56 B = horizontal_boundary_matrix(ts, hp.l);
  // errata 3.12: B r = 0 with r's last entry 1
  EXPECT_LT((B * hp.r).lpNorm<Eigen::Infinity>(), kBcTol) << "B r residual";
  EXPECT_DOUBLE_EQ(hp.r(5), 1.0);
  // p = E H meets all five conditions: chi, chidot, chiddot at TD, chiddot(T_s) = a_TO, mean focus = chi_ft
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::Matrix<double, 5, 1> H;
    H << u(rng), u(rng), 3 * u(rng), 0.0, u(rng);
    if (trial % 2) H(3) = 2.0 * u(rng);  // the last phase's take-off acceleration input
    const Vec6 p = hp.E * H;
    EXPECT_LT((B * p - H).lpNorm<Eigen::Infinity>(), kBcTol) << "B p - H residual";
    double x, xd, xdd;
    eval_poly<6>(p, ts, x, xd, xdd);
    EXPECT_NEAR(xdd, H(3), kBcTol) << "take-off acceleration (errata 3.10, fourth row)";
    // mean force focus point from independently sampled focus points equals the footstep
    double mean = 0.0;
    for (int k = 0; k < n_f; ++k) {
      const double t = (k + 0.5) * ts / n_f;
      const double z = t_pos<5>(t) * pz, zdd = t_acc<5>(t) * pz;
      mean += ((t_pos<6>(t) * p).value() - (t_acc<6>(t) * p).value() / (zdd + g) * z) / n_f;
    }
    EXPECT_NEAR(mean, H(4), kBcTol) << "mean focus point must be the footstep (errata 3.14)";
    // S_TO = D H (eq. 3.18)
    const Vec2 s_to = hp.D * H;
    EXPECT_NEAR(s_to(0), x, kBcTol);
    EXPECT_NEAR(s_to(1), xd, kBcTol);
  }
}

TEST(HorizontalPhase, NullSpaceParameterIsTrueMinimumOfFocusDeviation) {
  // dense 1-D search along the solution line p(s) = p* + s r, independent of Omega
  const double ts = 0.264;
  const int n_f = 10;
  const PolyCoeffs<5> pz = typical_pz(ts);
  HorizontalPhase hp;
  ASSERT_TRUE(build_horizontal_phase(pz, ts, 0.0, g, n_f, hp));
  Eigen::Matrix<double, 5, 1> H;
  H << -0.05, 0.5, 0.0, 0.0, 0.02;
  const Vec6 p_star = hp.E * H;
  const double J_star = focus_ms(pz, ts, n_f, p_star);
  // scale of s: J is quadratic in s, J(s) = J* + c s^2 at the minimum; search +-10 times the
  // step that doubles J (c from a numerical second difference, not from the code under test)
  const double c = 0.5 * (focus_ms(pz, ts, n_f, p_star + hp.r) + focus_ms(pz, ts, n_f, p_star - hp.r)) - J_star;
  ASSERT_GT(c, 0.0);
  const double s_scale = 10.0 * std::sqrt(std::max(J_star, 1e-12) / c);
  double J_best = INFINITY, s_best = 0.0;
  const int kGrid = 20001;
  for (int k = 0; k < kGrid; ++k) {
    const double s = s_scale * (-1.0 + 2.0 * k / (kGrid - 1));
    const double J = focus_ms(pz, ts, n_f, p_star + s * hp.r);
    if (J < J_best) {
      J_best = J;
      s_best = s;
    }
  }
  // the grid's best point is at s ~ 0 (within one grid step) and no grid point beats p*
  const double grid_step = 2.0 * s_scale / (kGrid - 1);
  EXPECT_LE(std::abs(s_best), grid_step) << "best s " << s_best << " step " << grid_step;
  EXPECT_LE(J_star, J_best * (1.0 + 1e-9) + 1e-18) << "J* " << J_star << " grid min " << J_best;
  // and it is a strict minimum: a small step either way increases J
  const double ds = 1e-3 * s_scale;
  EXPECT_GT(focus_ms(pz, ts, n_f, p_star + ds * hp.r), J_star);
  EXPECT_GT(focus_ms(pz, ts, n_f, p_star - ds * hp.r), J_star);
}

TEST(HorizontalPhase, EqualsThesisPseudoInverseForm) {
  // eq. 3.16 literally: Omega B' (B B')^-1
  for (double ts : {0.1, 0.264, 0.33}) {
    const PolyCoeffs<5> pz = typical_pz(ts, 0.8, 0.3, -2.0);
    HorizontalPhase hp;
    ASSERT_TRUE(build_horizontal_phase(pz, ts, 0.0, g, 10, hp));
    const Mat56 B = horizontal_boundary_matrix(ts, hp.l);
    const Eigen::Matrix<double, 6, 5> B_pinv = B.transpose() * (B * B.transpose()).inverse();
    const Mat65 E_thesis = hp.omega * B_pinv;
    const double scale = std::max(1.0, E_thesis.lpNorm<Eigen::Infinity>());
    EXPECT_LT((E_thesis - hp.E).lpNorm<Eigen::Infinity>() / scale, 1e-9) << "ts " << ts;
    // Omega annihilates the null space and keeps the constraints: B Omega = B
    EXPECT_LT((hp.omega * hp.r).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_LT((B * hp.omega - B).lpNorm<Eigen::Infinity>() / B.lpNorm<Eigen::Infinity>(), 1e-12);
  }
}

TEST(HorizontalPhase, FocusRowMatchesLegForceLine) {
  // chi_int = chi - F_chi / F_z (z - z_floor) with F = m (a + [0 0 g]) (errata 3.13)
  const double ts = 0.264, zf = 0.05;
  const PolyCoeffs<5> pz = typical_pz(ts);
  Vec6 p;
  p << 0.1, 0.5, 1.0, -2.0, 3.0, -4.0;
  for (double t : {0.03, 0.1, 0.2}) {
    double x, xd, xdd, z, zd, zdd;
    eval_poly<6>(p, t, x, xd, xdd);
    eval_poly<5>(pz, t, z, zd, zdd);
    const double m = 40.0, Fx = m * xdd, Fz = m * (zdd + g);
    const double expected = x - Fx / Fz * (z - zf);
    EXPECT_NEAR((focus_row(pz, t, zf, g) * p).value(), expected, 1e-12);
  }
}

TEST(HorizontalPhase, ReportsSingularCases) {
  HorizontalPhase hp;
  const PolyCoeffs<5> pz = typical_pz();
  EXPECT_FALSE(build_horizontal_phase(pz, 0.0, 0.0, g, 10, hp)) << "zero stance time";
  EXPECT_FALSE(build_horizontal_phase(pz, 0.264, 0.0, g, 0, hp)) << "no samples";
  // zddot = -g everywhere: zero vertical leg force, the focus point is undefined
  PolyCoeffs<5> free_fall;
  free_fall << 0.83, 0.0, -0.5 * g, 0.0, 0.0;
  EXPECT_FALSE(build_horizontal_phase(free_fall, 0.264, 0.0, g, 10, hp));
}
