"""QP benchmark: runsim's QpSolver against DAQP, warm and truly cold, interleaved in one process.

Run (standalone; the ``runsim`` package with its ``_core`` extension must be importable)::

    python benchmarks/python/bench_qp.py [--quick] [--out DIR] [--no-closed-loop]

writes ``bench_qp.json`` and ``bench_qp.md`` into DIR (default ``runs/bench_qp``).

Four runners see every problem of a sequence, interleaved problem by problem (in a random
order per problem, fixed seed, so that each runner follows each other equally often and none
always finds the problem's arrays in cache):

* ``ours warm``: one persistent ``QpSolver`` (warm start from the previous tick's working set;
  the factorisation of an unchanged H is reused);
* ``ours cold``: ``QpSolver.reset()`` before each solve (no active set, no cached
  factorisation: the first solve after construction);
* ``daqp warm``: DAQP's real warm start, one persistent ``daqp.Model``: ``setup`` once on the
  first problem, then ``update(H, f, A, bupper, blower)`` (only the arrays that changed; DAQP
  keeps its working set in the workspace) and ``solve``;
* ``daqp cold``: ``daqp.solve`` (setup, factorisation and solve from scratch).

Timers: *internal* = the solvers' own C/C++ timers: ours ``QpSolver.solve_timed`` (std::chrono
around the C++ call inside the binding), DAQP ``info["solve_time"]`` (+ ``setup_time`` when
cold). DAQP's ``update`` has no C timer; when H or A change, its refactorisation happens in
``update``, so ``daqp warm`` is also reported as *update wall + internal solve* (update timed
with perf_counter around the Python call, so it includes the Python call). *Wall* = perf_counter
around the Python call of the whole step, the same for both solvers.

Families:

* generated: ``footstep n=30`` (the stacked footstep QP of thesis eq. 4.1, 30 variables, 20
  equalities, 85 rows, diagonal H), ``wbc n=36`` (dense H = D'D + 1e-3 I, 32 friction rows,
  box bounds), and ``cond 1e6/1e9/1e12`` families (36 variables, 72 rows, Hessian eigenvalues
  log-spaced in [1/cond, 1], 0-15 active rows, each sequence a slow drift of x* with the same
  H, so warm starts apply);
* closed loop: ``footstep (planner)`` = the condensed 10-variable footstep QP exactly as the
  C++ RunningPlanner handed it to QpSolver, 300 consecutive ticks of a 20 s run (from 5 s) and
  of a push run (lateral CoM velocity kick of 0.3 m/s at 10 s), in the planner's
  ideal-tracking loop, stored in benchmarks/data/footstep_qp.npz (made with
  ``qp_bench --dump-footstep`` and ``--import-footstep``); ``wbc double/single/flight`` = the
  WBC QPs of the MuJoCo closed loop (the C++ runsim._core.mujoco.ClosedLoop of
  runsim.sim.mujoco_run.build_loop, run one tick at a time; configs mujoco_run.toml and
  mujoco_run_push.toml), captured at benchmark time from its WBC's hessian, gradient,
  inequality_matrix, inequality_upper, lower_bounds, upper_bounds, split by contact phase
  (both feet, one foot, no foot in contact) into runs of consecutive ticks.

Accuracy: DAQP runs with primal_tol 1e-9; every solution's scaled KKT residuals are computed
here, and failures (status not optimal) are counted per runner.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

INF = np.inf
REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "benchmarks" / "data"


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
    #: known optimum by construction (x, active rows, their right-hand sides), or None
    known: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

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


def known_sequence(cond: float, n_act: int, length: int, rng: np.random.Generator, n: int = 36,
                   n_in: int = 72) -> list[Qp]:
    """A slowly drifting sequence of QPs with a known optimum (numpy twin of
    cpp/qp/tests/qp_test_problems.hpp ill_conditioned, low = True): H with eigenvalues
    log-spaced in [1/cond, 1] (fixed along the sequence), n_act of n_in rows active at x*
    (multipliers 0.1-1, slacks 0.1-1); x* and f drift along a circle of radius 0.05."""
    lam = cond ** (np.arange(n) / (n - 1)) / cond
    Q, _ = np.linalg.qr(rng.uniform(-1, 1, (n, n)))
    H = (Q * lam) @ Q.T
    H = 0.5 * (H + H.T)
    A = rng.uniform(-1, 1, (n_in, n))
    x0 = rng.uniform(-1, 1, n)
    d1, d2 = rng.uniform(-1, 1, n), rng.uniform(-1, 1, n)
    act = rng.permutation(n_in)[:n_act]
    upper = rng.random(n_act) < 0.5
    zmag = rng.uniform(0.1, 1.0, n_act)
    gap_l, gap_u = rng.uniform(0.1, 1.0, n_in), rng.uniform(0.1, 1.0, n_in)
    out = []
    for t in range(length):
        ph = 2 * np.pi * t / length
        x = x0 + 0.05 * (np.cos(ph) * d1 + np.sin(ph) * d2)
        ax = A @ x
        l, u = ax - gap_l, ax + gap_u
        z = np.zeros(n_in)
        z[act] = np.where(upper, zmag, -zmag)
        u[act[upper]] = ax[act[upper]]
        l[act[~upper]] = ax[act[~upper]]
        f = -(H @ x + A.T @ z)
        rhs = np.where(z[act] > 0, u[act], l[act])
        out.append(Qp(H, f, np.zeros((0, n)), np.zeros(0), A, l, u, known=(x, act.copy(), rhs)))
    return out


def import_footstep(files: dict[str, str]) -> dict[str, list[Qp]]:
    """Read qp_bench --dump-footstep records (see benchmarks/cpp/qp_bench.cpp)."""
    out: dict[str, list[Qp]] = {}
    for name, path in files.items():
        v = np.fromfile(path, dtype=np.float64)
        seq, o = [], 0
        while o < v.size:
            n, ne, ni = int(v[o]), int(v[o + 1]), int(v[o + 2])
            o += 4

            def take(k: int) -> np.ndarray:
                nonlocal o
                a = v[o : o + k].copy()
                o += k
                return a

            H = take(n * n).reshape(n, n).T
            f = take(n)
            A_eq = take(ne * n).reshape(ne, n)
            b_eq = take(ne)
            A = take(ni * n).reshape(ni, n)
            l, u, lb, ub = take(ni), take(ni), take(n), take(n)
            take(n)  # the planner's solution (checked in tests/python/test_qp.py)
            seq.append(Qp(H, f, A_eq, b_eq, A, l, u, lb, ub))
        out[name] = seq
    return out


def save_footstep(seqs: dict[str, list[Qp]], path: Path) -> None:
    """Store footstep sequences as one .npz (arrays padded to the largest row count)."""
    arrs: dict[str, np.ndarray] = {}
    for name, seq in seqs.items():
        key = name.replace(" ", "_")
        ni = max(p.A.shape[0] for p in seq)
        ne = max(p.A_eq.shape[0] for p in seq)
        n = seq[0].n
        arrs[f"{key}__H"] = np.stack([p.H for p in seq])
        arrs[f"{key}__f"] = np.stack([p.f for p in seq])
        arrs[f"{key}__n_in"] = np.array([p.A.shape[0] for p in seq])
        arrs[f"{key}__n_eq"] = np.array([p.A_eq.shape[0] for p in seq])
        arrs[f"{key}__A"] = np.stack([np.vstack([p.A, np.zeros((ni - p.A.shape[0], n))]) for p in seq])
        arrs[f"{key}__l"] = np.stack([np.concatenate([p.l, np.zeros(ni - p.l.size)]) for p in seq])
        arrs[f"{key}__u"] = np.stack([np.concatenate([p.u, np.zeros(ni - p.u.size)]) for p in seq])
        arrs[f"{key}__A_eq"] = np.stack([np.vstack([p.A_eq, np.zeros((ne - p.A_eq.shape[0], n))]) for p in seq])
        arrs[f"{key}__b_eq"] = np.stack([np.concatenate([p.b_eq, np.zeros(ne - p.b_eq.size)]) for p in seq])
        arrs[f"{key}__lb"] = np.stack([p.lb for p in seq])
        arrs[f"{key}__ub"] = np.stack([p.ub for p in seq])
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **arrs)


def load_footstep(path: Path = DATA / "footstep_qp.npz") -> dict[str, list[Qp]]:
    """The closed-loop footstep sequences stored by save_footstep (empty if the file is absent)."""
    if not path.exists():
        return {}
    z = np.load(path)
    out: dict[str, list[Qp]] = {}
    for key in sorted({k.split("__")[0] for k in z.files}):
        g = lambda s: z[f"{key}__{s}"]  # noqa: E731
        seq = []
        for t in range(g("H").shape[0]):
            ni, ne = int(g("n_in")[t]), int(g("n_eq")[t])
            seq.append(Qp(g("H")[t], g("f")[t], g("A_eq")[t][:ne], g("b_eq")[t][:ne], g("A")[t][:ni],
                          g("l")[t][:ni], g("u")[t][:ni], g("lb")[t], g("ub")[t]))
        out[key.replace("_", " ")] = seq
    return out


def wbc_closed_loop(duration_s: float, push: bool, per_phase: int) -> dict[str, list[list[Qp]]]:
    """WBC QPs of the MuJoCo closed loop (the C++ runsim._core.mujoco.ClosedLoop of
    runsim.sim.mujoco_run.build_loop with the packaged mujoco_run.toml or mujoco_run_push.toml),
    run one tick at a time and read after each tick from the controller's WBC, split by its foot
    modes (two, one or no foot in stance) into runs of consecutive ticks; at most per_phase ticks
    per phase, the push run's taken from 0.2 s before the push on."""
    import dataclasses
    import importlib

    mr = importlib.import_module("runsim.sim.mujoco_run")
    base = importlib.import_module("runsim.config.base")
    core = importlib.import_module("runsim._core")
    wcore = core.wbc
    name = "mujoco_run_push.toml" if push else "mujoco_run.toml"
    cfg_path = Path(importlib.import_module("runsim").__file__).parent / "configs" / name
    cfg = dataclasses.replace(base.load_config(mr.MujocoRunConfig, cfg_path), duration_s=duration_s)
    dt = cfg.sim.control_dt_s
    n_ticks = int(round(duration_s / dt))
    loop, _, _ = mr.build_loop(cfg, n_ticks)
    wbc = loop.controller.wbc
    t_from = max(0.0, float(cfg.push.after_s) - 0.2) if push and cfg.push.force_n > 0.0 else 0.0
    out: dict[str, list[list[Qp]]] = {"double stance": [], "single stance": [], "flight": []}
    counts = {k: 0 for k in out}
    prev = ""
    for k in range(n_ticks):
        loop.run(1)
        if loop.status != core.mujoco.LoopStatus.RUNNING:
            break
        if k * dt < t_from:
            continue
        ns = sum(wbc.foot_mode(f) == wcore.FootMode.STANCE for f in (wcore.Foot.LEFT, wcore.Foot.RIGHT))
        ph = "double stance" if ns == 2 else "single stance" if ns == 1 else "flight"
        if counts[ph] >= per_phase:
            prev = ph
            if all(c >= per_phase for c in counts.values()):
                break
            continue
        H = np.array(wbc.hessian)
        A = np.array(wbc.inequality_matrix)
        n = H.shape[0]
        p = Qp(H, np.array(wbc.gradient), np.zeros((0, n)), np.zeros(0), A, np.full(A.shape[0], -INF),
               np.array(wbc.inequality_upper), np.array(wbc.lower_bounds), np.array(wbc.upper_bounds))
        if ph != prev or not out[ph]:
            out[ph].append([])
        out[ph][-1].append(p)
        counts[ph] += 1
        prev = ph
    return out


# ---------------------------------------------------------------------------------------------
# runners: each step returns (ok, x, internal_ns, wall_ns, iterations)
class Ours:
    def __init__(self, core: Any, seq: list[Qp], warm: bool) -> None:
        self.core = core
        m_eq = max(max(p.A_eq.shape[0] for p in seq), 1)
        m_in = max(max(p.A.shape[0] for p in seq), 1)
        self.s = core.qp.QpSolver(seq[0].n, m_eq, m_in)
        self.s.settings.warm_start = warm
        self.warm = warm

    def step(self, p: Qp) -> tuple[bool, np.ndarray, float, float, float, int]:
        if not self.warm:
            self.s.reset()
        t0 = time.perf_counter_ns()
        st, ns = self.s.solve_timed(p.H, p.f, p.A_eq, p.b_eq, p.A, p.l, p.u, p.lb, p.ub)
        wall = time.perf_counter_ns() - t0
        return st == self.core.qp.QpStatus.OPTIMAL, self.s.x.copy(), ns, ns, wall, self.s.iterations


def _daqp_data(p: Qp) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    nb = p.n if p.lb.size else 0
    A = np.ascontiguousarray(np.vstack([p.A_eq, p.A]))
    bu = np.concatenate([p.ub if nb else [], p.b_eq, p.u])
    bl = np.concatenate([p.lb if nb else [], p.b_eq, p.l])
    bu = np.ascontiguousarray(np.where(np.isfinite(bu), bu, 1e30))
    bl = np.ascontiguousarray(np.where(np.isfinite(bl), bl, -1e30))
    sense = np.zeros(bu.size, dtype=np.int32)
    sense[nb : nb + p.b_eq.size] = 5
    return A, bu, bl, sense


class Daqp:
    SETTINGS = {"primal_tol": 1e-9}

    def __init__(self, p0: Qp, warm: bool) -> None:
        import daqp

        self.daqp = daqp
        self.warm = warm
        self.model: Any = None
        self.prev: tuple[np.ndarray, ...] | None = None

    def step(self, p: Qp) -> tuple[bool, np.ndarray, float, float, float, int]:
        A, bu, bl, sense = _daqp_data(p)
        H = np.ascontiguousarray(p.H)
        f = np.ascontiguousarray(p.f)
        if not self.warm:
            t0 = time.perf_counter_ns()
            x, _, flag, info = self.daqp.solve(H, f, A, bu, bl, sense, **self.SETTINGS)
            wall = time.perf_counter_ns() - t0
            internal = (info["setup_time"] + info["solve_time"]) * 1e9
            # third timer slot: DAQP's C-timed setup (its factorisation, and allocation)
            return flag == 1, np.asarray(x), internal, info["setup_time"] * 1e9, wall, int(info["iterations"])
        t0 = time.perf_counter_ns()
        if self.model is None or self.prev is None or self.prev[0].shape != H.shape or self.prev[2].shape != A.shape:
            self.model = self.daqp.Model()
            self.model.settings = dict(self.SETTINGS)
            self.model.setup(H, f, A, bu, bl, sense)
            t_up = time.perf_counter_ns() - t0
        else:
            # only what changed: a constant H/A keeps DAQP's factorisation
            kw: dict[str, Any] = {"f": f, "bupper": bu, "blower": bl}
            if not np.array_equal(H, self.prev[0]):
                kw["H"] = H
            if not np.array_equal(A, self.prev[2]):
                kw["A"] = A
            t1 = time.perf_counter_ns()
            self.model.update(**kw)
            t_up = time.perf_counter_ns() - t1
        x, _, flag, info = self.model.solve()
        wall = time.perf_counter_ns() - t0
        self.prev = (H, f, A)
        internal = info["solve_time"] * 1e9
        return flag == 1, np.asarray(x), internal, internal + t_up, wall, int(info["iterations"])


# ---------------------------------------------------------------------------------------------
# benchmark
RUNNERS = ("ours warm", "ours cold", "daqp warm", "daqp cold")


def _stats(v: list[float]) -> dict[str, float]:
    a = np.asarray(v, dtype=float)
    if a.size == 0:
        return {}
    return {"median": float(np.median(a)), "p95": float(np.percentile(a, 95)), "p5": float(np.percentile(a, 5))}


def bench_family(core: Any, seqs: list[list[Qp]]) -> dict[str, Any]:
    """All runners on every problem of every sequence, interleaved; the first problem of a
    sequence (warm runners: setup) is not timed."""
    t_int: dict[str, list[float]] = {r: [] for r in RUNNERS}
    t_int_up: dict[str, list[float]] = {r: [] for r in RUNNERS}
    t_wall: dict[str, list[float]] = {r: [] for r in RUNNERS}
    iters: dict[str, list[int]] = {r: [] for r in RUNNERS}
    fails = {r: 0 for r in RUNNERS}
    disagree = 0
    err_known = {r: 0.0 for r in RUNNERS}
    worst_kkt = 0.0
    n_active: list[int] = []
    k = 0
    order_rng = np.random.default_rng(0)
    for seq in seqs:
        runners: dict[str, Any] = {
            "ours warm": Ours(core, seq, True), "ours cold": Ours(core, seq, False),
            "daqp warm": Daqp(seq[0], True), "daqp cold": Daqp(seq[0], False),
        }
        for t, p in enumerate(seq):
            # a random order per problem (fixed seed): each runner follows each other equally
            # often (a fixed rotation let a solver's cold runner always follow its warm one and
            # find the problem's arrays already in cache)
            order = tuple(RUNNERS[i] for i in order_rng.permutation(len(RUNNERS)))
            k += 1
            xs = {}
            for r in order:
                ok, x, ti, tiu, tw, it = runners[r].step(p)
                xs[r] = x
                if t == 0:
                    continue
                fails[r] += not ok
                t_int[r].append(ti)
                t_int_up[r].append(tiu)
                t_wall[r].append(tw)
                iters[r].append(it)
            s = runners["ours warm"].s
            n_active.append(int(s.num_active))
            zb = s.z_box if p.lb.size else np.zeros(p.n)
            worst_kkt = max(worst_kkt, max(kkt(p, s.x, s.y_eq, s.z_in, zb).values()))
            if p.known is not None:
                # known optimum by construction: the error of each runner against it
                xk = p.known[0]
                sk = max(1.0, float(np.abs(xk).max()))
                for r in RUNNERS:
                    err_known[r] = max(err_known[r], float(np.abs(xs[r] - xk).max()) / sk)
            else:
                scale = max(1.0, float(np.abs(xs["daqp cold"]).max()))
                if np.abs(xs["ours warm"] - xs["daqp cold"]).max() > 1e-5 * scale:
                    disagree += 1
    p0 = seqs[0][0]
    changes = any(not (np.array_equal(a.H, b.H) and a.A.shape == b.A.shape and np.array_equal(a.A, b.A))
                  for seq in seqs for a, b in zip(seq, seq[1:]))
    res: dict[str, Any] = {
        "H_or_A_change": changes,
        "n": p0.n, "n_eq": int(p0.A_eq.shape[0]), "n_in": int(p0.A.shape[0]), "bounds": bool(p0.lb.size),
        "problems": sum(len(s) - 1 for s in seqs), "active_median": float(np.median(n_active)),
        "active_max": int(max(n_active)), "failures": fails, "x_disagree_1e-5": disagree,
        "worst_error_vs_known_x": err_known if seqs[0][0].known is not None else None,
        "ours_worst_scaled_kkt": worst_kkt,
    }
    for r in RUNNERS:
        res[r] = {"internal_us": _stats([v / 1e3 for v in t_int[r]]), "wall_us": _stats([v / 1e3 for v in t_wall[r]]),
                  "iterations_median": float(np.median(iters[r])) if iters[r] else 0.0}
        if r == "daqp warm":
            res[r]["update_wall_plus_internal_us"] = _stats([v / 1e3 for v in t_int_up[r]])
        if r == "daqp cold":
            res[r]["setup_us"] = _stats([v / 1e3 for v in t_int_up[r]])
    med = lambda r, key="internal_us": res[r][key]["median"]  # noqa: E731
    res["ratios"] = {
        "warm_internal": med("ours warm") / med("daqp warm"),
        "warm_vs_daqp_update_plus_solve": med("ours warm") / res["daqp warm"]["update_wall_plus_internal_us"]["median"],
        "warm_wall": med("ours warm", "wall_us") / med("daqp warm", "wall_us"),
        # DAQP's update refactorises whenever H or A changed, outside its solve timer: its
        # C-level warm cost is estimated as warm solve_time + cold setup_time (C-timed; includes
        # its workspace allocation) when the sequence changes H or A, else solve_time alone
        "warm_vs_daqp_c_estimate": med("ours warm") / (med("daqp warm") + (res["daqp cold"]["setup_us"]["median"] if changes else 0.0)),
        "cold_internal": med("ours cold") / med("daqp cold"),
        "cold_wall": med("ours cold", "wall_us") / med("daqp cold", "wall_us"),
    }
    return res


def _machine() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=False).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def families(quick: bool, closed_loop: bool, seed: int = 7) -> dict[str, list[list[Qp]]]:
    rng = np.random.default_rng(seed)
    n_seq, length = (1, 40) if quick else (3, 150)
    fam: dict[str, list[list[Qp]]] = {}
    for name, seqs in load_footstep().items():
        fam[f"footstep (planner) {name}"] = [seqs[: 60 if quick else len(seqs)]]
    if closed_loop:
        for push in (False, True):
            try:
                wl = wbc_closed_loop(3.0 if quick else 20.0, push, 60 if quick else 400)
            except Exception as e:  # noqa: BLE001 (mujoco missing or the loop's API moved)
                print(f"closed-loop WBC capture skipped: {e.__class__.__name__}: {e}", file=sys.stderr)
                break
            for ph, seqs in wl.items():
                seqs = [s for s in seqs if len(s) > 2]
                if seqs:
                    fam[f"wbc {ph} ({'push' if push else '20 s run'})"] = seqs
    fam["footstep n=30 (generated)"] = []
    fam["wbc n=36 (generated)"] = []
    for _ in range(n_seq):
        noise = 0.05 * rng.standard_normal(10)
        fam["footstep n=30 (generated)"].append([footstep_problem(t / length, noise) for t in range(length)])
        s = wbc_seed(36, rng)
        fam["wbc n=36 (generated)"].append([wbc_problem(s, t / length) for t in range(length)])
    for cond in (1e6, 1e9, 1e12):
        fam[f"cond {cond:.0e} (generated)"] = [known_sequence(cond, int(rng.integers(0, 16)), length, rng)
                                                for _ in range(2 * n_seq)]
    return fam


def run(out_dir: str | os.PathLike[str] | None, quick: bool = False, closed_loop: bool = True) -> dict[str, Any]:
    import daqp  # noqa: F401 (fail early)
    from runsim import _core as core

    fam = families(quick, closed_loop)
    t0 = time.time()
    res: dict[str, Any] = {
        "command": "python benchmarks/python/bench_qp.py" + (" --quick" if quick else ""),
        "machine": _machine(), "cpus": os.cpu_count(), "load_before": os.getloadavg(),
        "python": platform.python_version(), "numpy": np.__version__,
        "daqp": _version("daqp"), "families": {},
    }
    try:
        res["commit"] = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"],
                                       capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        res["commit"] = "unknown"
    for name, seqs in fam.items():
        res["families"][name] = bench_family(core, seqs)
        print(f"{name}: done", file=sys.stderr)
    res["load_after"] = os.getloadavg()
    res["seconds"] = time.time() - t0
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / "bench_qp.json").write_text(json.dumps(res, indent=2))
        (out / "bench_qp.md").write_text(markdown(res))
    return res


def _version(mod: str) -> str:
    try:
        from importlib.metadata import version

        return version(mod)
    except Exception:  # noqa: BLE001
        return "unknown"


def markdown(res: dict[str, Any]) -> str:
    la, lb = res["load_before"], res["load_after"]
    lines = [
        f"Machine: {res['machine']} ({res['cpus']} CPUs), load average {la[0]:.1f} before / {lb[0]:.1f} after; "
        f"commit {res['commit']}; daqp {res['daqp']}, numpy {res['numpy']}, Python {res['python']}.",
        f"Command: `{res['command']}` ({res['seconds']:.0f} s).",
        "",
        "Internal timers in us, median (p95). Ratios are ours / DAQP medians of the same run.",
        "",
        "| family | n / n_eq / n_in (+box) | active med (max) | ours warm | DAQP warm: solve (update + solve) | "
        "warm ratio: solve / C est. / update + solve | ours cold | DAQP cold | cold ratio | wall warm / cold ratio | "
        "iters ours w/c, DAQP w/c | failures | x disagree (or worst error vs x*: ours w/c, DAQP w/c) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, r in res["families"].items():
        f = lambda k: f"{r[k]['internal_us']['median']:.1f} ({r[k]['internal_us']['p95']:.1f})"  # noqa: E731
        dw = r["daqp warm"]["update_wall_plus_internal_us"]
        ra = r["ratios"]
        fails = "/".join(str(r["failures"][k]) for k in RUNNERS)
        it = lambda k: f"{r[k]['iterations_median']:.0f}"  # noqa: E731
        lines.append(
            f"| {name} | {r['n']} / {r['n_eq']} / {r['n_in']}{' +box' if r['bounds'] else ''} | "
            f"{r['active_median']:.0f} ({r['active_max']}) | {f('ours warm')} | {f('daqp warm')} ({dw['median']:.1f}) | "
            f"{ra['warm_internal']:.2f} / {ra['warm_vs_daqp_c_estimate']:.2f} / {ra['warm_vs_daqp_update_plus_solve']:.2f} | {f('ours cold')} | {f('daqp cold')} | "
            f"{ra['cold_internal']:.2f} | {ra['warm_wall']:.2f} / {ra['cold_wall']:.2f} | "
            f"{it('ours warm')}/{it('ours cold')}, {it('daqp warm')}/{it('daqp cold')} | {fails} | {_agree(r)} |"
        )
    lines.append("")
    lines.append("failures: status not optimal, per runner (ours warm/ours cold/DAQP warm/DAQP cold); x disagree: "
                 "problems where ours warm and DAQP cold differ by more than 1e-5 max(1, |x|); for the cond families "
                 "the worst |x - x*| / max(1, |x*|) against the optimum known by construction (which the rounding "
                 "of the data moves by up to ~cond 1e-16 |f| / lambda_min, ~1e-5 at cond 1e12).")
    return "\n".join(lines) + "\n"


def _agree(r: dict[str, Any]) -> str:
    ek = r.get("worst_error_vs_known_x")
    if not ek:
        return str(r["x_disagree_1e-5"])
    return f"{ek['ours warm']:.0e}/{ek['ours cold']:.0e}, {ek['daqp warm']:.0e}/{ek['daqp cold']:.0e}"


def dump_replay(path: str, quick: bool, closed_loop: bool) -> None:
    """Write every family's sequences for ``qp_bench --replay`` (benchmarks/cpp/qp_bench.cpp):
    per problem the record of ``--dump-footstep`` with the header n, n_eq, n_in, family index,
    sequence index (instead of the tick) and zeros for the planner's solution; the family names,
    one a line, into PATH.names."""
    fam = families(quick, closed_loop)
    with open(path, "wb") as fp:
        for fi, seqs in enumerate(fam.values()):
            for si, seq in enumerate(seqs):
                for p in seq:
                    n, ne, ni = p.n, p.A_eq.shape[0], p.A.shape[0]
                    lb = p.lb if p.lb.size else np.full(n, -INF)
                    ub = p.ub if p.ub.size else np.full(n, INF)
                    rec = [np.array([n, ne, ni, fi, si], float), p.H.T.ravel(), p.f, p.A_eq.ravel(), p.b_eq,
                           p.A.ravel(), p.l, p.u, lb, ub, np.zeros(n)]
                    np.concatenate(rec).astype(np.float64).tofile(fp)
    Path(path + ".names").write_text("".join(f"{k}\n" for k in fam))


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="short sequences (about a minute)")
    ap.add_argument("--out", default="runs/bench_qp", help="output folder for bench_qp.json/.md")
    ap.add_argument("--no-closed-loop", action="store_true", help="skip the MuJoCo WBC capture")
    ap.add_argument("--import-footstep", nargs="+", metavar="NAME=FILE",
                    help="convert qp_bench --dump-footstep files into benchmarks/data/footstep_qp.npz and exit")
    ap.add_argument("--dump-replay", metavar="FILE",
                    help="write the families' problems for qp_bench --replay FILE and exit")
    a = ap.parse_args(argv)
    if a.dump_replay:
        dump_replay(a.dump_replay, a.quick, not a.no_closed_loop)
        print(f"wrote {a.dump_replay} and {a.dump_replay}.names")
        return 0
    if a.import_footstep:
        files = dict(s.split("=", 1) for s in a.import_footstep)
        save_footstep(import_footstep(files), DATA / "footstep_qp.npz")
        print(f"wrote {DATA / 'footstep_qp.npz'}")
        return 0
    print(markdown(run(a.out, quick=a.quick, closed_loop=not a.no_closed_loop)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
