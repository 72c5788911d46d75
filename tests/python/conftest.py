"""Shared pytest set-up: headless rendering, and the built-in configs folder."""

import os
from pathlib import Path

import pytest

# before anything imports mujoco: render off-screen
os.environ.setdefault("MUJOCO_GL", "egl")


@pytest.fixture(scope="session")
def configs_dir() -> Path:
    import runsim

    return Path(runsim.__file__).resolve().parent / "configs"
