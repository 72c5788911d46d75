"""The results table of a sweep: a folder of Parquet part files, one per finished batch.

Layout of a sweep folder (docs/sweeps.md)::

    trials/part-000001.parquet   rows of the trials that finished together (written atomically:
    trials/part-000002.parquet   a temporary name, then a rename), in the order they finished
    results.parquet              the consolidated table (:meth:`ResultStore.consolidate`)
    sweep.lock                   the process id of the sweep writing here

A part file is never rewritten. A trial that was run again (``retry_failed``) has its newest row
win in :meth:`ResultStore.table`. The files are ordinary Parquet: ``pyarrow.dataset`` /
``pandas.read_parquet(folder / "trials")`` read the parts, any Parquet reader the table.
"""

from __future__ import annotations

import errno
import os
import re
from pathlib import Path
from typing import Any, Iterable, Sequence

__all__ = ["ResultStore", "StoreLocked", "VOLATILE_COLUMNS"]

#: Columns that differ between two runs of the same trial (timing and placement); everything
#: else in a row is a function of the trial's (fn, config, seed) and the code version.
VOLATILE_COLUMNS = ("wall_s", "worker", "finished_at")

_PART = re.compile(r"^part-(\d{6,})\.parquet$")


class StoreLocked(RuntimeError):
    """Another live process is writing this sweep folder."""


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except OSError as exc:
        return exc.errno == errno.EPERM
    return True


class ResultStore:
    """A sweep folder's Parquet parts (module docstring)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.parts_dir = self.path / "trials"
        self.parts_dir.mkdir(parents=True, exist_ok=True)
        self._seq = max((int(m.group(1)) for p in self.parts_dir.iterdir() if (m := _PART.match(p.name))), default=0)
        self._lock: Path | None = None

    # --- writer lock -----------------------------------------------------------------------
    def lock(self) -> None:
        """Claim the folder for this process (``sweep.lock``); StoreLocked if a live process has it."""
        lock = self.path / "sweep.lock"
        if lock.exists():
            try:
                pid = int(lock.read_text().strip() or "0")
            except (OSError, ValueError):
                pid = 0
            if pid and pid != os.getpid() and _pid_alive(pid):
                raise StoreLocked(f"{self.path}: another sweep (process {pid}) is writing here")
        lock.write_text(f"{os.getpid()}\n")
        self._lock = lock

    def unlock(self) -> None:
        if self._lock is not None:
            self._lock.unlink(missing_ok=True)
            self._lock = None

    # --- parts ------------------------------------------------------------------------------
    def part_files(self) -> list[Path]:
        """The part files in the order they were written."""
        parts = [(int(m.group(1)), p) for p in self.parts_dir.iterdir() if (m := _PART.match(p.name))]
        return [p for _, p in sorted(parts)]

    def append(self, rows: Sequence[dict[str, Any]]) -> Path | None:
        """Write ``rows`` as the next part file (atomic); None for no rows."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        if not rows:
            return None
        self._seq += 1
        path = self.parts_dir / f"part-{self._seq:06d}.parquet"
        tmp = path.with_name(path.name + ".tmp")
        pq.write_table(pa.Table.from_pylist(list(rows)), tmp)
        os.replace(tmp, path)
        return path

    def read_parts(self, columns: Iterable[str] | None = None) -> Any:
        """Every row of every part, in write order (a pyarrow.Table; schemas unified)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        tables = []
        for p in self.part_files():
            t = pq.read_table(p)
            if columns is not None:
                t = t.select([c for c in columns if c in t.column_names])
            tables.append(t)
        if not tables:
            return pa.table({"trial_id": pa.array([], pa.string()), "status": pa.array([], pa.string())})
        return pa.concat_tables(tables, promote_options="permissive")

    def finished(self) -> dict[str, dict[str, Any]]:
        """trial_id -> {"status", "runsim_version", "git_sha"} of its newest row."""
        t = self.read_parts(columns=("trial_id", "status", "runsim_version", "git_sha"))
        out: dict[str, dict[str, Any]] = {}
        for r in t.to_pylist():
            out[r["trial_id"]] = r
        return out

    def table(self, order: Sequence[str] | None = None) -> Any:
        """The newest row of each trial (pyarrow.Table). With ``order`` (trial ids): exactly those
        trials that have a row, in that order; without: every trial, sorted by trial_id."""
        import pyarrow as pa

        t = self.read_parts()
        if t.num_rows == 0:
            return t
        ids = t.column("trial_id").to_pylist()
        newest: dict[str, int] = {}
        for i, tid in enumerate(ids):
            newest[tid] = i
        if order is None:
            take = [newest[k] for k in sorted(newest)]
        else:
            take = [newest[k] for k in dict.fromkeys(order) if k in newest]
        return t.take(pa.array(take, pa.int64()))

    def consolidate(self, order: Sequence[str] | None = None, name: str = "results.parquet") -> Path:
        """Write :meth:`table` to ``results.parquet`` (atomic) and return its path."""
        import pyarrow.parquet as pq

        path = self.path / name
        tmp = path.with_name(path.name + ".tmp")
        pq.write_table(self.table(order), tmp)
        os.replace(tmp, path)
        return path
