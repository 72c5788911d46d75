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

#include "runsim/common/fwd.hpp"

namespace runsim::qp {

/// Outcome of QpSolver::solve().
enum class QpStatus : int {
  kOptimal = 0,             ///< KKT conditions hold within the tolerances; x() is the minimiser.
  kInfeasible = 1,          ///< The constraints conflict; conflicting() names the rows.
  kMaxIterations = 2,       ///< Iteration limit reached; x() is the last iterate (finite).
  kInvalidInput = 3,        ///< NaN/Inf in H, f, A or b, l > u, lb > ub, or sizes above the maxima.
  kNotPositiveDefinite = 4, ///< H (plus settings.regularization * I) is not positive definite.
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

/// Solver settings. All tolerances are absolute, in the units of the problem data.
struct QpSettings {
  int max_iterations = 1000;      ///< Active-set changes allowed per solve.
  double feasibility_tol = 1e-9;  ///< Accepted constraint violation.
  double regularization = 0.0;    ///< Added to H's diagonal (for semi-definite H).
  double infinity = 1e20;         ///< |l|, |u|, |lb|, |ub| >= infinity count as absent.
  bool warm_start = true;         ///< Start solve() from the previous active set when sizes match.
};

/// KKT residuals of the returned point, infinity norms.
struct KktResiduals {
  double stationarity = 0.0;      ///< ||H x + f + A_eq' y + A' z + z_box||
  double primal = 0.0;            ///< largest constraint violation
  double dual = 0.0;              ///< largest multiplier of the wrong sign
  double complementarity = 0.0;   ///< largest |z_i| * distance of row i from its active side
};

/// Dense active-set QP solver with a workspace sized once.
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
  /// \param[in] H     n x n, symmetric positive definite (only used through its factorisation)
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
  const KktResiduals& kkt() const { return kkt_; }

  /// After kInfeasible: the constraints that conflict (a subset whose joint satisfaction is
  /// impossible, e.g. the rows of the dual ray). Empty otherwise. Valid until the next solve.
  const ConstraintId* conflicting() const;
  int num_conflicting() const;

 private:
  QpSettings settings_;
  QpStatus status_ = QpStatus::kOptimal;
  int iterations_ = 0;
  KktResiduals kkt_;
  // workspace members (sized in the constructor) follow: the implementation's choice
};

}  // namespace runsim::qp
