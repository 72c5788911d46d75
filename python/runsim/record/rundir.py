"""Where a job writes: the run folder given with ``--out``, checked before anything runs.

* no ``--out``: a fresh folder ``runs/<YYYYmmdd-HHMMSS>-<name>`` (``-2``, ``-3``... if that
  second's folder exists already);
* ``--out DIR`` that does not exist or is empty: used;
* ``--out DIR`` with files in it: refused, unless ``--force`` (DIR is cleared first; only a
  folder that holds a run, i.e. a ``meta.json`` or ``results.json``, is ever cleared) or
  ``--resume`` for the jobs that can continue (the experiments: runs already finished are
  kept, an interrupted or missing one is run again);
* a path under /proc or /sys, an existing file, or a path below a file: refused.

Every refusal is a :class:`ConfigError` with one line naming the folder and the problem.
"""

from __future__ import annotations

import datetime as _dt
import os
import shutil
from pathlib import Path

from runsim.config.base import ConfigError

__all__ = ["claim_run_dir", "claimed", "forget", "default_run_dir", "is_run_folder", "clear_run_dir"]

_claimed: Path | None = None


def claimed() -> Path | None:
    """The folder of the last :func:`claim_run_dir` of this process (for the CLI's messages)."""
    return _claimed


def forget() -> None:
    global _claimed
    _claimed = None

_PSEUDO_FS = (Path("/proc"), Path("/sys"), Path("/dev"))
_RUN_MARKERS = ("meta.json", "results.json")


def default_run_dir(name: str, root: str | Path = "runs") -> Path:
    """``runs/<stamp>-<name>`` that does not exist yet."""
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    base = Path(root) / f"{stamp}-{name}"
    path, i = base, 2
    while path.exists():
        path = base.with_name(f"{base.name}-{i}")
        i += 1
    return path


def is_run_folder(path: Path) -> bool:
    """True if ``path`` holds a run or an experiment (its meta.json or results.json)."""
    return any((path / m).is_file() for m in _RUN_MARKERS)


def clear_run_dir(path: Path) -> None:
    """Remove everything inside the run folder ``path`` (the folder itself stays)."""
    for child in path.iterdir():
        if child.is_dir() and not child.is_symlink():
            shutil.rmtree(child)
        else:
            child.unlink()


def _check_place(path: Path) -> None:
    real = Path(os.path.realpath(path))
    for pseudo in _PSEUDO_FS:
        if real == pseudo or pseudo in real.parents:
            raise ConfigError(f"--out {path}: under {pseudo}, a system folder, not a place for run folders")
    if path.exists() and not path.is_dir():
        raise ConfigError(f"--out {path}: exists and is a file, not a folder")
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                raise ConfigError(f"--out {path}: {parent} is a file, not a folder")
            if not os.access(parent, os.W_OK | os.X_OK) and not path.exists():
                raise ConfigError(f"--out {path}: cannot create it in {parent} (permission denied)")
            break


def claim_run_dir(out: str | Path | None, name: str, *, force: bool = False, resume: bool = False) -> Path:
    """The job's run folder, created and checked (module docstring); raises ConfigError.

    ``resume`` keeps an existing folder's contents (the job decides what to redo).
    """
    if out is None:
        path = default_run_dir(name)
    else:
        path = Path(out)
        _check_place(path)
        if path.is_dir() and any(path.iterdir()):
            if resume:
                if not is_run_folder(path):
                    raise ConfigError(f"--out {path}: --resume: not a run folder (no meta.json or results.json)")
            elif force:
                if not is_run_folder(path):
                    raise ConfigError(f"--out {path}: --force clears only run folders, and this one has no "
                                      "meta.json or results.json: choose another --out")
                clear_run_dir(path)
            else:
                raise ConfigError(f"--out {path}: not empty (--force clears it, or choose another folder)")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f"--out {path}: cannot create it ({exc.strerror or exc})") from None
    if not os.access(path, os.W_OK):
        raise ConfigError(f"--out {path}: not writable (permission denied)")
    global _claimed
    _claimed = path
    return path
