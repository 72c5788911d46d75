/// \file centroidal_momentum.hpp
/// Centroidal angular momentum of a floating-base tree from the joint-space inertia matrix alone
/// (no simulator calls), and the WBC's vertical angular-momentum task (issue 12, ours).
///
/// Velocity layout (MuJoCo's free joint, the layout of every WBC input): qdot = [v_o ; omega_b ;
/// joints] with v_o the world velocity of the base origin o and omega_b the base's angular velocity
/// in the base frame. The generalized momentum M qdot = dT/dqdot then has
///   rows 0..2:  P = sum_i m_i v_i                     (total linear momentum, world)
///   rows 3..5:  R' L_o, L_o = sum_i (x_i - o) x p_i   (angular momentum about o, base frame)
/// with R the base's rotation (world from base). The kinetic energy's cross term m v_o . (R omega_b
/// x (c - o)) gives M[0:3, 3:6] = -m skew(c - o) R, with m = M(0, 0) and c the CoM, so c - o is
/// read off M too, and the angular momentum about the CoM (world) is
///   L_G = R (M qdot)[3:6] - (c - o) x (M qdot)[0:3].
/// R is the base-angular-velocity block of any body's angular Jacobian: omega_world = R omega_b +
/// (joint terms) for every body of the tree, so R = J_torso[:, 3:6].
///
/// Task (ours; the thesis has none, it names arms as the fix of the torso's yaw momentum): gravity
/// acts at the CoM, so the rate of the centroidal angular momentum about z is exactly the moment
/// of the contact forces about the CoM,
///   dL_G,z/dt = sum_j ((p_j - c)_x f_j,y - (p_j - c)_y f_j,x),
/// linear in the QP's corner forces (no Adot qdot needed). The WBC adds the weighted term
///   w_yaw_momentum (dL_z/dt - Ldot_des)^2,   Ldot_des = -kd_yaw_momentum L_G,z,
/// which damps the robot's vertical angular momentum with the feet instead of letting the torso's
/// yaw task ask the soles for whatever moment its PD law wants.
#pragma once

#include <Eigen/Core>

#include "runsim/common/fwd.hpp"

namespace runsim::wbc {

/// CoM minus base origin (world, m) from M[0:3, 3:6] = -m skew(c - o) R (see the file comment).
/// \param M nv x nv joint-space inertia (floating base first), R world from base.
Vec3 com_offset_from_mass_matrix(const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Mat3>& R);

/// Centroidal angular momentum L_G (world, kg m^2/s) from M, qdot and the base rotation R.
Vec3 centroidal_angular_momentum(const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Vec>& qdot,
                                 const Eigen::Ref<const Mat3>& R);

/// The z row of the centroidal momentum matrix: L_G,z = a' qdot (a has nv entries; written into
/// `a`, no allocation).
void centroidal_momentum_row_z(const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Mat3>& R,
                               Eigen::Ref<Vec> a);

/// Moment about z of a force f at point p about the point c: (p - c)_x f_y - (p - c)_y f_x, as the
/// two coefficients [d/df_x, d/df_y] = [-(p - c)_y, (p - c)_x].
inline Eigen::Vector2d yaw_moment_coefficients(const Vec3& p, const Vec3& c) {
  return Eigen::Vector2d(-(p.y() - c.y()), p.x() - c.x());
}

}  // namespace runsim::wbc
