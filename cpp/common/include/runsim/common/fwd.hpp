/// \file fwd.hpp
/// Scalar and Eigen typedefs shared by every runsim component.
#pragma once

#include <Eigen/Core>

namespace runsim {

using Scalar = double;

/// Dynamic column vector (sized by nv, nu, n_in...; allocate once, in set-up).
using Vec = Eigen::VectorXd;
/// Dynamic column-major matrix.
using Mat = Eigen::MatrixXd;
/// Dynamic row-major matrix: what a C-order numpy array maps to without a copy.
using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;

using RefVec = Eigen::Ref<Vec>;
using ConstRefVec = Eigen::Ref<const Vec>;
using RefMat = Eigen::Ref<Mat>;
using ConstRefMat = Eigen::Ref<const Mat>;
using ConstRefRowMat = Eigen::Ref<const RowMat>;

/// Standard gravity in m s^-2 (the thesis uses g = [0, 0, -g]').
inline constexpr double kGravity = 9.81;

}  // namespace runsim
