"""The Monte Carlo's floor friction and what the controller is told of it (issue 12).

* A Monte-Carlo trial's floor is the drawn friction whatever the controller is told (by default the
  nominal 1, runsim.experiments.robot.MC_CONTROLLER_MU; the default's trial configs carry no key).
* Told a floor below wbc.low_friction_mu, the WBC runs the vertical angular-momentum task with its
  low-friction pair; on the nominal floor it stays as wbc.w_yaw_momentum says (off).
* Closed loop, CI-sized: trial 173 of the default Monte Carlo (seed 0: floor 0.539, torso CoM
  moved by (-1.7, 1.1, 0.3) cm, mass x 0.96, CoM noise 4.9 mm / 0.006 m/s, no delay) fell by torso
  tilt at 2.94 s, before its push, with the controller told the nominal floor (main 69535cc); told
  0.5 it runs. Since the lateral recovery (on in robot runs) told 1 no longer falls in 4 s, but its
  soles slip about 3x more per stance (median) than told 0.5: the test asserts that contrast. Docs: docs/mujoco_run.md, "Monte Carlo: the friction the controller is told".
"""

from __future__ import annotations

import numpy as np
import pytest

from runsim.config.base import from_dict
from runsim.config.wbc import to_settings
from runsim.experiments import robot as exp
from runsim.sim import mujoco_run


def test_mc_floor_is_the_drawn_one_whatever_the_controller_is_told():
    assert exp.MC_CONTROLLER_MU == 1.0 and "controller_mu" not in exp.draw_mc_configs(3, 0)[2]
    f = exp.draw_mc_configs(3, 0)[2]["factors"]["floor_friction"]
    for told in (0.5, 1.0, 0.8):
        c = exp.draw_mc_configs(3, 0, controller_mu=told)[2]
        assert c["factors"]["floor_friction"] == f  # the same draws
        pc = exp.mc_push_config(c, 2)
        cfg = exp._base_config(exp.push_overrides(pc))
        assert cfg.sim.floor_friction == told
        assert cfg.sim.floor_friction * cfg.perturb.floor_friction == pytest.approx(f, rel=1e-15)
    # a config without the key tells the nominal floor
    c = exp.draw_mc_configs(3, 0)[2]
    assert exp._base_config(exp.push_overrides(exp.mc_push_config(c, 2))).sim.floor_friction == 1.0
    with pytest.raises(ValueError, match="controller_mu"):
        exp.draw_mc_configs(1, 0, controller_mu=0.0)


def test_low_friction_floor_turns_the_yaw_momentum_task_on():
    nominal = from_dict(mujoco_run.MujocoRunConfig, {})
    low = from_dict(mujoco_run.MujocoRunConfig, {"sim": {"floor_friction": 0.5}})
    s1, s05 = to_settings(nominal.wbc, nominal.sim), to_settings(low.wbc, low.sim)
    assert not s1.low_friction and s1.yaw_momentum_weight == nominal.wbc.w_yaw_momentum == 0.0
    assert s05.low_friction and s05.mu == 0.5
    assert s05.yaw_momentum_weight == low.wbc.w_yaw_momentum_low_friction > 0.0
    assert s05.yaw_momentum_damping == low.wbc.kd_yaw_momentum_low_friction
    never = from_dict(mujoco_run.MujocoRunConfig, {"sim": {"floor_friction": 0.5}, "wbc": {"low_friction_mu": 0.0}})
    assert to_settings(never.wbc, never.sim).yaw_momentum_weight == 0.0


MC_TRIAL = 173       # of draw_mc_configs(n, 0): fell at 2.94 s told mu = 1 (no push yet)
MC_TRIAL_S = 4.0     # simulated; the push (1.2 N s) is left out


def _trial_173_slips(told: float):
    """Trial 173 without its push, the controller told `told`: (fell, reason, slip per stance [m])."""
    from runsim.analysis.robot_metrics import stance_slip

    c = exp.draw_mc_configs(MC_TRIAL + 1, 0, controller_mu=told)[MC_TRIAL]
    pc = {**exp.mc_push_config(c, MC_TRIAL), "impulse_ns": 0.0}
    ov = exp.push_overrides(pc)
    ov.update({"duration_s": MC_TRIAL_S, "push.force_n": 0.0})
    cfg = exp._base_config(ov)
    assert cfg.sim.floor_friction == told
    assert cfg.sim.floor_friction * cfg.perturb.floor_friction == pytest.approx(0.538668)
    out = mujoco_run.simulate(cfg, record_frames=False)
    data = {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}
    return out.fell, f"fell at {out.fell_at_s} s: {out.reason}", [x["slip_m"] for x in stance_slip(data)]


@pytest.mark.slow
def test_mc_trial_173_runs_when_told_the_lowest_floor():
    fell, why, slip = _trial_173_slips(0.5)
    assert not fell, why
    assert len(slip) >= 6
    fell1, _, slip1 = _trial_173_slips(1.0)
    # figure of merit: the soles hold on the unknown 0.54 floor when the controller is told 0.5.
    # Main 998a1d2 (lateral recovery on): told 0.5 slips 1.2-32.8 mm per stance, median 3.7 mm
    # (the 32.8 mm stance is one the lateral recovery re-times; off: at most 13.3 mm); told 1 slips
    # 4.8-70 mm, median 11.3 mm (on main 69535cc, before the lateral recovery, told 1 fell at 2.94 s).
    assert np.median(slip) < SLIP_MEDIAN_MAX_M, f"median slip per stance {1e3 * np.median(slip):.1f} mm"
    assert fell1 or max(slip) < 0.5 * max(slip1), (max(slip), max(slip1))
    assert fell1 or np.median(slip) < 0.5 * np.median(slip1), (np.median(slip), np.median(slip1))


SLIP_MEDIAN_MAX_M = 0.005  # issue 12's < 5 mm per stance on mu = 0.5
