"""runsim._core.qp.QpSolver through the binding: cross-checks against reference solvers (daqp,
quadprog, proxsuite, skipped when not installed), KKT certificates computed here, the binding's
contract (no-copy inputs, read-only views, status enum, conflicting rows, GIL flag), and the
benchmark's quick mode."""

from __future__ import annotations

import numpy as np
import pytest

from runsim import _core
from runsim import bench_qp as bq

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


def _families(quick: bool = True) -> list[bq.Qp]:
    seqs = bq.sequences(quick)
    return [p for fam in seqs.values() for seq in fam for p in seq[::5]]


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
    cls = {"daqp": bq.Daqp, "quadprog": bq.Quadprog, "proxsuite": bq.ProxQp}[ref]
    rng = np.random.default_rng(3)
    probs = [_random_problem(rng, 30, 5, 60) for _ in range(40)] + _families()
    # proxsuite is an ADMM-type interior method stopped at eps_abs 1e-9: looser agreement
    tol = 1e-5 if ref == "proxsuite" else X_TOL
    for p in probs:
        s = _solve(p)
        ok, x, *_ = cls(p, False).solve(p)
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
        ok, *_ = bq.Quadprog(p, False).solve(p)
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
    res = bq.run(tmp_path, quick=True)
    assert (tmp_path / "bench_qp.json").exists() and (tmp_path / "bench_qp.md").exists()
    for fam, fr in res["families"].items():
        for key, e in fr["solvers"].items():
            if key.startswith("runsim"):
                assert e["failures"] == 0, (fam, key)
                assert e["kkt_max"] <= KKT_TOL, (fam, key, e["kkt_max"])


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
