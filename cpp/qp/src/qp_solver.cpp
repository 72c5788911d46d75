/// \file qp_solver.cpp
/// Goldfarb-Idnani dual active-set method with factorisation updates.
///
/// Reference: D. Goldfarb, A. Idnani, "A numerically stable dual method for solving strictly
/// convex quadratic programs", Math. Programming 27 (1983) 1-33 (below: GI).
///
/// Every constraint is written as n' x >= c (the GI form): side "lower" of a row is a' x >= l
/// (n = a), side "upper" is -a' x >= -u (n = -a), bounds use n = +-e_j, and equality-type
/// constraints (A_eq rows, l = u rows, lb = ub bounds) use n = a, c = b with a free-sign
/// multiplier. With the Lagrangian 1/2 x'Hx + f'x - sum u_k (n_k' x - c_k) the GI multipliers
/// u_k >= 0 map to the header's convention (H x + f + A' z = 0) as z = -sign * u.
///
/// Factorisation (GI section 4): H = L L' once per solve (cached while H is unchanged),
/// J = L^-T Q and J' N = [R; 0] for the working-set normals N (n x q). Adding a constraint
/// applies one Householder reflection to the last n - q columns of J; dropping one restores
/// the triangle of R with q - k - 1 Givens rotations. Nothing is refactorised per iteration.
///
/// The GI invariant ("S-pair"): x minimises the QP with the working set held as equalities,
/// N is linearly independent and the inequality multipliers u are >= 0. Its start is the
/// unconstrained minimiser plus the equality constraints (and, warm, a guessed working set
/// whose negative multipliers are dropped one at a time), computed in closed form:
///   w = R^-T (c - N' x0),   x = x0 + J1 w,   u = R^-1 w,   x0 = -H^-1 f.
#include "runsim/common/finite.hpp"
#include "runsim/qp/qp_solver.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

namespace runsim::qp {

namespace {

/// A new normal n_p counts as linearly dependent on the working set when the part of
/// J' n_p outside the working set is below this fraction of the whole (||d2|| <= tol ||d||).
/// 1e-10 sits well above the rounding level (~1e-15 for an exact duplicate row) and well below
/// the independence of any meaningful constraint; truly near-parallel rows (angles < 1e-10 rad
/// in the H^-1 metric) are treated as parallel.
constexpr double kDependenceTol = 1e-10;
/// A component r_k of the dual direction counts as positive (limits the partial step t1) when
/// r_k > kRatioTol * max|r|: relative rounding level of the triangular solve.
constexpr double kRatioTol = 1e-12;
/// A working-set member belongs to an infeasibility ray when |r_k| > kConflictTol * max|r|.
constexpr double kConflictTol = 1e-9;
/// A Cholesky pivot counts as lost when L_ii^2 < kPivotRel * H_ii: the part of column i not
/// explained by the columns before it is below the rounding of the elimination (~n eps H_ii).
/// Relative to column i's own diagonal, so that a diagonal scaling of H (an ill-conditioned
/// but well-scaled diagonal H, cond 1e14) does not trigger it.
constexpr double kPivotRel = 1e-15;
/// Proximal fallback: when the Cholesky of H fails with a positive diagonal, H + delta diag(H)
/// is factorised with these relative shifts in turn (the last one failing means "not positive
/// definite"); iterative refinement against the unshifted H then removes the shift's effect
/// (it converges while delta * cond(H) < 1).
constexpr double kProxShifts[] = {1e-14, 1e-12, 1e-9};
/// Resumptions of the active-set loop after the verification found a violated constraint or a
/// wrong-sign multiplier at the refined point.
constexpr int kMaxResumes = 4;
/// Refinement steps that do not shrink the correction by this factor count as stagnation.
constexpr double kRefineRate = 0.5;
/// factorize() stops copying H into its cache after this many solves in a row whose H differed
/// from the copy, and then copies it every this-many-th solve only.
constexpr unsigned kCacheMissRun = 8;

constexpr double kInf = std::numeric_limits<double>::infinity();

using runsim::all_finite;  // runsim/common/finite.hpp

/// out(i) = ||row i of m||^2, traversing m in its storage order (contiguous, vectorised).
template <class M, class V>
void row_squared_norms(const M& m, V&& out) {
  if constexpr (M::IsRowMajor) {
    for (Eigen::Index i = 0; i < m.rows(); ++i) out[i] = m.row(i).squaredNorm();
  } else {
    out.setZero();
    for (Eigen::Index j = 0; j < m.cols(); ++j) out.array() += m.col(j).array().square();
  }
}

}  // namespace

const char* to_string(QpStatus status) {
  switch (status) {
    case QpStatus::kOptimal: return "optimal";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kMaxIterations: return "max_iterations";
    case QpStatus::kInvalidInput: return "invalid_input";
    case QpStatus::kNotPositiveDefinite: return "not_positive_definite";
    case QpStatus::kInaccurate: return "inaccurate";
  }
  return "unknown";
}

/// The problem data of one solve with the conventions above; g is the global constraint index:
/// [0, n_eq) equalities, [n_eq, n_eq + n_in) rows, [n_eq + n_in, n_eq + n_in + n) bounds.
template <class MatA>
struct QpSolver::Problem {
  const Eigen::Ref<const Mat>& H;
  const Eigen::Ref<const Vec>& f;
  const MatA& A_eq;
  const Eigen::Ref<const Vec>& b_eq;
  const MatA& A;
  const Eigen::Ref<const Vec>& l;
  const Eigen::Ref<const Vec>& u;
  const Eigen::Ref<const Vec>& lb;
  const Eigen::Ref<const Vec>& ub;
  int n, n_eq, n_in;
  bool box;
  double inf;

  int first_row() const { return n_eq; }
  int first_box() const { return n_eq + n_in; }
  int num_constraints() const { return n_eq + n_in + (box ? n : 0); }

  bool has_lower_row(int i) const { return l[i] > -inf; }
  bool has_upper_row(int i) const { return u[i] < inf; }
  bool has_lower_box(int j) const { return lb[j] > -inf; }
  bool has_upper_box(int j) const { return ub[j] < inf; }
  bool row_is_eq(int i) const { return l[i] == u[i] && has_lower_row(i) && has_upper_row(i); }
  bool box_is_eq(int j) const { return lb[j] == ub[j] && has_lower_box(j) && has_upper_box(j); }

  /// Whether constraint g is equality-type (free-sign multiplier, always in the working set).
  bool is_eq(int g) const {
    if (g < n_eq) return true;
    if (g < first_box()) return row_is_eq(g - n_eq);
    return box_is_eq(g - first_box());
  }
  /// Whether side sign (+1 lower, -1 upper) of constraint g exists.
  bool side_exists(int g, int sign) const {
    if (g < n_eq) return true;
    if (g < first_box()) return sign > 0 ? has_lower_row(g - n_eq) : has_upper_row(g - n_eq);
    return sign > 0 ? has_lower_box(g - first_box()) : has_upper_box(g - first_box());
  }
  /// n_g' v with n_g = sign * a_g.
  template <class V>
  double dot(int g, int sign, const V& v) const {
    if (g < n_eq) return sign * A_eq.row(g).dot(v.head(n));
    if (g < first_box()) return sign * A.row(g - n_eq).dot(v.head(n));
    return sign * v[g - first_box()];
  }
  /// Right-hand side c of n_g' x >= c (or = c for equality-type constraints).
  double rhs(int g, int sign) const {
    if (g < n_eq) return b_eq[g];
    if (g < first_box()) return sign > 0 ? l[g - n_eq] : -u[g - n_eq];
    return sign > 0 ? lb[g - first_box()] : -ub[g - first_box()];
  }
};

QpSolver::QpSolver(int max_n, int max_eq, int max_in) {
  if (max_n < 1) throw std::invalid_argument("QpSolver: max_n must be >= 1, got " + std::to_string(max_n));
  if (max_eq < 0) throw std::invalid_argument("QpSolver: max_eq must be >= 0, got " + std::to_string(max_eq));
  if (max_in < 0) throw std::invalid_argument("QpSolver: max_in must be >= 0, got " + std::to_string(max_in));
  max_n_ = max_n;
  max_eq_ = max_eq;
  max_in_ = max_in;
  max_c_ = max_eq + max_in + max_n;

  chol_.setZero(max_n, max_n);
  inv_diag_.setZero(max_n);
  tmp2_.setZero(max_n);
  j0_.setZero(max_n, max_n);
  j_.setZero(max_n, max_n);
  r_.setZero(max_n, max_n);
  h_cache_.setZero(max_n, max_n);
  hh_.setZero(max_n, max_n);
  hh_beta_.setZero(max_n);
  mcand_.setZero(max_n, max_c_);
  cand_g_.setZero(max_c_);
  cand_sign_.setZero(max_c_);
  cand_tmp_.setZero(max_c_);

  ws_g_.setZero(max_n);
  ws_sign_.setZero(max_n);
  ws_eq_.setZero(max_n);
  ws_u_.setZero(max_n);
  b_ws_.setZero(max_n);
  in_ws_.setZero(max_c_);

  x0_.setZero(max_n);
  x_.setZero(max_n);
  d_.setZero(max_n);
  z_.setZero(max_n);
  rvec_.setZero(max_n);
  w_.setZero(max_n);
  tmp_.setZero(max_n);
  ax_.setZero(max_in);
  aeqx_.setZero(max_eq);
  row_inv_norm_.setZero(max_in);
  y_eq_.setZero(max_eq);
  z_in_.setZero(max_in);
  z_box_.setZero(max_n);
  active_in_.setZero(max_in);
  active_box_.setZero(max_n);

  acc_ld_.setZero(max_n);
  ref_rx_.setZero(max_n);
  ref_rc_.setZero(max_n);
  ref_t_.setZero(max_n);
  ref_y_.setZero(max_n);

  dep_g_.setZero(max_c_);
  conflicting_.assign(static_cast<size_t>(max_c_), ConstraintId{ConstraintKind::kEquality, 0, ConstraintSide::kBoth});
  certificate_.setZero(max_c_);

  warm_kind_.setZero(max_in + max_n);
  warm_index_.setZero(max_in + max_n);
  warm_sign_.setZero(max_in + max_n);
}

void QpSolver::reset_warm_start() {
  warm_valid_ = false;
  num_warm_ = 0;
}

void QpSolver::reset() {
  reset_warm_start();
  cache_valid_ = false;
  h_miss_run_ = 0;
  h_probe_ = 0;
  fast_path_last_ = true;
  fast_path_skips_ = 0;
}

void QpSolver::set_warm_start(const Eigen::Ref<const Eigen::VectorXi>& active_in,
                              const Eigen::Ref<const Eigen::VectorXi>& active_box) {
  if (active_in.size() > max_in_)
    throw std::invalid_argument("QpSolver::set_warm_start: active_in has more entries than max_in");
  if (active_box.size() > max_n_)
    throw std::invalid_argument("QpSolver::set_warm_start: active_box has more entries than max_n");
  for (Eigen::Index i = 0; i < active_in.size(); ++i)
    if (active_in[i] < -1 || active_in[i] > 2)
      throw std::invalid_argument("QpSolver::set_warm_start: active_in entries must be in {-1, 0, 1, 2}");
  for (Eigen::Index j = 0; j < active_box.size(); ++j)
    if (active_box[j] < -1 || active_box[j] > 2)
      throw std::invalid_argument("QpSolver::set_warm_start: active_box entries must be in {-1, 0, 1, 2}");
  num_warm_ = 0;
  for (Eigen::Index i = 0; i < active_in.size(); ++i) {
    if (active_in[i] == -1 || active_in[i] == 1) {
      warm_kind_[num_warm_] = 1;
      warm_index_[num_warm_] = static_cast<int>(i);
      warm_sign_[num_warm_] = active_in[i] == -1 ? 1 : -1;  // lower side: n = +a
      ++num_warm_;
    }
  }
  for (Eigen::Index j = 0; j < active_box.size(); ++j) {
    if (active_box[j] == -1 || active_box[j] == 1) {
      warm_kind_[num_warm_] = 2;
      warm_index_[num_warm_] = static_cast<int>(j);
      warm_sign_[num_warm_] = active_box[j] == -1 ? 1 : -1;
      ++num_warm_;
    }
  }
  warm_n_in_ = static_cast<int>(active_in.size());
  warm_n_ = active_box.size() > 0 ? static_cast<int>(active_box.size()) : -1;
  warm_valid_ = true;
}

Eigen::Ref<const Vec> QpSolver::x() const { return x_.head(n_); }
Eigen::Ref<const Vec> QpSolver::y_eq() const { return y_eq_.head(n_eq_); }
Eigen::Ref<const Vec> QpSolver::z_in() const { return z_in_.head(n_in_); }
Eigen::Ref<const Vec> QpSolver::z_box() const { return z_box_.head(n_); }
Eigen::Ref<const Eigen::VectorXi> QpSolver::active_in() const { return active_in_.head(n_in_); }
Eigen::Ref<const Eigen::VectorXi> QpSolver::active_box() const { return active_box_.head(n_); }
const ConstraintId* QpSolver::conflicting() const { return conflicting_.data(); }
int QpSolver::num_conflicting() const { return num_conflicting_; }
Eigen::Ref<const Vec> QpSolver::infeasibility_certificate() const {
  return certificate_.head(num_conflicting_);
}

QpStatus QpSolver::solve(const Eigen::Ref<const Mat>& H, const Eigen::Ref<const Vec>& f,
                         const Eigen::Ref<const Mat>& A_eq, const Eigen::Ref<const Vec>& b_eq,
                         const Eigen::Ref<const Mat>& A, const Eigen::Ref<const Vec>& l,
                         const Eigen::Ref<const Vec>& u, const Eigen::Ref<const Vec>& lb,
                         const Eigen::Ref<const Vec>& ub) {
  return solve_impl(H, f, A_eq, b_eq, A, l, u, lb, ub);
}

QpStatus QpSolver::solve_row_major(const Eigen::Ref<const Mat>& H, const Eigen::Ref<const Vec>& f,
                                   const Eigen::Ref<const RowMat>& A_eq,
                                   const Eigen::Ref<const Vec>& b_eq,
                                   const Eigen::Ref<const RowMat>& A,
                                   const Eigen::Ref<const Vec>& l, const Eigen::Ref<const Vec>& u,
                                   const Eigen::Ref<const Vec>& lb,
                                   const Eigen::Ref<const Vec>& ub) {
  return solve_impl(H, f, A_eq, b_eq, A, l, u, lb, ub);
}

void QpSolver::clear_results() {
  x_.head(n_).setZero();
  y_eq_.head(n_eq_).setZero();
  z_in_.head(n_in_).setZero();
  z_box_.head(n_).setZero();
  active_in_.head(n_in_).setZero();
  active_box_.head(n_).setZero();
  results_zero_ = true;
  zero_n_ = n_;
  zero_eq_ = n_eq_;
  zero_in_ = n_in_;
  num_conflicting_ = 0;
  q_ = 0;
  kkt_ = KktResiduals{};
}

template <class MatA>
bool QpSolver::validate(const Problem<MatA>& p) const {
  // sizes
  if (p.n < 1 || p.n > max_n_ || p.H.rows() != p.n || p.H.cols() != p.n) return false;
  if (p.n_eq > max_eq_ || p.A_eq.rows() != p.n_eq || (p.n_eq > 0 && p.A_eq.cols() != p.n)) return false;
  if (p.n_in > max_in_ || p.A.rows() != p.n_in || p.l.size() != p.n_in || p.u.size() != p.n_in ||
      (p.n_in > 0 && p.A.cols() != p.n))
    return false;
  if (p.lb.size() != p.ub.size() || (p.lb.size() != 0 && p.lb.size() != p.n)) return false;
  // finite data (l, u, lb, ub may be infinite, not NaN; lower <= upper). H is checked by
  // factorize() (not again while it is bit-identical to the last accepted H) and A through
  // A x in the main loop (a NaN or Inf entry of A makes its row of A x NaN or Inf for every x,
  // as NaN * y = NaN and Inf * 0 = NaN): one pass over each instead of two.
  if (!all_finite(p.f) || !all_finite(p.b_eq)) return false;
  if (p.n_eq > 0 && !all_finite(p.A_eq)) return false;
  // l <= u is false when either side is NaN: one vectorised comparison covers both tests
  if (p.n_in > 0 && !(p.l.array() <= p.u.array()).all()) return false;
  if (p.lb.size() > 0 && !(p.lb.array() <= p.ub.array()).all()) return false;
  return true;
}

QpStatus QpSolver::factorize(const Eigen::Ref<const Mat>& H) {
  const int n = n_;
  const double reg = settings_.regularization;
  // reuse L^-T while H (and the regularisation) is unchanged: the footstep QP keeps its Hessian
  if (cache_valid_ && n_cache_ == n && reg_cache_ == reg) {
    bool same = true;
    for (int j = 0; j < n && same; ++j)
      same = std::memcmp(H.col(j).data(), h_cache_.col(j).data(), sizeof(double) * n) == 0;
    if (same) {
      h_miss_run_ = 0;
      return QpStatus::kOptimal;
    }
    ++h_miss_run_;
  }
  cache_valid_ = false;
  // keep a copy of H for the next solve's comparison, unless H differed from it in each of the
  // last kCacheMissRun solves that compared (the WBC: a new H every tick, n^2 doubles copied
  // for nothing); then only every kCacheMissRun-th solve keeps one, to notice when H holds still
  // again (a hit restarts copying every solve)
  const bool keep_copy = h_miss_run_ < kCacheMissRun || (++h_probe_ % kCacheMissRun) == 0;
  if (keep_copy) h_cache_.topLeftCorner(n, n) = H;
  n_cache_ = n;
  reg_cache_ = reg;

  // NaN/Inf anywhere in H is kInvalidInput. In the upper triangle (the part the factorisation
  // reads) it needs no pass of its own: it reaches a pivot (L(j,i) = NaN/Inf makes L(j,j)^2 NaN
  // or -Inf), so a successful factorisation with finite pivots proves that part finite, and a
  // failed one checks it. The strictly lower triangle (unread, but part of the data: the upper
  // one of a C-order H passed as its transpose) is checked here, half a pass.
  auto upper_finite = [&]() {
    double acc = 0.0;
    for (int j = 0; j < n; ++j) acc += (H.col(j).head(j + 1).array() * 0.0).sum();
    return acc == 0.0;
  };
  {
    double acc = 0.0;
    for (int j = 0; j + 1 < n; ++j) acc += (H.col(j).tail(n - 1 - j).array() * 0.0).sum();
    if (acc != 0.0) return QpStatus::kInvalidInput;
  }
  // a positive definite matrix has a positive diagonal: anything else is rejected at once
  for (int i = 0; i < n; ++i)
    if (!(H(i, i) + reg > 0.0))
      return upper_finite() ? QpStatus::kNotPositiveDefinite : QpStatus::kInvalidInput;

  // Cholesky H + reg I = L L' (Eigen's blocked in-place LLT on the workspace, lower triangle
  // filled from H's upper triangle), then U = L' for column-oriented access. A lost pivot
  // (L_ii^2 < kPivotRel H_ii: cond(H) beyond ~1e15, or H indefinite) retries with the
  // proximal shift delta diag(H), delta from kProxShifts; refinement against the unshifted H
  // then recovers the solution of the problem as given (verify()).
  auto U = chol_.topLeftCorner(n, n);
  bool ok = false;
  prox_shift_ = 0.0;
  for (int attempt = 0; attempt <= 3 && !ok; ++attempt) {
    if (attempt == 1 && !upper_finite()) return QpStatus::kInvalidInput;
    const double delta = attempt == 0 ? 0.0 : kProxShifts[attempt - 1];
    U.triangularView<Eigen::Lower>() = H.transpose();
    for (int i = 0; i < n; ++i) U(i, i) = (H(i, i) + reg) * (1.0 + delta);
    {
      // Eigen's unblocked kernel directly: the same arithmetic as LLT for n < 32 (where LLT
      // calls it), without LLT's extra pass for the L1 norm (an rcond estimate never used
      // here), and at n >= 32 (the WBC's double stance, 42) without the 8-column blocking,
      // whose triangular solves and rank updates go through the packed GEMM kernels
      Eigen::Ref<Mat> ref(U);
      ok = Eigen::internal::llt_inplace<double, Eigen::Lower>::unblocked(ref) < 0;
    }
    for (int i = 0; i < n && ok; ++i)
      ok = U(i, i) * U(i, i) >= kPivotRel * (H(i, i) + reg) && std::isfinite(U(i, i));
    prox_shift_ = delta;
  }
  if (!ok) return QpStatus::kNotPositiveDefinite;
  // U = L' into the strictly upper triangle; L stays in the lower one: each triangular solve
  // then runs over contiguous columns as axpys (U x = y with U's columns, L y = b with L's)
  U.triangularView<Eigen::StrictlyUpper>() = U.transpose();
  // J0 = U^-1 is formed only when a solve needs it explicitly (ensure_j0(): an active-set
  // iteration, or verify()'s fast path); until then every product with J0 or J0' is a
  // triangular solve with U (j0_times, j0t_times), n^2/2 multiply-adds each instead of the
  // n^3/3 of the inverse: a warm solve that ends with 0 iterations (the WBC's standing and
  // flight ticks, most footstep ticks) never forms it
  for (int i = 0; i < n; ++i) inv_diag_[i] = 1.0 / U(i, i);
  j0_valid_ = false;
  hinv_est_ = 0.0;
  hinv_bound_ = -1.0;
  cache_valid_ = keep_copy;
  return QpStatus::kOptimal;
}

void QpSolver::ensure_j0() {
  if (j0_valid_) return;
  const int n = n_;
  const auto U = chol_.topLeftCorner(n, n);
  // J0 = U^-1 = L^-T explicitly, so that every later product with it is a plain matrix-vector
  // product. Column by column from the columns before it (LAPACK dtrti2):
  //   V(:, j) = (e_j - sum_{k<j} V(:, k) U(k, j)) / U(j, j).
  // V(0:j, 0:j) is upper triangular with zeros stored below, so the sum is one dense
  // matrix-vector product (twice the flops of the triangular one, in a far better kernel at
  // these sizes; a back substitution per column divided by a pivot per entry, each on the
  // critical path of the next axpy: 3x slower)
  auto J0 = j0_.topLeftCorner(n, n);
  J0.setZero();
  double fro2 = 0.0;
  for (int j = 0; j < n; ++j) {
    const double d = inv_diag_[j];
    auto vj = J0.col(j);
    if (j > 0) vj.head(j).noalias() = (-d) * (J0.topLeftCorner(j, j) * U.col(j).head(j));
    vj[j] = d;
    fro2 += vj.head(j + 1).squaredNorm();
  }
  // ||H^-1||_2 = ||J0||_2^2 <= ||J0||_F^2 (at most n times too large): the forward-error bound
  // of verify()'s fast path
  hinv_est_ = fro2;
  j0_valid_ = true;
}

double QpSolver::hinv_bound() {
  // An upper bound of ||H^-1||_2 without U^-1. H^-1 is symmetric, so ||H^-1||_2 <= ||H^-1||_inf
  // = || |H^-1| e ||_inf, and |H^-1| = |U^-1 U^-T| <= |U^-1| |U^-1|' <= M(U)^-1 M(U)^-T
  // entrywise, M(U) the comparison matrix of U (|U_ii| on the diagonal, -|U_ij| off it), whose
  // inverse is entrywise >= |U^-1| (Higham, Accuracy and Stability, thm. 8.12). So
  //   ||H^-1||_2 <= || M(U)^-1 (M(U)^-T e) ||_inf:
  // two triangular solves with |U|, the second applied to the result of the first. Rigorous, and
  // never larger than ||M(U)^-1||_1 ||M(U)^-1||_inf (the bound used before, the second solve
  // applied to e): max_i sum_j M^-1_ij a_j <= ||M^-1||_inf max_j a_j. On the well-conditioned
  // QPs (footstep) it is within a small factor of ||J0||_F^2; on ill-conditioned ones both may
  // be too large for the fast path (verify() uses ||J0||_F^2 instead when J0 is formed).
  if (hinv_bound_ >= 0.0) return hinv_bound_;
  const int n = n_;
  const double* u = chol_.data();
  const Eigen::Index ld = chol_.outerStride();
  double* a = tmp2_.data();
  // a = M(U)^-T e = M(L)^-1 e (forward, column-oriented with L's columns):
  // a_j = (1 + sum_{k<j} |L_jk| a_k) / L_jj
  for (int i = 0; i < n; ++i) a[i] = 1.0;
  for (int j = 0; j < n; ++j) {
    const double aj = a[j] * inv_diag_[j];
    a[j] = aj;
    const int m = n - 1 - j;
    if (m > 0) Eigen::Map<Vec>(a + j + 1, m) += aj * Eigen::Map<const Vec>(u + j * ld + j + 1, m).cwiseAbs();
  }
  // b = M(U)^-1 a (backward, column-oriented, in place): b_j = (a_j + sum_{k>j} |U_jk| b_k) / U_jj
  double bmax = 0.0;
  for (int j = n - 1; j >= 0; --j) {
    const double xj = a[j] * inv_diag_[j];
    a[j] = xj;
    bmax = std::max(bmax, xj);
    if (j > 0) Eigen::Map<Vec>(a, j) += xj * Eigen::Map<const Vec>(u + j * ld, j).cwiseAbs();
  }
  hinv_bound_ = bmax;
  return hinv_bound_;
}

void QpSolver::j0_times(double* v) const {
  // v <- J0 v = U^-1 v: back substitution, column-oriented (contiguous axpys with the columns
  // of U, multiplied by the stored reciprocal pivots)
  const int n = n_;
  if (j0_valid_) {
    Eigen::Map<Vec> vv(v, n);
    tmp2_.head(n).noalias() = j0_.topLeftCorner(n, n) * vv;
    vv = tmp2_.head(n);
    return;
  }
  const double* u = chol_.data();
  const Eigen::Index ld = chol_.outerStride();
  for (int j = n - 1; j >= 0; --j) {
    const double xj = v[j] * inv_diag_[j];
    v[j] = xj;
    if (j > 0 && xj != 0.0) Eigen::Map<Vec>(v, j) -= xj * Eigen::Map<const Vec>(u + j * ld, j);
  }
}

void QpSolver::j0t_times(double* v, int first) const {
  // v <- J0' v = U^-T v = L^-1 v: forward substitution, column-oriented (contiguous axpys with
  // the columns of L, the lower triangle of chol_); v(0:first) is zero on entry (a bound's
  // e_j: its rows before j stay zero)
  const int n = n_;
  if (j0_valid_) {
    Eigen::Map<Vec> vv(v, n);
    tmp2_.head(n).noalias() = j0_.topLeftCorner(n, n).transpose() * vv;
    vv = tmp2_.head(n);
    return;
  }
  const double* l = chol_.data();
  const Eigen::Index ld = chol_.outerStride();
  for (int j = first; j < n; ++j) {
    const double yj = v[j] * inv_diag_[j];
    v[j] = yj;
    const int m = n - 1 - j;
    if (m > 0 && yj != 0.0) Eigen::Map<Vec>(v + j + 1, m) -= yj * Eigen::Map<const Vec>(l + j * ld + j + 1, m);
  }
}

template <class MatA>
void QpSolver::normal_times_j(const Problem<MatA>& p, int g, int sign) {
  // d = J' n_g
  ensure_j();
  const int n = p.n;
  const auto J = j_.topLeftCorner(n, n);
  if (g < p.n_eq) {
    d_.head(n).noalias() = J.transpose() * p.A_eq.row(g).transpose();
  } else if (g < p.first_box()) {
    d_.head(n).noalias() = J.transpose() * p.A.row(g - p.n_eq).transpose();
  } else {
    d_.head(n) = J.row(g - p.first_box()).transpose();
  }
  if (sign < 0) d_.head(n) = -d_.head(n);
}

double QpSolver::make_reflector(bool keep) {
  // GI 4.1: with d = J' n_p, the Householder reflection P = I - beta v v' (beta = 2 / v'v,
  // v = d2 - alpha e_1) maps d2 = d(q:n) onto alpha e_1; v is stored as column q of hh_ when
  // kept for a deferred J (keep), else in tmp_ (less memory touched on the eager path).
  const int n = n_;
  const int q = q_;
  const int m = n - q;
  double alpha = d_[q];
  hh_beta_[q] = 0.0;  // m == 1 (or d2 already on e_1): no reflection
  if (m > 1) {
    const double sigma = d_.segment(q, m).norm();
    alpha = d_[q] >= 0.0 ? -sigma : sigma;
    Eigen::Map<Vec> v(keep ? hh_.col(q).data() : tmp_.data(), m);
    v = d_.segment(q, m);
    v[0] -= alpha;
    const double vtv = v.squaredNorm();
    if (vtv > 0.0) hh_beta_[q] = 2.0 / vtv;
  }
  return alpha;
}

void QpSolver::apply_reflector_to_j(int k, bool kept) {
  // J2 <- J2 P for J2 = J(:, k:n), P = I - beta v v' (reflector of member k)
  const double beta = hh_beta_[k];
  if (beta == 0.0) return;
  const int n = n_;
  const int m = n - k;
  const Eigen::Map<const Vec> v(kept ? hh_.col(k).data() : tmp_.data(), m);
  auto J2 = j_.block(0, k, n, m);
  w_.head(n).noalias() = J2 * v;
  J2.noalias() -= beta * w_.head(n) * v.transpose();
}

void QpSolver::ensure_j() {
  // J = J0 P_0 P_1 ... P_{q-1}: the reflections of the members added while J was deferred
  if (!j_lazy_) return;
  j_lazy_ = false;
  const int n = n_;
  ensure_j0();
  j_.topLeftCorner(n, n) = j0_.topLeftCorner(n, n);
  for (int k = 0; k < q_; ++k) apply_reflector_to_j(k, true);
}

void QpSolver::add_to_factorization() {
  // GI 4.1: reflect d2 onto alpha e_1 (J2 <- J2 P); R gains the column [d1; alpha]
  ensure_j();
  const int q = q_;
  const double alpha = make_reflector(false);
  apply_reflector_to_j(q, false);
  r_.col(q).head(q) = d_.head(q);
  r_(q, q) = alpha;
  ++q_;
}

void QpSolver::drop_from_factorization(int k) {
  // GI 4.2: delete column k of R, then Givens rotations on rows (c, c+1) restore the triangle;
  // J <- J G' keeps J' N = R.
  ensure_j();
  const int n = n_;
  const int q = q_;
  for (int c = k; c < q - 1; ++c) r_.col(c).head(c + 2) = r_.col(c + 1).head(c + 2);
  for (int c = k; c < q - 1; ++c) {
    const double a = r_(c, c);
    const double b = r_(c + 1, c);
    if (b == 0.0) continue;
    const double rho = std::hypot(a, b);
    const double cs = a / rho;
    const double sn = b / rho;
    r_(c, c) = rho;
    r_(c + 1, c) = 0.0;
    for (int jj = c + 1; jj < q - 1; ++jj) {
      const double r1 = r_(c, jj);
      const double r2 = r_(c + 1, jj);
      r_(c, jj) = cs * r1 + sn * r2;
      r_(c + 1, jj) = -sn * r1 + cs * r2;
    }
    double* jc = j_.col(c).data();
    double* jd = j_.col(c + 1).data();
    for (int i = 0; i < n; ++i) {
      const double v1 = jc[i];
      const double v2 = jd[i];
      jc[i] = cs * v1 + sn * v2;
      jd[i] = -sn * v1 + cs * v2;
    }
  }
  // shift the working-set bookkeeping
  for (int c = k; c < q - 1; ++c) {
    ws_g_[c] = ws_g_[c + 1];
    ws_sign_[c] = ws_sign_[c + 1];
    ws_eq_[c] = ws_eq_[c + 1];
    ws_u_[c] = ws_u_[c + 1];
    b_ws_[c] = b_ws_[c + 1];
    in_ws_[ws_g_[c]] = c + 1;
  }
  --q_;
}

template <class MatA>
void QpSolver::solve_working_set(const Problem<MatA>& p, int q) {
  // x = x0 + J1 w, u = R^-1 w with w = R^-T (c - N' x0): the minimiser on the first q
  // members of the working set (J1 = J(:, 0:q))
  const int n = p.n;
  if (q == 0) {
    x_.head(n) = x0_.head(n);
    return;
  }
  for (int k = 0; k < q; ++k) w_[k] = b_ws_[k] - p.dot(ws_g_[k], ws_sign_[k], x0_);
  const auto R = r_.topLeftCorner(q, q);
  R.transpose().triangularView<Eigen::Lower>().solveInPlace(w_.head(q));
  x_.head(n) = x0_.head(n);
  if (j_lazy_) {
    // J1 w = J0 P_0 ... P_{q_-1} [w; 0] without forming J (the P_k with k >= q leave [w; 0]
    // unchanged, their vectors being zero above row k)
    auto y = z_.head(n);
    y.setZero();
    y.head(q) = w_.head(q);
    for (int k = q - 1; k >= 0; --k) {
      const double beta = hh_beta_[k];
      if (beta == 0.0) continue;
      const auto v = hh_.col(k).head(n - k);
      const double sv = beta * v.dot(y.tail(n - k));
      y.tail(n - k) -= sv * v;
    }
    j0_times(y.data());
    x_.head(n) += y;
  } else {
    x_.head(n).noalias() += j_.topLeftCorner(n, q) * w_.head(q);
  }
  ws_u_.head(q) = w_.head(q);
  R.triangularView<Eigen::Upper>().solveInPlace(ws_u_.head(q));
}

ConstraintId QpSolver::id_of(int g, int sign, bool eq_type) const {
  ConstraintId id{ConstraintKind::kEquality, g, ConstraintSide::kBoth};
  if (g >= n_eq_ + n_in_) {
    id.kind = ConstraintKind::kBound;
    id.index = g - n_eq_ - n_in_;
  } else if (g >= n_eq_) {
    id.kind = ConstraintKind::kInequality;
    id.index = g - n_eq_;
  }
  if (!eq_type) id.side = sign > 0 ? ConstraintSide::kLower : ConstraintSide::kUpper;
  return id;
}

template <class MatA>
void QpSolver::report_conflict(const Problem<MatA>& p, int g, int sign, double violation) {
  // the new normal is a combination of the working set, n_p = N r (z = 0), and no inequality
  // member can give way (r_k <= 0): lambda = [1; -r] is a Farkas certificate,
  // sum lambda n = 0 and sum lambda c = c_p - n_p' x = violation > 0 (GI step 2(c)(i)).
  const int q = q_;
  double rmax = 0.0;
  for (int k = 0; k < q; ++k) rmax = std::max(rmax, std::abs(rvec_[k]));
  const double flip = violation < 0.0 ? -1.0 : 1.0;  // only for an equality-type p
  int m = 0;
  conflicting_[m] = id_of(g, sign, p.is_eq(g));
  certificate_[m] = flip;
  ++m;
  for (int k = 0; k < q; ++k) {
    if (std::abs(rvec_[k]) > kConflictTol * rmax && rvec_[k] != 0.0) {
      conflicting_[m] = id_of(ws_g_[k], ws_sign_[k], ws_eq_[k] != 0);
      certificate_[m] = -flip * rvec_[k];
      ++m;
    }
  }
  double cmax = 0.0;
  for (int k = 0; k < m; ++k) cmax = std::max(cmax, std::abs(certificate_[k]));
  if (cmax > 0.0) certificate_.head(m) /= cmax;
  num_conflicting_ = m;
}

template <class MatA>
QpStatus QpSolver::solve_impl(const Eigen::Ref<const Mat>& H, const Eigen::Ref<const Vec>& f,
                              const MatA& A_eq, const Eigen::Ref<const Vec>& b_eq, const MatA& A,
                              const Eigen::Ref<const Vec>& l, const Eigen::Ref<const Vec>& u,
                              const Eigen::Ref<const Vec>& lb, const Eigen::Ref<const Vec>& ub) {
  const Problem<MatA> p{H, f, A_eq, b_eq, A, l, u, lb, ub,
                        static_cast<int>(f.size()), static_cast<int>(b_eq.size()),
                        static_cast<int>(l.size()), lb.size() > 0 && lb.size() == f.size(),
                        settings_.infinity};
  iterations_ = 0;
  degenerate_steps_ = 0;
  kkt_ready_ = false;
  kkt_ = KktResiduals{};
  // sizes of this solve (clamped so that the result accessors stay inside the workspace)
  n_ = std::min(std::max(p.n, 0), max_n_);
  n_eq_ = std::min(std::max(p.n_eq, 0), max_eq_);
  n_in_ = std::min(std::max(p.n_in, 0), max_in_);
  has_box_ = p.box;
  if (!validate(p)) {
    clear_results();
    status_ = QpStatus::kInvalidInput;
    return status_;
  }
  x_moved();
  // whether any row (bound) is an equality written as l = u (lb = ub), vectorised and
  // conservative (l = u = +-inf counts too): without any, and without A_eq rows, the passes
  // over every row that look for equality-type constraints are skipped (the footstep QP's
  // 68-85 rows, the WBC's bounds)
  eq_rows_ = p.n_in > 0 && (p.l.array() == p.u.array()).any();
  eq_box_ = p.box && (p.lb.array() == p.ub.array()).any();
  const QpStatus fst = factorize(H);
  if (fst != QpStatus::kOptimal) {
    clear_results();
    status_ = fst;
    return status_;
  }
  const int n = p.n;
  const int n_in = p.n_in;
  const double tol = settings_.feasibility_tol;
  num_conflicting_ = 0;
  num_dep_ = 0;
  q_ = 0;
  in_ws_.head(p.num_constraints()).setZero();

  // J = L^-T (formed on first use, see ensure_j()); unconstrained minimiser
  // x0 = -H^-1 f = -J0 J0' f (J0 is upper triangular, stored dense with zeros below: plain
  // matrix-vector products, the kernels the rest of the solve uses; triangular kernels were
  // measured slower in the benchmark's interleaved, cache-cold setting)
  j_lazy_ = true;
  const bool use_warm =
      settings_.warm_start && warm_valid_ && warm_n_in_ == n_in && (warm_n_ < 0 || warm_n_ == n);
  x0_.head(n) = -f;
  j0t_times(x0_.data(), 0);
  j0_times(x0_.data());

  pending_g_ = -1;
  auto add_member = [&](int g, int sign, bool eq_type, double mult) {
    ws_g_[q_] = g;
    ws_sign_[q_] = sign;
    ws_eq_[q_] = eq_type ? 1 : 0;
    ws_u_[q_] = mult;
    b_ws_[q_] = p.rhs(g, sign);
    in_ws_[g] = q_ + 1;
    add_to_factorization();
  };
  auto is_dependent = [&]() {
    if (q_ >= n) return true;
    const double d2 = d_.segment(q_, n - q_).norm();
    const double dn = d_.head(n).norm();
    return !(d2 > kDependenceTol * dn);
  };

  // initial working set, as one blocked QR: the equality-type constraints (A_eq rows, l = u
  // rows, lb = ub bounds, in the order of g) and then the warm-start guess are the columns of
  // M = J0' N; a Householder QR of M, column by
  // column, skips the columns dependent on the accepted ones (the same test as for a single
  // add) and yields R and the reflections P_k. J = J0 P_0 ... P_{q-1} is formed only when an
  // iteration needs it (ensure_j()), so a warm solve that ends with 0 iterations never forms
  // it. Dependent equality-type rows are checked for consistency afterwards; warm rows
  // with negative multipliers are then dropped one at a time until (x, u) is an S-pair.
  int n_cand = 0;
  auto push_eq = [&](int g) {
    cand_g_[n_cand] = g;
    cand_sign_[n_cand] = 1;
    ++n_cand;
  };
  for (int g = 0; g < p.n_eq; ++g) push_eq(g);
  if (eq_rows_)
    for (int i = 0; i < n_in; ++i)
      if (p.row_is_eq(i)) push_eq(p.first_row() + i);
  if (eq_box_)
    for (int j = 0; j < n; ++j)
      if (p.box_is_eq(j)) push_eq(p.first_box() + j);
  const int n_cand_eq = n_cand;
  if (use_warm) {
    for (int k = 0; k < num_warm_; ++k) {
      int g;
      if (warm_kind_[k] == 1) {
        g = p.first_row() + warm_index_[k];
      } else {
        if (!p.box) continue;
        g = p.first_box() + warm_index_[k];
      }
      const int sign = warm_sign_[k];
      if (p.is_eq(g) || !p.side_exists(g, sign)) continue;
      cand_g_[n_cand] = g;
      cand_sign_[n_cand] = sign;
      ++n_cand;
    }
  }
  // Blocked only for a warm start (even from an empty guess): then the solve usually ends with
  // 0 iterations and J is never formed. Cold, J will be needed, and forming M and its QR costs
  // as many flops as the row-by-row adds (d = J' n_g, one reflection of J each) while running
  // in slower kernels (measured on the footstep family: cold 24.7 us blocked, 22.7 us row by
  // row; warm 12.4 us blocked, 16.7 us row by row).
  const bool blocked = use_warm;
  // M = J0' N, one matrix-vector product per column (a triangular matrix-matrix product was
  // faster with warm caches but slower in the benchmark's interleaved, cache-cold setting:
  // its packing buffers and kernel are touched by nothing else in the solve)
  for (int c = 0; c < (blocked ? n_cand : 0); ++c) {
    const int g = cand_g_[c];
    auto col = mcand_.col(c).head(n);
    int first = 0;
    const double sg = cand_sign_[c];
    if (g < p.n_eq) {
      col = sg * A_eq.row(g).transpose();
    } else if (g < p.first_box()) {
      col = sg * A.row(g - p.n_eq).transpose();
    } else {
      first = g - p.first_box();  // J0' e_j: zero above row j
      col.setZero();
      col[first] = sg;
    }
    j0t_times(col.data(), first);
  }
  // column-by-column Householder QR of M with the dependence test
  int q_eq = 0;
  for (int c = 0; c < n_cand; ++c) {
    const int g = cand_g_[c];
    const int sign = cand_sign_[c];
    const bool eq_type = c < n_cand_eq;
    if (!eq_type && in_ws_[g] != 0) continue;  // a guess listed twice
    if (blocked) {
      d_.head(n) = mcand_.col(c).head(n);  // = J' n_g for the J of the accepted columns
    } else {
      normal_times_j(p, g, sign);
    }
    if (is_dependent()) {
      if (eq_type) dep_g_[num_dep_++] = g;
      continue;
    }
    const int q = q_;
    ws_g_[q] = g;
    ws_sign_[q] = sign;
    ws_eq_[q] = eq_type ? 1 : 0;
    ws_u_[q] = 0.0;
    b_ws_[q] = p.rhs(g, sign);
    in_ws_[g] = q + 1;
    if (!blocked) {
      add_to_factorization();  // R gains [d1; alpha], J2 <- J2 P, ++q_
      if (eq_type) q_eq = q_;
      continue;
    }
    const double alpha = make_reflector(true);
    r_.col(q).head(q) = d_.head(q);
    r_(q, q) = alpha;
    ++q_;
    if (eq_type) q_eq = q_;
    // the remaining columns see the reflection too: M(q:n, c+1:) <- P M(q:n, c+1:)
    const double beta = hh_beta_[q];
    const int rest = n_cand - c - 1;
    if (beta != 0.0 && rest > 0) {
      const int m = n - q;
      const auto v = hh_.col(q).head(m);
      auto M2 = mcand_.block(q, c + 1, m, rest);
      cand_tmp_.head(rest).noalias() = M2.transpose() * v;
      M2.noalias() -= (beta * v) * cand_tmp_.head(rest).transpose();
    }
  }
  if (num_dep_ > 0) {
    // dependent equality-type rows must hold at the minimiser on the equality members alone
    solve_working_set(p, q_eq);
    for (int k = 0; k < num_dep_; ++k) {
      const int g = dep_g_[k];
      const double viol = p.rhs(g, 1) - p.dot(g, 1, x_);
      if (std::abs(viol) > tol) {
        q_ = q_eq;  // the certificate uses the equality members only
        normal_times_j(p, g, 1);
        rvec_.head(q_) = d_.head(q_);
        r_.topLeftCorner(q_, q_).triangularView<Eigen::Upper>().solveInPlace(rvec_.head(q_));
        report_conflict(p, g, 1, viol);
        status_ = QpStatus::kInfeasible;
        finish(p);
        return status_;
      }
    }
  }
  for (;;) {
    solve_working_set(p, q_);
    int k_min = -1;
    double u_min = 0.0;
    for (int k = 0; k < q_; ++k) {
      if (ws_eq_[k] == 0 && ws_u_[k] < u_min) {
        u_min = ws_u_[k];
        k_min = k;
      }
    }
    if (k_min < 0) break;
    in_ws_[ws_g_[k_min]] = 0;
    drop_from_factorization(k_min);
    ++iterations_;
  }

  // main loop (GI steps 1-3)
  status_ = QpStatus::kOptimal;
  bool norms_ready = false;
  bool bland = false;  // smallest-index choice in step 1 (after more than n zero steps in a row)
  int zero_run = 0;
  int resumes = 0;  // returns from verify() into the loop (a violation at the refined point)
  for (;;) {
    // step 1: the most violated constraint (violation scaled by the row norm) not in the set
    int p_g = -1, p_sign = 0;
    double best = 0.0;
    if (n_in > 0) ax_.head(n_in).noalias() = A * x_.head(n);
    ax_fresh_ = true;  // A x of the current x (reused by finish() when this is the last step)
    // row scaling 1 / ||a_i|| (zero rows count unscaled), computed on the first violation only:
    // a warm solve that ends here never needs it
    auto scale_of = [&](int i) {
      if (!norms_ready) {
        row_squared_norms(A, row_inv_norm_.head(n_in));
        for (int k = 0; k < n_in; ++k) {
          const double nrm2 = row_inv_norm_[k];
          row_inv_norm_[k] = nrm2 > 0.0 ? 1.0 / std::sqrt(nrm2) : 1.0;
        }
        norms_ready = true;
      }
      return row_inv_norm_[i];
    };
    // a vectorised look at every row and bound first: when none is violated by more than tol
    // (members and equality rows included, so this is conservative), the scan below is skipped
    double vmax = 0.0;
    if (n_in > 0) {
      // one pass over A x for both: the largest violation, and whether A x is finite (NaN/Inf
      // in A or an overflow of A x; ax * 0 is NaN exactly for a NaN or Inf entry)
      const auto axa = ax_.head(n_in).array();
      vmax = (l.array() - axa).max(axa - u.array()).maxCoeff();
      if (!((axa * 0.0).sum() == 0.0)) {
        clear_results();
        status_ = QpStatus::kInvalidInput;
        return status_;
      }
    }
    if (p.box)
      vmax = std::max(vmax, (lb.array() - x_.head(n).array()).max(x_.head(n).array() - ub.array()).maxCoeff());
    vmax_ = vmax;  // reused by compute_kkt() while x stays here
    const bool scan = !(vmax <= tol);
    for (int i = 0; i < (scan ? n_in : 0); ++i) {
      const int g = p.first_row() + i;
      if (in_ws_[g] != 0 || p.row_is_eq(i)) continue;
      if (p.has_lower_row(i)) {
        const double v = l[i] - ax_[i];
        if (v > tol && (bland ? p_g < 0 : v * scale_of(i) > best)) {
          best = v * row_inv_norm_[i];
          p_g = g;
          p_sign = 1;
        }
      }
      if (p.has_upper_row(i)) {
        const double v = ax_[i] - u[i];
        if (v > tol && (bland ? p_g < 0 : v * scale_of(i) > best)) {
          best = v * row_inv_norm_[i];
          p_g = g;
          p_sign = -1;
        }
      }
    }
    if (p.box && scan) {
      for (int j = 0; j < n; ++j) {
        const int g = p.first_box() + j;
        if (in_ws_[g] != 0 || p.box_is_eq(j)) continue;
        if (p.has_lower_box(j)) {
          const double v = lb[j] - x_[j];
          if (v > tol && (bland ? p_g < 0 : v > best)) {
            best = v;
            p_g = g;
            p_sign = 1;
          }
        }
        if (p.has_upper_box(j)) {
          const double v = x_[j] - ub[j];
          if (v > tol && (bland ? p_g < 0 : v > best)) {
            best = v;
            p_g = g;
            p_sign = -1;
          }
        }
      }
    }
    if (p_g < 0) {
      // primal feasible in working precision: check the KKT conditions against the stated
      // tolerances and refine when they fail (verify()); a violated constraint or a
      // wrong-sign multiplier at the refined point sends the loop on from that S-pair
      const int verdict = verify(p, resumes);
      if (verdict == 0) break;
      if (verdict == 2) {
        status_ = QpStatus::kInaccurate;
        break;
      }
      ++resumes;
      continue;
    }
    x_moved();  // x moves in step 2

    // step 2: move x and the multipliers until p is satisfied (full step) or a member's
    // multiplier reaches zero (partial step, that member leaves)
    double u_p = 0.0;
    pending_g_ = p_g;
    pending_sign_ = p_sign;
    pending_u_ = 0.0;
    for (;;) {
      if (iterations_ >= settings_.max_iterations) {
        status_ = QpStatus::kMaxIterations;
        pending_u_ = u_p;
        finish(p);
        return status_;
      }
      ++iterations_;
      // primal direction z = J2 J2' n_p, dual direction r = R^-1 J1' n_p (GI 2(a))
      normal_times_j(p, p_g, p_sign);
      const int q = q_;
      const bool dependent = is_dependent();
      double zn = 0.0;
      if (!dependent) {
        z_.head(n).noalias() = j_.block(0, q, n, n - q) * d_.segment(q, n - q);
        zn = d_.segment(q, n - q).squaredNorm();  // z' n_p = ||J2' n_p||^2
      }
      rvec_.head(q) = d_.head(q);
      if (q > 0) r_.topLeftCorner(q, q).triangularView<Eigen::Upper>().solveInPlace(rvec_.head(q));
      // partial step t1 (GI 2(b)): the first inequality member whose multiplier hits zero
      double rmax = 0.0;
      for (int k = 0; k < q; ++k) rmax = std::max(rmax, std::abs(rvec_[k]));
      double t1 = kInf;
      int k_drop = -1;
      for (int k = 0; k < q; ++k) {
        if (ws_eq_[k] != 0 || !(rvec_[k] > kRatioTol * rmax)) continue;
        // u_k >= 0 by the S-pair invariant; a rounding-level negative u_k is a zero step, not
        // a step backwards
        const double t = std::max(0.0, ws_u_[k]) / rvec_[k];
        // ties (in particular several zero multipliers: a degenerate step) go to the smallest
        // global index g (Bland)
        if (t < t1 || (t == t1 && k_drop >= 0 && ws_g_[k] < ws_g_[k_drop])) {
          t1 = t;
          k_drop = k;
        }
      }
      // full step t2: makes p active
      const double s_p = p.dot(p_g, p_sign, x_) - p.rhs(p_g, p_sign);
      const double t2 = dependent ? kInf : std::max(0.0, -s_p / zn);
      if (dependent && k_drop < 0) {
        // no primal and no dual step: infeasible (GI 2(c)(i))
        report_conflict(p, p_g, p_sign, -s_p);
        status_ = QpStatus::kInfeasible;
        pending_g_ = -1;
        finish(p);
        return status_;
      }
      const double t = std::min(t1, t2);
      // anti-cycling: count zero-length steps; after more than n in a row, step 1 switches to
      // Bland's rule for the rest of the solve (see the class comment)
      if (t <= 0.0) {
        ++degenerate_steps_;
        if (++zero_run > n) bland = true;
      } else {
        zero_run = 0;
      }
      if (!dependent) x_.head(n).noalias() += t * z_.head(n);
      for (int k = 0; k < q; ++k) ws_u_[k] -= t * rvec_[k];
      u_p += t;
      if (!dependent && t2 <= t1) {
        add_member(p_g, p_sign, false, u_p);
        pending_g_ = -1;
        break;
      }
      ws_u_[k_drop] = 0.0;
      in_ws_[ws_g_[k_drop]] = 0;
      drop_from_factorization(k_drop);
    }
  }
  finish(p);
  return status_;
}

template <class MatA>
void QpSolver::put_multipliers(const Problem<MatA>& p) {
  const int n = p.n, n_eq = p.n_eq, n_in = p.n_in;
  // the five result arrays are already zero when the last write left them so at these sizes
  // (a solve that ended with an empty working set: the footstep and flight QPs, every tick):
  // then the zeroing passes are skipped (they touched five arrays, ~25 cache lines at n_in = 68)
  if (!(results_zero_ && zero_n_ == n && zero_eq_ == n_eq && zero_in_ == n_in)) {
    y_eq_.head(n_eq).setZero();
    z_in_.head(n_in).setZero();
    z_box_.head(n).setZero();
    active_in_.head(n_in).setZero();
    active_box_.head(n).setZero();
  }
  results_zero_ = true;
  zero_n_ = n;
  zero_eq_ = n_eq;
  zero_in_ = n_in;
  if (eq_rows_)
    for (int i = 0; i < n_in; ++i)
      if (p.row_is_eq(i)) {
        active_in_[i] = 2;
        results_zero_ = false;
      }
  if (eq_box_)
    for (int j = 0; j < n; ++j)
      if (p.box_is_eq(j)) {
        active_box_[j] = 2;
        results_zero_ = false;
      }

  // multipliers in the header's convention: z = -sign * u
  auto put = [&](int g, int sign, bool eq_type, double mult, bool mark) {
    const double zval = -sign * mult;
    results_zero_ = false;
    if (g < n_eq) {
      y_eq_[g] += zval;
    } else if (g < p.first_box()) {
      z_in_[g - n_eq] += zval;
      if (mark && !eq_type) active_in_[g - n_eq] = sign > 0 ? -1 : 1;
    } else {
      z_box_[g - p.first_box()] += zval;
      if (mark && !eq_type) active_box_[g - p.first_box()] = sign > 0 ? -1 : 1;
    }
  };
  if (status_ != QpStatus::kInfeasible) {
    for (int k = 0; k < q_; ++k) put(ws_g_[k], ws_sign_[k], ws_eq_[k] != 0, ws_u_[k], true);
    // the candidate of an interrupted step 2 carries a multiplier too (GI keeps
    // H x + f = N u + u_p n_p during partial steps)
    if (status_ == QpStatus::kMaxIterations && pending_g_ >= 0)
      put(pending_g_, pending_sign_, false, pending_u_, false);
  }
}

template <class MatA>
void QpSolver::compute_kkt(const Problem<MatA>& p) {
  // KKT residuals at the current point (infinity norms), in working precision; keeps the
  // refinement record of kkt_
  const int n = p.n, n_eq = p.n_eq, n_in = p.n_in;
  KktResiduals kkt = kkt_;
  kkt.stationarity = kkt.primal = kkt.dual = kkt.complementarity = 0.0;
  tmp_.head(n).noalias() = p.H.template selfadjointView<Eigen::Upper>() * x_.head(n);
  if (settings_.regularization != 0.0) tmp_.head(n) += settings_.regularization * x_.head(n);
  stat_scale_ = std::max({1.0, tmp_.head(n).template lpNorm<Eigen::Infinity>(),
                          p.f.template lpNorm<Eigen::Infinity>()});
  tmp_.head(n) += p.f;
  if (n_eq > 0) tmp_.head(n).noalias() += p.A_eq.transpose() * y_eq_.head(n_eq);
  // only the working set's members (and the candidate of an interrupted step 2) can carry a
  // multiplier (put_multipliers()): the passes below visit those instead of every row and bound
  const int fb = p.first_box();
  auto for_each_member = [&](auto&& fn) {
    for (int k = 0; k < q_; ++k) fn(ws_g_[k]);
    if (pending_g_ >= 0) fn(pending_g_);
  };
  if (n_in > 0) {
    // A' z: only the rows with a multiplier when they are few, e.g. none in the footstep QP's
    // 68-85 rows
    int nz = 0;
    for_each_member([&](int g) { nz += g >= n_eq && g < fb && z_in_[g - n_eq] != 0.0; });
    if (4 * nz < n_in) {
      for_each_member([&](int g) {
        if (g < n_eq || g >= fb) return;
        const int i = g - n_eq;
        if (z_in_[i] != 0.0) tmp_.head(n).noalias() += z_in_[i] * p.A.row(i).transpose();
      });
    } else {
      tmp_.head(n).noalias() += p.A.transpose() * z_in_.head(n_in);
    }
  }
  if (p.box) tmp_.head(n) += z_box_.head(n);
  kkt.stationarity = tmp_.head(n).template lpNorm<Eigen::Infinity>();
  if (n_eq > 0) {
    aeqx_.head(n_eq).noalias() = p.A_eq * x_.head(n);
    kkt.primal = (aeqx_.head(n_eq) - p.b_eq).template lpNorm<Eigen::Infinity>();
  }
  // step 1 found every side of every row and bound (absent ones too, and the working set's)
  // within 0 at this x (vmax_ <= 0): then none is violated and the primal passes below would
  // add nothing (each present side's violation is <= vmax_)
  const bool none_violated = ax_fresh_ && vmax_ <= 0.0;
  if (n_in > 0 && !ax_fresh_) ax_.head(n_in).noalias() = p.A * x_.head(n);
  ax_fresh_ = true;
  // primal: max(0, l - v where l exists, v - u where u exists), vectorised (same value as the
  // row-by-row form); the sign terms only where a multiplier is (the working set's rows)
  auto primal_of = [&](const auto& v, const auto& lo, const auto& hi) {
    const double inf = settings_.infinity;
    const double a = (lo.array() > -inf).select(lo.array() - v.array(), 0.0).maxCoeff();
    const double b = (hi.array() < inf).select(v.array() - hi.array(), 0.0).maxCoeff();
    kkt.primal = std::max({kkt.primal, a, b});
  };
  if (n_in > 0 && !none_violated) primal_of(ax_.head(n_in), p.l, p.u);
  if (p.box && !none_violated) primal_of(x_.head(n), p.lb, p.ub);
  auto side_terms = [&](double v, double lo, double hi, bool has_lo, bool has_hi, double zv,
                        bool eq_type) {
    if (eq_type) return;
    if (zv > 0.0) {
      if (!has_hi) kkt.dual = std::max(kkt.dual, zv);
      else kkt.complementarity = std::max(kkt.complementarity, zv * std::abs(hi - v));
    } else if (zv < 0.0) {
      if (!has_lo) kkt.dual = std::max(kkt.dual, -zv);
      else kkt.complementarity = std::max(kkt.complementarity, -zv * std::abs(v - lo));
    }
  };
  for_each_member([&](int g) {
    if (g < n_eq) return;
    if (g < fb) {
      const int i = g - n_eq;
      if (z_in_[i] != 0.0)
        side_terms(ax_[i], p.l[i], p.u[i], p.has_lower_row(i), p.has_upper_row(i), z_in_[i], p.row_is_eq(i));
    } else if (p.box) {
      const int j = g - fb;
      if (z_box_[j] != 0.0)
        side_terms(x_[j], p.lb[j], p.ub[j], p.has_lower_box(j), p.has_upper_box(j), z_box_[j], p.box_is_eq(j));
    }
  });
  kkt_ = kkt;
}

template <class MatA>
double QpSolver::refinement_step(const Problem<MatA>& p) {
  // one step of iterative refinement on the working-set KKT system
  //   H dx - N du = -r_x,  N' dx = -r_c,   r_x = H x + f - N u,  r_c = N' x - c,
  // with the residuals accumulated in long double (x87 extended precision on x86-64: 11 more
  // bits than double, so that the correction is not lost in the rounding of H x when cond(H)
  // is large) and solved with the GI factorisation: with dx = J y, J' H J = I and J' N = [R; 0]
  // give y1 = -R^-T r_c, y2 = -(J' r_x)_2, du = R^-1 (y1 + (J' r_x)_1). H here is the problem's
  // H + regularization I; the factorisation may carry the proximal shift, which the
  // iteration removes. Returns ||dx||inf / max(1, ||x||inf) (the error estimate).
  using LD = long double;
  const int n = p.n, q = q_;
  const double reg = settings_.regularization;
  LD* acc = acc_ld_.data();
  // (H x)_i = sum_{k<=i} H(k, i) x_k (column i, contiguous) + sum_{k>i} H(i, k) x_k (row i of
  // the upper triangle, strided), each row summed in two long-double registers: no 80-bit
  // loads and stores of an accumulator array per entry (measured on the WBC's QPs: a warm
  // single-stance tick 13.6 -> 12.9 us)
  const double* hd = p.H.data();
  const Eigen::Index ld = p.H.outerStride();
  const double* xd = x_.data();
  for (int i = 0; i < n; ++i) {
    const double* hi = hd + i * ld;
    LD s0 = static_cast<LD>(p.f[i]) + static_cast<LD>(reg) * xd[i];
    LD s1 = 0.0L;
    int k = 0;
    for (; k + 1 <= i; k += 2) {
      s0 += static_cast<LD>(hi[k]) * xd[k];
      s1 += static_cast<LD>(hi[k + 1]) * xd[k + 1];
    }
    for (; k <= i; ++k) s0 += static_cast<LD>(hi[k]) * xd[k];
    for (; k + 1 < n; k += 2) {
      s1 += static_cast<LD>(hd[k * ld + i]) * xd[k];
      s0 += static_cast<LD>(hd[(k + 1) * ld + i]) * xd[k + 1];
    }
    for (; k < n; ++k) s1 += static_cast<LD>(hd[k * ld + i]) * xd[k];
    acc[i] = s0 + s1;
  }
  for (int k = 0; k < q; ++k) {
    const int g = ws_g_[k];
    const LD su = static_cast<LD>(ws_sign_[k]) * ws_u_[k];
    LD nx = 0.0L;
    if (g < p.n_eq) {
      for (int j = 0; j < n; ++j) {
        const LD a = p.A_eq(g, j);
        acc[j] -= su * a;
        nx += a * x_[j];
      }
    } else if (g < p.first_box()) {
      for (int j = 0; j < n; ++j) {
        const LD a = p.A(g - p.n_eq, j);
        acc[j] -= su * a;
        nx += a * x_[j];
      }
    } else {
      const int j = g - p.first_box();
      acc[j] -= su;
      nx = x_[j];
    }
    ref_rc_[k] = static_cast<double>(static_cast<LD>(ws_sign_[k]) * nx - b_ws_[k]);
  }
  for (int i = 0; i < n; ++i) ref_rx_[i] = static_cast<double>(acc[i]);
  // correction through the factorisation; a deferred J = J0 P_0 ... P_{q-1} (warm start with
  // no iteration, see ensure_j()) is applied as J0 and the q reflections, O(n^2 + q n),
  // instead of being formed (O(q n^2))
  auto apply_reflections = [&](Eigen::Ref<Vec> v, bool transposed) {
    for (int c = 0; c < q; ++c) {
      const int k = transposed ? c : q - 1 - c;
      const double beta = hh_beta_[k];
      if (beta == 0.0) continue;
      const auto hv = hh_.col(k).head(n - k);
      const double sv = beta * hv.dot(v.tail(n - k));
      v.tail(n - k) -= sv * hv;
    }
  };
  if (j_lazy_) {
    ref_t_.head(n) = ref_rx_.head(n);
    j0t_times(ref_t_.data(), 0);
    apply_reflections(ref_t_.head(n), true);
  } else {
    ref_t_.head(n).noalias() = j_.topLeftCorner(n, n).transpose() * ref_rx_.head(n);
  }
  auto y = ref_y_.head(n);
  y.tail(n - q) = -ref_t_.segment(q, n - q);
  if (q > 0) {
    const auto R = r_.topLeftCorner(q, q);
    y.head(q) = -ref_rc_.head(q);
    R.transpose().template triangularView<Eigen::Lower>().solveInPlace(y.head(q));
    ref_rc_.head(q) = y.head(q) + ref_t_.head(q);  // reused for du
    R.template triangularView<Eigen::Upper>().solveInPlace(ref_rc_.head(q));
    ws_u_.head(q) += ref_rc_.head(q);
  }
  if (j_lazy_) {
    apply_reflections(y, false);
    ref_t_.head(n) = y;
    j0_times(ref_t_.data());  // dx
  } else {
    ref_t_.head(n).noalias() = j_.topLeftCorner(n, n) * y;  // dx
  }
  x_.head(n) += ref_t_.head(n);
  x_moved();
  const double xs = std::max(1.0, x_.head(n).template lpNorm<Eigen::Infinity>());
  return ref_t_.head(n).template lpNorm<Eigen::Infinity>() / xs;
}

template <class MatA>
double QpSolver::active_residual_solve(const Problem<MatA>& p) {
  // tmp2_.head(q) <- R^-T r_c, r_c = N' x - c the working set's own residuals (as
  // refinement_step); returns its 2-norm. Needs R only (valid with J lazy too).
  const int n = p.n, q = q_;
  auto t = tmp2_.head(q);
  for (int k = 0; k < q; ++k) {
    const int g = ws_g_[k];
    double nx;
    if (g < p.n_eq)
      nx = p.A_eq.row(g).dot(x_.head(n));
    else if (g < p.first_box())
      nx = p.A.row(g - p.n_eq).dot(x_.head(n));
    else
      nx = x_[g - p.first_box()];
    t[k] = static_cast<double>(ws_sign_[k]) * nx - b_ws_[k];
  }
  r_.topLeftCorner(q, q).transpose().template triangularView<Eigen::Lower>().solveInPlace(t);
  return t.norm();
}

template <class MatA>
double QpSolver::working_set_error_bound(const Problem<MatA>& p, double r_x,
                                         const Eigen::Ref<const Vec>& rc_solved) const {
  // Forward error of x against the exact solution of the working-set KKT system
  //   H e - N du = r_x,  N' e = r_c   (r_x = H x + f - N u, r_c = N' x - c, as refinement_step):
  // with J' H J = I and J' N = [R; 0], e = J2 J2' r_x + J1 R^-T r_c, J = [J1 J2] (q, n - q
  // columns). J2 J2' = Z (Z' H Z)^-1 Z' is the inverse of H on the null space of the active
  // normals, never larger than H^-1 and much smaller when the active rows and bounds pin H's
  // directions of small curvature. ||J2 J2'||_inf <= sqrt(n) trace(J2 J2') = sqrt(n) ||J2||_F^2
  // (J2 J2' positive semidefinite: |a_ij| <= sqrt(a_ii a_jj)), so
  //   ||e||_inf <= sqrt(n) ||J2||_F^2 ||r_x||_inf + ||J1 R^-T r_c||_inf.
  // Needs J formed (j_lazy_ false) and rc_solved = R^-T r_c (active_residual_solve(), which the
  // fast path has already run): O(n (n - q)) for the norm, O(q n) for the r_c term.
  const int n = p.n, q = q_;
  const double j2 = j_.block(0, q, n, n - q).squaredNorm();
  double e_c = 0.0;
  for (int i = 0; i < n; ++i) e_c = std::max(e_c, std::abs(j_.row(i).head(q).dot(rc_solved)));
  return std::sqrt(static_cast<double>(n)) * j2 * r_x + e_c;
}

template <class MatA>
void QpSolver::refactorize_working_set(const Problem<MatA>& p) {
  // J and R from scratch for the current working set (same members, same order), discarding
  // the rounding accumulated by the updates: J = J0, then one reflection per member
  const int q = q_;
  j_lazy_ = false;
  ensure_j0();
  j_.topLeftCorner(p.n, p.n) = j0_.topLeftCorner(p.n, p.n);
  q_ = 0;
  for (int k = 0; k < q; ++k) {
    normal_times_j(p, ws_g_[k], ws_sign_[k]);
    add_to_factorization();
  }
}

template <class MatA>
int QpSolver::verify(const Problem<MatA>& p, int resumes) {
  // Verdict on the point the active-set loop ended at (no violated constraint left):
  // 0 optimal, 1 go on with the active-set loop, 2 inaccurate. Checks, against QpSettings:
  // primal feasibility of every constraint, the signs of the inequality multipliers,
  // stationarity, and the forward error of x. When a check fails, iterative refinement on the
  // working-set KKT system (refinement_step) runs, then, if that stagnates, once more after a
  // re-factorisation from scratch; a constraint violated at the refined point (or a member
  // whose multiplier is negative there) goes back to the active-set loop.
  const QpSettings& st = settings_;
  const int n = p.n;
  auto dual_worst = [&](int& k_worst) {
    double worst = 0.0;
    k_worst = -1;
    for (int k = 0; k < q_; ++k)
      if (ws_eq_[k] == 0 && -ws_u_[k] > worst) {
        worst = -ws_u_[k];
        k_worst = k;
      }
    return worst;
  };
  // fast path: working-precision residuals and the bound ||dx|| <= ||H^-1|| ||r_stat|| (or the
  // working set's own bound, below). When it failed in the last solve and J is not formed (a
  // warm start with no iteration) it is skipped (refinement at once, which is always valid)
  // except in every 16th solve: on ill-conditioned H (the WBC's cond(H) ~ 1e11: the bound is
  // ~1e4 times a rounding-level residual) it fails every tick, and its residual evaluation is
  // wasted; with J formed it is always tried (the working set's bound often passes there)
  int k_neg = -1;
  const double xs = std::max(1.0, x_.head(n).template lpNorm<Eigen::Infinity>());
  const bool skip_fast =
      prox_shift_ != 0.0 || (j_lazy_ && !fast_path_last_ && (++fast_path_skips_ & 15u) != 0u);
  fast_path_last_ = false;
  if (!skip_fast) {
    put_multipliers(p);
    compute_kkt(p);
    kkt_ready_ = true;
    double bound = kInf;
    const bool residuals_ok = kkt_.primal <= st.feasibility_tol &&
                              dual_worst(k_neg) <= st.dual_tol * stat_scale_ &&
                              kkt_.stationarity <= st.stationarity_tol * stat_scale_;
    if (residuals_ok) {
      // A rigorous bound of ||e||_inf, e = x - (the exact solution of the working-set KKT
      // system), from H^-1's norms: ||J0||_F^2 = trace(H^-1) >= ||H^-1||_2 when J0 is formed
      // (free), else the comparison-matrix bound hinv_bound() >= ||H^-1||_inf >= ||H^-1||_2 (two
      // O(n^2) solves, once per factorisation). With e = J2 J2' r_x + J1 R^-T r_c
      // (working_set_error_bound):
      //   q = 0:  e = H^-1 r_x,  ||e||_inf <= ||H^-1||_inf ||r_x||_inf, and ||H^-1||_inf <=
      //           sqrt(n) ||H^-1||_2 for the trace;
      //   q > 0:  ||J2 J2' r_x||_inf <= sqrt(n) ||J2 J2'||_2 ||r_x||_inf <= sqrt(n) ||H^-1||_2
      //           ||r_x||_inf (J2 J2' <= H^-1), and ||J1 R^-T r_c||_inf <= ||J||_2 ||R^-T r_c||_2
      //           with ||J||_2 = ||L^-1||_2 = sqrt(||H^-1||_2).
      // (Before this, the bound was ||H^-1|| ||r_x|| in every case: without the sqrt(n) of the
      // trace's 2-norm and without the active rows' residual term; review of 6c42b42.)
      const double sqrt_n = std::sqrt(static_cast<double>(n));
      const double r_x = kkt_.stationarity;
      if (q_ == 0) {
        bound = (j0_valid_ ? sqrt_n * hinv_est_ : hinv_bound()) * r_x / xs;
        if (bound > st.accuracy_tol && j0_valid_) bound = std::min(bound, hinv_bound() * r_x / xs);
      } else {
        const double h2 = j0_valid_ ? hinv_est_ : hinv_bound();
        const double rc = active_residual_solve(p);  // after hinv_bound(): both use tmp2_
        bound = (sqrt_n * h2 * r_x + std::sqrt(h2) * rc) / xs;
      }
      // with J formed (an iteration ran: every cold solve), the working set's own bound costs
      // O(n^2) and is far tighter where the active rows and bounds pin H's directions of small
      // curvature: the WBC's internal corner forces (single stance: cond(H) ~ 7e9, its reduced
      // Hessian's ~1e7; benchmarks/python/wbc_qp_conditioning.py). Lazy J (a warm start with
      // no iteration) would need J0 and the reflections formed, more than a refinement step.
      if (bound > st.accuracy_tol && !j_lazy_ && q_ > 0)
        bound = std::min(bound, working_set_error_bound(p, r_x, tmp2_.head(q_)) / xs);
    }
    if (residuals_ok && bound <= st.accuracy_tol) {
      fast_path_last_ = true;
      kkt_.error_estimate = bound;
      kkt_.proximal_shift = prox_shift_;
      return 0;
    }
  }
  // iterative refinement, then a fresh factorisation and refinement again
  double est = kInf;
  bool converged = false;
  for (int round = 0; round < 2 && !converged; ++round) {
    if (round == 1) {
      refactorize_working_set(p);
      kkt_.refactorized = true;
    }
    double prev = kInf;
    for (int it = 0; it < st.max_refinement_steps; ++it) {
      est = refinement_step(p);
      ++kkt_.refinement_steps;
      if (!std::isfinite(est)) break;
      if (est <= st.accuracy_tol) {
        converged = true;
        break;
      }
      if (est > kRefineRate * prev) break;  // stagnation
      prev = est;
    }
  }
  put_multipliers(p);
  compute_kkt(p);
  kkt_ready_ = true;
  kkt_.error_estimate = est;
  kkt_.proximal_shift = prox_shift_;
  const double neg = dual_worst(k_neg);
  if (converged && resumes < kMaxResumes) {
    // the working set was wrong: a member with a negative multiplier leaves (the S-pair is
    // re-formed on the smaller set), or a violated constraint enters (the loop picks it)
    if (neg > st.dual_tol * stat_scale_) {
      in_ws_[ws_g_[k_neg]] = 0;
      drop_from_factorization(k_neg);
      ++iterations_;
      solve_working_set(p, q_);
      x_moved();
      kkt_ready_ = false;
      return 1;
    }
    if (kkt_.primal > st.feasibility_tol) {
      kkt_ready_ = false;
      return 1;
    }
  }
  const bool ok = converged && kkt_.primal <= st.feasibility_tol &&
                  neg <= st.dual_tol * stat_scale_ &&
                  kkt_.stationarity <= st.stationarity_tol * stat_scale_;
  return ok ? 0 : 2;
}

template <class MatA>
void QpSolver::finish(const Problem<MatA>& p) {
  const int n = p.n, n_eq = p.n_eq, n_in = p.n_in;
  if (!kkt_ready_ || (status_ != QpStatus::kOptimal && status_ != QpStatus::kInaccurate)) {
    put_multipliers(p);
    compute_kkt(p);
  }
  kkt_ready_ = false;
  const KktResiduals& kkt = kkt_;

  // never hand out NaN/Inf: an overflow is reported as invalid input
  if (!x_.head(n).allFinite() || !std::isfinite(kkt.stationarity) || !std::isfinite(kkt.primal)) {
    const QpStatus keep = QpStatus::kInvalidInput;
    clear_results();
    status_ = keep;
    return;
  }

  // remember the working set (rows and bounds) for the next warm start
  if (status_ == QpStatus::kOptimal || status_ == QpStatus::kMaxIterations ||
      status_ == QpStatus::kInaccurate) {
    num_warm_ = 0;
    for (int k = 0; k < q_; ++k) {
      if (ws_eq_[k] != 0) continue;
      const int g = ws_g_[k];
      if (g < n_eq) continue;
      if (g < p.first_box()) {
        warm_kind_[num_warm_] = 1;
        warm_index_[num_warm_] = g - n_eq;
      } else {
        warm_kind_[num_warm_] = 2;
        warm_index_[num_warm_] = g - p.first_box();
      }
      warm_sign_[num_warm_] = ws_sign_[k];
      ++num_warm_;
    }
    warm_n_in_ = n_in;
    warm_n_ = n;
    warm_valid_ = true;
  }
}

}  // namespace runsim::qp
