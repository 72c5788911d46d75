"""runsim._core.qp.QpSolver through the binding: cross-checks against reference solvers (daqp,
quadprog, proxsuite, skipped when not installed), KKT certificates computed here, the binding's
contract (no-copy inputs, read-only views, status enum, conflicting rows, GIL flag), the
accuracy guarantee of OPTIMAL on ill-conditioned problems (docs/qp.md), the closed-loop footstep
data of the benchmark, and the benchmark's quick mode. The benchmark is a standalone script
(benchmarks/python/bench_qp.py), loaded here from the repository by path."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from runsim import _core

_BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "python" / "bench_qp.py"
_spec = importlib.util.spec_from_file_location("bench_qp", _BENCH)
assert _spec is not None and _spec.loader is not None
bq = importlib.util.module_from_spec(_spec)
sys.modules["bench_qp"] = bq  # dataclasses resolve their module by name
_spec.loader.exec_module(bq)

# scaled KKT tolerance demanded by the issue (1e-8), scaling as in bench_qp.kkt
KKT_TOL = 1e-8
# agreement of x between two exact active-set solutions of a strictly convex QP: the optimum is
# unique; 1e-7 relative allows cond(H) ~1e4-1e8 (footstep weights 1e4 vs 1e-2) times rounding
X_TOL = 1e-7


def _solve(p: bq.Qp, s: _core.qp.QpSolver | None = None) -> _core.qp.QpSolver:
    s = s or _core.qp.QpSolver(p.n, max(p.b_eq.size, 1), max(p.l.size, 1))
    st = s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub)
    assert st == _core.qp.QpStatus.OPTIMAL, st
    return s


def _kkt(p: bq.Qp, s: _core.qp.QpSolver) -> float:
    zb = s.z_box if p.lb.size else np.zeros(p.n)
    return max(bq.kkt(p, s.x, s.y_eq, s.z_in, zb).values())


def _random_problem(rng: np.random.Generator, n: int, n_eq: int, n_in: int) -> bq.Qp:
    """A random feasible QP: constraints built around a random interior point x0."""
    M = rng.standard_normal((n, n))
    H = M @ M.T + n * np.eye(n)
    x0 = rng.standard_normal(n)
    A_eq = rng.standard_normal((n_eq, n))
    A = rng.standard_normal((n_in, n))
    ax = A @ x0
    l = ax - rng.uniform(0.1, 1.0, n_in)
    u = ax + rng.uniform(0.1, 1.0, n_in)
    l[::3] = -np.inf
    return bq.Qp(H, 10 * rng.standard_normal(n), A_eq, A_eq @ x0, A, l, u, x0 - 1.0, x0 + 1.0)


def _families(quick: bool = True, planner: bool = True) -> list[bq.Qp]:
    """Every 5th problem of the benchmark's quick families (without the ill-conditioned
    generated ones, which have their own test); planner: include the closed-loop footstep QPs."""
    fams = bq.families(quick, closed_loop=False)
    return [p for name, fam in fams.items() if "cond" not in name and (planner or "planner" not in name)
            for seq in fam for p in seq[::5]]


def _ref_solve(ref: str, p: bq.Qp) -> tuple[bool, np.ndarray]:
    """(success, x) of a reference solver on p."""
    if ref == "daqp":
        import daqp

        A, bu, bl, sense = bq._daqp_data(p)
        x, _, flag, _ = daqp.solve(np.ascontiguousarray(p.H), p.f, A, bu, bl, sense, primal_tol=1e-9)
        return flag == 1, np.asarray(x)
    if ref == "quadprog":
        import quadprog

        cols, b = [p.A_eq.T], [p.b_eq]
        il, iu = np.flatnonzero(np.isfinite(p.l)), np.flatnonzero(np.isfinite(p.u))
        cols += [p.A[il].T, -p.A[iu].T]
        b += [p.l[il], -p.u[iu]]
        if p.lb.size:
            jl, ju = np.flatnonzero(np.isfinite(p.lb)), np.flatnonzero(np.isfinite(p.ub))
            eye = np.eye(p.n)
            cols += [eye[:, jl], -eye[:, ju]]
            b += [p.lb[jl], -p.ub[ju]]
        try:
            x = quadprog.solve_qp(p.H, -p.f, np.ascontiguousarray(np.hstack(cols)), np.concatenate(b), p.b_eq.size)[0]
            return True, np.asarray(x)
        except ValueError:
            return False, np.zeros(p.n)
    import proxsuite

    qp = proxsuite.proxqp.dense.QP(p.n, p.b_eq.size, p.l.size, bool(p.lb.size))
    qp.settings.eps_abs, qp.settings.eps_rel, qp.settings.verbose = 1e-9, 0.0, False
    clip = lambda v: np.clip(v, -1e20, 1e20)  # noqa: E731
    kw = {"H": p.H, "g": p.f, "A": p.A_eq, "b": p.b_eq, "C": p.A, "l": clip(p.l), "u": clip(p.u)}
    if p.lb.size:
        kw.update(l_box=clip(p.lb), u_box=clip(p.ub))
    qp.init(**kw)
    qp.solve()
    return qp.results.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED, np.asarray(qp.results.x).copy()


def test_hand_solved_and_views() -> None:
    s = _core.qp.QpSolver(2, 0, 1)
    H = np.eye(2)
    f = -np.ones(2)
    A = np.array([[1.0, 1.0]])
    st = s.solve(H, f, A=A, l=np.array([-np.inf]), u=np.array([1.0]))
    assert st == _core.qp.QpStatus.OPTIMAL
    np.testing.assert_allclose(s.x, [0.5, 0.5], atol=1e-14)
    np.testing.assert_allclose(s.z_in, [0.5], atol=1e-14)
    assert s.active_in.tolist() == [1]
    # outputs are read-only views into the workspace: no copy, overwritten by the next solve
    x = s.x
    assert not x.flags.writeable
    assert np.shares_memory(x, s.x)
    s.solve(H, -2 * f, A=A, l=np.array([-np.inf]), u=np.array([1.0]))
    np.testing.assert_allclose(x, [-2.0, -2.0], atol=1e-14)  # x = -f, the row is inactive
    assert _core.qp.qp_status_name(_core.qp.QpStatus.INFEASIBLE) == "infeasible"


def test_binding_contract() -> None:
    assert _core.qp.QpSolver.RELEASES_GIL is True
    assert {"OPTIMAL", "INFEASIBLE", "MAX_ITERATIONS", "INVALID_INPUT", "NOT_POSITIVE_DEFINITE"} <= set(
        _core.qp.QpStatus.__members__
    )
    with pytest.raises(ValueError, match="max_n"):
        _core.qp.QpSolver(0, 0, 0)
    s = _core.qp.QpSolver(3, 0, 0)
    with pytest.raises(ValueError, match="active_in"):
        s.set_warm_start(np.zeros(5, dtype=np.int32), np.zeros(0, dtype=np.int32))
    # invalid data is a status, not an exception, and x stays finite
    H = np.eye(3)
    H[0, 1] = np.nan
    assert s.solve(H, np.ones(3)) == _core.qp.QpStatus.INVALID_INPUT
    assert np.all(np.isfinite(s.x))
    assert s.solve(-np.eye(3), np.ones(3)) == _core.qp.QpStatus.NOT_POSITIVE_DEFINITE
    s.settings.regularization = 1.0
    assert s.solve(np.zeros((3, 3)), np.ones(3)) == _core.qp.QpStatus.OPTIMAL
    np.testing.assert_allclose(s.x, -np.ones(3), atol=1e-14)


def test_no_copy_inputs_match_converted_inputs() -> None:
    """C-order float64 (no copy) and Fortran-order / float32 inputs (converted) give one answer."""
    rng = np.random.default_rng(1)
    p = _random_problem(rng, 20, 4, 30)
    s1 = _solve(p)
    s2 = _core.qp.QpSolver(20, 4, 30)
    st = s2.solve(np.asfortranarray(p.H), p.f, np.asfortranarray(p.A_eq), p.b_eq, np.asfortranarray(p.A), p.l, p.u, p.lb, p.ub)
    assert st == _core.qp.QpStatus.OPTIMAL
    np.testing.assert_allclose(s1.x, s2.x, atol=1e-12)
    # the empty call with the same arguments exists for overhead measurement
    assert _core.qp.QpSolver.overhead_probe(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub) == 40


def test_kkt_on_random_and_family_problems() -> None:
    rng = np.random.default_rng(2)
    probs = [_random_problem(rng, int(rng.integers(10, 49)), int(rng.integers(0, 10)), int(rng.integers(0, 90))) for _ in range(300)]
    probs += _families()
    worst = 0.0
    for p in probs:
        s = _solve(p)
        r = _kkt(p, s)
        worst = max(worst, r)
        assert r <= KKT_TOL, f"scaled KKT residual {r:.2e} > {KKT_TOL:.0e}"
    assert worst <= KKT_TOL


@pytest.mark.parametrize("ref", ["daqp", "quadprog", "proxsuite"])
def test_matches_reference_solvers(ref: str) -> None:
    pytest.importorskip(ref)
    rng = np.random.default_rng(3)
    # ProxQP at eps_abs 1e-9 does not converge on one planner footstep QP of the push run
    # (cond(H) ~1e8): the planner's QPs are compared with DAQP and quadprog only
    probs = [_random_problem(rng, 30, 5, 60) for _ in range(40)] + _families(planner=ref != "proxsuite")
    # proxsuite is an ADMM-type interior method stopped at eps_abs 1e-9: looser agreement
    tol = 1e-5 if ref == "proxsuite" else X_TOL
    for p in probs:
        s = _solve(p)
        ok, x = _ref_solve(ref, p)
        assert ok
        err = np.abs(s.x - x).max() / max(1.0, np.abs(x).max())
        assert err <= tol, f"{ref}: |x - x_ref| {err:.2e} > {tol:.0e}"


def test_infeasible_names_conflicting_rows() -> None:
    # x0 + x1 >= 3 with x0 <= 1 and x1 <= 1 (bounds), plus an unrelated satisfiable row
    s = _core.qp.QpSolver(3, 0, 2)
    A = np.array([[1.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    st = s.solve(np.eye(3), np.zeros(3), A=A, l=np.array([3.0, -1.0]), u=np.array([np.inf, 1.0]),
                 lb=np.full(3, -np.inf), ub=np.array([1.0, 1.0, np.inf]))
    assert st == _core.qp.QpStatus.INFEASIBLE
    got = {(c.kind, c.index, c.side) for c in s.conflicting()}
    K, S = _core.qp.ConstraintKind, _core.qp.ConstraintSide
    assert got == {(K.INEQUALITY, 0, S.LOWER), (K.BOUND, 0, S.UPPER), (K.BOUND, 1, S.UPPER)}
    lam = np.asarray(s.infeasibility_certificate)
    assert lam.shape == (3,) and np.all(lam >= 0)
    assert np.all(np.isfinite(s.x))


def test_infeasible_agrees_with_reference() -> None:
    pytest.importorskip("quadprog")
    rng = np.random.default_rng(4)
    for _ in range(30):
        p = _random_problem(rng, 15, 2, 20)
        a = rng.standard_normal(15)
        c = a @ np.linalg.lstsq(p.A_eq, p.b_eq, rcond=None)[0]
        # a'x >= c + 10 and a'x <= c - 10: infeasible
        p.A = np.vstack([p.A, a, a])
        p.l = np.concatenate([p.l, [c + 10, -np.inf]])
        p.u = np.concatenate([p.u, [np.inf, c - 10]])
        s = _core.qp.QpSolver(15, 2, 22)
        assert s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub) == _core.qp.QpStatus.INFEASIBLE
        assert len(s.conflicting()) >= 2
        ok, _ = _ref_solve("quadprog", p)
        assert not ok  # quadprog agrees: no solution


def test_warm_start_from_wrong_active_set() -> None:
    rng = np.random.default_rng(5)
    for _ in range(50):
        p = _random_problem(rng, 25, 3, 40)
        ref = _solve(p).x.copy()
        s = _core.qp.QpSolver(25, 3, 40)
        s.set_warm_start(rng.integers(-1, 2, 40).astype(np.int32), rng.integers(-1, 2, 25).astype(np.int32))
        _solve(p, s)
        np.testing.assert_allclose(s.x, ref, atol=1e-9 * max(1.0, np.abs(ref).max()))
        # the same problem again, warm: no iterations
        _solve(p, s)
        assert s.iterations == 0


def test_bench_quick_runs(tmp_path) -> None:
    """The benchmark's quick mode (no MuJoCo capture): every runner solves every problem, ours
    to the KKT tolerance, and ours agrees with DAQP's cold solve."""
    res = bq.run(tmp_path, quick=True, closed_loop=False)
    assert (tmp_path / "bench_qp.json").exists() and (tmp_path / "bench_qp.md").exists()
    assert any(name.startswith("footstep (planner)") for name in res["families"]), "benchmarks/data/footstep_qp.npz"
    for fam, fr in res["families"].items():
        assert fr["failures"]["ours warm"] == 0 and fr["failures"]["ours cold"] == 0, (fam, fr["failures"])
        assert fr["ours_worst_scaled_kkt"] <= KKT_TOL, (fam, fr["ours_worst_scaled_kkt"])
        assert fr["x_disagree_1e-5"] == 0, fam
        if fr["worst_error_vs_known_x"]:  # the ill-conditioned families: ours is right (DAQP need not be)
            assert fr["worst_error_vs_known_x"]["ours warm"] <= 1e-4, (fam, fr["worst_error_vs_known_x"])
            assert fr["worst_error_vs_known_x"]["ours cold"] <= 1e-4, (fam, fr["worst_error_vs_known_x"])
        assert set(fr["ratios"]) >= {"warm_internal", "cold_internal"}


def test_planner_footstep_data_is_the_planners_qp() -> None:
    """benchmarks/data/footstep_qp.npz holds the planner's condensed footstep QPs (10 variables,
    >= 100 consecutive ticks per run) and each is solved to the KKT tolerance. (That our solution
    on the stored data equals the planner's own, which the dump records, was checked when the
    file was made: 7.6e-10 at most; the .npz does not keep the planner's solution.)"""
    seqs = bq.load_footstep()
    assert seqs, "benchmarks/data/footstep_qp.npz missing"
    for name, seq in seqs.items():
        assert len(seq) >= 100, name
        s = _core.qp.QpSolver(seq[0].n, 2, max(p.A.shape[0] for p in seq))
        for p in seq:
            assert p.n == 10
            assert s.solve(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub) == _core.qp.QpStatus.OPTIMAL
            zb = s.z_box if p.lb.size else np.zeros(p.n)
            assert max(bq.kkt(p, s.x, s.y_eq, s.z_in, zb).values()) <= KKT_TOL


def _exact_x(p: bq.Qp, act: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Optimum of p for the known active rows act (right-hand sides rhs): the KKT system solved
    in double and refined 6 times with long-double residuals."""
    n, N = p.n, p.A[act]
    m = act.size
    K = np.block([[p.H, N.T], [N, np.zeros((m, m))]])
    r0 = np.concatenate([-p.f, rhs])
    Kl, rl = K.astype(np.longdouble), r0.astype(np.longdouble)
    sol = np.linalg.solve(K, r0).astype(np.longdouble)
    for _ in range(6):
        sol = sol + np.linalg.solve(K, (rl - Kl @ sol).astype(float)).astype(np.longdouble)
    return sol[:n].astype(float)


@pytest.mark.parametrize("cond", [1e10, 1e12])
def test_no_wrong_optimal_on_ill_conditioned_problems(cond: float) -> None:
    """The issue's family: 36 variables, 72 rows, dense H with eigenvalues in [1/cond, 1]
    (before verification ~34 % of cond 1e10 problems came back OPTIMAL and wrong). Every
    OPTIMAL: violation <= 1e-6 and |x - x_exact| <= 1e-6 max(1, |x_exact|); every INACCURATE
    carries residuals (its error estimate or a residual misses a tolerance)."""
    rng = np.random.default_rng(int(np.log10(cond)))
    s = _core.qp.QpSolver(36, 0, 72)
    s.settings.warm_start = False
    n_opt = 0
    for _ in range(150):
        p = bq.known_sequence(cond, int(rng.integers(0, 16)), 1, rng)[0]
        assert p.known is not None
        _, act, rhs = p.known  # the active set known by construction
        xe = _exact_x(p, act, rhs)
        st = s.solve(p.H, p.f, A=p.A, l=p.l, u=p.u)
        if st == _core.qp.QpStatus.OPTIMAL:
            n_opt += 1
            ax = p.A @ s.x
            viol = max(0.0, float((p.l - ax).max()), float((ax - p.u).max()))
            err = float(np.abs(s.x - xe).max()) / max(1.0, float(np.abs(xe).max()))
            assert viol <= 1e-6 and err <= 1e-6, f"wrong OPTIMAL: violation {viol:.1e}, error {err:.1e}"
            assert s.kkt.error_estimate <= s.settings.accuracy_tol
        else:
            assert st == _core.qp.QpStatus.INACCURATE, st
            k = s.kkt
            assert k.refinement_steps > 0 and (k.error_estimate > s.settings.accuracy_tol or k.primal > 0)
    assert n_opt >= 140  # INACCURATE stays rare on these families (0 of 1000 in the C++ test)


def test_inaccurate_status_and_kkt_fields_are_bound() -> None:
    assert _core.qp.qp_status_name(_core.qp.QpStatus.INACCURATE) == "inaccurate"
    rng = np.random.default_rng(12)
    p = bq.known_sequence(1e10, 8, 1, rng)[0]
    s = _core.qp.QpSolver(36, 0, 72)
    s.settings.accuracy_tol = 0.0  # unreachable: refinement runs, re-factorises, then gives up
    assert s.solve(p.H, p.f, A=p.A, l=p.l, u=p.u) == _core.qp.QpStatus.INACCURATE
    k = s.kkt
    assert k.refactorized and k.refinement_steps >= 2 and k.error_estimate > 0.0
    assert np.all(np.isfinite(s.x))
    # reset() forgets the cached factorisation too: the next solve is the same as a fresh solver's
    s.settings.accuracy_tol = 1e-7
    s.reset()
    assert s.solve(p.H, p.f, A=p.A, l=p.l, u=p.u) == _core.qp.QpStatus.OPTIMAL
    fresh = _core.qp.QpSolver(36, 0, 72)
    fresh.solve(p.H, p.f, A=p.A, l=p.l, u=p.u)
    np.testing.assert_array_equal(s.x, fresh.x)
    # a diagonal H of condition 1e14 is solved, not rejected
    H = np.diag(np.logspace(-14, 0, 36))
    assert s.solve(H, np.ones(36)) == _core.qp.QpStatus.OPTIMAL
    np.testing.assert_allclose(s.x, -1.0 / np.diag(H), rtol=1e-12)


def test_solve_releases_the_gil() -> None:
    """A Python thread makes progress while solve() runs in C++ in another thread.

    The worker times the C++ call with solve_timed (ns spent inside C++) between two Python
    clock readings t0 and t1; the main thread keeps appending clock readings (each needs the
    GIL) until the worker is done. Had solve() held the GIL, no main-thread reading could fall
    inside the C++ window, a contiguous interval of length ns within [t0, t1], so the largest
    gap between consecutive readings in [t0, t1] (t0 and t1 included) would be >= ns. A gap
    below ns / 2 (half, a margin for the two clocks' reading points) is an ordering that only a
    released GIL allows. No wall-clock limit is asserted;
    the OS may still deschedule the main thread for a whole solve on a loaded machine, so the
    experiment is repeated up to 5 times and must succeed once (a held GIL fails every time).
    """
    import threading
    import time

    rng = np.random.default_rng(11)
    n, m = 400, 800  # one cold solve: ~130 active-set changes, tens of milliseconds
    M = rng.standard_normal((n, n))
    H = M @ M.T + n * np.eye(n)
    A = rng.standard_normal((m, n))
    f = 50.0 * rng.standard_normal(n)
    l, u = np.full(m, -np.inf), np.ones(m)
    s = _core.qp.QpSolver(n, 0, m)
    s.settings.warm_start = False
    gaps = []
    for _ in range(5):
        out: dict[str, int] = {}
        done = threading.Event()

        def worker() -> None:
            out["t0"] = time.perf_counter_ns()
            st, ns = s.solve_timed(H, f, A=A, l=l, u=u)
            out["t1"] = time.perf_counter_ns()
            out["ns"] = ns
            out["ok"] = int(st == _core.qp.QpStatus.OPTIMAL)
            done.set()

        stamps: list[int] = []
        th = threading.Thread(target=worker)
        th.start()
        while not done.is_set():
            stamps.append(time.perf_counter_ns())
        th.join()
        assert out["ok"] == 1
        inside = sorted([out["t0"], out["t1"]] + [t for t in stamps if out["t0"] < t < out["t1"]])
        max_gap = max(b - a for a, b in zip(inside, inside[1:]))
        gaps.append((max_gap, out["ns"]))
        if max_gap < out["ns"] // 2:
            break
    assert any(g < ns // 2 for g, ns in gaps), f"(largest gap, C++ solve ns) per try: {gaps}"
    print("GIL test (largest gap, C++ solve ns):", gaps)
