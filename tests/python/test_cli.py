"""The runsim CLI end to end: point-mass runs, their logs and results, and clear errors."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("runsim._core")

from runsim.cli import main  # noqa: E402
from runsim.sim.pointmass import log_channels  # noqa: E402
from runsim.record.log import LOG_SCHEMA_VERSION, load_log  # noqa: E402


def _runsim(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "runsim.cli", *args], capture_output=True, text=True, timeout=600)


def test_config_error_is_one_line_and_exit_2(tmp_path: Path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[planner]\nn_preview = 1\n")
    res = _runsim("pointmass", "--config", str(bad), "--out", str(tmp_path / "run"))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert lines == ["runsim: error: planner.n_preview: must be >= 2, got 1"], res.stderr
    assert "Traceback" not in res.stderr


def test_unknown_key_and_experiment_exit_2(tmp_path: Path, capsys):
    assert main(["pointmass", "--set", "planner.speed=1", "--out", str(tmp_path / "r")]) == 2
    assert "planner.speed: unknown key" in capsys.readouterr().err
    assert main(["experiment", "sprint", "--out", str(tmp_path / "e")]) == 2
    assert "experiment 'sprint': unknown" in capsys.readouterr().err


def test_short_run_writes_log_results_and_plots(tmp_path: Path):
    out = tmp_path / "run"
    code = main(["pointmass", "--set", "sim.duration_s=1.2", "--out", str(out)])
    assert code == 0
    for name in ("config.resolved.toml", "meta.json", "log.npz", "results.json", "results.md"):
        assert (out / name).is_file(), name
    for name in ("topview.png", "sideview.png", "com_time.png", "leg_force.png", "footstep_adjustment.png"):
        assert (out / "plots" / name).stat().st_size > 1000, name
    data, schema = load_log(out / "log.npz")
    n = schema["attrs"]["n_preview"]
    expected = log_channels(n)
    assert schema["schema_version"] == LOG_SCHEMA_VERSION
    assert schema["channels"] == expected
    assert set(data) == set(expected)
    assert schema["rows"] == 1200
    for name, cols in expected.items():
        assert data[name].shape == (1200, len(cols)), name
        assert np.all(np.isfinite(data[name])), name
    # ideal tracking: the state of tick k is the reference of tick k - 1
    np.testing.assert_array_equal(data["com_pos"][1:], data["ref_com_pos"][:-1])
    # the leg force is m (a + g) of the reference acceleration
    m = 40.0
    np.testing.assert_allclose(data["leg_force"], m * (data["ref_com_acc"] + [0.0, 0.0, 9.81]), atol=1e-9)
    results = json.loads((out / "results.json").read_text())
    assert results["outcome"] == "completed" and results["steps"] >= 3


def test_same_config_gives_bit_identical_log(tmp_path: Path):
    for name in ("a", "b"):
        assert main(["pointmass", "--set", "sim.duration_s=0.8", "--out", str(tmp_path / name)]) == 0
    a, _ = load_log(tmp_path / "a" / "log.npz")
    b, _ = load_log(tmp_path / "b" / "log.npz")
    assert a.keys() == b.keys()
    for key in a:
        assert a[key].tobytes() == b[key].tobytes(), key


def test_analytic_hard_start_diverges_cleanly(tmp_path: Path, configs_dir: Path, capsys):
    out = tmp_path / "run"
    code = main(["pointmass", "--config", str(configs_dir / "pointmass_analytic_hard_start.toml"), "--out", str(out)])
    said = capsys.readouterr().out
    assert code == 1, said
    assert "diverged at t =" in said
    results = json.loads((out / "results.json").read_text())
    assert results["outcome"] == "diverged"
    assert results["reason"]
    # it runs a few steps before it diverges (thesis: about five)
    assert 2 <= results["steps_before_divergence"] <= 12
    data, schema = load_log(out / "log.npz")
    # the log is kept up to the divergence
    assert schema["rows"] == pytest.approx(results["diverged_at_s"] / 1e-3, abs=2)
    assert (out / "plots" / "topview.png").is_file()
