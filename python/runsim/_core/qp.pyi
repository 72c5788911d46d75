"""
Dense active-set QP solver (runsim::qp)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['ConstraintId', 'ConstraintKind', 'ConstraintSide', 'KktResiduals', 'QpSettings', 'QpSolver', 'QpStatus', 'qp_status_name']
class QpStatus:
    """
    Outcome of QpSolver.solve().
    
    Members:
    
      OPTIMAL : KKT conditions hold; x is the minimiser
    
      INFEASIBLE : constraints conflict; see conflicting()
    
      MAX_ITERATIONS : iteration limit reached; x is the last iterate
    
      INVALID_INPUT : NaN/Inf data, l > u, or sizes that do not fit
    
      NOT_POSITIVE_DEFINITE : H + regularization*I is not positive definite
    
      INACCURATE : refinement could not meet the tolerances; kkt carries the residuals and error estimate
    """
    INACCURATE: typing.ClassVar[QpStatus]
    INFEASIBLE: typing.ClassVar[QpStatus]
    INVALID_INPUT: typing.ClassVar[QpStatus]
    MAX_ITERATIONS: typing.ClassVar[QpStatus]
    NOT_POSITIVE_DEFINITE: typing.ClassVar[QpStatus]
    OPTIMAL: typing.ClassVar[QpStatus]
    __members__: typing.ClassVar[dict[str, QpStatus]]
    @typing.overload
    def __eq__(self, other: QpStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: QpStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ConstraintKind:
    """
    Kind of constraint a ConstraintId names.
    
    Members:
    
      EQUALITY
    
      INEQUALITY
    
      BOUND
    """
    BOUND: typing.ClassVar[ConstraintKind]
    EQUALITY: typing.ClassVar[ConstraintKind]
    INEQUALITY: typing.ClassVar[ConstraintKind]
    __members__: typing.ClassVar[dict[str, ConstraintKind]]
    @typing.overload
    def __eq__(self, other: ConstraintKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ConstraintKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ConstraintSide:
    """
    Side of a constraint: LOWER, UPPER, or BOTH (equality).
    
    Members:
    
      LOWER
    
      BOTH
    
      UPPER
    """
    BOTH: typing.ClassVar[ConstraintSide]
    LOWER: typing.ClassVar[ConstraintSide]
    UPPER: typing.ClassVar[ConstraintSide]
    __members__: typing.ClassVar[dict[str, ConstraintSide]]
    @typing.overload
    def __eq__(self, other: ConstraintSide) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ConstraintSide) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ConstraintId:
    """
    One constraint: kind, row (or variable) index, side.
    """
    def __repr__(self) -> str:
        ...
    @property
    def index(self) -> int:
        ...
    @property
    def kind(self) -> ConstraintKind:
        ...
    @property
    def side(self) -> ConstraintSide:
        ...
class QpSettings:
    """
    Solver settings (absolute tolerances, problem units).
    """
    def __init__(self) -> None:
        ...
    @property
    def accuracy_tol(self) -> float:
        """
        accepted estimated forward error of x relative to max(1, ||x||inf)
        """
    @accuracy_tol.setter
    def accuracy_tol(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dual_tol(self) -> float:
        """
        accepted wrong-sign multiplier relative to max(1, ||f||, ||Hx||)
        """
    @dual_tol.setter
    def dual_tol(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feasibility_tol(self) -> float:
        """
        accepted constraint violation (absolute)
        """
    @feasibility_tol.setter
    def feasibility_tol(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def infinity(self) -> float:
        """
        bounds beyond +-infinity count as absent
        """
    @infinity.setter
    def infinity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        active-set changes allowed per solve
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_refinement_steps(self) -> int:
        """
        iterative-refinement steps per factorisation
        """
    @max_refinement_steps.setter
    def max_refinement_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def regularization(self) -> float:
        """
        added to H's diagonal
        """
    @regularization.setter
    def regularization(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stationarity_tol(self) -> float:
        """
        accepted ||Hx + f + A_eq'y + A'z + z_box||inf relative to max(1, ||f||, ||Hx||)
        """
    @stationarity_tol.setter
    def stationarity_tol(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def warm_start(self) -> bool:
        """
        start from the previous active set
        """
    @warm_start.setter
    def warm_start(self, arg0: bool) -> None:
        ...
class KktResiduals:
    """
    KKT residuals of the returned point (infinity norms).
    """
    @property
    def complementarity(self) -> float:
        ...
    @property
    def dual(self) -> float:
        ...
    @property
    def error_estimate(self) -> float:
        """
        estimated forward error of x relative to max(1, ||x||inf)
        """
    @property
    def primal(self) -> float:
        ...
    @property
    def proximal_shift(self) -> float:
        """
        relative diagonal shift the factorisation needed (0: none)
        """
    @property
    def refactorized(self) -> bool:
        ...
    @property
    def refinement_steps(self) -> int:
        ...
    @property
    def stationarity(self) -> float:
        ...
class QpSolver:
    """
    Dense Goldfarb-Idnani active-set QP solver with a workspace sized once.
    """
    RELEASES_GIL: typing.ClassVar[bool] = True
    @staticmethod
    def overhead_probe(H: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], f: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], A_eq: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"] = ..., b_eq: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., A: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"] = ..., l: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., u: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., lb: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., ub: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ...) -> int:
        """
        Takes solve()'s arguments and does nothing: timing it from Python measures the Python-call and argument-conversion overhead of solve().
        """
    def __init__(self, max_n: typing.SupportsInt | typing.SupportsIndex, max_eq: typing.SupportsInt | typing.SupportsIndex, max_in: typing.SupportsInt | typing.SupportsIndex) -> None:
        """
        Allocate for problems up to max_n variables, max_eq equality rows, max_in inequality rows (ValueError if a maximum is out of range).
        """
    def conflicting(self) -> list[ConstraintId]:
        """
        After INFEASIBLE: the list of ConstraintId that conflict (empty otherwise).
        """
    def reset(self) -> None:
        """
        Forget the active set and the cached factorisation of H (next solve is truly cold).
        """
    def reset_warm_start(self) -> None:
        """
        Forget the previous active set (next solve is cold).
        """
    def set_warm_start(self, active_in: typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"], active_box: typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]) -> None:
        """
        Start the next solve from this active set (-1 lower, +1 upper, 0 inactive; int32 arrays of size n_in and n or 0). A wrong guess is corrected by the solve.
        """
    def solve(self, H: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], f: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], A_eq: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"] = ..., b_eq: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., A: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"] = ..., l: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., u: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., lb: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., ub: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ...) -> QpStatus:
        """
        Solve min 1/2 x'Hx + f'x s.t. A_eq x = b_eq, l <= A x <= u, lb <= x <= ub.
        
        H (n, n) symmetric positive definite; f (n,); A_eq (n_eq, n) and b_eq (n_eq,); A (n_in, n),
        l and u (n_in,) with -inf/+inf for absent sides and l = u for equality rows; lb and ub (n,) or
        empty for no bounds. Absent blocks default to empty arrays. C-order float64 matrices and
        float64 vectors are used without copies. Releases the GIL. Returns a QpStatus; results are in
        x, y_eq, z_in, z_box (views, overwritten by the next solve).
        """
    def solve_timed(self, H: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], f: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], A_eq: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"] = ..., b_eq: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., A: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"] = ..., l: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., u: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., lb: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ..., ub: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"] = ...) -> tuple[QpStatus, int]:
        """
        Same as solve(); returns (status, nanoseconds spent inside the C++ solve call). For benchmarks.
        """
    @property
    def active_box(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        """
        bound active set (n,), same encoding
        """
    @property
    def active_in(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        """
        row active set (n_in,): -1 lower, +1 upper, 0 inactive, 2 for l = u
        """
    @property
    def infeasibility_certificate(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Farkas weights, one per conflicting() entry (see the C++ header)
        """
    @property
    def iterations(self) -> int:
        """
        active-set changes of the last solve
        """
    @property
    def kkt(self) -> KktResiduals:
        """
        KKT residuals of the last solve (a copy)
        """
    @property
    def max_eq(self) -> int:
        ...
    @property
    def max_in(self) -> int:
        ...
    @property
    def max_n(self) -> int:
        ...
    @property
    def num_active(self) -> int:
        """
        size of the final working set
        """
    @property
    def settings(self) -> QpSettings:
        """
        The solver's settings (mutable, applied to the next solve).
        """
    @property
    def status(self) -> QpStatus:
        """
        status of the last solve
        """
    @property
    def x(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        primal solution (n,), read-only view
        """
    @property
    def y_eq(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        equality multipliers (n_eq,), read-only view
        """
    @property
    def z_box(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        bound multipliers (n,): > 0 upper bound active, < 0 lower bound
        """
    @property
    def z_in(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        row multipliers (n_in,): > 0 upper side active, < 0 lower side
        """
def qp_status_name(status: QpStatus) -> str:
    """
    Name of a QpStatus, e.g. 'optimal'.
    """
