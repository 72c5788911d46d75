/// \file footstep_qp.cpp
/// Footstep/CoP QP of thesis ch. 4 (eqs. 4.1-4.3, errata "Footstep QP").
#include "runsim/planner/footstep_qp.hpp"

#include <cmath>
#include <stdexcept>

#include "runsim/planner/running_planner.hpp"

namespace runsim::planner {

namespace {
/// Ridge on a zero-weight footstep (alpha_ft,1 = 0 in stance), relative to alpha_ft: keeps H
/// positive definite if the final velocity does not depend on it. It pulls towards the footstep's
/// analytic target (in stance: the physical stance foot), not towards the world origin, so that
/// the optimum is the same wherever the robot runs (a pull towards 0 moved the CoP by 1.6e-5 m
/// at x = 100 m); its effect is ~1e-8 of the distance of the optimum from that target.
constexpr double kZeroWeightRidge = 1e-8;
}  // namespace

FootstepQp::FootstepQp(const PlannerParams& p)
    : alpha_ft_(p.alpha_ft),
      alpha_ft_first_stance_(p.alpha_ft_first_stance),
      alpha_v_(p.alpha_v),
      L_max_(p.step_length_max_m),
      W_min_(p.step_width_min_m),
      W_max_(p.step_width_max_m),
      W_rel_(p.lateral_width_min_m),
      cop_adaptation_(p.cop_adaptation),
      edges_(p.region_polygon_edges) {
  if (edges_ < 2 || edges_ > 64)
    throw std::invalid_argument("PlannerParams.region_polygon_edges: must be in [2, 64]");
  const int n = p.n_preview;
  max_n_ = 2 * n;
  // per footstep: the arc's edges + the flat cut (running) or 4 sides (hopping)
  max_in_ = n * (std::max(edges_ + 1, 4));
  solver_ = std::make_unique<qp::QpSolver>(max_n_, 2, max_in_);
  H_.setZero(max_n_, max_n_);
  A_eq_.setZero(2, max_n_);
  A_.setZero(max_in_, max_n_);
  f_.setZero(max_n_);
  b_eq_.setZero(2);
  l_.setZero(max_in_);
  u_.setZero(max_in_);
  lb_.setZero(max_n_);
  ub_.setZero(max_n_);
  // inscribed polygon of the unit-k half ellipse: vertices (L cos th, W_min + b sin th), th in [0, pi]
  const double b = W_max_ - W_min_;
  for (int j = 0; j <= edges_; ++j) {
    const double th = M_PI * j / edges_;
    arc_(0, j) = L_max_ * std::cos(th);
    arc_(1, j) = W_min_ + b * std::sin(th);
  }
  // the same arc with the lateral recovery's width W_rel_ < W_max
  Eigen::Matrix<double, 2, 65> arc_rel;
  const double b_rel = W_max_ - W_rel_;
  for (int j = 0; j <= edges_; ++j) {
    const double th = M_PI * j / edges_;
    arc_rel(0, j) = arc_(0, j);
    arc_rel(1, j) = W_rel_ + b_rel * std::sin(th);
  }
  // the arc's edge normals and offsets for both sides (k = +1, -1): the same arithmetic that
  // add_region_rows did per call before; indices 2, 3 with W_rel_
  for (int idx = 0; idx < 4; ++idx) {
    const int side = idx % 2;
    const bool rel = idx >= 2;
    const auto& arc = rel ? arc_rel : arc_;
    const double k = side == 0 ? 1.0 : -1.0;
    const Vec2 c(0.0, k * (rel ? W_rel_ : W_min_));
    for (int j = 0; j < edges_; ++j) {
      const Vec2 v0(arc(0, j), k * arc(1, j)), v1(arc(0, j + 1), k * arc(1, j + 1));
      const Vec2 e = v1 - v0;
      Vec2 nrm(e.y(), -e.x());
      if (nrm.dot(0.5 * (v0 + v1) - c) < 0.0) nrm = -nrm;  // outward
      nrm.normalize();
      arc_nrm_[idx].col(j) = nrm;
      arc_rhs_[idx](j) = nrm.dot(v0);
    }
  }
  row_nrm_.setZero(2, max_in_);
}

FootstepQp::~FootstepQp() = default;

int FootstepQp::iterations() const { return solver_->iterations(); }

void FootstepQp::add_row(const Vec2& nrm, double rhs, int prev_var, const Vec2& prev_const,
                         const HorizonAffine& aff, int shift_row, const Vec2& const_shift,
                         double tf) {
  // row: nrm' (chi_i - chi_prev - Delta chi_i) <= rhs, with every term affine in z; here the
  // bound, the coefficients in fill_rows
  const int r = n_in_++;
  row_nrm_.col(r) = nrm;
  double ub = rhs;
  if (prev_var < 0) ub += nrm.dot(prev_const);
  if (shift_row >= 0) {
    // Delta chi_i = T_f chidot_TO,i-1 = T_f (G_v X + h_v) per axis (errata 4.3)
    ub += tf * (nrm.x() * aff.h(shift_row, 0) + nrm.y() * aff.h(shift_row, 1));
  } else {
    ub += nrm.dot(const_shift);
  }
  l_(r) = -solver_->settings().infinity;
  u_(r) = ub;
}

void FootstepQp::fill_rows(int r0, int i, int prev_var, const HorizonAffine& aff, int shift_row,
                           double tf) {
  // coefficient of z_c (axis a) in row r: n_a [c = i] - n_a [c = prev] - tf n_a G_v(c), each
  // entry with the arithmetic of the former row-wise assembly (0 + n, 0 - n, then - (tf n) G),
  // written down A_'s contiguous columns
  const int n = n_var_ / 2, r1 = n_in_;
  for (int a = 0; a < 2; ++a) {
    for (int c = 0; c < n; ++c) {
      double* col = &A_(0, a * n + c);
      const double g = shift_row >= 0 ? aff.G(shift_row, c) : 0.0;
      for (int r = r0; r < r1; ++r) {
        const double nv = row_nrm_(a, r);
        double v = c == i ? 0.0 + nv : (c == prev_var ? 0.0 - nv : 0.0);
        if (shift_row >= 0) v -= (tf * nv) * g;
        col[r] = v;
      }
    }
  }
}

void FootstepQp::add_region_rows(int i, const HorizonAffine& aff, const FootstepQpInputs& in) {
  // previous footstep: a constant (physical stance foot, or the last stance foot in flight) or z
  const bool prev_is_const = (i == 0) || (i == 1 && in.stance);
  const int prev_var = prev_is_const ? -1 : i - 1;
  const int shift_row = (i == 0) ? -1 : 2 * (i - 1) + 1;
  const int r0 = n_in_;
  if (in.hopping) {
    // rectangle 2 L_max x 2 W_max around the previous hop centre shifted by the flight travel
    const Vec2 ex(1.0, 0.0), ey(0.0, 1.0);
    add_row(ex, L_max_, prev_var, in.prev, aff, shift_row, in.flight_shift, in.tf);
    add_row(-ex, L_max_, prev_var, in.prev, aff, shift_row, in.flight_shift, in.tf);
    add_row(ey, W_max_, prev_var, in.prev, aff, shift_row, in.flight_shift, in.tf);
    add_row(-ey, W_max_, prev_var, in.prev, aff, shift_row, in.flight_shift, in.tf);
    fill_rows(r0, i, prev_var, aff, shift_row, in.tf);
    return;
  }
  // k = +1 when the previous footstep is the right foot (errata 4.3); footstep j is the right foot
  // iff (j even) == right_first, and footstep 0's predecessor is the other foot
  const bool prev_right = (i == 0) ? !in.right_first : (((i - 1) % 2 == 0) == in.right_first);
  const double k = prev_right ? 1.0 : -1.0;
  const int side = (prev_right ? 0 : 1) + (in.relaxed_width ? 2 : 0);
  const double w_min = in.relaxed_width ? W_rel_ : W_min_;
  for (int j = 0; j < edges_; ++j)
    add_row(arc_nrm_[side].col(j), arc_rhs_[side](j), prev_var, in.prev, aff, shift_row,
            in.flight_shift, in.tf);
  // the cut through the centre: k dy >= W_min  <=>  -k dy <= -W_min
  add_row(Vec2(0.0, -k), -w_min, prev_var, in.prev, aff, shift_row, in.flight_shift, in.tf);
  fill_rows(r0, i, prev_var, aff, shift_row, in.tf);
}

qp::QpStatus FootstepQp::solve(const HorizonAffine& aff, const FootstepQpInputs& in) {
  const int n = in.n;
  n_var_ = 2 * n;
  n_in_ = 0;
  n_eq_ = 0;
  const double inf = solver_->settings().infinity;
  // cost (eq. 4.1, errata: squared differences): H = 2 (diag(alpha) + alpha_v g g'), per axis
  H_.topLeftCorner(n_var_, n_var_).setZero();
  const int rv = 2 * n - 1;  // row of chidot_TO,n in S_TO
  for (int a = 0; a < 2; ++a) {
    const auto g = aff.G.row(rv).head(n);
    H_.block(a * n, a * n, n, n).noalias() = 2.0 * alpha_v_ * g.transpose() * g;
    f_.segment(a * n, n) = 2.0 * alpha_v_ * (aff.h(rv, a) - in.v_des(a)) * g.transpose();
    for (int i = 0; i < n; ++i) {
      const bool first_stance = i == 0 && in.stance;
      const double w = first_stance ? alpha_ft_first_stance_ : alpha_ft_;
      H_(a * n + i, a * n + i) += 2.0 * w;
      f_(a * n + i) -= 2.0 * w * in.x_des(i, a);
      if (w == 0.0) {
        const double r = kZeroWeightRidge * alpha_ft_;
        const double target = first_stance ? in.prev(a) : in.x_des(i, a);
        H_(a * n + i, a * n + i) += 2.0 * r;
        f_(a * n + i) -= 2.0 * r * target;
      }
    }
  }
  // bounds: absent except the stance CoP region of footstep 1
  lb_.head(n_var_).setConstant(-inf);
  ub_.head(n_var_).setConstant(inf);
  if (in.stance) {
    if (cop_adaptation_) {
      // Omega_s: the support polygon (axis-aligned foot rectangle, or both feet when hopping)
      lb_(0) = in.support_lo.x();
      ub_(0) = in.support_hi.x();
      lb_(n) = in.support_lo.y();
      ub_(n) = in.support_hi.y();
    } else {
      // no CoP adaptation: footstep 1 is the stance foot
      A_eq_.row(0).head(n_var_).setZero();
      A_eq_.row(1).head(n_var_).setZero();
      A_eq_(0, 0) = 1.0;
      A_eq_(1, n) = 1.0;
      b_eq_ = in.prev;
      n_eq_ = 2;
    }
  }
  // footstep regions, chained (eq. 4.3)
  for (int i = in.stance ? 1 : 0; i < n; ++i) add_region_rows(i, aff, in);
  const qp::QpStatus st = solver_->solve(
      H_.topLeftCorner(n_var_, n_var_), f_.head(n_var_), A_eq_.topLeftCorner(n_eq_, n_var_),
      b_eq_.head(n_eq_), A_.topLeftCorner(n_in_, n_var_), l_.head(n_in_), u_.head(n_in_),
      lb_.head(n_var_), ub_.head(n_var_));
  if (st == qp::QpStatus::kOptimal) {
    const Eigen::Ref<const Vec> z = solver_->x();
    x_.col(0).head(n) = z.head(n);
    x_.col(1).head(n) = z.segment(n, n);
  }
  return st;
}

double FootstepQp::max_row_violation(const Eigen::Ref<const Vec>& z) const {
  double v = 0.0;
  for (int r = 0; r < n_in_; ++r) v = std::max(v, A_.row(r).head(n_var_).dot(z) - u_(r));
  return v;
}

}  // namespace runsim::planner
