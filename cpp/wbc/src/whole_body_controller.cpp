/// \file whole_body_controller.cpp
/// The inverse-dynamics QP of thesis ch. 6: see whole_body_controller.hpp for the maths.
#include "runsim/common/finite.hpp"
#include "runsim/wbc/whole_body_controller.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace runsim::wbc {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// skew-symmetric cross-product matrix of (6.4): skew(p) x = p x x
Mat3 skew(const Vec3& p) {
  Mat3 s;
  s << 0.0, -p.z(), p.y(), p.z(), 0.0, -p.x(), -p.y(), p.x(), 0.0;
  return s;
}

// rotation vector of R_ref R' (world frame): the orientation error for the PD laws
Vec3 orientation_error(const Mat3& rot_ref, const Mat3& rot) {
  const Eigen::AngleAxisd aa(Mat3(rot_ref * rot.transpose()));
  return aa.angle() * aa.axis();
}

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(what);
}

bool finite3(const Vec3& v) { return v.allFinite(); }

using runsim::all_finite;  // runsim/common/finite.hpp

}  // namespace

const char* to_string(WbcStatus status) {
  switch (status) {
    case WbcStatus::kOk: return "ok";
    case WbcStatus::kInvalidInput: return "invalid input";
    case WbcStatus::kMassMatrixNotPd: return "mass matrix not positive definite";
    case WbcStatus::kQpInfeasible: return "QP infeasible";
    case WbcStatus::kQpMaxIterations: return "QP iteration limit";
    case WbcStatus::kQpFailed: return "QP failed";
    case WbcStatus::kMassMatrixNotTree: return "mass matrix outside the dof tree's pattern";
  }
  return "unknown";
}

void WbcModel::validate() const {
  require(nv > 6, "WbcModel.nv: must exceed 6 (free-floating base plus joints)");
  require(!actuated_dofs.empty(), "WbcModel.actuated_dofs: must not be empty");
  require(static_cast<int>(actuated_dofs.size()) <= nv - 6,
          "WbcModel.actuated_dofs: more entries than joint dofs (nv - 6)");
  for (std::size_t i = 0; i < actuated_dofs.size(); ++i) {
    require(actuated_dofs[i] >= 6 && actuated_dofs[i] < nv,
            "WbcModel.actuated_dofs: every index must be in [6, nv) (the base is unactuated)");
    for (std::size_t j = 0; j < i; ++j)
      require(actuated_dofs[i] != actuated_dofs[j], "WbcModel.actuated_dofs: duplicate index");
  }
  require(tau_max.size() == static_cast<Eigen::Index>(actuated_dofs.size()),
          "WbcModel.tau_max: size must equal actuated_dofs.size()");
  require(tau_max.allFinite() && (tau_max.array() > 0.0).all(),
          "WbcModel.tau_max: every limit must be finite and > 0");
  for (const auto& c : corners) require(c.allFinite(), "WbcModel.corners: must be finite");
  require(std::isfinite(mass) && mass > 0.0, "WbcModel.mass: must be finite and > 0");
  require(n_links >= 0 && n_links <= 2, "WbcModel.n_links: must be in [0, 2]");
  require(dof_parent.empty() || static_cast<int>(dof_parent.size()) == nv,
          "WbcModel.dof_parent: must be empty or have nv entries");
  for (std::size_t k = 0; k < dof_parent.size(); ++k)
    require(dof_parent[k] >= -1 && dof_parent[k] < static_cast<int>(k),
            "WbcModel.dof_parent: each parent must be -1 or a dof before its child");
}

const std::vector<FieldInfo<WbcSettings>>& WbcSettings::fields() {
  static const std::vector<FieldInfo<WbcSettings>> table = [] {
    FieldTable<WbcSettings> t;
    RUNSIM_FIELD(t, w_com, "1/N^2", "CoM (leg force) task weight per axis (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, w_torso, "", "torso orientation weight (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, kp_torso, "1/s^2", "torso orientation stiffness per world axis (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, kp_torso_pitch_forward, "1/s^2",
                 "torso pitch stiffness while the torso leans forward of its reference (ours, issue 12; 0 = "
                 "kp_torso's y for both signs, the thesis)")
        .min(0.0);
    RUNSIM_FIELD(t, kd_torso, "1/s", "torso angular damping (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, kd_torso_push, "1/s",
                 "torso angular damping per axis while a push is recovered (set_push_recovery; ours, "
                 "issue 12; an axis at 0 keeps kd_torso's: all 0 = off)")
        .min(0.0);
    RUNSIM_FIELD(t, kp_torso_push, "1/s^2",
                 "torso stiffness per axis while a push is recovered (set_push_recovery; ours, issue 12; "
                 "an axis at 0 keeps kp_torso's, after the kp_torso_pitch_forward rule: all 0 = off)")
        .min(0.0);
    RUNSIM_FIELD(t, w_stance, "", "stance-foot (zero 6D acceleration) weight (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, kd_stance, "1/s",
                 "stance-foot drift damping (ours; 0 = the thesis's bare zero acceleration; 20 stops the "
                 "slow roll-up of a sole seen when the CoM sits over the other foot, at the price of a "
                 "larger QP/simulator mismatch)")
        .min(0.0);
    RUNSIM_FIELD(t, kp_stance_rot, "1/s^2", "stance-foot tilt stiffness (ours; 0 = thesis)").min(0.0);
    RUNSIM_FIELD(t, w_swing_max, "", "swing-foot position weight at touch-down (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, w_swing_min, "", "swing-foot position weight at lift-off (our choice: 0.1 w_swing_max)").min(0.0);
    RUNSIM_FIELD(t, kp_foot, "1/s^2", "swing-foot position stiffness (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, kd_foot, "1/s", "swing-foot velocity gain (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, w_foot_rot_max, "", "swing-foot orientation weight at touch-down (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, w_foot_rot_min, "", "... at lift-off (our choice: 0.1 w_foot_rot_max)").min(0.0);
    RUNSIM_FIELD(t, kp_foot_rot, "1/s^2", "swing-foot orientation stiffness (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, kd_foot_rot, "1/s", "swing-foot angular damping (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, w_link, "", "closed-linkage task weight (Table A.5)").min(0.0);
    RUNSIM_FIELD(t, w_reg_tau, "", "torque regularisation (our choice; makes the QP strictly convex)").gt(0.0);
    RUNSIM_FIELD(t, w_reg_force, "1/N^2",
                 "contact-force regularisation (our choice: spreads the load over the corners, keeps the "
                 "CoP off the sole edges)")
        .gt(0.0);
    RUNSIM_FIELD(t, w_reg_link, "1/N^2",
                 "linkage-force regularisation (our choice; the only curvature in the 2 directions of "
                 "lambda that the planar linkage's redundant connect rows leave without effect: 1e-6 made "
                 "the QP's Hessian fail Cholesky once w_stance >= 1500)")
        .gt(0.0);
    RUNSIM_FIELD(t, mu, "",
                 "friction coefficient of the floor as the controller knows it (the model's floor: 1); the "
                 "pyramid |f_x| + |f_y| <= friction_margin mu f_z is MuJoCo's pyramidal cone")
        .gt(0.0).max(5.0);
    RUNSIM_FIELD(t, friction_margin, "",
                 "fraction of mu the planned corner forces may use (ours; keeps them off MuJoCo's cone, "
                 "where its soft contact creeps; docs/mujoco_run.md, Friction)")
        .gt(0.0).max(1.0);
    RUNSIM_FIELD(t, w_yaw_momentum, "1/(N m)^2",
                 "vertical centroidal angular-momentum task weight (ours, issue 12: the contact forces' "
                 "moment about the CoM tracks -kd_yaw_momentum L_z; 0 = off, the thesis's tasks)")
        .min(0.0);
    RUNSIM_FIELD(t, kd_yaw_momentum, "1/s",
                 "damping of the vertical centroidal angular momentum by the feet (ours, issue 12)")
        .min(0.0);
    RUNSIM_FIELD(t, low_friction_mu, "",
                 "below this known floor friction mu the yaw-momentum task runs with its low-friction weight "
                 "and damping (ours, issue 12's Monte Carlo; 0 = never)")
        .min(0.0).max(5.0);
    RUNSIM_FIELD(t, w_yaw_momentum_low_friction, "1/(N m)^2",
                 "yaw-momentum task weight when mu < low_friction_mu (ours; mujoco_run_low_friction's)")
        .min(0.0);
    RUNSIM_FIELD(t, kd_yaw_momentum_low_friction, "1/s",
                 "yaw-momentum damping when mu < low_friction_mu (ours; mujoco_run_low_friction's)")
        .min(0.0);
    RUNSIM_FIELD(t, fz_max, "N", "max normal force per contact point (our choice)").gt(0.0);
    RUNSIM_FIELD(t, fz_min, "N",
                 "min normal force per contact point in stance (thesis: 0; ours keeps the CoP off the "
                 "sole's edge; <= fz_max)")
        .min(0.0);
    RUNSIM_FIELD(t, ramp_time, "s", "contact force ramp at touch-down/lift-off (our choice)").range(0.0, 1.0);
    RUNSIM_FIELD(t, dt, "s", "control period (advances the ramp)").gt(0.0);
    RUNSIM_FIELD(t, fallback_decay, "", "fallback torque = decay * previous torque").range(0.0, 1.0);
    RUNSIM_FIELD(t, qp_max_iterations, "", "active-set iteration limit per tick").range(1, 1000000);
    return t.take();
  }();
  return table;
}

void WbcSettings::validate() const {
  validate_fields(*this, fields(), "WbcSettings");
  require(w_swing_min <= w_swing_max, "WbcSettings.w_swing_min: must be in [0, w_swing_max]");
  require(w_foot_rot_min <= w_foot_rot_max, "WbcSettings.w_foot_rot_min: must be in [0, w_foot_rot_max]");
  require(fz_min <= fz_max, "WbcSettings.fz_min: must be in [0, fz_max]");
}

WholeBodyController::WholeBodyController(const WbcModel& model, const WbcSettings& settings)
    : model_((model.validate(), model)),
      settings_((settings.validate(), settings)),
      nv_(model.nv),
      n_act_(static_cast<int>(model.actuated_dofs.size())),
      nu_(n_act_ + 3 * kNumContacts + 3 * model.n_links),
      n_in_(kFrictionRowsPerContact * kNumContacts),
      n_link_rows_(3 * model.n_links),
      off_f_(n_act_),
      off_l_(n_act_ + 3 * kNumContacts),
      mu_(settings.mu),
      mu_switch_(settings.mu),
      n_task_rows_(3 + 6 * kNumFeet + 3 * model.n_links),
      LD_(RowMat::Zero(model.nv, model.nv)),
      parent_(model.dof_parent),
      A_u_(Mat::Zero(model.nv, nu_)),
      Y_(RowMat::Zero(model.nv, n_task_rows_)),
      FY_(6, n_task_rows_),
      J_feet_(RowMat::Zero(6 * kNumFeet, model.nv)),
      J_link_(RowMat::Zero(3 * model.n_links, model.nv)),
      h_(Vec::Zero(model.nv)),
      Q_(Mat::Zero(model.nv, nu_)),
      qdd_mb_(Vec::Zero(model.nv)),
      Dt_(Mat::Zero(nu_, n_task_rows_)),
      dw_(Vec::Zero(n_task_rows_)),
      w_rows_(Vec::Zero(n_task_rows_)),
      a_rows_(Vec::Zero(n_task_rows_)),
      H_(Mat::Zero(nu_, nu_)),
      f_(Vec::Zero(nu_)),
      Hc_(Mat::Zero(nu_, nu_)),
      fc_(Vec::Zero(nu_)),
      H_ll_(LinkMat::Zero(n_link_rows_, n_link_rows_)),
      llt_l_(n_link_rows_),
      B_(Mat::Zero(nu_, n_link_rows_)),
      b_l_(LinkVec::Zero(n_link_rows_)),
      lam_(LinkVec::Zero(n_link_rows_)),
      A_eq_(Mat::Zero(0, nu_)),
      b_eq_(Vec::Zero(0)),
      A_in_(Mat::Zero(n_in_, nu_)),
      l_in_(Vec::Zero(n_in_)),
      u_in_(Vec::Zero(n_in_)),
      lb_(Vec::Zero(nu_)),
      ub_(Vec::Zero(nu_)),
      free_(Eigen::VectorXi::Zero(nu_)),
      u_(Vec::Zero(nu_)),
      tau_(Vec::Zero(n_act_)),
      tau_prev_(Vec::Zero(n_act_)),
      qdd_(Vec::Zero(model.nv)),
      e_buf_(Vec::Zero(6)),
      solver_(nu_, 0, n_in_) {
  if (parent_.empty())
    for (int k = 0; k < nv_; ++k) parent_.push_back(k - 1);  // dense: the chain
  // selection matrix S' (6.2): unit columns at the actuated dofs
  for (int i = 0; i < n_act_; ++i) A_u_(model_.actuated_dofs[static_cast<std::size_t>(i)], i) = 1.0;
  FY_.setZero();
  r_c_.setZero();
  for (int k = 0; k < kNumFeet; ++k) {
    foot_pos_ref_[k].setZero();
    foot_vel_ref_[k].setZero();
    foot_acc_ref_[k].setZero();
    foot_rot_ref_[k].setIdentity();
    a_foot_[k].setZero();
  }
  corners_w_.setZero();
  solver_.settings().max_iterations = settings_.qp_max_iterations;
  solver_.settings().warm_start = true;
  conflicts_.resize(static_cast<std::size_t>(nu_ + n_in_));
  select_free_variables();
}

void WholeBodyController::set_com_acceleration(const Eigen::Ref<const Vec3>& xdd_des) {
  com_acc_des_ = xdd_des;
}

void WholeBodyController::set_foot_reference(Foot foot, const Eigen::Ref<const Vec3>& pos,
                                             const Eigen::Ref<const Vec3>& vel,
                                             const Eigen::Ref<const Vec3>& acc,
                                             const Eigen::Ref<const Mat3>& rot,
                                             double swing_progress) {
  const int k = static_cast<int>(foot);
  foot_pos_ref_[k] = pos;
  foot_vel_ref_[k] = vel;
  foot_acc_ref_[k] = acc;
  foot_rot_ref_[k] = rot;
  swing_progress_[k] = swing_progress;
}

void WholeBodyController::set_torso_reference(const Eigen::Ref<const Mat3>& rot,
                                              const Eigen::Ref<const Vec3>& omega,
                                              const Eigen::Ref<const Vec3>& domega) {
  torso_rot_ref_ = rot;
  torso_omega_ref_ = omega;
  torso_domega_ref_ = domega;
}

void WholeBodyController::set_foot_mode(Foot foot, FootMode mode, bool immediate) {
  const int k = static_cast<int>(foot);
  mode_[k] = mode;
  if (immediate) scale_[k] = (mode == FootMode::kStance) ? 1.0 : 0.0;
}

void WholeBodyController::set_friction_coefficient(double mu, bool low_friction_switch) {
  if (!std::isfinite(mu) || !(mu > 0.0)) return;
  mu_switch_ = low_friction_switch ? mu : settings_.mu;
  if (mu == mu_) return;
  mu_ = mu;
  free_valid_ = false;  // the next update() rebuilds the pyramid rows (and drops the warm start)
}

void WholeBodyController::reset() {
  tau_prev_.setZero();
  tau_.setZero();
  u_.setZero();
  qdd_.setZero();
  solver_.reset_warm_start();
  status_ = WbcStatus::kOk;
  num_conflicts_ = 0;
  push_recovery_ = false;
}

const Mat& WholeBodyController::Q() const {
  // A_u = [S' | Jc' | J_link'] of the last update (the S' columns are set once), then M^-1 A_u
  for (int k = 0; k < kNumFeet; ++k) {
    for (int j = 0; j < kCornersPerFoot; ++j) {
      const int c = kCornersPerFoot * k + j;
      Eigen::Matrix<double, 3, Eigen::Dynamic> Jc = J_feet_.middleRows<3>(6 * k);
      Jc.noalias() -= skew(r_c_.col(c)) * J_feet_.middleRows<3>(6 * k + 3);
      A_u_.middleCols<3>(off_f_ + 3 * c) = Jc.transpose();
    }
  }
  if (n_link_rows_ > 0) A_u_.middleCols(off_l_, n_link_rows_) = J_link_.transpose();
  RowMat X = A_u_;
  solve_mass(X.data(), X.cols(), X.cols());
  Q_ = X;
  return Q_;
}

bool WholeBodyController::mass_fits_tree(const Eigen::Ref<const RowMat>& M) const {
  // every M(k, i), i < k not an ancestor of k, is zero up to rounding: |M_ki| <= 1e-12
  // sqrt(M_kk M_ii) (MuJoCo's mj_fullM writes exact zeros there). k's ancestors decrease along
  // the parent chain (WbcModel::validate), so one walk down i = k - 1, ..., 0 meets them in
  // order: O(nv^2), once
  for (int k = 1; k < nv_; ++k) {
    int a = parent_[k];
    for (int i = k - 1; i >= 0; --i) {
      if (i == a) {
        a = parent_[a];
        continue;
      }
      if (!(std::abs(M(k, i)) <= 1e-12 * std::sqrt(std::abs(M(k, k) * M(i, i))))) return false;
    }
  }
  return true;
}

bool WholeBodyController::factor_mass(const Eigen::Ref<const RowMat>& M) {
  // M = L' D L, L unit lower triangular with L(k, i) != 0 only for i an ancestor of k (no
  // fill-in on a tree; MuJoCo's mj_factorI): eliminate the leaves first, k = nv - 1, ..., 0
  double* L = LD_.data();
  const Eigen::Index n = nv_;
  for (int k = 0; k < nv_; ++k) {
    L[k * n + k] = M(k, k);
    for (int i = parent_[k]; i >= 0; i = parent_[i]) L[k * n + i] = M(k, i);
  }
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    const double d = L[k * n + k];
    if (!(d > 0.0)) return false;  // not positive definite (NaN included)
    double* lk = L + k * n;
    for (int i = parent_[k]; i >= 0; i = parent_[i]) {
      const double t = lk[i] / d;
      double* li = L + static_cast<Eigen::Index>(i) * n;
      for (int j = i; j >= 0; j = parent_[j]) li[j] -= t * lk[j];
      lk[i] = t;
    }
  }
  return true;
}

void WholeBodyController::solve_mass(double* X, Eigen::Index ld, Eigen::Index ncols) const {
  // X <- L^-1 D^-1 L^-T X (M = L' D L, factor_mass): each step a pass over the tree on whole
  // rows of X (contiguous, ncols wide)
  const double* L = LD_.data();
  const Eigen::Index n = nv_;
  for (Eigen::Index k = n - 1; k > 0; --k) {
    const double* xk = X + k * ld;
    // L^-T moves row k only into its ancestors' rows, so a task whose Jacobian is zero on the
    // subtree below k (the other leg's foot and linkage) keeps exact zeros in row k: the axpys
    // skip row k's leading and trailing zero columns (x - l * 0 = x: the same values)
    Eigen::Index c0 = 0, c1 = ncols;
    while (c0 < c1 && xk[c0] == 0.0) ++c0;
    while (c1 > c0 && xk[c1 - 1] == 0.0) --c1;
    for (int i = parent_[k]; i >= 0 && c0 < c1; i = parent_[i]) {
      const double l = L[k * n + i];
      double* xi = X + i * ld;
      for (Eigen::Index c = c0; c < c1; ++c) xi[c] -= l * xk[c];
    }
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    const double d = L[k * n + k];
    double* xk = X + k * ld;
    for (Eigen::Index c = 0; c < ncols; ++c) xk[c] /= d;
  }
  for (Eigen::Index k = 1; k < n; ++k) {
    double* xk = X + k * ld;
    for (int i = parent_[k]; i >= 0; i = parent_[i]) {
      const double l = L[k * n + i];
      const double* xi = X + i * ld;
      for (Eigen::Index c = 0; c < ncols; ++c) xk[c] -= l * xi[c];
    }
  }
}

const Mat& WholeBodyController::task_qp_hessian() const {
  H_task_ = H_.topLeftCorner(nr_, nr_).selfadjointView<Eigen::Upper>();
  return H_task_;
}

const Vec& WholeBodyController::qdd_mb() const {
  qdd_mb_ = -h_;
  solve_mass(qdd_mb_.data(), 1, 1);
  return qdd_mb_;
}

void WholeBodyController::select_free_variables() {
  // free: torques, the forces of every foot with s_k > 0, linkage forces (in this order)
  bool changed = !free_valid_;
  for (int k = 0; k < kNumFeet; ++k) {
    const bool f = scale_[k] > 0.0;
    changed = changed || f != foot_free_[k];
    foot_free_[k] = f;
  }
  if (!changed) return;
  free_valid_ = true;
  int n = 0;
  for (int i = 0; i < n_act_; ++i) free_(n++) = i;
  int blocks = 0;
  for (int k = 0; k < kNumFeet; ++k) {
    foot_off_r_[k] = -1;
    if (!foot_free_[k]) continue;
    foot_off_r_[k] = n;
    for (int i = 0; i < 3 * kCornersPerFoot; ++i) free_(n++) = off_f_ + 3 * kCornersPerFoot * k + i;
    for (int j = 0; j < kCornersPerFoot; ++j) row_contact_[blocks++] = kCornersPerFoot * k + j;
  }
  for (int i = 0; i < n_link_rows_; ++i) free_(n++) = off_l_ + i;
  nr_ = n;
  nq_ = n - n_link_rows_;  // the linkage forces are condensed out of the QP (header)
  nr_in_ = kFrictionRowsPerContact * blocks;
  // friction pyramid rows of the loaded contacts (header: MuJoCo's pyramidal cone, the diamond):
  // s_x f_x + s_y f_y - mu_qp f_z <= 0 for the four sign pairs
  A_in_.setZero();
  const double mu_qp = pyramid_mu();
  for (int b = 0; b < blocks; ++b) {
    const int c = row_contact_[b];
    const int k = c / kCornersPerFoot;
    const int fx = foot_off_r_[k] + 3 * (c % kCornersPerFoot);
    for (int e = 0; e < kFrictionRowsPerContact; ++e) {
      const int r = kFrictionRowsPerContact * b + e;
      A_in_(r, fx) = friction_row_sign(e, 0);
      A_in_(r, fx + 1) = friction_row_sign(e, 1);
      A_in_(r, fx + 2) = -mu_qp;
    }
  }
  l_in_.setConstant(-kInf);
  u_in_.setZero();
  // a new set of variables: the previous active set no longer describes this QP
  solver_.reset_warm_start();
}

void WholeBodyController::fallback(WbcStatus status) {
  // previous torques, damped, inside the limits; forces unknown (zero); no prediction
  status_ = status;
  tau_ = (settings_.fallback_decay * tau_prev_).cwiseMax(-model_.tau_max).cwiseMin(model_.tau_max);
  tau_prev_ = tau_;
  u_.setZero();
  u_.head(n_act_) = tau_;
  qdd_.setZero();
  task_errors_.setZero();
}

WbcStatus WholeBodyController::update(
    const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Vec>& h,
    const Eigen::Ref<const Vec>& qdot, const Eigen::Ref<const RowMat>& J_feet,
    const Eigen::Ref<const Vec>& dJqd_feet, const Eigen::Ref<const RowMat>& foot_pos,
    const Eigen::Ref<const RowMat>& foot_rot, const Eigen::Ref<const RowMat>& J_torso,
    const Eigen::Ref<const Vec>& dJqd_torso, const Eigen::Ref<const RowMat>& torso_rot,
    const Eigen::Ref<const RowMat>& J_link, const Eigen::Ref<const Vec>& dJqd_link) {
  num_conflicts_ = 0;

  // advance the contact-scale ramps (touch-down 0 -> 1, lift-off 1 -> 0)
  const double step = settings_.ramp_time > 0.0 ? settings_.dt / settings_.ramp_time : 1.0;
  for (int k = 0; k < kNumFeet; ++k) {
    const double target = (mode_[k] == FootMode::kStance) ? 1.0 : 0.0;
    scale_[k] = (scale_[k] < target) ? std::min(target, scale_[k] + step)
                                     : std::max(target, scale_[k] - step);
    // n = ramp_time / dt steps of dt / ramp_time land on the target up to rounding: snap, so
    // that the ramp ends (s_k exactly 0 frees the foot's forces) after exactly n updates
    if (std::abs(scale_[k] - target) < 1e-9) scale_[k] = target;
  }

  // sizes, then NaN/Inf in measurements and references
  const bool sizes_ok = M.rows() == nv_ && M.cols() == nv_ && h.size() == nv_ &&
                        qdot.size() == nv_ && J_feet.rows() == 6 * kNumFeet &&
                        J_feet.cols() == nv_ && dJqd_feet.size() == 6 * kNumFeet &&
                        foot_pos.rows() == kNumFeet && foot_pos.cols() == 3 &&
                        foot_rot.rows() == 3 * kNumFeet && foot_rot.cols() == 3 &&
                        J_torso.rows() == 3 && J_torso.cols() == nv_ && dJqd_torso.size() == 3 &&
                        torso_rot.rows() == 3 && torso_rot.cols() == 3 &&
                        J_link.rows() == n_link_rows_ && (n_link_rows_ == 0 || J_link.cols() == nv_) &&
                        dJqd_link.size() == n_link_rows_;
  if (!sizes_ok) {
    fallback(WbcStatus::kInvalidInput);
    return status_;
  }
  bool finite = all_finite(M) && all_finite(h) && all_finite(qdot) && all_finite(J_feet) &&
                all_finite(dJqd_feet) && all_finite(foot_pos) && all_finite(foot_rot) &&
                all_finite(J_torso) && all_finite(dJqd_torso) && all_finite(torso_rot) &&
                all_finite(J_link) && all_finite(dJqd_link) && finite3(com_acc_des_) &&
                finite3(com_pos_) &&
                torso_rot_ref_.allFinite() && finite3(torso_omega_ref_) &&
                finite3(torso_domega_ref_);
  for (int k = 0; k < kNumFeet; ++k)
    finite = finite && finite3(foot_pos_ref_[k]) && finite3(foot_vel_ref_[k]) &&
             finite3(foot_acc_ref_[k]) && foot_rot_ref_[k].allFinite() &&
             std::isfinite(swing_progress_[k]);
  if (!finite) {
    fallback(WbcStatus::kInvalidInput);
    return status_;
  }

  // contact points: world positions and offsets r_j = R c_j from the foot point (6.3-6.5)
  for (int k = 0; k < kNumFeet; ++k) {
    const Mat3 R = foot_rot.middleRows<3>(3 * k);
    const Vec3 p = foot_pos.row(k).transpose();
    for (int j = 0; j < kCornersPerFoot; ++j) {
      const int c = kCornersPerFoot * k + j;
      r_c_.col(c) = R * model_.corners[k].col(j);
      corners_w_.col(c) = p + r_c_.col(c);
    }
  }
  // the inputs that Q() and qdd_mb() need later (diagnostics, on demand)
  J_feet_ = J_feet;
  if (n_link_rows_ > 0) J_link_ = J_link;
  h_ = h;

  // factor M = L' D L on the tree's pattern (6.6; WbcModel::dof_parent), which the first update
  // checks against M's own zeros (a dof_parent that does not fit M would give a wrong M^-1)
  if (!mass_tree_checked_) {
    if (!mass_fits_tree(M)) {
      fallback(WbcStatus::kMassMatrixNotTree);
      return status_;
    }
    mass_tree_checked_ = true;
  }
  if (!factor_mass(M)) {
    fallback(WbcStatus::kMassMatrixNotPd);
    return status_;
  }

  // the QP's variables: swing feet with s_k = 0 drop out (header: reduced QP)
  select_free_variables();
  const int nr = nr_, nt = n_task_rows_;
  // Y = M^-1 J' for the stacked tasks (torso, feet, linkage): two passes over the tree on rows
  // nt wide (header: assembly)
  auto Y = Y_.leftCols(nt);
  Y.middleCols<3>(0) = J_torso.transpose();
  Y.middleCols(3, 6 * kNumFeet) = J_feet.transpose();
  if (n_link_rows_ > 0) Y.middleCols(3 + 6 * kNumFeet, n_link_rows_) = J_link.transpose();
  solve_mass(Y_.data(), Y_.outerStride(), nt);

  // desired task accelerations and weights, row by row (torso, feet, linkage)
  // torso orientation task: domega_des = domega_ref + kp o e_R + kd o (omega_ref - omega)
  {
    const Mat3 R = torso_rot;
    const Vec3 omega = J_torso * qdot;
    // the error is the rotation vector of R_ref R': a forward lean (about +y) gives e_y < 0
    const Vec3 e_torso = orientation_error(torso_rot_ref_, R);
    Vec3 kp_torso = settings_.kp_torso;
    if (settings_.kp_torso_pitch_forward > 0.0 && e_torso.y() < 0.0) kp_torso.y() = settings_.kp_torso_pitch_forward;
    Vec3 kd_torso = settings_.kd_torso;
    if (push_recovery_)
      for (int i = 0; i < 3; ++i) {
        if (settings_.kp_torso_push(i) > 0.0) kp_torso(i) = settings_.kp_torso_push(i);
        if (settings_.kd_torso_push(i) > 0.0) kd_torso(i) = settings_.kd_torso_push(i);
      }
    a_torso_ = torso_domega_ref_ +
               kp_torso.cwiseProduct(e_torso) +
               kd_torso.cwiseProduct(torso_omega_ref_ - omega);
    a_rows_.head<3>() = a_torso_ - dJqd_torso;
    w_rows_.head<3>().setConstant(settings_.w_torso);
  }

  // foot tasks: stance (zero 6D acceleration, weight s_k w_stance) blended with the swing
  // PD law (6.11 with the sign erratum, 6.14 with omega_des = 0), weight (1 - s_k) w_swing(t)
  for (int k = 0; k < kNumFeet; ++k) {
    const auto Jf = J_feet.middleRows<6>(6 * k);
    const Vec6 v = Jf * qdot;
    const Mat3 R = foot_rot.middleRows<3>(3 * k);
    const Vec3 p = foot_pos.row(k).transpose();
    const double s = scale_[k];
    const double prog = std::clamp(swing_progress_[k], 0.0, 1.0);
    const double w_sw = (1.0 - s) * (settings_.w_swing_min +
                                     (settings_.w_swing_max - settings_.w_swing_min) * prog);
    const double w_swr = (1.0 - s) * (settings_.w_foot_rot_min +
                                      (settings_.w_foot_rot_max - settings_.w_foot_rot_min) * prog);
    const double w_st = s * settings_.w_stance;
    Vec6 a_sw;
    a_sw.head<3>() = foot_acc_ref_[k] + settings_.kd_foot.cwiseProduct(foot_vel_ref_[k] - v.head<3>()) +
                     settings_.kp_foot.cwiseProduct(foot_pos_ref_[k] - p);
    const Vec3 e_rot = orientation_error(foot_rot_ref_[k], R);  // shared by both targets
    a_sw.tail<3>() = settings_.kp_foot_rot.cwiseProduct(e_rot) -
                     settings_.kd_foot_rot.cwiseProduct(v.tail<3>());
    // stance target: zero acceleration plus optional drift feedback (kd_stance, kp_stance_rot)
    Vec6 a_st;
    a_st.head<3>() = -settings_.kd_stance * v.head<3>();
    a_st.tail<3>() = settings_.kp_stance_rot * e_rot -
                     settings_.kd_stance * v.tail<3>();
    // blended target: (W_st a_st + W_sw a_sw) / (W_st + W_sw), weight W_st + W_sw
    const int r0 = 3 + 6 * k;
    for (int i = 0; i < 6; ++i) {
      const double wsw = i < 3 ? w_sw : w_swr;
      const double wsum = w_st + wsw;
      w_rows_(r0 + i) = wsum;
      a_foot_[k](i) = wsum > 0.0 ? (w_st * a_st(i) + wsw * a_sw(i)) / wsum : 0.0;
    }
    a_rows_.segment<6>(r0) = a_foot_[k] - dJqd_feet.segment<6>(6 * k);
  }

  // closed-linkage task: J_link qdd + Jdot_link qdot = 0, weight w_link
  if (n_link_rows_ > 0) {
    a_rows_.tail(n_link_rows_) = -dJqd_link;
    w_rows_.tail(n_link_rows_).setConstant(settings_.w_link);
  }

  // every acceleration task (6.15): D = J M^-1 A_u, d = a - Jdot qdot - J qdd_MB
  // = a - Jdot qdot + J M^-1 h; weighted by sqrt(W): the columns of Y are scaled, so that
  // Dt = A_u' Y = (sqrt(W) D)' over the free variables and dw = sqrt(W) d
  for (int i = 0; i < nt; ++i) {
    const double sw = std::sqrt(w_rows_(i));
    Y.col(i) *= sw;
    dw_(i) = sw * a_rows_(i);
  }
  dw_.head(nt).noalias() += Y.transpose() * h;
  auto Dt = Dt_.topLeftCorner(nr, nt);
  // torques: A_u's columns are unit vectors (S'), so their rows of Dt are rows of Y
  for (int i = 0; i < n_act_; ++i) Dt.row(i) = Y.row(model_.actuated_dofs[static_cast<std::size_t>(i)]);
  // corner forces of a loaded foot: Jc_j Y = J_p Y - skew(r_j) J_r Y from the foot's 6 x nt
  // product J_foot Y
  for (int k = 0; k < kNumFeet; ++k) {
    const int o = foot_off_r_[k];
    if (o < 0) continue;
    FY_.leftCols(nt).noalias() = J_feet.middleRows<6>(6 * k) * Y;
    for (int j = 0; j < kCornersPerFoot; ++j) {
      const Vec3 r = r_c_.col(kCornersPerFoot * k + j);
      auto rows = Dt.middleRows<3>(o + 3 * j);
      rows = FY_.topRows<3>().leftCols(nt);
      rows.noalias() -= skew(r) * FY_.bottomRows<3>().leftCols(nt);
    }
  }
  // linkage forces: J_link Y
  if (n_link_rows_ > 0) Dt.bottomRows(n_link_rows_).noalias() = J_link * Y;
  // H = D' W D (upper triangle: one rank-nt update), f = -D' W d
  auto H = H_.topLeftCorner(nr, nr);
  auto f = f_.head(nr);
  H.setZero();
  H.selfadjointView<Eigen::Upper>().rankUpdate(Dt);
  f.noalias() = Dt * dw_.head(nt);
  f = -f;

  // CoM task (6.9-6.10): sum_j f_j = m (xdd_des + [0 0 g]') with weight w_com per axis,
  // over the contacts of the loaded feet (the others carry no force)
  const Vec3 f_leg = model_.mass * (com_acc_des_ + Vec3(0.0, 0.0, kGravity));
  for (int a = 0; a < 3; ++a) {
    const double w = settings_.w_com(a);
    for (int k = 0; k < kNumFeet; ++k) {
      if (foot_off_r_[k] < 0) continue;
      for (int j = 0; j < kCornersPerFoot; ++j) {
        const int ic = foot_off_r_[k] + 3 * j + a;
        f(ic) -= w * f_leg(a);
        for (int k2 = 0; k2 < kNumFeet; ++k2) {
          if (foot_off_r_[k2] < 0) continue;
          for (int j2 = 0; j2 < kCornersPerFoot; ++j2) {
            const int jc = foot_off_r_[k2] + 3 * j2 + a;
            if (ic <= jc) H(ic, jc) += w;
          }
        }
      }
    }
  }

  // vertical angular-momentum task (ours, issue 12; yaw_momentum_task.cpp)
  add_yaw_momentum_task(M, qdot, J_torso);

  // regularisation of u (strict convexity); bounds: torque limits, s_k f_z,min <= f_z <=
  // s_k f_z,max on the loaded feet, the linkage forces free
  H.diagonal().head(n_act_).array() += settings_.w_reg_tau;
  lb_.head(n_act_) = -model_.tau_max;
  ub_.head(n_act_) = model_.tau_max;
  for (int k = 0; k < kNumFeet; ++k) {
    const int o = foot_off_r_[k];
    if (o < 0) continue;
    H.diagonal().segment(o, 3 * kCornersPerFoot).array() += settings_.w_reg_force;
    for (int j = 0; j < kCornersPerFoot; ++j) {
      const int i = o + 3 * j;
      lb_(i) = -kInf;
      ub_(i) = kInf;
      lb_(i + 1) = -kInf;
      ub_(i + 1) = kInf;
      lb_(i + 2) = scale_[k] * settings_.fz_min;
      ub_(i + 2) = scale_[k] * settings_.fz_max;
    }
  }
  if (n_link_rows_ > 0) {
    H.diagonal().tail(n_link_rows_).array() += settings_.w_reg_link;
    lb_.segment(nr - n_link_rows_, n_link_rows_).setConstant(-kInf);
    ub_.segment(nr - n_link_rows_, n_link_rows_).setConstant(kInf);
  }
  // condense the linkage forces out (header: condensed linkage forces): H_c = H_xx - B B',
  // g_c = g_x - B b with H_ll = L_l L_l', B = H_xl L_l^-T, b = L_l^-1 g_l (upper triangles)
  const int nq = nq_, nl = n_link_rows_;
  auto Hc = Hc_.topLeftCorner(nq, nq);
  auto fc = fc_.head(nq);
  Hc.triangularView<Eigen::Upper>() = H.topLeftCorner(nq, nq);
  fc = f.head(nq);
  if (nl > 0) {
    H_ll_.triangularView<Eigen::Upper>() = H.bottomRightCorner(nl, nl);
    llt_l_.compute(H_ll_);
    if (llt_l_.info() != Eigen::Success) {
      fallback(WbcStatus::kQpFailed);
      return status_;
    }
    auto B = B_.topRows(nq);
    B = H.topRightCorner(nq, nl);
    llt_l_.matrixU().solveInPlace<Eigen::OnTheRight>(B);  // B L_l' = H_xl
    b_l_ = f.tail(nl);
    llt_l_.matrixL().solveInPlace(b_l_);
    Hc.selfadjointView<Eigen::Upper>().rankUpdate(B, -1.0);
    fc.noalias() -= B * b_l_;
  }
  // the lower triangle mirrors the upper one (the solver reads the upper; hessian() is whole)
  for (int j = 0; j < nq; ++j)
    for (int i = j + 1; i < nq; ++i) Hc(i, j) = Hc(j, i);

  // solve (warm-started from the previous tick's active set while the variables stay)
  const qp::QpStatus qs =
      solver_.solve(Hc, fc, A_eq_.leftCols(nq), b_eq_, A_in_.topLeftCorner(nr_in_, nq),
                    l_in_.head(nr_in_), u_in_.head(nr_in_), lb_.head(nq), ub_.head(nq));
  if (qs != qp::QpStatus::kOptimal) {
    if (qs == qp::QpStatus::kInfeasible) {
      translate_conflicts();
      const int n = num_conflicts_;
      fallback(WbcStatus::kQpInfeasible);
      num_conflicts_ = n;
    } else {
      fallback(qs == qp::QpStatus::kMaxIterations ? WbcStatus::kQpMaxIterations
                                                  : WbcStatus::kQpFailed);
    }
    return status_;
  }
  const auto x = solver_.x();
  if (!x.allFinite()) {
    fallback(WbcStatus::kQpFailed);
    return status_;
  }
  // full layout: the forces of the unloaded feet are exactly zero
  u_.setZero();
  for (int i = 0; i < nq; ++i) u_(free_(i)) = x(i);
  // the linkage forces: lambda* = -H_ll^-1 (H_lx x + g_l) = -L_l^-T (B' x + b)
  if (nl > 0) {
    lam_.noalias() = B_.topRows(nq).transpose() * x;
    lam_ += b_l_;
    llt_l_.matrixU().solveInPlace(lam_);
    u_.segment(off_l_, nl) = -lam_;
  }
  tau_ = u_.head(n_act_);
  tau_prev_ = tau_;
  status_ = WbcStatus::kOk;

  // predicted acceleration (6.6): qdd = M^-1 (A_u u - h), with A_u u = S' tau + sum_k J_k'
  // [sum_j f_j; sum_j r_j x f_j] + J_link' lambda (Jc_j' f = J_p' f + J_r' (r_j x f))
  qdd_ = -h;
  for (int i = 0; i < n_act_; ++i) qdd_(model_.actuated_dofs[static_cast<std::size_t>(i)]) += u_(i);
  for (int k = 0; k < kNumFeet; ++k) {
    if (foot_off_r_[k] < 0) continue;
    Vec6 w = Vec6::Zero();
    for (int j = 0; j < kCornersPerFoot; ++j) {
      const int c = kCornersPerFoot * k + j;
      const Vec3 fc = u_.segment<3>(off_f_ + 3 * c);
      w.head<3>() += fc;
      w.tail<3>() += r_c_.col(c).cross(fc);
    }
    qdd_.noalias() += J_feet.middleRows<6>(6 * k).transpose() * w;
  }
  if (n_link_rows_ > 0) qdd_.noalias() += J_link.transpose() * u_.tail(n_link_rows_);
  solve_mass(qdd_.data(), 1, 1);
  Vec3 fsum = Vec3::Zero();
  for (int c = 0; c < kNumContacts; ++c) fsum += u_.segment<3>(off_f_ + 3 * c);
  task_errors_(0) = (fsum - f_leg).lpNorm<Eigen::Infinity>();
  e_buf_.head<3>() = dJqd_torso - a_torso_;
  e_buf_.head<3>().noalias() += J_torso * qdd_;
  task_errors_(1) = e_buf_.head<3>().lpNorm<Eigen::Infinity>();
  for (int k = 0; k < kNumFeet; ++k) {
    e_buf_ = dJqd_feet.segment<6>(6 * k) - a_foot_[k];
    e_buf_.noalias() += J_feet.middleRows<6>(6 * k) * qdd_;
    task_errors_(2 + k) = e_buf_.lpNorm<Eigen::Infinity>();
  }
  yaw_momentum_rate_ = contact_yaw_moment();
  task_errors_(4) = 0.0;
  for (int l = 0; l < model_.n_links; ++l) {
    e_buf_.head<3>() = dJqd_link.segment<3>(3 * l);
    e_buf_.head<3>().noalias() += J_link.middleRows<3>(3 * l) * qdd_;
    task_errors_(4) = std::max(task_errors_(4), e_buf_.head<3>().lpNorm<Eigen::Infinity>());
  }
  return status_;
}

void WholeBodyController::translate_conflicts() {
  // map the QP's constraint ids to torque limits, force bounds and friction rows
  num_conflicts_ = 0;
  const int n = std::min<int>(solver_.num_conflicting(), static_cast<int>(conflicts_.size()));
  const qp::ConstraintId* ids = solver_.conflicting();
  for (int i = 0; i < n; ++i) {
    const qp::ConstraintId& id = ids[i];
    WbcConflict c{WbcConflict::Kind::kFriction, 0, -1, static_cast<int>(id.side)};
    if (id.kind == qp::ConstraintKind::kBound) {
      const int full = free_(id.index);  // QP variable -> index into u
      if (full < n_act_) {
        c.kind = WbcConflict::Kind::kTorqueLimit;
        c.index = full;
      } else if (full < off_l_) {
        const int rel = full - off_f_;
        c.index = rel / 3;
        c.axis = rel % 3;
        c.kind = c.axis == 2 ? WbcConflict::Kind::kNormalForce : WbcConflict::Kind::kTangentForce;
      } else {
        continue;  // linkage forces carry no bounds
      }
    } else if (id.kind == qp::ConstraintKind::kInequality) {
      c.kind = WbcConflict::Kind::kFriction;
      c.index = row_contact_[static_cast<std::size_t>(id.index / kFrictionRowsPerContact)];
      c.axis = id.index % kFrictionRowsPerContact;  // the edge (WbcConflict::axis)
    } else {
      continue;  // no equality rows in this QP
    }
    conflicts_[static_cast<std::size_t>(num_conflicts_++)] = c;
  }
}

std::string WholeBodyController::describe_conflicts() const {
  std::ostringstream os;
  static const char* kAxis[] = {"x", "y", "z"};
  for (int i = 0; i < num_conflicts_; ++i) {
    const WbcConflict& c = conflicts_[static_cast<std::size_t>(i)];
    if (i) os << "; ";
    const char* side = c.side < 0 ? "lower" : (c.side > 0 ? "upper" : "both");
    switch (c.kind) {
      case WbcConflict::Kind::kTorqueLimit:
        os << "torque limit of actuated joint " << c.index << " (" << side << ")";
        break;
      case WbcConflict::Kind::kNormalForce:
        os << "normal-force bound of contact " << c.index << " (" << side << ")";
        break;
      case WbcConflict::Kind::kTangentForce:
        os << "tangential force " << kAxis[c.axis] << " of contact " << c.index << " (" << side << ")";
        break;
      case WbcConflict::Kind::kFriction:
        os << "friction pyramid edge (" << (friction_row_sign(c.axis, 0) > 0 ? "+" : "-") << "x, "
           << (friction_row_sign(c.axis, 1) > 0 ? "+" : "-") << "y) of contact " << c.index;
        break;
    }
  }
  return os.str();
}

}  // namespace runsim::wbc
