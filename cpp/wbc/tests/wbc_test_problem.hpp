/// \file wbc_test_problem.hpp
/// A seeded synthetic robot for the controller tests: Kangaroo's dimensions (nv = 22, 12
/// actuated dofs, 2 linkage constraints) with random but well-conditioned dynamics data.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "runsim/wbc/whole_body_controller.hpp"

namespace runsim::wbc::test {

/// Kangaroo's layout: free base 0..5, per leg 6 actuated dofs then femur, knee.
inline WbcModel kangaroo_like_model() {
  WbcModel m;
  m.nv = 22;
  m.actuated_dofs = {6, 7, 8, 9, 10, 11, 14, 15, 16, 17, 18, 19};
  m.tau_max.resize(12);
  m.tau_max << 80, 230, 139, 1100, 140, 82, 80, 230, 139, 1100, 140, 82;
  for (int k = 0; k < kNumFeet; ++k) {
    m.corners[static_cast<std::size_t>(k)] << 0.105, 0.105, -0.105, -0.105,  //
        0.045, -0.045, 0.045, -0.045,                                        //
        0.0, 0.0, 0.0, 0.0;
  }
  m.mass = 41.2;
  m.n_links = 2;
  return m;
}

/// Measurements of one tick, stored as the row-major matrices that update() reads.
struct TickData {
  RowMat M, J_feet, foot_pos, foot_rot, J_torso, torso_rot, J_link;
  Vec h, qdot, dJqd_feet, dJqd_torso, dJqd_link;

  WbcStatus run(WholeBodyController& c) const {
    return c.update(M, h, qdot, J_feet, dJqd_feet, foot_pos, foot_rot, J_torso, dJqd_torso,
                    torso_rot, J_link, dJqd_link);
  }
};

/// Random, seeded tick data: M = B B' + nv I scaled to the robot's inertia range, Jacobians
/// of order one, rotations close to the identity, feet at +-0.1 m.
inline TickData random_tick(unsigned seed, int nv = 22) {
  std::mt19937 gen(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  auto randn = [&](int r, int c) {
    RowMat a(r, c);
    for (int i = 0; i < r; ++i)
      for (int j = 0; j < c; ++j) a(i, j) = n01(gen);
    return a;
  };
  auto randv = [&](int r) { return Vec(randn(r, 1)); };
  auto small_rotation = [&]() {
    const Vec3 w = 0.1 * Vec3(n01(gen), n01(gen), n01(gen));
    return Mat3(Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix());
  };
  TickData t;
  const RowMat B = randn(nv, nv);
  t.M = 0.05 * (B * B.transpose()) + 0.5 * RowMat::Identity(nv, nv);
  t.h = 10.0 * randv(nv);
  t.qdot = 0.3 * randv(nv);
  t.J_feet = randn(12, nv);
  t.dJqd_feet = randv(12);
  t.foot_pos.resize(2, 3);
  t.foot_pos << 0.0, 0.1, 0.0, 0.0, -0.1, 0.0;
  t.foot_rot.resize(6, 3);
  t.foot_rot.topRows<3>() = small_rotation();
  t.foot_rot.bottomRows<3>() = small_rotation();
  t.J_torso = randn(3, nv);
  t.dJqd_torso = randv(3);
  t.torso_rot = small_rotation();
  t.J_link = randn(6, nv);
  t.dJqd_link = randv(6);
  return t;
}

/// Kangaroo's dof tree (MuJoCo's dof_parentid): a free base (0-5), then two legs with a
/// linkage branch each.
inline std::vector<int> kangaroo_dof_parent() {
  return {-1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 8, 12, 5, 14, 15, 16, 17, 18, 16, 20};
}

/// A random mass matrix with that tree's branch-induced pattern exactly: M = L' D L with L unit
/// lower triangular, random on the pattern, and D > 0 (entries off the pattern are exact zeros).
inline RowMat tree_mass_matrix(unsigned seed, const std::vector<int>& parent) {
  const int nv = static_cast<int>(parent.size());
  std::mt19937 gen(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  RowMat L = RowMat::Identity(nv, nv);
  for (int k = 0; k < nv; ++k)
    for (int i = parent[static_cast<std::size_t>(k)]; i >= 0; i = parent[static_cast<std::size_t>(i)])
      L(k, i) = 0.5 * n01(gen);
  Vec D(nv);
  for (int k = 0; k < nv; ++k) D(k) = 0.05 + std::abs(n01(gen));
  return L.transpose() * D.asDiagonal() * L;
}

}  // namespace runsim::wbc::test
