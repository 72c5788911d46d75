/// \file qp_solver.hpp
/// Dense active-set QP solver: the one QP solver of runsim (footstep QP and whole-body control).
///
/// Problem:
///   minimise    1/2 x' H x + f' x
///   subject to  A_eq x  = b_eq          (n_eq rows)
///               l <= A x <= u           (n_in rows; l_i = -inf or u_i = +inf for one-sided rows,
///                                        l_i = u_i for an equality written as a general row)
///               lb <= x <= ub           (simple bounds, handled as bounds, not as general rows)
///
/// Sign convention of the multipliers (as proxsuite/daqp): at the optimum
///   H x + f + A_eq' y + A' z + z_box = 0,
/// with z_i >= 0 when the upper side of row i is active, z_i <= 0 when its lower side is active,
/// and z_i = 0 when row i is inactive; the same for z_box and the bounds.
///
/// Real-time contract: the constructor allocates for the given maxima; solve() never allocates,
/// throws, prints or returns NaN. Every outcome is a QpStatus.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "runsim/common/fwd.hpp"

namespace runsim::qp {

/// Outcome of QpSolver::solve().
enum class QpStatus : int {
  kOptimal = 0,             ///< KKT conditions hold within the tolerances; x() is the minimiser.
  kInfeasible = 1,          ///< The constraints conflict; conflicting() names the rows.
  kMaxIterations = 2,       ///< Iteration limit reached; x() is the last iterate (finite).
  kInvalidInput = 3,        ///< NaN/Inf in H, f, A or b (NaN in l, u, lb, ub), l > u, lb > ub,
                            ///< sizes that do not match or exceed the maxima, or a numerical
                            ///< overflow to non-finite values during the solve; x() is then zero.
  kNotPositiveDefinite = 4, ///< H (plus settings.regularization * I) is not positive definite:
                            ///< a diagonal entry <= 0, or no Cholesky factor even with the
                            ///< internal proximal shift of 1e-9 * diag(H) (see QpSettings).
  kInaccurate = 5,          ///< The final working set was found, but after iterative refinement
                            ///< (and one re-factorisation) the returned point still misses a
                            ///< tolerance of QpSettings; kkt() carries the residuals and the
                            ///< error estimate. x() is the refined point (finite).
};

/// Human-readable name of a status ("optimal", "infeasible", ...).
const char* to_string(QpStatus status);

/// Which kind of constraint a ConstraintId refers to.
enum class ConstraintKind : std::int8_t { kEquality = 0, kInequality = 1, kBound = 2 };
/// Which side of a two-sided constraint is meant.
enum class ConstraintSide : std::int8_t { kLower = -1, kBoth = 0, kUpper = 1 };

/// One constraint row: kind, row (or variable) index, side.
struct ConstraintId {
  ConstraintKind kind;
  int index;
  ConstraintSide side;
};

/// Solver settings. feasibility_tol is absolute, in the units of the problem data; the
/// stationarity and dual tolerances are relative to s = max(1, ||f||inf, ||H x||inf), and
/// accuracy_tol to max(1, ||x||inf). kOptimal promises all four (see docs/qp.md).
struct QpSettings {
  int max_iterations = 1000;      ///< Active-set changes (adds + drops) allowed per solve.
  double feasibility_tol = 1e-9;  ///< Accepted constraint violation (every row, bound, equality).
  /// Accepted ||H x + f + A_eq' y + A' z + z_box||inf, relative to s.
  double stationarity_tol = 1e-9;
  /// Accepted multiplier of the wrong sign (GI form, per unit normal as given), relative to s.
  double dual_tol = 1e-9;
  /// Accepted estimated forward error of x, ||x - x_exact||inf / max(1, ||x||inf): either the
  /// bound ||H^-1|| * stationarity residual (no refinement needed) or the size of the last
  /// iterative-refinement correction (residuals in extended precision).
  double accuracy_tol = 1e-7;
  int max_refinement_steps = 4;   ///< Refinement steps per factorisation (two factorisations).
  double regularization = 0.0;    ///< Added to H's diagonal (for semi-definite H).
  double infinity = 1e20;         ///< l, lb <= -infinity and u, ub >= +infinity count as absent.
  bool warm_start = true;         ///< Start solve() from the previous active set when sizes match.
};

/// KKT residuals of the returned point, infinity norms.
struct KktResiduals {
  double stationarity = 0.0;      ///< ||H x + f + A_eq' y + A' z + z_box||
  double primal = 0.0;            ///< largest constraint violation
  double dual = 0.0;              ///< largest multiplier of the wrong sign
  double complementarity = 0.0;   ///< largest |z_i| * distance of row i from its active side
  /// Estimated forward error of x relative to max(1, ||x||inf) (see QpSettings::accuracy_tol).
  double error_estimate = 0.0;
  int refinement_steps = 0;       ///< iterative-refinement steps spent by the last solve
  bool refactorized = false;      ///< whether the working set was factorised again from scratch
  double proximal_shift = 0.0;    ///< internal relative diagonal shift used by the factorisation
};

/// Dense active-set QP solver with a workspace sized once.
///
/// Method: Goldfarb-Idnani dual active set (see qp_solver.cpp). Degeneracy and anti-cycling:
/// a step in which a working-set member's multiplier is already zero has length zero (x and
/// the multipliers do not move, the member leaves). In exact arithmetic GI cannot cycle (every
/// full step raises the dual objective strictly, and a run of zero steps inside one step 2 is
/// bounded by the working-set size), but rounding and ties can make it revisit working sets.
/// Two rules prevent that: (i) ties in the ratio test (several members reaching zero at the
/// same step length, typically several zero multipliers) drop the constraint with the smallest
/// global index g (equalities, then rows, then bounds), and a rounding-level negative
/// multiplier counts as zero, never as a step backwards; (ii) after more than n consecutive
/// zero-length steps, step 1 uses Bland's rule for the rest of the solve: the violated
/// constraint with the smallest index g enters instead of the most violated one.
/// settings().max_iterations remains the last guard. degenerate_steps() counts the zero steps.
///
/// Usage: `QpSolver s(n_max, n_eq_max, n_in_max); auto st = s.solve(H, f, A_eq, b_eq, A, l, u, lb, ub);`
/// Pass 0-row matrices (and 0-size vectors) for absent constraint blocks, and 0-size lb/ub for no
/// bounds. The results stay in the workspace until the next solve.
class QpSolver {
 public:
  /// Allocate the workspace for problems up to the given sizes.
  /// \param[in] max_n    largest number of variables
  /// \param[in] max_eq   largest number of equality rows
  /// \param[in] max_in   largest number of general inequality rows
  QpSolver(int max_n, int max_eq, int max_in);

  /// Solve the QP above. Sizes are taken from the arguments and must not exceed the maxima.
  /// \param[in] H     n x n, symmetric positive definite; only its upper triangle is read, so a
  ///                  row-major (C-order) H may be passed as its transpose without a copy
  /// \param[in] f     n
  /// \param[in] A_eq  n_eq x n
  /// \param[in] b_eq  n_eq
  /// \param[in] A     n_in x n
  /// \param[in] l     n_in, lower sides (-inf allowed)
  /// \param[in] u     n_in, upper sides (+inf allowed)
  /// \param[in] lb    n or 0, variable lower bounds
  /// \param[in] ub    n or 0, variable upper bounds
  /// \return the status; results in x(), y_eq(), z_in(), z_box().
  QpStatus solve(const Eigen::Ref<const Mat>& H, const Eigen::Ref<const Vec>& f,
                 const Eigen::Ref<const Mat>& A_eq, const Eigen::Ref<const Vec>& b_eq,
                 const Eigen::Ref<const Mat>& A, const Eigen::Ref<const Vec>& l,
                 const Eigen::Ref<const Vec>& u, const Eigen::Ref<const Vec>& lb,
                 const Eigen::Ref<const Vec>& ub);

  /// Forget the previous active set: the next solve() starts cold.
  void reset_warm_start();
  /// Forget everything kept between solves (the active set and the cached factorisation of
  /// H): the next solve() is truly cold, as the first one after construction.
  void reset();

  QpSettings& settings() { return settings_; }
  const QpSettings& settings() const { return settings_; }

  /// Primal solution (size n of the last solve).
  Eigen::Ref<const Vec> x() const;
  /// Equality multipliers (n_eq).
  Eigen::Ref<const Vec> y_eq() const;
  /// Inequality-row multipliers (n_in), signed as in the file comment.
  Eigen::Ref<const Vec> z_in() const;
  /// Bound multipliers (n, zero when no bounds were given), signed as in the file comment.
  Eigen::Ref<const Vec> z_box() const;
  /// Active set of the rows (n_in): -1 lower side active, +1 upper side, 0 inactive (2 for l = u).
  Eigen::Ref<const Eigen::VectorXi> active_in() const;
  /// Active set of the bounds (n), same encoding.
  Eigen::Ref<const Eigen::VectorXi> active_box() const;

  /// Status, iterations and residuals of the last solve.
  QpStatus status() const { return status_; }
  int iterations() const { return iterations_; }
  /// Zero-length steps of the last solve (degenerate: a member with zero multiplier dropped
  /// without moving); see the anti-cycling rule in the class comment.
  int degenerate_steps() const { return degenerate_steps_; }
  const KktResiduals& kkt() const { return kkt_; }

  /// After kInfeasible: the constraints that conflict (a subset whose joint satisfaction is
  /// impossible, e.g. the rows of the dual ray). Empty otherwise. Valid until the next solve.
  const ConstraintId* conflicting() const;
  int num_conflicting() const;

  /// After kInfeasible: a Farkas certificate for conflicting(), one weight per entry.
  ///
  /// Write each conflicting constraint as n_k' x >= c_k: side kLower of a row or bound is
  /// a' x >= l (n = a, c = l), side kUpper is -a' x >= -u (n = -a, c = -u), and side kBoth
  /// (an equality, an l = u row or an lb = ub bound) is a' x = b (n = a, c = b). Then
  ///   sum_k lambda_k n_k = 0,   sum_k lambda_k c_k > 0,   lambda_k >= 0 unless side kBoth,
  /// which proves that no x satisfies them all (for such x, 0 = sum lambda_k n_k' x >= sum
  /// lambda_k c_k > 0). Normalised so that max |lambda_k| = 1. Size num_conflicting().
  Eigen::Ref<const Vec> infeasibility_certificate() const;

  /// Set the active set the next solve() starts from (warm start), overriding the one kept
  /// from the previous solve. Encoding as active_in()/active_box(): -1 lower side, +1 upper
  /// side, 0 inactive (2, l = u, is accepted and ignored: such rows are always active).
  /// The guess may be wrong (rows that are not active at the optimum, dependent rows, rows
  /// that are now absent): solve() drops or skips what does not fit and still reaches the
  /// optimum. Used only if settings().warm_start and the next problem has n_in rows and,
  /// with bounds, n variables. Not a real-time call only in that it checks its arguments.
  /// \param[in] active_in   n_in entries in {-1, 0, 1, 2}
  /// \param[in] active_box  n entries in {-1, 0, 1, 2}, or empty for no bounds
  /// \throws std::invalid_argument if a size exceeds the maxima or an entry is out of range.
  void set_warm_start(const Eigen::Ref<const Eigen::VectorXi>& active_in,
                      const Eigen::Ref<const Eigen::VectorXi>& active_box);

  /// solve() with the constraint matrices in row-major storage (what a C-order numpy array
  /// maps to without a copy). Same problem, semantics and results as solve(); H is read
  /// through its lower triangle, so its storage order does not matter (it is symmetric).
  QpStatus solve_row_major(const Eigen::Ref<const Mat>& H, const Eigen::Ref<const Vec>& f,
                           const Eigen::Ref<const RowMat>& A_eq,
                           const Eigen::Ref<const Vec>& b_eq, const Eigen::Ref<const RowMat>& A,
                           const Eigen::Ref<const Vec>& l, const Eigen::Ref<const Vec>& u,
                           const Eigen::Ref<const Vec>& lb, const Eigen::Ref<const Vec>& ub);

  /// Sizes of the last solve.
  int n() const { return n_; }
  int n_eq() const { return n_eq_; }
  int n_in() const { return n_in_; }
  /// Maxima given to the constructor.
  int max_n() const { return max_n_; }
  int max_eq() const { return max_eq_; }
  int max_in() const { return max_in_; }
  /// Number of constraints in the final working set (equalities included).
  int num_active() const { return q_; }

 private:
  template <class MatA>
  QpStatus solve_impl(const Eigen::Ref<const Mat>& H, const Eigen::Ref<const Vec>& f,
                      const MatA& A_eq, const Eigen::Ref<const Vec>& b_eq, const MatA& A,
                      const Eigen::Ref<const Vec>& l, const Eigen::Ref<const Vec>& u,
                      const Eigen::Ref<const Vec>& lb, const Eigen::Ref<const Vec>& ub);
  template <class MatA>
  struct Problem;
  template <class MatA>
  bool validate(const Problem<MatA>& p) const;
  /// Cholesky of H + reg I, L and U = L' (cached while H is bit-identical; J0 = L^-T only on
  /// demand, ensure_j0()): kOptimal on success, kInvalidInput for NaN/Inf in H,
  /// kNotPositiveDefinite.
  QpStatus factorize(const Eigen::Ref<const Mat>& H);
  /// Form J0 = U^-1 explicitly (and hinv_est_) for the cached factorisation, once.
  void ensure_j0();
  /// Upper bound of ||H^-1||_2 for verify()'s fast path (computed once per factorisation).
  double hinv_bound();
  /// v <- J0 v (back substitution with U unless J0 is formed), v of size n.
  void j0_times(double* v) const;
  /// v <- J0' v (forward substitution with U' from row `first` on, v(0:first) being zero).
  void j0t_times(double* v, int first) const;
  template <class MatA>
  void normal_times_j(const Problem<MatA>& p, int g, int sign);
  double make_reflector(bool keep);
  void apply_reflector_to_j(int k, bool kept);
  void ensure_j();
  void add_to_factorization();
  void drop_from_factorization(int k);
  template <class MatA>
  void solve_working_set(const Problem<MatA>& p, int q);
  template <class MatA>
  void finish(const Problem<MatA>& p);
  template <class MatA>
  void report_conflict(const Problem<MatA>& p, int g, int sign, double violation);
  void clear_results();
  template <class MatA>
  void put_multipliers(const Problem<MatA>& p);
  template <class MatA>
  void compute_kkt(const Problem<MatA>& p);
  template <class MatA>
  int verify(const Problem<MatA>& p, int resumes);
  template <class MatA>
  double refinement_step(const Problem<MatA>& p);
  template <class MatA>
  double working_set_error_bound(const Problem<MatA>& p, double r_x, const Eigen::Ref<const Vec>& rc_solved) const;
  template <class MatA>
  double active_residual_solve(const Problem<MatA>& p);
  template <class MatA>
  void refactorize_working_set(const Problem<MatA>& p);
  ConstraintId id_of(int g, int sign, bool eq_type) const;

  QpSettings settings_;
  QpStatus status_ = QpStatus::kOptimal;
  int iterations_ = 0;
  int degenerate_steps_ = 0;
  KktResiduals kkt_;

  // sizes
  int max_n_ = 0, max_eq_ = 0, max_in_ = 0, max_c_ = 0;
  int n_ = 0, n_eq_ = 0, n_in_ = 0;
  bool has_box_ = false;
  bool eq_rows_ = false;  ///< some row of this solve may have l = u (vectorised test; conservative)
  bool eq_box_ = false;   ///< some bound of this solve may have lb = ub

  // factorisation (Goldfarb-Idnani): H = L L', J = L^-T Q, J' N = [R; 0], N = active normals
  Mat chol_;      ///< max_n x max_n: U = L' in the upper triangle, L in the lower one (last H)
  Mat j0_;        ///< max_n x max_n: U^-1 = L^-T of the last H, when j0_valid_ (ensure_j0())
  Vec inv_diag_;  ///< max_n: 1 / U(i, i) of the cached factorisation
  mutable Vec tmp2_;  ///< max_n: scratch of j0_times / j0t_times, hinv_bound() and active_residual_solve() (R^-T r_c, read by working_set_error_bound())
  bool j0_valid_ = false;  ///< j0_ (and hinv_est_) belong to the cached factorisation
  Mat j_;         ///< max_n x max_n: J, updated on every add and drop
  Mat r_;         ///< max_n x max_n: R, upper triangular, q_ x q_ in use
  Mat h_cache_;   ///< max_n x max_n: copy of an H; that of chol_ / j0_ only while cache_valid_
  Mat hh_;        ///< max_n x max_n: column k (rows 0..n-k-1) = Householder vector of member k
  Vec hh_beta_;   ///< max_n: 2 / v'v of member k's reflection (0: none)
  bool j_lazy_ = false;  ///< j_ not yet formed: J = J0 P_0 ... P_{q-1} (see ensure_j())
  Mat mcand_;     ///< max_n x max_c: M = J0' N of the initial working-set candidates
  Eigen::VectorXi cand_g_, cand_sign_;  ///< max_c: candidates of the initial working set
  Vec cand_tmp_;  ///< max_c: v' M2 in the blocked QR
  double reg_cache_ = 0.0;
  int n_cache_ = -1;
  bool cache_valid_ = false;  ///< h_cache_ holds the H that chol_ belongs to
  unsigned h_miss_run_ = 0;  ///< solves in a row whose H differed from h_cache_
  unsigned h_probe_ = 0;     ///< solves after such a run; every kCacheMissRun-th keeps a copy (factorize())
  double hinv_bound_ = -1.0;  ///< hinv_bound() of the cached factorisation (< 0: not yet)
  double hinv_est_ = 0.0;  ///< ||J0||_F^2 >= ||(H + shift)^-1||_2 of the cached factorisation
  /// Whether the last verify() passed its fast path; if not, the next ones with J not formed
  /// skip it (refine at once) except every 16th, which tries it again (with J formed: always tried)
  bool fast_path_last_ = true;
  unsigned fast_path_skips_ = 0;
  double prox_shift_ = 0.0;  ///< relative diagonal shift of the cached factorisation (0: none)

  // verification and iterative refinement (residuals in long double)
  Eigen::Matrix<long double, Eigen::Dynamic, 1> acc_ld_;  ///< max_n
  Vec ref_rx_, ref_rc_, ref_t_, ref_y_;  ///< max_n each
  double stat_scale_ = 1.0;
  bool kkt_ready_ = false;  ///< kkt_ and the multipliers belong to the current x, u

  // working set: q_ constraints, global index g (equalities, then rows, then bounds),
  // orientation sign (+1: n = a, constraint a'x >= l or an equality; -1: n = -a, -a'x >= -u)
  int q_ = 0;
  Eigen::VectorXi ws_g_;     ///< max_n
  Eigen::VectorXi ws_sign_;  ///< max_n
  Eigen::VectorXi ws_eq_;    ///< max_n: 1 for equality-type members (free-sign multiplier)
  Vec ws_u_;                 ///< max_n: multipliers u >= 0 (for n'x >= c), free for equalities
  Eigen::VectorXi in_ws_;    ///< max_c: position + 1 in the working set, 0 if not in it

  // vectors (max_n unless noted)
  Vec x0_, x_, d_, z_, rvec_, w_, tmp_;
  Vec ax_;         ///< max_in: A x
  bool ax_fresh_ = false;  ///< ax_ belongs to the current x_
  /// step 1's largest violation over every side of every row and bound (absent sides too) at
  /// the x of ax_; > 0 also when unknown (compute_kkt() skips its primal passes when <= 0)
  double vmax_ = 1.0;
  /// x_ moved: A x and step 1's violation no longer belong to it (the two are dropped together)
  void x_moved() {
    ax_fresh_ = false;
    vmax_ = std::numeric_limits<double>::infinity();
  }
  Vec aeqx_;       ///< max_eq: A_eq x (KKT residuals)
  Vec row_inv_norm_;  ///< max_in: 1 / ||a_i|| (0 for zero rows)
  Vec y_eq_, z_in_, z_box_;
  Eigen::VectorXi active_in_, active_box_;
  /// y_eq_, z_in_, z_box_, active_in_, active_box_ are all zero in their heads of sizes
  /// zero_eq_, zero_in_, zero_n_ (put_multipliers() then skips zeroing them)
  bool results_zero_ = false;
  int zero_n_ = -1, zero_eq_ = -1, zero_in_ = -1;
  Vec b_ws_;       ///< max_n: right-hand sides c of the working set

  // candidate constraint of an interrupted step (reported with its multiplier on kMaxIterations)
  int pending_g_ = -1, pending_sign_ = 0;
  double pending_u_ = 0.0;

  // dependent equality-type constraints skipped during the equality phase
  Eigen::VectorXi dep_g_;  ///< max_c
  int num_dep_ = 0;

  // infeasibility report
  std::vector<ConstraintId> conflicting_;
  Vec certificate_;
  int num_conflicting_ = 0;

  // warm start: the working set (inequality rows and bounds) to start from, as (kind, index, sign)
  Eigen::VectorXi warm_kind_, warm_index_, warm_sign_;  ///< max_in + max_n
  int num_warm_ = 0, warm_n_ = -1, warm_n_in_ = -1;
  bool warm_valid_ = false;
};

}  // namespace runsim::qp
