"""Closed-loop running in MuJoCo (thesis ch. 7): a 3 s run from a standstill with the robot's own
actuator limits, checked tick by tick (no fall, limits, friction, feedback wiring), plus the
contact-switching state machine, the log format, configs and the CLI job.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
_core = pytest.importorskip("runsim._core")

from runsim.analysis import metrics
from runsim.sim import mujoco_run
from runsim.sim import robot  # noqa: E402
from runsim.config.base import ConfigError, from_dict, load_config  # noqa: E402
from runsim.record.log import load_log  # noqa: E402
from runsim.analysis.robot_metrics import robot_steps, run_results  # noqa: E402

# QP feasibility tolerance on forces of ~100-1000 N plus round-off (the WBC's solver: 1e-9 relative)
LIMIT_TOL = 1e-6
# A swing foot lands within this of the planner's target footstep (horizontal). The early touch-down
# switch stops it while the planner still moves the target by a few cm in the last 60 ms of flight;
# observed 23-41 mm over 20 s (docs/mujoco_run.md), bound with margin.
PLACEMENT_TOL_M = 0.06
# Mean |CoM height at touch-down - z_TD,des| (thesis: 5 mm); observed ~3 mm, bound with margin.
TD_HEIGHT_TOL_M = 0.015
# Mean forward speed of the last stride after 3 s against v_ref = 0.5 m/s (it is ~0.5 from 1.5 s on).
SPEED_TOL_MPS = 0.1


@pytest.fixture(scope="module")
def run3(tmp_path_factory):
    cfg = mujoco_run.MujocoRunConfig(duration_s=3.0)
    out = mujoco_run.simulate(cfg, record_frames=False)
    path = tmp_path_factory.mktemp("run3") / "log.npz"
    out.log.attrs["tau_max"] = [float(v) for v in out.tau_max]
    out.log.save(path)
    data, schema = load_log(path)
    return cfg, out, data, schema


def test_runs_3_s_without_falling(run3):
    cfg, out, data, _ = run3
    assert not out.fell, f"fell at {out.fell_at_s} s: {out.reason}"
    assert data["t"].shape[0] == 3000
    assert np.all(data["wbc_status"] == 0), "every WBC tick must solve"
    assert np.all(data["status"] == 0), "every planner tick must be ok"
    assert np.min(data["base_pos"][:, 2]) > cfg.fall.fall_height_m


def test_torques_within_limits_every_tick(run3):
    _, out, data, _ = run3
    ratio = np.abs(data["torques"]) / out.tau_max
    assert ratio.max() <= 1.0 + LIMIT_TOL, f"torque ratio {ratio.max():.9f} > 1 + {LIMIT_TOL}"
    # the robot's own limits are the default: 1100 N on the prismatic leg, 80-230 N m on the rest
    assert out.tau_max[3] == 1100.0 and out.tau_max[9] == 1100.0
    assert out.tau_max.max() == 1100.0


def test_friction_and_unilateral_every_tick(run3):
    cfg, _, data, _ = run3
    f = data["contact_forces"].reshape(-1, 8, 3)
    fz = f[..., 2]
    excess = np.maximum(np.abs(f[..., 0]), np.abs(f[..., 1])) - cfg.wbc.mu * fz
    assert fz.min() >= -LIMIT_TOL, f"negative normal force {fz.min()}"
    assert excess.max() <= LIMIT_TOL, f"friction pyramid violated by {excess.max()} N"
    # a foot whose contact scale is 0 (swing) carries no force at all
    for k in range(2):
        off = data["contact_scale"][:, k] == 0.0
        assert np.abs(f[off, 4 * k: 4 * k + 4]).max(initial=0.0) <= LIMIT_TOL
    # and MuJoCo's normal force on each sole is never negative
    assert data["mujoco_contact_fz"].min() >= -1e-9


def test_footsteps_placed_near_targets(run3):
    cfg, _, data, schema = run3
    steps = robot_steps(data, cfg.planner.n_preview, cfg.planner.z_td_des_m)
    assert len(steps) >= 6, "3 s at 2 Hz: initial stance plus at least 5 touch-downs"
    errs = [s["placement_error_m"] for s in steps[1:]]
    assert max(errs) < PLACEMENT_TOL_M, f"placement errors {np.round(errs, 4)} m, bound {PLACEMENT_TOL_M}"
    td = [abs(s["td_height_error_m"]) for s in steps[1:]]
    assert np.mean(td) < TD_HEIGHT_TOL_M, f"mean touch-down height error {np.mean(td):.4f} m, bound {TD_HEIGHT_TOL_M}"
    # feet alternate left/right from the left initial stance
    assert [s["foot"] for s in steps[:4]] == ["left", "right", "left", "right"]


def test_reaches_commanded_speed(run3):
    cfg, _, data, _ = run3
    last = data["t"][:, 0] > data["t"][-1, 0] - 2.0 * cfg.planner.phase_time_s
    v = np.mean(data["com_vel"][last, 0])
    assert abs(v - cfg.planner.v_ref_mps[0]) < SPEED_TOL_MPS, f"mean vx {v:.3f} m/s, bound {SPEED_TOL_MPS}"


def test_feedback_wiring(run3):
    """The fed-back acceleration is the previous tick's reference; CoM = MuJoCo's subtree CoM."""
    cfg, _, data, _ = run3
    assert np.all(data["com_acc"][0] == 0.0), "a_ini = 0 at the first tick (Table A.4)"
    np.testing.assert_array_equal(data["com_acc"][1:], data["ref_com_acc"][:-1])
    m = robot.load_model(cfg.sim.model)
    d = mujoco.MjData(m)
    for k in (0, 500, 1234, 2999):
        d.qpos[:] = data["qpos"][k]
        d.qvel[:] = data["qvel"][k]
        mujoco.mj_forward(m, d)
        mujoco.mj_subtreeVel(m, d)
        np.testing.assert_allclose(data["com_pos"][k], d.subtree_com[0], atol=1e-12)
        np.testing.assert_allclose(data["com_vel"][k], d.subtree_linvel[0], atol=1e-12)


def test_wbc_modes_follow_planned_contacts(run3):
    """Lift-off exactly at the planned take-off; touch-down no later than planned + timeout."""
    cfg, _, data, _ = run3
    for k in range(2):
        planned = data["foot_contact"][:, k] > 0.5
        wbc = data["wbc_stance"][:, k] > 0.5
        lift_plan = np.flatnonzero(planned[:-1] & ~planned[1:]) + 1
        lift_wbc = np.flatnonzero(wbc[:-1] & ~wbc[1:]) + 1
        if k == 1:  # the right foot lifts at t = 0 (planner start), before the first logged transition
            assert not wbc[0] and not planned[0]
        np.testing.assert_array_equal(lift_plan, lift_wbc)
        td_plan = np.flatnonzero(~planned[:-1] & planned[1:]) + 1
        td_wbc = np.flatnonzero(~wbc[:-1] & wbc[1:]) + 1
        late_ticks = int(round(cfg.contact.late_timeout_s / cfg.sim.control_dt_s))
        for a in td_plan[td_plan + late_ticks < len(planned)]:  # a landing the log can still show
            assert np.any((td_wbc <= a + late_ticks) & (td_wbc > a - 0.5 * cfg.planner.phase_time_s * 1000))


def test_log_format_matches_pointmass_channels(run3):
    cfg, _, data, schema = run3
    from runsim.sim.pointmass import log_channels

    for name, cols in log_channels(cfg.planner.n_preview).items():
        assert schema["channels"][name] == cols
        assert data[name].shape[1] == len(cols)
    assert schema["attrs"]["kind"] == "mujoco"
    # the shared step definition works on the robot log; the first step is the initial stance
    steps = metrics.steps_from_log(data, cfg.planner.n_preview)
    assert steps[0]["t_td_s"] == 0.0
    # the footstep target of the stance foot in stance is the CoP box centre region: within the foot
    st = data["subphase"][:, 0] > 0.5
    foot = data["stance_foot"][st, 0].astype(int)
    ref = data["ref_foot_pos"][st].reshape(-1, 2, 3)[np.arange(foot.size), foot, :2]
    cop = data["cop"][st]
    assert np.all(np.abs(cop[:, 0] - ref[:, 0]) <= 0.5 * cfg.planner.foot_length_m + 1e-6)
    assert np.all(np.abs(cop[:, 1] - ref[:, 1]) <= 0.5 * cfg.planner.foot_width_m + 1e-6)


def test_results_file(run3):
    cfg, out, data, schema = run3
    r = run_results(data, schema["attrs"], phase_time_s=cfg.planner.phase_time_s, mu=cfg.wbc.mu,
                    tau_max=out.tau_max, fell=out.fell, fell_at_s=out.fell_at_s, reason=out.reason, wall_s=1.0)
    assert r["fell"] is False and r["outcome"] == "completed"
    assert r["torque_limits"] == "robot"
    assert len(r["adjustment_per_step_mm"]) == r["steps"]
    assert r["max_torque_ratio"] <= 1.0 + LIMIT_TOL
    assert r["peak_torques"]["leg_length_l"] == pytest.approx(np.max(np.abs(data["torques"][:, 3])))
    assert r["mean_td_height_error_mm"] == pytest.approx(
        1e3 * np.mean([abs(s["td_height_error_m"]) for s in r["step_records"][1:]]))


def test_sole_forces_match_mj_contact_force():
    loop = mujoco_run.RunLoop(mujoco_run.MujocoRunConfig(duration_s=1.0))
    row = np.zeros(loop.prow_size)
    f6 = np.zeros(6)
    for k in range(150):
        loop.tick(row)
        if k % 30 != 29:
            continue
        ref = np.zeros(2)
        for i in range(loop.d.ncon):
            c = loop.d.contact[i]
            for s in range(2):
                if loop.soles[s] in (c.geom1, c.geom2):
                    mujoco.mj_contactForce(loop.m, loop.d, i, f6)
                    ref[s] += f6[0]
        np.testing.assert_allclose(loop.sole_normal_forces(), ref, rtol=1e-9, atol=1e-9)
        assert ref[0] > 100.0, "the left foot carries the robot in the first stance"


class TestContactSwitch:
    cfg = mujoco_run.ContactConfig(early_fraction=0.5, late_timeout_s=0.05)

    def test_lift_off_contact_ignored_then_early_touchdown(self):
        sw = mujoco_run.ContactSwitch(self.cfg, True, 0.001)
        sw.lift(1.0, 0.4)
        assert not sw.step(1.1, planned=False, actual=True), "contact in the lifting half must not count"
        assert sw.step(1.3, planned=False, actual=True)
        assert sw.early == 1 and sw.late == 0 and sw.forced == 0
        assert sw.touchdown_offsets_s[-1] == pytest.approx(-0.1)

    def test_late_touchdown_within_timeout(self):
        sw = mujoco_run.ContactSwitch(self.cfg, True, 0.001)
        sw.lift(0.0, 0.4)
        assert not sw.step(0.42, planned=True, actual=False)
        assert sw.step(0.43, planned=True, actual=True)
        assert sw.late == 1 and sw.touchdown_offsets_s[-1] == pytest.approx(0.03)

    def test_timeout_forces_stance(self):
        sw = mujoco_run.ContactSwitch(self.cfg, True, 0.001)
        sw.lift(0.0, 0.4)
        assert not sw.step(0.449, planned=True, actual=False)
        assert sw.step(0.45, planned=True, actual=False)
        assert sw.forced == 1

    def test_without_early_touchdown_waits_for_plan(self):
        sw = mujoco_run.ContactSwitch(mujoco_run.ContactConfig(early_touchdown=False), True, 0.001)
        sw.lift(0.0, 0.4)
        assert not sw.step(0.35, planned=False, actual=True)
        assert sw.step(0.4, planned=True, actual=True)

    def test_progress(self):
        sw = mujoco_run.ContactSwitch(self.cfg, True, 0.001)
        sw.lift(2.0, 0.5)
        assert sw.progress(2.25) == pytest.approx(0.5)
        assert sw.progress(3.0) == 1.0 and sw.progress(1.0) == 0.0


def test_configs_load(configs_dir):
    names = sorted(p.name for p in configs_dir.glob("mujoco_*.toml"))
    assert "mujoco_run.toml" in names and "mujoco_run_text_timing.toml" in names
    for p in configs_dir.glob("mujoco_*.toml"):
        cfg = load_config(mujoco_run.MujocoRunConfig, p)
        assert cfg.wbc.torque_limits in ("robot", "thesis")
    text = load_config(mujoco_run.MujocoRunConfig, configs_dir / "mujoco_run_text_timing.toml")
    assert text.planner.stance_time_s == pytest.approx(0.264) and text.planner.flight_time_s == pytest.approx(0.136)
    default = mujoco_run.MujocoRunConfig()
    assert default.planner.stance_time_s == pytest.approx(0.31) and default.planner.flight_time_s == pytest.approx(0.19)
    assert default.planner.chidot_to_n_des_mps == (0.2, 0.0) and default.planner.n_preview == 5
    assert default.planner.footstep_mode == "optimal" and default.planner.alpha_ft_first_stance == 0.0
    # a [wbc] table rebuilds WbcConfig from its own defaults (Table A.5's w_swing_max 400): the shipped
    # run configs state the MuJoCo run's swing weight themselves
    for p in configs_dir.glob("mujoco_run*.toml"):
        assert load_config(mujoco_run.MujocoRunConfig, p).wbc.w_swing_max == default.wbc.w_swing_max, p.name


def test_bad_config_names_the_key():
    with pytest.raises(ConfigError, match="contact.early_fraction"):
        from_dict(mujoco_run.MujocoRunConfig, {"contact": {"early_fraction": 2.0}})
    with pytest.raises(ConfigError, match="wbc.torque_limits"):
        from_dict(mujoco_run.MujocoRunConfig, {"wbc": {"torque_limits": "none"}})


def test_cli_run_job(tmp_path):
    from runsim import cli_mujoco as wbc_cli

    args = argparse.Namespace(job="run", config=None, out=tmp_path / "r", duration=0.6, speed=0.4, video=False,
                              set=["planner.n_preview=4"])
    assert wbc_cli.main(args) == 0
    data, schema = load_log(tmp_path / "r" / "log.npz")
    assert schema["attrs"]["v_ref_mps"] == [0.4, 0.0, 0.0] and schema["attrs"]["n_preview"] == 4
    assert data["t"].shape[0] == 600
    for f in ("results.json", "results.md", "config.resolved.toml", "meta.json", "plots/robot_torques.png",
              "plots/robot_feet.png", "plots/robot_topview.png", "plots/robot_leg_force.png"):
        assert (tmp_path / "r" / f).exists(), f


def test_fall_is_detected_and_stops_the_run():
    # Table A.3's touch-down height from a standing CoM of 0.83 m is out of the legs' reach: the robot falls
    cfg = from_dict(mujoco_run.MujocoRunConfig, {"duration_s": 4.0, "leg_length_m": 0.68,
                                                 "planner": {"z_td_des_m": 0.83}})
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert out.fell and out.fell_at_s is not None and out.fell_at_s < 4.0
    assert out.log.rows == int(round(out.fell_at_s / cfg.sim.control_dt_s))
    assert out.reason


def test_contact_flags_match_a_scan_of_the_contacts():
    # RunLoop.contacts (a table look-up) against a plain scan of MuJoCo's contact list, over a
    # second of running (both feet on, one foot on, flight)
    loop = mujoco_run.RunLoop(mujoco_run.MujocoRunConfig(duration_s=1.0))
    P = np.zeros((1000, loop.prow_size))
    seen = set()
    for k in range(1000):
        loop.tick(P[k])
        mujoco.mj_forward(loop.m, loop.d)  # contacts of the new state, as the next tick sees them
        want = [False, False]
        other = False
        for i in range(loop.d.ncon):
            g1, g2 = int(loop.d.contact.geom1[i]), int(loop.d.contact.geom2[i])
            if loop.floor not in (g1, g2):
                continue
            g = g2 if g1 == loop.floor else g1
            if g == loop.soles[0]:
                want[0] = True
            elif g == loop.soles[1]:
                want[1] = True
            else:
                other = True
        got, got_other = loop.contacts()
        assert got == want and got_other == other, f"tick {k}: {got, got_other} vs scan {want, other}"
        seen.add(tuple(want))
    assert {(True, True), (True, False), (False, False)} <= seen, seen


@pytest.mark.parametrize("v", [0.3, 0.8])
def test_landing_profile_reaches_the_floor_at_the_plan(v):
    # the descending half of the swing: apex at rest at its start, floor height with speed -v
    # and zero acceleration at the planned touch-down, above the floor in between, and its
    # velocity/acceleration the derivatives of its position (central differences)
    cfg = mujoco_run.MujocoRunConfig(duration_s=0.1, contact=mujoco_run.ContactConfig(landing_velocity_mps=v))
    loop = mujoco_run.RunLoop(cfg)
    sw = mujoco_run.ContactSwitch(cfg.contact, True, loop.dt)
    sw.lift(0.0, 0.69)
    H = 0.5 * sw.swing_time

    def z(t):
        p, vel, a = np.zeros(3), np.zeros(3), np.zeros(3)
        p[2] = -1.0  # untouched before the descending half
        loop._landing_z(sw, t, p, vel, a)
        return p[2], vel[2], a[2]

    te_land = sw.t_td_planned  # t of the tick whose reference time t + dt is the landing
    assert z(te_land - H - 0.01)[0] == -1.0
    z0 = z(te_land - H + 1e-9)
    np.testing.assert_allclose(z0, (loop.z_apex, 0.0, 0.0), atol=1e-6)
    np.testing.assert_allclose(z(te_land), (loop.z_land, -v, 0.0), atol=1e-12)
    ts = np.linspace(te_land - H + 1e-3, te_land - 1e-3, 200)
    zs = np.array([z(t) for t in ts])
    assert np.all(zs[:, 0] > loop.z_land), "the reference dips below the floor before touch-down"
    h = 1e-6
    for t, (_, vz, az) in zip(ts[::20], zs[::20]):
        fd_v = (z(t + h)[0] - z(t - h)[0]) / (2 * h)
        fd_a = (z(t + h)[1] - z(t - h)[1]) / (2 * h)
        assert abs(fd_v - vz) < 1e-6 and abs(fd_a - az) < 1e-4, (t, fd_v, vz, fd_a, az)
    # 20 ms before the landing the foot is still about v * 20 ms above the floor
    assert z(te_land - 0.02)[0] - loop.z_land > 0.8 * v * 0.02


# --- horizontal swing reference (ContactConfig.swing_xy, RunLoop._swing_xy) -------------------------

class _Gathered:
    """The gathered quantities _swing_xy reads: the right foot at p, moving at v = J qdot (J = [I 0])."""

    def __init__(self, p, v):
        self.foot_pos = np.zeros((2, 3))
        self.foot_pos[1, :2] = p
        self.J_feet = np.zeros((12, 3))
        self.J_feet[6:8, :2] = np.eye(2)
        self.d = argparse.Namespace(qvel=np.r_[v, 0.0])


def _planner_ref(t):
    """A smooth made-up planner reference (x, y) and its derivatives."""
    w = np.array([3.0, 5.0])
    return (np.array([0.2 + 0.4 * t, 0.1]) + 0.01 * np.sin(w * t), np.array([0.4, 0.0]) + 0.01 * w * np.cos(w * t),
            -0.01 * w**2 * np.sin(w * t))


def _swing_loop(mode, lead, p_m=(0.1, 0.08), v_m=(-0.27, 0.05)):
    cfg = mujoco_run.MujocoRunConfig(duration_s=0.1, contact=mujoco_run.ContactConfig(swing_xy=mode, swing_xy_lead_s=lead))
    loop = mujoco_run.RunLoop(cfg)
    loop.g = _Gathered(np.array(p_m), np.array(v_m))
    sw = mujoco_run.ContactSwitch(cfg.contact, True, loop.dt)
    sw.lift(0.0, 0.69)
    prow = np.zeros(loop.prow_size)
    return loop, sw, prow

def _xy(loop, sw, prow, t, planner=True):
    pos, vel, acc = np.zeros(3), np.zeros(3), np.zeros(3)
    if planner:
        pos[:2], vel[:2], acc[:2] = _planner_ref(t + loop.dt)
    loop._swing_xy(1, sw, t, prow, pos, vel, acc)
    return pos[:2], vel[:2], acc[:2]


@pytest.mark.parametrize("lead", [0.0, 0.19])
def test_blend_starts_at_the_measured_foot_and_returns_to_the_planner(lead):
    # blend: untouched before the other foot's planned contact; at its first tick the reference is the
    # measured foot state; from t_td - lead on it is the planner's again; in between the offset is C2
    # (central differences of the offset against its velocity and acceleration)
    loop, sw, prow = _swing_loop("blend", lead)
    t_r = 0.19
    for t in (0.0, 0.1, 0.189):
        np.testing.assert_array_equal(np.r_[_xy(loop, sw, prow, t)], np.r_[_planner_ref(t + loop.dt)])
    prow[30] = 1.0  # the left foot's planned contact begins
    p, v, a = _xy(loop, sw, prow, t_r)
    np.testing.assert_allclose(p, loop.g.foot_pos[1, :2], atol=1e-15)
    np.testing.assert_allclose(v, loop.g.d.qvel[:2], atol=1e-15)
    np.testing.assert_allclose(a, _planner_ref(t_r + loop.dt)[2], atol=1e-15)  # offset acceleration 0
    loop.g = _Gathered(np.zeros(2), np.zeros(2))  # later measurements are not read any more
    t_end = sw.t_td_planned - lead
    for t in (t_end, t_end + 0.003, sw.t_td_planned):
        np.testing.assert_allclose(np.r_[_xy(loop, sw, prow, t)], np.r_[_planner_ref(t + loop.dt)], atol=1e-12)

    def offset(t):
        return [x - y for x, y in zip(_xy(loop, sw, prow, t), _planner_ref(t + loop.dt))]

    h = 1e-6
    for t in np.linspace(t_r + 0.01, t_end - 0.01, 9):
        d0, dm, dp = offset(t), offset(t - h), offset(t + h)
        np.testing.assert_allclose((dp[0] - dm[0]) / (2 * h), d0[1], atol=1e-6)
        np.testing.assert_allclose((dp[1] - dm[1]) / (2 * h), d0[2], atol=1e-4)
    # the offset decays: smaller than at the rebase halfway through
    assert np.linalg.norm(offset(0.5 * (t_r + t_end))[0]) < np.linalg.norm(offset(t_r)[0])


def test_rebase_replans_one_quintic_to_the_target():
    # rebase: with a fixed target the tick-by-tick re-planning from its own state is one quintic from
    # the measured state (at t_r) to the target at rest at t_td - lead (coefficients solved here from
    # the six boundary conditions), then the target at rest
    lead = 0.05
    loop, sw, prow = _swing_loop("rebase", lead)
    dt, t_r = loop.dt, 0.19
    prow[30], prow[33] = 1.0, 0.0  # left foot planned in contact and phase 1's stance foot: right -> footstep 2
    tgt = np.array([0.62, -0.09])
    prow[41:43] = tgt
    p_m, v_m = loop.g.foot_pos[1, :2].copy(), loop.g.d.qvel[:2].copy()
    T = sw.t_td_planned - lead - t_r + dt  # from the measurement at t_r to the end, reference time te_end

    def row(s, d):
        return [math.factorial(k) / math.factorial(k - d) * s ** (k - d) if k >= d else 0.0 for k in range(6)]

    A = np.array([row(0, 0), row(0, 1), row(0, 2), row(T, 0), row(T, 1), row(T, 2)])
    C = np.linalg.solve(A, np.array([p_m, v_m, np.zeros(2), tgt, np.zeros(2), np.zeros(2)]))
    n = int(round((sw.t_td_planned - t_r) / dt)) + 3
    for j in range(n):
        t = t_r + j * dt
        p, v, a = _xy(loop, sw, prow, t, planner=False)
        s = t + dt - t_r  # reference time t + dt minus the measurement's time t_r
        if s < T - 1e-9:
            np.testing.assert_allclose(p, np.array(row(s, 0)) @ C, atol=1e-9)
            np.testing.assert_allclose(v, np.array(row(s, 1)) @ C, atol=1e-8)
            np.testing.assert_allclose(a, np.array(row(s, 2)) @ C, atol=1e-6)
        else:
            np.testing.assert_array_equal(np.r_[p, v, a], np.r_[tgt, 0.0, 0.0, 0.0, 0.0])


def test_swing_reference_restarts_at_the_measured_foot_in_the_run(run3):
    # the default run (blend): at the first tick of each swing that has the other foot's planned contact
    # (its touch-down; lift-off for the first step) the WBC's horizontal swing reference is the
    # measured foot point of that tick
    cfg, out, data, _ = run3
    assert cfg.contact.swing_xy == "blend"
    n = 0
    for f in range(2):
        on = (data["wbc_stance"][:, f] < 0.5) & (data["foot_contact"][:, 1 - f] > 0.5)
        first = on & ~np.r_[False, on[:-1]]
        for k in np.flatnonzero(first):
            np.testing.assert_allclose(data["wbc_foot_ref"][k, 3 * f: 3 * f + 2], data["foot_pos"][k, 3 * f: 3 * f + 2],
                                       atol=1e-12, err_msg=f"foot {f} tick {k}")
            n += 1
    assert n >= 6, f"only {n} swings with a rebase in 3 s (one per 0.5 s phase)"
