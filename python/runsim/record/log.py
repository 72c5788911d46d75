"""Run folders and logs.

Every run writes ``runs/<date>-<name>/`` (or the folder given with ``--out``)::

    config.resolved.toml   the full config, every default spelled out
    meta.json              runsim version, git SHA, host, command, seed, outcome
    log.npz                the per-tick log (schema: docs/log_format.md)
    results.json           the run's metrics (docs/metrics.md)
    results.md             the same as a short markdown table
    plots/*.png            figures made from log.npz only

The log is written by :class:`TickLog`, which preallocates ``(n_steps, dim)`` arrays and is saved
in a ``finally`` block, so a run that diverges or fails keeps everything it logged up to then.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np

from runsim import __version__

__all__ = ["LOG_SCHEMA_VERSION", "make_run_dir", "start_run", "write_meta", "TickLog", "load_log", "write_results"]

#: Version of the log.npz layout (docs/log_format.md). Bump on incompatible changes.
LOG_SCHEMA_VERSION = 1


def make_run_dir(name: str, out: str | Path | None, plots: bool = True) -> Path:
    """The run folder: ``out`` if given, else a fresh ``runs/<YYYYmmdd-HHMMSS>-<name>``; created, with
    plots/ unless ``plots`` is False (an experiment's folder, whose runs have their own). The CLI
    checks ``--out`` first (runsim.record.rundir.claim_run_dir: non-empty folders need --force)."""
    if out is None:
        from runsim.record.rundir import default_run_dir

        path = default_run_dir(name)  # a fresh folder, never an earlier run's
    else:
        path = Path(out)
    (path / "plots" if plots else path).mkdir(parents=True, exist_ok=True)
    return path


def start_run(name: str, out: str | Path | None, cfg: Any, seed: int, meta: dict[str, Any]) -> Path:
    """A run's folder (:func:`make_run_dir`) with its ``config.resolved.toml`` and ``meta.json``
    written before the run starts, so that a run that fails still says what it was."""
    from runsim.config.base import dump_toml

    run_dir = make_run_dir(name, out)
    dump_toml(cfg, run_dir / "config.resolved.toml")
    write_meta(run_dir, seed, meta)
    return run_dir


def _git_sha() -> str:
    try:
        here = Path(__file__).resolve().parent
        res = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5)
        return res.stdout.strip() if res.returncode == 0 else "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def write_meta(run_dir: Path, seed: int, extra: dict[str, Any] | None = None) -> None:
    """meta.json: what made this run (kept out of log.npz so that logs stay bit-identical)."""
    meta = {
        "runsim_version": __version__,
        "git_sha": _git_sha(),
        "host": platform.node(),
        "python": sys.version.split()[0],
        "command": " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]),
        "seed": seed,
        "log_schema_version": LOG_SCHEMA_VERSION,
        "cwd": os.getcwd(),
    }
    if extra:
        meta.update(extra)
    (run_dir / "meta.json").write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")


class TickLog:
    """Preallocated per-tick log: named channels, each an ``(n_steps, dim)`` float64 array.

    ``channels`` maps a channel name to its width and its column labels. Rows are filled in place
    (``log.row(k)`` returns views); :meth:`save` writes only the rows reached.
    """

    def __init__(self, n_steps: int, channels: dict[str, list[str]], attrs: dict[str, Any] | None = None):
        self.n_steps = n_steps
        self.labels = channels
        self.data = {name: np.full((n_steps, len(cols)), np.nan) for name, cols in channels.items()}
        self.attrs = dict(attrs or {})
        self.rows = 0

    def save(self, path: Path) -> None:
        """Write ``log.npz``: each channel trimmed to the rows reached, plus ``schema`` (JSON)."""
        arrays = {name: arr[: self.rows] for name, arr in self.data.items()}
        schema = {
            "schema_version": LOG_SCHEMA_VERSION,
            "rows": self.rows,
            "channels": {name: cols for name, cols in self.labels.items()},
            "attrs": self.attrs,
        }
        arrays["schema"] = np.array(json.dumps(schema, sort_keys=True))
        # write to a temporary name first: an interrupted save never clobbers a good log
        tmp = path.with_suffix(".tmp.npz")
        np.savez_compressed(tmp, **arrays)
        tmp.replace(path)


def load_log(path: str | Path) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Read a log.npz: (channels, schema).

    A file that is missing, not a zip archive, truncated, or not a runsim log (no valid
    ``schema``, a newer schema version, channels that do not match their schema) raises
    :class:`runsim.config.ConfigError` with one line saying which.
    """
    import zipfile

    from runsim.config.base import ConfigError

    p = Path(path)
    if p.is_dir():
        raise ConfigError(f"{p}: is a folder, not a log file (give its log.npz)")
    if not p.is_file():
        raise ConfigError(f"{p}: no such log file")
    try:
        with np.load(p, allow_pickle=False) as npz:
            if not hasattr(npz, "files"):
                raise ConfigError(f"{p}: a single .npy array, not a runsim log.npz")
            if "schema" not in npz.files:
                raise ConfigError(f"{p}: not a runsim log (no 'schema' entry; arrays: {', '.join(npz.files[:6])})")
            try:
                schema = json.loads(str(npz["schema"]))
            except json.JSONDecodeError:
                raise ConfigError(f"{p}: not a runsim log (its 'schema' entry is not JSON)") from None
            data = {k: npz[k] for k in npz.files if k != "schema"}
    except ConfigError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
        # np.load: not a zip/npy (ValueError, "pickled"), truncated (BadZipFile/EOFError), CRC errors
        raise ConfigError(f"{p}: not a readable log.npz (corrupt or truncated: {type(exc).__name__}: "
                          f"{str(exc).splitlines()[0] if str(exc) else 'no detail'})") from None
    if not isinstance(schema, dict) or not isinstance(schema.get("channels"), dict):
        raise ConfigError(f"{p}: not a runsim log (its schema has no channel table)")
    version = schema.get("schema_version")
    if not isinstance(version, int) or version > LOG_SCHEMA_VERSION:
        raise ConfigError(f"{p}: log schema version {version!r}, this runsim reads up to {LOG_SCHEMA_VERSION}")
    rows = schema.get("rows")
    for name, cols in schema["channels"].items():
        arr = data.get(name)
        if arr is None:
            raise ConfigError(f"{p}: channel {name!r} of its schema is missing (truncated or edited log)")
        if arr.ndim != 2 or arr.shape[1] != len(cols) or (isinstance(rows, int) and arr.shape[0] != rows):
            raise ConfigError(f"{p}: channel {name!r} has shape {arr.shape}, its schema says ({rows}, {len(cols)})")
    return data, schema


def _md_value(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_md_value(x) for x in v[:12]) + (", ..." if len(v) > 12 else "") + "]"
    return str(v)


def write_results(run_dir: Path, results: dict[str, Any], title: str) -> None:
    """results.json and results.md (a two-column table of the scalar results)."""
    (run_dir / "results.json").write_text(json.dumps(results, indent=2, sort_keys=True, default=float) + "\n")
    lines = [f"# {title}", "", "| metric | value |", "|---|---|"]
    for key, value in results.items():
        if isinstance(value, dict):
            continue
        lines.append(f"| {key} | {_md_value(value)} |")
    (run_dir / "results.md").write_text("\n".join(lines) + "\n")
