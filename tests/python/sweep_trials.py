"""Cheap trial functions for tests/python/test_sweep.py, importable by the dask workers
(pytest puts tests/python on sys.path; spawned workers inherit it).

``draw``: a few pseudo-random numbers from ``numpy.random.default_rng(seed)`` scaled by the
config, optionally after ``sleep_s``; it leaves a marker file in ``$SWEEP_TEST_MARKERS`` (when
set) so that a test can count how often each trial really ran. ``misbehave``: raises, exits,
segfaults or hangs as its config says.
"""

from __future__ import annotations

import os
import signal
import time
import uuid
from pathlib import Path
from typing import Any


def draw(config: dict[str, Any], seed: int) -> dict[str, Any]:
    import numpy as np

    marks = os.environ.get("SWEEP_TEST_MARKERS")
    if marks:
        Path(marks, f"{config['name']}-{seed}-{uuid.uuid4().hex}").write_text("")
    if config.get("sleep_s"):
        time.sleep(float(config["sleep_s"]))
    rng = np.random.default_rng(seed)
    x = rng.normal(size=3)
    return {"scale": float(config["scale"]), "x0": float(config["scale"] * x[0]), "x_sum": float(config["scale"] * x.sum()),
            "label": f"{config['name']}/{seed}", "positive": bool(x[0] > 0)}


def misbehave(config: dict[str, Any], seed: int) -> dict[str, Any]:
    mode = config["mode"]
    if mode == "raise":
        raise ValueError(f"bad trial {config['k']}")
    if mode == "exit":
        os._exit(3)
    if mode == "segv":
        os.kill(os.getpid(), signal.SIGSEGV)
    if mode == "hang":
        time.sleep(600)
    if mode == "list":
        return {"bad": [1, 2]}
    return {"k": int(config["k"]), "value": 2.0 * config["k"] + seed}


def set_env(key: str, value: str | None) -> None:
    """Set (or, with None, remove) an environment variable in this process (run on the workers)."""
    if value is None:
        os.environ.pop(key, None)
    else:
        os.environ[key] = value
