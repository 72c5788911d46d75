"""Robot experiments of thesis ch. 7.1 and ch. 8 in MuJoCo, on the sweep engine (runsim.sweep):
``runsim experiment push-recovery``, ``top-speed`` and ``monte-carlo`` (docs/mujoco_run.md,
docs/sweeps.md). Every trial is a row of a Parquet table in the experiment's folder; a rerun
with ``--out DIR --resume`` skips the trials that finished, Ctrl-C keeps them.

**Recovered** (docs/metrics.md, "Recovered"): the run does not fall (docs/metrics.md, "Fell") for
``window_s`` = 10 s after the push ends, and at the end of that window it runs converged again
(docs/metrics.md, "Converged": the last three steps' footstep adjustments within 1 mm of each
other and the last stride's mean velocity within 0.05 m/s of the command). Each trial is
simulated exactly until the window ends (or the fall).

Push recovery (thesis 7.1, Fig. 7.7). Running forward at 0.5 m/s from a standstill (default run
config, robot's own limits), the torso is pushed (runsim.sim.mujoco_run.PushConfig) in the
middle of the first left stance at or after ``push_after_s`` = 3.0 s, i.e. at 3.155 s. For each
direction (24 every 15 deg, 0 deg = forward, 90 deg = to the robot's left), duration (0.2 s,
0.8 s) and with / without CoP adaptation the largest recoverable impulse J = F dt is found in
two steps, with no monotonicity assumed over the bracket:

1. **coarse grid**: J = 10, 20, ... 200 N s, every level simulated (and the unpushed baseline J =
   0 of each duration and CoP setting); ``J_ok`` = the largest level below the first level that
   is not recovered; the levels above that first failure that *are* recovered are reported as
   **non-monotone** (in the table, the figure and the Parquet summary), not hidden;
2. **refinement**: bisection between ``J_ok`` and that first failure to ``tol_ns`` = 1 N s
   (4 rounds; within a 10 N s cell recoverability is assumed monotone).

``J_max`` is the refined ``J_ok``: every tested impulse up to it is recovered. A setting whose
baseline is not recovered has no J_max; one whose every level is recovered is censored (>= 200).
The four baselines (one per duration and CoP setting) run first: a setting whose baseline is not
recovered has no J_max whatever its coarse levels give, so its coarse grid is not simulated
(``PushSweep.skip_failed_baseline``, default on; the table says "coarse grid not run" and its
non-monotone levels are "not tested", never "none"). With it off the grid runs and every
recovered level of such a setting is listed as non-monotone (the first failure is J = 0).
Shared prefix (docs/sweeps.md, "Shared prefix"): the trials of one CoP setting share their
unpushed run up to the push's earliest tick (3.0 s); on a forked worker it is simulated once per
worker (:func:`push_prepare`) and each trial continues a copy of it, with the same result bit for
bit as a straight run (column ``prefix_shared_s``: the simulated time taken from it).

Without CoP adaptation the run starts with it (from a standstill the CoM starts between the feet
and needs the CoP in the left foot's box) and switches to a planner without it at the left
touch-down at ``nocop_switch_s`` = 2.0 s (PlannerSwitchConfig). Its unpushed run does not meet
"converged" (footstep adjustments scattering by ~20 mm), so those settings count a push as
recovered when it does not fall through the window (``PushSweep.nocop_require_converged``).

Top speed (thesis ch. 8: up to 2.1 m/s, limited by the torso's yaw moment). One run per commanded
speed, 0.5 ... 3.0 m/s, from a standstill: the command ramps at 0.25 m/s^2 (a [schedule]) and is
then held 10 s, with the robot's own limits and the thesis's 1000 N m; and the same grid with the
command stepped at t = 0 (the planner's v_ref, no schedule; robot limits), judged over the 10 s
after ``STEP_SETTLE_S`` = 2 s. Held = no fall and a mean speed over the hold of at least 0.95 of
the command; top speed = the highest speed held with every lower grid speed also held; the first
failing speed is diagnosed (fall reason, torso yaw, saturated actuators, WBC and planner failures).

Monte Carlo (robustness at 0.5 m/s). N trials, each drawing (``numpy.random.default_rng(seed)``,
in the main process, so each trial's config holds its draws): model mass x U(0.9, 1.1), torso CoM
offset U(-2, 2) cm per axis, floor friction U(0.5, 1.0), CoM noise std U(0, 5) mm and velocity
noise std U(0, 0.05) m/s, a one-tick actuation delay with probability 1/2, and a push (angle
U(0, 360) deg, impulse U(0, 40) N s, duration U(0.2, 0.8) s) at 3.155 s; success = recovered.
The success rate is reported with a 95 % Wilson interval, overall and per factor (quintile bins).
The model errors, noise and delay are ``[perturb]`` (runsim.sim.perturb), applied by the closed
loop with the model errors unknown to the controller; each row says whether the loop applied them
(``perturb_applied``) and whether the robot fell before the push (``fell_before_push``).
The drawn floor friction is unknown to the controller: it is told ``controller_mu`` (default
:data:`MC_CONTROLLER_MU` = 1, the nominal floor; ``sim.floor_friction``, with the floor that times
``perturb.floor_friction`` = drawn / controller_mu, so the floor is the drawn one whatever it is
told). Told 0.5, the distribution's lowest, its WBC runs the yaw-momentum task of a low-friction
floor (wbc.low_friction_mu): measured in docs/mujoco_run.md, "Monte Carlo: the friction the
controller is told".
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import time
from collections import OrderedDict
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from runsim.config.base import from_dict, to_dict
from runsim.record.log import make_run_dir, start_run
from runsim.sweep.jobs import PRELOAD_MUJOCO

__all__ = ["PushSweep", "PUSH_SWEEP", "QUICK_PUSH_SWEEP", "THESIS_PUSH", "THESIS_PUSH_MAX", "push_start_s", "push_trial",
           "push_recovery", "speed_trial", "top_speed", "mc_trial", "mc_push_config", "monte_carlo", "draw_mc_configs", "wilson",
           "coarse_brackets", "recovered"]

ANGLES_DEG = tuple(range(0, 360, 15))
TOP_SPEED_MIN_MPS, TOP_SPEED_MAX_MPS, TOP_SPEED_STEP_MPS = 0.5, 3.0, 0.25
#: top speed: the command ramps from a standstill at this rate ([schedule] acc_mps2) ...
TOP_SPEED_ACC_MPS2 = 0.25
#: ... then holds the speed this long; held = no fall and a mean measured speed over the hold of
#: at least TOP_SPEED_HELD_RATIO of the command
TOP_SPEED_HOLD_S = 10.0
TOP_SPEED_HELD_RATIO = 0.95
QUICK_SPEEDS_MPS = (0.5, 1.0, 1.5)
#: top speed with a stepped command (issue 11: "a ramped v_ref from standstill (and a step)"): v_ref
#: at the speed from t = 0 (no [schedule]); held is judged over the hold after this settling time
STEP_SETTLE_S = 2.0
QUICK_SPEED_ACC_MPS2, QUICK_SPEED_HOLD_S = 1.0, 2.0
#: a trial that runs longer than this many times its simulated time is killed (recorded as timeout)
TIMEOUT_PER_SIM_S = 30.0

#: Thesis 7.1 / Fig. 7.7 (values given in the text; the rest is only in the polar plot).
THESIS_PUSH = {
    "dt=0.2 s, with CoP": "max 74 N s (370 N) forward (345 deg); lateral slightly lower, right side larger",
    "dt=0.2 s, without CoP": "lower than with CoP, especially backwards (180 deg)",
    "dt=0.8 s, with CoP": "max 113 N s (141 N) forward (0 deg); much larger than 0.2 s longitudinally",
    "dt=0.8 s, without CoP": "about as for 0.2 s",
}
#: The thesis's stated maxima with CoP adaptation: duration -> (J [N s], angle [deg]).
THESIS_PUSH_MAX = {0.2: (74.0, 345.0), 0.8: (113.0, 0.0)}
THESIS_TOP_SPEED_MPS = 2.1


@dataclass(frozen=True)
class PushSweep:
    """The push-recovery design (module docstring)."""

    angles_deg: tuple[int, ...] = ANGLES_DEG
    durations_s: tuple[float, ...] = (0.2, 0.8)
    cop: tuple[bool, ...] = (True, False)
    coarse_step_ns: float = 10.0
    j_hi_ns: float = 200.0
    tol_ns: float = 1.0
    window_s: float = 10.0
    #: a setting whose unpushed baseline is not recovered has no J_max: do not simulate its coarse grid
    #: (False: simulate it, and list its recovered levels as non-monotone)
    skip_failed_baseline: bool = True
    require_converged: bool = True
    #: without CoP adaptation the unpushed run does not converge by the 1 mm rule (its footstep
    #: adjustments scatter by ~20 mm around ~65 mm on main), so with False (the default) those settings
    #: count a push as recovered when it does not fall through the window; said in the table and figure
    nocop_require_converged: bool = False
    push_after_s: float = 3.0
    nocop_switch_s: float = 2.0

    def levels(self) -> list[float]:
        n = int(math.floor(self.j_hi_ns / self.coarse_step_ns + 1e-9))
        out = [round(self.coarse_step_ns * k, 6) for k in range(1, n + 1)]
        if out[-1] < self.j_hi_ns:
            out.append(self.j_hi_ns)
        return out


PUSH_SWEEP = PushSweep()
#: --quick: 2 directions, 0.2 s, with CoP, coarse 40 N s to 120 N s, refined to 10 N s, 1.5 s window
#: without the convergence condition (too short to re-converge): a smoke test of the machinery.
QUICK_PUSH_SWEEP = PushSweep(angles_deg=(0, 180), durations_s=(0.2,), cop=(True,), coarse_step_ns=40.0, j_hi_ns=120.0,
                             tol_ns=10.0, window_s=1.5, require_converged=False)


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


def _engine() -> Any:
    from runsim.sweep.engine import Engine
    from runsim.sweep.jobs import engine_defaults

    return Engine(**engine_defaults())


def _out(name: str, out: Path | None, quick: bool) -> Path:
    # a stable default folder (not a timestamp), so that the same call resumes
    return make_run_dir(name, out if out is not None else Path("runs") / (name + ("-quick" if quick else "")), plots=False)


# --- the recovery test shared by push-recovery and monte-carlo -----------------------------------
def push_overrides(c: dict[str, Any]) -> dict[str, Any]:
    """MujocoRunConfig overrides of a push trial config (keys of :func:`push_trial`)."""
    dt, j = float(c["duration_s"]), float(c["impulse_ns"])
    ov: dict[str, Any] = {"push.after_s": float(c["push_after_s"]), "push.duration_s": dt, "push.stance_foot": "left",
                          "push.force_n": j / dt, "push.angle_deg": float(c["angle_deg"])}
    if not c["cop_adaptation"]:
        ov.update({"planner_switch.enabled": True, "planner_switch.after_s": float(c["nocop_switch_s"]),
                   "planner_switch.cop_adaptation": False})
    for k, v in c.get("perturb", {}).items():
        ov[f"perturb.{k}"] = v
    ov.update(c.get("overrides", {}))  # any other run-config keys of a trial (e.g. com_estimator.enabled)
    cfg = _base_config(ov)
    ov["duration_s"] = round(push_start_s(cfg) + dt + float(c["window_s"]), 6)
    return ov


def recovered(fell: bool, converged: bool, require_converged: bool) -> bool:
    """docs/metrics.md, "Recovered": no fall through the window and (if required) converged at its end."""
    return (not fell) and (converged or not require_converged)


# --- the shared unpushed prefix of push trials (docs/sweeps.md, "Shared prefix") ------------------
#: run-config keys a push acts through: every other key is part of a prefix's key
_PUSH_ONLY_KEYS = ("name", "duration_s", "push.force_n", "push.angle_deg", "push.duration_s")
#: prefixes kept per worker (least recently used dropped): a push sweep has one per CoP setting
PREFIX_CACHE_SIZE = 4


@dataclass
class _Prefix:
    state: Any  # runsim.sim.mujoco_run.RunState advanced to its push's earliest tick, never further
    ticks: int
    capacity: int
    pid: int  # the process that built it: only a forked child of it may continue it
    build_wall_s: float


_PREFIXES: "OrderedDict[str, _Prefix]" = OrderedDict()


def prefix_key(cfg: Any) -> str:
    """What the unpushed prefix of a push run depends on: the whole run config except the push's
    force, angle and duration and the run's length (and name). Two runs with the same key are
    identical up to the push's earliest tick (t >= push.after_s), bit for bit."""
    from runsim.sweep.trial import canonical_json

    data = to_dict(cfg)
    for key in _PUSH_ONLY_KEYS:
        node = data
        *parents, leaf = key.split(".")
        for part in parents:
            node = node[part]
        node.pop(leaf, None)
    return canonical_json(data)


def push_prepare(config: dict[str, Any]) -> None:
    """Worker-side hook (runsim.sweep.trial, ``fn.prepare``): before the fork of a push trial, make
    sure this worker holds the trial's unpushed prefix: its closed loop built without a push, with
    log rows for the whole trial, and run to just before the push may start. The forked child then
    continues that loop (:func:`_simulate_push`); the worker's own copy is never advanced further."""
    from runsim.sim.mujoco_run import advance_loop, n_steps_of, start_loop

    cfg = _base_config(push_overrides(config))
    key = prefix_key(cfg)
    need = n_steps_of(cfg)
    hit = _PREFIXES.get(key)
    if hit is not None and hit.capacity >= need and hit.pid == os.getpid():
        _PREFIXES.move_to_end(key)
        return
    t0 = time.perf_counter()
    bare = dataclasses.replace(cfg, push=dataclasses.replace(cfg.push, force_n=0.0))
    state = start_loop(bare, capacity=need)
    advance_loop(state, state.loop.push_earliest_tick)
    _PREFIXES[key] = _Prefix(state=state, ticks=int(state.loop.ticks), capacity=need, pid=os.getpid(),
                             build_wall_s=time.perf_counter() - t0)
    _PREFIXES.move_to_end(key)
    while len(_PREFIXES) > PREFIX_CACHE_SIZE:
        _PREFIXES.popitem(last=False)


def _simulate_push(cfg: Any) -> tuple[Any, float]:
    """(RunOutcome, simulated seconds taken from a shared prefix): the run of cfg, continued from
    this process's copy of a prefix of its key when there is one (a forked child of the worker that
    built it), else a straight run; both give the same outcome and log, bit for bit
    (tests/python/test_push_prefix.py)."""
    from runsim._core import mujoco as cmj
    from runsim.sim.mujoco_run import advance_loop, finish_loop, loop_settings, n_steps_of, simulate

    key = prefix_key(cfg)
    need = n_steps_of(cfg)
    pre = _PREFIXES.pop(key, None)  # used once: this copy of it is advanced now
    if pre is None or pre.pid == os.getpid() or pre.capacity < need or pre.state.loop.ticks != pre.ticks:
        if pre is not None:
            _PREFIXES[key] = pre  # the builder's own copy (thread mode): left as it is
        return simulate(cfg, record_frames=False), 0.0
    st = pre.state
    res = st.loop.set_push(loop_settings(cfg).push)
    if res != cmj.SetPushStatus.OK:
        raise RuntimeError(f"shared prefix: set_push refused: {cmj.to_string(res)}")
    st.cfg, st.n_steps, st.log.n_steps, st.wall_s = cfg, need, need, 0.0
    advance_loop(st)
    return finish_loop(st, record_frames=False), pre.ticks * cfg.sim.control_dt_s


def _run_recovery(c: dict[str, Any], shared_prefix: bool = False) -> dict[str, Any]:
    from runsim.analysis import metrics
    from runsim.analysis.robot_metrics import robot_steps
    from runsim.sim.mujoco_run import FRICTION_OBSERVER_ATTRS, simulate

    cfg = _base_config(push_overrides(c))
    if shared_prefix:
        out, prefix_s = _simulate_push(cfg)
    else:
        out, prefix_s = simulate(cfg, record_frames=False), 0.0
    a = out.log.attrs
    rows = out.log.rows
    data = {k: v[:rows] for k, v in out.log.data.items()}
    steps = robot_steps(data, cfg.planner.n_preview, cfg.planner.z_td_des_m)
    conv = metrics.convergence(steps, data, np.asarray(cfg.planner.v_ref_mps[:2]), cfg.planner.phase_time_s, out.fell)
    mv = conv.get("mean_velocity_last_stride_mps") or [math.nan, math.nan]
    start = push_start_s(cfg)
    end = start + float(c["duration_s"])
    return {"impulse_ns": float(c["impulse_ns"]), "force_n": float(cfg.push.force_n), "fell": bool(out.fell),
            "fell_at_s": out.fell_at_s, "fell_after_push_end_s": None if out.fell_at_s is None else out.fell_at_s - end,
            "fell_before_push": out.fell_at_s is not None and out.fell_at_s <= start,
            "reason": out.reason, "push_start_s": a.get("push_start_s") or start, "push_end_s": a.get("push_end_s") or end,
            "planner_switch_s": a.get("planner_switch_s"), "simulated_s": rows * float(a["dt_s"]), "steps": len(steps),
            "converged_at_end": bool(conv["converged"]), "final_adjustment_mm": None if conv["final_adjustment_m"] is None
            else 1e3 * conv["final_adjustment_m"], "mean_vx_last_stride_mps": float(mv[0]),
            "mean_vy_last_stride_mps": float(mv[1]),
            "recovered": recovered(bool(out.fell), bool(conv["converged"]), bool(c["require_converged"])),
            "perturb_applied": a.get("perturb_applied") is not None, "sim_wall_s": out.wall_s,
            "prefix_shared_s": prefix_s,
            **({k: a.get(k) for k in FRICTION_OBSERVER_ATTRS} if cfg.friction_observer.enabled else {})}


def push_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """One push: config {angle_deg, duration_s, cop_adaptation, impulse_ns, window_s,
    require_converged, push_after_s, nocop_switch_s}; whether it was recovered, and why not.

    In a forked trial (the engine's default) the run continues the worker's shared unpushed prefix
    (:func:`push_prepare`, run by the engine before the fork); ``prefix_shared_s`` says how many
    simulated seconds came from it and ``sim_wall_s`` is the wall time of the rest. Every other
    column equals that of a straight run (``--no-isolate``), bit for bit."""
    return _run_recovery(config, shared_prefix=True)


push_trial.preload = PRELOAD_MUJOCO  # type: ignore[attr-defined]
push_trial.prepare = push_prepare  # type: ignore[attr-defined]


def _requires_converged(sw: PushSweep, cop: bool) -> bool:
    return sw.require_converged and (cop or sw.nocop_require_converged)


def _criterion(sw: PushSweep) -> str:
    """The recovery criterion of a sweep, in words (table, figure, console)."""
    txt = f"no fall for {sw.window_s:g} s after the push"
    if sw.require_converged:
        txt += " and converged"
        if False in sw.cop and not sw.nocop_require_converged:
            txt += " (without CoP: no fall only, its unpushed run does not converge to 1 mm)"
    return txt


def _trial_config(sw: PushSweep, angle: float, dt: float, cop: bool, j: float) -> dict[str, Any]:
    return {"angle_deg": float(angle) if j > 0 else 0.0, "duration_s": float(dt), "cop_adaptation": bool(cop),
            "impulse_ns": float(j), "window_s": sw.window_s, "require_converged": _requires_converged(sw, cop),
            "push_after_s": sw.push_after_s, "nocop_switch_s": sw.nocop_switch_s}


def coarse_brackets(levels: list[float], ok: dict[float, bool]) -> dict[str, Any]:
    """From the coarse grid's outcomes (impulse -> recovered, every level present): the bracket
    (J_ok, first failure) and the recovered levels above the first failure (non-monotone)."""
    first_fail = next((j for j in levels if not ok[j]), None)
    if first_fail is None:
        return {"lo": levels[-1], "hi": None, "censored": True, "non_monotone": []}
    lo = max([0.0] + [j for j in levels if j < first_fail])
    return {"lo": lo, "hi": first_fail, "censored": False, "non_monotone": [j for j in levels if j > first_fail and ok[j]]}


def _key(dt_push: float, cop: bool) -> str:
    return f"dt={dt_push:g} s, {'with' if cop else 'without'} CoP"


def push_recovery(out: Path | None = None, quick: bool = False, sweep: PushSweep | None = None) -> int:
    """ch. 7.1: largest recoverable push impulse per direction while running at 0.5 m/s (Fig. 7.7)."""
    from runsim.sweep.store import ResultStore
    from runsim.sweep.trial import Trial, fn_name

    sw = sweep or (QUICK_PUSH_SWEEP if quick else PUSH_SWEEP)
    out = _out("experiment-push-recovery", out, quick)
    store = ResultStore(out)
    name = fn_name(push_trial)
    levels = sw.levels()
    settings = [(a, d, c) for d in sw.durations_s for c in sw.cop for a in sw.angles_deg]
    sim_s = 3.2 + max(sw.durations_s) + sw.window_s
    timeout = TIMEOUT_PER_SIM_S * sim_s
    print(f"experiment push-recovery: {len(sw.angles_deg)} directions x {len(sw.durations_s)} durations x CoP "
          f"{list(sw.cop)}; coarse J = {levels[0]:g}..{levels[-1]:g} N s, refined to {sw.tol_ns:g} N s; recovered = "
          f"{_criterion(sw)}; folder {out}")
    t0 = time.perf_counter()
    all_ids: list[str] = []
    with _engine() as eng:
        workers = eng.n_workers

        def trial(a: float, d: float, c: bool, j: float) -> Trial:
            return Trial(name, _trial_config(sw, a, d, c, j), 0)

        base = {(d, c): trial(0, d, c, 0.0) for d in sw.durations_s for c in sw.cop}
        stage = eng.run(push_trial, list(base.values()), store, desc="push: baselines", timeout_s=timeout)
        all_ids += list(stage.rows)
        rows = dict(stage.rows)
        base_ok = {k: bool(rows[t.id].get("recovered")) for k, t in base.items()}
        # a setting whose baseline is not recovered has no J_max whatever its coarse levels give: with
        # skip_failed_baseline its coarse grid is not simulated (reported as such, not as "no non-monotone level")
        run_settings = [(a, d, c) for a, d, c in settings if base_ok[(d, c)] or not sw.skip_failed_baseline]
        coarse = {(a, d, c, j): trial(a, d, c, j) for a, d, c in run_settings for j in levels}
        stage = eng.run(push_trial, list(coarse.values()), store, desc="push: coarse grid", timeout_s=timeout)
        all_ids += list(stage.rows)
        rows.update(stage.rows)
        results: dict[tuple[float, float, bool], dict[str, Any]] = {}
        for a, d, c in settings:
            r: dict[str, Any] = {"angle_deg": a, "duration_s": d, "cop_adaptation": c,
                                 "baseline_recovered": base_ok[(d, c)], "coarse_skipped": False}
            if (a, d, c) not in run_settings:
                r.update({"lo": None, "hi": None, "censored": False, "non_monotone": [], "coarse": {},
                          "coarse_skipped": True, "trials": 1})
                results[(a, d, c)] = r
                continue
            r["trials"] = len(levels) + 1
            oks = {j: bool(rows[coarse[(a, d, c, j)].id].get("recovered")) for j in levels}
            bad = [j for j in levels if rows[coarse[(a, d, c, j)].id]["status"] != "ok"]
            if bad:
                r.update({"lo": None, "hi": None, "censored": False, "non_monotone": [], "failed_trials": bad})
            elif not r["baseline_recovered"]:
                # the first failure is J = 0: every recovered level is above it (non-monotone)
                r.update({"lo": None, "hi": 0.0, "censored": False, "non_monotone": [j for j in levels if oks[j]]})
            else:
                r.update(coarse_brackets(levels, oks))
            r["coarse"] = oks
            results[(a, d, c)] = r
        # refinement: bisection rounds over every open bracket at once
        rnd = 0
        while True:
            open_ = [k for k, r in results.items() if r["lo"] is not None and r["hi"] is not None
                     and r["hi"] - r["lo"] > sw.tol_ns + 1e-9]
            if not open_:
                break
            rnd += 1
            mids = {k: trial(k[0], k[1], k[2], round(0.5 * (results[k]["lo"] + results[k]["hi"]), 6)) for k in open_}
            st = eng.run(push_trial, list(mids.values()), store, desc=f"push: refinement {rnd}", timeout_s=timeout)
            all_ids += list(st.rows)
            for k, t in mids.items():
                row = st.rows[t.id]
                results[k]["trials"] += 1
                if row["status"] != "ok":
                    results[k].setdefault("failed_trials", []).append(t.config["impulse_ns"])
                    results[k]["hi"] = results[k]["lo"]  # stop refining it; reported
                elif row["recovered"]:
                    results[k]["lo"] = t.config["impulse_ns"]
                else:
                    results[k]["hi"] = t.config["impulse_ns"]
    wall = time.perf_counter() - t0
    trials_table = store.consolidate(order=all_ids, name="push_trials.parquet")
    summary = _push_summary(out, sw, results, levels)
    fig = _plot_polar(out / "fig7_7_push_recovery.png", summary, sw)
    n_ok = sum(1 for r in store.table(order=all_ids).column("status").to_pylist() if r == "ok")
    lines = _push_markdown(sw, summary, levels, len(all_ids), wall, workers, fig, quick)
    (out / "results.md").write_text("\n".join(lines) + "\n")
    (out / "results.json").write_text(json.dumps({"sweep": asdict(sw), "levels_ns": levels, "results": summary,
                                                  "trials": len(all_ids), "trials_ok": n_ok, "wall_s": wall,
                                                  "workers": workers, "thesis": THESIS_PUSH}, indent=2, default=float) + "\n")
    print(f"push-recovery: {len(all_ids)} trials ({n_ok} ok) in {wall:.0f} s on {workers} workers; "
          f"tables {trials_table.name}, push_recovery.parquet; results in {out}/results.md")
    return 0


def _push_summary(out: Path, sw: PushSweep, results: dict[Any, dict[str, Any]], levels: list[float]) -> list[dict[str, Any]]:
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = []
    for (a, d, c), r in sorted(results.items(), key=lambda kv: (kv[0][1], not kv[0][2], kv[0][0])):
        j = r["lo"] if r["lo"] is not None else None
        rows.append({"angle_deg": float(a), "duration_s": d, "cop_adaptation": c, "j_max_ns": j,
                     "f_max_n": None if j is None else j / d, "j_fell_ns": r["hi"], "censored": r["censored"],
                     "baseline_recovered": r["baseline_recovered"], "coarse_skipped": r["coarse_skipped"],
                     "non_monotone_ns": json.dumps(r["non_monotone"]),
                     "n_non_monotone": len(r["non_monotone"]), "trials": r["trials"],
                     "failed_trials_ns": json.dumps(r.get("failed_trials", [])),
                     "coarse_recovered": json.dumps({f"{k:g}": v for k, v in r["coarse"].items()})})
    pq.write_table(pa.Table.from_pylist(rows), out / "push_recovery.parquet")
    return rows


def _cell(r: dict[str, Any] | None) -> str:
    if r is None:
        return "-"
    nm = json.loads(r["non_monotone_ns"])
    also = (" *also " + ", ".join(f"{v:g}" for v in nm)) if nm else ""
    if not r["baseline_recovered"]:
        return "baseline not recovered" + (" (coarse grid not run)" if r["coarse_skipped"] else also)
    if r["j_max_ns"] is None:
        return "trial failed"
    s = f"{r['j_max_ns']:.1f} ({r['f_max_n']:.0f} N)"
    if r["censored"]:
        s = ">= " + s
    return s + also


def _push_markdown(sw: PushSweep, summary: list[dict[str, Any]], levels: list[float], n: int, wall: float, workers: int,
                   fig: Path, quick: bool) -> list[str]:
    cols = [(d, c) for d in sw.durations_s for c in sw.cop]
    look = {(r["angle_deg"], r["duration_s"], r["cop_adaptation"]): r for r in summary}
    lines = ["# Experiment: push recovery while running at 0.5 m/s (thesis 7.1, Fig. 7.7)", "",
             f"J_max = largest impulse F dt [N s] (force in brackets) with every tested impulse up to it recovered: coarse "
             f"grid {levels[0]:g}..{levels[-1]:g} N s every {sw.coarse_step_ns:g} N s, then bisection to {sw.tol_ns:g} N s "
             f"below the first failing level. Recovered = {_criterion(sw)} (docs/metrics.md). '*also X' = "
             "non-monotone: recovered at X N s although a smaller coarse level failed. Push on the torso CoM, world "
             "frame, mid left stance at 3.155 s; 0 deg = forward, 90 deg = the robot's left. Robot's own limits.", "",
             "| angle [deg] | " + " | ".join(_key(d, c) for d, c in cols) + " |", "|---|" + "---|" * len(cols)]
    for a in sw.angles_deg:
        lines.append(f"| {a} | " + " | ".join(_cell(look.get((float(a), d, c))) for d, c in cols) + " |")
    nm = [r for r in summary if r["n_non_monotone"]]
    skipped = [r for r in summary if r["coarse_skipped"]]
    lines += ["", f"Non-monotone settings: {len(nm)} of {len(summary)}."
              + (f" Not tested: the {len(skipped)} settings whose unpushed baseline is not recovered (they have no J_max "
                 "whatever their coarse levels give, so their coarse grid was not simulated: PushSweep.skip_failed_baseline)."
                 if skipped else ""), "", "Thesis (Fig. 7.7, text):", ""]
    lines += [f"- {k}: {v}" for k, v in THESIS_PUSH.items()]
    for d, (j, ang) in THESIS_PUSH_MAX.items():
        ours = [r for r in summary if r["duration_s"] == d and r["cop_adaptation"] and r["j_max_ns"] is not None]
        if ours:
            best = max(ours, key=lambda r: r["j_max_ns"])
            fwd = look.get((0.0, d, True))
            lines.append(f"- dt = {d:g} s with CoP: thesis {j:g} N s at {ang:g} deg; ours max {best['j_max_ns']:.1f} N s at "
                         f"{best['angle_deg']:g} deg, forward {fwd['j_max_ns'] if fwd else '-'} N s")
    lines += ["", f"{n} trials in {wall:.0f} s wall on {workers} workers. Figure: {fig.name}. Tables: push_trials.parquet "
              "(every trial), push_recovery.parquet (one row per direction, duration, CoP).",
              f"Command: `runsim experiment push-recovery{' --quick' if quick else ''}` (resume: add `--out DIR --resume`)."]
    return lines


def _plot_polar(path: Path, summary: list[dict[str, Any]], sw: PushSweep) -> Path:
    """Fig. 7.7: J_max per direction, one polar panel per push duration, with and without CoP; the
    thesis's stated values beside ours (its two numbers as stars, its statements under each panel:
    the rest of Fig. 7.7 is only in the thesis's plot). Censored directions (every level recovered)
    are triangles at the grid's top, non-monotone levels crosses; a setting without J_max is named."""
    from runsim.plots import pointmass as plots

    plt = plots._plt()
    durations = sw.durations_s
    fig, axes = plt.subplots(1, len(durations), subplot_kw={"projection": "polar"}, figsize=(5.8 * len(durations), 6.6))
    axes = np.atleast_1d(axes)
    for ax, dt_push, tag in zip(axes, durations, "abcdefgh"):
        for cop, style in ((True, "-o"), (False, "--s")):
            if cop not in sw.cop:
                continue
            name = "with" if cop else "without"
            mine = [r for r in summary if r["duration_s"] == dt_push and r["cop_adaptation"] == cop]
            rs = sorted((r for r in mine if r["j_max_ns"] is not None), key=lambda r: r["angle_deg"])
            if not rs:
                why = ("baseline not recovered" + ("; coarse grid not run" if any(r["coarse_skipped"] for r in mine) else "")
                       if mine and not any(r["baseline_recovered"] for r in mine) else "trials failed")
                ax.plot([], [], style, label=f"{name} CoP (ours): no J_max ({why})")
                continue
            th = np.radians([r["angle_deg"] for r in rs] + [rs[0]["angle_deg"]])
            j = [r["j_max_ns"] for r in rs] + [rs[0]["j_max_ns"]]
            line, = ax.plot(th, j, style, ms=3, label=f"{name} CoP (ours)")
            cen = [(math.radians(r["angle_deg"]), r["j_max_ns"]) for r in rs if r["censored"]]
            if cen:
                ax.plot(*zip(*cen), "^", color=line.get_color(), ms=6, label=f"{name} CoP: censored (>= {sw.j_hi_ns:g} N s)")
            nm = [(math.radians(r["angle_deg"]), v) for r in mine for v in json.loads(r["non_monotone_ns"])]
            if nm:
                ax.plot(*zip(*nm), "x", color=line.get_color(), ms=5,
                        label=f"{name} CoP: recovered above a failure (non-monotone)")
        if dt_push in THESIS_PUSH_MAX:
            j, ang = THESIS_PUSH_MAX[dt_push]
            ax.plot(math.radians(ang), j, "k*", ms=12, label=f"thesis, with CoP: {j:g} N s at {ang:g} deg ({j / dt_push:.0f} N)")
            ax.annotate(f"thesis {j:g}", (math.radians(ang), j), textcoords="offset points", xytext=(6, 6), fontsize=7)
        said = [f"{'with' if c else 'without'} CoP: {THESIS_PUSH[_key(dt_push, c)]}" for c in (True, False)
                if _key(dt_push, c) in THESIS_PUSH]
        ax.set_title(f"({tag}) dt = {dt_push:g} s: J_max [N s]", fontsize=10)
        ax.set_theta_zero_location("E")
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.08))
        if said:
            ax.text(0.5, -0.42, "thesis (text): " + "\n".join(said), transform=ax.transAxes, ha="center", va="top",
                    fontsize=6.5, wrap=True)
    fig.suptitle(f"Largest recoverable push impulse at 0.5 m/s (Fig. 7.7), push mid left stance\nrecovered = "
                 f"{_criterion(sw)}; 0 deg = forward, 90 deg = left",
                 fontsize=9)
    fig.subplots_adjust(bottom=0.36, top=0.86, wspace=0.35)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


# --- top speed ------------------------------------------------------------------------------------
def speed_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """One run from a standstill: the command ramps at config['acc_mps2'] to config['speed_mps'],
    then holds it for config['hold_s'] ([schedule]); the outcome with its diagnosis."""
    from runsim.analysis.robot_metrics import ACTUATORS
    from runsim.sim.mujoco_run import simulate

    v, acc, hold = float(config["speed_mps"]), float(config["acc_mps2"]), float(config["hold_s"])
    start = config.get("start", "ramp")
    if start == "step":  # v_ref stepped at t = 0 (the planner's own v_ref, no schedule); hold after settling
        ramp = STEP_SETTLE_S
        cfg = _base_config({"planner.v_ref_mps": [v, 0.0, 0.0], "duration_s": ramp + hold,
                            "wbc.torque_limits": config["limits"]})
    else:
        ramp = v / acc
        cfg = _base_config({"schedule": {"acc_mps2": acc, "segments": [{"t_s": 0.0, "gait": "running",
                                                                         "v_mps": [v, 0.0, 0.0]}]},
                            "duration_s": ramp + hold, "wbc.torque_limits": config["limits"]})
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
    win = t >= ramp - 1e-9  # the hold
    peak = np.max(ratio, axis=0)
    mean_hold = float(np.mean(D["com_vel"][win, 0])) if np.any(win) else float("nan")
    completed = (not out.fell) and rows * dt >= ramp + hold - 0.5 * dt
    return {"speed_mps": v, "limits": config["limits"], "start": start, "fell": bool(out.fell),
            "fell_at_s": out.fell_at_s, "reason": out.reason, "simulated_s": rows * dt,
            "held": bool(completed and mean_hold >= TOP_SPEED_HELD_RATIO * v),
            "mean_speed_hold_mps": mean_hold,
            "max_abs_yaw_deg": float(np.degrees(np.max(np.abs(yaw)))),
            "max_abs_yaw_rate_dps": float(np.degrees(np.max(np.abs(yaw_rate)))),
            "yaw_at_end_deg": float(np.degrees(yaw[-1])), "max_torque_ratio": float(ratio.max()),
            "max_torque_ratio_actuator": ACTUATORS[int(np.argmax(peak))],
            "saturated_last_0.5s": json.dumps(sat), "wbc_not_ok_ticks": int(np.sum(D["wbc_status"][:, 0] != 0)),
            "planner_not_ok_ticks": int(np.sum(D["status"][:, 0] != 0)),
            "max_torso_tilt_deg": float(np.degrees(D["torso_tilt"][:, 0].max())), "sim_wall_s": out.wall_s}


speed_trial.preload = PRELOAD_MUJOCO  # type: ignore[attr-defined]


def _diagnose(r: dict[str, Any]) -> str:
    if not r["fell"]:
        return (f"no fall, but the mean speed over the hold is {r['mean_speed_hold_mps']:.2f} m/s, below "
                f"{TOP_SPEED_HELD_RATIO:g} of the command; torso yaw up to {r['max_abs_yaw_deg']:.1f} deg; peak torque "
                f"ratio {r['max_torque_ratio']:.2f} ({r['max_torque_ratio_actuator']})")
    sat = json.loads(r["saturated_last_0.5s"])
    s = ", ".join(f"{k} {100 * v:.0f} %" for k, v in sorted(sat.items(), key=lambda kv: -kv[1]))
    return (f"{r['reason']} at {r['fell_at_s']:.2f} s; torso yaw up to {r['max_abs_yaw_deg']:.1f} deg "
            f"(rate {r['max_abs_yaw_rate_dps']:.0f} deg/s); actuators at their limit in the last 0.5 s: {s or 'none'}; "
            f"WBC / planner failure ticks {r['wbc_not_ok_ticks']} / {r['planner_not_ok_ticks']}")


def _top_of(speeds: tuple[float, ...], rows: dict[float, dict[str, Any]]) -> tuple[dict[str, Any], str, str]:
    """Top speed of one series (speed -> trial row): the highest speed held with every lower one
    held, the first failing run diagnosed. Returns its summary entry and, for results.md, the top
    speed as text and the sentence on the first failing run."""
    top, fail = None, None
    for v in speeds:
        r = rows[v]
        if r["status"] != "ok" or not r["held"]:
            fail = r
            break
        top = v
    ok_fail = fail is not None and fail["status"] == "ok"
    entry = {"top_speed_mps": top, "first_failing_speed_mps": fail["cfg.speed_mps"] if fail else None,
             "diagnosis": _diagnose(fail) if ok_fail else None,
             "held_speeds": [v for v in speeds if rows[v].get("held")]}
    after = ((f"; the first failing run, {fail['cfg.speed_mps']:.2f} m/s: "
              + (_diagnose(fail) if ok_fail else f"trial {fail['status']}: {fail['error']}"))
             if fail else "; every run of the grid was held")
    return entry, f"{top if top is not None else '-'} m/s", after


def _representative(out: Path, name: str, overrides: dict[str, Any]) -> dict[str, Any]:
    """One full run folder (log.npz, results, plots) of a sweep's notable setting."""
    from runsim.sim.mujoco_run import run_main

    cfg = _base_config(dict(overrides, name=name))
    run_dir = start_run(name, out / name, cfg, 0, {"job": "experiment", "run": name})
    return run_main(run_dir, cfg)["results"]  # type: ignore[no-any-return]


def top_speed(out: Path | None = None, quick: bool = False) -> int:
    """ch. 8: highest commanded speed held 10 s from a standstill without falling (thesis: 2.1 m/s).

    The command ramps from a standstill at TOP_SPEED_ACC_MPS2 (a [schedule]) and is then held for
    TOP_SPEED_HOLD_S; held = no fall and the mean measured speed over the hold at least
    TOP_SPEED_HELD_RATIO of the command."""
    from runsim.sweep.store import ResultStore
    from runsim.sweep.trial import Trial, fn_name

    out = _out("experiment-top-speed", out, quick)
    if quick:
        speeds, limits, acc, dur = QUICK_SPEEDS_MPS, ("robot",), QUICK_SPEED_ACC_MPS2, QUICK_SPEED_HOLD_S
    else:
        n = int(round((TOP_SPEED_MAX_MPS - TOP_SPEED_MIN_MPS) / TOP_SPEED_STEP_MPS)) + 1
        speeds = tuple(round(TOP_SPEED_MIN_MPS + i * TOP_SPEED_STEP_MPS, 3) for i in range(n))
        limits, acc, dur = ("robot", "thesis"), TOP_SPEED_ACC_MPS2, TOP_SPEED_HOLD_S
    print(f"experiment top-speed: the command ramps at {acc:g} m/s^2 from a standstill to {speeds[0]}..{speeds[-1]} m/s, "
          f"then holds {dur:g} s; limits {limits}; folder {out}")
    store = ResultStore(out)
    trials = [Trial(fn_name(speed_trial), {"speed_mps": v, "limits": lim, "acc_mps2": acc, "hold_s": dur}, 0)
              for lim in limits for v in speeds]
    # the same grid with the command stepped at t = 0 (robot limits), the start used before the ramp
    steps = [Trial(fn_name(speed_trial), {"speed_mps": v, "limits": limits[0], "acc_mps2": acc, "hold_s": dur,
                                          "start": "step"}, 0) for v in speeds]
    t0 = time.perf_counter()
    with _engine() as eng:
        workers = eng.n_workers
        res = eng.run(speed_trial, trials + steps, store, desc="top speed",
                      timeout_s=TIMEOUT_PER_SIM_S * (dur + max(speeds[-1] / acc, STEP_SETTLE_S)))
    wall = time.perf_counter() - t0
    store.consolidate(order=[t.id for t in trials + steps], name="speed_trials.parquet")
    by = {(t.config["limits"], t.config["speed_mps"]): res.rows[t.id] for t in trials}
    by_step = {t.config["speed_mps"]: res.rows[t.id] for t in steps}
    summary: dict[str, Any] = {"quick": quick, "hold_s": dur, "acc_mps2": acc, "held_ratio": TOP_SPEED_HELD_RATIO,
                               "speeds_mps": list(speeds), "wall_s": wall,
                               "workers": workers, "thesis_top_speed_mps": THESIS_TOP_SPEED_MPS, "top": {}}
    lines = ["# Experiment: top speed from a standstill (thesis ch. 8: up to 2.1 m/s, limited by the torso's yaw moment)", "",
             f"One run per commanded speed: from a standstill the command ramps at {acc:g} m/s^2 ([schedule]) to the speed, "
             f"then holds it {dur:g} s; held = no fall and a mean measured speed over the hold of at least "
             f"{TOP_SPEED_HELD_RATIO:g} of the command; top speed = the highest speed held with every lower grid speed "
             "also held.", "",
             "| v_ref [m/s] | " + " | ".join(f"{lim} limits: outcome | mean v_x over the hold | max yaw [deg] | max torque ratio"
                                            for lim in limits) + " |",
             "|---|" + "---|---|---|---|" * len(limits)]
    for v in speeds:
        cells = []
        for lim in limits:
            r = by[(lim, v)]
            if r["status"] != "ok":
                cells += [f"trial {r['status']}", "-", "-", "-"]
                continue
            cells += ["fell at %.2f s" % r["fell_at_s"] if r["fell"] else (f"held {dur:g} s" if r["held"] else "too slow"),
                      f"{r['mean_speed_hold_mps']:.2f}", f"{r['max_abs_yaw_deg']:.1f}", f"{r['max_torque_ratio']:.2f}"]
        lines.append(f"| {v:.2f} | " + " | ".join(cells) + " |")
    lines.append("")
    for lim in limits:
        summary["top"][lim], top, after = _top_of(speeds, {v: by[(lim, v)] for v in speeds})
        lines.append(f"- **{lim} limits**: top speed {top} (thesis {THESIS_TOP_SPEED_MPS} m/s){after}")
    entry, top, after = _top_of(speeds, by_step)
    summary["top_step"] = {limits[0]: entry}
    lines.append(f"- **stepped command** ({limits[0]} limits; v_ref at the speed from t = 0, held judged over the "
                 f"{dur:g} s after {STEP_SETTLE_S:g} s): top speed {top}{after}")
    lines += ["", f"{len(trials) + len(steps)} runs in {wall:.0f} s wall on {workers} workers. Table: speed_trials.parquet. "
              f"Command: `runsim experiment top-speed{' --quick' if quick else ''}`."]
    (out / "sweep.json").write_text(json.dumps(summary, indent=2, default=float) + "\n")
    v_top = summary["top"][limits[0]]["top_speed_mps"] or speeds[0]
    name = f"v{v_top:g}-{limits[0]}-limits"
    reps = {name: _representative(out, name, {"schedule": {"acc_mps2": acc, "segments": [
        {"t_s": 0.0, "gait": "running", "v_mps": [float(v_top), 0.0, 0.0]}]}, "duration_s": v_top / acc + dur,
        "wbc.torque_limits": limits[0]})}
    (out / "results.json").write_text(json.dumps({**summary, "runs": reps}, indent=2, default=float) + "\n")
    lines[-1] += f" The top-speed run as a full run folder: {name}."
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines[-len(limits) - 3:]))
    print(f"results in {out}/results.md ({wall:.0f} s)")
    return 0


# --- Monte Carlo --------------------------------------------------------------------------------
#: The factors of a Monte-Carlo trial: name -> (how it is drawn, its config key)
MC_FACTORS = {
    "mass_scale": "U(0.9, 1.1)", "torso_com_dx_m": "U(-0.02, 0.02)", "torso_com_dy_m": "U(-0.02, 0.02)",
    "torso_com_dz_m": "U(-0.02, 0.02)", "floor_friction": "U(0.5, 1.0)", "com_noise_m": "U(0, 0.005)",
    "com_vel_noise_mps": "U(0, 0.05)", "actuation_delay_ticks": "0 or 1, p = 1/2", "push_angle_deg": "U(0, 360)",
    "push_impulse_ns": "U(0, 40)", "push_duration_s": "U(0.2, 0.8)",
}


#: The floor friction a Monte-Carlo trial's controller is told by default (sim.floor_friction): the
#: nominal floor; the drawn value it does not know (module docstring). 0.5 (the lowest drawn, which a
#: controller made for those floors could know) was measured and is no better (docs/mujoco_run.md).
MC_CONTROLLER_MU = 1.0


def draw_mc_configs(n: int, seed: int, window_s: float = 10.0, require_converged: bool = True,
                    overrides: dict[str, Any] | None = None,
                    controller_mu: float = MC_CONTROLLER_MU) -> list[dict[str, Any]]:
    """The n trial configs of a Monte-Carlo run (module docstring); the same (n, seed) gives the same list.
    ``overrides``: run-config keys set in every trial (dotted, e.g. {"com_estimator.enabled": False});
    ``controller_mu``: the floor friction the controller is told (the drawn floor is the same whatever it is)."""
    if not (0.0 < controller_mu <= 5.0):
        raise ValueError(f"controller_mu: must be in (0, 5], got {controller_mu!r}")
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        f = {"mass_scale": rng.uniform(0.9, 1.1), "torso_com_dx_m": rng.uniform(-0.02, 0.02),
             "torso_com_dy_m": rng.uniform(-0.02, 0.02), "torso_com_dz_m": rng.uniform(-0.02, 0.02),
             "floor_friction": rng.uniform(0.5, 1.0), "com_noise_m": rng.uniform(0.0, 0.005),
             "com_vel_noise_mps": rng.uniform(0.0, 0.05), "actuation_delay_ticks": int(rng.integers(0, 2)),
             "push_angle_deg": rng.uniform(0.0, 360.0), "push_impulse_ns": rng.uniform(0.0, 40.0),
             "push_duration_s": rng.uniform(0.2, 0.8)}
        f = {k: round(float(v), 6) if not isinstance(v, int) else v for k, v in f.items()}
        c = {"factors": f, "window_s": window_s, "require_converged": require_converged, "push_after_s": 3.0}
        if controller_mu != 1.0:  # only then: the default's trial configs (and ids) stay as before
            c["controller_mu"] = float(controller_mu)
        if overrides:
            c["overrides"] = dict(overrides)
        out.append(c)
    return out


def mc_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """One Monte-Carlo trial: the push and perturbations of config['factors']; seed = the noise seed."""
    return _run_recovery(mc_push_config(config, seed))


def mc_push_config(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """The push-trial config (keys of :func:`push_trial`, plus perturb and overrides) of a Monte-Carlo
    trial config. The controller is told the floor friction config['controller_mu'] (1.0 if absent) and
    the floor is the drawn one: sim.floor_friction = controller_mu, perturb.floor_friction = drawn /
    controller_mu."""
    f = config["factors"]
    told = float(config.get("controller_mu", 1.0))
    c = {"angle_deg": f["push_angle_deg"], "duration_s": f["push_duration_s"], "cop_adaptation": True,
         "impulse_ns": f["push_impulse_ns"], "window_s": config["window_s"], "require_converged": config["require_converged"],
         "push_after_s": config["push_after_s"], "nocop_switch_s": 2.0,
         "perturb": {"mass_scale": f["mass_scale"], "torso_com_offset_m": [f["torso_com_dx_m"], f["torso_com_dy_m"],
                                                                           f["torso_com_dz_m"]],
                     "floor_friction": f["floor_friction"] / told, "com_noise_m": f["com_noise_m"],
                     "com_vel_noise_mps": f["com_vel_noise_mps"], "actuation_delay_ticks": f["actuation_delay_ticks"],
                     "seed": int(seed)}, "overrides": {"sim.floor_friction": told, **config.get("overrides", {})}}
    return c


mc_trial.preload = PRELOAD_MUJOCO  # type: ignore[attr-defined]


def wilson(k: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95 % Wilson score interval of a success rate k / n ((nan, nan) for n = 0)."""
    if n == 0:
        return math.nan, math.nan
    p = k / n
    den = 1.0 + z * z / n
    mid = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, mid - half), min(1.0, mid + half)


def _per_factor(rows: list[dict[str, Any]], bins: int = 5) -> dict[str, list[dict[str, Any]]]:
    out: dict[str, list[dict[str, Any]]] = {}
    ok = np.array([bool(r["recovered"]) for r in rows])
    for name in MC_FACTORS:
        x = np.array([float(r[f"cfg.factors.{name}"]) for r in rows])
        if name == "actuation_delay_ticks":
            edges = [(v, v) for v in sorted(set(x.tolist()))]
        else:
            q = np.quantile(x, np.linspace(0, 1, bins + 1)) if len(x) else np.zeros(bins + 1)
            edges = [(float(q[i]), float(q[i + 1])) for i in range(bins)]
        cells = []
        for i, (lo, hi) in enumerate(edges):
            sel = (x == lo) if lo == hi else ((x >= lo) & ((x <= hi) if i == len(edges) - 1 else (x < hi)))
            k, n = int(ok[sel].sum()), int(sel.sum())
            lo_ci, hi_ci = wilson(k, n)
            cells.append({"lo": lo, "hi": hi, "n": n, "success": k, "rate": k / n if n else math.nan,
                          "ci95": [lo_ci, hi_ci]})
        out[name] = cells
    return out


def _plot_mc(path: Path, per: dict[str, list[dict[str, Any]]], overall: tuple[float, float, float]) -> Path:
    from runsim.plots import pointmass as plots

    plt = plots._plt()
    names = list(per)
    cols = 4
    rows_n = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows_n, cols, figsize=(3.4 * cols, 2.6 * rows_n), sharey=True)
    axes = np.atleast_1d(axes).reshape(-1)
    for ax, name in zip(axes, names):
        cells = [c for c in per[name] if c["n"]]
        x = [0.5 * (c["lo"] + c["hi"]) for c in cells]
        y = [c["rate"] for c in cells]
        err = [[c["rate"] - c["ci95"][0] for c in cells], [c["ci95"][1] - c["rate"] for c in cells]]
        ax.errorbar(x, y, yerr=err, fmt="o-", ms=3, capsize=2)
        ax.axhspan(overall[1], overall[2], color="0.85", zorder=0)
        ax.set_title(f"{name} ({MC_FACTORS[name]})", fontsize=7)
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    for ax in axes[len(names):]:
        ax.axis("off")
    fig.suptitle(f"Monte Carlo at 0.5 m/s: success rate per factor (95 % Wilson intervals; grey: overall "
                 f"{100 * overall[0]:.0f} % [{100 * overall[1]:.0f}, {100 * overall[2]:.0f}])", fontsize=9)
    fig.tight_layout()
    return plots._save(fig, path)


def monte_carlo(out: Path | None = None, quick: bool = False, n: int | None = None, seed: int = 0,
                overrides: dict[str, Any] | None = None, controller_mu: float = MC_CONTROLLER_MU) -> int:
    """Robustness at 0.5 m/s: N random trials (model errors, friction, noise, delay, a push); success rate."""
    import pyarrow.parquet as pq

    from runsim.sweep.store import ResultStore
    from runsim.sweep.trial import Trial, fn_name

    n = n if n is not None else (4 if quick else 1000)
    window = 1.5 if quick else 10.0
    out = _out("experiment-monte-carlo", out, quick)
    configs = draw_mc_configs(n, seed, window_s=window, require_converged=not quick, overrides=overrides,
                              controller_mu=controller_mu)
    trials = [Trial(fn_name(mc_trial), c, i) for i, c in enumerate(configs)]
    print(f"experiment monte-carlo: {n} trials at 0.5 m/s (seed {seed}); recovered = no fall for {window:g} s after the "
          f"push{'' if quick else ' and converged'}; folder {out}")
    store = ResultStore(out)
    t0 = time.perf_counter()
    with _engine() as eng:
        workers = eng.n_workers
        res = eng.run(mc_trial, trials, store, desc="monte carlo", timeout_s=TIMEOUT_PER_SIM_S * (4.0 + window))
    wall = time.perf_counter() - t0
    table = store.consolidate(order=[t.id for t in trials], name="mc_trials.parquet")
    rows = [r for r in pq.read_table(table).to_pylist() if r["status"] == "ok"]
    k = sum(1 for r in rows if r["recovered"])
    early = sum(1 for r in rows if r["fell_before_push"])
    # issue 12's success: no fall through the window, whether or not the footstep adjustments settle
    # to within 1 mm (under sensing noise they scatter by more; docs/metrics.md, "Success rate")
    k_nf = sum(1 for r in rows if not r["fell"])
    lo_nf, hi_nf = wilson(k_nf, len(rows))
    lo, hi = wilson(k, len(rows))
    rate = k / len(rows) if rows else math.nan
    per = _per_factor(rows) if rows else {}
    applied = sum(1 for r in rows if r["perturb_applied"])
    fig = _plot_mc(out / "fig_monte_carlo.png", per, (rate, lo, hi)) if rows else None
    lines = ["# Experiment: Monte-Carlo robustness at 0.5 m/s", "",
             f"{len(res.rows)} trials ({len(rows)} ok, {len(res.rows) - len(rows)} failed to run), seed {seed}. Success = "
             f"recovered (docs/metrics.md): no fall for {window:g} s after the push{'' if quick else ' and converged'}.", "",
             f"**Success rate: {100 * rate:.1f} % ({k} of {len(rows)}), 95 % Wilson interval [{100 * lo:.1f}, {100 * hi:.1f}] %**",
             "", f"No fall for {window:g} s after the push (converged or not): {100 * k_nf / max(len(rows), 1):.1f} % "
             f"({k_nf} of {len(rows)}), 95 % Wilson interval [{100 * lo_nf:.1f}, {100 * hi_nf:.1f}] %.", "", f"Model errors, friction, noise and delay applied by the closed loop in {applied} of {len(rows)} trials"
             + ("" if applied == len(rows) else " (runsim.sim.perturb hooks not called by the loop yet: only the push acts)"),
             "", f"Fell before the push (the model errors, noise and delay alone): {early} of {len(rows)}.",
             "", f"The controller is told a floor friction of {controller_mu:g} (sim.floor_friction), not the drawn one.",
             "", "| factor | drawn | bins: success rate [95 % CI] (n) |", "|---|---|---|"]
    for name, cells in per.items():
        txt = "; ".join(f"{c['lo']:.3g}..{c['hi']:.3g}: {100 * c['rate']:.0f} % [{100 * c['ci95'][0]:.0f}, "
                        f"{100 * c['ci95'][1]:.0f}] ({c['n']})" for c in cells if c["n"])
        lines.append(f"| {name} | {MC_FACTORS[name]} | {txt} |")
    lines += ["", f"{len(trials)} trials in {wall:.0f} s wall on {workers} workers. Table: mc_trials.parquet; figure: "
              f"{fig.name if fig else '-'}. Command: `runsim experiment monte-carlo{' --quick' if quick else ''}`."]
    (out / "results.md").write_text("\n".join(lines) + "\n")
    (out / "results.json").write_text(json.dumps({"n": n, "seed": seed, "controller_mu": controller_mu,
                                                  "ok": len(rows), "success": k, "rate": rate,
                                                  "fell_before_push": early, "no_fall": k_nf,
                                                  "no_fall_rate": k_nf / len(rows) if rows else math.nan,
                                                  "no_fall_ci95": [lo_nf, hi_nf],
                                                  "ci95": [lo, hi], "perturb_applied": applied, "per_factor": per,
                                                  "factors": MC_FACTORS, "wall_s": wall, "workers": workers},
                                                 indent=2, default=float) + "\n")
    print("\n".join(lines[4:9]))
    print(f"results in {out}/results.md ({wall:.0f} s)")
    return 0
