"""The same config gives the same log, bit for bit: the robot runs as well as the point mass."""

from pathlib import Path

import pytest

pytest.importorskip("runsim._core")

from runsim.cli import main  # noqa: E402
from runsim.record.log import load_log  # noqa: E402


def _assert_same_logs(a: Path, b: Path) -> None:
    da, sa = load_log(a)
    db, sb = load_log(b)
    assert sa == sb
    assert da.keys() == db.keys()
    for key in da:
        assert da[key].tobytes() == db[key].tobytes(), f"channel {key} differs"


def test_mujoco_run_is_bit_identical(tmp_path: Path, configs_dir: Path):
    for name in ("a", "b"):
        code = main(["mujoco", "run", "--config", str(configs_dir / "mujoco_run.toml"),
                     "--duration", "0.6", "--out", str(tmp_path / name)])
        assert code == 0
    _assert_same_logs(tmp_path / "a" / "log.npz", tmp_path / "b" / "log.npz")
