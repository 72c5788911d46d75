"""The shared unpushed prefix of push trials (runsim.experiments.robot, docs/sweeps.md "Shared prefix").

A push trial run in a forked child that continues the worker's prefix (built by the trial's
``prepare`` hook before the fork, as the engine does) gives the same row (except wall times and
``prefix_shared_s``) and the same log, bit for bit in every channel, as a straight run of the same
config, with and without CoP adaptation; a run in the worker's own thread never touches the prefix.
"""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

pytest.importorskip("mujoco")
pytest.importorskip("runsim._core")

from runsim.experiments import robot  # noqa: E402
from runsim.sim import mujoco_run  # noqa: E402
from runsim.sweep.trial import run_guarded  # noqa: E402

#: push at the middle of the first left stance after 1.5 s (2.155 s); the planner switch of the
#: no-CoP setting at the left touch-down at 1.0 s; a 1 s window keeps the test short
BASE = {"angle_deg": 75.0, "duration_s": 0.2, "impulse_ns": 25.0, "window_s": 1.0, "require_converged": False,
        "push_after_s": 1.5, "nocop_switch_s": 1.0}
RUN_ONLY = {"sim_wall_s", "prefix_shared_s"}


def _log_digest(out) -> str:
    """SHA-256 over every channel's filled rows (name, shape, bytes), in name order."""
    h = hashlib.sha256()
    for name in sorted(out.log.data):
        a = np.ascontiguousarray(out.log.data[name][: out.log.rows])
        h.update(name.encode())
        h.update(repr(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def log_trial(config, seed):
    """A trial that reports the log's digest of a push run continued from the shared prefix."""
    cfg = robot._base_config(robot.push_overrides(config))
    out, prefix_s = robot._simulate_push(cfg)
    return {"digest": _log_digest(out), "rows": out.log.rows, "prefix_shared_s": prefix_s, "fell": out.fell,
            "push_start_tick": int(out.log.attrs["push_start_s"] / cfg.sim.control_dt_s + 0.5)}


log_trial.prepare = robot.push_prepare


@pytest.fixture(autouse=True)
def _fresh_cache():
    robot._PREFIXES.clear()
    yield
    robot._PREFIXES.clear()


@pytest.mark.parametrize("cop", [True, False])
def test_shared_prefix_gives_the_straight_run_bit_for_bit(cop):
    config = {**BASE, "cop_adaptation": cop}
    cfg = robot._base_config(robot.push_overrides(config))
    straight = mujoco_run.simulate(cfg, record_frames=False)
    assert straight.log.attrs["push_start_s"] == pytest.approx(2.155)
    if not cop:
        assert straight.log.attrs["planner_switch_s"] == pytest.approx(1.0)

    res = run_guarded(log_trial, config, 0, timeout_s=600)
    assert res["status"] == "ok", res["error"]
    row = res["row"]
    # the child did continue the prefix: 1.5 s (the push's earliest tick) came from the worker
    assert row["prefix_shared_s"] == pytest.approx(1.5)
    assert row["rows"] == straight.log.rows
    assert row["push_start_tick"] == 2155
    assert row["digest"] == _log_digest(straight)
    # the worker's own copy was not advanced by the child
    (pre,) = robot._PREFIXES.values()
    assert pre.state.loop.ticks == pre.ticks == 1500

    # the trial's row: forked (from the prefix) equals in-thread (straight), wall times aside
    forked = run_guarded(robot.push_trial, config, 0, timeout_s=600)
    thread = run_guarded(robot.push_trial, config, 0, isolate=False)
    assert forked["status"] == thread["status"] == "ok"
    assert forked["row"]["prefix_shared_s"] == pytest.approx(1.5)
    assert thread["row"]["prefix_shared_s"] == 0.0
    a = {k: v for k, v in forked["row"].items() if k not in RUN_ONLY}
    b = {k: v for k, v in thread["row"].items() if k not in RUN_ONLY}
    assert a == b
    assert pre.state.loop.ticks == 1500  # the thread run did not use (or advance) the prefix


def test_a_longer_trial_of_the_same_key_rebuilds_the_prefix_with_room_for_it():
    short = {**BASE, "cop_adaptation": True, "duration_s": 0.2}
    long = {**short, "duration_s": 0.8, "impulse_ns": 20.0}
    robot.push_prepare(short)
    (p1,) = robot._PREFIXES.values()
    robot.push_prepare(long)  # same key (only the push differs), needs 0.6 s more log
    (p2,) = robot._PREFIXES.values()
    assert p2 is not p1 and p2.capacity == p1.capacity + 600
    robot.push_prepare(short)  # fits: kept
    (p3,) = robot._PREFIXES.values()
    assert p3 is p2
    res = run_guarded(log_trial, long, 0, timeout_s=600)
    assert res["status"] == "ok", res["error"]
    straight = mujoco_run.simulate(robot._base_config(robot.push_overrides(long)), record_frames=False)
    assert res["row"]["digest"] == _log_digest(straight) and res["row"]["prefix_shared_s"] > 0


def test_prefix_key_ignores_only_the_push_and_the_length():
    a = robot._base_config(robot.push_overrides({**BASE, "cop_adaptation": True}))
    b = robot._base_config(robot.push_overrides({**BASE, "cop_adaptation": True, "angle_deg": 200.0,
                                                 "impulse_ns": 90.0, "duration_s": 0.8, "window_s": 3.0}))
    c = robot._base_config(robot.push_overrides({**BASE, "cop_adaptation": False}))
    d = robot._base_config(robot.push_overrides({**BASE, "cop_adaptation": True, "push_after_s": 2.0}))
    assert robot.prefix_key(a) == robot.prefix_key(b)
    assert robot.prefix_key(a) != robot.prefix_key(c)
    assert robot.prefix_key(a) != robot.prefix_key(d)
