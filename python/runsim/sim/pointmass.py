"""Point-mass simulation with ideal tracking (thesis ch. 5, Fig. 5.1).

The planner's reference at t + dt becomes the measured state at the next tick: CoM position,
velocity and acceleration, and both foot positions. The run stops cleanly at the first tick that
meets a divergence criterion (docs/metrics.md) and keeps its log.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from runsim.analysis import metrics
from runsim.config.planner import PointMassConfig, make_planner_params
from runsim.record.log import TickLog
from runsim.record.interrupt import INTERRUPTED, poll

__all__ = ["PointMassResult", "make_log", "simulate", "run", "log_channels"]


def log_channels(n: int) -> dict[str, list[str]]:
    """Channel names and column labels of a point-mass log with n preview phases."""
    xyz = ["x", "y", "z"]
    feet = [f"{foot}.{a}" for foot in ("left", "right") for a in xyz]
    horizon2 = [f"{a}{i + 1}" for a in ("x", "y") for i in range(n)]
    horizon6 = [f"{q}{i + 1}" for q in ("x", "y", "z", "vx", "vy", "vz") for i in range(n)]
    return {
        "t": ["t"],
        "status": ["status"],
        "com_pos": xyz,
        "com_vel": xyz,
        "com_acc": xyz,
        "ref_com_pos": xyz,
        "ref_com_vel": xyz,
        "ref_com_acc": xyz,
        "leg_force": xyz,
        "ref_foot_pos": feet,
        "ref_foot_vel": feet,
        "ref_foot_acc": feet,
        "foot_contact": ["left", "right"],
        "subphase": ["stance"],
        "stance_foot": ["right"],
        "phase_count": ["phase_count"],
        "phase_time": ["t_p1"],
        "cop": ["x", "y"],
        "footstep_target": horizon2,
        "footstep_desired": horizon2,
        "touch_down": horizon6,
        "take_off": horizon6,
    }


@dataclass
class PointMassResult:
    """Outcome of a run: the log (saved by the caller) and why it stopped."""

    log: TickLog
    diverged: bool
    diverged_at_s: float | None
    reason: str
    extra: dict[str, Any] = field(default_factory=dict)


def _make_input(core: Any, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray, feet: np.ndarray) -> Any:
    state = core.PlannerInput()
    state.com_pos = pos
    state.com_vel = vel
    state.com_acc = acc
    state.foot_pos = feet
    return state


def make_log(cfg: PointMassConfig) -> TickLog:
    """The preallocated log of a run of cfg (every tick of cfg.sim.duration_s)."""
    n_steps = int(round(cfg.sim.duration_s / cfg.sim.dt_s))
    n = cfg.planner.n_preview
    attrs = {"dt_s": cfg.sim.dt_s, "n_preview": n, "kind": "pointmass", "v_ref_mps": list(cfg.planner.v_ref_mps),
             "gait": cfg.planner.gait}
    return TickLog(n_steps, log_channels(n), attrs=attrs)


def simulate(cfg: PointMassConfig, log: TickLog | None = None) -> PointMassResult:
    """Run the point-mass loop of Fig. 5.1 at 1/dt Hz for cfg.sim.duration_s seconds.

    Ticks are written into ``log`` (made by :func:`make_log` when None) as they happen, so a
    caller that saves it in a ``finally`` keeps every tick even if the run raises.
    """
    from runsim._core import planner as core

    sim, pcfg = cfg.sim, cfg.planner
    dt = sim.dt_s
    n_steps = int(round(sim.duration_s / dt))
    planner = core.RunningPlanner(make_planner_params(pcfg, dt))
    if log is None:
        log = make_log(cfg)
    d = log.data

    pos = np.array(sim.x_ini_m, dtype=float)
    vel = np.array(sim.v_ini_mps, dtype=float)
    acc = np.array(sim.a_ini_mps2, dtype=float)
    feet = np.array([sim.foot_left_m, sim.foot_right_m], dtype=float)
    start = core.Foot.LEFT if sim.start_foot == "left" else core.Foot.RIGHT
    planner.reset(0.0, _make_input(core, pos, vel, acc, feet), start)
    detector = metrics.DivergenceDetector(cfg.divergence, np.array(pcfg.v_ref_mps[:2]))

    diverged, when, reason = False, None, "completed"
    for k in range(n_steps):
        t = k * dt
        status = planner.update(t, _make_input(core, pos, vel, acc, feet))
        out = planner.output
        d["t"][k, 0] = t
        d["status"][k, 0] = int(status)
        d["com_pos"][k], d["com_vel"][k], d["com_acc"][k] = pos, vel, acc
        d["ref_com_pos"][k], d["ref_com_vel"][k], d["ref_com_acc"][k] = out.com_pos, out.com_vel, out.com_acc
        d["leg_force"][k] = out.leg_force
        # named read-only views of the planner's PlannerOutput (no copies; the log takes the values)
        d["ref_foot_pos"][k] = out.foot_pos.reshape(-1)
        d["ref_foot_vel"][k] = out.foot_vel.reshape(-1)
        d["ref_foot_acc"][k] = out.foot_acc.reshape(-1)
        d["foot_contact"][k] = out.foot_contact
        stance = int(out.subphase) == int(core.Subphase.STANCE)
        d["subphase"][k, 0] = stance
        d["stance_foot"][k, 0] = int(out.stance_foot)
        d["phase_count"][k, 0] = out.phase_count
        d["phase_time"][k, 0] = out.phase_time_s
        d["cop"][k] = out.cop
        d["footstep_target"][k] = out.footstep_target.reshape(-1)  # (2, n): x1..xn, y1..yn
        d["footstep_desired"][k] = out.footstep_desired.reshape(-1)
        d["touch_down"][k] = out.touch_down.reshape(-1)  # (6, n): x1..xn, ..., vz1..vzn
        d["take_off"][k] = out.take_off.reshape(-1)
        log.rows = k + 1

        if status != core.PlannerStatus.OK and status != core.PlannerStatus.QP_FAILED:
            diverged, when, reason = True, t, f"planner status {status.name}"
            break
        stance_xy = out.foot_pos[int(out.stance_foot), :2]
        why = detector.check(out.com_pos, out.com_vel, out.leg_force, stance, stance_xy)
        if why:
            diverged, when, reason = True, t + dt, why
            break
        # ideal tracking: the reference at t + dt is the state of the next tick (copies: the views
        # show the next update's values)
        pos = out.com_pos.copy()
        vel = out.com_vel.copy()
        acc = out.com_acc.copy()
        feet = out.foot_pos.copy()
        if poll(k + 1):  # SIGINT/SIGTERM under the CLI (runsim.record.interrupt): stop at this tick boundary
            reason = INTERRUPTED
            break
    return PointMassResult(log=log, diverged=diverged, diverged_at_s=when, reason=reason)


def run(cfg: PointMassConfig, run_dir: Path) -> dict[str, Any]:
    """Simulate, then write log.npz, results and plots into run_dir; return the results."""
    from runsim.plots import pointmass as plots
    from runsim.record.log import write_results

    log = make_log(cfg)
    try:
        result = simulate(cfg, log)
    finally:
        # whatever happened, the ticks reached so far are kept
        log.save(run_dir / "log.npz")
    results = metrics.pointmass_results(result.log, cfg, result.diverged, result.diverged_at_s, result.reason)
    write_results(run_dir, results, title=f"{cfg.name}: point-mass run")
    if results["outcome"] != INTERRUPTED:  # a stopped job does not wait for its figures (runsim plot draws them)
        plots.plot_pointmass(run_dir / "log.npz", run_dir / "plots", title=cfg.name)
    return results
