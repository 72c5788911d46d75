/// \file expose_qp.cpp
/// Thin pybind11 bindings of runsim::qp::QpSolver.
///
/// numpy in: vectors as Eigen::Ref<const Vec> (1-D float64 arrays pass without a copy); the
/// constraint matrices as Eigen::Ref<const RowMat> (C-order float64 arrays pass without a copy)
/// through QpSolver::solve_row_major; H as Eigen::Ref<const RowMat> handed to the solver as its
/// transpose (a column-major view of the same memory: H is symmetric, no copy). Other dtypes or
/// orders are converted by pybind11 (a copy).
/// numpy out: read-only views into the solver's workspace (overwritten by the next solve: call
/// .copy() to keep a result).
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>

#include "runsim/qp/qp_solver.hpp"

namespace py = pybind11;

namespace runsim::bindings {

namespace {
using qp::QpSolver;
using qp::QpStatus;
using RefRow = Eigen::Ref<const RowMat>;
using RefV = Eigen::Ref<const Vec>;

QpStatus solve_rm(QpSolver& s, const RefRow& H, const RefV& f, const RefRow& A_eq, const RefV& b_eq,
                  const RefRow& A, const RefV& l, const RefV& u, const RefV& lb, const RefV& ub) {
  // H' is a column-major view of H's memory and equals H (symmetric)
  const Eigen::Ref<const Mat> Ht = H.transpose();
  return s.solve_row_major(Ht, f, A_eq, b_eq, A, l, u, lb, ub);
}

const char* kSolveDoc = R"doc(Solve min 1/2 x'Hx + f'x s.t. A_eq x = b_eq, l <= A x <= u, lb <= x <= ub.

H (n, n) symmetric positive definite; f (n,); A_eq (n_eq, n) and b_eq (n_eq,); A (n_in, n),
l and u (n_in,) with -inf/+inf for absent sides and l = u for equality rows; lb and ub (n,) or
empty for no bounds. Absent blocks default to empty arrays. C-order float64 matrices and
float64 vectors are used without copies. Releases the GIL. Returns a QpStatus; results are in
x, y_eq, z_in, z_box (views, overwritten by the next solve).)doc";
}  // namespace

void expose_qp(py::module_& parent) {
  py::module_ m = parent.def_submodule("qp", "Dense active-set QP solver (runsim::qp)");
  py::enum_<QpStatus>(m, "QpStatus", "Outcome of QpSolver.solve().")
      .value("OPTIMAL", QpStatus::kOptimal, "KKT conditions hold; x is the minimiser")
      .value("INFEASIBLE", QpStatus::kInfeasible, "constraints conflict; see conflicting()")
      .value("MAX_ITERATIONS", QpStatus::kMaxIterations, "iteration limit reached; x is the last iterate")
      .value("INVALID_INPUT", QpStatus::kInvalidInput, "NaN/Inf data, l > u, or sizes that do not fit")
      .value("NOT_POSITIVE_DEFINITE", QpStatus::kNotPositiveDefinite, "H + regularization*I is not positive definite")
      .value("INACCURATE", QpStatus::kInaccurate,
             "refinement could not meet the tolerances; kkt carries the residuals and error estimate");

  py::enum_<qp::ConstraintKind>(m, "ConstraintKind", "Kind of constraint a ConstraintId names.")
      .value("EQUALITY", qp::ConstraintKind::kEquality)
      .value("INEQUALITY", qp::ConstraintKind::kInequality)
      .value("BOUND", qp::ConstraintKind::kBound);
  py::enum_<qp::ConstraintSide>(m, "ConstraintSide", "Side of a constraint: LOWER, UPPER, or BOTH (equality).")
      .value("LOWER", qp::ConstraintSide::kLower)
      .value("BOTH", qp::ConstraintSide::kBoth)
      .value("UPPER", qp::ConstraintSide::kUpper);

  py::class_<qp::ConstraintId>(m, "ConstraintId", "One constraint: kind, row (or variable) index, side.")
      .def_readonly("kind", &qp::ConstraintId::kind)
      .def_readonly("index", &qp::ConstraintId::index)
      .def_readonly("side", &qp::ConstraintId::side)
      .def("__repr__", [](const qp::ConstraintId& c) {
        return py::str("ConstraintId({}, {}, {})").format(py::cast(c.kind), c.index, py::cast(c.side));
      });

  py::class_<qp::QpSettings>(m, "QpSettings", "Solver settings (absolute tolerances, problem units).")
      .def(py::init<>())
      .def_readwrite("max_iterations", &qp::QpSettings::max_iterations, "active-set changes allowed per solve")
      .def_readwrite("feasibility_tol", &qp::QpSettings::feasibility_tol, "accepted constraint violation (absolute)")
      .def_readwrite("stationarity_tol", &qp::QpSettings::stationarity_tol,
                     "accepted ||Hx + f + A_eq'y + A'z + z_box||inf relative to max(1, ||f||, ||Hx||)")
      .def_readwrite("dual_tol", &qp::QpSettings::dual_tol,
                     "accepted wrong-sign multiplier relative to max(1, ||f||, ||Hx||)")
      .def_readwrite("accuracy_tol", &qp::QpSettings::accuracy_tol,
                     "accepted estimated forward error of x relative to max(1, ||x||inf)")
      .def_readwrite("max_refinement_steps", &qp::QpSettings::max_refinement_steps,
                     "iterative-refinement steps per factorisation")
      .def_readwrite("regularization", &qp::QpSettings::regularization, "added to H's diagonal")
      .def_readwrite("infinity", &qp::QpSettings::infinity, "bounds beyond +-infinity count as absent")
      .def_readwrite("warm_start", &qp::QpSettings::warm_start, "start from the previous active set");

  py::class_<qp::KktResiduals>(m, "KktResiduals", "KKT residuals of the returned point (infinity norms).")
      .def_readonly("stationarity", &qp::KktResiduals::stationarity)
      .def_readonly("primal", &qp::KktResiduals::primal)
      .def_readonly("dual", &qp::KktResiduals::dual)
      .def_readonly("complementarity", &qp::KktResiduals::complementarity)
      .def_readonly("error_estimate", &qp::KktResiduals::error_estimate,
                    "estimated forward error of x relative to max(1, ||x||inf)")
      .def_readonly("refinement_steps", &qp::KktResiduals::refinement_steps)
      .def_readonly("refactorized", &qp::KktResiduals::refactorized)
      .def_readonly("proximal_shift", &qp::KktResiduals::proximal_shift,
                    "relative diagonal shift the factorisation needed (0: none)");

  const RowMat empty_mat(0, 0);
  const Vec empty_vec(0);
  py::class_<QpSolver> cls(m, "QpSolver",
                           "Dense Goldfarb-Idnani active-set QP solver with a workspace sized once.");
  cls.def(py::init<int, int, int>(), py::arg("max_n"), py::arg("max_eq"), py::arg("max_in"),
          "Allocate for problems up to max_n variables, max_eq equality rows, max_in inequality rows "
          "(ValueError if a maximum is out of range).")
      .def("solve", &solve_rm, kSolveDoc, py::arg("H"), py::arg("f"), py::arg("A_eq") = empty_mat,
           py::arg("b_eq") = empty_vec, py::arg("A") = empty_mat, py::arg("l") = empty_vec,
           py::arg("u") = empty_vec, py::arg("lb") = empty_vec, py::arg("ub") = empty_vec,
           py::call_guard<py::gil_scoped_release>())
      .def(
          "solve_timed",
          [](QpSolver& s, const RefRow& H, const RefV& f, const RefRow& A_eq, const RefV& b_eq,
             const RefRow& A, const RefV& l, const RefV& u, const RefV& lb, const RefV& ub) {
            // steady_clock around the C++ call only: no Python argument conversion inside
            const auto t0 = std::chrono::steady_clock::now();
            const QpStatus st = solve_rm(s, H, f, A_eq, b_eq, A, l, u, lb, ub);
            const auto t1 = std::chrono::steady_clock::now();
            return std::make_pair(st, std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
          },
          "Same as solve(); returns (status, nanoseconds spent inside the C++ solve call). For benchmarks.",
          py::arg("H"), py::arg("f"), py::arg("A_eq") = empty_mat, py::arg("b_eq") = empty_vec,
          py::arg("A") = empty_mat, py::arg("l") = empty_vec, py::arg("u") = empty_vec,
          py::arg("lb") = empty_vec, py::arg("ub") = empty_vec, py::call_guard<py::gil_scoped_release>())
      .def_static(
          "overhead_probe",
          [](const RefRow& H, const RefV& f, const RefRow& A_eq, const RefV& b_eq, const RefRow& A,
             const RefV& l, const RefV& u, const RefV& lb, const RefV& ub) { return H.rows() + f.size(); },
          "Takes solve()'s arguments and does nothing: timing it from Python measures the "
          "Python-call and argument-conversion overhead of solve().",
          py::arg("H"), py::arg("f"), py::arg("A_eq") = empty_mat, py::arg("b_eq") = empty_vec,
          py::arg("A") = empty_mat, py::arg("l") = empty_vec, py::arg("u") = empty_vec,
          py::arg("lb") = empty_vec, py::arg("ub") = empty_vec, py::call_guard<py::gil_scoped_release>())
      .def("reset_warm_start", &QpSolver::reset_warm_start, "Forget the previous active set (next solve is cold).")
      .def("reset", &QpSolver::reset,
           "Forget the active set and the cached factorisation of H (next solve is truly cold).")
      .def("set_warm_start", &QpSolver::set_warm_start, py::arg("active_in"), py::arg("active_box"),
           "Start the next solve from this active set (-1 lower, +1 upper, 0 inactive; int32 arrays "
           "of size n_in and n or 0). A wrong guess is corrected by the solve.")
      .def_property_readonly("settings", py::overload_cast<>(&QpSolver::settings),
                             py::return_value_policy::reference_internal,
                             "The solver's settings (mutable, applied to the next solve).")
      .def_property_readonly("x", &QpSolver::x, py::return_value_policy::reference_internal,
                             "primal solution (n,), read-only view")
      .def_property_readonly("y_eq", &QpSolver::y_eq, py::return_value_policy::reference_internal,
                             "equality multipliers (n_eq,), read-only view")
      .def_property_readonly("z_in", &QpSolver::z_in, py::return_value_policy::reference_internal,
                             "row multipliers (n_in,): > 0 upper side active, < 0 lower side")
      .def_property_readonly("z_box", &QpSolver::z_box, py::return_value_policy::reference_internal,
                             "bound multipliers (n,): > 0 upper bound active, < 0 lower bound")
      .def_property_readonly("active_in", &QpSolver::active_in, py::return_value_policy::reference_internal,
                             "row active set (n_in,): -1 lower, +1 upper, 0 inactive, 2 for l = u")
      .def_property_readonly("active_box", &QpSolver::active_box, py::return_value_policy::reference_internal,
                             "bound active set (n,), same encoding")
      .def_property_readonly("status", &QpSolver::status, "status of the last solve")
      .def_property_readonly("iterations", &QpSolver::iterations, "active-set changes of the last solve")
      .def_property_readonly("kkt", &QpSolver::kkt, "KKT residuals of the last solve (a copy)")
      .def_property_readonly("num_active", &QpSolver::num_active, "size of the final working set")
      .def(
          "conflicting",
          [](const QpSolver& s) {
            return std::vector<qp::ConstraintId>(s.conflicting(), s.conflicting() + s.num_conflicting());
          },
          "After INFEASIBLE: the list of ConstraintId that conflict (empty otherwise).")
      .def_property_readonly("infeasibility_certificate", &QpSolver::infeasibility_certificate,
                             py::return_value_policy::reference_internal,
                             "Farkas weights, one per conflicting() entry (see the C++ header)")
      .def_property_readonly("max_n", &QpSolver::max_n)
      .def_property_readonly("max_eq", &QpSolver::max_eq)
      .def_property_readonly("max_in", &QpSolver::max_in);
  cls.attr("RELEASES_GIL") = true;  // solve, solve_timed and overhead_probe release the GIL
  m.def("qp_status_name", &qp::to_string, py::arg("status"), "Name of a QpStatus, e.g. 'optimal'.");
}

}  // namespace runsim::bindings
