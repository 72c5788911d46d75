/// \file yaw_momentum_task.cpp
/// The WBC's vertical centroidal angular-momentum task (ours, issue 12): see
/// centroidal_momentum.hpp for the maths and WbcSettings::w_yaw_momentum.
#include "runsim/wbc/centroidal_momentum.hpp"
#include "runsim/wbc/whole_body_controller.hpp"

namespace runsim::wbc {

void WholeBodyController::add_yaw_momentum_task(const Eigen::Ref<const RowMat>& M,
                                                const Eigen::Ref<const Vec>& qdot,
                                                const Eigen::Ref<const RowMat>& J_torso) {
  // the base rotation is the base-angular-velocity block of any body's angular Jacobian
  const Mat3 R = J_torso.block<3, 3>(0, 3);
  yaw_momentum_ = centroidal_angular_momentum(M, qdot, R).z();
  const double w = settings_.yaw_momentum_weight_at(mu_switch_);  // the low-friction pair below low_friction_mu
  if (w <= 0.0) return;
  // the exact moment of the corner forces about the CoM (the net force's moment included: the
  // task trades it against the CoM task by the weights; a variant that took the net force's
  // moment at the CoM task's desired force, so as to shape only the corners' distribution,
  // measured worse on both floors: docs/mujoco_run.md, "Vertical angular momentum")
  const double target = -settings_.yaw_momentum_damping_at(mu_switch_) * yaw_momentum_;
  // the term w (g' x - target)^2 / 2: H += w g g' (upper triangle; the caller condenses the
  // linkage forces out and mirrors the result), f -= w g target, over the loaded feet's corner forces
  auto H = H_.topLeftCorner(nr_, nr_);
  auto f = f_.head(nr_);
  // each loaded corner's coefficients g, once, with the QP row of its x force
  constexpr int kCorners = kNumFeet * kCornersPerFoot;
  Eigen::Vector2d g[kCorners];
  int row[kCorners];
  int n = 0;
  for (int k = 0; k < kNumFeet; ++k) {
    if (foot_off_r_[k] < 0) continue;
    for (int j = 0; j < kCornersPerFoot; ++j, ++n) {
      g[n] = yaw_moment_coefficients(corners_w_.col(kCornersPerFoot * k + j), com_pos_);
      row[n] = foot_off_r_[k] + 3 * j;
    }
  }
  for (int c = 0; c < n; ++c) {
    const int i = row[c];
    f(i) -= w * g[c](0) * target;
    f(i + 1) -= w * g[c](1) * target;
    for (int c2 = 0; c2 < n; ++c2) {
      const int i2 = row[c2];
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          if (i + a <= i2 + b) H(i + a, i2 + b) += w * g[c](a) * g[c2](b);
    }
  }
}

double WholeBodyController::contact_yaw_moment() const {
  double m = 0.0;
  for (int c = 0; c < kNumContacts; ++c) {
    const Eigen::Vector2d g = yaw_moment_coefficients(corners_w_.col(c), com_pos_);
    m += g(0) * u_(off_f_ + 3 * c) + g(1) * u_(off_f_ + 3 * c + 1);
  }
  return m;
}

}  // namespace runsim::wbc
