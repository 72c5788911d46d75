"""Closed-loop running in MuJoCo (thesis ch. 7): a 3 s run from a standstill with the robot's own
actuator limits, checked tick by tick (no fall, limits, friction, feedback wiring), plus the
contact-switching state machine, the log format, configs and the CLI job.
"""

from __future__ import annotations

import argparse

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
_core = pytest.importorskip("runsim._core")

from runsim.analysis import metrics
from runsim.sim import mujoco_run
from runsim.sim import robot  # noqa: E402
from runsim.config.base import ConfigError, from_dict, load_config  # noqa: E402
from runsim.config.wbc import pyramid_mu  # noqa: E402
from runsim.record.log import load_log  # noqa: E402
from runsim.analysis.robot_metrics import flight_and_liftoff, robot_steps, run_results  # noqa: E402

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
    excess = np.abs(f[..., 0]) + np.abs(f[..., 1]) - pyramid_mu(cfg) * fz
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
    """Lift-off exactly at the planned take-off, with the contact ramp (started contact.unload_lead_s
    = wbc.ramp_time before it) at 0 there; touch-down no later than planned + timeout."""
    cfg, _, data, _ = run3
    assert cfg.contact.unload_lead_s == cfg.wbc.ramp_time
    for k in range(2):
        planned = data["foot_contact"][:, k] > 0.5
        wbc = data["wbc_stance"][:, k] > 0.5
        lift_plan = np.flatnonzero(planned[:-1] & ~planned[1:]) + 1
        lift_wbc = np.flatnonzero(wbc[:-1] & ~wbc[1:]) + 1
        if k == 1:  # the right foot lifts at t = 0 (planner start), before the first logged transition
            assert not wbc[0] and not planned[0]
        np.testing.assert_array_equal(lift_plan, lift_wbc)
        assert np.all(data["contact_scale"][lift_plan, k] == 0.0), "no contact force at the take-off tick"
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
    r = run_results(data, schema["attrs"], phase_time_s=cfg.planner.phase_time_s, mu=pyramid_mu(cfg),
                    tau_max=out.tau_max, fell=out.fell, fell_at_s=out.fell_at_s, reason=out.reason, wall_s=1.0)
    assert r["fell"] is False and r["outcome"] == "completed"
    assert r["torque_limits"] == "robot"
    assert len(r["adjustment_per_step_mm"]) == r["steps"]
    assert r["max_torque_ratio"] <= 1.0 + LIMIT_TOL
    assert r["peak_torques"]["leg_length_l"] == pytest.approx(np.max(np.abs(data["torques"][:, 3])))
    assert r["mean_td_height_error_mm"] == pytest.approx(
        1e3 * np.mean([abs(s["td_height_error_m"]) for s in r["step_records"][1:]]))


def _gait_log(drag_s: float, dt: float = 1e-3, t_s: float = 0.31, t_f: float = 0.19, n_steps: int = 8):
    """Channels of an ideal alternating run: left stance first, each sole touching the floor as
    planned except that it leaves drag_s late at 10 N; the swing foot 50 mm up while the other stands."""
    T = t_s + t_f
    n = int(round(n_steps * T / dt))
    t = np.arange(n) * dt
    # foot_contact of row k is the plan at t + dt; foot f stands from f T to f T + t_s, every 2 T
    tp = (t + dt)[:, None] - np.array([0.0, T])[None, :]
    ph = np.mod(tp, 2 * T)
    plan = (ph < t_s - 1e-9) & (tp >= -1e-9) | (tp < -1e-9) & (np.arange(2) == 0)[None, :]
    act = (ph < t_s + drag_s - 1e-9) & (tp >= -1e-9) | (tp < -1e-9) & (np.arange(2) == 0)[None, :]
    fz = np.where(act & ~plan, 10.0, np.where(act, 400.0, 0.0))
    z = np.where(~act, 0.05, -0.0005)
    foot_pos = np.zeros((n, 6))
    foot_pos[:, 2], foot_pos[:, 5] = z[:, 0], z[:, 1]
    return {"t": t[:, None], "foot_contact": plan.astype(float), "foot_contact_actual": act.astype(float),
            "mujoco_contact_fz": fz, "foot_pos": foot_pos}, t_f / T


@pytest.mark.parametrize("drag_s", [0.0, 0.02])
def test_flight_share_metrics_on_a_made_up_gait(drag_s):
    data, planned = _gait_log(drag_s)
    r = flight_and_liftoff(data, foot_height_m=-0.0005, steady_from_s=1.0)
    assert r["flight_share_planned"] == pytest.approx(planned, abs=1e-12)
    # every step loses the drag from its flight: (T_f - drag) / T
    assert r["flight_share_mean"] == pytest.approx(planned - drag_s / 0.5, abs=1e-12)
    assert r["flight_share_min"] == pytest.approx(r["flight_share_mean"], abs=1e-12)
    assert r["liftoff_drag_ms"] == pytest.approx(1e3 * drag_s, abs=1e-9)
    assert r["liftoff_drag_force_n"] == pytest.approx(10.0 if drag_s else 0.0)
    assert r["min_swing_clearance_mm"] == pytest.approx(50.5)


@pytest.mark.slow
def test_swing_foot_leaves_the_floor_and_the_flight_share_matches_the_plan(tmp_path):
    """Issue 12: measured flight share at 2 Hz within 2 percentage points of T_f / T (before the
    contact ramp ended at the take-off: 33.5 % of 38 %, the lifting foot held ~20 ms at ~8 N)."""
    cfg = mujoco_run.MujocoRunConfig(duration_s=4.0)
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert not out.fell, f"fell at {out.fell_at_s} s: {out.reason}"
    path = tmp_path / "log.npz"
    out.log.save(path)
    data, schema = load_log(path)
    r = flight_and_liftoff(data, schema["attrs"]["foot_height_m"])
    t_f, t_s = cfg.planner.flight_time_s, cfg.planner.stance_time_s
    assert r["flight_share_planned"] == pytest.approx(t_f / (t_f + t_s), abs=1e-3)
    assert len(r["flight_share_per_step"]) >= 3
    assert abs(r["flight_share_mean"] - r["flight_share_planned"]) <= 0.02, r["flight_share_per_step"]
    # before: 7.3 ms (max 10) at 8.7 N on this model (20.7 ms at 8.4 N on the model before the facts); now 1 ms
    assert r["liftoff_drag_max_ms"] <= 5.0, "the lifting foot stays on the floor after its take-off"
    assert r["liftoff_drag_force_n"] < 4.0, "the lifting foot pushes on the floor after its take-off"
    assert r["min_swing_clearance_mm"] > 20.0, "the swing foot passes the stance leg low"


def _floor_contacts(m, d, soles):
    """([left sole touches the floor, right sole], another geom touches it) by a plain scan of d.contact."""
    floor = m.geom("floor").id
    want, other = [False, False], False
    for i in range(d.ncon):
        g1, g2 = int(d.contact.geom1[i]), int(d.contact.geom2[i])
        if floor not in (g1, g2):
            continue
        g = g2 if g1 == floor else g1
        if g in soles:
            want[soles.index(g)] = True
        else:
            other = True
    return want, other


def test_sole_forces_match_mj_contact_force():
    # the C++ plant reads the normal force from efc_force (pyramid edges); mj_contactForce decodes it
    loop, m, d = mujoco_run.build_loop(mujoco_run.MujocoRunConfig(duration_s=1.0))
    plant = _core.mujoco.KangarooPlant(m, d)
    soles = [m.geom("sole_l").id, m.geom("sole_r").id]
    f6 = np.zeros(6)
    for _ in range(5):
        loop.run(30)
        ref = np.zeros(2)
        for i in range(d.ncon):
            c = d.contact[i]
            for s in range(2):
                if soles[s] in (c.geom1, c.geom2):
                    mujoco.mj_contactForce(m, d, i, f6)
                    ref[s] += f6[0]
        np.testing.assert_allclose(plant.sole_normal_forces(), ref, rtol=1e-9, atol=1e-9)
        assert ref[0] > 100.0, "the left foot carries the robot in the first stance"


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
    # a [wbc] table overrides the run's WbcConfig(w_swing_max=1000) field by field: every shipped run
    # config has the MuJoCo run's swing weight (tests/python/test_params.py checks the override itself)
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
    # a sideways push of 200 N s (1000 N for 0.2 s), about 7x the largest lateral push the run
    # recovers from (docs/mujoco_run.md), topples the robot (it fell at 1.3 s when this was written;
    # Table A.3's 0.83 m touch-down height, used here before, no longer falls with the model to the
    # public facts)
    cfg = from_dict(mujoco_run.MujocoRunConfig, {"duration_s": 4.0, "push": {
        "force_n": 1000.0, "angle_deg": 90.0, "duration_s": 0.2, "after_s": 1.0}})
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert out.fell and out.fell_at_s is not None and out.fell_at_s < 4.0
    assert out.log.rows == int(round(out.fell_at_s / cfg.sim.control_dt_s))
    assert out.reason


def test_contact_flags_match_a_scan_of_the_contacts():
    # the C++ plant's sole/body contact flags against a plain scan of MuJoCo's contact list, over a
    # second of running (both feet on, one foot on, flight)
    loop, m, d = mujoco_run.build_loop(mujoco_run.MujocoRunConfig(duration_s=1.0))
    plant = _core.mujoco.KangarooPlant(m, d)
    meas = _core.control.Measurement(m.nv, plant.n_links)
    soles = [m.geom("sole_l").id, m.geom("sole_r").id]
    seen = set()
    for k in range(1000):
        loop.run(1)
        mujoco.mj_forward(m, d)  # contacts of the new state, as the next tick sees them
        want, other = _floor_contacts(m, d, soles)
        plant.gather(meas)
        assert list(meas.sole_contact) == want and plant.body_contact == other, f"tick {k}"
        seen.add(tuple(want))
    assert {(True, True), (True, False), (False, False)} <= seen, seen


def _gathered(g, d):
    """(Measurement field, the Python gatherer's array) of every dynamics input of the controller."""
    return (("M", g.M), ("h", g.h), ("qvel", d.qvel), ("J_feet", g.J_feet), ("dJqd_feet", g.dJqd_feet),
            ("foot_pos", g.foot_pos), ("foot_rot", g.foot_rot), ("J_torso", g.J_torso), ("dJqd_torso", g.dJqd_torso),
            ("torso_rot", g.torso_rot), ("J_link", g.J_link), ("dJqd_link", g.dJqd_link), ("com_pos", g.com),
            ("com_vel", g.com_vel))


def test_cpp_gather_matches_the_python_gatherer():
    # the two gatherers (C++ KangarooPlant through MuJoCo's C API, runsim.sim.robot.DynamicsGatherer
    # through the Python bindings) read the same MuJoCo quantities: equal to round-off, mid-run
    loop, m, d = mujoco_run.build_loop(mujoco_run.MujocoRunConfig(duration_s=1.0))
    plant = _core.mujoco.KangarooPlant(m, d)
    meas = _core.control.Measurement(m.nv, plant.n_links)
    g = robot.DynamicsGatherer(m, d)
    for _ in range(4):
        loop.run(173)
        mujoco.mj_forward(m, d)
        plant.gather(meas)
        g.gather()
        g.update_com_velocity()
        for name, ref in _gathered(g, d):
            np.testing.assert_allclose(getattr(meas, name), ref, rtol=1e-12, atol=1e-12, err_msg=name)


def test_controller_step_from_python_equals_the_cpp_loop():
    # RunningController.step driven from Python with MuJoCo-free inputs (numpy arrays gathered by
    # runsim.sim.robot, contacts from a scan) replays the C++ closed loop: at each logged state the
    # same torques, to the QP's round-off
    cfg = mujoco_run.MujocoRunConfig(duration_s=1.2)
    out = mujoco_run.simulate(cfg, record_frames=False)
    data = {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}
    m, d = mujoco_run.initial_state(cfg)
    dt = cfg.sim.control_dt_s
    params = mujoco_run.make_planner_params(cfg.planner, dt)
    params.foot_height_m = out.foot_height_m
    from runsim.config.wbc import to_settings

    args = robot.wbc_model_arguments(m)
    ctrl = _core.control.RunningController(_core.wbc.WbcModel(**args), params, to_settings(cfg.wbc, cfg.sim),
                                           mujoco_run.controller_settings(cfg))
    meas = _core.control.Measurement(m.nv, args["n_links"])
    g = robot.DynamicsGatherer(m, d)
    soles = [m.geom("sole_l").id, m.geom("sole_r").id]
    for k in range(out.log.rows):
        d.qpos[:], d.qvel[:] = data["qpos"][k], data["qvel"][k]
        mujoco.mj_forward(m, d)
        g.gather()
        g.update_com_velocity()
        for name, src in _gathered(g, d):
            getattr(meas, name)[...] = src
        meas.sole_contact = _floor_contacts(m, d, soles)[0]
        ctrl.step(meas)
        # (1e-5: the CoM estimate feeds the WBC's contact forces of each tick into the next plan, so the
        # QP's round-off of one tick reaches the next ones; seen 2e-6 N m after 800 ticks)
        np.testing.assert_allclose(ctrl.tau, data["torques"][k], rtol=1e-5, atol=1e-5, err_msg=f"tick {k}")
        assert bool(ctrl.stance(0)) == bool(data["wbc_stance"][k, 0]) and bool(ctrl.stance(1)) == bool(data["wbc_stance"][k, 1])


# The contact switch, the landing profile and the horizontal blend/rebase of the swing reference
# are unit-tested in C++ beside their code (cpp/control/tests/control_test.cpp).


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


# --- perturbations applied by the C++ loop (runsim.sim.perturb, [perturb]) ---------------------------

def test_model_errors_are_unknown_to_the_controller():
    # the simulated robot is 10 % heavier with its torso CoM moved; the controller's model is the nominal one
    cfg = from_dict(mujoco_run.MujocoRunConfig, {"duration_s": 0.5, "perturb": {"mass_scale": 1.1,
                                                                                "torso_com_offset_m": [0.02, 0.0, 0.0]}})
    loop, m, d = mujoco_run.build_loop(cfg)
    nominal, _ = mujoco_run.initial_state(cfg)
    assert float(np.sum(m.body_mass)) == pytest.approx(1.1 * float(np.sum(nominal.body_mass)))
    assert loop.controller_mass_kg == pytest.approx(float(np.sum(nominal.body_mass)), rel=1e-12)
    loop.run(500)
    assert loop.status == _core.mujoco.LoopStatus.COMPLETED
    data = loop.log_channels()
    # the log's CoM is the simulated robot's (MuJoCo's subtree_com of the perturbed model), which the
    # nominal model the controller believes in puts elsewhere
    ds = mujoco.MjData(m)
    ds.qpos[:], ds.qvel[:] = data["qpos"][499], data["qvel"][499]
    mujoco.mj_forward(m, ds)
    np.testing.assert_allclose(data["com_pos"][499], ds.subtree_com[0], atol=1e-12)
    dn = mujoco.MjData(nominal)
    dn.qpos[:] = data["qpos"][499]
    mujoco.mj_forward(nominal, dn)
    assert np.linalg.norm(ds.subtree_com[0] - dn.subtree_com[0]) > 1e-3


def test_actuation_delay_applies_the_command_of_k_minus_n():
    cfg = from_dict(mujoco_run.MujocoRunConfig, {"duration_s": 0.2, "perturb": {"actuation_delay_ticks": 3}})
    loop, m, d = mujoco_run.build_loop(cfg)
    applied = []
    for _ in range(100):
        loop.run(1)
        applied.append(np.array(d.ctrl))
    tau = loop.log_channels()["torques"]
    for k in range(100):
        np.testing.assert_array_equal(applied[k], tau[max(k - 3, 0)], err_msg=f"tick {k}")


def test_sensing_noise_is_seeded():
    # the noise reaches the planner (its reference moves), not the log's CoM (the simulated robot's)
    def run(seed, sd):
        cfg = from_dict(mujoco_run.MujocoRunConfig, {"duration_s": 0.1, "perturb": {"com_noise_m": sd, "seed": seed}})
        out = mujoco_run.simulate(cfg, record_frames=False)
        assert (out.log.attrs["perturb_applied"] is not None) == (sd > 0.0)
        return {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}

    a, b, c, clean = run(1, 0.002), run(1, 0.002), run(2, 0.002), run(1, 0.0)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert not np.array_equal(a["torques"], c["torques"])
    np.testing.assert_array_equal(a["com_pos"][0], clean["com_pos"][0])  # the same true start
    # tick 0: the planner started from the noisy CoM, about the noise's size away from the clean start
    d0 = np.abs(a["ref_com_pos"][0] - clean["ref_com_pos"][0]).max()
    assert 0.0 < d0 < 5 * 0.002
