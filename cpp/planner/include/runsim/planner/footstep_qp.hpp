/// \file footstep_qp.hpp
/// Optimal footstep and CoP adaptation (thesis ch. 4, errata "Footstep QP"): the QP of eq. 4.1
/// with the take-off states eliminated through the affine map S_TO = G X_ft + h (3.26), so the
/// decision vector is z = [x_ft,1..n, y_ft,1..n] (2n):
///
///   min  sum_i alpha_i ||chi_ft,i - chi_ft,i,d||^2 + alpha_v ||chidot_TO,n - chidot_TO,n,d||^2
///   s.t. chi_ft,1 in Omega_s (stance: foot support polygon; no CoP adaptation: = stance foot)
///        chi_ft,i in Omega_i (regions chained from footstep to footstep, eq. 4.3)
///
/// written as 1/2 z' H z + f' z with H = 2 blockdiag(diag(alpha) + alpha_v g g') (g' the last
/// velocity row of G), f accordingly. Running regions: the half-ellipse of semi-axes L_max and
/// W_max - W_min centred on the previous footstep shifted laterally by k W_min, cut through its
/// centre by k dy >= W_min, the whole region shifted by the flight travel Delta chi_i =
/// T_f,i chidot_TO,i-1 (affine in z), the arc replaced by an inscribed polygon of
/// region_polygon_edges edges (inner approximation: polygon points satisfy the ellipse).
/// Hopping regions: rectangles 2 L_max x 2 W_max around the previous hop centre + Delta chi_i.
#pragma once

#include <array>
#include <memory>

#include "runsim/planner/horizon.hpp"
#include "runsim/planner/planner_types.hpp"
#include "runsim/qp/qp_solver.hpp"

namespace runsim::planner {

struct PlannerParams;

/// Everything the footstep QP needs besides the affine map (built by the planner each tick).
struct FootstepQpInputs {
  int n = 0;                  ///< preview phases
  bool stance = true;         ///< phase 1 in stance (CoP region) or flight (footstep region)
  bool hopping = false;       ///< double-stance footsteps (thesis 4.3)
  bool right_first = false;   ///< running: footstep 1 is the right foot
  Vec2 prev = Vec2::Zero();   ///< stance: physical stance foot (hopping: centre); flight: last stance foot
  Vec2 support_lo = Vec2::Zero(), support_hi = Vec2::Zero();  ///< stance CoP box (Omega_s), m
  Vec2 flight_shift = Vec2::Zero();  ///< flight: Delta chi_1 = T_f * current horizontal CoM velocity, m
  double tf = 0.0;            ///< T_f of the flights before phases 2..n, s
  FootstepMat x_des = FootstepMat::Zero();  ///< desired footsteps (n x 2)
  Vec2 v_des = Vec2::Zero();  ///< chidot_TO,n,d
  bool relaxed_width = false; ///< running regions with PlannerParams::lateral_width_min_m instead of W_min
};

/// The footstep/CoP QP with a workspace sized once from the parameters.
class FootstepQp {
 public:
  /// \throws std::invalid_argument if the parameters are out of range (named).
  explicit FootstepQp(const PlannerParams& params);
  ~FootstepQp();

  /// Build and solve the QP. Allocation-free.
  /// \param[in] aff  S_TO = G X + h of this tick
  /// \param[in] in   boundary data of the QP
  /// \return the solver status; on kOptimal the footsteps are in x() (n x 2).
  qp::QpStatus solve(const HorizonAffine& aff, const FootstepQpInputs& in);

  /// Optimal footsteps of the last successful solve, n x 2 (rows: phases).
  const FootstepMat& x() const { return x_; }
  int iterations() const;
  /// Rows of the last problem: general inequality rows and equality rows.
  int num_inequalities() const { return n_in_; }
  int num_equalities() const { return n_eq_; }
  /// Largest violation of the polygon rows by a point z (2n), for tests/diagnostics.
  double max_row_violation(const Eigen::Ref<const Vec>& z) const;

 private:
  void add_region_rows(int i, const HorizonAffine& aff, const FootstepQpInputs& in);
  void add_row(const Vec2& normal, double rhs, int prev_var, const Vec2& prev_const,
               const HorizonAffine& aff, int shift_row, const Vec2& const_shift, double tf);
  // the coefficients of rows r0 .. n_in_ - 1 (one footstep's, normals in row_nrm_), written
  // column by column into the column-major A_
  void fill_rows(int r0, int i, int prev_var, const HorizonAffine& aff, int shift_row, double tf);

  double alpha_ft_, alpha_ft_first_stance_, alpha_v_;
  double L_max_, W_min_, W_max_, W_rel_;
  bool cop_adaptation_;
  int edges_;
  int max_n_, max_in_;
  std::unique_ptr<qp::QpSolver> solver_;
  Mat H_, A_eq_, A_;
  Vec f_, b_eq_, l_, u_, lb_, ub_;
  int n_in_ = 0, n_eq_ = 0, n_var_ = 0;
  FootstepMat x_ = FootstepMat::Zero();
  Eigen::Matrix<double, 2, 65> arc_;  ///< unit half-ellipse arc vertices (k = +1), columns
  /// Outward unit normals of the arc's edges and their offsets n' v_0, for k = +1 (index 0) and
  /// k = -1 (index 1), with W_min; indices 2, 3: the same with the lateral recovery's width
  /// W_rel_ (relaxed_width): fixed by the parameters, computed once.
  std::array<Eigen::Matrix<double, 2, 64>, 4> arc_nrm_;
  std::array<Eigen::Matrix<double, 1, 64>, 4> arc_rhs_;
  Eigen::Matrix<double, 2, Eigen::Dynamic> row_nrm_;  ///< normal of each inequality row (2 x max_in_)
};

}  // namespace runsim::planner
