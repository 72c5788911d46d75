/// \file horizon.hpp
/// Horizontal solution over n preview phases (thesis eqs. 3.19-3.27, errata readings).
///
/// Per axis (x or y, same matrices), phase i maps its touch-down state to its take-off state
/// (eq. 3.19):  S_TO,i = D_alpha,i S_TD,i + d_beta,i chiddot_TD,i + d_gamma,i chiddot_TO,i
///                      + d_delta,i chi_ft,i,
/// and the flight before phase i+1 maps S_TO,i to S_TD,i+1 = A_F,i+1 S_TO,i, A_F = [1 T_f; 0 1]
/// (eq. 3.24). Only chiddot_TD,1 (measured) and chiddot_TO,n (design input) are non-zero.
/// Hence S_TO is affine in the footsteps: S_TO = G X_ft + h (2n x n and 2n per axis; G is block
/// lower triangular). G and h are what the footstep QP (thesis ch. 4) optimises X_ft through.
#pragma once

#include <array>

#include <Eigen/Core>

#include "runsim/planner/phase.hpp"
#include "runsim/planner/planner_types.hpp"

namespace runsim::planner {

/// Fixed-capacity stacked vectors/matrices over the horizon.
using HorizonMat = Eigen::Matrix<double, 2 * kMaxPreview, kMaxPreview>;
using HorizonVec2 = Eigen::Matrix<double, 2 * kMaxPreview, 2>;
using FootstepMat = Eigen::Matrix<double, kMaxPreview, 2>;

/// Boundary data of the horizon for both horizontal axes (column 0 = x, column 1 = y).
struct HorizonInputs {
  int n = 0;                        ///< preview phases, 2 <= n <= kMaxPreview
  /// World xy of the frame the horizontal positions are expressed in (s_td1 row 0, the footsteps,
  /// h and S_TO position rows are relative to it; the functions below never read it). The planner
  /// uses the last stance foot, so that its numbers do not grow with the distance from the world
  /// origin.
  Vec2 origin = Vec2::Zero();
  Eigen::Matrix2d s_td1 = Eigen::Matrix2d::Zero();  ///< S_TD,1: row 0 position (m), row 1 velocity (m/s)
  Vec2 a_td1 = Vec2::Zero();        ///< chiddot_TD,1, m s^-2
  Vec2 a_ton = Vec2::Zero();        ///< chiddot_TO,n, m s^-2
  /// T_f,i for i = 2..n at index i-1: the flight between take-off i-1 and touch-down i, s.
  std::array<double, kMaxPreview> tf{};
};

/// Affine map of the take-off states in the footsteps: per axis a,
///   S_TO(a) = G X_ft(a) + h.col(a),
/// with S_TO(a) = [chi_TO,1, chidot_TO,1, ..., chi_TO,n, chidot_TO,n] (2n) and X_ft(a) the n
/// footstep coordinates along a. Rows 2i and 2i+1 (0-based i) are take-off position and velocity of
/// phase i+1. Only the top-left 2n x n block of G and the top 2n rows of h are meaningful.
struct HorizonAffine {
  int n = 0;
  HorizonMat G = HorizonMat::Zero();    ///< 2n x n, dimensionless (position rows) and 1/s (velocity rows)
  HorizonVec2 h = HorizonVec2::Zero();  ///< 2n x 2, m and m/s
};

/// Compute G and h by forward propagation (O(n^2), allocation-free):
///   G_1 = d_delta,1 e_1',  h_1 = D_alpha,1 S_TD,1 + d_beta,1 a_TD,1,
///   G_i = D_alpha,i A_F,i G_i-1 + d_delta,i e_i',  h_i = D_alpha,i A_F,i h_i-1 (+ d_gamma,n a_TO,n at i = n).
/// \param[in] phases  n per-phase matrices
/// \param[in] in      boundary data
/// \param[out] aff    G and h
void horizon_affine(const HorizontalPhase* phases, const HorizonInputs& in, HorizonAffine& aff);

/// Phase-by-phase forward propagation of eq. 3.19 and 3.24 for given footsteps (the reference the
/// matrix forms are tested against, and what the planner uses to get every waypoint).
/// \param[in] X       footsteps, n x 2 (rows: phases; columns: x, y), m
/// \param[out] s_to   take-off states, 2n x 2 (rows 2i, 2i+1: position, velocity of phase i+1)
/// \param[out] s_td   touch-down states, same layout
void horizon_propagate(const HorizontalPhase* phases, const HorizonInputs& in,
                       const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> s_to,
                       Eigen::Ref<Eigen::MatrixXd> s_td);

/// The thesis's matrix form (eqs. 3.21-3.26) for one axis, with dynamic matrices (allocates: for
/// tests and documentation, not for the 1 kHz loop):
///   S_TO = D_R (Z_1' D_alpha,1 S_TD,1 + D_beta a_TD,1 + D_gamma a_TO,n + D_delta X_ft),
///   D_R = (I - D_alpha Z_T' A_F Z_0)^-1 (errata 3.26: Z_T', not Z_1'),
/// with D_alpha and D_delta block diagonal (errata 3.21: D_delta holds the d_delta,i), Z_0 the
/// first 2n-2 rows (errata 3.22) and Z_T the last 2n-2 rows of a 2n-vector.
/// \param[in] axis  0 = x, 1 = y (selects the columns of in.s_td1, a_td1, a_ton)
/// \param[in] x_ft  n footstep coordinates along the axis, m
/// \return S_TO (2n)
Eigen::VectorXd horizon_take_off_matrix_form(const HorizontalPhase* phases, const HorizonInputs& in,
                                             int axis, const Eigen::VectorXd& x_ft);

/// Eq. 3.27: S_TD = D_alpha^-1 (S_TO - D_beta a_TD,1 - D_gamma a_TO,n - D_delta X_ft), one axis,
/// dynamic (tests only). Must equal the flight map S_TD,i+1 = A_F S_TO,i (errata 3.27).
Eigen::VectorXd horizon_touch_down_matrix_form(const HorizontalPhase* phases,
                                               const HorizonInputs& in, int axis,
                                               const Eigen::VectorXd& x_ft,
                                               const Eigen::VectorXd& s_to);

}  // namespace runsim::planner
