"""Gaits behind the one controller step: the [schedule] config (gaits and commanded speeds over
time, runsim._core.control.GaitSchedule) and closed-loop runs of each gait (docs/gaits.md)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("mujoco")

from runsim.config.base import ConfigError, dump_toml, from_dict, load_config  # noqa: E402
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
