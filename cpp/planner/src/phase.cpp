/// \file phase.cpp
/// Per-phase vertical and horizontal spline algebra (thesis 3.1-3.2, errata readings).
#include "runsim/planner/phase.hpp"

#include <cmath>

namespace runsim::planner {

bool solve_vertical_phase(double z_td, double zd_td, double zdd_td, double ts, double tf_next,
                          double z_next, double g, PolyCoeffs<5>& pz) {
  if (!(ts > 0.0)) return false;
  // the touch-down conditions fix the three low-order coefficients
  pz(0) = z_td;
  pz(1) = zd_td;
  pz(2) = 0.5 * zdd_td;
  const double T = ts, T2 = T * T, T3 = T2 * T, T4 = T3 * T, Tf = tf_next;
  // row 4: zddot(T) = -g; row 5: z(T) + zdot(T) Tf = z_next + g Tf^2 / 2 (eq. 3.5/3.6)
  const double a11 = 6.0 * T, a12 = 12.0 * T2;
  const double a21 = T3 + 3.0 * T2 * Tf, a22 = T4 + 4.0 * T3 * Tf;
  const double b1 = -g - 2.0 * pz(2);
  const double b2 = z_next + 0.5 * g * Tf * Tf -
                    (pz(0) + pz(1) * T + pz(2) * T2 + Tf * (pz(1) + 2.0 * pz(2) * T));
  const double det = a11 * a22 - a12 * a21;  // = -6 T^5 - 12 T^4 Tf
  if (!(std::abs(det) > 0.0)) return false;
  pz(3) = (b1 * a22 - a12 * b2) / det;
  pz(4) = (a11 * b2 - a21 * b1) / det;
  return pz.allFinite();
}

Mat56 horizontal_boundary_matrix(double ts, const Row6& l) {
  Mat56 B;
  B.row(0) = t_pos<6>(0.0);
  B.row(1) = t_vel<6>(0.0);
  B.row(2) = t_acc<6>(0.0);
  B.row(3) = t_acc<6>(ts);  // errata 3.10: take-off acceleration, not position
  B.row(4) = l;
  return B;
}

Row6 focus_row(const PolyCoeffs<5>& pz, double t, double z_floor, double g) {
  const double z = t_pos<5>(t) * pz;
  const double zdd = t_acc<5>(t) * pz;
  const double w = (z - z_floor) / (zdd + g);
  return t_pos<6>(t) - w * t_acc<6>(t);
}

bool build_horizontal_phase(const PolyCoeffs<5>& pz, double ts, double z_floor, double g, int n_f,
                            HorizontalPhase& hp) {
  if (!(ts > 0.0) || n_f < 1 || n_f > kMaxFocusSamples) return false;
  hp.ts = ts;
  // sample the force-focus rows d(t_k)' at interior midpoints (errata 3.13: 0/0 at the ends):
  // focus_row's arithmetic, with the powers 1, t, ..., t^5 formed once per sample (t_pos<6>;
  // t_pos<5>, t_acc<5> and t_acc<6> hold the same products of the same powers) and z''(t) + g
  // evaluated once for the check and the row
  Eigen::Matrix<double, kMaxFocusSamples, 6> d;
  const double h = ts / n_f;
  for (int k = 0; k < n_f; ++k) {
    const double t = (k + 0.5) * h;
    const Row6 pos6 = t_pos<6>(t);
    Row6 acc6;
    acc6 << 0.0, 0.0, 2 * pos6(0), 6 * pos6(1), 12 * pos6(2), 20 * pos6(3);
    const Eigen::Matrix<double, 1, 5> pos5 = pos6.head<5>(), acc5 = acc6.head<5>();
    const double zdd_g = acc5 * pz + g;
    if (!(std::abs(zdd_g) >= kMinVerticalLegAccel)) return false;
    const double z = pos5 * pz;
    const double w = (z - z_floor) / zdd_g;
    d.row(k) = pos6 - w * acc6;
  }
  // mean focus-point row l' (errata 3.14) and M = int k k' dt by the midpoint rule (eq. 3.15)
  hp.l = d.topRows(n_f).colwise().mean();
  hp.M.setZero();
  for (int k = 0; k < n_f; ++k) {
    const Row6 kk = d.row(k) - hp.l;
    hp.M.noalias() += h * kk.transpose() * kk;
  }
  // null space of B by the column split B = [B_sq | b_last] (errata 3.12)
  const Mat56 B = horizontal_boundary_matrix(ts, hp.l);
  // B_sq^-1 in closed form: rows 0-2 of B_sq are e_0', e_1', 2 e_2', so x = B_sq^-1 b has
  // x_0 = b_0, x_1 = b_1, x_2 = b_2 / 2, and (x_3, x_4) solve the 2 x 2 system of rows 3-4,
  //   [6 T, 12 T^2; l_3, l_4] (x_3, x_4)' = (b_3 - b_2, b_4 - l_0 b_0 - l_1 b_1 - l_2 b_2 / 2)'
  // (a 5 x 5 partial-pivoting LU and its inverse cost ~40 % of this function before)
  const double a11 = 6.0 * ts, a12 = 12.0 * ts * ts, a21 = hp.l(3), a22 = hp.l(4);
  const double det2 = a11 * a22 - a12 * a21;
  const double det = 2.0 * det2;  // det(B_sq)
  if (!std::isfinite(det) || std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det2;
  Mat5 B_sq_inv = Mat5::Zero();
  B_sq_inv(0, 0) = 1.0;
  B_sq_inv(1, 1) = 1.0;
  B_sq_inv(2, 2) = 0.5;
  // x_3 = (a22 p - a12 q) / det2, x_4 = (a11 q - a21 p) / det2 with p = b_3 - b_2 and
  // q = b_4 - l_0 b_0 - l_1 b_1 - l_2 b_2 / 2: the coefficient of each b_k
  const double pq[5][2] = {{0.0, -hp.l(0)}, {0.0, -hp.l(1)}, {-1.0, -0.5 * hp.l(2)}, {1.0, 0.0}, {0.0, 1.0}};
  for (int k = 0; k < 5; ++k) {
    B_sq_inv(3, k) = (a22 * pq[k][0] - a12 * pq[k][1]) * inv;
    B_sq_inv(4, k) = (a11 * pq[k][1] - a21 * pq[k][0]) * inv;
  }
  hp.r.head<5>() = -B_sq_inv * B.col(5);
  hp.r(5) = 1.0;
  // projector onto the focus-optimal member of the solution line (eq. 3.16, errata)
  const double rMr = hp.r.dot(hp.M * hp.r);
  if (!(rMr > 0.0) || !std::isfinite(rMr)) return false;
  hp.omega = Mat6::Identity() - (hp.r * (hp.r.transpose() * hp.M)) / rMr;
  // E = Omega [B_sq^-1; 0] = Omega B^+ (see HorizontalPhase::E), D = T_chi(T_s) E (eq. 3.18)
  hp.E = hp.omega.leftCols<5>() * B_sq_inv;
  Eigen::Matrix<double, 2, 6> T;
  T.row(0) = t_pos<6>(ts);
  T.row(1) = t_vel<6>(ts);
  hp.D.noalias() = T * hp.E;
  return hp.E.allFinite() && hp.D.allFinite();
}

}  // namespace runsim::planner
