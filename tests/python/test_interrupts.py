"""SIGINT and SIGTERM stop a job at a tick boundary and lose nothing (issue 13).

Each test starts the real ``runsim`` command as a child process (from Python: a background job
of a non-interactive shell would ignore SIGINT), waits until its run folder says the job has
started (meta.json is written inside the CLI's signal handling, right before the loop), sends
the signal, and checks what the job left: exit 130 / 143, one line on stderr, the log so far
and results marked "interrupted".
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("runsim._core")

from runsim.record.log import load_log  # noqa: E402

#: Safety net for a child that never gets going (a broken build); not a speed requirement.
STARTUP_LIMIT_S = 600


def _start(*args: str) -> subprocess.Popen:
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    return subprocess.Popen([sys.executable, "-m", "runsim.cli", *args, "-q"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)


def _wait_for(proc: subprocess.Popen, path: Path) -> None:
    t0 = time.monotonic()
    while not path.exists():
        if proc.poll() is not None:
            out, err = proc.communicate()
            pytest.fail(f"the job ended (exit {proc.returncode}) before {path} appeared:\n{out}\n{err}")
        if time.monotonic() - t0 > STARTUP_LIMIT_S:
            proc.kill()
            pytest.fail(f"{path} did not appear")
        time.sleep(0.05)


def _stop(proc: subprocess.Popen, sig: int) -> tuple[int, str, str]:
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=STARTUP_LIMIT_S)
    return proc.returncode, out, err


def _one_line(err: str, sig: int, run_dir: Path) -> None:
    assert "Traceback" not in err, err
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert lines == [f"runsim: stopped by {signal.Signals(sig).name}; log and partial results (outcome "
                     f"'interrupted') in {run_dir}"], err


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_pointmass_run_keeps_its_ticks(tmp_path: Path, sig: int):
    out = tmp_path / "run"
    proc = _start("pointmass", "--set", "sim.duration_s=120", "--out", str(out))
    _wait_for(proc, out / "meta.json")
    code, _, err = _stop(proc, sig)
    assert code == 128 + sig
    _one_line(err, sig, out)
    data, schema = load_log(out / "log.npz")
    rows = schema["rows"]
    assert 1 <= rows < 120_000
    assert data["t"].shape == (rows, 1)
    np.testing.assert_array_equal(data["t"][:, 0], np.arange(rows) * 0.001)
    results = json.loads((out / "results.json").read_text())
    assert results["outcome"] == "interrupted" and results["reason"] == "interrupted"
    assert results["simulated_s"] == pytest.approx(rows * 0.001)
    # the ticks kept are those of an uninterrupted run: ideal tracking, tick k = reference of k - 1
    np.testing.assert_array_equal(data["com_pos"][1:], data["ref_com_pos"][:-1])


def test_mujoco_run_sigint_keeps_log_and_results(tmp_path: Path):
    out = tmp_path / "run"
    proc = _start("mujoco", "run", "--duration", "20", "--out", str(out))
    _wait_for(proc, out / "meta.json")
    code, _, err = _stop(proc, signal.SIGINT)
    assert code == 130
    _one_line(err, signal.SIGINT, out)
    data, schema = load_log(out / "log.npz")
    rows = schema["rows"]
    assert 1 <= rows < 20_000
    assert data["qpos"].shape == (rows, 23) and np.all(np.isfinite(data["qpos"]))
    results = json.loads((out / "results.json").read_text())
    assert results["outcome"] == "interrupted" and not results["fell"]
    assert results["simulated_s"] == pytest.approx(rows * 0.001)
    assert (out / "results.md").is_file()


def test_mujoco_stand_sigterm_keeps_log_and_results(tmp_path: Path):
    out = tmp_path / "run"
    proc = _start("mujoco", "stand", "--duration", "60", "--out", str(out))
    _wait_for(proc, out / "meta.json")
    code, _, err = _stop(proc, signal.SIGTERM)
    assert code == 143
    _one_line(err, signal.SIGTERM, out)
    data, schema = load_log(out / "log.npz")
    assert schema["attrs"]["kind"] == "stand"
    rows = schema["rows"]
    assert 1 <= rows < 60_000
    results = json.loads((out / "results.json").read_text())
    assert results["outcome"] == "interrupted" and results["ticks"] == rows


def test_experiment_sigint_keeps_finished_runs_and_resumes(tmp_path: Path):
    out = tmp_path / "exp"
    proc = _start("experiment", "hard-starts", "--quick", "--out", str(out))
    # the second run has started: the first one is finished
    second = out / "v+0.0_+0.0_+0.0-nocop" / "meta.json"
    _wait_for(proc, second)
    code, _, err = _stop(proc, signal.SIGINT)
    assert code == 130
    _one_line(err, signal.SIGINT, out)
    summary = json.loads((out / "results.json").read_text())
    assert summary["outcome"] == "interrupted"
    first = "v+0.0_+0.0_+0.0-cop"
    assert first in summary["finished"] and summary["finished"][first]["outcome"] == "completed"
    assert summary["interrupted_run"] == "v+0.0_+0.0_+0.0-nocop"
    stopped = json.loads((out / "v+0.0_+0.0_+0.0-nocop" / "results.json").read_text())
    assert stopped["outcome"] == "interrupted"
    kept = (out / first / "log.npz").read_bytes()
    # --resume keeps the finished run (its log untouched) and runs the rest
    res = subprocess.run([sys.executable, "-m", "runsim.cli", "experiment", "hard-starts", "--quick", "--out", str(out),
                          "--resume", "-q"], capture_output=True, text=True, timeout=STARTUP_LIMIT_S)
    assert res.returncode == 0, res.stderr
    assert f"{first}: kept from the earlier call (--resume)" in res.stdout
    assert (out / first / "log.npz").read_bytes() == kept
    final = json.loads((out / "results.json").read_text())
    assert "outcome" not in final and len(final) == 6
    assert all(r["outcome"] != "interrupted" for r in final.values())
