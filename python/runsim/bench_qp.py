"""QP solver benchmark: runsim's QpSolver against DAQP, ProxQP, OSQP and quadprog.

One command: ``python -m runsim.bench_qp [--quick] [--out DIR]`` writes ``bench_qp.json`` and
``bench_qp.md`` into DIR (default ``runs/bench_qp``).

Problem families (the same structure as ``cpp/qp/tests/qp_test_problems.hpp``, which the C++
benchmark uses):

* footstep QP (thesis eq. 4.1 with errata 4.3): 30 variables (10 footstep coordinates, 20
  take-off states), 20 equality rows S_TO = M chi_ft + s0, 85 one-sided rows (per footstep a
  16-edge polygon of the step ellipse around the previous footstep plus the half-plane
  k dy >= W_min), diagonal Hessian (1e4 on footsteps, 1e3 on the final take-off velocities,
  1e-2 regularisation), constant along a sequence;
* WBC QP (thesis eq. 6.16): u = [tau; 8 contact forces], 36 or 48 variables, dense Hessian
  D'D + 1e-3 I from 40 task rows, torque box bounds, 0 <= f_z <= f_max bounds (16), 32
  friction-pyramid rows; H changes every tick.

Each sequence has 200 slowly varying problems (a phase parameter drifts the data). Every solver
sees the same problems, interleaved problem by problem (the solver order rotates per problem).

Timing (nanoseconds, time.perf_counter_ns unless noted):

* runsim: ``QpSolver.solve_timed`` times the C++ call with std::chrono inside the binding, so no
  Python overhead is included; the Python-call overhead of ``solve`` is reported separately
  (``QpSolver.overhead_probe`` takes the same arguments and does nothing).
* DAQP: its own C-level ``setup_time + solve_time`` from ``info`` (DAQP factorises in setup);
  the Python call around it is reported too. Warm: ``dual_start`` = previous multipliers.
* ProxQP (dense backend): ``qp.solve()`` only, after ``init`` (cold) or ``update`` (warm, with
  WARM_START_WITH_PREVIOUS_RESULT); ``update + solve`` is reported as well.
* OSQP: ``solve()`` only, after ``setup`` (cold) or ``update`` (warm, OSQP's warm start on).
* quadprog: the ``solve_qp`` call (stateless: cold only; includes its Python conversion).
* qpSWIFT (the thesis's solver) has no PyPI build; it is listed as not installed.
* ``--baseline PATH``: another build of the extension (an earlier commit of the solver) is loaded
  from PATH and timed as "runsim-base", interleaved with the rest, for before/after comparisons
  in one run. Build it with ``-DCMAKE_CXX_FLAGS=-Drunsim=runsim_base`` so that its C++ types do
  not clash with this build's in pybind11's type registry.

Accuracy settings: DAQP primal/dual tol 1e-9 (its defaults are 1e-6 / 1e-12 ...), ProxQP
eps_abs 1e-9, eps_rel 0, OSQP eps_abs = eps_rel = 1e-9 with polishing, quadprog exact (dual
active set). Every solution's scaled KKT residuals are computed here from the raw data.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

INF = np.inf


# ---------------------------------------------------------------------------------------------
# problems
@dataclass
class Qp:
    """minimise 1/2 x'Hx + f'x s.t. A_eq x = b_eq, l <= A x <= u, lb <= x <= ub (lb/ub may be empty)."""

    H: np.ndarray
    f: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    A: np.ndarray
    l: np.ndarray
    u: np.ndarray
    lb: np.ndarray = field(default_factory=lambda: np.zeros(0))
    ub: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @property
    def n(self) -> int:
        return self.f.size


def footstep_problem(phase: float, noise: np.ndarray, n_steps: int = 5) -> Qp:
    """Footstep-QP-like problem (see the module doc); noise: (2 n_steps,) desired-footstep offsets."""
    nf, n, n_eq, edges = 2 * n_steps, 6 * n_steps, 4 * n_steps, 16
    n_in = n_steps * (edges + 1)
    w = np.full(n, 1e-2)
    w[:nf] = 1e4
    w[0] = w[n_steps] = 1e-2  # first footstep in stance: CoP adaptation, weight ~0
    w[nf + 2 * n_steps - 1] = w[nf + 4 * n_steps - 1] = 1e3  # final take-off velocities
    xd = np.zeros(n)
    i = np.arange(n_steps)
    xd[:n_steps] = 0.3 * (i + 1) + 0.02 * np.sin(2 * np.pi * phase) + noise[:n_steps]
    xd[n_steps:nf] = np.where(i % 2 == 0, -0.15, 0.10) + noise[n_steps:]
    xd[nf + 2 * n_steps - 1] = 1.5
    H = np.diag(w)
    f = -w * xd
    A_eq = np.zeros((n_eq, n))
    b_eq = np.zeros(n_eq)
    for axis in range(2):
        for r in range(2 * n_steps):
            row = axis * 2 * n_steps + r
            for c in range(n_steps):
                A_eq[row, axis * n_steps + c] = -(
                    np.exp(-0.5 * abs(r // 2 - c)) * (2.0 if r % 2 else 0.5)
                    + 0.05 * np.sin(2 * np.pi * phase + r + 3 * c)
                )
            A_eq[row, nf + row] = 1.0
            b_eq[row] = 0.1 * np.cos(r + 2 * np.pi * phase)
    l_max, w_min, w_max = 0.45, 0.10, 0.40
    a, b = l_max, w_max - w_min
    A = np.zeros((n_in, n))
    u = np.zeros(n_in)
    row = 0
    t = 2 * np.pi * np.arange(edges + 1) / edges
    px, py = a * np.cos(t), b * np.sin(t)
    for s in range(n_steps):
        k = -1.0 if s % 2 == 0 else 1.0
        for e in range(edges):
            nx, ny = py[e + 1] - py[e], -(px[e + 1] - px[e])
            rhs = nx * px[e] + ny * py[e] + ny * k * w_min
            A[row, s], A[row, n_steps + s] = nx, ny
            if s > 0:
                A[row, s - 1], A[row, n_steps + s - 1] = -nx, -ny
            else:
                rhs += ny * 0.10  # fixed stance foot at (0, 0.10)
            u[row] = rhs
            row += 1
        A[row, n_steps + s] = -k
        rhs = -w_min
        if s > 0:
            A[row, n_steps + s - 1] = k
        else:
            rhs += -k * 0.10
        u[row] = rhs
        row += 1
    return Qp(H, f, A_eq, b_eq, A, np.full(n_in, -INF), u)


@dataclass
class WbcSeed:
    D0: np.ndarray
    D1: np.ndarray
    ud: np.ndarray


def wbc_seed(n: int, rng: np.random.Generator) -> WbcSeed:
    """Fixed data of one WBC-like sequence (task matrices scaled so ~50 Nm and ~100 N weigh alike)."""
    n_c, n_tau = 8, n - 24
    scale = np.where(np.arange(n) < n_tau, 1 / 50.0, 1 / 100.0)
    D0 = rng.uniform(-1, 1, (40, n)) * scale
    D1 = rng.uniform(-1, 1, (40, n)) * scale
    ud = np.zeros(n)
    ud[:n_tau] = 60.0 * rng.uniform(-1, 1, n_tau)
    for c in range(n_c):
        j = n_tau + 3 * c
        ud[j] = 40.0 * rng.uniform(-1, 1)
        ud[j + 1] = 30.0 * rng.uniform(-1, 1)
        ud[j + 2] = 60.0 + 60.0 * rng.uniform(-1, 1) if c < 4 else -20.0 + 40.0 * rng.uniform(-1, 1)
    return WbcSeed(D0, D1, ud)


def wbc_problem(seed: WbcSeed, phase: float) -> Qp:
    """WBC-QP-like problem (see the module doc)."""
    n = seed.ud.size
    n_c, n_tau = 8, n - 24
    mu, tau_max, f_max = 0.7, 150.0, 1000.0
    D = seed.D0 + 0.05 * np.sin(2 * np.pi * phase) * seed.D1
    u_des = seed.ud.copy()
    for c in range(n_c):
        u_des[n_tau + 3 * c] += 20.0 * np.sin(2 * np.pi * phase + c)
    d = D @ u_des
    H = D.T @ D + 1e-3 * np.eye(n)
    f = -D.T @ d
    A = np.zeros((4 * n_c, n))
    for c in range(n_c):
        fx = n_tau + 3 * c
        for s, sg in enumerate((1.0, -1.0)):
            A[4 * c + 2 * s, fx], A[4 * c + 2 * s, fx + 2] = sg, -mu
            A[4 * c + 2 * s + 1, fx + 1], A[4 * c + 2 * s + 1, fx + 2] = sg, -mu
    lb, ub = np.full(n, -INF), np.full(n, INF)
    lb[:n_tau], ub[:n_tau] = -tau_max, tau_max
    lb[n_tau + 2 :: 3], ub[n_tau + 2 :: 3] = 0.0, f_max
    return Qp(H, f, np.zeros((0, n)), np.zeros(0), A, np.full(4 * n_c, -INF), np.zeros(4 * n_c), lb, ub)


def sequences(quick: bool, seed: int = 7) -> dict[str, list[list[Qp]]]:
    """The benchmark's problem sequences per family (fixed seeds)."""
    rng = np.random.default_rng(seed)
    n_seq, length = (1, 40) if quick else (3, 200)
    out: dict[str, list[list[Qp]]] = {"footstep n=30": [], "wbc n=36": [], "wbc n=48": []}
    for _ in range(n_seq):
        noise = 0.05 * rng.standard_normal(10)
        out["footstep n=30"].append([footstep_problem(t / length, noise) for t in range(length)])
        for n in (36, 48):
            s = wbc_seed(n, rng)
            out[f"wbc n={n}"].append([wbc_problem(s, t / length) for t in range(length)])
    return out


# ---------------------------------------------------------------------------------------------
# accuracy
def kkt(p: Qp, x: np.ndarray, y: np.ndarray, z: np.ndarray, zb: np.ndarray) -> dict[str, float]:
    """Scaled KKT residuals (infinity norms) of (x, y_eq, z_in, z_box), convention H x + f + A'z = 0.

    Stationarity is divided by max(1, ||f||, ||Hx||), primal violations by max(1, |bound|).
    """
    hx = p.H @ x
    scale = max(1.0, np.abs(p.f).max(initial=0), np.abs(hx).max(initial=0))
    g = hx + p.f + p.A_eq.T @ y + p.A.T @ z
    if p.lb.size:
        g = g + zb
    stat = np.abs(g).max() / scale

    def viol(v: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> float:
        with np.errstate(invalid="ignore"):
            a = np.where(np.isfinite(lo), (lo - v) / np.maximum(1, np.abs(lo)), 0.0)
            b = np.where(np.isfinite(hi), (v - hi) / np.maximum(1, np.abs(hi)), 0.0)
        return float(max(a.max(initial=0), b.max(initial=0), 0.0))

    def comp(v: np.ndarray, lo: np.ndarray, hi: np.ndarray, m: np.ndarray) -> float:
        ms = m / scale
        with np.errstate(invalid="ignore"):
            up = np.where(ms > 0, np.where(np.isfinite(hi), ms * np.abs(hi - v), ms), 0.0)
            dn = np.where(ms < 0, np.where(np.isfinite(lo), -ms * np.abs(v - lo), -ms), 0.0)
        return float(max(up.max(initial=0), dn.max(initial=0)))

    primal = max(
        float(np.abs(p.A_eq @ x - p.b_eq).max(initial=0)),
        viol(p.A @ x, p.l, p.u),
        viol(x, p.lb, p.ub) if p.lb.size else 0.0,
    )
    c = max(comp(p.A @ x, p.l, p.u, z), comp(x, p.lb, p.ub, zb) if p.lb.size else 0.0)
    return {"stationarity": float(stat), "primal": primal, "complementarity_dual": c}


# ---------------------------------------------------------------------------------------------
# solvers: each adapter returns (ok, x, y_eq, z_in, z_box, t_ns, t_extra_ns)
Result = tuple[bool, np.ndarray, np.ndarray, np.ndarray, np.ndarray, int, int]


def load_extension(path: str | os.PathLike[str]) -> Any:
    """Import a ``_core`` extension file under a private name (for ``--baseline``)."""
    import importlib.machinery
    import importlib.util

    loader = importlib.machinery.ExtensionFileLoader("_core", str(path))
    spec = importlib.util.spec_from_file_location("_core", str(path), loader=loader)
    if spec is None:
        raise ValueError(f"baseline: cannot load an extension from {path}")
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


class Runsim:
    name = "runsim"

    def __init__(self, p0: Qp, warm: bool, core: Any = None) -> None:
        if core is None:
            from runsim import _core as core

        self._core = core
        _core = core
        self.s = _core.qp.QpSolver(p0.n, max(p0.A_eq.shape[0], 1), max(p0.A.shape[0], 1))
        self.s.settings.warm_start = warm
        self.warm = warm

    def solve(self, p: Qp) -> Result:
        st, ns = self.s.solve_timed(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub)
        s = self.s
        zb = s.z_box.copy() if p.lb.size else np.zeros(p.n)
        return (st == self._core.qp.QpStatus.OPTIMAL, s.x.copy(), s.y_eq.copy(), s.z_in.copy(), zb, ns, s.iterations)


class Daqp:
    name = "daqp"

    def __init__(self, p0: Qp, warm: bool) -> None:
        import daqp

        self.daqp = daqp
        self.warm = warm
        self.lam: np.ndarray | None = None

    def solve(self, p: Qp) -> Result:
        nb = p.n if p.lb.size else 0
        A = np.ascontiguousarray(np.vstack([p.A_eq, p.A]))
        bu = np.concatenate([p.ub if nb else [], p.b_eq, p.u])
        bl = np.concatenate([p.lb if nb else [], p.b_eq, p.l])
        bu = np.where(np.isfinite(bu), bu, 1e30)
        bl = np.where(np.isfinite(bl), bl, -1e30)
        sense = np.zeros(bu.size, dtype=np.int32)
        sense[nb : nb + p.b_eq.size] = 5
        kw: dict[str, Any] = {"primal_tol": 1e-9}
        if self.warm and self.lam is not None:
            kw["dual_start"] = self.lam
        t0 = time.perf_counter_ns()
        x, _, flag, info = self.daqp.solve(p.H, p.f, A, bu, bl, sense, **kw)
        t1 = time.perf_counter_ns()
        lam = np.asarray(info["lam"])
        self.lam = lam
        zb = lam[:nb] if nb else np.zeros(p.n)
        y = lam[nb : nb + p.b_eq.size]
        z = lam[nb + p.b_eq.size :]
        internal = int(round((info["setup_time"] + info["solve_time"]) * 1e9))
        return (flag == 1, np.asarray(x), y, z, zb, internal, t1 - t0)


def _clip(v: np.ndarray) -> np.ndarray:
    return np.clip(v, -1e20, 1e20)


class ProxQp:
    name = "proxqp"

    def __init__(self, p0: Qp, warm: bool) -> None:
        import proxsuite

        self.px = proxsuite.proxqp
        self.warm = warm
        self.qp: Any = None

    def _new(self, p: Qp) -> Any:
        qp = self.px.dense.QP(p.n, p.b_eq.size, p.l.size, bool(p.lb.size))
        qp.settings.eps_abs = 1e-9
        qp.settings.eps_rel = 0.0
        qp.settings.verbose = False
        return qp

    def _args(self, p: Qp) -> dict[str, Any]:
        # keywords: proxsuite 0.7's positional update() without box arguments crashes
        a: dict[str, Any] = {"H": p.H, "g": p.f, "A": p.A_eq, "b": p.b_eq, "C": p.A, "l": _clip(p.l), "u": _clip(p.u)}
        if p.lb.size:
            a.update(l_box=_clip(p.lb), u_box=_clip(p.ub))
        return a

    def solve(self, p: Qp) -> Result:
        if not self.warm or self.qp is None:
            self.qp = self._new(p)
            self.qp.init(**self._args(p))
            t_up = 0
        else:
            # after a first solve (setting it before any solve crashes proxsuite 0.7)
            self.qp.settings.initial_guess = self.px.InitialGuess.WARM_START_WITH_PREVIOUS_RESULT
            t0 = time.perf_counter_ns()
            self.qp.update(**self._args(p))
            t_up = time.perf_counter_ns() - t0
        t0 = time.perf_counter_ns()
        self.qp.solve()
        t1 = time.perf_counter_ns()
        r = self.qp.results
        ok = r.info.status == self.px.QPSolverOutput.PROXQP_SOLVED
        z = np.asarray(r.z)
        nin = p.l.size
        zb = z[nin:] if p.lb.size else np.zeros(p.n)
        return (ok, np.asarray(r.x).copy(), np.asarray(r.y).copy(), z[:nin].copy(), zb.copy(), t1 - t0, t_up + t1 - t0)


class Osqp:
    name = "osqp"

    def __init__(self, p0: Qp, warm: bool, pattern: tuple[np.ndarray, np.ndarray] | None = None) -> None:
        import osqp
        import scipy.sparse as sp

        self.osqp, self.sp = osqp, sp
        self.warm = warm
        self.prob: Any = None
        self.pattern = pattern

    @staticmethod
    def stack(p: Qp) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        rows = [p.A_eq, p.A] + ([np.eye(p.n)] if p.lb.size else [])
        lo = [p.b_eq, p.l] + ([p.lb] if p.lb.size else [])
        hi = [p.b_eq, p.u] + ([p.ub] if p.lb.size else [])
        return np.vstack(rows), np.concatenate(lo), np.concatenate(hi)

    def _csc(self, dense: np.ndarray, mask: np.ndarray) -> tuple[Any, np.ndarray]:
        cols, rows = np.nonzero(mask.T)  # column-major order
        indptr = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=dense.shape[1]))])
        data = dense[rows, cols]
        return self.sp.csc_matrix((data, rows, indptr), shape=dense.shape), (rows, cols)

    def solve(self, p: Qp) -> Result:
        Ast, lo, hi = self.stack(p)
        assert self.pattern is not None
        pmask, amask = self.pattern
        if not self.warm or self.prob is None:
            P, self.pidx = self._csc(np.triu(p.H), pmask)
            Am, self.aidx = self._csc(Ast, amask)
            self.prob = self.osqp.OSQP()
            self.prob.setup(P, p.f, Am, lo, hi, eps_abs=1e-9, eps_rel=1e-9, polishing=True,
                            verbose=False, max_iter=200000, warm_starting=self.warm)
            t_up = 0
        else:
            t0 = time.perf_counter_ns()
            Hu = np.triu(p.H)
            self.prob.update(q=p.f, l=lo, u=hi, Px=Hu[self.pidx], Ax=Ast[self.aidx])
            t_up = time.perf_counter_ns() - t0
        t0 = time.perf_counter_ns()
        r = self.prob.solve(raise_error=False)
        t1 = time.perf_counter_ns()
        ok = r.info.status == "solved"
        y = np.asarray(r.y)
        ne, ni = p.b_eq.size, p.l.size
        zb = y[ne + ni :] if p.lb.size else np.zeros(p.n)
        return (ok, np.asarray(r.x).copy(), y[:ne].copy(), y[ne : ne + ni].copy(), zb.copy(), t1 - t0, t_up + t1 - t0)


class Quadprog:
    name = "quadprog"

    def __init__(self, p0: Qp, warm: bool) -> None:
        import quadprog

        self.qp = quadprog

    def solve(self, p: Qp) -> Result:
        # C' x >= b: equalities first (meq), then finite lower sides (+a), finite upper sides (-a)
        cols, b = [p.A_eq.T], [p.b_eq]
        il = np.flatnonzero(np.isfinite(p.l))
        iu = np.flatnonzero(np.isfinite(p.u))
        cols += [p.A[il].T, -p.A[iu].T]
        b += [p.l[il], -p.u[iu]]
        if p.lb.size:
            jl = np.flatnonzero(np.isfinite(p.lb))
            ju = np.flatnonzero(np.isfinite(p.ub))
            eye = np.eye(p.n)
            cols += [eye[:, jl], -eye[:, ju]]
            b += [p.lb[jl], -p.ub[ju]]
        else:
            jl = ju = np.zeros(0, dtype=int)
        C = np.ascontiguousarray(np.hstack(cols))
        bb = np.concatenate(b)
        t0 = time.perf_counter_ns()
        try:
            x, _, _, _, lag, _ = self.qp.solve_qp(p.H, -p.f, C, bb, p.b_eq.size)
            ok = True
        except ValueError:
            x, lag, ok = np.zeros(p.n), np.zeros(bb.size), False
        t1 = time.perf_counter_ns()
        ne = p.b_eq.size
        y = -lag[:ne]
        z = np.zeros(p.l.size)
        o = ne
        z[il] -= lag[o : o + il.size]
        o += il.size
        z[iu] += lag[o : o + iu.size]
        o += iu.size
        zb = np.zeros(p.n)
        zb[jl] -= lag[o : o + jl.size]
        o += jl.size
        zb[ju] += lag[o : o + ju.size]
        return (ok, np.asarray(x), y, z, zb, t1 - t0, t1 - t0)


def available_solvers() -> dict[str, str]:
    """Which reference solvers import ('installed' or the import error)."""
    out = {}
    for mod in ("daqp", "proxsuite", "osqp", "quadprog", "qpSWIFT"):
        try:
            __import__(mod)
            out[mod] = "installed"
        except ImportError as e:  # qpSWIFT: no PyPI build
            out[mod] = f"not installed ({e.__class__.__name__})"
    return out


# ---------------------------------------------------------------------------------------------
# benchmark
def _stats(v: list[float]) -> dict[str, float]:
    a = np.asarray(v, dtype=float)
    if a.size == 0:
        return {}
    return {
        "median": float(np.median(a)),
        "p10": float(np.percentile(a, 10)),
        "p90": float(np.percentile(a, 90)),
        "p99": float(np.percentile(a, 99)),
        "max": float(a.max()),
    }


def _overhead_ns(p: Qp, repeats: int = 2000) -> dict[str, float]:
    """Python-call overhead of QpSolver.solve: an empty binding call with the same arguments."""
    from runsim import _core

    probe = _core.qp.QpSolver.overhead_probe
    args = (p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub)
    t = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        probe(*args)
        t.append(time.perf_counter_ns() - t0)
    s = _core.qp.QpSolver(p.n, max(p.b_eq.size, 1), max(p.l.size, 1))
    wall = []
    for _ in range(repeats // 4):
        t0 = time.perf_counter_ns()
        _, ns = s.solve_timed(*args)
        wall.append(time.perf_counter_ns() - t0 - ns)
    return {"empty_call_median_ns": float(np.median(t)), "solve_timed_wall_minus_inner_median_ns": float(np.median(wall))}


def _machine() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def run(
    out_dir: str | os.PathLike[str] | None = None,
    quick: bool = False,
    baseline: str | os.PathLike[str] | None = None,
) -> dict[str, Any]:
    """Run the benchmark, write bench_qp.json and bench_qp.md into out_dir, return the results.

    baseline: path of another ``_core`` build, timed as "runsim-base" (see the module doc).
    """
    avail = available_solvers()
    fams = sequences(quick)
    makers: list[tuple[str, Callable[..., Any], bool]] = [("runsim", Runsim, True), ("runsim", Runsim, False)]
    if baseline is not None:
        base_core = load_extension(baseline)

        def base_maker(p0: Qp, warm: bool) -> Runsim:
            return Runsim(p0, warm, base_core)

        makers += [("runsim-base", base_maker, True), ("runsim-base", base_maker, False)]
    if avail["daqp"] == "installed":
        makers += [("daqp", Daqp, True), ("daqp", Daqp, False)]
    if avail["proxsuite"] == "installed":
        makers += [("proxqp", ProxQp, True), ("proxqp", ProxQp, False)]
    if avail["osqp"] == "installed":
        makers += [("osqp", Osqp, True), ("osqp", Osqp, False)]
    if avail["quadprog"] == "installed":
        makers += [("quadprog", Quadprog, False)]
    results: dict[str, Any] = {
        "machine": _machine(),
        "command": "python -m runsim.bench_qp" + (" --quick" if quick else "")
        + (f" --baseline {baseline}" if baseline is not None else ""),
        "solvers": avail,
        "families": {},
    }
    for fam, seqs in fams.items():
        rec: dict[str, dict[str, list[float]]] = {}
        for seq in seqs:
            osqp_pattern = None
            if avail["osqp"] == "installed":
                pm = np.zeros_like(seq[0].H, dtype=bool)
                am = np.zeros_like(Osqp.stack(seq[0])[0], dtype=bool)
                for p in seq:
                    pm |= np.triu(p.H) != 0
                    am |= Osqp.stack(p)[0] != 0
                pm |= np.eye(seq[0].n, dtype=bool)
                osqp_pattern = (pm, am)
            solvers = []
            for name, cls, warm in makers:
                obj = cls(seq[0], warm, osqp_pattern) if cls is Osqp else cls(seq[0], warm)
                solvers.append((f"{name} {'warm' if warm else 'cold'}", obj))
            for t, p in enumerate(seq):
                order = solvers[t % len(solvers) :] + solvers[: t % len(solvers)]
                for key, obj in order:
                    ok, x, y, z, zb, ns, extra = obj.solve(p)
                    r = rec.setdefault(key, {"t_ns": [], "extra": [], "kkt": [], "fail": [], "active": []})
                    if t == 0 and key.endswith("warm"):
                        continue  # the first problem of a sequence is a cold solve for everyone
                    r["t_ns"].append(ns)
                    r["extra"].append(extra)
                    k = kkt(p, x, y, z, zb)
                    r["kkt"].append(max(k.values()))
                    r["fail"].append(0 if ok else 1)
                    if key.startswith("runsim"):
                        r["active"].append(int(np.count_nonzero(z)) + int(np.count_nonzero(zb)))
        fam_out: dict[str, Any] = {
            "n": seqs[0][0].n,
            "n_eq": seqs[0][0].b_eq.size,
            "n_in": seqs[0][0].l.size,
            "bounds": bool(seqs[0][0].lb.size),
            "problems_per_sequence": len(seqs[0]),
            "sequences": len(seqs),
            "solvers": {},
        }
        for key, r in rec.items():
            entry: dict[str, Any] = {
                "time_ns": _stats(r["t_ns"]),
                "kkt_max": float(np.max(r["kkt"])),
                "kkt_median": float(np.median(r["kkt"])),
                "failures": int(np.sum(r["fail"])),
            }
            if key.startswith("runsim"):
                entry["iterations"] = _stats(r["extra"])
                entry["active_constraints"] = _stats(r["active"])
            elif key.startswith(("proxqp", "osqp")):
                entry["update_plus_solve_ns"] = _stats(r["extra"])
            elif key.startswith("daqp"):
                entry["python_call_ns"] = _stats(r["extra"])
            fam_out["solvers"][key] = entry
        results["families"][fam] = fam_out
    results["python_overhead"] = _overhead_ns(fams["wbc n=48"][0][0])
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "bench_qp.json").write_text(json.dumps(results, indent=2))
        (out / "bench_qp.md").write_text(markdown(results))
    return results


def markdown(res: dict[str, Any]) -> str:
    """The results as a markdown table (times in microseconds)."""
    lines = [
        f"Machine: {res['machine']}. Command: `{res['command']}`.",
        "",
        "| family | solver | median us | p10-p90 us | p99 us | worst scaled KKT | failures | notes |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for fam, fr in res["families"].items():
        for key, e in sorted(fr["solvers"].items(), key=lambda kv: (kv[0].split()[1], kv[1]["time_ns"]["median"])):
            t = e["time_ns"]
            note = ""
            if "iterations" in e:
                note = f"iterations median {e['iterations']['median']:.0f}, p90 {e['iterations']['p90']:.0f}"
            elif "update_plus_solve_ns" in e:
                note = f"update+solve median {e['update_plus_solve_ns']['median'] / 1e3:.1f} us"
            elif "python_call_ns" in e:
                note = f"Python call median {e['python_call_ns']['median'] / 1e3:.1f} us"
            lines.append(
                f"| {fam} | {key} | {t['median'] / 1e3:.1f} | {t['p10'] / 1e3:.1f}-{t['p90'] / 1e3:.1f} | "
                f"{t['p99'] / 1e3:.1f} | {e['kkt_max']:.1e} | {e['failures']} | {note} |"
            )
    oh = res["python_overhead"]
    lines += [
        "",
        f"Python-call overhead of `QpSolver.solve` (empty call with the same arguments, n = 48): "
        f"median {oh['empty_call_median_ns'] / 1e3:.2f} us; not included in the runsim times "
        f"(timed in C++ by `solve_timed`).",
        "Solvers: " + ", ".join(f"{k}: {v}" for k, v in res["solvers"].items()) + ".",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m runsim.bench_qp", description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="one short sequence per family (seconds)")
    ap.add_argument("--out", default="runs/bench_qp", help="output folder for bench_qp.json/.md")
    ap.add_argument("--baseline", default=None, help="another _core build to time as runsim-base")
    a = ap.parse_args(argv)
    res = run(a.out, a.quick, a.baseline)
    print(markdown(res))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
