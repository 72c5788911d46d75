/// \file phase.hpp
/// Per-phase spline algebra of the running planner (thesis sections 3.1 and 3.2, read with
/// /work/shared/errata.md): the vertical 4th-order stance polynomial (eqs. 3.5-3.8) and the
/// horizontal 5th-order boundary-value problem with the null-space parameter that minimises the
/// mean-square deviation of the force focus point (eqs. 3.9-3.18). Fixed-size, allocation-free.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>

#include "runsim/planner/planner_types.hpp"
#include "runsim/planner/polynomial.hpp"

namespace runsim::planner {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat5 = Eigen::Matrix<double, 5, 5>;
using Mat56 = Eigen::Matrix<double, 5, 6>;
using Mat65 = Eigen::Matrix<double, 6, 5>;
using Mat25 = Eigen::Matrix<double, 2, 5>;
using Row6 = Eigen::Matrix<double, 1, 6>;

/// Smallest |zddot + g| (m s^-2) accepted at a force-focus sample point: the focus point divides by
/// the vertical leg acceleration (errata 3.13), so a sample with (almost) zero vertical leg force
/// makes the horizontal problem singular.
inline constexpr double kMinVerticalLegAccel = 1e-6;

/// Vertical stance polynomial of one phase (eq. 3.5, errata reading). Solves for p_z (5) with
///   z(0) = z_td, zdot(0) = zd_td, zddot(0) = zdd_td, zddot(T_s) = -g,
///   z(T_s) + zdot(T_s) T_f,next - g T_f,next^2 / 2 = z_td_next_des.
/// The first three coefficients follow directly; the last two solve a 2x2 system whose
/// determinant is -6 T_s^5 - 12 T_s^4 T_f,next (non-zero for T_s > 0, T_f,next >= 0).
/// \param[in] z_td, zd_td, zdd_td  touch-down height (m), velocity (m/s), acceleration (m/s^2)
/// \param[in] ts       stance duration T_s,i, s (> 0)
/// \param[in] tf_next  flight time after the stance T_f,i+1, s (>= 0)
/// \param[in] z_next   desired next touch-down height z_TD,i+1,des, m
/// \param[in] g        gravity, m s^-2 (> 0)
/// \param[out] pz      coefficients p_z,i (5)
/// \return false if the 2x2 system is singular (ts <= 0) or the result is not finite.
bool solve_vertical_phase(double z_td, double zd_td, double zdd_td, double ts, double tf_next,
                          double z_next, double g, PolyCoeffs<5>& pz);

/// Ballistic continuation of a vertical take-off (eq. 3.8, errata reading):
/// z_TD,i+1 = z_TO + zdot_TO T_f - g T_f^2/2, zdot_TD,i+1 = zdot_TO - g T_f, zddot_TD,i+1 = -g.
inline void vertical_flight(double z_to, double zd_to, double tf, double g, double& z_td,
                            double& zd_td) {
  z_td = z_to + zd_to * tf - 0.5 * g * tf * tf;
  zd_td = zd_to - g * tf;
}

/// Per-phase horizontal matrices (x and y share them: the focus point depends on p_z only).
struct HorizontalPhase {
  double ts = 0.0;        ///< stance duration T_s,i, s
  Row6 l = Row6::Zero();  ///< mean focus-point row l' (errata 3.14): mean of d(t_k)' over n_f samples
  Vec6 r = Vec6::Zero();  ///< null-space vector of B (eq. 3.12, errata column split): B r = 0
  Mat6 M = Mat6::Zero();  ///< mean-square focus deviation matrix (eq. 3.15): (T_s/n_f) sum k k'
  Mat6 omega = Mat6::Zero();  ///< projector Omega = I - r r' M / (r' M r) (eq. 3.16)
  /// p_chi = E H_chi, E = Omega B^+ (eq. 3.16). Computed as Omega [B_sq^-1; 0]: the two differ by
  /// columns in span(r), which Omega annihilates (Omega r = 0), so they are equal (tested).
  Mat65 E = Mat65::Zero();
  /// S_TO,i = D H_chi,i, D = T_chi(T_s) E (eq. 3.18), 2 x 5; columns [D_alpha (2) | d_beta | d_gamma | d_delta].
  Mat25 D = Mat25::Zero();
};

/// The horizontal boundary matrix B_chi,i (5 x 6) of eq. 3.10 with the errata's fourth row
/// (take-off acceleration): [t_chi(0); t_chidot(0); t_chiddot(0); t_chiddot(T_s); l'].
Mat56 horizontal_boundary_matrix(double ts, const Row6& l);

/// Force-focus row d(t)' (errata 3.13): d(t)' = t_chi(t)' - t_chiddot(t)' (z(t) - z_floor) /
/// (zddot(t) + g), so that chi_int(t) = d(t)' p_chi. Undefined where zddot + g = 0.
Row6 focus_row(const PolyCoeffs<5>& pz, double t, double z_floor, double g);

/// Build the horizontal matrices of one phase from its vertical polynomial.
/// \param[in] pz       vertical coefficients of the phase (5)
/// \param[in] ts       stance duration, s (> 0)
/// \param[in] z_floor  floor height of the focus point, m
/// \param[in] g        gravity, m s^-2
/// \param[in] n_f      number of interior midpoint samples t_k = (k + 1/2) T_s / n_f, k < n_f
/// \param[out] hp      the matrices
/// \return false when a sample has |zddot + g| < kMinVerticalLegAccel, B_sq is singular,
///         r' M r <= 0 or a result is not finite (the caller reports PlannerStatus::kSingular).
bool build_horizontal_phase(const PolyCoeffs<5>& pz, double ts, double z_floor, double g, int n_f,
                            HorizontalPhase& hp);

}  // namespace runsim::planner
