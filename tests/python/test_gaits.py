"""Gaits behind the one controller step: the [schedule] config (gaits and commanded speeds over
time, runsim._core.control.GaitSchedule) and closed-loop runs of each gait (docs/gaits.md)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

pytest.importorskip("mujoco")

from runsim.config.base import ConfigError, dump_toml, from_dict, load_config  # noqa: E402
from runsim.config.wbc import pyramid_mu  # noqa: E402
from runsim.sim import mujoco_run  # noqa: E402


def _cfg(segments, acc=0.5, **kw):
    return from_dict(mujoco_run.MujocoRunConfig, {"schedule": {"acc_mps2": acc, "segments": segments}, **kw})


def test_schedule_config_round_trips_and_builds_the_cxx_schedule(tmp_path):
    cfg = _cfg([{"t_s": 0.0, "gait": "running", "v_mps": [0.5, 0.0, 0.0]},
                {"t_s": 4.0, "gait": "running", "v_mps": [1.0, 0.1, 0.0]}], acc=0.25)
    g = mujoco_run.gait_schedule(cfg.schedule)
    segs = g.segments()
    assert g.n == 2 and g.acc_mps2 == 0.25
    assert [s.t_s for s in segs] == [0.0, 4.0]
    np.testing.assert_array_equal(segs[1].v_ref, [1.0, 0.1, 0.0])
    assert g.active(3.999) == 0 and g.active(4.0) == 1
    # the resolved config is written back as TOML (an array of tables) and reads the same
    path = tmp_path / "c.toml"
    dump_toml(cfg, path)
    assert load_config(mujoco_run.MujocoRunConfig, path) == cfg


@pytest.mark.parametrize(("segments", "message"), [
    ([{"t_s": 1.0, "gait": "running"}], "schedule.segments: segment 0: the first segment must start at t_s = 0"),
    ([{"t_s": 0.0, "gait": "running"}, {"t_s": 0.0, "gait": "running"}], "t_s must increase"),
    ([{"t_s": 0.0, "gait": "hopping"}, {"t_s": 2.0, "gait": "running"}], "hopping cannot be mixed"),
    ([{"t_s": 0.0, "gait": "jogging"}], r"schedule.segments\[0\].gait: must be one of"),
    ([{"t_s": 0.0, "gait": "running", "v_mps": [9.0, 0.0, 0.0]}], r"schedule.segments\[0\].v_mps: must be <= 5.0"),
])
def test_bad_schedule_names_the_problem(segments, message):
    with pytest.raises(ConfigError, match=message):
        _cfg(segments)


@pytest.mark.slow
def test_running_speed_schedule_ramps_the_command_in_the_closed_loop():
    """From a standstill the command rises at acc_mps2 to the first segment's speed, then to the
    second's; the planner runs at the command (log v_cmd) and the robot follows without falling."""
    cfg = _cfg([{"t_s": 0.0, "gait": "running", "v_mps": [0.5, 0.0, 0.0]},
                {"t_s": 2.0, "gait": "running", "v_mps": [0.8, 0.0, 0.0]}], acc=0.5, duration_s=4.0)
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert not out.fell, out.reason
    log = {k: a[: out.log.rows] for k, a in out.log.data.items()}
    t = log["t"][:, 0]
    v = log["v_cmd"][:, 0]
    dt = cfg.sim.control_dt_s
    # the rate limit: never more than acc dt per tick, and the exact ramp times
    assert np.max(np.abs(np.diff(v))) <= 0.5 * dt + 1e-12
    assert v[0] == pytest.approx(0.5 * dt)
    assert np.all(v[t < 0.999 - 1e-9] < 0.5) and v[np.searchsorted(t, 1.0)] == pytest.approx(0.5, abs=1e-12)
    assert v[np.searchsorted(t, 2.5)] == pytest.approx(0.5 + 0.5 * (0.5 + dt), abs=1e-9)  # the tick at 2.0 s moves too
    assert v[-1] == pytest.approx(0.8, abs=1e-12)
    assert np.all(log["gait"][:, 0] == 0)  # running throughout
    # the robot follows: mean speed over the last second near the final command
    last = t > t[-1] - 1.0
    com = log["com_pos"][last, 0]
    speed = (com[-1] - com[0]) / (t[last][-1] - t[last][0])
    assert speed == pytest.approx(0.8, abs=0.15)


def _gait_run(segments, duration_s, acc=0.5):
    """A closed-loop run with a gait schedule (the shipped running settings); returns the config,
    the outcome and the log's rows as a dict."""
    cfg = _cfg(segments, acc=acc, duration_s=duration_s)
    out = mujoco_run.simulate(cfg, record_frames=False)
    log = {k: a[: out.log.rows] for k, a in out.log.data.items()}
    return cfg, out, log


def _expect_continuous_hand_overs(log, dt, expected):
    """The CoM reference is continuous at every hand-over: the position moves by its velocity over
    the tick within 1 mm, the velocity jumps by less than 0.05 m/s (issue: every gait)."""
    from runsim.analysis.robot_metrics import gait_results

    g = gait_results(log, dt)
    assert [(s["from"], s["to"]) for s in g["switches"]] == expected
    for s in g["switches"]:
        assert s["com_ref_position_jump_mm"] < 1.0, s
        assert s["com_ref_velocity_jump_mps"] < 0.05, s
    return g


@pytest.mark.slow
def test_walking_from_a_standstill_within_friction_and_torque_limits():
    """4 s of DCM walking at 0.4 m/s: no fall, alternating single supports, the double-support
    force distribution (both feet loaded) inside the friction pyramid and the torque limits."""
    cfg, out, log = _gait_run([{"t_s": 0.0, "gait": "walking", "v_mps": [0.4, 0.0, 0.0]}], 4.0)
    assert not out.fell, out.reason
    assert np.all(log["gait"][:, 0] == 2)
    planned = log["foot_contact"] > 0.5
    # single supports alternate: each foot lifts at least twice, never both at once
    lifts = [np.sum(planned[:-1, f] & ~planned[1:, f]) for f in range(2)]
    assert min(lifts) >= 2, lifts
    assert not np.any(~planned[:, 0] & ~planned[:, 1])
    f = log["contact_forces"].reshape(-1, 8, 3)
    ds = planned[:, 0] & planned[:, 1] & (log["contact_scale"].min(axis=1) > 0.999)
    assert ds.sum() > 200, "double-support ticks"
    fz = f[ds, :, 2]
    ft = np.abs(f[ds, :, 0]) + np.abs(f[ds, :, 1])  # the WBC's pyramid, MuJoCo's cone (test_friction.py)
    assert np.all(fz >= -1e-6)
    assert np.all(ft <= pyramid_mu(cfg) * fz + 1e-6)
    # both feet carry load in double support (a shared distribution, not one foot only)
    per_foot = fz.reshape(-1, 2, 4).sum(axis=2)
    assert np.median(per_foot.min(axis=1)) > 20.0
    assert np.all(np.abs(log["torques"]) <= out.tau_max + 1e-6)
    t = log["t"][:, 0]
    late = t > 2.0
    speed = (log["com_pos"][late, 0][-1] - log["com_pos"][late, 0][0]) / (t[late][-1] - t[late][0])
    assert speed == pytest.approx(0.4, abs=0.06)


@pytest.mark.slow
def test_walk_to_run_hands_over_at_a_left_stance_continuously():
    cfg, out, log = _gait_run([{"t_s": 0.0, "gait": "walking", "v_mps": [0.4, 0.0, 0.0]},
                               {"t_s": 2.0, "gait": "running", "v_mps": [0.6, 0.0, 0.0]}], 6.0)
    assert not out.fell, out.reason
    g = _expect_continuous_hand_overs(log, cfg.sim.control_dt_s, [("walking", "running")])
    k = int(np.searchsorted(log["t"][:, 0], g["switches"][0]["t_s"]))
    # the start of a left stance (running phase 1 on the left foot, right foot lifting)
    assert log["stance_foot"][k, 0] == 0 and log["foot_contact"][k, 0] == 1 and log["foot_contact"][k, 1] == 0
    assert 2.0 <= g["switches"][0]["t_s"] < 3.0
    # running afterwards: flights (no planned contact) and the speed reached
    run = log["gait"][:, 0] == 0
    flights = ~(log["foot_contact"][run] > 0.5).any(axis=1)
    assert flights.sum() > 300
    assert g["segments"][-1]["mean_speed_x_mps"] == pytest.approx(0.6, abs=0.15)


@pytest.mark.slow
def test_run_to_walk_to_stop_ends_standing():
    cfg, out, log = _gait_run([{"t_s": 0.0, "gait": "running", "v_mps": [0.5, 0.0, 0.0]},
                               {"t_s": 2.5, "gait": "walking", "v_mps": [0.4, 0.0, 0.0]},
                               {"t_s": 4.5, "gait": "standing"}], 8.0)
    assert not out.fell, out.reason
    g = _expect_continuous_hand_overs(log, cfg.sim.control_dt_s, [("running", "walking"), ("walking", "standing")])
    assert g["standing_at_end"], g
    assert np.all(log["foot_contact_actual"][-500:] > 0.5), "both feet down for the last 0.5 s"


def test_gait_job_writes_snapshots_and_refuses_a_speed(tmp_path, capsys):
    import argparse

    from runsim import cli_mujoco
    from runsim.record.video import gl_available

    args = argparse.Namespace(job="transition", config=None, out=tmp_path / "t", duration=1.0, speed=0.8,
                              video=False, set=[])
    with pytest.raises(ConfigError, match="--speed: the transition job's speeds are its config's"):
        cli_mujoco.main(args)
    args = argparse.Namespace(job="walk", config=None, out=tmp_path / "w", duration=1.0, speed=0.3, video=False,
                              set=[])
    assert cli_mujoco.main(args) == 0
    cfg = load_config(mujoco_run.MujocoRunConfig, tmp_path / "w" / "config.resolved.toml")
    assert cfg.schedule.segments[0].gait == "walking" and cfg.schedule.segments[0].v_mps == (0.3, 0.0, 0.0)
    assert "walking:" in capsys.readouterr().out
    if gl_available()[0]:
        assert (tmp_path / "w" / "plots" / "robot_snapshots.png").stat().st_size > 10_000


def test_walking_section_covers_every_cxx_field_and_reaches_the_controller():
    """[walking] has a key for every WalkingParams member the run does not derive (with the C++
    default), and the controller settings carry the keys and the derived members."""
    from runsim._core import planner as cp

    fields = {f["name"]: f for f in cp.WalkingParams.fields()}
    keys = mujoco_run.RunWalkingConfig.CXX_FIELDS
    assert set(keys.values()) | set(mujoco_run.RUN_WALKING_DERIVED) == set(fields)
    cfg = _cfg([{"t_s": 0.0, "gait": "walking", "v_mps": [0.3, 0.0, 0.0]}], acc=0.7,
               walking={"com_height_m": 0.7, "k_dcm": 2.5})
    s = mujoco_run.controller_settings(cfg)
    assert s.walking.com_height_m == 0.7 and s.walking.k_dcm == 2.5
    assert s.walking.acc_max_mps2 == 0.7 and s.walking.dt_s == cfg.sim.control_dt_s
    assert s.walking.mass_kg == cfg.planner.mass_kg
    assert mujoco_run.RunWalkingConfig().single_support_s == fields["single_support_s"]["default"]
    with pytest.raises(ConfigError, match="walking.v_ref_mps: unknown key"):
        _cfg([{"t_s": 0.0, "gait": "walking"}], walking={"v_ref_mps": [0.1, 0.0, 0.0]})


@pytest.mark.slow
def test_hopping_lands_both_feet_together_without_falling():
    """The shipped hopping config (`runsim mujoco hop`, thesis 4.3: 0.3 m/s) for 3 s from a standstill: no
    fall; at every planned touch-down both feet's targets share x and z and lie W_nom apart in y;
    both soles touch down and lift off within a few ticks of each other in every hop; the
    planner's CoP stays in the box spanned by both feet (the hopping support polygon)."""
    from runsim.analysis import robot_metrics
    from runsim.config.builtin import builtin_path

    cfg = dataclasses.replace(load_config(mujoco_run.MujocoRunConfig, builtin_path("mujoco_hop")), duration_s=3.0)
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert not out.fell, out.reason
    log = {k: a[: out.log.rows] for k, a in out.log.data.items()}
    assert np.all(log["gait"][:, 0] == robot_metrics.GAIT_HOPPING)
    stance = log["subphase"][:, 0] > 0.5
    td = np.flatnonzero(stance[1:] & ~stance[:-1]) + 1
    assert td.size >= 5  # 2 Hz: a hop every 0.5 s
    ref = log["ref_foot_pos"][td - 1].reshape(-1, 2, 3)  # the targets the feet were sent to
    np.testing.assert_allclose(ref[:, 0, [0, 2]], ref[:, 1, [0, 2]], atol=1e-6)
    np.testing.assert_allclose(ref[:, 0, 1] - ref[:, 1, 1], cfg.planner.step_width_nominal_m, atol=1e-6)
    # both soles land and lift together (measured), and both feet are in the WBC's stance mid-stance
    hops = robot_metrics.robot_steps(log, cfg.planner.n_preview, cfg.planner.z_td_des_m)
    assert len(hops) == td.size + 1 and all(h["foot"] == "both" for h in hops)
    for h in hops[1:]:
        assert None not in h["touchdown_s"], h
        assert h["landing_spread_s"] <= 0.010, h
    assert all(h["takeoff_spread_s"] <= 0.010 for h in hops if h["takeoff_spread_s"] is not None)
    mid = td + int(round(0.5 * cfg.planner.stance_time_s / cfg.sim.control_dt_s))
    assert np.all(log["wbc_stance"][mid[mid < stance.size]] > 0.5)
    # the CoP in the support box of both (measured, captured) feet
    half = 0.5 * np.array([cfg.planner.foot_length_m, cfg.planner.foot_width_m])
    for k in td:
        end = k
        while end + 1 < stance.size and stance[end + 1]:
            end += 1
        feet = log["foot_pos"][k].reshape(2, 3)[:, :2]
        cop = log["cop"][k: end + 1]
        assert np.all(cop >= feet.min(axis=0) - half - 1e-6) and np.all(cop <= feet.max(axis=0) + half + 1e-6)
