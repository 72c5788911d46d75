"""Lateral-push lever of issue 12 (docs/mujoco_run.md, "Lateral pushes: torso roll damping while a
sideways push is recovered"): WbcSettings kd_torso_push, scheduled by the running controller's push
state (the planner's lateral recovery switched on by a mostly lateral footstep cost,
push_lateral_share_min). CI-sized: single MuJoCo pushes mid left stance at 3.155 s."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pytest.importorskip("runsim._core")

from runsim.experiments.robot import _base_config, push_overrides  # noqa: E402
from runsim.sim import mujoco_run  # noqa: E402

#: the push damping off; the robot runs' default (MujocoRunConfig.wbc) is roll 150 1/s
OFF = {"wbc.kd_torso_push": [0.0, 0.0, 0.0]}


def _push_run(angle: float, duration: float, impulse: float, window: float, ov: dict):
    c = {"angle_deg": angle, "duration_s": duration, "cop_adaptation": True, "impulse_ns": impulse,
         "window_s": window, "require_converged": False, "push_after_s": 3.0, "nocop_switch_s": 2.0,
         "overrides": ov}
    cfg = _base_config(push_overrides(c))
    out = mujoco_run.simulate(cfg, record_frames=False)
    return out, {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}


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


@pytest.mark.slow
def test_forward_push_keeps_the_default_torso_gains():
    # 100 N s forward in 0.8 s switches the lateral recovery on ~0.6 s after the push starts with a
    # footstep cost that is almost all fore-aft (lateral share ~0 < push_lateral_share_min): the
    # push state stays off and the run is bit-identical with and without kd_torso_push
    _, d0 = _push_run(0.0, 0.8, 100.0, 1.5, OFF)
    _, d1 = _push_run(0.0, 0.8, 100.0, 1.5, {})
    for k in ("qpos", "qvel", "torques"):
        assert np.array_equal(d0[k], d1[k]), k
