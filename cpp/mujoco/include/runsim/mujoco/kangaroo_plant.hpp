/// \file kangaroo_plant.hpp
/// The Kangaroo-like biped in MuJoCo as the controller's plant: fills a control::Measurement
/// from mjModel/mjData through MuJoCo's C API, reads contacts, applies torques and pushes.
///
/// Compiled against the headers and libmujoco of the PyPI `mujoco` wheel (one MuJoCo in the
/// process). Conventions as runsim.sim.robot: the foot point is the sole centre (site foot_X),
/// corners foot_X_c1..c4, foot Jacobians [linear; angular] world frame at the foot point; the
/// linkage Jacobian is MuJoCo's own efc_J block of the two `connect` equalities (dense).
/// Call gather() after mj_step1 (or mj_forward) and before mj_step2.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "runsim/common/fwd.hpp"
#include "runsim/control/measurement.hpp"
#include "runsim/wbc/whole_body_controller.hpp"

namespace runsim::mujoco {

/// Ids and addresses of the model's named elements (left = 0, right = 1).
struct KangarooIds {
  int base_body = -1;
  std::array<int, 2> foot_bodies{}, foot_sites{}, soles{};
  std::array<std::array<int, 4>, 2> corner_sites{};
  std::array<int, 2> link_shank_sites{}, link_shank_bodies{}, link_ankle_sites{}, link_ankle_bodies{};
  std::vector<int> actuated_dofs;  ///< dof address of each actuator's joint, actuator order
  int floor = -1;
};

class KangarooPlant {
 public:
  /// Resolve the named elements and check the model's structure.
  /// \throws std::invalid_argument naming what is missing or unsupported.
  KangarooPlant(const mjModel* m, mjData* d);

  const mjModel* model() const { return m_; }
  mjData* data() const { return d_; }
  const KangarooIds& ids() const { return ids_; }
  int nv() const { return m_->nv; }
  int n_links() const { return n_links_; }
  int n_act() const { return m_->nu; }

  /// The robot as the WBC sees it (nv, actuated dofs, limits from ctrlrange, corners, mass).
  wbc::WbcModel wbc_model() const;
  /// Mean height of the two foot points (the planner's foot_height_m when standing).
  double foot_height() const;

  /// Dynamics, CoM state and sole contacts of the current MjData (after mj_step1): mj_fullM,
  /// one mj_jac + mj_jacDot per foot, two mj_jacDot per linkage, one mj_subtreeVel.
  void gather(control::Measurement& out);
  /// Only the sole contacts of the current MjData (gather() does this too): for a loop whose
  /// controller sees a nominal model while the contacts are those of the simulated robot.
  void read_contacts(control::Measurement& out);
  /// Whether a geom other than the two soles touched the floor at the last gather().
  bool body_contact() const { return body_contact_; }
  /// MuJoCo's normal contact force on each sole from the last mj_step2 (pyramidal cones).
  void sole_normal_forces(double out[2]) const;

 private:
  const mjModel* m_;
  mjData* d_;
  KangarooIds ids_;
  int n_links_ = 0;
  bool body_contact_ = false;
  std::vector<unsigned char> geom_code_;  ///< 1 left sole, 2 right sole, 4 other (floor: 0)
  RowMat Jd_feet_, Jd_link_, jdb_;        ///< Jdot buffers (12 x nv, 6 x nv, 6 x nv)
};

}  // namespace runsim::mujoco
