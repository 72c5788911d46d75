"""Robot experiments of thesis ch. 7.1 and ch. 8 in MuJoCo: ``runsim experiment push-recovery``
and ``runsim experiment top-speed`` (docs/mujoco_run.md, "Push recovery" and "Top speed").

Push recovery (thesis 7.1, Fig. 7.7). Running forward at 0.5 m/s from a standstill (the default
run config, robot's own actuator limits), the torso is pushed (runsim.mujoco_run.PushConfig) in
the middle of the first left stance at or after ``PUSH_AFTER_S`` = 3.0 s (the gait has converged
by 3.0 s at 2 Hz), i.e. at 3.155 s. For each direction (24 every 15 deg, 0 deg = forward, 90 deg
= to the robot's left), each duration (0.2 s, 0.8 s) and with / without CoP adaptation, the
largest recoverable impulse J = F dt is found by bisection on F:

Files: ``results.md`` (table), ``sweep.json`` (every trial), ``fig7_7_push_recovery.png`` and one
full run folder (log, plots) of the largest recovered forward push; ``results.json`` maps that
run's name to its results, as the other experiments do.

* **recovered** = the robot has not fallen (docs/metrics.md, "Fell") by ``RECOVERY_WINDOW_S`` =
  3.0 s (six steps at 2 Hz) after the push ends; the run is simulated exactly that long;
* **bracket** J in [0, ``J_HI_NS``] = [0, 200] N s (F up to 1000 N at 0.2 s, 250 N at 0.8 s;
  the thesis's largest is 113 N s); the upper end is simulated first: if it is recovered the
  result is reported as censored (J_max >= 200 N s);
* **tolerance** 1 N s on J (8 halvings); J_max is the largest recovered impulse found, the
  smallest fallen one is reported beside it. Bisection assumes that recoverability is monotone
  in F along a direction; each result lists its trials so that a violation would be visible.

Without CoP adaptation the run starts with CoP adaptation (from a standstill the CoM starts
between the feet and needs the CoP in the left foot's box) and switches to a planner without it
at the left touch-down at ``NOCOP_SWITCH_S`` (runsim.mujoco_run.PlannerSwitchConfig). Every
setting first runs its unpushed baseline over the same window; if the baseline falls, that
setting has no J_max (reported, not bisected).

Top speed (thesis ch. 8: up to 2.1 m/s, limited by the torso's yaw moment). One run per
commanded speed, each from a standstill at constant v_ref (no ramp: the planner's v_ref is a
construction parameter), v_ref = 0.5, 0.6, ... ``TOP_SPEED_MAX_MPS`` m/s, 10 s each, with the
robot's own limits and with the thesis's 1000 N m. The top speed is the highest v_ref that runs
10 s without falling with every lower speed of the grid also running 10 s; the first failing
speed above it is diagnosed from its log (fall reason, torso yaw, saturated actuators, WBC and
planner failures).

Both sweeps run on a multiprocessing pool of ``WORKERS`` = 2 processes (spawn).
"""

from __future__ import annotations

import json
import math
import multiprocessing as mp
import time
from pathlib import Path
from typing import Any

import numpy as np

from runsim.config.base import from_dict, to_dict
from runsim.record.log import make_run_dir, start_run

__all__ = ["PUSH_AFTER_S", "RECOVERY_WINDOW_S", "J_HI_NS", "J_TOL_NS", "THESIS_PUSH", "push_recovery",
           "top_speed", "push_trial", "bisect_push", "speed_trial"]

WORKERS = 2
PUSH_AFTER_S = 3.0
RECOVERY_WINDOW_S = 3.0
J_HI_NS = 200.0
J_TOL_NS = 1.0
NOCOP_SWITCH_S = 2.0
ANGLES_DEG = tuple(range(0, 360, 15))
DURATIONS_S = (0.2, 0.8)
QUICK_ANGLES_DEG = (0, 90, 180, 270)
QUICK_DURATIONS_S = (0.2,)
QUICK_J_TOL_NS = 50.0  # 2 halvings of [0, 200] N s
QUICK_RECOVERY_WINDOW_S = 1.0
TOP_SPEED_MIN_MPS, TOP_SPEED_MAX_MPS, TOP_SPEED_STEP_MPS = 0.5, 2.5, 0.1
TOP_SPEED_DURATION_S = 10.0
QUICK_SPEEDS_MPS = (0.5, 1.0, 1.5)
QUICK_SPEED_DURATION_S = 3.0

#: Thesis 7.1 / Fig. 7.7 (values given in the text; the rest is only in the polar plot).
THESIS_PUSH = {
    "dt=0.2 s, with CoP": "max 74 N s (370 N) forward (345 deg); lateral slightly lower, right side larger",
    "dt=0.2 s, without CoP": "lower than with CoP, especially backwards (180 deg)",
    "dt=0.8 s, with CoP": "max 113 N s (141 N) forward (0 deg); much larger than 0.2 s longitudinally",
    "dt=0.8 s, without CoP": "about as for 0.2 s",
}
THESIS_TOP_SPEED_MPS = 2.1


def _base_config(overrides: dict[str, Any]) -> Any:
    from runsim.sim.mujoco_run import MujocoRunConfig

    data = to_dict(from_dict(MujocoRunConfig, {}))
    for key, value in overrides.items():
        node = data
        parts = key.split(".")
        for part in parts[:-1]:
            node = node[part]
        node[parts[-1]] = value
    return from_dict(MujocoRunConfig, data)


def push_start_s(cfg: Any) -> float:
    """Mid-stance time of the first left stance at or after cfg.push.after_s (fixed timing).

    Left touch-downs are at 2 k T_p (the planner starts at a left touch-down at t = 0), the
    middle of that stance T_s / 2 later (PushConfig)."""
    tp, ts = cfg.planner.phase_time_s, cfg.planner.stance_time_s
    off = 0.0 if cfg.push.stance_foot == "left" else tp
    k = math.ceil((cfg.push.after_s - off - 0.5 * ts) / (2.0 * tp) - 1e-9)
    return off + max(k, 0) * 2.0 * tp + 0.5 * ts


def _setting(cop: bool, dt_push: float, window_s: float) -> dict[str, Any]:
    ov: dict[str, Any] = {"push.after_s": PUSH_AFTER_S, "push.duration_s": dt_push, "push.stance_foot": "left"}
    if not cop:
        ov.update({"planner_switch.enabled": True, "planner_switch.after_s": NOCOP_SWITCH_S,
                   "planner_switch.cop_adaptation": False})
    cfg = _base_config(ov)
    ov["duration_s"] = round(push_start_s(cfg) + dt_push + window_s, 6)
    return ov


def push_trial(overrides: dict[str, Any]) -> dict[str, Any]:
    """One run with these config overrides; whether (and why) it fell, and the push it got."""
    from runsim.sim.mujoco_run import simulate

    cfg = _base_config(overrides)
    out = simulate(cfg, record_frames=False)
    a = out.log.attrs
    return {"force_n": cfg.push.force_n, "impulse_ns": a.get("push_impulse_ns") or 0.0, "fell": bool(out.fell),
            "fell_at_s": out.fell_at_s, "reason": out.reason, "push_start_s": a.get("push_start_s"),
            "push_end_s": a.get("push_end_s"), "planner_switch_s": a.get("planner_switch_s"),
            "simulated_s": out.log.rows * float(a["dt_s"]), "wall_s": out.wall_s}


def bisect_push(task: dict[str, Any]) -> dict[str, Any]:
    """Largest recovered impulse along one direction (module docstring): bisection on F."""
    dt_push, tol, ov0 = task["duration_s"], task["tol_ns"], task["overrides"]
    trials = []

    def trial(j: float) -> bool:
        ov = dict(ov0, **{"push.force_n": j / dt_push, "push.angle_deg": float(task["angle_deg"])})
        r = push_trial(ov)
        trials.append(r)
        return not r["fell"]

    lo, hi = 0.0, J_HI_NS
    censored = trial(hi)
    if censored:
        lo = hi
    else:
        while hi - lo > tol:
            mid = 0.5 * (lo + hi)
            if trial(mid):
                lo = mid
            else:
                hi = mid
    return {**{k: task[k] for k in ("angle_deg", "duration_s", "cop_adaptation")},
            "j_max_ns": lo, "f_max_n": lo / dt_push, "j_fell_ns": None if censored else hi,
            "censored": censored, "tol_ns": tol, "trials": trials}


def _representative(out: Path, name: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """One full run folder (log.npz, results, plots) of a sweep's notable setting, as the other
    experiments write; the experiment's results.json maps its name to the run's results."""
    from runsim.sim.mujoco_run import run_main

    cfg = _base_config(dict(overrides, name=name))
    run_dir = start_run(name, out / name, cfg, 0, {"job": "experiment", "run": name})
    return run_main(run_dir, cfg)["results"]


def _pool() -> Any:
    return mp.get_context("spawn").Pool(WORKERS)


def _key(dt_push: float, cop: bool) -> str:
    return f"dt={dt_push:g} s, {'with' if cop else 'without'} CoP"


def _plot_polar(path: Path, results: list[dict[str, Any]], durations: tuple[float, ...]) -> Path:
    from runsim.plots import pointmass as plots

    plt = plots._plt()
    fig, axes = plt.subplots(1, len(durations), subplot_kw={"projection": "polar"}, figsize=(5.5 * len(durations), 5.2))
    axes = np.atleast_1d(axes)
    for ax, dt_push, tag in zip(axes, durations, "ab"):
        for cop, style in ((True, "-o"), (False, "--s")):
            rs = sorted((r for r in results if r["duration_s"] == dt_push and r["cop_adaptation"] == cop
                         and r["j_max_ns"] is not None), key=lambda r: r["angle_deg"])
            if not rs:
                ax.plot([], [], style, label=f"{'with' if cop else 'without'} CoP: no result (baseline falls)")
                continue
            th = np.radians([r["angle_deg"] for r in rs] + [rs[0]["angle_deg"]])
            j = [r["j_max_ns"] for r in rs] + [rs[0]["j_max_ns"]]
            ax.plot(th, j, style, ms=3, label=f"{'with' if cop else 'without'} CoP (ours)")
        thesis = (74.0, 345.0) if dt_push == 0.2 else (113.0, 0.0) if dt_push == 0.8 else None
        if thesis:
            ax.plot(math.radians(thesis[1]), thesis[0], "k*", ms=10, label=f"thesis max, with CoP ({thesis[0]:g} N s)")
        ax.set_title(f"({tag}) dt = {dt_push:g} s: J_max [N s]", fontsize=10)
        ax.set_theta_zero_location("E")
        ax.legend(fontsize=7, loc="lower center", bbox_to_anchor=(0.5, -0.28))
    fig.suptitle("Largest recoverable push impulse, running at 0.5 m/s (Fig. 7.7; 0 deg = forward, 90 deg = left)",
                 fontsize=10)
    return plots._save(fig, path)


def push_recovery(out: Path | None = None, quick: bool = False) -> int:
    """ch. 7.1: largest recoverable push impulse per direction while running at 0.5 m/s (Fig. 7.7)."""
    out = make_run_dir("experiment-push-recovery", out, plots=False)
    angles = QUICK_ANGLES_DEG if quick else ANGLES_DEG
    durations = QUICK_DURATIONS_S if quick else DURATIONS_S
    tol = QUICK_J_TOL_NS if quick else J_TOL_NS
    window = QUICK_RECOVERY_WINDOW_S if quick else RECOVERY_WINDOW_S
    t0 = time.perf_counter()
    settings = [(d, c) for d in durations for c in (True, False)]
    print(f"experiment push-recovery: {len(angles)} directions x {len(durations)} durations x with/without CoP, "
          f"J in [0, {J_HI_NS:g}] N s, tolerance {tol:g} N s, recovered = not fallen {window:g} s after the push")
    with _pool() as pool:
        base = pool.map(push_trial, [_setting(c, d, window) for d, c in settings])
        baseline = {_key(d, c): b for (d, c), b in zip(settings, base)}
        tasks = [{"angle_deg": a, "duration_s": d, "cop_adaptation": c, "tol_ns": tol, "overrides": _setting(c, d, window)}
                 for d, c in settings if not baseline[_key(d, c)]["fell"] for a in angles]
        results = []
        for r in pool.imap_unordered(bisect_push, tasks):
            results.append(r)
            print(f"  {_key(r['duration_s'], r['cop_adaptation'])}, {r['angle_deg']:3d} deg: J_max {r['j_max_ns']:.1f} N s "
                  f"({r['f_max_n']:.0f} N), {len(r['trials'])} runs")
    for d, c in settings:
        b = baseline[_key(d, c)]
        if b["fell"]:
            print(f"  {_key(d, c)}: the unpushed baseline falls at {b['fell_at_s']:.2f} s ({b['reason']}): no J_max")
            results += [{"angle_deg": a, "duration_s": d, "cop_adaptation": c, "j_max_ns": None, "f_max_n": None,
                         "j_fell_ns": None, "censored": False, "tol_ns": tol, "trials": []} for a in angles]
    results.sort(key=lambda r: (r["duration_s"], not r["cop_adaptation"], r["angle_deg"]))
    wall = time.perf_counter() - t0
    fig = _plot_polar(out / "fig7_7_push_recovery.png", results, durations)
    runs = sum(len(r["trials"]) for r in results) + len(base)
    summary = {"quick": quick, "angles_deg": list(angles), "durations_s": list(durations), "bracket_ns": [0.0, J_HI_NS],
               "tol_ns": tol, "recovery_window_s": window, "push_after_s": PUSH_AFTER_S, "nocop_switch_s": NOCOP_SWITCH_S,
               "workers": WORKERS, "wall_s": wall, "runs": runs, "baseline": baseline, "results": results,
               "thesis": THESIS_PUSH}
    (out / "sweep.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    # the largest recovered forward push of the first duration, with CoP adaptation, as a full run
    look0 = {(r["angle_deg"], r["duration_s"], r["cop_adaptation"]): r for r in results}
    best = look0.get((angles[0], durations[0], True))
    reps = {}
    if best is not None and best["j_max_ns"]:
        name = f"largest-recovered-{angles[0]}deg-{durations[0]:g}s"
        reps[name] = _representative(out, name, dict(_setting(True, durations[0], window), **{
            "push.force_n": best["f_max_n"], "push.angle_deg": float(angles[0])}))
    (out / "results.json").write_text(json.dumps(reps, indent=2, default=float) + "\n")

    def cell(r: dict[str, Any] | None) -> str:
        if r is None or r["j_max_ns"] is None:
            return "-"
        s = f"{r['j_max_ns']:.1f} ({r['f_max_n']:.0f} N)"
        return (">= " + s) if r["censored"] else s

    look = {(r["angle_deg"], r["duration_s"], r["cop_adaptation"]): r for r in results}
    cols = [(d, c) for d, c in settings]
    lines = ["# Experiment: push recovery while running at 0.5 m/s (thesis 7.1, Fig. 7.7)", "",
             f"J_max = largest recovered impulse F dt [N s] (force in brackets); bisection on F over J in "
             f"[0, {J_HI_NS:g}] N s to {tol:g} N s; recovered = not fallen (docs/metrics.md) {window:g} s after the "
             f"push ends. Push on the torso CoM, world frame, starting mid left stance at "
             f"{push_start_s(_base_config(_setting(True, durations[0], window))):.3f} s. Angle: direction of the force, "
             "0 deg = forward, 90 deg = to the robot's left. Robot's own actuator limits.", "",
             "| angle [deg] | " + " | ".join(_key(d, c) for d, c in cols) + " |", "|---|" + "---|" * len(cols)]
    for a in angles:
        lines.append(f"| {a} | " + " | ".join(cell(look.get((a, d, c))) for d, c in cols) + " |")
    lines += ["", "Thesis (Fig. 7.7, text):", ""]
    lines += [f"- {k}: {v}" for k, v in THESIS_PUSH.items()]
    lines += ["", "Unpushed baselines over the same window:", ""]
    for k, b in baseline.items():
        lines.append(f"- {k}: " + (f"fell at {b['fell_at_s']:.2f} s ({b['reason']})" if b["fell"] else "no fall"))
    lines += ["", f"{runs} runs in {wall:.0f} s wall on {WORKERS} workers. Figure: {fig.name}. Every trial: sweep.json; "
              f"the largest recovered forward push as a full run (log, plots): {', '.join(reps) or 'none'}.",
              f"Command: `runsim experiment push-recovery{' --quick' if quick else ''}`. Reproduce one trial: "
              "`runsim mujoco run --duration 7 --set push.force_n=F --set push.angle_deg=A --set push.duration_s=DT`."]
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print(f"results in {out}/results.md ({wall:.0f} s)")
    return 0


def speed_trial(task: dict[str, Any]) -> dict[str, Any]:
    """One run from a standstill at v_ref = task['speed'] for task['duration_s'], with its diagnosis."""
    from runsim.sim.mujoco_run import simulate
    from runsim.analysis.robot_metrics import ACTUATORS

    cfg = _base_config({"planner.v_ref_mps": [float(task["speed"]), 0.0, 0.0], "duration_s": task["duration_s"],
                        "wbc.torque_limits": task["limits"]})
    out = simulate(cfg, record_frames=False)
    rows = out.log.rows
    D = {k: v[:rows] for k, v in out.log.data.items()}
    dt = float(out.log.attrs["dt_s"])
    q = D["qpos"][:, 3:7]  # base quaternion w x y z
    yaw = np.unwrap(np.arctan2(2 * (q[:, 0] * q[:, 3] + q[:, 1] * q[:, 2]), 1 - 2 * (q[:, 2] ** 2 + q[:, 3] ** 2)))
    yaw_rate = np.gradient(yaw, dt) if rows > 1 else np.zeros(rows)
    ratio = np.abs(D["torques"]) / out.tau_max
    last = slice(max(0, rows - int(0.5 / dt)), rows)
    sat = {ACTUATORS[j]: float(np.mean(ratio[last, j] > 0.99)) for j in range(12) if np.any(ratio[last, j] > 0.99)}
    t = D["t"][:, 0]
    win = t > t[-1] - 2.0
    return {"speed_mps": float(task["speed"]), "limits": task["limits"], "fell": bool(out.fell), "fell_at_s": out.fell_at_s,
            "reason": out.reason, "simulated_s": rows * dt, "mean_speed_last_2s_mps": float(np.mean(D["com_vel"][win, 0])),
            "max_abs_yaw_deg": float(np.degrees(np.max(np.abs(yaw)))), "max_abs_yaw_rate_dps": float(np.degrees(np.max(np.abs(yaw_rate)))),
            "yaw_at_end_deg": float(np.degrees(yaw[-1])), "max_torque_ratio": float(ratio.max()),
            "saturated_last_0.5s": sat, "wbc_not_ok_ticks": int(np.sum(D["wbc_status"][:, 0] != 0)),
            "planner_not_ok_ticks": int(np.sum(D["status"][:, 0] != 0)),
            "max_torso_tilt_deg": float(np.degrees(D["torso_tilt"][:, 0].max())), "wall_s": out.wall_s}


def _diagnose(r: dict[str, Any]) -> str:
    sat = ", ".join(f"{k} {100 * v:.0f} %" for k, v in sorted(r["saturated_last_0.5s"].items(), key=lambda kv: -kv[1]))
    return (f"{r['reason']} at {r['fell_at_s']:.2f} s; torso yaw up to {r['max_abs_yaw_deg']:.1f} deg "
            f"(rate {r['max_abs_yaw_rate_dps']:.0f} deg/s); actuators at their limit in the last 0.5 s: {sat or 'none'}; "
            f"WBC / planner failure ticks {r['wbc_not_ok_ticks']} / {r['planner_not_ok_ticks']}")


def top_speed(out: Path | None = None, quick: bool = False) -> int:
    """ch. 8: highest commanded speed that runs 10 s from a standstill (thesis: 2.1 m/s)."""
    out = make_run_dir("experiment-top-speed", out, plots=False)
    if quick:
        speeds, limits, dur = QUICK_SPEEDS_MPS, ("robot",), QUICK_SPEED_DURATION_S
    else:
        n = int(round((TOP_SPEED_MAX_MPS - TOP_SPEED_MIN_MPS) / TOP_SPEED_STEP_MPS)) + 1
        speeds = tuple(round(TOP_SPEED_MIN_MPS + i * TOP_SPEED_STEP_MPS, 3) for i in range(n))
        limits, dur = ("robot", "thesis"), TOP_SPEED_DURATION_S
    print(f"experiment top-speed: v_ref in {speeds[0]}..{speeds[-1]} m/s, {dur:g} s from a standstill, limits {limits}")
    t0 = time.perf_counter()
    tasks = [{"speed": v, "limits": lim, "duration_s": dur} for lim in limits for v in speeds]
    with _pool() as pool:
        runs = pool.map(speed_trial, tasks)
    wall = time.perf_counter() - t0
    summary: dict[str, Any] = {"quick": quick, "duration_s": dur, "speeds_mps": list(speeds), "wall_s": wall,
                               "workers": WORKERS, "thesis_top_speed_mps": THESIS_TOP_SPEED_MPS, "runs": runs, "top": {}}
    lines = ["# Experiment: top speed from a standstill (thesis ch. 8: up to 2.1 m/s, limited by the torso's yaw moment)", "",
             f"One run per commanded speed, constant v_ref from a standstill, {dur:g} s; top speed = highest v_ref that "
             "runs the whole time without falling with every lower grid speed also running.", "",
             "| v_ref [m/s] | " + " | ".join(f"{lim} limits: outcome | mean v_x last 2 s | max yaw [deg] | max torque ratio"
                                            for lim in limits) + " |",
             "|---|" + "---|---|---|---|" * len(limits)]
    by = {(r["limits"], r["speed_mps"]): r for r in runs}
    for v in speeds:
        cells = []
        for lim in limits:
            r = by[(lim, v)]
            cells += ["fell at %.2f s" % r["fell_at_s"] if r["fell"] else "10 s" if dur == 10 else f"{dur:g} s",
                      f"{r['mean_speed_last_2s_mps']:.2f}", f"{r['max_abs_yaw_deg']:.1f}", f"{r['max_torque_ratio']:.2f}"]
        lines.append(f"| {v:.1f} | " + " | ".join(cells) + " |")
    lines.append("")
    for lim in limits:
        top, first_fail = None, None
        for v in speeds:
            if by[(lim, v)]["fell"]:
                first_fail = by[(lim, v)]
                break
            top = v
        summary["top"][lim] = {"top_speed_mps": top, "first_failing": first_fail,
                               "diagnosis": _diagnose(first_fail) if first_fail else None,
                               "completed_speeds": [v for v in speeds if not by[(lim, v)]["fell"]]}
        lines.append(f"- **{lim} limits**: top speed {top if top is not None else '-'} m/s (thesis {THESIS_TOP_SPEED_MPS} m/s)"
                     + (f"; the first failing run, {first_fail['speed_mps']:.1f} m/s: {_diagnose(first_fail)}" if first_fail
                        else "; no run of the grid fell"))
    lines += ["", f"{len(runs)} runs in {wall:.0f} s wall on {WORKERS} workers. "
              f"Command: `runsim experiment top-speed{' --quick' if quick else ''}`."]
    (out / "sweep.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    # the top speed of the robot's limits (or the lowest speed) as a full run folder
    v_top = summary["top"][limits[0]]["top_speed_mps"] or speeds[0]
    name = f"v{v_top:g}-{limits[0]}-limits"
    reps = {name: _representative(out, name, {"planner.v_ref_mps": [float(v_top), 0.0, 0.0], "duration_s": dur,
                                              "wbc.torque_limits": limits[0]})}
    (out / "results.json").write_text(json.dumps(reps, indent=2, default=float) + "\n")
    lines[-1] += f" Every run: sweep.json; the top-speed run as a full run folder: {name}."
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines[-len(limits) - 2:]))
    print(f"results in {out}/results.md ({wall:.0f} s)")
    return 0
