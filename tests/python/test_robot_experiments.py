"""Pushes while running (thesis 7.1) and the robot experiments (push-recovery, top-speed).

A push run's log carries the push force exactly in its window (start: the middle of a left
stance by the planner's clock), the push acts from exactly that tick on (an unpushed run of the
same config is bit-identical before it), a small push is recovered, a huge one is a fall that
stops the run with its log and results kept, the planner switch turns CoP adaptation off, bad
push configs name the key, and both experiments run end to end in their --quick form.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
_core = pytest.importorskip("runsim._core")

from runsim.sim import mujoco_run
from runsim.experiments import robot as robot_experiments  # noqa: E402
from runsim.config.base import ConfigError, from_dict  # noqa: E402
from runsim.record.log import load_log  # noqa: E402

# the push starts at the middle of the first left stance at or after 1.0 s: left touch-downs are
# at 0, 1.0, 2.0 s (2 Hz, the planner starts at a left touch-down), the middle T_s / 2 = 0.155 s later
AFTER_S = 1.0
SMALL = {"force_n": 20.0, "angle_deg": 30.0, "duration_s": 0.2, "after_s": AFTER_S}
# after the push: 1.5 s (three steps) without a fall counts as recovered here
DURATION_S = 1.155 + 0.2 + 1.5


def _cfg(push: dict, duration_s: float = DURATION_S, **extra) -> mujoco_run.MujocoRunConfig:
    return from_dict(mujoco_run.MujocoRunConfig, {"duration_s": duration_s, "push": push, **extra})


@pytest.fixture(scope="module")
def pushed():
    cfg = _cfg(SMALL)
    return cfg, mujoco_run.simulate(cfg, record_frames=False)


@pytest.fixture(scope="module")
def unpushed():
    cfg = _cfg({**SMALL, "force_n": 0.0})
    return cfg, mujoco_run.simulate(cfg, record_frames=False)


def test_push_force_exactly_in_the_configured_window(pushed):
    cfg, out = pushed
    D = {k: v[: out.log.rows] for k, v in out.log.data.items()}
    dt = cfg.sim.control_dt_s
    k0 = int(round(robot_experiments.push_start_s(cfg) / dt))
    assert k0 == 1155
    n_push = int(round(cfg.push.duration_s / dt))
    on = np.flatnonzero(np.any(D["push_force"] != 0.0, axis=1))
    assert on.size == n_push and on[0] == k0 and on[-1] == k0 + n_push - 1, (on[:3], on[-3:])
    want = [20.0 * math.cos(math.radians(30.0)), 20.0 * math.sin(math.radians(30.0)), 0.0]
    assert np.array_equal(D["push_force"][on], np.tile(want, (n_push, 1)))
    # the start is the middle of a left stance by the planner's clock: t_p,1 = T_f + T_s / 2
    Tf, Ts = cfg.planner.flight_time_s, cfg.planner.stance_time_s
    assert D["subphase"][k0, 0] == 1.0 and D["stance_foot"][k0, 0] == 0.0
    assert abs(D["phase_time"][k0, 0] - (Tf + 0.5 * Ts)) < 0.5 * dt
    assert D["phase_time"][k0 - 1, 0] < Tf + 0.5 * Ts - 0.5 * dt
    a = out.log.attrs
    assert a["push_start_s"] == pytest.approx(k0 * dt) and a["push_end_s"] == pytest.approx((k0 + n_push) * dt)
    assert a["push_impulse_ns"] == pytest.approx(20.0 * 0.2)


def test_push_acts_from_its_first_tick(pushed, unpushed):
    # same config without the push: the states agree bit for bit up to the push's first tick and
    # differ right after it (the force enters the integration of exactly that tick)
    _, a = pushed
    _, b = unpushed
    qa, qb = a.log.data["qpos"], b.log.data["qpos"]
    k0 = 1155
    assert np.array_equal(qa[: k0 + 1], qb[: k0 + 1])
    assert not np.array_equal(qa[k0 + 1], qb[k0 + 1])
    assert not np.any(b.log.data["push_force"][: b.log.rows])


def test_small_push_is_recovered(pushed):
    _, out = pushed
    assert not out.fell, f"a 4 N s push fell at {out.fell_at_s} s: {out.reason}"
    assert out.log.rows == int(round(DURATION_S / 1e-3))


def test_huge_push_is_a_fall_that_keeps_its_log(tmp_path):
    cfg = _cfg({"force_n": 3000.0, "angle_deg": 90.0, "duration_s": 0.2, "after_s": AFTER_S}, duration_s=4.0)
    res = mujoco_run.run_main(tmp_path, cfg)["results"]
    assert res["fell"] and res["outcome"] == "fell" and res["reason"]
    # 600 N s sideways: the robot goes down during or shortly after the push, well before the end
    assert 1.155 < res["fell_at_s"] < 2.5, res["fell_at_s"]
    data, schema = load_log(tmp_path / "log.npz")
    rows = data["t"].shape[0]
    assert rows == int(round(res["fell_at_s"] / 1e-3)) < 4000
    assert schema["attrs"]["push_start_s"] == pytest.approx(1.155)
    on = np.flatnonzero(np.any(data["push_force"] != 0.0, axis=1))
    assert on[0] == 1155 and np.allclose(data["push_force"][on, 1], 3000.0)
    assert (tmp_path / "plots" / "robot_push.png").stat().st_size > 0
    saved = json.loads((tmp_path / "results.json").read_text())
    assert saved["fell"] and saved["push_impulse_ns"] == pytest.approx(600.0)


def test_planner_switch_turns_cop_adaptation_off():
    # after the switch at the left touch-down at 1.0 s the CoP stays on the stance foot point
    # (footstep 1); before it, with CoP adaptation, it moves inside the foot
    cfg = from_dict(mujoco_run.MujocoRunConfig, {"duration_s": 1.3, "planner_switch": {
        "enabled": True, "after_s": AFTER_S, "cop_adaptation": False}})
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert out.log.attrs["planner_switch_s"] == pytest.approx(1.0)
    D = {k: v[: out.log.rows] for k, v in out.log.data.items()}
    stance = D["subphase"][:, 0] > 0.5
    foot = D["stance_foot"][:, 0].astype(int)
    ref = D["ref_foot_pos"].reshape(-1, 2, 3)[np.arange(out.log.rows), foot, :2]
    off = np.linalg.norm(D["cop"] - ref, axis=1)
    # from the tick after the reset: at the reset tick itself the planner's logged CoP is not yet
    # the stance foot's (0.24 m off in y; reported to the planner's owner, a log-only artefact:
    # the reference acceleration of that tick is continuous)
    after = stance & (D["t"][:, 0] > 1.0 + 0.5e-3)
    before = stance & (D["t"][:, 0] < 0.3)
    assert off[after].max() < 1e-9, off[after].max()
    assert off[before].max() > 1e-3  # CoP adaptation moved it before the switch


@pytest.mark.parametrize("key, value, match", [
    ("angle_deg", 400.0, "push.angle_deg: must be <= 360"),
    ("force_n", -5.0, "push.force_n: must be >= 0"),
    ("duration_s", 0.0, "push.duration_s: must be > 0"),
    ("stance_foot", "middle", "push.stance_foot: must be one of"),
    ("after_s", "soon", "push.after_s: expected a number"),
    ("force", 10.0, "push.force: unknown key"),
])
def test_bad_push_config_names_the_key(key, value, match):
    with pytest.raises(ConfigError, match=match) as exc:
        from_dict(mujoco_run.MujocoRunConfig, {"push": {key: value}})
    assert "\n" not in str(exc.value)


def test_push_recovery_quick_end_to_end(tmp_path):
    import pyarrow.parquet as pq

    sw = robot_experiments.QUICK_PUSH_SWEEP
    assert robot_experiments.push_recovery(out=tmp_path, quick=True) == 0
    s = json.loads((tmp_path / "results.json").read_text())
    assert s["levels_ns"] == [40.0, 80.0, 120.0] and len(s["results"]) == 2  # 2 directions, 0.2 s, with CoP
    trials = pq.read_table(tmp_path / "push_trials.parquet").to_pylist()
    assert all(t["status"] == "ok" for t in trials), [t["error"] for t in trials]
    by = {(t["cfg.angle_deg"], t["cfg.impulse_ns"]): t for t in trials}
    assert len(by) == len(trials) == s["trials"]
    for t in trials:
        # the push got its impulse at mid left stance; a run that did not fall ran exactly to the window's end
        assert t["impulse_ns"] == pytest.approx(t["cfg.impulse_ns"])
        assert t["push_start_s"] == pytest.approx(3.155)
        assert t["fell"] or t["simulated_s"] == pytest.approx(3.155 + 0.2 + sw.window_s)
        assert t["recovered"] == (not t["fell"])  # --quick does not ask for convergence
    base = by[(0.0, 0.0)]
    for r in s["results"]:
        a = r["angle_deg"]
        assert r["baseline_recovered"] == base["recovered"]
        if not r["baseline_recovered"]:
            continue
        coarse = {j: by[(a, j)]["recovered"] for j in s["levels_ns"]}
        fails = [j for j in s["levels_ns"] if not coarse[j]]
        # non-monotone levels are exactly the recovered ones above the first coarse failure
        assert json.loads(r["non_monotone_ns"]) == ([j for j in s["levels_ns"] if fails and j > fails[0] and coarse[j]])
        if r["censored"]:
            assert not fails and r["j_max_ns"] == 120.0
            continue
        # the bracket closed to the tolerance below the first failure: its ends were simulated
        assert r["j_fell_ns"] - r["j_max_ns"] <= sw.tol_ns + 1e-9 and r["j_fell_ns"] <= fails[0]
        assert not by[(a, r["j_fell_ns"])]["recovered"]
        if r["j_max_ns"] > 0:
            assert by[(a, r["j_max_ns"])]["recovered"]
        # every coarse level below J_max is recovered
        assert all(coarse[j] for j in s["levels_ns"] if j <= r["j_max_ns"])
    assert pq.read_table(tmp_path / "push_recovery.parquet").num_rows == 2
    assert (tmp_path / "results.md").read_text().count("\n| ") >= 3
    assert (tmp_path / "fig7_7_push_recovery.png").stat().st_size > 0
    # a rerun reuses every trial
    before = sorted(p.name for p in (tmp_path / "trials").iterdir())
    assert robot_experiments.push_recovery(out=tmp_path, quick=True) == 0
    assert sorted(p.name for p in (tmp_path / "trials").iterdir()) == before


def test_a_setting_whose_baseline_is_not_recovered_skips_its_coarse_grid_and_says_so(tmp_path):
    """An unpushed run that ends 1.655 s after a standstill has not converged yet: not recovered. Its
    setting has no J_max; by default its coarse grid is not simulated (and reported as not run), and
    with skip_failed_baseline off the grid runs and every recovered level is listed as non-monotone."""
    import dataclasses

    import pyarrow.parquet as pq

    sw = robot_experiments.PushSweep(angles_deg=(0, 90), durations_s=(0.2,), cop=(True,), coarse_step_ns=40.0,
                                     j_hi_ns=80.0, tol_ns=40.0, window_s=0.3, require_converged=True, push_after_s=0.3)
    assert robot_experiments.push_recovery(out=tmp_path, sweep=sw) == 0
    s = json.loads((tmp_path / "results.json").read_text())
    trials = pq.read_table(tmp_path / "push_trials.parquet").to_pylist()
    assert [(t["cfg.impulse_ns"], t["recovered"], t["fell"]) for t in trials] == [(0.0, False, False)]
    for r in s["results"]:
        assert r["coarse_skipped"] and not r["baseline_recovered"] and r["j_max_ns"] is None and r["trials"] == 1
    assert (tmp_path / "results.md").read_text().count("coarse grid not run") == 2

    full = dataclasses.replace(sw, skip_failed_baseline=False)
    assert robot_experiments.push_recovery(out=tmp_path, sweep=full) == 0
    s = json.loads((tmp_path / "results.json").read_text())
    by = {(t["cfg.angle_deg"], t["cfg.impulse_ns"]): t for t in pq.read_table(tmp_path / "push_trials.parquet").to_pylist()}
    assert len(by) == 1 + 2 * 2 and s["trials"] == len(by)
    for r in s["results"]:
        assert not r["coarse_skipped"] and r["j_max_ns"] is None and r["j_fell_ns"] == 0.0
        assert json.loads(r["non_monotone_ns"]) == [j for j in (40.0, 80.0) if by[(r["angle_deg"], j)]["recovered"]]


def test_recovered_needs_no_fall_and_convergence():
    assert robot_experiments.recovered(fell=False, converged=True, require_converged=True)
    assert not robot_experiments.recovered(fell=False, converged=False, require_converged=True)
    assert robot_experiments.recovered(fell=False, converged=False, require_converged=False)
    assert not robot_experiments.recovered(fell=True, converged=True, require_converged=False)
    levels = [10.0, 20.0, 30.0, 40.0]
    b = robot_experiments.coarse_brackets(levels, {10.0: True, 20.0: False, 30.0: True, 40.0: False})
    assert b == {"lo": 10.0, "hi": 20.0, "censored": False, "non_monotone": [30.0]}
    assert robot_experiments.coarse_brackets(levels, dict.fromkeys(levels, True))["censored"]
    assert robot_experiments.coarse_brackets(levels, dict.fromkeys(levels, False))["lo"] == 0.0


def test_without_cop_the_push_sweep_judges_by_no_fall_unless_told_otherwise():
    sw = robot_experiments.PUSH_SWEEP
    with_cop = robot_experiments._trial_config(sw, 0.0, 0.2, True, 30.0)
    without = robot_experiments._trial_config(sw, 0.0, 0.2, False, 30.0)
    assert with_cop["require_converged"] and not without["require_converged"]
    assert "without CoP: no fall only" in robot_experiments._criterion(sw)
    strict = dataclasses.replace(sw, nocop_require_converged=True)
    assert robot_experiments._trial_config(strict, 0.0, 0.2, False, 30.0)["require_converged"]
    assert "no fall only" not in robot_experiments._criterion(strict)
    # the two criteria are different trials (their configs, so their ids, differ): no resume mix-up
    assert without != robot_experiments._trial_config(strict, 0.0, 0.2, False, 30.0)


def test_wilson_interval():
    # textbook values: 8 of 10 -> [0.490, 0.943]; 0 of 10 -> [0, 0.278]
    assert robot_experiments.wilson(8, 10) == pytest.approx((0.4902, 0.9433), abs=1e-4)
    assert robot_experiments.wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    a = robot_experiments.draw_mc_configs(5, 3)
    assert a == robot_experiments.draw_mc_configs(5, 3) and a != robot_experiments.draw_mc_configs(5, 4)
    f = a[0]["factors"]
    assert 0.9 <= f["mass_scale"] <= 1.1 and 0.5 <= f["floor_friction"] <= 1.0 and f["actuation_delay_ticks"] in (0, 1)


def test_top_speed_quick_end_to_end(tmp_path):
    import pyarrow.parquet as pq

    assert robot_experiments.top_speed(out=tmp_path, quick=True) == 0
    s = json.loads((tmp_path / "sweep.json").read_text())
    every = pq.read_table(tmp_path / "speed_trials.parquet").to_pylist()
    runs = [r for r in every if r["start"] == "ramp"]
    stepped = [r for r in every if r["start"] == "step"]
    assert [r["speed_mps"] for r in runs] == [0.5, 1.0, 1.5] and all(r["status"] == "ok" for r in every)
    assert [r["speed_mps"] for r in stepped] == [0.5, 1.0, 1.5]
    for r in stepped:  # v_ref stepped at t = 0: 2 s to settle, then the 2 s hold
        assert r["fell"] or r["simulated_s"] == pytest.approx(robot_experiments.STEP_SETTLE_S + 2.0)
        assert r["held"] == ((not r["fell"]) and r["mean_speed_hold_mps"] >= 0.95 * r["speed_mps"])
    held_s = [r["held"] for r in stepped]
    k_s = held_s.index(False) if False in held_s else len(stepped)
    assert s["top_step"]["robot"]["top_speed_mps"] == (stepped[k_s - 1]["speed_mps"] if k_s else None)
    top = s["top"]["robot"]
    # the top speed is the last of an unbroken run of held speeds from the lowest
    held = [r["held"] for r in runs]
    k = held.index(False) if False in held else len(runs)
    assert top["top_speed_mps"] == (runs[k - 1]["speed_mps"] if k else None)
    assert (top["first_failing_speed_mps"] is None) == (k == len(runs))
    for r in runs:
        # the ramp to the speed at 1 m/s^2, then the 2 s hold; held = no fall and at speed
        assert r["fell"] or r["simulated_s"] == pytest.approx(r["speed_mps"] / 1.0 + 2.0)
        assert r["held"] == ((not r["fell"]) and r["mean_speed_hold_mps"] >= 0.95 * r["speed_mps"])
    assert runs[0]["mean_speed_hold_mps"] == pytest.approx(0.5, abs=0.1)
    assert "top speed" in (tmp_path / "results.md").read_text()
    reps = json.loads((tmp_path / "results.json").read_text())["runs"]
    (name, rep), = reps.items()
    assert (tmp_path / name / "log.npz").is_file()
    (seg,) = rep["gaits"]["segments"]
    assert seg["gait"] == "running" and rep["simulated_s"] == pytest.approx((top["top_speed_mps"] or 0.5) + 2.0)


def test_monte_carlo_quick_end_to_end(tmp_path):
    import pyarrow.parquet as pq

    assert robot_experiments.monte_carlo(out=tmp_path, quick=True, n=3, seed=11) == 0
    s = json.loads((tmp_path / "results.json").read_text())
    rows = pq.read_table(tmp_path / "mc_trials.parquet").to_pylist()
    assert len(rows) == 3 and all(r["status"] == "ok" for r in rows)
    want = robot_experiments.draw_mc_configs(3, 11, window_s=1.5, require_converged=False)
    assert [json.loads(r["config_json"]) for r in rows] == want  # each trial ran its own draws
    k = sum(r["recovered"] for r in rows)
    assert s["success"] == k and s["ci95"] == pytest.approx(list(robot_experiments.wilson(k, 3)))
    k_nf = sum(not r["fell"] for r in rows)  # the no-fall rate counts every trial that stood the window
    assert s["no_fall"] == k_nf and s["no_fall_ci95"] == pytest.approx(list(robot_experiments.wilson(k_nf, 3)))
    assert s["perturb_applied"] == 3  # the closed loop applied the model errors, noise and delay
    for r in rows:
        assert r["recovered"] == (not r["fell"])
        assert r["fell_before_push"] == (r["fell"] and r["fell_at_s"] <= r["push_start_s"])
    assert (tmp_path / "fig_monte_carlo.png").stat().st_size > 0
