"""Results of a closed-loop MuJoCo run (``runsim mujoco run``), from its log only.

Uses the shared definitions of :mod:`runsim.metrics` (step, footstep adjustment, converged, time
to converge) and adds the robot's own (docs/metrics.md, "MuJoCo running runs"):

* **placement error** of a step: horizontal distance between the measured foot point at the
  step's touch-down tick (what the planner captures as footstep 1) and the target footstep 1
  the planner had at the tick before (the point the swing foot was sent to);
* **touch-down height error** of a step: measured CoM height at the touch-down tick minus
  z_TD,des (thesis ch. 7: mean 5 mm); the initial standstill "step" at t = 0 is excluded;
* **peak torques** per actuator against its limit; **friction ratio** of the controller's corner
  forces, (|f_x| + |f_y|) / (mu f_z) over loaded corners with mu the WBC's pyramid coefficient
  (friction_margin times the floor's; <= 1 by the QP's constraints);
* **slip per stance** (:func:`stance_slip`): the horizontal travel of a stance foot's point, distance
  between its position at the first tick of full contact (touch-down plus the WBC's ramp,
  contact scale 1) and at the last one before lift-off (the scale leaves 1), and the foot's yaw
  change over the same ticks (from the logged qpos by forward kinematics); only stances that
  begin with a touch-down ramp and end with a lift-off inside the log count (not the standstill
  start, not a stance cut by the end of the run or a fall);
* **mean speed**: mean measured horizontal CoM velocity over the last ``MEAN_SPEED_WINDOW_S``
  of the run (a whole number of strides), and over the last stride;
* **gaits** (docs/gaits.md): the segments of each gait actually run (from the log's ``gait``
  channel), each hand-over with the jump of the CoM reference across it (position minus the
  velocity's travel over the tick, velocity), and whether the run ends standing; the running
  step metrics above count the running ticks only;
* **hopping** (thesis 4.3; a log whose ``gait`` channel says hopping at the touch-down): a step is a
  hop, both feet land together, ``foot`` is ``"both"``; the placement error is that of the hop
  centre (the mean of both measured foot points against the planner's target centre), and each
  hop records both feet's measured touch-down and take-off times (the first tick of sole contact
  around the planned touch-down, the first without it around the planned take-off) and their
  spreads ``landing_spread_s`` / ``takeoff_spread_s`` (0: together); the run's
  ``hops`` summary gives their maxima;
* **flight and lift-off** (:func:`flight_and_liftoff`): the measured flight share of each step (no
  sole touching the floor) against the planned one, how long and how hard the lifting foot stays on
  the floor after its planned take-off, and the swing foot's clearance past the stance leg;
* **fell** (see docs/metrics.md): the run's stop reason from runsim.mujoco_run; a run stopped by
  SIGINT/SIGTERM (runsim.record.interrupt) has ``"outcome": "interrupted"``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from runsim.analysis import metrics
from runsim.record.interrupt import INTERRUPTED

__all__ = ["MEAN_SPEED_WINDOW_S", "FLIGHT_STEADY_FROM_S", "ACTUATORS", "GAIT_NAMES", "GAIT_HOPPING", "robot_steps",
           "stance_slip", "hop_summary", "gait_results", "flight_and_liftoff", "run_results"]

#: runsim._core.control.GaitKind values in the log's ``gait`` channel.
GAIT_NAMES = ("running", "hopping", "walking", "standing")
#: The log's ``gait`` channel value of hopping.
GAIT_HOPPING = GAIT_NAMES.index("hopping")
#: Standing at the end of a run: horizontal CoM speed below this, both soles on the floor.
STANDING_SPEED_MPS = 0.01

#: Window of the reported mean speed: the last 4 s (8 strides at 2 Hz, 5 at 2.5 Hz).
MEAN_SPEED_WINDOW_S = 4.0
#: Flight and lift-off figures count steps and take-offs from this time on (the start-up from a
#: standstill has converged by 2 s, the issue's bound).
FLIGHT_STEADY_FROM_S = 2.0
ACTUATORS = tuple(f"{j}_{s}" for s in ("l", "r") for j in ("hip_yaw", "hip_pitch", "hip_roll", "leg_length",
                                                             "ankle_pitch", "ankle_roll"))


def _edges(on: np.ndarray, start: int, stop: int, rising: bool) -> int | None:
    """First index in [start, stop) where ``on`` switches on (rising) or off (falling), or None."""
    start, stop = max(start, 1), min(stop, on.size)
    if stop <= start:
        return None
    a, b = on[start - 1: stop - 1], on[start:stop]
    hit = np.flatnonzero(b & ~a) if rising else np.flatnonzero(a & ~b)
    return int(start + hit[0]) if hit.size else None


def _hop_timing(data: dict[str, np.ndarray], k: int, end: int, half: int) -> dict[str, Any]:
    """Measured touch-down and take-off times of both feet around the hop of stance ticks [k, end],
    searched within ``half`` ticks (half a stance) of the planned ones."""
    t = data["t"][:, 0]
    on = data["foot_contact_actual"] > 0.5
    out: dict[str, Any] = {"touchdown_s": [], "takeoff_s": []}
    for f in range(2):
        c = on[:, f]
        # touch-down: the first contact within half a stance of the planned one (the standstill: t = 0);
        # a foot that never left the floor has none
        td = 0 if k == 0 and c[0] else _edges(c, k - half, k + half, True)
        to = _edges(c, end - half, end + half, False) if end + 1 < c.size else None
        out["touchdown_s"].append(None if td is None else float(t[td]))
        out["takeoff_s"].append(None if to is None else float(t[to]))
    tds, tos = out["touchdown_s"], out["takeoff_s"]
    out["landing_spread_s"] = abs(tds[0] - tds[1]) if None not in tds else None
    out["takeoff_spread_s"] = abs(tos[0] - tos[1]) if None not in tos else None
    return out


def robot_steps(data: dict[str, np.ndarray], n: int, z_td_des_m: float) -> list[dict[str, Any]]:
    """metrics.steps_from_log plus placement and touch-down height errors per step (per hop when
    the log's gait channel says hopping at the touch-down: module docstring)."""
    t = data["t"][:, 0]
    hopping = "gait" in data and data["gait"].size > 0 and bool(np.any(data["gait"][:, 0] == GAIT_HOPPING))
    steps = metrics.steps_from_log(data, n, "hopping" if hopping else "running")
    stance = data["subphase"][:, 0] > 0.5
    ends = []
    for s in steps:  # the last stance tick of each step
        end = int(np.searchsorted(t, s["t_td_s"] - 1e-9))
        while end + 1 < stance.size and stance[end + 1]:
            end += 1
        ends.append(end)
    starts = [int(np.searchsorted(t, s["t_td_s"] - 1e-9)) for s in steps]
    half = max([1] + [(e - b + 1) // 2 for b, e in zip(starts, ends)])
    for s, end in zip(steps, ends):
        k = int(np.searchsorted(t, s["t_td_s"] - 1e-9))
        feet = data["foot_pos"][k].reshape(2, 3)
        if hopping:
            measured = feet[:, :2].mean(axis=0)
            s["measured_feet_m"] = feet[:, :2].tolist()
            s["measured_foot_z_m"] = float(feet[:, 2].max())
        else:
            foot = 1 if s["foot"] == "right" else 0
            measured = feet[foot, :2]
            s["measured_foot_z_m"] = float(feet[foot, 2])
        s["measured_foot_m"] = [float(v) for v in measured]
        if k > 0:
            tgt = np.array([data["footstep_target"][k - 1, 0], data["footstep_target"][k - 1, n]])
            s["target_before_m"] = [float(v) for v in tgt]
            s["placement_error_m"] = float(np.linalg.norm(measured - tgt))
        else:
            s["target_before_m"] = None
            s["placement_error_m"] = None
        s["com_z_td_m"] = float(data["com_pos"][k, 2])
        s["td_height_error_m"] = float(data["com_pos"][k, 2] - z_td_des_m) if k > 0 else None
        if hopping:
            s.update(_hop_timing(data, k, end, half))
    return steps


def hop_summary(steps: list[dict[str, Any]]) -> dict[str, Any] | None:
    """Maxima of the hops' landing and take-off spreads (None for a run without hops)."""
    hops = [s for s in steps if s["foot"] == "both"]
    if not hops:
        return None
    land = [s["landing_spread_s"] for s in hops[1:] if s["landing_spread_s"] is not None]  # hop 0: the standstill
    lift = [s["takeoff_spread_s"] for s in hops if s["takeoff_spread_s"] is not None]
    return {"hops": len(hops),
            "landings_measured": len(land),
            "landing_spread_max_ms": float(1e3 * max(land)) if land else None,
            "takeoff_spread_max_ms": float(1e3 * max(lift)) if lift else None}


def gait_results(data: dict[str, np.ndarray], dt: float) -> dict[str, Any]:
    """The gaits of a run (module docstring): segments, hand-overs with their CoM reference jumps,
    standing at the end."""
    rows = data["t"].shape[0]
    if rows == 0 or "gait" not in data:
        return {"segments": [], "switches": [], "standing_at_end": False}
    t = data["t"][:, 0]
    g = np.rint(data["gait"][:, 0]).astype(int)
    edges = np.flatnonzero(np.diff(g)) + 1
    starts = np.concatenate(([0], edges))
    ends = np.concatenate((edges, [rows]))
    pos, vel, com = data["ref_com_pos"], data["ref_com_vel"], data["com_pos"]
    segments = []
    for a, b in zip(starts, ends):
        span = t[b - 1] - t[a]
        segments.append({
            "gait": GAIT_NAMES[g[a]], "t_start_s": float(t[a]), "t_end_s": float(t[b - 1] + dt),
            # mean measured speed over the segment (CoM travel / time)
            "mean_speed_x_mps": float((com[b - 1, 0] - com[a, 0]) / span) if span > 0 else None,
        })
    switches = []
    for k in edges:
        dp = pos[k] - pos[k - 1] - 0.5 * dt * (vel[k] + vel[k - 1])
        switches.append({"t_s": float(t[k]), "from": GAIT_NAMES[g[k - 1]], "to": GAIT_NAMES[g[k]],
                         "com_ref_position_jump_mm": float(1e3 * np.linalg.norm(dp)),
                         "com_ref_velocity_jump_mps": float(np.linalg.norm(vel[k] - vel[k - 1]))})
    speed_end = float(np.linalg.norm(data["com_vel"][-1, :2]))
    both_down = bool(np.all(data["foot_contact_actual"][-1] > 0.5))
    return {"segments": segments, "switches": switches, "final_speed_mps": speed_end,
            "standing_at_end": bool(g[-1] == GAIT_NAMES.index("standing") and speed_end < STANDING_SPEED_MPS
                                    and both_down)}

def _all_edges(x: np.ndarray, rising: bool) -> np.ndarray:
    """Indices k with x[k] != x[k - 1] going up (rising) or down."""
    d = np.diff(x.astype(np.int8))
    return np.flatnonzero(d > 0 if rising else d < 0) + 1


def flight_and_liftoff(data: dict[str, np.ndarray], foot_height_m: float,
                       steady_from_s: float = FLIGHT_STEADY_FROM_S) -> dict[str, Any]:
    """Measured flight share, lift-off drag and swing clearance (docs/metrics.md, "Flight share").

    * a **step** runs from one planned touch-down (rising edge of either foot's planned contact) to
      the next; its measured flight share is the fraction of its ticks in which no sole touches the
      floor (``foot_contact_actual``), its planned one the fraction with neither planned contact;
    * the **lift-off drag** of a planned take-off (falling edge of the foot's planned contact, the
      tick at which the controller lifts it) is the time until that foot's sole first leaves the
      floor, and the **drag force** the mean MuJoCo normal force on that sole meanwhile;
    * the **swing clearance** is the height of the swing foot point (sole centre) above its height
      standing (``foot_height_m``) while the other foot is in planned stance: the part of the swing
      that passes the stance leg, away from both take-off and touch-down.

    Rows before ``steady_from_s`` are left out (the start from a standstill). A row's planned
    contact is that of t + dt, so at 2 Hz the step whose touch-down is planned at 2.0 s (row
    1.999 s) is the last one left out.
    """
    t = data["t"][:, 0]
    rows = t.size
    nan: dict[str, Any] = {"flight_share_mean": None, "flight_share_min": None, "flight_share_planned": None,
                           "flight_share_per_step": [], "liftoff_drag_ms": None, "liftoff_drag_max_ms": None,
                           "liftoff_drag_force_n": None, "min_swing_clearance_mm": None}
    if rows < 3:
        return nan
    dt = float(t[1] - t[0])
    plan = data["foot_contact"] > 0.5
    act = data["foot_contact_actual"] > 0.5
    fz = data["mujoco_contact_fz"]
    z = data["foot_pos"][:, [2, 5]] - foot_height_m
    td = np.unique(np.concatenate([_all_edges(plan[:, f], True) for f in range(2)]))  # hopping: both at once
    td = td[t[td] >= steady_from_s - 1e-9]
    meas, planned = [], []
    for a, b in zip(td[:-1], td[1:]):
        meas.append(float(np.mean(~act[a:b].any(axis=1))))
        planned.append(float(np.mean(~plan[a:b].any(axis=1))))
    drags, forces, clear = [], [], []
    for f in range(2):
        for k in _all_edges(plan[:, f], False):
            if t[k] < steady_from_s - 1e-9:
                continue
            off = np.flatnonzero(~act[k:, f])
            if off.size == 0:
                continue
            n = int(off[0])
            drags.append(n * dt)
            forces.append(float(np.mean(fz[k: k + n, f])) if n else 0.0)
        swing_past = ~plan[:, f] & plan[:, 1 - f] & (t >= steady_from_s - 1e-9)
        if swing_past.any():
            clear.append(float(np.min(z[swing_past, f])))
    out = dict(nan)
    if meas:
        out.update(flight_share_mean=float(np.mean(meas)), flight_share_min=float(np.min(meas)),
                   flight_share_planned=float(np.mean(planned)),
                   flight_share_per_step=[round(v, 4) for v in meas])
    if drags:
        out.update(liftoff_drag_ms=float(1e3 * np.mean(drags)), liftoff_drag_max_ms=float(1e3 * np.max(drags)),
                   liftoff_drag_force_n=float(np.mean(forces)))
    if clear:
        out["min_swing_clearance_mm"] = float(1e3 * min(clear))
    return out


def _foot_yaws(qpos: np.ndarray, feet: np.ndarray) -> np.ndarray:
    """Yaw (rad, about world z) of the foot body ``feet[i]`` (0 left, 1 right) at qpos row i."""
    import mujoco

    from runsim.sim import robot

    m = robot.load_model()
    d = mujoco.MjData(m)
    ids = robot.KangarooIndices.of(m).foot_bodies
    out = np.empty(len(qpos))
    for i, (q, k) in enumerate(zip(qpos, feet)):
        d.qpos[:] = q
        mujoco.mj_kinematics(m, d)
        r = d.xmat[ids[int(k)]].reshape(3, 3)
        out[i] = math.atan2(r[1, 0], r[0, 0])
    return out


def stance_slip(data: dict[str, np.ndarray], *, yaw: bool = True) -> list[dict[str, Any]]:
    """Slip of every complete stance (module docstring), in time order: ``foot``, ``t_start_s``,
    ``t_end_s`` (first and last tick at contact scale 1), ``slip_m`` (horizontal distance of the
    foot point between them), ``path_m`` (its horizontal path length) and ``yaw_change_deg``
    (None with ``yaw=False``)."""
    t = data["t"][:, 0]
    scale = data["contact_scale"]
    pos = data["foot_pos"]
    out: list[dict[str, Any]] = []
    for k in range(2):
        full = scale[:, k] >= 1.0
        edges = np.diff(full.astype(np.int8))
        starts = np.flatnonzero(edges == 1) + 1  # first full tick after a ramp (not the standstill start)
        for a in starts:
            rest = np.flatnonzero(~full[a:])
            if not rest.size:
                continue  # still in stance at the end of the log
            b = a + int(rest[0]) - 1  # last full tick before the lift-off ramp
            xy = pos[a: b + 1, 3 * k: 3 * k + 2]
            out.append({"foot": ("left", "right")[k], "t_start_s": float(t[a]), "t_end_s": float(t[b]),
                        "_ticks": (int(a), int(b)),
                        "slip_m": float(np.linalg.norm(xy[-1] - xy[0])),
                        "path_m": float(np.sum(np.linalg.norm(np.diff(xy, axis=0), axis=1))),
                        "yaw_change_deg": None})
    out.sort(key=lambda s: s["t_start_s"])
    if yaw and out:
        rows = np.array([s["_ticks"] for s in out]).ravel()
        feet = np.repeat([0 if s["foot"] == "left" else 1 for s in out], 2)
        yw = _foot_yaws(data["qpos"][rows], feet).reshape(-1, 2)
        for s, (y0, y1) in zip(out, yw):
            s["yaw_change_deg"] = float(np.degrees(math.remainder(y1 - y0, 2.0 * math.pi)))
    for s in out:
        del s["_ticks"]
    return out


def run_results(data: dict[str, np.ndarray], attrs: dict[str, Any], *, phase_time_s: float, mu: float,
                tau_max: np.ndarray, fell: bool, fell_at_s: float | None, reason: str,
                wall_s: float, extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """The results.json of a MuJoCo run (module docstring)."""
    n = int(attrs["n_preview"])
    dt = float(attrs["dt_s"])
    rows = data["t"].shape[0]
    t = data["t"][:, 0]
    v_ref = np.asarray(attrs["v_ref_mps"], dtype=float)[:2]
    if "v_cmd" in data and rows:  # the controller's command at the end (a [schedule] replaces v_ref_mps)
        v_ref = np.asarray(data["v_cmd"][-1, :2], dtype=float)
    gaits = gait_results(data, dt)
    if "gait" in data and rows:
        # the running step metrics count the running (and hopping) ticks only: walking has a foot
        # down at every tick and no flights to delimit its steps
        running = data["gait"][:, 0] < 1.5
        data = {**data, "subphase": np.where(running[:, None], data["subphase"], 0.0)}
    steps = robot_steps(data, n, float(attrs["z_td_des_m"]))
    conv = metrics.convergence(steps, data, v_ref, phase_time_s, fell)
    td_err = np.array([s["td_height_error_m"] for s in steps if s["td_height_error_m"] is not None])
    place = np.array([s["placement_error_m"] for s in steps if s["placement_error_m"] is not None])
    tau = data["torques"]
    peak = np.max(np.abs(tau), axis=0) if rows else np.zeros(len(tau_max))
    f = data["contact_forces"].reshape(rows, 8, 3)
    fz, ft = f[..., 2], np.abs(f[..., 0]) + np.abs(f[..., 1])  # the WBC's pyramid (MuJoCo's cone)
    loaded = fz > 1e-6
    ratio = np.where(loaded, ft / np.where(loaded, mu * fz, 1.0), 0.0)
    slip = stance_slip(data) if rows else []
    slip_mm = np.array([1e3 * s["slip_m"] for s in slip])
    yaw_deg = np.array([abs(s["yaw_change_deg"]) for s in slip])
    win = t > t[-1] - MEAN_SPEED_WINDOW_S if rows else np.zeros(0, dtype=bool)
    mean_v = np.mean(data["com_vel"][win, :2], axis=0) if rows else np.full(2, math.nan)
    out: dict[str, Any] = {
        "outcome": "fell" if fell else (INTERRUPTED if reason == INTERRUPTED else "completed"),
        "fell": bool(fell),
        "fell_at_s": fell_at_s,
        "reason": reason,
        "simulated_s": float(rows * dt),
        "torque_limits": attrs.get("torque_limits"),
        "v_ref_mps": list(attrs["v_ref_mps"]),
        "v_cmd_end_mps": [float(v) for v in v_ref],
        "z_td_des_m": float(attrs["z_td_des_m"]),
        "steps": len(steps),
        "hopping": hop_summary(steps),
        **conv,
        "adjustment_per_step_mm": [round(1e3 * s["adjustment_m"], 3) for s in steps],
        "placement_error_per_step_mm": [None if s["placement_error_m"] is None else round(1e3 * s["placement_error_m"], 3)
                                        for s in steps],
        "placement_error_max_mm": float(1e3 * place.max()) if place.size else None,
        "td_height_error_per_step_mm": [None if s["td_height_error_m"] is None else round(1e3 * s["td_height_error_m"], 2)
                                        for s in steps],
        "mean_td_height_error_mm": float(1e3 * np.mean(np.abs(td_err))) if td_err.size else None,
        "mean_td_height_error_signed_mm": float(1e3 * np.mean(td_err)) if td_err.size else None,
        "mean_speed_window_s": MEAN_SPEED_WINDOW_S,
        "mean_velocity_mps": [float(v) for v in mean_v],
        "mean_speed_x_mps": float(mean_v[0]),
        "peak_torques": {a: float(p) for a, p in zip(ACTUATORS, peak)},
        "torque_limits_values": {a: float(m) for a, m in zip(ACTUATORS, tau_max)},
        "max_torque_ratio": float(np.max(peak / tau_max)) if rows else None,
        "peak_leg_length_force_n": float(max(peak[3], peak[9])) if rows else None,
        "peak_planned_leg_force_z_n": float(np.max(data["leg_force"][:, 2])) if rows else None,
        "max_friction_ratio": float(np.max(ratio)) if rows else None,
        "min_corner_fz_n": float(np.min(fz)) if rows else None,
        "stances": len(slip),
        "slip_per_stance_mm": [round(v, 3) for v in slip_mm],
        "max_slip_per_stance_mm": float(slip_mm.max()) if slip else None,
        "mean_slip_per_stance_mm": float(slip_mm.mean()) if slip else None,
        "foot_yaw_change_per_stance_deg": [round(s["yaw_change_deg"], 3) for s in slip],
        "max_foot_yaw_change_deg": float(yaw_deg.max()) if slip else None,
        "mean_foot_yaw_change_deg": float(yaw_deg.mean()) if slip else None,
        "wbc_not_ok_ticks": int(np.sum(data["wbc_status"][:, 0] != 0)),
        "planner_not_ok_ticks": int(np.sum(data["status"][:, 0] != 0)),
        "max_torso_tilt_deg": float(np.degrees(np.max(data["torso_tilt"][:, 0]))) if rows else None,
        "min_base_height_m": float(np.min(data["base_pos"][:, 2])) if rows else None,
        "wall_s": float(wall_s),
        "real_time_factor": float(rows * dt / wall_s) if wall_s > 0 else None,
        "gaits": gaits,
        **flight_and_liftoff(data, float(attrs.get("foot_height_m", 0.0))),
        "step_records": steps,
    }
    out.update(extra or {})
    return out
