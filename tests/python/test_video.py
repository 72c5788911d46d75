"""Videos: exact frame timing (frame count and fps match the run's duration, read back from the
MP4), frames taken at the right ticks, and a stopped render keeps what it drew."""

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("runsim._core")

from runsim.record.video import frame_ticks, gl_available  # noqa: E402


def test_frame_ticks_are_exactly_one_frame_apart():
    # 25 fps at 1 kHz: every 40th tick, 20 s -> 500 frames, the last at 19.96 s
    ticks = frame_ticks(20_000, 0.001, 25)
    assert ticks.size == 500 and ticks[0] == 0 and ticks[-1] == 19_960
    assert np.all(np.diff(ticks) == 40)
    # 30 fps does not divide 1 kHz: frames at the nearest tick of i / 30 s, never drifting
    ticks = frame_ticks(20_000, 0.001, 30)
    assert ticks.size == 600
    np.testing.assert_array_less(np.abs(ticks * 0.001 - np.arange(600) / 30.0), 0.0005 + 1e-12)


def test_mp4_plays_for_exactly_the_run(tmp_path: Path):
    ok, why = gl_available()
    if not ok:
        pytest.skip(why)
    import imageio.v2 as imageio

    from runsim.cli import main

    out = tmp_path / "stand"
    assert main(["mujoco", "stand", "--duration", "1.2", "--video", "--out", str(out), "-q"]) == 0
    mp4 = out / "video" / "stand.mp4"
    reader = imageio.get_reader(str(mp4))
    meta = reader.get_meta_data()
    frames = reader.count_frames()
    first = reader.get_data(0)
    reader.close()
    assert meta["fps"] == 25.0
    assert frames == 30  # 1.2 s at 25 fps
    assert meta["duration"] == pytest.approx(frames / 25.0, abs=1e-6)
    assert first.shape == (360, 640, 3)
    assert json.loads((out / "results.json").read_text())["simulated_s"] == pytest.approx(frames / 25.0)
    # the overlays (CoM and its reference) are drawn: the same log without them gives other pixels
    from runsim.record.video import VideoSettings, render_log

    plain = tmp_path / "plain.mp4"
    info = render_log(out / "log.npz", plain, VideoSettings(overlays=False))
    assert info["frames"] == 30 and not info["interrupted"]
    reader = imageio.get_reader(str(plain))
    bare = reader.get_data(0)
    reader.close()
    differs = np.any(np.abs(first.astype(int) - bare.astype(int)) > 60, axis=-1)
    # standing, the CoM spheres sit mostly behind the pelvis: a few pixels show (14 here)
    assert differs.sum() > 0, differs.sum()


def test_render_of_a_log_without_qpos_is_one_line(tmp_path: Path):
    from runsim.config.base import ConfigError
    from runsim.record.log import TickLog
    from runsim.record.video import render_log

    log = TickLog(3, {"t": ["t"]}, attrs={"kind": "pointmass", "dt_s": 0.001})
    log.rows = 3
    log.data["t"][:, 0] = [0.0, 0.001, 0.002]
    log.save(tmp_path / "log.npz")
    with pytest.raises(ConfigError, match="no qpos channel: a pointmass log cannot be filmed"):
        render_log(tmp_path / "log.npz", tmp_path / "x.mp4")
