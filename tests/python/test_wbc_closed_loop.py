"""Closed-loop MuJoCo runs of the whole-body controller at 1 kHz (robot's own torque limits
unless stated): 10 s stand, 50 N / 0.2 s push, one-foot swing along a 5th-order trajectory,
limits in every tick, bad parameters, and the off-screen video. The jobs run in the C++ balance
loop (runsim._core.mujoco.ClosedLoop.balance); its log has the running log's channels.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
_core = pytest.importorskip("runsim._core")

from runsim.sim import robot
from runsim.record import video
from runsim.sim import wbc_sim  # noqa: E402
from runsim.config.wbc import StandConfig, SwingConfig, WbcConfig, pyramid_mu  # noqa: E402

# constraint tolerance of the QP (feasibility 1e-9 on forces of ~100 N, plus round-off)
LIMIT_TOL = 1e-6


def _assert_limits(res: wbc_sim.RunResult, mu: float) -> None:
    m = res.metrics
    # friction pyramid |f_x| + |f_y| <= mu_qp f_z and torque limits in every tick (ratios <= 1)
    assert m["max_torque_ratio"] <= 1.0 + LIMIT_TOL, m["max_torque_ratio"]
    assert m["max_friction_ratio"] <= 1.0 + LIMIT_TOL, m["max_friction_ratio"]
    assert m["min_fz_n"] >= -LIMIT_TOL, m["min_fz_n"]
    assert m["max_tangent_when_unloaded_n"] <= LIMIT_TOL
    assert m["n_not_ok"] == 0, "every tick must solve"


@pytest.fixture(scope="module")
def stand_push():
    # 10 s stand with a 50 N, 0.2 s forward push at t = 3 s (the push)
    return wbc_sim.run_stand(StandConfig(duration_s=10.0, push_duration_s=0.2, push_start_s=3.0))


def test_stands_10_s_and_survives_push(stand_push):
    m, L = stand_push.metrics, stand_push.log
    assert m["fell_at_s"] < 0, f"fell at {m['fell_at_s']} s"
    # before the push the CoM holds the support-polygon centre: 1 mm once settled (1 s)
    t = L["t"][:, 0]
    pre = (t > 1.0) & (t < 3.0)
    err = np.linalg.norm(L["com_pos"][pre, :2] - L["ref_com_pos"][pre, :2], axis=1)
    assert err.max() < 1e-3, f"CoM error before the push {err.max():.4f} m"
    # the push moves the CoM but it stays well inside the feet (soles 0.21 m long)
    assert m["max_com_xy_error_m"] < 0.06, m["max_com_xy_error_m"]
    # and the robot returns to rest: CoM back within 1 mm, velocity ~0 at the end
    assert m["final_com_xy_error_m"] < 1e-3, m["final_com_xy_error_m"]
    assert np.linalg.norm(L["com_vel"][-1]) < 1e-3
    assert m["min_base_height_m"] > 0.9 and m["max_torso_tilt_rad"] < 0.1
    # both soles stay on the floor (MuJoCo's normal forces)
    fz = L["mujoco_contact_fz"]
    assert fz.min() > 50.0, fz.min()
    mass = float(np.sum(robot.load_model().body_mass))
    assert abs(fz[(t > 1.0) & (t < 3.0)].sum(1).mean() - mass * 9.81) < 1.0
    # the push: exactly 50 N in x over 200 ticks from t = 3 s, and it moves the CoM forward
    on = L["push_force"][:, 0] != 0.0
    assert on.sum() == 200 and np.all(L["push_force"][on, 0] == 50.0) and t[on][0] == pytest.approx(3.0)
    assert m["push_impulse_ns"] == pytest.approx(10.0)
    k = int(np.argmax(on)) + 200
    assert L["com_pos"][k, 0] - L["ref_com_pos"][k, 0] > 5e-3


def test_limits_hold_every_tick_stand(stand_push):
    _assert_limits(stand_push, pyramid_mu(StandConfig()))


@pytest.fixture(scope="module")
def swing():
    return wbc_sim.run_swing(SwingConfig())


def test_swing_foot_tracks_quintic(swing):
    m, L = swing.metrics, swing.log
    assert m["fell_at_s"] < 0
    # tracking of the 5th-order reference (8 cm step, 8 cm apex, 0.8 s): measured RMS 0.5 mm,
    # max 2.6 mm, end 0.4 mm; thresholds leave a 3-4x margin
    assert m["swing_rms_error_m"] < 2e-3, m["swing_rms_error_m"]
    assert m["swing_max_error_m"] < 1e-2, m["swing_max_error_m"]
    assert m["swing_end_error_m"] < 2e-3, m["swing_end_error_m"]
    assert abs(m["swing_apex_height_m"] - SwingConfig().apex_m) < 5e-3
    # the swing foot really is in the air: no controller force, no MuJoCo contact in mid-swing
    t = L["t"][:, 0]
    mid = (t > m["t_lift_s"] + 0.1) & (t < m["t_touchdown_s"] - 0.1)
    assert np.all(L["contact_forces"][mid, 12:] == 0.0)
    assert np.all(L["mujoco_contact_fz"][mid, 1] == 0.0)
    assert np.all(L["wbc_stance"][mid, 1] == 0.0) and np.all(L["foot_contact"][mid, 1] == 0.0)
    # single stance: the left foot carries the robot
    mass = float(np.sum(robot.load_model().body_mass))
    assert abs(L["mujoco_contact_fz"][mid, 0].mean() - mass * 9.81) < 0.05 * mass * 9.81
    # the force ramps: at lift-off and touch-down the right foot's planned force changes by at
    # most 4 fz_max dt / ramp_time per tick (the ramp bound), never jumps to/from its full load
    fz_r = L["contact_forces"][:, 14::3].sum(1)
    cfg = SwingConfig().wbc
    step_bound = 4 * cfg.fz_max * 0.001 / cfg.ramp_time
    for t_ev in (m["t_lift_s"], m["t_touchdown_s"]):
        win = (t > t_ev - 0.005) & (t < t_ev + cfg.ramp_time + 0.005)
        jumps = np.abs(np.diff(fz_r[win]))
        assert jumps.max() <= step_bound + 1e-6, (t_ev, jumps.max(), step_bound)
    # back in double stance at the target
    assert m["final_foot_error_m"] < 5e-3


def test_limits_hold_every_tick_swing(swing):
    _assert_limits(swing, pyramid_mu(SwingConfig()))


def test_a_push_too_strong_is_a_fall_that_stops_the_run():
    # 400 N for 0.2 s (80 N s) at 0.5 s: the loop's one fall test (the running job's) fires and the
    # run stops at that tick, with the reason in results.json
    res = wbc_sim.run_stand(StandConfig(duration_s=3.0, push_force_n=(400.0, 0.0, 0.0), push_start_s=0.5,
                                        push_duration_s=0.2), name="push")
    rows = len(res.log["t"])
    assert res.outcome == "fell" and rows < 3000
    assert res.metrics["fell_at_s"] == pytest.approx(rows * 0.001)
    assert "above 35.0 deg" in res.reason or "below 0.6 m" in res.reason or "touches" in res.reason, res.reason
    r = wbc_sim.run_results(res)
    assert r["outcome"] == "fell" and r["reason"] == res.reason and r["ticks"] == rows


def test_same_config_same_log_bit_for_bit(tmp_path):
    # reproducible: two runs of one config write identical log.npz files (NaN channels included)
    cfg = StandConfig(duration_s=0.3, push_duration_s=0.1, push_start_s=0.1)
    paths = []
    for k in range(2):
        p = tmp_path / f"log{k}.npz"
        wbc_sim.to_ticklog(wbc_sim.run_stand(cfg, name="push")).save(p)
        paths.append(p)
    assert paths[0].read_bytes() == paths[1].read_bytes()


def test_thesis_torque_limits_configuration():
    # the second configuration (1000 on every joint, thesis Fig. 7.6) stands as well
    res = wbc_sim.run_stand(StandConfig(duration_s=2.0, wbc=WbcConfig(torque_limits="thesis")))
    assert res.metrics["fell_at_s"] < 0 and res.metrics["n_not_ok"] == 0
    np.testing.assert_allclose(res.attrs["tau_max"], 1000.0)
    loop = wbc_sim.ClosedLoop(WbcConfig(torque_limits="thesis"), StandConfig().sim)
    np.testing.assert_allclose(loop.tau_max, 1000.0)


def test_tight_torque_limit_is_respected_by_the_qp():
    # a hard-to-meet limit: the leg-length force capped below the standing load (~200 N per leg)
    # in the QP; the command must respect it in every tick even though the tasks then fail
    m = robot.load_model()
    args = robot.wbc_model_arguments(m)
    args["tau_max"] = args["tau_max"].copy()
    args["tau_max"][[3, 9]] = 150.0
    d = mujoco.MjData(m)
    d.qpos[:] = robot.standing_qpos(m)
    mujoco.mj_forward(m, d)
    g = robot.DynamicsGatherer(m, d)
    c = _core.wbc.WholeBodyController(_core.wbc.WbcModel(**args), _core.wbc.WbcSettings())
    c.set_torso_reference(np.eye(3), np.zeros(3), np.zeros(3))
    for _ in range(50):
        mujoco.mj_step1(m, d)
        g.gather()
        assert c.update(*g.update_args()) == _core.wbc.WbcStatus.OK
        assert np.all(np.abs(c.tau) <= args["tau_max"] + LIMIT_TOL)
        assert np.isclose(abs(c.tau[3]), 150.0, atol=1e-6)  # the cap binds
        d.ctrl[:] = c.tau
        mujoco.mj_step2(m, d)


def test_bad_parameters_raise_value_error_naming_them():
    m = robot.load_model()
    args = robot.wbc_model_arguments(m)
    with pytest.raises(ValueError, match="mass"):
        _core.wbc.WbcModel(**{**args, "mass": 0.0})
    with pytest.raises(ValueError, match="corners"):
        _core.wbc.WbcModel(**{**args, "corners": np.zeros((2, 3, 3))})
    s = _core.wbc.WbcSettings()
    s.mu = -1.0
    with pytest.raises(ValueError, match="mu"):
        _core.wbc.WholeBodyController(_core.wbc.WbcModel(**args), s)


def test_nan_input_gives_status_and_finite_fallback():
    m = robot.load_model()
    d = mujoco.MjData(m)
    d.qpos[:] = robot.standing_qpos(m)
    mujoco.mj_forward(m, d)
    g = robot.DynamicsGatherer(m, d)
    g.gather()
    c = _core.wbc.WholeBodyController(_core.wbc.WbcModel(**robot.wbc_model_arguments(m)))
    assert c.update(*g.update_args()) == _core.wbc.WbcStatus.OK
    tau0 = c.tau.copy()
    g.h[0] = np.nan
    assert c.update(*g.update_args()) == _core.wbc.WbcStatus.INVALID_INPUT
    assert np.all(np.isfinite(c.tau))
    np.testing.assert_allclose(c.tau, 0.9 * tau0, rtol=1e-12)


# imageio-ffmpeg leaves the ffmpeg subprocess's pipe file objects to the garbage collector;
# collect them inside this test and ignore exactly those ResourceWarnings
@pytest.mark.filterwarnings("ignore::ResourceWarning")
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_video_renders_offscreen(tmp_path):
    ok, why = video.gl_available()
    if not ok:
        pytest.skip(why)
    import imageio.v2 as imageio

    res = wbc_sim.run_stand(StandConfig(duration_s=0.5, video_fps=20))
    p = video.render_mp4(robot.load_model(), res.qpos, tmp_path / "stand.mp4", fps=20, width=320, height=240)
    with imageio.get_reader(str(p)) as r:
        frames = [f for f in r]
    assert len(frames) == len(res.qpos) == 10
    assert frames[0].shape == (240, 320, 3)
    # the robot (orange torso) is in the picture: a frame is not a uniform sky/floor
    assert frames[0].std() > 10.0
    import gc

    gc.collect()
