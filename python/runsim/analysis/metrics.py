"""Run metrics, with one definition of "diverged", "converged" and "fell" used everywhere.

Definitions (also in docs/metrics.md):

* **Step**: a touch-down of phase 1 (the tick where the planned subphase turns from flight to
  stance, and t = 0 for the initial stance). Its *placed footstep* is the stance foot's position
  at that tick, its *desired footstep* the desired footstep 1 then, and its *footstep adjustment*
  ``||placed - desired||`` (thesis Fig. 5.12, plotted unsquared, in mm).
* **Diverged** (point mass): the first tick at which any of these holds, after which the run
  stops: the planner reports a failure status or a non-finite value; the horizontal CoM distance
  from the stance footstep exceeds ``max_com_foot_offset_m`` in stance; the horizontal CoM speed
  differs from the commanded one by more than ``max_speed_error_mps`` (once it has been within
  that; a start far from the command may not drift further than that from its initial error:
  :class:`DivergenceDetector`); the CoM is lower than
  ``min_com_height_m``; or the planned leg force leaves the friction cone in stance
  (``|F_xy| > mu F_z + tolerance``).
* **Converged**: the run did not diverge, it has at least 4 steps, the footstep adjustments of
  its last 3 steps differ from each other by less than ``CONVERGED_ADJ_SPREAD_M`` (a steady
  state; without CoP adaptation the steady adjustment is not zero, thesis: about 9 mm), and the
  mean horizontal velocity over its last stride (two phases: the lateral velocity alternates with
  the stance foot, so only a whole stride averages it out) is within ``CONVERGED_SPEED_TOL_MPS``
  of the commanded one. *Time to converge* is the touch-down time of the first step from which the
  adjustment stays within that spread of its final value for every later step.
* **Fell** (robot): the base height drops below the configured ``fall_height_m`` or the torso
  tilts more than ``fall_tilt_deg``; defined with the MuJoCo runs (runsim.wbc_sim).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from runsim.config.planner import DivergenceConfig, PointMassConfig
from runsim.record.interrupt import INTERRUPTED
from runsim.record.log import TickLog

__all__ = ["CONVERGED_ADJ_SPREAD_M", "CONVERGED_SPEED_TOL_MPS", "DivergenceDetector", "steps_from_log",
           "convergence", "pointmass_results"]

#: Steady state of the footstep adjustment: spread of the last 3 steps (1 mm).
CONVERGED_ADJ_SPREAD_M = 1e-3
#: Steady state of the speed: mean velocity of the last stride (2 phases) vs the command (5 cm/s).
CONVERGED_SPEED_TOL_MPS = 0.05


class DivergenceDetector:
    """Checks one tick of a point-mass run against DivergenceConfig; returns the reason or ''.

    The speed-error rule allows for the acceleration from the start: it is *armed* once the
    horizontal speed error first falls to ``max_speed_error_mps``; until then (a start far from
    v_ref, e.g. v_ref >= 2 m/s from a standstill) it trips only if the error grows by more than
    ``max_speed_error_mps`` above its value at the first checked tick.
    """

    def __init__(self, cfg: DivergenceConfig | None = None, v_ref_xy: Any = (0.5, 0.0)):
        self.cfg = cfg if cfg is not None else DivergenceConfig()
        self.v_ref_xy = np.asarray(v_ref_xy, dtype=float)[:2]
        self.initial_speed_error: float | None = None
        self.speed_rule_armed = False

    def check_output(self, out: Any) -> str:
        """:meth:`check` on a planner's output (``RunningPlanner.output``): the reason or ''."""
        from runsim._core import planner as core

        stance = int(out.subphase) == int(core.Subphase.STANCE)
        feet = np.asarray(out.foot_pos)
        return self.check(out.com_pos, out.com_vel, out.leg_force, stance, feet[int(out.stance_foot), :2])

    def check(self, com_pos: Any, com_vel: Any, leg_force: Any, stance: bool, stance_foot_xy: Any) -> str:
        pos = np.asarray(com_pos, dtype=float)
        vel = np.asarray(com_vel, dtype=float)
        force = np.asarray(leg_force, dtype=float)
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(vel)) and np.all(np.isfinite(force))):
            return "non-finite planner reference"
        c = self.cfg
        if pos[2] < c.min_com_height_m:
            return f"CoM height {pos[2]:.3f} m below {c.min_com_height_m} m"
        speed_err = float(np.linalg.norm(vel[:2] - self.v_ref_xy))
        if self.initial_speed_error is None:
            self.initial_speed_error = speed_err
        if speed_err <= c.max_speed_error_mps:
            self.speed_rule_armed = True
        elif self.speed_rule_armed:
            return f"horizontal speed error {speed_err:.2f} m/s above {c.max_speed_error_mps} m/s"
        elif speed_err > self.initial_speed_error + c.max_speed_error_mps:
            return (f"horizontal speed error {speed_err:.2f} m/s grew by more than {c.max_speed_error_mps} m/s "
                    f"from its start ({self.initial_speed_error:.2f} m/s)")
        if stance:
            offset = float(np.linalg.norm(pos[:2] - np.asarray(stance_foot_xy, dtype=float)))
            if offset > c.max_com_foot_offset_m:
                return f"CoM {offset:.3f} m from the stance foot, above {c.max_com_foot_offset_m} m"
            f_xy = float(np.linalg.norm(force[:2]))
            if f_xy > c.friction_mu * force[2] + c.friction_tolerance_n:
                return f"leg force outside the friction cone (|F_xy| {f_xy:.0f} N, F_z {force[2]:.0f} N, mu {c.friction_mu})"
        return ""


def steps_from_log(data: dict[str, np.ndarray], n: int, gait: str = "running") -> list[dict[str, Any]]:
    """One record per step (touch-down): time, foot, placed, desired and adjustment (see module doc).

    In hopping (double stance, thesis 4.3) a footstep is the centre between both feet.
    """
    stance = data["subphase"][:, 0] > 0.5
    if stance.size == 0:
        return []
    td = np.flatnonzero(stance & np.concatenate(([True], ~stance[:-1])))
    steps = []
    for k in td:
        foot = int(data["stance_foot"][k, 0])
        feet = data["ref_foot_pos"][k].reshape(2, 3)[:, :2]
        placed = feet.mean(axis=0) if gait == "hopping" else feet[foot]
        desired = np.array([data["footstep_desired"][k, 0], data["footstep_desired"][k, n]])
        # stance ticks of this step: until the next take-off
        end = k
        while end + 1 < stance.size and stance[end + 1]:
            end += 1
        cop = data["cop"][k: end + 1]
        steps.append({
            "t_td_s": float(data["t"][k, 0]),
            "foot": "both" if gait == "hopping" else ("right" if foot == 1 else "left"),
            "feet_m": feet.tolist() if gait == "hopping" else [feet[foot].tolist()],
            "placed_m": [float(placed[0]), float(placed[1])],
            "desired_m": [float(desired[0]), float(desired[1])],
            "adjustment_m": float(np.linalg.norm(placed - desired)),
            "cop_offset_mean_m": [float(v) for v in np.mean(cop - placed, axis=0)] if len(cop) else [0.0, 0.0],
        })
    return steps


def convergence(steps: list[dict[str, Any]], data: dict[str, np.ndarray], v_ref_xy: np.ndarray,
                phase_time_s: float, diverged: bool) -> dict[str, Any]:
    """Converged flag, time to converge and the final adjustment (definitions in the module doc)."""
    adj = np.array([s["adjustment_m"] for s in steps])
    out: dict[str, Any] = {"converged": False, "time_to_converge_s": None,
                           "final_adjustment_m": float(adj[-1]) if adj.size else None}
    t = data["t"][:, 0]
    stride = 2.0 * phase_time_s
    if t.size:
        last = t > t[-1] - stride
        mean_v = np.mean(data["com_vel"][last, :2], axis=0)
        out["mean_velocity_last_stride_mps"] = [float(v) for v in mean_v]
    if diverged or adj.size < 4 or t.size == 0 or t[-1] < stride:
        return out
    steady = np.ptp(adj[-3:]) < CONVERGED_ADJ_SPREAD_M
    speed_ok = float(np.linalg.norm(mean_v - v_ref_xy)) < CONVERGED_SPEED_TOL_MPS
    out["converged"] = bool(steady and speed_ok)
    if out["converged"]:
        final = adj[-1]
        first = len(adj) - 1
        while first > 0 and abs(adj[first - 1] - final) < CONVERGED_ADJ_SPREAD_M:
            first -= 1
        out["time_to_converge_s"] = steps[first]["t_td_s"]
    return out


def pointmass_results(log: TickLog, cfg: PointMassConfig, diverged: bool, diverged_at_s: float | None,
                      reason: str) -> dict[str, Any]:
    """The results.json of a point-mass run."""
    rows = log.rows
    data = {k: v[:rows] for k, v in log.data.items()}
    n = cfg.planner.n_preview
    steps = steps_from_log(data, n, cfg.planner.gait)
    v_ref = np.array(cfg.planner.v_ref_mps[:2])
    conv = convergence(steps, data, v_ref, cfg.planner.phase_time_s, diverged)
    force = data["leg_force"]
    results: dict[str, Any] = {
        "name": cfg.name,
        "footstep_mode": cfg.planner.footstep_mode,
        "gait": cfg.planner.gait,
        "cop_adaptation": cfg.planner.cop_adaptation,
        "outcome": "diverged" if diverged else (INTERRUPTED if reason == INTERRUPTED else "completed"),
        "reason": reason,
        "diverged_at_s": diverged_at_s,
        "simulated_s": float(rows * cfg.sim.dt_s),
        "steps": len(steps),
        "steps_before_divergence": len(steps) if diverged else None,
        "v_ini_mps": list(cfg.sim.v_ini_mps),
        "v_ref_mps": list(cfg.planner.v_ref_mps),
        "peak_leg_force_z_n": float(np.max(force[:, 2])) if rows else math.nan,
        "adjustment_per_step_mm": [round(1e3 * s["adjustment_m"], 4) for s in steps],
        **conv,
        "step_records": steps,
    }
    return results
