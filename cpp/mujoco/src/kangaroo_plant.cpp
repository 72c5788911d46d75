#include "runsim/mujoco/kangaroo_plant.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace runsim::mujoco {

namespace {
int require(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::invalid_argument("model: element '" + name + "' missing");
  return id;
}
}  // namespace

KangarooPlant::KangarooPlant(const mjModel* m, mjData* d) : m_(m), d_(d) {
  if (!m || !d) throw std::invalid_argument("KangarooPlant: null mjModel or mjData");
  const char* side[2] = {"l", "r"};
  ids_.base_body = require(m, mjOBJ_BODY, "base");
  for (int k = 0; k < 2; ++k) {
    const std::string s = side[k];
    ids_.foot_bodies[k] = require(m, mjOBJ_BODY, "leg_" + s + "_5");
    ids_.foot_sites[k] = require(m, mjOBJ_SITE, "foot_" + s);
    ids_.soles[k] = require(m, mjOBJ_GEOM, "sole_" + s);
    for (int c = 0; c < 4; ++c)
      ids_.corner_sites[k][c] = require(m, mjOBJ_SITE, "foot_" + s + "_c" + std::to_string(c + 1));
    ids_.link_shank_sites[k] = require(m, mjOBJ_SITE, "link_shank_" + s);
    ids_.link_shank_bodies[k] = require(m, mjOBJ_BODY, "leg_" + s + "_knee");
    ids_.link_ankle_sites[k] = require(m, mjOBJ_SITE, "link_ankle_" + s);
    ids_.link_ankle_bodies[k] = require(m, mjOBJ_BODY, "leg_" + s + "_4");
    if (m->site_bodyid[ids_.foot_sites[k]] != ids_.foot_bodies[k])
      throw std::invalid_argument("model: foot site is not on the foot body");
  }
  ids_.floor = require(m, mjOBJ_GEOM, "floor");
  if (ids_.floor != 0) throw std::invalid_argument("model: the floor must be geom 0");
  for (int a = 0; a < m->nu; ++a) {
    if (m->actuator_trntype[a] != mjTRN_JOINT) throw std::invalid_argument("model: actuators must drive joints");
    ids_.actuated_dofs.push_back(m->jnt_dofadr[m->actuator_trnid[2 * a]]);
  }
  // linkage: two always-active site connects (shank point, ankle point; left, right), dense efc_J
  const bool dense = m->opt.jacobian == mjJAC_DENSE || (m->opt.jacobian == mjJAC_AUTO && m->nv < 60);
  bool ok = dense && m->neq == 2;
  for (int k = 0; ok && k < 2; ++k)
    ok = m->eq_type[k] == mjEQ_CONNECT && m->eq_objtype[k] == mjOBJ_SITE &&
         m->eq_obj1id[k] == ids_.link_shank_sites[k] && m->eq_obj2id[k] == ids_.link_ankle_sites[k];
  if (!ok)
    throw std::invalid_argument(
        "model: the linkage must be two always-active site connects (shank point, ankle point; left, right) "
        "and the constraint Jacobian dense");
  n_links_ = 2;
  if (m->opt.cone != mjCONE_PYRAMIDAL || m->geom_condim[ids_.soles[0]] != 3 || m->geom_condim[ids_.soles[1]] != 3)
    throw std::invalid_argument("model: sole_normal_forces assumes condim 3 soles and pyramidal cones");
  geom_code_.assign(static_cast<std::size_t>(m->ngeom), 4);
  geom_code_[static_cast<std::size_t>(ids_.floor)] = 0;
  geom_code_[static_cast<std::size_t>(ids_.soles[0])] = 1;
  geom_code_[static_cast<std::size_t>(ids_.soles[1])] = 2;
  Jd_feet_ = RowMat::Zero(12, m->nv);
  Jd_link_ = RowMat::Zero(6, m->nv);
  jdb_ = RowMat::Zero(6, m->nv);
}

wbc::WbcModel KangarooPlant::wbc_model() const {
  wbc::WbcModel w;
  w.nv = m_->nv;
  w.actuated_dofs = ids_.actuated_dofs;
  w.tau_max = Vec(m_->nu);
  for (int a = 0; a < m_->nu; ++a)
    w.tau_max[a] = std::min(-m_->actuator_ctrlrange[2 * a], m_->actuator_ctrlrange[2 * a + 1]);
  for (int k = 0; k < 2; ++k) {
    const mjtNum* p0 = m_->site_pos + 3 * ids_.foot_sites[k];
    for (int c = 0; c < 4; ++c) {
      const int s = ids_.corner_sites[k][c];
      if (m_->site_bodyid[s] != ids_.foot_bodies[k])
        throw std::invalid_argument("model: corner site is not on the foot body");
      for (int i = 0; i < 3; ++i) w.corners[k](i, c) = m_->site_pos[3 * s + i] - p0[i];
    }
  }
  double mass = 0.0;
  for (int b = 0; b < m_->nbody; ++b) mass += m_->body_mass[b];
  w.mass = mass;
  w.n_links = n_links_;
  w.dof_parent.assign(m_->dof_parentid, m_->dof_parentid + m_->nv);  // M's tree pattern
  return w;
}

double KangarooPlant::foot_height() const {
  return 0.5 * (d_->site_xpos[3 * ids_.foot_sites[0] + 2] + d_->site_xpos[3 * ids_.foot_sites[1] + 2]);
}

void KangarooPlant::gather(control::Measurement& out) {
  const mjModel* m = m_;
  mjData* d = d_;
  const int nv = m->nv;
  mj_fullM(m, d, out.M.data());
  for (int i = 0; i < nv; ++i) {
    out.h[i] = d->qfrc_bias[i] - d->qfrc_passive[i];
    out.qvel[i] = d->qvel[i];
  }
  for (int k = 0; k < 2; ++k) {
    const int site = ids_.foot_sites[k], body = ids_.foot_bodies[k];
    const mjtNum* pt = d->site_xpos + 3 * site;
    mj_jac(m, d, out.J_feet.row(6 * k).data(), out.J_feet.row(6 * k + 3).data(), pt, body);
    mj_jacDot(m, d, Jd_feet_.row(6 * k).data(), Jd_feet_.row(6 * k + 3).data(), pt, body);
    mj_jacDot(m, d, Jd_link_.row(3 * k).data(), nullptr, d->site_xpos + 3 * ids_.link_shank_sites[k],
              ids_.link_shank_bodies[k]);
    mj_jacDot(m, d, jdb_.row(3 * k).data(), nullptr, d->site_xpos + 3 * ids_.link_ankle_sites[k],
              ids_.link_ankle_bodies[k]);
    for (int i = 0; i < 3; ++i) out.foot_pos(k, i) = pt[i];
    const mjtNum* R = d->site_xmat + 9 * site;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) out.foot_rot(3 * k + i, j) = R[3 * i + j];
  }
  // MuJoCo's own rows of the two connects: the first 6 rows of the dense efc_J (equalities come
  // first); if they are not there (an equality disabled), the Jacobian is NaN and the WBC reports
  // invalid input instead of using contact rows
  bool rows_ok = d->nefc >= 6;
  for (int r = 0; rows_ok && r < 6; ++r) rows_ok = d->efc_type[r] == mjCNSTR_EQUALITY;
  if (rows_ok)
    std::copy(d->efc_J, d->efc_J + 6 * nv, out.J_link.data());
  else
    out.J_link.setConstant(std::numeric_limits<double>::quiet_NaN());
  Jd_link_ -= jdb_;
  out.dJqd_feet.noalias() = Jd_feet_ * out.qvel;
  out.dJqd_link.noalias() = Jd_link_ * out.qvel;
  const mjtNum* Rb = d->xmat + 9 * ids_.base_body;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      out.torso_rot(i, j) = Rb[3 * i + j];
      out.J_torso(i, 3 + j) = Rb[3 * i + j];  // the free joint's angular velocity is in the base frame
    }
  out.dJqd_torso.setZero();  // R (omega_b x omega_b) = 0
  mj_subtreeVel(m, d);
  for (int i = 0; i < 3; ++i) {
    out.com_pos[i] = d->subtree_com[i];
    out.com_vel[i] = d->subtree_linvel[i];
  }
  read_contacts(out);
}

void KangarooPlant::read_contacts(control::Measurement& out) {
  const mjData* d = d_;
  // contacts: OR of the codes of every geom touching the floor (geom 0)
  unsigned code = 0;
  for (int c = 0; c < d->ncon; ++c) {
    const int g1 = d->contact[c].geom[0], g2 = d->contact[c].geom[1];
    if (g1 == ids_.floor) code |= geom_code_[static_cast<std::size_t>(g2)];
    else if (g2 == ids_.floor) code |= geom_code_[static_cast<std::size_t>(g1)];
  }
  out.sole_contact[0] = (code & 1u) != 0;
  out.sole_contact[1] = (code & 2u) != 0;
  body_contact_ = (code & 4u) != 0;
}

void KangarooPlant::sole_normal_forces(double out[2]) const {
  out[0] = out[1] = 0.0;
  for (int c = 0; c < d_->ncon; ++c) {
    const int other = std::max(d_->contact[c].geom[0], d_->contact[c].geom[1]);
    const int k = other == ids_.soles[0] ? 0 : (other == ids_.soles[1] ? 1 : -1);
    if (k < 0) continue;
    // pyramidal cone, condim 3: 4 edge forces per contact; the normal force is their sum
    const int a = d_->contact[c].efc_address;
    if (a < 0) continue;
    out[k] += d_->efc_force[a] + d_->efc_force[a + 1] + d_->efc_force[a + 2] + d_->efc_force[a + 3];
  }
}

}  // namespace runsim::mujoco
