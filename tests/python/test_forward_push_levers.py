"""Forward-push lever of issue 12 (docs/mujoco_run.md, "Forward pushes: speed re-anchoring and
what else was measured"), off by default, in the closed loop: the planner's speed re-anchoring
(planner.reanchor_on_error). CI-sized: a 50 N s forward push in 0.2 s mid left stance at
3.155 s and 1.5 s after it."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
pytest.importorskip("runsim._core")

from runsim.experiments.robot import _base_config, push_overrides  # noqa: E402
from runsim.sim import mujoco_run  # noqa: E402

PUSH = {"angle_deg": 0.0, "duration_s": 0.2, "cop_adaptation": True, "impulse_ns": 50.0, "window_s": 1.5,
        "require_converged": False, "push_after_s": 3.0, "nocop_switch_s": 2.0}


def _push_run(**ov):
    cfg = _base_config(push_overrides({**PUSH, "overrides": ov}))
    out = mujoco_run.simulate(cfg, record_frames=False)
    return cfg, out, {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}


@pytest.mark.slow
def test_reanchoring_takes_the_pushed_speed_as_command_and_ramps_back():
    # no fall; before the push bit-identical to the run without it (the unpushed gait stays below
    # reanchor_dv_mps); the push raises the effective command (the logged v_cmd) to the measured
    # forward speed, which then returns towards 0.5 m/s at no more than reanchor_decel_mps2 on the
    # ticks that do not re-anchor
    cfg, out, d = _push_run(**{"planner.reanchor_on_error": True})
    _, out0, d0 = _push_run()
    assert not out.fell and not out0.fell, (out.reason, out0.reason)
    t = d["t"][:, 0]
    before = t < out.log.attrs["push_start_s"]
    for k in ("qpos", "qvel", "torques", "v_cmd"):
        assert np.array_equal(d[k][before], d0[k][before]), k
    v = d["v_cmd"][:, 0]
    assert np.all(d["v_cmd"][:, 1] == 0.0), "the lateral command stays the command's"
    i_max = int(np.argmax(v))
    assert v[i_max] > 0.5 + cfg.planner.reanchor_dv_mps, v[i_max]
    assert abs(v[i_max] - d["com_vel"][i_max - 1: i_max + 1, 0]).min() < 0.05  # the measured speed
    dv = np.diff(v[i_max:])
    ramp = dv[np.abs(dv) < cfg.planner.reanchor_dv_mps]  # the ticks that do not re-anchor
    assert np.all(ramp <= 1e-12) and np.all(ramp >= -cfg.planner.reanchor_decel_mps2 * 1e-3 - 1e-12)
    assert v[-1] < v[i_max] - 0.3  # on its way back


@pytest.mark.slow
def test_forward_pitch_stiffness_delays_the_fall_of_a_forward_push():
    # 70 N s forward in 0.2 s (main with the lateral recovery on: 65 N s is recovered with and
    # without the option, 70 falls with both): the default falls 0.7 s after the push ends (4.03 s),
    # with the torso's pitch stiffness 1500 instead of 800 while it leans forward
    # (wbc.kp_torso_pitch_forward) it is still running 1.5 s after the push (it falls at 4.96 s)
    PUSH70 = dict(PUSH, impulse_ns=70.0)
    for kp in (0.0, 1500.0):
        cfg = _base_config(push_overrides({**PUSH70, "overrides": {"wbc.kp_torso_pitch_forward": kp}}))
        out = mujoco_run.simulate(cfg, record_frames=False)
        assert out.fell == (kp == 0.0), (kp, out.reason)
