"""Lateral-push lever of issue 12 (docs/mujoco_run.md, "Lateral pushes: torso roll damping while a
sideways push is recovered"): WbcSettings kd_torso_push, scheduled by the running controller's push
state, a *measured* sideways push (control::PushGateSettings, the run's [push_gate]): the planner's
lateral recovery switched on (with a lateral share of its footstep cost of at least
lateral_share_min, default 0) after a lateral CoM velocity change the WBC's planned contact forces
do not explain (lateral_dv_min_mps over window_s). CI-sized: single MuJoCo pushes mid left stance
at 3.155 s; the unpushed 2.75 m/s ramp (the gate's three tests run in the fast CI subset, ~4 s
together; C++: control_test RunningController.PushStateOpensOnlyAfterAMeasuredSidewaysPush)."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pytest.importorskip("runsim._core")

from runsim.experiments.robot import _base_config, push_overrides  # noqa: E402
from runsim.sim import mujoco_run  # noqa: E402

#: the push damping off; the robot runs' default (MujocoRunConfig.wbc) is roll 150 1/s
OFF = {"wbc.kd_torso_push": [0.0, 0.0, 0.0]}
#: the gate before the measured push: the footstep-cost share alone (lateral_share_min 0.5 as then; the
#: default 0 would leave the lateral recovery alone)
COST_ONLY = {"push_gate.lateral_dv_min_mps": 0.0, "push_gate.lateral_share_min": 0.5}


def _push_cfg(angle: float, duration: float, impulse: float, window: float, ov: dict):
    c = {"angle_deg": angle, "duration_s": duration, "cop_adaptation": True, "impulse_ns": impulse,
         "window_s": window, "require_converged": False, "push_after_s": 3.0, "nocop_switch_s": 2.0,
         "overrides": ov}
    return _base_config(push_overrides(c))


def _push_run(angle: float, duration: float, impulse: float, window: float, ov: dict):
    out = mujoco_run.simulate(_push_cfg(angle, duration, impulse, window, ov), record_frames=False)
    return out, {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}


def _gate_trace(cfg, ticks: int | None = None) -> dict:
    """Tick by tick (the C++ loop one tick per call): t, the planner's lateral recovery, the push
    state sent to the WBC, the measured lateral push dv (PushGateSettings); stops at a fall."""
    from runsim._core import mujoco as cmj

    st = mujoco_run.start_loop(cfg)
    loop, c = st.loop, st.loop.controller
    n = st.n_steps if ticks is None else ticks
    rows = []
    while loop.ticks < n and loop.status == cmj.LoopStatus.RUNNING:
        t = loop.ticks * cfg.sim.control_dt_s  # the tick's time (the controller's t = k dt)
        loop.run(1)
        rows.append((t, c.plan.lateral_recovery, c.push_state, c.lateral_push_dv, c.wbc.push_recovery))
    a = np.array(rows, dtype=float)
    assert np.array_equal(a[:, 2], a[:, 4]), "the WBC is told the push state"
    return {"t": a[:, 0], "lat": a[:, 1] > 0.5, "push": a[:, 2] > 0.5, "dv": a[:, 3],
            "mass": float(loop.controller_mass_kg), "dv_min": cfg.push_gate.lateral_dv_min_mps}


@pytest.mark.slow
def test_roll_damping_catches_a_right_push_that_falls_without():
    # 50 N s to the right (270 deg) in 0.2 s: without the push damping it falls; with the robot
    # runs' roll damping 150 1/s (kd_torso's 25 otherwise) no fall for 10 s after the push. Bit-identical before the
    # push (the push state is off in the unpushed gait); the torso's roll rate after the push is
    # smaller with it
    off, d0 = _push_run(270.0, 0.2, 50.0, 10.0, OFF)
    assert off.fell and off.fell_at_s < 5.0, (off.fell, off.fell_at_s)  # measured: 4.22 s
    on, d1 = _push_run(270.0, 0.2, 50.0, 10.0, {})
    assert not on.fell, on.reason
    t = d1["t"][:, 0]
    start = on.log.attrs["push_start_s"]
    before = t < start
    for k in ("qpos", "qvel", "torques"):
        assert np.array_equal(d1[k][before], d0[k][: before.sum()]), k
    w = (t >= start) & (t < start + 0.4)  # the push and the catching flight
    roll_on = np.abs(d1["qvel"][w, 3]).max()
    roll_off = np.abs(d0["qvel"][w[: len(d0["t"])], 3]).max()
    assert roll_on < 0.75 * roll_off, (roll_on, roll_off)  # measured: 2.63 vs 4.29 rad/s


def test_a_sideways_push_is_measured_as_its_impulse_over_the_mass_and_opens_the_gate():
    # 40 N s to the left in 0.2 s (= the window): the lateral velocity change the WBC's planned forces
    # do not explain peaks at J / m at the push's end (measured 1.00 m/s for 40 N s / 40.0 kg); before
    # the push it stays below half the threshold (measured 0.074 m/s, the start included). The
    # lateral recovery switches on during the push (measured 52 ms in, dv 0.21 m/s) and the push
    # state with it, latched while the recovery is on
    cfg = _push_cfg(90.0, 0.2, 40.0, 0.6, {})
    g = _gate_trace(cfg)
    start = 3.155
    assert g["t"][-1] > start + 0.7, "no fall in the trace"
    before, push = g["t"] < start, (g["t"] >= start) & (g["t"] < start + 0.25)
    assert np.abs(g["dv"][before]).max() < 0.5 * g["dv_min"]
    peak = g["dv"][push].max()
    assert peak == pytest.approx(40.0 / g["mass"], rel=0.08), (peak, g["mass"])
    assert not g["push"][before].any() and not g["lat"][before].any()
    on = int(np.argmax(g["lat"]))
    assert start < g["t"][on] < start + 0.2, g["t"][on]
    assert g["push"][on], "the push state opens at the recovery's switch-on"
    assert np.array_equal(g["push"][on:], g["lat"][on:])


def test_the_unpushed_fast_run_keeps_the_default_torso_gains():
    # the 2.75 m/s ramped top-speed run (0.25 m/s^2, robot limits) switches the lateral recovery on
    # by itself (measured at 10.23 s, mostly lateral footstep cost, dv -0.03 m/s): the footstep-cost
    # gate alone opened the roll damping there and the run lost 'held' (2.59 m/s mean over the hold
    # instead of 2.67); the measured push keeps it shut (its dv stays below 0.10 m/s, measured 0.086)
    ramp = {"schedule": {"acc_mps2": 0.25, "segments": [{"t_s": 0.0, "gait": "running", "v_mps": [2.75, 0.0, 0.0]}]},
            "duration_s": 10.5, "wbc.torque_limits": "robot"}
    g = _gate_trace(_base_config(ramp))
    assert g["lat"].any(), "the unpushed run enters the lateral recovery"
    assert not g["push"].any()
    assert np.abs(g["dv"][g["t"] > 1.0]).max() < 0.5 * g["dv_min"]
    on = int(np.argmax(g["lat"]))
    old = _gate_trace(_base_config({**ramp, **COST_ONLY}), ticks=on + 1)
    assert len(old["t"]) == on + 1
    assert np.array_equal(old["lat"], g["lat"][: on + 1])  # the same run up to the switch-on
    assert old["push"][on], "the footstep-cost gate alone opens the damping without a push"


@pytest.mark.slow
def test_forward_push_keeps_the_default_torso_gains_under_the_share_gate():
    # 100 N s forward in 0.8 s switches the lateral recovery on ~0.6 s after the push starts with a
    # footstep cost that is almost all fore-aft (lateral share ~0): under push_gate.lateral_share_min
    # 0.5 the push state stays off and the run is bit-identical with and without kd_torso_push
    share = {"push_gate.lateral_share_min": 0.5}
    _, d0 = _push_run(0.0, 0.8, 100.0, 1.5, {**OFF, **share})
    _, d1 = _push_run(0.0, 0.8, 100.0, 1.5, share)
    for k in ("qpos", "qvel", "torques"):
        assert np.array_equal(d0[k], d1[k]), k
    g = _gate_trace(_push_cfg(0.0, 0.8, 100.0, 1.5, share))
    assert g["lat"].any() and not g["push"].any()


def test_a_diagonal_push_opens_the_gate_that_the_share_kept_shut():
    # 35 N s at 30 deg (forward-left) in 0.2 s: measured as 0.44 m/s sideways (35 sin 30 / 40.0 kg =
    # 0.44); the recovery switches on 100 ms into the push with a lateral share below 0.5, so the
    # share gate kept the damping off; the default (lateral_share_min 0, the measured push alone)
    # opens it at the switch-on
    cfg = _push_cfg(30.0, 0.2, 35.0, 0.4, {})
    g = _gate_trace(cfg)
    start = 3.155
    push = (g["t"] >= start) & (g["t"] < start + 0.25)
    assert g["dv"][push].max() == pytest.approx(35.0 * 0.5 / g["mass"], rel=0.08)
    on = int(np.argmax(g["lat"]))
    assert start < g["t"][on] < start + 0.2 and g["push"][on]
    old = _gate_trace(_push_cfg(30.0, 0.2, 35.0, 0.4, {"push_gate.lateral_share_min": 0.5}), ticks=on + 1)
    assert old["lat"][on] and not old["push"].any()
