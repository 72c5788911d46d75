"""The sweep engine (runsim.sweep) on a real 2-worker dask LocalCluster.

Trials are cheap: point-mass runs of 0.6 s and the functions of tests/python/sweep_trials.py.
Truths: a trial id is the SHA-256 of the canonical JSON of (function, config, seed), computed
here by hand; a point-mass row equals the same run made directly in this process; a crashing,
exiting, segfaulting or hanging trial is a row with that status and the others are the values
the helper computes; an interrupted sweep (a child process sent SIGINT) keeps its finished rows
and a rerun runs exactly the others (marker files written by the trials themselves); the same
seed gives the same table. No timing is asserted.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")
pq = pytest.importorskip("pyarrow.parquet")

import sweep_trials  # noqa: E402  (tests/python, importable by the workers too)

from runsim import cli  # noqa: E402
from runsim.config.base import ConfigError  # noqa: E402
from runsim.sweep import design  # noqa: E402
from runsim.sweep.engine import Engine, SweepStopped  # noqa: E402
from runsim.sweep.jobs import run_sweep_file  # noqa: E402
from runsim.sweep.store import VOLATILE_COLUMNS, ResultStore  # noqa: E402
from runsim.sweep.trial import Trial, code_version, fn_name, trial_id  # noqa: E402

TESTS = Path(__file__).resolve().parent
REPO_PYTHON = Path(cli.__file__).resolve().parents[1]
#: the child sweep is stopped within this long after its first finished batch appears (not a timing claim:
#: only a bound on how long the test waits before giving up)
WAIT_LIMIT_S = 120.0


@pytest.fixture(scope="module")
def engine():
    with Engine(n_workers=2, quiet=True) as eng:
        assert eng.n_workers == 2
        yield eng


def _table(path: Path) -> list[dict]:
    return pq.read_table(path).to_pylist()


def test_trial_id_is_the_sha256_of_the_canonical_json():
    cfg = {"b": [1, 2.5], "a": {"y": True, "x": "s"}}
    want = hashlib.sha256(json.dumps({"config": cfg, "fn": "m:f", "seed": 3}, sort_keys=True,
                                     separators=(",", ":")).encode()).hexdigest()[:16]
    assert trial_id("m:f", cfg, 3) == want
    assert trial_id("m:f", {"a": {"x": "s", "y": True}, "b": [1, 2.5]}, 3) == want  # key order does not matter
    assert trial_id("m:f", cfg, 4) != want and trial_id("m:g", cfg, 3) != want
    assert Trial("m:f", cfg, 3).id == want


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def test_four_trial_sweep_end_to_end_on_two_workers(engine, tmp_path):
    from runsim.config.base import from_dict
    from runsim.config.planner import PointMassConfig
    from runsim.sim import pointmass
    from runsim.sweep.jobs import flat_results
    from runsim.analysis.metrics import pointmass_results

    toml = _write(tmp_path / "pm.toml", 'name = "pm4"\njob = "pointmass"\n[config]\nsim.duration_s = 0.6\n'
                                        '[grid]\nplanner.n_preview = [3, 4]\n"sim.v_ini_mps[0]" = [0.0, 0.3]\n')
    out = tmp_path / "out"
    rc = cli.main(["sweep", str(toml), "--scheduler", engine.address, "--out", str(out), "-q"])
    assert rc == 0
    rows = _table(out / "results.parquet")
    assert len(rows) == 4 and all(r["status"] == "ok" for r in rows), [r["error"] for r in rows]
    # design order: the last grid key varies fastest
    assert [(r["cfg.planner.n_preview"], r["cfg.sim.v_ini_mps[0]"]) for r in rows] == [(3, 0.0), (3, 0.3), (4, 0.0), (4, 0.3)]
    assert len({r["trial_id"] for r in rows}) == 4
    version, sha = code_version()
    assert all(r["runsim_version"] == version and r["git_sha"] == sha for r in rows)
    assert len(list((out / "trials").glob("part-*.parquet"))) >= 1
    # the row of (4, 0.3) is the results of that run made here
    cfg = from_dict(PointMassConfig, json.loads(rows[3]["config_json"]))
    assert cfg.planner.n_preview == 4 and cfg.sim.v_ini_mps[0] == 0.3 and cfg.sim.duration_s == 0.6
    res = pointmass.simulate(cfg)
    want = flat_results(pointmass_results(res.log, cfg, res.diverged, res.diverged_at_s, res.reason))
    for key, value in want.items():
        assert rows[3][key] == value, key
    summary = json.loads((out / "summary.json").read_text())
    assert summary["trials"] == 4 and summary["run_now"] == 4 and summary["counts"] == {"ok": 4}
    # a rerun runs nothing and gives the same table
    assert cli.main(["sweep", str(toml), "--scheduler", engine.address, "--out", str(out), "-q"]) == 0
    again = json.loads((out / "summary.json").read_text())
    assert again["run_now"] == 0 and again["reused"] == 4
    assert _table(out / "results.parquet") == rows


def test_mujoco_run_job(engine, tmp_path):
    toml = _write(tmp_path / "mj.toml", 'job = "mujoco-run"\n[config]\nduration_s = 0.3\n'
                                        '[grid]\n"planner.v_ref_mps[0]" = [0.4, 0.5]\n')
    assert run_sweep_file(toml, out=tmp_path / "out", scheduler=engine.address, quiet=True) == 0
    rows = _table(tmp_path / "out" / "results.parquet")
    assert [r["cfg.planner.v_ref_mps[0]"] for r in rows] == [0.4, 0.5]
    for r in rows:
        assert r["status"] == "ok" and r["outcome"] == "completed" and r["simulated_s"] == pytest.approx(0.3)
        assert json.loads(r["v_ref_mps"])[0] == r["cfg.planner.v_ref_mps[0]"] and r["run_wall_s"] > 0.0


def test_a_crashing_trial_is_recorded_and_the_others_finish(engine, tmp_path):
    modes = ["ok", "raise", "ok", "exit", "segv", "hang", "list", "ok"]
    trials = [({"mode": m, "k": k}, 7) for k, m in enumerate(modes)]
    store = ResultStore(tmp_path)
    res = engine.run(sweep_trials.misbehave, trials, store, desc="misbehave", timeout_s=3.0)
    rows = list(res.rows.values())
    assert [r["status"] for r in rows] == ["ok", "error", "ok", "crashed", "crashed", "timeout", "error", "ok"]
    assert rows[1]["error"] == "ValueError: bad trial 1"
    assert "exited with status 3" in rows[3]["error"] and "SIGSEGV" in rows[4]["error"]
    assert "after 3 s" in rows[5]["error"] and "'bad' is a list" in rows[6]["error"]
    for r in rows:
        if r["status"] == "ok":
            assert r["value"] == 2.0 * r["cfg.k"] + 7 and r["error"] is None
    # the same rows are on disk, and the workers survived: a second stage runs on both
    assert {r["trial_id"]: r["status"] for r in store.table().to_pylist()} == {r["trial_id"]: r["status"] for r in rows}
    assert engine.n_workers == 2
    more = engine.run(sweep_trials.misbehave, [({"mode": "ok", "k": 10}, 0)], store)
    assert [r["value"] for r in more.rows.values()] == [20.0]


def test_resume_after_sigint_keeps_finished_trials_and_runs_only_the_others(engine, tmp_path):
    toml = _write(tmp_path / "slow.toml", 'name = "slow"\njob = "sweep_trials:draw"\nseeds = [0, 1, 2, 3, 4, 5, 6, 7]\n'
                                          '[config]\nname = "slow"\nscale = 2.0\nsleep_s = 1.0\n')
    out = tmp_path / "out"
    marks1, marks2 = tmp_path / "m1", tmp_path / "m2"
    marks1.mkdir()
    marks2.mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO_PYTHON), str(TESTS), os.environ.get("PYTHONPATH", "")]),
               SWEEP_TEST_MARKERS=str(marks1))
    child = subprocess.Popen([sys.executable, "-m", "runsim.cli", "sweep", str(toml), "--workers", "2", "--out", str(out),
                              "-q"], env=env, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    t0 = time.monotonic()
    while not list((out / "trials").glob("part-*.parquet")):
        assert child.poll() is None, child.communicate()
        assert time.monotonic() - t0 < WAIT_LIMIT_S, "the child sweep finished no trial"
        time.sleep(0.05)
    child.send_signal(signal.SIGINT)
    stdout, stderr = child.communicate(timeout=WAIT_LIMIT_S)
    assert child.returncode == 130, (stdout, stderr)
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("runsim: stopped by SIGINT:") and "resume" in lines[0], stderr
    first = {r["trial_id"]: r for r in ResultStore(out).table().to_pylist()}
    assert 1 <= len(first) < 8 and all(r["status"] == "ok" for r in first.values())
    # rerun on the shared cluster, whose workers now mark their trials in marks2
    engine.client.run(sweep_trials.set_env, "SWEEP_TEST_MARKERS", str(marks2))
    try:
        assert run_sweep_file(toml, out=out, scheduler=engine.address, quiet=True) == 0
    finally:
        engine.client.run(sweep_trials.set_env, "SWEEP_TEST_MARKERS", None)
    rows = _table(out / "results.parquet")
    assert sorted(r["seed"] for r in rows) == list(range(8)) and all(r["status"] == "ok" for r in rows)
    for tid, r in first.items():  # finished rows are kept as they were
        assert next(x for x in rows if x["trial_id"] == tid) == r
    rerun = sorted(int(p.name.split("-")[1]) for p in marks2.iterdir())
    assert rerun == sorted(set(range(8)) - {r["seed"] for r in first.values()})
    # and the values are the helper's own
    for r in rows:
        assert r["label"] == f"slow/{r['seed']}" and r["scale"] == 2.0


def test_the_same_seed_gives_the_same_table(engine, tmp_path):
    text = ('name = "mc"\njob = "sweep_trials:draw"\nseeds = [0, 1]\n[config]\nname = "mc"\n'
            '[random]\nn = 3\nseed = {seed}\nscale = {{ uniform = [0.5, 2.0] }}\n')
    tables = []
    for k, seed in enumerate((5, 5, 6)):
        toml = _write(tmp_path / f"mc{k}.toml", text.format(seed=seed))
        assert run_sweep_file(toml, out=tmp_path / f"out{k}", scheduler=engine.address, quiet=True) == 0
        t = pq.read_table(tmp_path / f"out{k}" / "results.parquet")
        tables.append(t.drop_columns(list(VOLATILE_COLUMNS)).to_pylist())
    assert len(tables[0]) == 6 and tables[0] == tables[1]
    assert [r["scale"] for r in tables[0]] != [r["scale"] for r in tables[2]]
    # the drawn scales are those of numpy's default_rng(5), point by point
    import numpy as np

    rng = np.random.default_rng(5)
    want = [rng.uniform(0.5, 2.0) for _ in range(3)]
    assert [r["cfg.scale"] for r in tables[0][::2]] == want


def test_grid_and_random_designs():
    keys, pts = design.grid_points({"a": [1, 2], "b": {"c": ["x", "y", "z"]}})
    assert keys == ["a", "b.c"] and len(pts) == 6 and pts[1] == {"a": 1, "b.c": "y"}
    keys, pts = design.random_points({"n": 4, "seed": 2, "q": {"randint": [1, 3]}, "p": {"choice": ["u", "v"]}})
    assert keys == ["p", "q"] and len(pts) == 4 and all(1 <= p["q"] <= 3 and p["p"] in "uv" for p in pts)
    assert design.random_points({"n": 4, "seed": 2, "q": {"randint": [1, 3]}, "p": {"choice": ["u", "v"]}})[1] == pts
    data = {"sim": {"v": [0.0, 0.0, 0.0]}}
    design.set_path(data, "sim.v[1]", 0.4)
    assert data == {"sim": {"v": [0.0, 0.4, 0.0]}}


@pytest.mark.parametrize("body, match", [
    ('job = "pointmass"\n[grid]\nplanner.n_preview = [1, 3]\n', "planner.n_preview: must be >= 2"),
    ('job = "pointmass"\n[grid]\nplanner.nope = [1]\n', "planner.nope: unknown key"),
    ('job = "pointmass"\n[random]\nn = 2\nx = { gauss = [0, 1] }\n', "random.x.gauss: expected a distribution table"),
    ('job = "pointmass"\n[random]\nn = 0\nx = { uniform = [0, 1] }\n', "random.n: expected an integer >= 1"),
    ('job = "nope"\n', "job: unknown job 'nope'"),
    ('job = "pointmass"\ngrids = {}\n', "grids: unknown key of a sweep file"),
])
def test_bad_sweep_files_name_the_key(tmp_path, body, match):
    toml = _write(tmp_path / "bad.toml", body)
    with pytest.raises(ConfigError, match=match) as exc:
        run_sweep_file(toml, out=tmp_path / "out", quiet=True)
    assert "\n" not in str(exc.value)
    assert not (tmp_path / "out" / "trials").exists() or not list((tmp_path / "out" / "trials").iterdir())


def test_fn_name_and_stopped_message():
    assert fn_name(sweep_trials.draw) == "sweep_trials:draw"
    exc = SweepStopped(signal.SIGTERM, "runsim: stopped by SIGTERM: 1 of 2 trials ...")
    assert exc.signum == signal.SIGTERM and str(exc).startswith("runsim: stopped by SIGTERM")


def test_local_cluster_keeps_the_distributed_logger_quiet_while_it_runs_and_restores_it(monkeypatch):
    """The engine lowers the "distributed" logger to ERROR for its LocalCluster's lifetime (a late
    worker heartbeat after SIGINT must not print beside the one line) and restores the level on
    close, and also when the cluster fails to start."""
    from runsim.sweep import engine as eng

    log = logging.getLogger("distributed")
    old = log.level
    log.setLevel(logging.INFO)
    try:
        def broken(n):
            assert log.level == logging.ERROR  # quiet already while the cluster starts
            raise OSError("no cluster")

        monkeypatch.setattr(eng, "_local_cluster", broken)
        with pytest.raises(OSError, match="no cluster"):
            Engine(n_workers=1).start()
        assert log.level == logging.INFO
    finally:
        log.setLevel(old)
