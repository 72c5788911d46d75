/// \file polynomial.hpp
/// Time-mapping row vectors of the planner's polynomial splines (thesis eqs. 3.4, 3.9, 3.31) and
/// the quintic boundary-value solve of the swing foot (eq. 3.32). Header-only, fixed-size,
/// allocation-free.
#pragma once

#include <Eigen/Core>

namespace runsim::planner {

/// Coefficient vector of a polynomial of degree N-1: p(t) = sum_k c_k t^k.
template <int N>
using PolyCoeffs = Eigen::Matrix<double, N, 1>;

/// Position row t_x(t)' = [1, t, t^2, ..., t^(N-1)] (eq. 3.4 for N = 5, eq. 3.9 for N = 6).
/// \param[in] t  time since the start of the segment, s.
template <int N>
inline Eigen::Matrix<double, 1, N> t_pos(double t) {
  Eigen::Matrix<double, 1, N> row;
  double tk = 1.0;
  for (int k = 0; k < N; ++k) {
    row(k) = tk;
    tk *= t;
  }
  return row;
}

/// Velocity row t_xdot(t)' = d/dt t_x(t)' = [0, 1, 2t, ..., (N-1) t^(N-2)].
template <int N>
inline Eigen::Matrix<double, 1, N> t_vel(double t) {
  Eigen::Matrix<double, 1, N> row;
  row(0) = 0.0;
  double tk = 1.0;
  for (int k = 1; k < N; ++k) {
    row(k) = k * tk;
    tk *= t;
  }
  return row;
}

/// Acceleration row t_xddot(t)' = [0, 0, 2, 6t, ..., (N-1)(N-2) t^(N-3)].
template <int N>
inline Eigen::Matrix<double, 1, N> t_acc(double t) {
  Eigen::Matrix<double, 1, N> row;
  row(0) = 0.0;
  if (N > 1) row(1) = 0.0;
  double tk = 1.0;
  for (int k = 2; k < N; ++k) {
    row(k) = k * (k - 1) * tk;
    tk *= t;
  }
  return row;
}

/// Position, velocity and acceleration of a polynomial at time t.
template <int N>
inline void eval_poly(const PolyCoeffs<N>& c, double t, double& pos, double& vel, double& acc) {
  pos = t_pos<N>(t) * c;
  vel = t_vel<N>(t) * c;
  acc = t_acc<N>(t) * c;
}

/// Quintic with six boundary conditions (eq. 3.32): x(0) = x0, xdot(0) = v0, xddot(0) = a0,
/// x(T) = x1, xdot(T) = v1, xddot(T) = a1. Solved in closed form: the first three coefficients are
/// x0, v0, a0/2 and the last three solve the 3x3 upper block of B_sigma, whose inverse is explicit.
/// \param[in] T  segment duration, s, T > 0 (the caller guards against T -> 0).
/// \return coefficients c (6), such that [t_x; t_xdot; t_xddot](t) c meets the conditions.
inline PolyCoeffs<6> quintic_bvp(double x0, double v0, double a0, double x1, double v1, double a1,
                                 double T) {
  PolyCoeffs<6> c;
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  c(0) = x0;
  c(1) = v0;
  c(2) = 0.5 * a0;
  // residuals of the end conditions after the known low-order part
  const double h0 = x1 - (x0 + v0 * T + 0.5 * a0 * T2);
  const double h1 = v1 - (v0 + a0 * T);
  const double h2 = a1 - a0;
  // [T^3 T^4 T^5; 3T^2 4T^3 5T^4; 6T 12T^2 20T^3]^-1 applied to [h0 h1 h2]
  c(3) = (10.0 * h0 - 4.0 * h1 * T + 0.5 * h2 * T2) / T3;
  c(4) = (-15.0 * h0 + 7.0 * h1 * T - 1.0 * h2 * T2) / T4;
  c(5) = (6.0 * h0 - 3.0 * h1 * T + 0.5 * h2 * T2) / T5;
  return c;
}

}  // namespace runsim::planner
