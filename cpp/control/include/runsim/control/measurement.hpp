/// \file measurement.hpp
/// What the running controller needs from the robot each tick, and what it sends back.
/// No simulator types: a MuJoCo plant (cpp/mujoco), another simulator or a real robot fills it.
#pragma once

#include <array>

#include "runsim/common/fwd.hpp"
#include "runsim/planner/running_planner.hpp"
#include "runsim/wbc/whole_body_controller.hpp"

namespace runsim::control {

using RowMat23 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;
using RowMat63 = Eigen::Matrix<double, 6, 3, Eigen::RowMajor>;
using RowMat33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

/// The measured state and dynamics of one tick (world frame, SI units). Sized once by
/// Measurement(nv, n_links); filling it must not resize anything.
struct Measurement {
  Measurement() = default;
  Measurement(int nv, int n_links);

  int nv = 0;
  int n_links = 0;
  Vec3 com_pos = Vec3::Zero();          ///< whole-body CoM, m
  Vec3 com_vel = Vec3::Zero();          ///< whole-body CoM velocity, m/s
  std::array<bool, 2> sole_contact{true, true};  ///< a sole touches the ground [left, right]
  RowMat M;                             ///< nv x nv joint-space inertia
  Vec h;                                ///< nv: C qdot + tau_g - tau_passive
  Vec qvel;                             ///< nv generalized velocities
  RowMat J_feet;                        ///< 12 x nv: per foot [linear; angular] at the foot point
  Vec dJqd_feet;                        ///< 12: Jdot qdot of both feet
  RowMat23 foot_pos = RowMat23::Zero(); ///< foot points (sole centres) [left; right], m
  RowMat63 foot_rot = RowMat63::Zero(); ///< the two rotations world-from-foot, stacked
  RowMat J_torso;                       ///< 3 x nv angular Jacobian of the torso
  Vec3 dJqd_torso = Vec3::Zero();       ///< Jdot_torso qdot
  RowMat33 torso_rot = RowMat33::Identity();  ///< world from torso
  RowMat J_link;                        ///< (3 n_links) x nv linkage residual Jacobian
  Vec dJqd_link;                        ///< 3 n_links
};

/// What the controller commands, plus the status of the tick.
struct Command {
  Vec tau;                                              ///< n_act joint torques (N m, N)
  wbc::WbcStatus wbc_status = wbc::WbcStatus::kOk;
  planner::PlannerStatus planner_status = planner::PlannerStatus::kOk;
};

}  // namespace runsim::control
