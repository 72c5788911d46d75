"""Every chapter-5 experiment runs end to end (short runs) and writes its figures and tables."""

import json
from pathlib import Path

import pytest

pytest.importorskip("runsim._core")

from runsim.experiments import pointmass as experiments  # noqa: E402
from runsim.cli import main  # noqa: E402


#: The chapter-5 (point-mass) experiments; the robot experiments have their own tests.
POINT_MASS_EXPERIMENTS = ("standstill", "analytic-vs-optimal", "hard-starts", "hopping")


@pytest.mark.parametrize("name", POINT_MASS_EXPERIMENTS)
def test_experiment_smoke(name: str, tmp_path: Path):
    out = tmp_path / name
    assert main(["experiment", name, "--quick", "--out", str(out)]) == 0
    summary = json.loads((out / "results.json").read_text())
    assert summary, "no runs recorded"
    assert (out / "results.md").read_text().startswith("# Experiment")
    for run_name, res in summary.items():
        assert res["steps"] >= 1, run_name
        run_dirs = [p for p in out.iterdir() if p.is_dir() and p.name != "plots"]
        assert run_dirs
        for d in run_dirs:
            assert (d / "log.npz").is_file() and (d / "plots" / "topview.png").is_file()


def test_experiment_list(capsys):
    assert main(["experiment", "--list"]) == 0
    listed = capsys.readouterr().out
    for name in experiments.EXPERIMENTS:
        assert name in listed
