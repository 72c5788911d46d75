"""Robustness levers of issue 12 in the closed loop: the CoM estimate given to the planner
(cpp/control/com_estimator.hpp) against the sensing noise of the Monte-Carlo experiment."""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
_core = pytest.importorskip("runsim._core")

from runsim.analysis.robot_metrics import robot_steps  # noqa: E402
from runsim.experiments.robot import _base_config  # noqa: E402
from runsim.sim import mujoco_run  # noqa: E402

#: the upper end of the Monte Carlo's CoM velocity noise (std per axis, m/s)
VEL_NOISE = 0.05


def _run(duration: float, **ov):
    cfg = _base_config({"duration_s": duration, **ov})
    out = mujoco_run.simulate(cfg, record_frames=False)
    return cfg, out, {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}


def test_the_estimate_is_on_in_mujoco_runs_and_off_in_the_controller_default():
    assert mujoco_run.MujocoRunConfig().com_estimator.enabled
    assert not _core.control.ControllerSettings().com_estimator.enabled
    s = mujoco_run.controller_settings(_base_config({"com_estimator.vel_time_constant_s": 0.05}))
    assert s.com_estimator.enabled and s.com_estimator.vel_time_constant_s == 0.05


def test_the_estimate_keeps_velocity_noise_out_of_the_plan():
    # 0.6 s from a standstill with white CoM velocity noise: the planner re-plans every tick from
    # its input, so the tick-to-tick jitter of its CoM acceleration reference is the noise that got
    # through; the first-order filter (tau 10 ms) passes about sqrt(dt / (2 tau)) = 0.22 of it
    def jitter(enabled):
        _, out, d = _run(0.6, **{"perturb.com_vel_noise_mps": VEL_NOISE, "perturb.seed": 3,
                                 "com_estimator.enabled": enabled})
        assert not out.fell
        stance = d["subphase"][:, 0] > 0.5
        da = np.diff(d["ref_com_acc"][:, :2], axis=0)[stance[1:] & stance[:-1]]
        return float(np.sqrt(np.mean(da ** 2)))

    on, off = jitter(True), jitter(False)
    assert on < 0.4 * off, (on, off)


@pytest.mark.slow
def test_running_with_velocity_noise_survives_with_the_estimate_only():
    # 6 s at 0.5 m/s with the Monte Carlo's largest velocity noise (seed 0): with the estimate it
    # runs (20 s measured, adjustment 4.8 mm at the end); with the measured CoM fed to the planner
    # the footsteps jump by the noise and the robot falls (at 2.6 s). Measured with the sideways-push
    # torso damping off (wbc.kd_torso_push; with the robot runs' roll 150 the run without the estimate
    # no longer falls in 20 s: off it falls at 4.01 s)
    for enabled in (True, False):
        _, out, _ = _run(6.0, **{"perturb.com_vel_noise_mps": VEL_NOISE, "perturb.seed": 0,
                                 "com_estimator.enabled": enabled, "wbc.kd_torso_push": [0.0, 0.0, 0.0]})
        assert out.fell != enabled, (enabled, out.reason)


@pytest.mark.slow
@pytest.mark.parametrize("duration_s, impulse_ns", [(0.2, 50.0), (0.8, 60.0)])
def test_forward_push_below_the_measured_limit_is_survived(duration_s, impulse_ns):
    # a forward push below the limits measured on final main (docs/mujoco_run.md, "Single pushes on
    # the final main": 0.2 s: 55 N s survives 10 s, 60 falls; 0.8 s: 70 survives, 80 falls), mid
    # left stance at 3.155 s; CI-sized: 2.5 s after the push instead of the experiment's 10 s
    # window (the same trajectory's first 2.5 s), asserting no fall and that it still runs
    from runsim.experiments.robot import push_overrides

    c = {"angle_deg": 0.0, "duration_s": duration_s, "cop_adaptation": True, "impulse_ns": impulse_ns,
         "window_s": 2.5, "require_converged": False, "push_after_s": 3.0, "nocop_switch_s": 2.0}
    cfg = _base_config(push_overrides(c))
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert not out.fell, out.reason
    d = {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}
    assert abs(float(np.linalg.norm(d["push_force"].sum(axis=0))) * 1e-3 - impulse_ns) < 0.5  # the push happened
    # still running: in the last second each foot has touched the floor (MuJoCo contact) and left it
    last = d["t"][:, 0] > d["t"][-1, 0] - 1.0
    for f in range(2):
        c = d["foot_contact_actual"][last, f] > 0.5
        assert c.any() and (~c).any(), f
    # (the fixed grid of desired footsteps pulls the robot back to where it would have been, so it is
    # still running backwards at this time after a forward push; it re-converges within the 10 s window)


@pytest.mark.slow
def test_left_push_is_survived_with_step_timing_by_a_shorter_stance():
    # step timing (planner.step_timing, docs/mujoco_run.md "Step-timing adaptation"): 20 N s to the left in
    # 0.2 s mid left stance (off: falls at 5.48 s, 2.1 s after the push; on: 25 N s recovered over 10 s);
    # CI-sized: 2.5 s after the push, asserting no fall, that a stance was shortened on whole ticks of
    # the candidate grid and that every flight kept its 190 ticks. With the sideways-push torso damping
    # off, as measured (wbc.kd_torso_push; with the robot runs' roll 150 the 2.5 s after this push are
    # survived and no stance is shortened)
    from runsim.experiments.robot import push_overrides

    c = {"angle_deg": 90.0, "duration_s": 0.2, "cop_adaptation": True, "impulse_ns": 20.0, "window_s": 2.5,
         "require_converged": False, "push_after_s": 3.0, "nocop_switch_s": 2.0,
         "overrides": {"planner.step_timing": True, "wbc.kd_torso_push": [0.0, 0.0, 0.0]}}
    cfg = _base_config(push_overrides(c))
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert not out.fell, out.reason
    d = {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}
    sub, pc = d["subphase"][:, 0], d["phase_count"][:, 0]
    stance, flight = {}, {}
    for p in np.unique(pc)[1:-1]:  # whole phases only (not the reset's nor the last)
        stance[int(p)] = int((sub[pc == p] == 1).sum())
        flight[int(p)] = int((sub[pc == p] == 0).sum())
    assert set(flight.values()) == {190}, flight
    assert all((n - 310) % 40 == 0 and 230 <= n <= 310 for n in stance.values()), stance
    assert min(stance.values()) < 310, stance  # the push shortened a stance
    first = min(p for p in stance if stance[p] < 310)
    assert d["t"][pc == first][0, 0] > 3.1, "no stance before the push is adapted"


@pytest.mark.slow
def test_running_without_cop_adaptation_does_not_fall():
    # switched to a planner without CoP adaptation at the left touch-down at 2.0 s, run to 9 s (on the
    # model before the public facts this fell at 7.2 s; now it runs 60 s, docs/mujoco_run.md): no fall,
    # the stance foot is footstep 1 (the CoP stays at the foot), and the footstep adjustment stays
    # bounded (measured up to 148 mm right after the switch, 42-48 mm from ~30 s on)
    cfg, out, d = _run(9.0, **{"planner_switch.enabled": True, "planner_switch.after_s": 2.0,
                               "planner_switch.cop_adaptation": False})
    assert not out.fell, out.reason
    assert out.log.attrs["planner_switch_s"] == pytest.approx(2.0, abs=1e-9)
    steps = [s for s in robot_steps(d, cfg.planner.n_preview, cfg.planner.z_td_des_m) if s["t_td_s"] > 2.2]
    assert len(steps) >= 12
    assert max(s["adjustment_m"] for s in steps) < 0.25
    after = d["t"][:, 0] > 2.2
    stance = after & (d["subphase"][:, 0] > 0.5)
    foot = d["stance_foot"][stance, 0].astype(int)
    placed = d["ref_foot_pos"][stance].reshape(-1, 2, 3)[np.arange(foot.size), foot, :2]
    np.testing.assert_allclose(d["cop"][stance], placed, atol=1e-6)


@pytest.mark.slow
def test_left_push_towards_the_stance_side_is_caught_with_the_lateral_recovery():
    # lateral recovery (planner.lateral_recovery, docs/mujoco_run.md "Lateral pushes: the lateral
    # recovery"): 30 N s to the left in 0.2 s mid left stance, the side the right foot must catch it
    # from. Off, that foot may not land across W_min and its stance pumps the CoM outwards: falls
    # 0.9 s after the push. On (width -0.05 m, lateral timing): no fall through 3 s after the push,
    # the right foot lands left of W_min from the stance foot, that stance is shortened, and the
    # lateral CoM speed is back within the unpushed gait's sway at the end
    from runsim.experiments.robot import push_overrides

    def run(on):
        c = {"angle_deg": 90.0, "duration_s": 0.2, "cop_adaptation": True, "impulse_ns": 30.0, "window_s": 3.0,
             "require_converged": False, "push_after_s": 3.0, "nocop_switch_s": 2.0,
             "overrides": {"planner.lateral_recovery": on, "planner.lateral_width_min_m": -0.05}}
        cfg = _base_config(push_overrides(c))
        out = mujoco_run.simulate(cfg, record_frames=False)
        return cfg, out, {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}

    _, off, _ = run(False)
    assert off.fell and off.fell_at_s < 5.0, (off.fell, off.fell_at_s)
    cfg, out, d = run(True)
    assert not out.fell, out.reason
    t, fc, fp = d["t"][:, 0], d["foot_contact_actual"] > 0.5, d["foot_pos"]
    start = out.log.attrs["push_start_s"]
    # the first right touch-down after the push: left of the left (stance) foot's line minus W_min
    td = np.flatnonzero(fc[1:, 1] & ~fc[:-1, 1]) + 1
    k = td[t[td] > start][0]
    assert fp[k, 4] > fp[k, 1] - cfg.planner.step_width_min_m + 0.1, (fp[k, 4], fp[k, 1])
    # that stance is shorter than T_s (whole ticks of the candidate grid)
    sub, pc = d["subphase"][:, 0], d["phase_count"][:, 0]
    p = pc[k + 20]
    n = int((sub[pc == p] == 1).sum())
    assert n < 310 and (310 - n) % 40 == 0, n
    # back within the unpushed sway (about 0.3 m/s) over the last stride
    assert np.abs(d["com_vel"][t > t[-1] - 0.5, 1]).max() < 0.6
