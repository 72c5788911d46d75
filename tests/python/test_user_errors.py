"""A user error is one line that names the problem, and exit 2; a bug is a traceback and a line
saying so (issue 13: one test per row of its table)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("runsim._core")

from runsim.cli import main  # noqa: E402

# the runsim the tests import (the installed package in CI, the source tree in a development
# loop): the child processes must run the same one, whose extension is built
import runsim  # noqa: E402

REPO_PYTHON = Path(runsim.__file__).resolve().parents[1]


def _runsim(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO_PYTHON), *([env["PYTHONPATH"]] if env.get("PYTHONPATH") else [])])
    return subprocess.run([sys.executable, "-m", "runsim.cli", *args, "-q"], capture_output=True, text=True,
                          timeout=600, cwd=cwd, env=env)


def _usage_error(res: subprocess.CompletedProcess, *needles: str) -> str:
    """Exit 2 with exactly one line on stderr, containing every needle; returns the line."""
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert "Traceback" not in res.stderr, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    assert lines[0].startswith("runsim: error: ")
    return lines[0]


# --- config files ------------------------------------------------------------------------------

def test_config_path_is_a_directory(tmp_path: Path):
    res = _runsim("pointmass", "--config", str(tmp_path), "--out", str(tmp_path / "run"))
    _usage_error(res, str(tmp_path), "is a folder, not a config file")
    assert not (tmp_path / "run").exists()


def test_config_file_not_utf8(tmp_path: Path):
    bad = tmp_path / "latin1.toml"
    bad.write_bytes('name = "caf\xe9"\n'.encode("latin-1"))
    res = _runsim("mujoco", "run", "--config", str(bad), "--out", str(tmp_path / "run"))
    _usage_error(res, str(bad), "not a text (UTF-8) TOML file")


def test_builtin_config_by_name_from_another_folder(tmp_path: Path, configs_dir: Path):
    out = tmp_path / "run"
    res = _runsim("pointmass", "--config", "pointmass_text_timing", "--set", "sim.duration_s=0.3", "--out", str(out),
                  cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    meta = json.loads((out / "meta.json").read_text())
    assert Path(meta["config"]) == configs_dir / "pointmass_text_timing.toml"
    resolved = (out / "config.resolved.toml").read_text()
    assert 'name = "pointmass-text-timing"' in resolved and "step_frequency_hz = 2.0" in resolved
    # a file of that name where the command runs wins over the built-in config
    (tmp_path / "pointmass_text_timing").write_text('name = "local"\n[sim]\nduration_s = 0.2\n')
    res = _runsim("pointmass", "--config", "pointmass_text_timing", "--out", str(tmp_path / "local"), cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert 'name = "local"' in (tmp_path / "local" / "config.resolved.toml").read_text()
    # an unknown name lists the built-in ones
    res = _runsim("pointmass", "--config", "no_such_config", "--out", str(tmp_path / "x"), cwd=tmp_path)
    _usage_error(res, "no_such_config: config file not found", "mujoco_run", "pointmass")


def test_config_list_and_show(tmp_path: Path, configs_dir: Path):
    res = _runsim("config", "list", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    names = [ln.split()[0] for ln in res.stdout.strip().splitlines()]
    assert names == sorted(p.stem for p in configs_dir.glob("*.toml"))
    assert "mujoco_run" in names
    res = _runsim("config", "show", "mujoco_run", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    body = res.stdout.split("\n", 1)[1]
    assert body == (configs_dir / "mujoco_run.toml").read_text()
    _usage_error(_runsim("config", "show", "nope", cwd=tmp_path), "config 'nope': no such built-in config")


# --- --out ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("where", ["/proc/runsim-test", "/sys/runsim-test"])
def test_out_under_proc_or_sys(tmp_path: Path, where: str):
    res = _runsim("pointmass", "--set", "sim.duration_s=0.1", "--out", where)
    _usage_error(res, f"--out {where}", "a system folder")


def test_out_is_an_existing_file(tmp_path: Path):
    f = tmp_path / "file.txt"
    f.write_text("keep me\n")
    _usage_error(_runsim("pointmass", "--out", str(f)), str(f), "exists and is a file")
    assert f.read_text() == "keep me\n"


def test_out_below_a_file(tmp_path: Path):
    f = tmp_path / "file.txt"
    f.write_text("x")
    _usage_error(_runsim("mujoco", "stand", "--out", str(f / "run")), f"{f} is a file, not a folder")


def test_existing_run_folder_refused_force_clears_it(tmp_path: Path):
    out = tmp_path / "run"
    assert main(["pointmass", "--set", "sim.duration_s=0.3", "--out", str(out), "-q"]) == 0
    (out / "stale.txt").write_text("from an older run")
    first = (out / "log.npz").read_bytes()
    res = _runsim("pointmass", "--set", "sim.duration_s=0.2", "--out", str(out))
    _usage_error(res, f"--out {out}: not empty", "--force")
    assert (out / "log.npz").read_bytes() == first  # untouched
    assert main(["pointmass", "--set", "sim.duration_s=0.2", "--out", str(out), "--force", "-q"]) == 0
    assert not (out / "stale.txt").exists()
    assert json.loads((out / "results.json").read_text())["simulated_s"] == pytest.approx(0.2)
    # a folder that holds no run is never cleared
    other = tmp_path / "mine"
    other.mkdir()
    (other / "thesis.tex").write_text("precious")
    _usage_error(_runsim("pointmass", "--out", str(other), "--force"), "--force clears only run folders")
    assert (other / "thesis.tex").read_text() == "precious"


def test_default_out_is_a_fresh_timestamped_folder(tmp_path: Path):
    for _ in range(2):
        assert _runsim("pointmass", "--set", "sim.duration_s=0.1", cwd=tmp_path).returncode == 0
    runs = sorted((tmp_path / "runs").iterdir())
    assert len(runs) == 2, runs
    for r in runs:
        assert r.name[:8].isdigit() and r.name[8] == "-" and "pointmass-standstill" in r.name
        assert (r / "results.json").is_file()


# --- runsim plot -----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def pointmass_log(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("pm") / "run"
    assert main(["pointmass", "--set", "sim.duration_s=0.5", "--out", str(out), "-q"]) == 0
    return out / "log.npz"


def test_plot_corrupt_log(tmp_path: Path):
    bad = tmp_path / "log.npz"
    bad.write_bytes(np.random.default_rng(0).bytes(4096))
    _usage_error(_runsim("plot", str(bad)), str(bad), "not a readable log.npz")


def test_plot_truncated_log(tmp_path: Path, pointmass_log: Path):
    cut = tmp_path / "log.npz"
    raw = pointmass_log.read_bytes()
    cut.write_bytes(raw[: len(raw) // 2])
    _usage_error(_runsim("plot", str(cut)), str(cut), "corrupt or truncated")


def test_plot_foreign_npz(tmp_path: Path):
    foreign = tmp_path / "other.npz"
    np.savez(foreign, a=np.zeros(3), b=np.ones((2, 2)))
    _usage_error(_runsim("plot", str(foreign)), str(foreign), "not a runsim log (no 'schema' entry")


def test_plot_log_missing_a_channel(tmp_path: Path, pointmass_log: Path):
    with np.load(pointmass_log) as npz:
        arrays = {k: npz[k] for k in npz.files if k != "com_pos"}
    edited = tmp_path / "log.npz"
    np.savez(edited, **arrays)
    _usage_error(_runsim("plot", str(edited)), "channel 'com_pos' of its schema is missing")


@pytest.mark.parametrize("job", ["stand", "push", "swing"])
def test_stand_push_swing_write_the_run_folder_and_plot(tmp_path: Path, job: str):
    from runsim.record.log import load_log

    out = tmp_path / job
    args = ["mujoco", job, "--out", str(out), "-q"]
    if job == "swing":
        args += ["--set", "shift_time_s=0.1", "--set", "settle_time_s=0.0", "--set", "swing_time_s=0.1",
                 "--set", "hold_time_s=0.0"]
    else:
        args += ["--duration", "0.3"] + (["--set", "push_start_s=0.1"] if job == "push" else [])
    assert main(args) == 0
    for name in ("config.resolved.toml", "meta.json", "log.npz", "results.json", "results.md"):
        assert (out / name).is_file(), name
    assert not (out / "metrics.json").exists()
    results = json.loads((out / "results.json").read_text())
    assert results["name"] == job and results["outcome"] == "completed"
    data, schema = load_log(out / "log.npz")
    assert schema["attrs"]["kind"] == job
    if job == "push":
        # the push is in the log: 50 N from 0.1 s for push_duration_s = 0.2 s
        t = data["t"][:, 0]
        on = (t >= 0.1 - 1e-9) & (t < 0.3 - 1e-9)
        np.testing.assert_array_equal(data["push_force"][on, 0], 50.0)
        np.testing.assert_array_equal(data["push_force"][~on, 0], 0.0)
    assert (out / "plots" / f"{job}_overview.png").stat().st_size > 1000
    # runsim plot redraws them from the log alone
    redo = tmp_path / "redo"
    res = _runsim("plot", str(out / "log.npz"), "--out", str(redo))
    assert res.returncode == 0, res.stderr
    assert (redo / f"{job}_overview.png").stat().st_size > 1000


# --- values the C++ side rejects, and bugs --------------------------------------------------------

def test_value_rejected_by_cpp_names_the_key(tmp_path: Path):
    # T_s = 0.6601 / 2.5 s is not a whole number of 1 ms ticks: only the C++ planner knows
    res = _runsim("pointmass", "--set", "planner.stance_fraction=0.6601", "--out", str(tmp_path / "run"))
    line = _usage_error(res, "planner.stance_fraction: ", "rejected by the C++ PlannerParams.stance_time_s")
    assert "whole number of ticks" in line
    assert not (tmp_path / "run").exists()  # checked before the run folder is made
    res = _runsim("mujoco", "stand", "--set", "wbc.fz_max=1e-3", "--set", "wbc.fz_min=1", "--out",
                  str(tmp_path / "stand"))
    _usage_error(res, "wbc.fz_min: ", "rejected by the C++ WbcSettings.fz_min")


def test_internal_error_prints_traceback_and_says_bug(tmp_path: Path, monkeypatch, capsys):
    from runsim.sim import pointmass

    def broken(cfg, run_dir):
        raise ZeroDivisionError("a bug")

    monkeypatch.setattr(pointmass, "run", broken)
    code = main(["pointmass", "--set", "sim.duration_s=0.1", "--out", str(tmp_path / "run"), "-q"])
    err = capsys.readouterr().err
    assert code == 70
    assert "Traceback (most recent call last)" in err and "ZeroDivisionError: a bug" in err
    assert err.strip().splitlines()[-1].startswith("runsim: internal error: this is a bug in runsim")


def test_hop_job_needs_a_hopping_schedule(tmp_path: Path):
    # the running config has no [schedule]: `mujoco hop` names the problem instead of running
    _usage_error(_runsim("mujoco", "hop", "--config", "mujoco_run", "--out", str(tmp_path / "run")),
                 "mujoco hop: the config needs a [schedule] whose segments are all hopping")
    assert not (tmp_path / "run").exists()
