/// \file horizon.cpp
/// Horizontal solution over n preview phases (thesis 3.19-3.27).
#include "runsim/planner/horizon.hpp"

#include <Eigen/LU>

namespace runsim::planner {

namespace {
/// Flight map A_F = [1 T_f; 0 1] (eq. 3.24).
inline Eigen::Matrix2d flight_map(double tf) {
  Eigen::Matrix2d A;
  A << 1.0, tf, 0.0, 1.0;
  return A;
}
}  // namespace

void horizon_affine(const HorizontalPhase* phases, const HorizonInputs& in, HorizonAffine& aff) {
  const int n = in.n;
  aff.n = n;
  aff.G.setZero();
  aff.h.setZero();
  for (int i = 0; i < n; ++i) {
    const Mat25& D = phases[i].D;
    const Eigen::Matrix2d Da = D.leftCols<2>();
    if (i == 0) {
      // first phase: touch-down state and acceleration are the measured/predicted inputs
      aff.h.row(0) = Da.row(0) * in.s_td1 + D(0, 2) * in.a_td1.transpose();
      aff.h.row(1) = Da.row(1) * in.s_td1 + D(1, 2) * in.a_td1.transpose();
    } else {
      // touch-down of phase i is the flight continuation of take-off i-1 (eq. 3.24)
      const Eigen::Matrix2d DaAf = Da * flight_map(in.tf[i]);
      aff.G.block(2 * i, 0, 2, i).noalias() = DaAf * aff.G.block(2 * (i - 1), 0, 2, i);
      aff.h.middleRows<2>(2 * i).noalias() = DaAf * aff.h.middleRows<2>(2 * (i - 1));
    }
    // own footstep (d_delta) and, for the last phase, the final take-off acceleration (d_gamma)
    aff.G.block(2 * i, i, 2, 1) = D.col(4);
    if (i == n - 1) aff.h.middleRows<2>(2 * i).noalias() += D.col(3) * in.a_ton.transpose();
  }
}

void horizon_propagate(const HorizontalPhase* phases, const HorizonInputs& in,
                       const Eigen::Ref<const Eigen::MatrixXd>& X, Eigen::Ref<Eigen::MatrixXd> s_to,
                       Eigen::Ref<Eigen::MatrixXd> s_td) {
  const int n = in.n;
  for (int a = 0; a < 2; ++a) {
    Vec2 td = in.s_td1.col(a);
    for (int i = 0; i < n; ++i) {
      if (i > 0) td = flight_map(in.tf[i]) * s_to.block<2, 1>(2 * (i - 1), a);
      s_td.block<2, 1>(2 * i, a) = td;
      // eq. 3.19 with H = [S_TD; a_TD; a_TO; chi_ft]
      const Mat25& D = phases[i].D;
      const double a_td = (i == 0) ? in.a_td1(a) : 0.0;
      const double a_to = (i == n - 1) ? in.a_ton(a) : 0.0;
      s_to.block<2, 1>(2 * i, a) =
          D.leftCols<2>() * td + D.col(2) * a_td + D.col(3) * a_to + D.col(4) * X(i, a);
    }
  }
}

namespace {

/// The stacked per-phase maps of eq. 3.21 (tests only, allocates): block-diagonal D_alpha
/// (2n x 2n) and D_delta (2n x n), D_beta = Z_1' d_beta,1 and D_gamma = Z_N' d_gamma,n (2n).
void stack_phase_maps(const HorizontalPhase* phases, int n, Eigen::MatrixXd& Da, Eigen::MatrixXd& Dd,
                      Eigen::VectorXd& Db, Eigen::VectorXd& Dg) {
  const int m = 2 * n;
  Da = Eigen::MatrixXd::Zero(m, m);
  Dd = Eigen::MatrixXd::Zero(m, n);
  for (int i = 0; i < n; ++i) {
    Da.block<2, 2>(2 * i, 2 * i) = phases[i].D.leftCols<2>();
    Dd.block<2, 1>(2 * i, i) = phases[i].D.col(4);
  }
  Db = Eigen::VectorXd::Zero(m);
  Dg = Eigen::VectorXd::Zero(m);
  Db.head<2>() = phases[0].D.col(2);
  Dg.tail<2>() = phases[n - 1].D.col(3);
}

}  // namespace

Eigen::VectorXd horizon_take_off_matrix_form(const HorizontalPhase* phases, const HorizonInputs& in,
                                             int axis, const Eigen::VectorXd& x_ft) {
  const int n = in.n, m = 2 * n;
  Eigen::MatrixXd Da, Dd;
  Eigen::VectorXd Db, Dg;
  stack_phase_maps(phases, n, Da, Dd, Db, Dg);
  // selection matrices (eq. 3.22, errata): Z_1 first state, Z_T states 2..n, Z_0 states 1..n-1
  Eigen::MatrixXd Z1 = Eigen::MatrixXd::Zero(2, m), ZT = Eigen::MatrixXd::Zero(m - 2, m),
                  Z0 = Eigen::MatrixXd::Zero(m - 2, m);
  Z1.leftCols(2).setIdentity();
  ZT.rightCols(m - 2).setIdentity();
  Z0.leftCols(m - 2).setIdentity();
  // block-diagonal flight maps A_F,i (eq. 3.25)
  Eigen::MatrixXd AF = Eigen::MatrixXd::Zero(m - 2, m - 2);
  for (int i = 1; i < n; ++i) AF.block<2, 2>(2 * (i - 1), 2 * (i - 1)) = flight_map(in.tf[i]);
  // eq. 3.26 with D_R = (I - D_alpha Z_T' A_F Z_0)^-1
  const Eigen::MatrixXd DR_inv = Eigen::MatrixXd::Identity(m, m) - Da * ZT.transpose() * AF * Z0;
  const Eigen::Matrix2d Da1 = phases[0].D.leftCols<2>();
  const Eigen::VectorXd rhs = Z1.transpose() * (Da1 * in.s_td1.col(axis)) + Db * in.a_td1(axis) +
                              Dg * in.a_ton(axis) + Dd * x_ft;
  return DR_inv.partialPivLu().solve(rhs);
}

Eigen::VectorXd horizon_touch_down_matrix_form(const HorizontalPhase* phases,
                                               const HorizonInputs& in, int axis,
                                               const Eigen::VectorXd& x_ft,
                                               const Eigen::VectorXd& s_to) {
  const int n = in.n;
  Eigen::MatrixXd Da, Dd;
  Eigen::VectorXd Db, Dg;
  stack_phase_maps(phases, n, Da, Dd, Db, Dg);
  const Eigen::VectorXd rhs = s_to - Db * in.a_td1(axis) - Dg * in.a_ton(axis) - Dd * x_ft;
  return Da.partialPivLu().solve(rhs);
}

}  // namespace runsim::planner
