"""Trials: identity, code version, and one guarded call on a worker.

A *trial* is a pure function ``fn(config, seed) -> row``: ``config`` a JSON-like mapping,
``seed`` an int, ``row`` one flat mapping of result names to scalars (bool, int, float, str or
None). Everything a trial depends on is in (``fn``'s name, ``config``, ``seed``), so that triple
identifies it: :func:`trial_id` is the first 16 hex digits of the SHA-256 of its canonical JSON.

On a worker, :func:`run_guarded` runs the function in a forked child process (Linux ``fork``):
a Python exception becomes status ``error`` with its message, a child that dies (a segfault in
the C++ core, ``os._exit``) becomes ``crashed``, a child still running after ``timeout_s``
is killed and becomes ``timeout``; the worker itself survives all three. ``isolate=False``
calls the function in the worker's thread instead (no crash isolation, no timeout). A trial
function may name modules to import in the worker before the first fork in a ``preload``
attribute (a tuple of module names), so that every child starts with them loaded. It may also
have a ``prepare`` attribute, ``prepare(config) -> None``, which the engine calls in the worker
before each fork (forked trials only): state it leaves in the worker's memory (a simulation run
part of the way, docs/sweeps.md "Shared prefix") is in every later child's copy of that memory,
so the trial can start from it; the worker's own copy is only ever read by the children. The
trial must give the same row with or without it (``isolate=False`` never calls it). A
``prepare`` that raises makes the trial ``error`` with the message ``prepare: ...``; its wall time
counts in the trial's ``wall_s``.
"""

from __future__ import annotations

import ctypes  # noqa: F401 - imported before any fork (the child's parent-death signal)
import functools
import gc
import hashlib
import json
import math
import os
import pickle
import select
import signal
import socket
import subprocess
import time
import traceback
from pathlib import Path
from typing import Any, Callable, Mapping

__all__ = ["TrialFn", "Trial", "fn_name", "canonical_json", "config_hash", "trial_id", "code_version",
           "check_row", "run_guarded", "STATUSES", "ENGINE_COLUMNS", "CONFIG_PREFIX"]

TrialFn = Callable[[dict[str, Any], int], Mapping[str, Any]]

#: Outcomes of a trial as the engine records them.
STATUSES = ("ok", "error", "timeout", "crashed")
#: Columns the engine writes into every row (docs/sweeps.md, "Table schema").
ENGINE_COLUMNS = ("trial_id", "trial_fn", "seed", "config_hash", "config_json", "status", "error", "wall_s",
                  "worker", "finished_at", "runsim_version", "git_sha")
#: Prefix of the flattened config columns (``cfg.planner.n_preview``).
CONFIG_PREFIX = "cfg."
#: A failed trial's message is cut to this length in the table (its traceback is not stored).
MAX_MESSAGE_CHARS = 2000


def fn_name(fn: Callable[..., Any]) -> str:
    """``module:qualname`` of a trial function (part of its trials' identity)."""
    return f"{fn.__module__}:{fn.__qualname__}"


def canonical_json(obj: Any) -> str:
    """JSON with sorted keys and no spaces; tuples become lists. Non-finite floats are refused."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def config_hash(config: Mapping[str, Any]) -> str:
    """First 16 hex digits of the SHA-256 of the config's canonical JSON."""
    return hashlib.sha256(canonical_json(config).encode()).hexdigest()[:16]


def trial_id(fn: str, config: Mapping[str, Any], seed: int) -> str:
    """First 16 hex digits of the SHA-256 of the canonical JSON of {"fn", "config", "seed"}."""
    return hashlib.sha256(canonical_json({"fn": fn, "config": config, "seed": int(seed)}).encode()).hexdigest()[:16]


class Trial:
    """One trial of a sweep: the function's name, its config and seed, and their id."""

    __slots__ = ("fn", "config", "seed", "id", "config_hash")

    def __init__(self, fn: str, config: Mapping[str, Any], seed: int) -> None:
        self.fn = fn
        self.config = json.loads(canonical_json(config))  # a private, JSON-clean copy
        self.seed = int(seed)
        self.id = trial_id(fn, self.config, self.seed)
        self.config_hash = config_hash(self.config)

    def __repr__(self) -> str:
        return f"Trial({self.fn}, seed={self.seed}, id={self.id})"


@functools.lru_cache(maxsize=1)
def code_version() -> tuple[str, str]:
    """(runsim.__version__, git SHA of the checkout runsim was imported from, with ``-dirty`` if
    tracked files differ from it; ``unknown`` outside a checkout). Computed once per process."""
    from runsim import __version__

    here = Path(__file__).resolve().parent
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5)
        if sha.returncode != 0:
            return __version__, "unknown"
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10)
        return __version__, sha.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return __version__, "unknown"


def _scalar(key: str, value: Any) -> Any:
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, int):
        return int(value)
    if isinstance(value, float):
        return float(value)
    # numpy scalars (without importing numpy here)
    item = getattr(value, "item", None)
    if callable(item) and getattr(value, "shape", None) == ():
        return _scalar(key, item())
    raise TypeError(f"trial row: {key!r} is a {type(value).__name__}, not a scalar (bool, int, float, str, None)")


def check_row(row: Any) -> dict[str, Any]:
    """The trial's row as plain Python scalars; TypeError/ValueError naming a bad key."""
    if not isinstance(row, Mapping):
        raise TypeError(f"trial returned a {type(row).__name__}, not a mapping of results")
    out: dict[str, Any] = {}
    for key, value in row.items():
        if not isinstance(key, str):
            raise TypeError(f"trial row: key {key!r} is not a string")
        if key in ENGINE_COLUMNS or key.startswith(CONFIG_PREFIX):
            raise ValueError(f"trial row: {key!r} is an engine column (docs/sweeps.md)")
        v = _scalar(key, value)
        if isinstance(v, float) and not math.isfinite(v):
            v = float(v)  # NaN / inf are kept (Parquet stores them)
        out[key] = v
    return out


def _set_parent_death_signal() -> None:
    """Linux: the child gets SIGKILL when the worker thread that forked it exits (a killed worker
    leaves no orphan trial behind)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


def _child(fn: TrialFn, config: dict[str, Any], seed: int, wfd: int) -> None:
    """In the forked child: run the trial, write (status, row or message) to the pipe, exit."""
    code = 0
    try:
        _set_parent_death_signal()
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # the sweep's process handles Ctrl-C
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        try:
            payload = ("ok", check_row(fn(config, seed)))
        except BaseException as exc:  # noqa: BLE001 - every failure of the trial is its result
            payload = ("error", f"{type(exc).__name__}: {exc}", traceback.format_exc(limit=8))
        data = pickle.dumps(payload)
        with os.fdopen(wfd, "wb") as fh:
            fh.write(data)
    except BaseException:  # noqa: BLE001
        code = 1
    finally:
        os._exit(code)  # never run the worker's atexit handlers in the child


def _wait_status(pid: int) -> str:
    _, status = os.waitpid(pid, 0)
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        try:
            name = signal.Signals(sig).name
        except ValueError:
            name = f"signal {sig}"
        return f"the trial's process was killed by {name}"
    return f"the trial's process exited with status {os.WEXITSTATUS(status)} without a result"


def _run_forked(fn: TrialFn, config: dict[str, Any], seed: int, timeout_s: float | None) -> tuple[Any, ...]:
    rfd, wfd = os.pipe()
    # objects that exist now are left alone by the child's garbage collector, so that it does not
    # touch (and copy) the worker's pages; the worker's own collector is back to normal after the fork
    gc.freeze()
    pid = os.fork()
    if pid == 0:  # pragma: no cover - the child never returns
        os.close(rfd)
        _child(fn, config, seed, wfd)
    gc.unfreeze()
    os.close(wfd)
    deadline = None if timeout_s is None else time.monotonic() + timeout_s
    chunks: list[bytes] = []
    try:
        while True:
            wait = None if deadline is None else max(0.0, deadline - time.monotonic())
            ready, _, _ = select.select([rfd], [], [], wait)
            if not ready:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
                return ("timeout", f"timeout: still running after {timeout_s:g} s (killed)")
            chunk = os.read(rfd, 1 << 16)
            if not chunk:
                break
            chunks.append(chunk)
    finally:
        os.close(rfd)
    if not chunks:
        return ("crashed", _wait_status(pid))
    os.waitpid(pid, 0)
    try:
        return pickle.loads(b"".join(chunks))  # type: ignore[no-any-return]
    except Exception as exc:  # noqa: BLE001 - a truncated pipe from a dying child
        return ("crashed", f"the trial's result could not be read ({type(exc).__name__}: {exc})")


_preloaded: set[str] = set()


def _preload(fn: TrialFn) -> None:
    """Import the modules named by ``fn.preload`` in the worker once, before any fork, so that each
    trial's child starts with them loaded (MuJoCo and the C++ core take ~0.3 s to import)."""
    import importlib

    for mod in getattr(fn, "preload", ()):
        if mod not in _preloaded:
            importlib.import_module(mod)
            _preloaded.add(mod)


def run_guarded(fn: TrialFn, config: dict[str, Any], seed: int, timeout_s: float | None = None,
                isolate: bool = True) -> dict[str, Any]:
    """Run one trial on this worker; never raises for the trial's own failures.

    Returns ``{"status", "error", "row", "wall_s", "worker", "runsim_version", "git_sha"}``:
    ``row`` is the checked result row for status ``ok`` and ``{}`` otherwise; ``error`` the
    one-line message (None for ``ok``).
    """
    version, sha = code_version()
    _preload(fn)
    t0 = time.perf_counter()
    if isolate and hasattr(os, "fork"):
        prepare = getattr(fn, "prepare", None)
        try:
            if prepare is not None:
                prepare(config)
        except Exception as exc:  # noqa: BLE001 - recorded as the trial's failure
            res = ("error", f"prepare: {type(exc).__name__}: {exc}", traceback.format_exc(limit=8))
        else:
            res = _run_forked(fn, config, seed, timeout_s)
    else:
        try:
            res = ("ok", check_row(fn(config, seed)))
        except Exception as exc:  # noqa: BLE001
            res = ("error", f"{type(exc).__name__}: {exc}", traceback.format_exc(limit=8))
    wall = time.perf_counter() - t0
    status = res[0]
    out = {"status": status, "error": None if status == "ok" else str(res[1]).strip()[:MAX_MESSAGE_CHARS],
           "row": res[1] if status == "ok" else {}, "wall_s": wall, "worker": f"{socket.gethostname()}:{os.getpid()}",
           "runsim_version": version, "git_sha": sha}
    if status == "error" and len(res) > 2:
        out["traceback"] = res[2]
    return out
