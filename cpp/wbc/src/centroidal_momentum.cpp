/// \file centroidal_momentum.cpp
/// Centroidal angular momentum from the mass matrix; see centroidal_momentum.hpp.
#include "runsim/wbc/centroidal_momentum.hpp"

#include <Eigen/Geometry>

namespace runsim::wbc {

Vec3 com_offset_from_mass_matrix(const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Mat3>& R) {
  // skew(c - o) = -M[0:3, 3:6] R' / m
  const Mat3 S = -(M.block<3, 3>(0, 3) * R.transpose()) / M(0, 0);
  // the antisymmetric part (M's block is exactly skew * R up to rounding)
  return Vec3(0.5 * (S(2, 1) - S(1, 2)), 0.5 * (S(0, 2) - S(2, 0)), 0.5 * (S(1, 0) - S(0, 1)));
}

Vec3 centroidal_angular_momentum(const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Vec>& qdot,
                                 const Eigen::Ref<const Mat3>& R) {
  Vec3 P, Lb;
  P.noalias() = M.topRows<3>() * qdot;
  Lb.noalias() = M.middleRows<3>(3) * qdot;
  const Vec3 d = com_offset_from_mass_matrix(M, R);
  return R * Lb - d.cross(P);
}

void centroidal_momentum_row_z(const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Mat3>& R,
                               Eigen::Ref<Vec> a) {
  // L_z = e_z' R Lb - e_z' (d x P) = R.row(2) M[3:6] qdot - (d_x P_y - d_y P_x)
  const Vec3 d = com_offset_from_mass_matrix(M, R);
  a.noalias() = M.middleRows<3>(3).transpose() * R.row(2).transpose();
  a.noalias() -= d.x() * M.row(1).transpose();
  a.noalias() += d.y() * M.row(0).transpose();
}

}  // namespace runsim::wbc
