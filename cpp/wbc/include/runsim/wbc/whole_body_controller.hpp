/// \file whole_body_controller.hpp
/// Inverse-dynamics whole-body controller of the thesis, chapter 6 (after Engelsberger [22]).
///
/// Decision vector (all world frame, SI units):
///   u = [ tau (n_act, N m or N) ; F_c (3 n_c = 24, N) ; lambda (3 n_links, N) ]
/// with tau the actuated joint torques, F_c the forces of the 4 corner points of each foot
/// (eq. 6.3-6.5) and lambda the forces of the closed-linkage point constraints (the passive
/// femur/knee linkage of each leg; MuJoCo's `connect`). Equation of motion (6.2, 6.5):
///   M qdd + h = S' tau + sum_j Jc_j' f_j + J_link' lambda = A_u u,
/// h = C qdot + tau_g - tau_passive (the caller folds joint damping etc. into h), so (6.6)
///   qdd = qdd_MB + Q u,   qdd_MB = -M^-1 h,   Q = M^-1 A_u.
/// Every task i is a weighted least-squares term (1/2)(D_i u - d_i)' W_i (D_i u - d_i) (6.8,
/// 6.16); an acceleration task with Jacobian J and desired acceleration a has
///   D = J Q,   d = a - Jdot qdot - J qdd_MB            (6.15, Table 6.1).
/// Tasks: CoM through the sum of contact forces (6.9-6.10), foot stance (zero 6D acceleration),
/// swing foot (task-space PD, 6.11-6.14, time-varying weight), torso orientation, closed
/// linkage (zero constraint acceleration), and small regularisation of u.
/// Constraints (6.16): |tau| <= tau_max; per contact point the friction pyramid
/// |f_x| + |f_y| <= mu_qp f_z (the "diamond", mu_qp = friction_margin mu; see below) and
/// s_k f_z,min <= f_z <= s_k f_z,max (thesis: f_z,min = 0), where s_k in [0, 1] is the
/// foot's contact scale that ramps linearly at touch-down and lift-off; swing-foot forces are
/// fixed to zero (s_k = 0).
///
/// Errata resolved here (the physically consistent reading, tested in wbc_test):
///  * 6.11 prints xdd_des = xdd_ref + k_d (xd - xd_ref) + k_p (x - x_ref) with k_p, k_d > 0:
///    positive feedback. We use xdd_des = xdd_ref + k_d (xd_ref - xd) + k_p (x_ref - x).
///  * Table 6.1, "foot contact tracking": d = J_f qdot - J_f qdd_MB is missing the time
///    derivative: d = 0 - Jdot_f qdot - J_f qdd_MB (zero foot acceleration, as the text says).
///  * 6.10 writes -F_leg,des = J_com u; with the contact forces acting ON the robot (+J' F in
///    6.5), Newton's law is sum_j f_j = m (xdd - g) with g = [0, 0, -9.81]', so we use
///    D_com u = sum_j f_j and d_com = m (xdd_des + [0, 0, 9.81]') (the minus sign of 6.10 is
///    the thesis's J_com = -[0 I ... I 0]; same solution).
///
/// Reduced QP (ours; same optimum): a swing foot with s_k = 0 has its 12 corner forces fixed
/// to zero, so they are left out of the QP instead of being pinned by lb = ub = 0. The task QP
/// is over the free variables, n = n_act + 12 (number of feet with s_k > 0) + 3 n_links (42 in
/// double stance, 30 in single stance, 18 in flight), with the 16 pyramid rows of each loaded
/// foot; u() is scattered back to the full layout with zeros. The warm start is reset when the
/// set of free variables changes.
///
/// Condensed linkage forces (ours; exact): lambda has no bounds and no inequality rows, so the
/// minimum over it is analytic. With the task QP's variables ordered v = [x ; lambda], x the
/// torques and the loaded feet's corner forces, and its Hessian and gradient
///   H = [H_xx  H_xl ; H_lx  H_ll],   g = [g_x ; g_l],
/// H_ll = (sqrt(W) D_l)' (sqrt(W) D_l) + w_reg_link I is positive definite (w_reg_link > 0), and
///   lambda*(x) = -H_ll^-1 (H_lx x + g_l)
/// minimises the cost for every x. Substituted, the cost is (1/2) x' H_c x + g_c' x + const with
///   H_c = H_xx - H_xl H_ll^-1 H_lx,   g_c = g_x - H_xl H_ll^-1 g_l
/// (the Schur complement of H_ll), over the same constraints (they do not involve lambda). The
/// QP solved is this one, n = n_act + 12 (number of loaded feet): 36 in double stance, 24 in
/// single stance, 12 in flight; lambda is recovered from its solution. With H_ll = L_l L_l' and
/// B = H_xl L_l^-T (n x 3 n_links), H_c = H_xx - B B', g_c = g_x - B L_l^-1 g_l and
/// lambda* = -L_l^-T (B' x + L_l^-1 g_l). The QP's multipliers are those of the task QP (its
/// lambda rows of stationarity, H_lx x + H_ll lambda* + g_l = 0, hold by construction);
/// wbc_test solves the task QP itself and checks u and the cost against it. The condensed QP is
/// also better conditioned: H_ll's eigenvalue w_reg_link (the linkage's redundant directions,
/// see WbcSettings::w_reg_link) no longer reaches the active-set solver's factorisations.
///
/// Friction pyramid (ours; the thesis's 6.7 is the square |f_x|, |f_y| <= mu f_z): the four rows
/// +-f_x +-f_y - mu_qp f_z <= 0 are MuJoCo's pyramidal cone (the model's cone="pyramidal"). For
/// condim 3 MuJoCo writes a contact force as nonnegative weights on the 4 edges n +- mu t_1,
/// n +- mu t_2, so |f_t1| + |f_t2| <= mu f_n in the contact frame; a sole-plane contact's frame is
/// the plane's (normal z, tangents world y and -x, whatever the foot's yaw), so on the level floor
/// this is |f_x| + |f_y| <= mu f_z in world axes (tests/python/test_friction.py checks the frame and
/// that every logged corner force lies in MuJoCo's cone). The square pyramid's corners reach
/// sqrt(2) mu, outside MuJoCo's cone: with the square the QP planned forces the floor could not
/// carry and the feet slid and spun. The same 4 rows per contact, so the QP's size is unchanged.
/// mu is the floor's friction coefficient as the controller knows it (the run config derives it
/// from sim.floor_friction) and friction_margin < 1 keeps the planned forces off the cone's edge,
/// where MuJoCo's soft contact already creeps.
///
/// Assembly (ours): with M = L' D L on the kinematic tree's pattern (WbcModel::dof_parent: no
/// fill-in, Featherstone's LTDL as in MuJoCo's mj_factorM; O(sum of dof depths^2) instead of
/// O(nv^3)), the tasks are stacked (torso, feet, linkage: n_t rows J) and two sparse triangular
/// passes over the tree on whole rows of J' (n_t wide) give Y = M^-1 J' (nv x n_t), so that
///   D' = A_u' Y,   J qdd_MB = -Y' h,   qdd = M^-1 (A_u u - h).
/// A_u is never formed: its torque columns are unit vectors (those rows of D' are rows of Y),
/// a foot's corner columns are Jc_j' = (J_p - skew(r_j) J_r)' (rows J_p Y - skew(r_j) J_r Y from
/// the foot's 6 x n_t product J_foot Y), the linkage's J_link' (rows J_link Y). H = D' W D is
/// one symmetric rank-n_t update of the sqrt(W)-scaled D' (upper triangle, mirrored). This is
/// about half the flops of forming L^-1 A_u for every free column (n_t + n_r columns solved,
/// then an n_t x nv x n_r product) and skips the unloaded foot's Jacobians.
///
/// Real-time contract: the constructor sizes every buffer; update() does not allocate, throw
/// or print, and never leaves NaN in its outputs: on bad input or QP failure it reports a
/// WbcStatus and outputs the fallback command (previous torques times fallback_decay).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "runsim/common/field_info.hpp"
#include "runsim/common/fwd.hpp"
#include "runsim/qp/qp_solver.hpp"

namespace runsim::wbc {

/// Number of feet, contact points per foot, contact points in all.
inline constexpr int kNumFeet = 2;
inline constexpr int kCornersPerFoot = 4;
inline constexpr int kNumContacts = kNumFeet * kCornersPerFoot;
/// Friction-pyramid rows per contact point: s_x f_x + s_y f_y - mu_qp f_z <= 0 for the four sign
/// pairs (row 4c + e for contact c and edge e = 2 i_y + i_x, s_x = 1 - 2 i_x, s_y = 1 - 2 i_y:
/// e = 0 (+x, +y), 1 (-x, +y), 2 (+x, -y), 3 (-x, -y)).
inline constexpr int kFrictionRowsPerContact = 4;
/// Sign of f_x (axis 0) or f_y (axis 1) in friction row e of a contact (kFrictionRowsPerContact).
constexpr double friction_row_sign(int edge, int axis) {
  return ((axis == 0 ? edge : edge >> 1) & 1) ? -1.0 : 1.0;
}
/// Number of task-error entries reported by task_errors().
inline constexpr int kNumTaskErrors = 5;

/// Index of a foot in every per-foot input (left = 0, right = 1).
enum class Foot : int { kLeft = 0, kRight = 1 };

/// What a foot is commanded to do; the contact scale s_k ramps towards 1 (stance) or 0 (swing).
enum class FootMode : int { kStance = 0, kSwing = 1 };

/// Outcome of WholeBodyController::update().
enum class WbcStatus : int {
  kOk = 0,                  ///< QP solved; tau() is the optimal command.
  kInvalidInput = 1,        ///< NaN/Inf (or wrong size) in the measurements or references.
  kMassMatrixNotPd = 2,     ///< M is not symmetric positive definite (its L' D L factorization failed).
  kQpInfeasible = 3,        ///< the constraints conflict; see conflicts().
  kQpMaxIterations = 4,     ///< the QP hit its iteration limit.
  kQpFailed = 5,            ///< any other QP failure (not positive definite, invalid data).
  kMassMatrixNotTree = 6,   ///< M has an entry outside WbcModel::dof_parent's tree pattern (a wrong
                            ///< dof_parent for this M; checked on the first update).
};

/// Human-readable name of a status ("ok", "invalid input", ...).
const char* to_string(WbcStatus status);

/// Immutable description of the robot as the controller sees it.
struct WbcModel {
  int nv = 0;                        ///< generalized velocities (6 free-floating + joints)
  std::vector<int> actuated_dofs;    ///< n_act indices into qdot: the columns S selects (6.2)
  Vec tau_max;                       ///< n_act actuator limits, N m (revolute) or N (prismatic)
  /// Contact corners of each foot, 3 x 4, in the foot frame, relative to the foot point whose
  /// Jacobian is passed to update(), metres.
  std::array<Eigen::Matrix<double, 3, kCornersPerFoot>, kNumFeet> corners;
  double mass = 0.0;                 ///< total mass used by the CoM task (6.9), kg
  int n_links = 0;                   ///< closed-linkage point constraints (3 rows each), 0..2
  /// Parent dof of each dof, -1 for the root, each parent before its child (MuJoCo's
  /// dof_parentid): M of a kinematic tree is non-zero only between a dof and its ancestors
  /// (branch-induced sparsity), and M = L' D L with L unit lower triangular on that pattern (no
  /// fill-in; Featherstone's LTDL, MuJoCo's mj_factorM). Empty: every dof the child of the one
  /// before, i.e. M dense (the same factorization of the whole lower triangle).
  std::vector<int> dof_parent;

  /// Throws std::invalid_argument naming the offending field.
  void validate() const;
};

/// Weights and gains (defaults: thesis Table A.5) and limits. SI units.
struct WbcSettings {
  Vec3 w_com{100.0, 100.0, 100.0};     ///< CoM (leg force) task weight per axis, 1/N^2
  double w_torso = 220.0;              ///< torso orientation weight
  Vec3 kp_torso{500.0, 800.0, 200.0};  ///< torso orientation stiffness per world axis, 1/s^2
  /// Pitch stiffness while the torso leans forward of its reference (ours, issue 12: a forward push
  /// above the CoM pitches the torso forward), 1/s^2; 0 = kp_torso's y for both signs (the thesis).
  double kp_torso_pitch_forward = 0.0;
  Vec3 kd_torso{25.0, 25.0, 25.0};     ///< torso angular damping, 1/s
  /// Torso angular damping while the controller says a push is being recovered
  /// (the running controller's push state: control::PushGateSettings)
  /// (set_push_recovery(true); ours, issue 12: a sideways push above the CoM rolls the torso and
  /// kd_torso's roll damping, ratio 0.56 at kp 500, lets it overshoot into the catching flight),
  /// per world axis, 1/s; an axis at 0 keeps kd_torso's (the default: off).
  Vec3 kd_torso_push{0.0, 0.0, 0.0};
  /// Torso stiffness while a push is recovered (as kd_torso_push; after kp_torso_pitch_forward's
  /// rule), per world axis, 1/s^2; an axis at 0 keeps kp_torso's (the default: off).
  Vec3 kp_torso_push{0.0, 0.0, 0.0};
  double w_stance = 1000.0;            ///< stance-foot (zero 6D acceleration) weight
  /// Stance-foot drift feedback (ours; the thesis's stance task is a bare zero acceleration):
  /// a_stance = [-kd_stance v ; kp_stance_rot o e_R(R_ref, R) - kd_stance omega]. Without it
  /// any mismatch between the QP's rigid contacts and the simulator's soft ones integrates
  /// into foot drift; 0 restores the thesis's task exactly.
  double kd_stance = 0.0;              ///< 1/s
  double kp_stance_rot = 0.0;          ///< 1/s^2
  double w_swing_max = 400.0;          ///< swing-foot position weight at the end of the swing
  double w_swing_min = 40.0;           ///< ... at lift-off (thesis: "alpha_ft,min", unnumbered)
  Vec3 kp_foot{2000.0, 2000.0, 4000.0};  ///< swing-foot position stiffness, 1/s^2
  Vec3 kd_foot{70.0, 70.0, 150.0};       ///< swing-foot velocity gain, 1/s
  double w_foot_rot_max = 150.0;       ///< swing-foot orientation weight (end of swing)
  double w_foot_rot_min = 15.0;        ///< ... at lift-off
  Vec3 kp_foot_rot{500.0, 500.0, 1500.0};  ///< swing-foot orientation stiffness, 1/s^2
  Vec3 kd_foot_rot{80.0, 80.0, 200.0};     ///< swing-foot angular damping, 1/s
  double w_link = 1000.0;              ///< closed-linkage task weight
  double w_reg_tau = 1e-4;             ///< regularisation of tau (makes the QP strictly convex)
  /// Regularisation of contact forces, 1/N^2. It also picks the distribution over the corners
  /// (the QP alone leaves it free): 1e-3 spreads the load evenly and keeps the CoP inside the
  /// soles; 1e-6 let the QP load sole edges, which the simulator then rolled (qacc mismatch
  /// up to 50 rad/s^2 at the ankle-roll joints vs 0.035 with 1e-3, tests/python/test_wbc_dynamics.py).
  double w_reg_force = 1e-3;
  /// Regularisation of linkage forces, 1/N^2. It is the only curvature of the QP in the
  /// directions of lambda that do nothing: MuJoCo's `connect` of a planar linkage gives 3 rows
  /// of which only 2 are independent (J_link of the Kangaroo model, 6 x 22, has rank 4), so
  /// J_link' lambda = 0 on a 2-dimensional subspace and H has exactly the eigenvalue w_reg_link
  /// there, against a largest eigenvalue of ~1e7 at Table A.5's weights. With 1e-6
  /// (condition ~1e13) the Cholesky of H failed (QpStatus::kNotPositiveDefinite on every tick)
  /// as soon as w_stance was raised from 1000 to 1500; 1e-4 keeps it at ~1e11 and changes the
  /// forces that matter (J_link' lambda) by less than the other regularisation terms do.
  double w_reg_link = 1e-4;
  /// Friction coefficient of the floor as the controller knows it (the model's floor: 1; the run
  /// config derives it from sim.floor_friction). The pyramid uses mu_qp() = friction_margin mu.
  double mu = 1.0;
  /// Fraction of mu that the planned corner forces may use (ours): 1 puts them on MuJoCo's cone,
  /// where its soft contact creeps; see docs/mujoco_run.md, "Friction".
  double friction_margin = 0.8;
  /// Vertical centroidal angular-momentum task (ours, issue 12; centroidal_momentum.hpp): weight of
  /// (dL_z/dt - Ldot_des)^2 with dL_z/dt the contact forces' moment about the CoM and
  /// Ldot_des = -kd_yaw_momentum L_z, 1/(N m)^2; 0 = off (the thesis's task set).
  double w_yaw_momentum = 0.0;
  double kd_yaw_momentum = 10.0;       ///< damping of L_z by the feet, 1/s
  /// Low-friction floors (ours, issue 12's Monte Carlo): when the floor friction the controller
  /// knows, mu, is below low_friction_mu, the yaw-momentum task runs with
  /// w_yaw_momentum_low_friction and kd_yaw_momentum_low_friction in place of w_yaw_momentum and
  /// kd_yaw_momentum (0 = never). On mu = 0.5 the task stops the soles' yaw slip; on mu = 1 it
  /// costs footstep placement and the 2.5 m/s top speed, so there it stays as w_yaw_momentum says
  /// (docs/mujoco_run.md, "Vertical angular momentum" and "Monte Carlo: the friction the controller
  /// is told").
  double low_friction_mu = 0.75;
  double w_yaw_momentum_low_friction = 1000.0;  ///< the task's weight below low_friction_mu, 1/(N m)^2
  double kd_yaw_momentum_low_friction = 30.0;   ///< its damping below low_friction_mu, 1/s
  double fz_max = 1000.0;              ///< max normal force per contact point, N
  /// Min normal force per contact point in stance, N (scaled by s_k like fz_max). The thesis
  /// has 0; a small positive floor keeps the CoP strictly inside the sole, so that the soft,
  /// unilateral simulator contact does not roll the foot about an edge that the QP left at
  /// f_z = 0 (observed with 0: both feet rolled ~1 cm onto their edges while the CoM moved
  /// over one foot). Must be <= fz_max.
  double fz_min = 0.0;
  double ramp_time = 0.03;             ///< contact-scale ramp duration (0 -> 1 or 1 -> 0), s
  double dt = 0.001;                   ///< control period (advances the ramp), s
  double fallback_decay = 0.9;         ///< fallback torque = decay * previous torque
  int qp_max_iterations = 200;         ///< active-set iteration limit per tick

  /// The friction pyramid's coefficient, friction_margin mu (of a given floor friction: mu_qp_at).
  double mu_qp() const { return mu_qp_at(mu); }
  double mu_qp_at(double mu_now) const { return friction_margin * mu_now; }
  /// The floor is a low-friction one (mu < low_friction_mu): the yaw-momentum task's low-friction
  /// weight and damping apply.
  bool low_friction() const { return low_friction_at(mu); }
  /// The yaw-momentum task's weight and damping in force (low_friction() picks the pair).
  double yaw_momentum_weight() const { return yaw_momentum_weight_at(mu); }
  double yaw_momentum_damping() const { return yaw_momentum_damping_at(mu); }
  /// The same at another friction coefficient (the WBC's estimate in force, set_friction_coefficient()).
  bool low_friction_at(double mu_now) const { return mu_now < low_friction_mu; }
  double yaw_momentum_weight_at(double mu_now) const {
    return low_friction_at(mu_now) ? w_yaw_momentum_low_friction : w_yaw_momentum;
  }
  double yaw_momentum_damping_at(double mu_now) const {
    return low_friction_at(mu_now) ? kd_yaw_momentum_low_friction : kd_yaw_momentum;
  }

  /// Every member: name, unit, range, doc (built once, at first use; allocates). The defaults
  /// are the initialisers above.
  static const std::vector<FieldInfo<WbcSettings>>& fields();
  /// Throws std::invalid_argument "WbcSettings.<field>: ..." for the first bad field: the ranges
  /// of fields(), then w_swing_min <= w_swing_max, w_foot_rot_min <= w_foot_rot_max and
  /// fz_min <= fz_max.
  void validate() const;
};

/// A constraint that took part in a QP conflict, in the controller's terms.
struct WbcConflict {
  enum class Kind : int { kTorqueLimit = 0, kNormalForce = 1, kTangentForce = 2, kFriction = 3 };
  Kind kind;
  int index;   ///< actuated joint (kTorqueLimit) or contact point 0..7 (others)
  int axis;    ///< 0 = x, 1 = y, 2 = z (forces); kFriction: the row's edge 0..3; -1 otherwise
  int side;    ///< -1 lower, +1 upper, 0 both
};

/// The whole-body controller: immutable model and settings plus a workspace sized once.
class WholeBodyController {
 public:
  /// Size every buffer. \throws std::invalid_argument for an invalid model or settings.
  WholeBodyController(const WbcModel& model, const WbcSettings& settings = WbcSettings());

  /// Number of decision variables n_u = n_act + 24 + 3 n_links (u()'s layout), and pyramid rows (32).
  int nu() const { return nu_; }
  int n_in() const { return n_in_; }
  int n_act() const { return n_act_; }
  const WbcModel& model() const { return model_; }
  const WbcSettings& settings() const { return settings_; }

  // ---- references (real-time safe setters; NaN is caught by update()) ----

  /// Desired CoM acceleration xdd_des (world, m s^-2), e.g. from the running planner.
  void set_com_acceleration(const Eigen::Ref<const Vec3>& xdd_des);
  /// Swing-foot reference: position of the foot point (m), velocity (m/s), acceleration
  /// (m/s^2), orientation R_ref (3 x 3, world from foot) and the swing progress in [0, 1]
  /// that sets the time-varying weight w_min + (w_max - w_min) progress.
  void set_foot_reference(Foot foot, const Eigen::Ref<const Vec3>& pos,
                          const Eigen::Ref<const Vec3>& vel, const Eigen::Ref<const Vec3>& acc,
                          const Eigen::Ref<const Mat3>& rot, double swing_progress);
  /// Torso orientation reference: R_ref (world from torso), angular velocity and acceleration.
  void set_torso_reference(const Eigen::Ref<const Mat3>& rot, const Eigen::Ref<const Vec3>& omega,
                           const Eigen::Ref<const Vec3>& domega);
  /// Whole-body CoM position (world, m): the moment arms of the yaw-momentum task (unused while
  /// w_yaw_momentum = 0).
  void set_com_position(const Eigen::Ref<const Vec3>& com) { com_pos_ = com; }
  /// A push is being recovered (the controller's push state, e.g. the planner's lateral recovery):
  /// the torso task's stiffness and damping are kp_torso_push / kd_torso_push on their non-zero
  /// axes. Off after construction and reset().
  void set_push_recovery(bool on) { push_recovery_ = on; }
  bool push_recovery() const { return push_recovery_; }
  /// Command a foot to stance or swing. The contact scale s_k then moves towards 1 or 0 by
  /// dt / ramp_time per update() (immediate = true sets it at once, e.g. at start-up).
  void set_foot_mode(Foot foot, FootMode mode, bool immediate = false);
  FootMode foot_mode(Foot foot) const { return mode_[static_cast<int>(foot)]; }
  /// The floor friction the controller assumes from now on (an online estimate, e.g.
  /// control::FrictionObserver; it starts at settings().mu): the pyramid is friction_margin mu; with
  /// low_friction_switch the yaw-momentum task's pair follows mu < low_friction_mu too, else it stays
  /// as settings().mu says. A change of the pyramid rewrites its rows and drops the QP's warm start
  /// at the next update(). Non-finite or <= 0 is ignored.
  void set_friction_coefficient(double mu, bool low_friction_switch = true);
  /// The friction coefficient of the pyramid (settings().mu until set_friction_coefficient()).
  double friction_coefficient() const { return mu_; }
  /// The pyramid's coefficient in force, friction_margin times friction_coefficient().
  double pyramid_mu() const { return settings_.mu_qp_at(mu_); }
  /// The friction coefficient the low-friction switch looks at (settings().mu unless set with the switch).
  double switch_friction_coefficient() const { return mu_switch_; }
  /// Current contact scale s_k in [0, 1] (1: full stance, 0: swing, forces fixed to zero).
  double contact_scale(Foot foot) const { return scale_[static_cast<int>(foot)]; }

  /// One control tick: build the QP of (6.16) from the current dynamics and solve it.
  /// \param[in] M          nv x nv joint-space inertia matrix (symmetric positive definite)
  /// \param[in] h          nv, C qdot + tau_g - tau_passive, N m / N
  /// \param[in] qdot       nv generalized velocities
  /// \param[in] J_feet     12 x nv: rows 6k..6k+5 are foot k's hybrid Jacobian (6.12) at its
  ///                       foot point, [linear; angular], world frame
  /// \param[in] dJqd_feet  12: Jdot_f qdot for both feet, same layout, m/s^2 and rad/s^2
  /// \param[in] foot_pos   2 x 3: world position of each foot point, m
  /// \param[in] foot_rot   6 x 3: the two 3 x 3 rotations (world from foot), stacked
  /// \param[in] J_torso    3 x nv angular Jacobian of the torso, world frame
  /// \param[in] dJqd_torso 3: Jdot_torso qdot, rad/s^2
  /// \param[in] torso_rot  3 x 3 rotation world from torso
  /// \param[in] J_link     (3 n_links) x nv Jacobian of the linkage residuals p_a - p_b
  /// \param[in] dJqd_link  3 n_links: Jdot_link qdot, m/s^2
  /// \return the status; results in tau(), u(), qdd(), contact_forces(), link_forces().
  WbcStatus update(const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Vec>& h,
                   const Eigen::Ref<const Vec>& qdot, const Eigen::Ref<const RowMat>& J_feet,
                   const Eigen::Ref<const Vec>& dJqd_feet, const Eigen::Ref<const RowMat>& foot_pos,
                   const Eigen::Ref<const RowMat>& foot_rot, const Eigen::Ref<const RowMat>& J_torso,
                   const Eigen::Ref<const Vec>& dJqd_torso,
                   const Eigen::Ref<const RowMat>& torso_rot, const Eigen::Ref<const RowMat>& J_link,
                   const Eigen::Ref<const Vec>& dJqd_link);

  /// Forget the previous torques, the QP's warm start and the push state (set_push_recovery). The
  /// contact modes and scales and the friction coefficient (set_friction_coefficient) are kept:
  /// RunningController::reset() sets the latter back to its friction observer's told one.
  void reset();

  // ---- results of the last update() (overwritten by the next one) ----
  WbcStatus status() const { return status_; }
  /// Torque command, n_act (the fallback command when status() != kOk).
  const Vec& tau() const { return tau_; }
  /// Full decision vector u, n_u (valid when status() == kOk).
  const Vec& u() const { return u_; }
  /// Predicted generalized acceleration qdd = qdd_MB + Q u (6.6), nv (zero if not kOk).
  const Vec& qdd() const { return qdd_; }
  /// Contact forces, 24 = 8 points x [f_x, f_y, f_z], left foot's corners first, world, N.
  Eigen::Ref<const Vec> contact_forces() const { return u_.segment(n_act_, 3 * kNumContacts); }
  /// Linkage constraint forces, 3 n_links, N.
  Eigen::Ref<const Vec> link_forces() const { return u_.tail(3 * model_.n_links); }
  /// World positions of the 8 contact points (3 x 8) computed in the last update().
  const Eigen::Matrix<double, 3, kNumContacts>& contact_points() const { return corners_w_; }
  /// QP status and iterations of the last update().
  qp::QpStatus qp_status() const { return solver_.status(); }
  int qp_iterations() const { return solver_.iterations(); }
  /// Task errors of the last solve (infinity norms of predicted minus desired):
  /// [CoM leg force sum_j f_j - m (xdd_des - g) (N), torso angular acceleration (rad/s^2),
  ///  left foot 6D acceleration, right foot 6D acceleration (blend of stance and swing
  ///  targets, m/s^2 and rad/s^2), linkage acceleration (m/s^2)].
  const Eigen::Matrix<double, kNumTaskErrors, 1>& task_errors() const { return task_errors_; }
  /// Centroidal angular momentum about z measured in the last update() (M, qdot and the base
  /// rotation J_torso[:, 3:6]; centroidal_momentum.hpp), kg m^2/s, and the contact forces' moment
  /// about the CoM's vertical that the solution applies, N m (both computed whatever the weight).
  double yaw_momentum() const { return yaw_momentum_; }
  double yaw_momentum_rate() const { return yaw_momentum_rate_; }

  // ---- the QP of the last update(), for tests and diagnostics ----
  /// Number of QP variables and pyramid rows of the last update(): the QP actually solved, over
  /// the torques and the loaded feet's corner forces (header: condensed linkage forces).
  int qp_n() const { return nq_; }
  int qp_n_in() const { return nr_in_; }
  /// Full index into u of each QP variable (qp_n() entries, increasing).
  Eigen::Ref<const Eigen::VectorXi> free_variables() const { return free_.head(nq_); }
  /// Hessian (whole, symmetric), gradient, pyramid rows and bounds of the QP solved (qp_n()).
  Eigen::Ref<const Mat> hessian() const { return Hc_.topLeftCorner(nq_, nq_); }
  Eigen::Ref<const Vec> gradient() const { return fc_.head(nq_); }
  Eigen::Ref<const Mat> inequality_matrix() const { return A_in_.topLeftCorner(nr_in_, nq_); }
  Eigen::Ref<const Vec> inequality_lower() const { return l_in_.head(nr_in_); }
  Eigen::Ref<const Vec> inequality_upper() const { return u_in_.head(nr_in_); }
  Eigen::Ref<const Vec> lower_bounds() const { return lb_.head(nq_); }
  Eigen::Ref<const Vec> upper_bounds() const { return ub_.head(nq_); }
  /// The task QP before the linkage forces are condensed out: its variables are
  /// free_variables() followed by the 3 n_links linkage forces (task_qp_n() = qp_n() +
  /// 3 n_links), which have no bounds and no pyramid rows (their columns of the rows are zero).
  int task_qp_n() const { return nr_; }
  Eigen::Ref<const Eigen::VectorXi> task_qp_variables() const { return free_.head(nr_); }
  /// Its Hessian (whole, computed on demand: allocates; not for the real-time loop) and gradient.
  const Mat& task_qp_hessian() const;
  Eigen::Ref<const Vec> task_qp_gradient() const { return f_.head(nr_); }
  /// Q = M^-1 A_u (nv x n_u, full layout) and qdd_MB = -M^-1 h (nv) of the last update(),
  /// computed on demand (allocates; not for the real-time loop).
  const Mat& Q() const;
  const Vec& qdd_mb() const;

  /// After kQpInfeasible: the conflicting constraints in the controller's terms.
  int num_conflicts() const { return num_conflicts_; }
  const WbcConflict& conflict(int i) const { return conflicts_[static_cast<std::size_t>(i)]; }
  /// Text listing the conflicts (allocates; not for the real-time loop).
  std::string describe_conflicts() const;

  /// Direct access to the QP solver (settings, KKT residuals).
  const qp::QpSolver& solver() const { return solver_; }

 private:
  // fallback command: previous torques, damped, within the limits
  void fallback(WbcStatus status);
  // choose the free variables from the contact scales; rebuild the pyramid rows on a change
  void select_free_variables();
  void translate_conflicts();
  // the vertical angular-momentum task (yaw_momentum_task.cpp): L_z from M, qdot, J_torso; adds
  // w (g' f - Ldot_des)^2 over the loaded feet's corner forces to H (upper) and f
  void add_yaw_momentum_task(const Eigen::Ref<const RowMat>& M, const Eigen::Ref<const Vec>& qdot,
                             const Eigen::Ref<const RowMat>& J_torso);
  // dL_z/dt of the solution (the contact forces' moment about the CoM)
  double contact_yaw_moment() const;

  WbcModel model_;
  WbcSettings settings_;
  int nv_, n_act_, nu_, n_in_, n_link_rows_;
  int off_f_, off_l_;   // offsets of F_c and lambda in u

  // references
  Vec3 com_acc_des_ = Vec3::Zero();
  Vec3 com_pos_ = Vec3::Zero();
  double mu_ = 1.0;  // the pyramid's friction coefficient (settings_.mu, or set_friction_coefficient())
  double mu_switch_ = 1.0;  // the low-friction switch's (settings_.mu, or set_friction_coefficient(mu, true))
  double yaw_momentum_ = 0.0, yaw_momentum_rate_ = 0.0;
  std::array<Vec3, kNumFeet> foot_pos_ref_, foot_vel_ref_, foot_acc_ref_;
  std::array<Mat3, kNumFeet> foot_rot_ref_;
  std::array<double, kNumFeet> swing_progress_{};
  Mat3 torso_rot_ref_ = Mat3::Identity();
  Vec3 torso_omega_ref_ = Vec3::Zero(), torso_domega_ref_ = Vec3::Zero();
  bool push_recovery_ = false;
  std::array<FootMode, kNumFeet> mode_{FootMode::kStance, FootMode::kStance};
  std::array<double, kNumFeet> scale_{1.0, 1.0};

  // workspace (sized in the constructor)
  int n_task_rows_;  // stacked acceleration-task rows: torso 3, feet 12, linkage 3 n_links
  // M = L' D L on the tree's pattern (WbcModel::dof_parent): L's strictly lower entries and D on
  // the diagonal of LD_ (row k holds L(k, ancestors of k))
  RowMat LD_;
  std::vector<int> parent_;  // dof_parent, or the chain k - 1 (dense)
  bool factor_mass(const Eigen::Ref<const RowMat>& M);
  // M's entries outside the tree pattern are zero (relative to its diagonal): the first update
  // checks that dof_parent fits the M it is given (factor_mass reads the pattern only)
  bool mass_fits_tree(const Eigen::Ref<const RowMat>& M) const;
  bool mass_tree_checked_ = false;
  // X <- M^-1 X for X row-major nv x ncols at X (row stride ld), whole rows at a time
  void solve_mass(double* X, Eigen::Index ld, Eigen::Index ncols) const;
  mutable Mat A_u_;  // nv x nu, full layout (diagnostics, on demand: Q())
  RowMat Y_;         // nv x n_task_rows: M^-1 J' of the stacked tasks, columns scaled by sqrt(W)
  Eigen::Matrix<double, 6, Eigen::Dynamic> FY_;  // 6 x n_task_rows: one foot's J_foot Y
  RowMat J_feet_, J_link_;  // copies of the last update's Jacobians (for Q())
  Vec h_;            // copy of the last update's h (for qdd_mb())
  mutable Mat Q_;    // nv x nu (diagnostics, on demand)
  mutable Vec qdd_mb_;  // nv (diagnostics, on demand)
  Mat Dt_;           // nu x n_task_rows: (sqrt(W) D)' over the free variables
  Vec dw_;           // n_task_rows: sqrt(W) d
  Vec w_rows_;       // n_task_rows: task weights
  Vec a_rows_;       // n_task_rows: desired task accelerations minus Jdot qdot
  Eigen::Matrix<double, 3, kNumContacts> r_c_;  // contact-point offsets R c_j from the foot point
  Eigen::Matrix<double, 3, kNumContacts> corners_w_;
  Mat H_;            // nu x nu: the task QP's Hessian, upper triangle (top-left task_qp_n() block)
  Vec f_;            // nu: its gradient
  mutable Mat H_task_;  // the task QP's whole Hessian (diagnostics, on demand)
  Mat Hc_;           // nu x nu: the condensed QP's Hessian (top-left qp_n() block, whole)
  Vec fc_;           // nu: its gradient
  // linkage condensation (header): H_ll = L_l L_l', B = H_xl L_l^-T, b = L_l^-1 g_l
  using LinkMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using LinkVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 6, 1>;
  LinkMat H_ll_;
  Eigen::LLT<LinkMat, Eigen::Upper> llt_l_;  // reads and factors the upper triangle
  Mat B_;            // nu x 3 n_links (top qp_n() rows used)
  LinkVec b_l_, lam_;
  Mat A_eq_;         // 0 x nu
  Vec b_eq_;         // 0
  Mat A_in_;         // n_in x nu (top-left qp_n_in() x qp_n() block used)
  Vec l_in_, u_in_;  // n_in
  Vec lb_, ub_;      // nu
  Eigen::VectorXi free_;  // nu: full index of each free variable
  std::array<int, kNumFeet> foot_off_r_{};      // reduced offset of foot k's forces, -1: fixed
  std::array<int, kNumContacts> row_contact_{}; // contact of each reduced pyramid block
  std::array<bool, kNumFeet> foot_free_{true, true};
  int nr_ = 0, nq_ = 0, nr_in_ = 0;  // task QP variables, QP variables (nr_ - 3 n_links), rows
  bool free_valid_ = false;
  Vec u_, tau_, tau_prev_, qdd_;
  Eigen::Matrix<double, kNumTaskErrors, 1> task_errors_ =
      Eigen::Matrix<double, kNumTaskErrors, 1>::Zero();
  Vec e_buf_;        // 6 (task error)
  Vec3 a_torso_ = Vec3::Zero();                 // desired torso angular acceleration
  std::array<Vec6, kNumFeet> a_foot_;           // blended desired foot accelerations
  qp::QpSolver solver_;
  WbcStatus status_ = WbcStatus::kOk;
  std::vector<WbcConflict> conflicts_;
  int num_conflicts_ = 0;
};

}  // namespace runsim::wbc
