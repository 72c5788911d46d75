"""The experiment engine: trials on a ``dask.distributed`` cluster, rows into a Parquet table.

::

    with Engine(n_workers=2) as eng:                   # a LocalCluster: one process per worker
        res = eng.run(my_trial, trials, ResultStore(out))   # one stage; call again for the next

* **Cluster.** Without ``scheduler`` a ``LocalCluster`` with ``n_workers`` worker processes (default:
  one per core this process may use), one thread each; with ``scheduler="tcp://host:8786"`` the
  workers of an existing cluster (``dask scheduler`` / ``dask worker ADDRESS``, README).
* **Trials** (:mod:`runsim.sweep.trial`): ``fn(config, seed) -> row``; each runs in a forked child
  on its worker, so an exception, a crash of the process or a per-trial ``timeout_s`` becomes a
  row with status ``error`` / ``crashed`` / ``timeout`` and its message, and the sweep goes on.
* **Rows** go to the folder's Parquet parts as each batch of trials finishes
  (:class:`~runsim.sweep.store.ResultStore`), with the config hash and the code version.
* **Resume.** A trial whose id already has a row in the folder is not run again (with
  ``retry_failed`` only its ``ok`` rows count as finished).
* **Stop.** SIGINT (Ctrl-C) or SIGTERM: no new trial starts, the running ones are cancelled, every
  finished row is on disk, and :class:`SweepStopped` (a runsim.record.interrupt.Interrupted) is
  raised with one line saying what was kept; the CLI exits 130 / 143.
* **Progress** on stderr (tqdm: trials done, rate, ETA; ``quiet`` hides it).
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import logging
import os
import signal
import sys
import threading
import time
import uuid
from typing import Any, Callable, Mapping, Sequence

from runsim.record import interrupt
from runsim.sweep.store import ResultStore
from runsim.sweep.trial import (CONFIG_PREFIX, Trial, TrialFn, canonical_json, code_version, fn_name,
                                run_guarded)

__all__ = ["Engine", "StageResult", "SweepStopped", "default_workers", "flatten_config"]

#: A config with at most this many leaves is flattened into cfg.* columns whole; a larger one
#: (a full run config) only in the keys that differ between the trials of a stage.
FLATTEN_ALL_MAX_LEAVES = 64
_POLL_S = 0.05


class SweepStopped(interrupt.Interrupted):
    """A sweep stopped by SIGINT/SIGTERM; its message is the one line to print."""

    def __init__(self, signum: int, message: str) -> None:
        super().__init__(signum)
        self.message = message

    def __str__(self) -> str:
        return self.message


def default_workers() -> int:
    """One worker per core this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _leaves(prefix: str, value: Any, out: dict[str, Any]) -> None:
    if isinstance(value, Mapping):
        for k, v in value.items():
            _leaves(f"{prefix}.{k}" if prefix else str(k), v, out)
    elif isinstance(value, (list, tuple)):
        if len(value) <= 8 and all(v is None or isinstance(v, (bool, int, float, str)) for v in value):
            for i, v in enumerate(value):
                out[f"{prefix}[{i}]"] = v
        else:
            out[prefix] = canonical_json(value)
    else:
        out[prefix] = value


def flatten_config(config: Mapping[str, Any]) -> dict[str, Any]:
    """Dotted leaves of a config (``planner.n_preview``; short lists of scalars as ``key[i]``,
    longer ones as a JSON string)."""
    out: dict[str, Any] = {}
    _leaves("", config, out)
    return out


@dataclasses.dataclass
class StageResult:
    """What :meth:`Engine.run` returns: every requested trial's row (trial id -> row, in the order
    asked), which of them ran now and which were reused from the folder."""

    rows: dict[str, dict[str, Any]]
    ran: list[str]
    reused: list[str]
    wall_s: float

    def counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for r in self.rows.values():
            out[r["status"]] = out.get(r["status"], 0) + 1
        return out


class Engine:
    """A dask.distributed client for a series of stages (module docstring)."""

    def __init__(self, n_workers: int | None = None, scheduler: str | None = None, *, quiet: bool = False,
                 client: Any = None) -> None:
        self.n_workers_requested = n_workers
        self.scheduler = scheduler
        self.quiet = quiet
        self._client = client
        self._own_client = client is None
        self._cluster: Any = None
        self._log_level: int | None = None  # the "distributed" logger's level while our LocalCluster runs

    # --- cluster ----------------------------------------------------------------------------
    def __enter__(self) -> "Engine":
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:
        if self._client is not None:
            return
        from distributed import Client

        if self.scheduler:
            self._client = Client(self.scheduler, timeout="20s")
            try:
                self._client.wait_for_workers(1, timeout=60)
            except Exception as exc:  # noqa: BLE001 - no worker joined: say so instead of waiting forever
                self.close()
                raise RuntimeError(f"dask scheduler {self.scheduler}: no worker joined within 60 s ({exc})") from None
            return
        n = self.n_workers_requested or default_workers()
        # the in-process scheduler's warnings stay quiet until the cluster is closed, not only while
        # LocalCluster's own silence_logs holds: that one ends as close() begins, and a worker's late
        # heartbeat can then log a warning (e.g. "Received heartbeat from unregistered worker") beside
        # the one line a stopped sweep prints (test_sweep's SIGINT test saw a heartbeat warning on a
        # loaded machine)
        log = logging.getLogger("distributed")
        self._log_level = log.level
        log.setLevel(logging.ERROR)
        try:
            self._cluster = _local_cluster(n)
            self._client = Client(self._cluster)
        except BaseException:  # the cluster did not start: the logger's level as it was
            self.close()
            raise

    def close(self) -> None:
        if self._client is not None and self._own_client:
            try:
                self._client.close(timeout=10)
            except Exception:  # noqa: BLE001 - shutting down anyway
                pass
            self._client = None
        if self._cluster is not None:
            try:
                self._cluster.close(timeout=10)
            except Exception:  # noqa: BLE001
                pass
            self._cluster = None
        if self._log_level is not None:
            logging.getLogger("distributed").setLevel(self._log_level)
            self._log_level = None

    @property
    def client(self) -> Any:
        self.start()
        return self._client

    @property
    def n_workers(self) -> int:
        return len(self.client.scheduler_info(n_workers=-1)["workers"])

    @property
    def address(self) -> str:
        return str(self.client.scheduler.address)

    # --- one stage ----------------------------------------------------------------------------
    def run(self, fn: TrialFn, trials: Sequence[Trial | tuple[Mapping[str, Any], int]], store: ResultStore, *,
            desc: str = "sweep", timeout_s: float | None = None, isolate: bool = True, retry_failed: bool = False,
            config_columns: Sequence[str] | None = None) -> StageResult:
        """Run the trials of one stage that have no row in ``store`` yet; return every row.

        ``trials``: Trial objects of ``fn`` or (config, seed) pairs. Rows are appended to
        ``store`` as batches finish; ``config_columns`` names the config keys written as
        ``cfg.<key>`` columns (default: module constant FLATTEN_ALL_MAX_LEAVES).
        Raises SweepStopped on SIGINT/SIGTERM (finished rows kept).
        """
        name = fn_name(fn)
        uniq: dict[str, Trial] = {}
        for t in trials:
            tr = t if isinstance(t, Trial) else Trial(name, t[0], t[1])
            if tr.fn != name:
                raise ValueError(f"trial {tr.id} belongs to {tr.fn}, not {name}")
            uniq.setdefault(tr.id, tr)
        columns = _config_columns(list(uniq.values()), config_columns)
        done = store.finished()
        counted = {k for k, v in done.items() if v["status"] == "ok" or not retry_failed}
        todo = [t for t in uniq.values() if t.id not in counted]
        reused = [k for k in uniq if k in counted]
        t0 = time.perf_counter()
        rows: dict[str, dict[str, Any]] = {}
        if reused:
            old = store.table(order=reused).to_pylist()
            rows.update({r["trial_id"]: r for r in old})
        if todo:
            self._warn_versions([done[k] for k in reused])
            rows.update(self._execute(fn, todo, store, desc, timeout_s, isolate, columns, len(uniq), len(reused)))
        ordered = {k: rows[k] for k in uniq if k in rows}
        return StageResult(rows=ordered, ran=[t.id for t in todo], reused=reused, wall_s=time.perf_counter() - t0)

    def _warn_versions(self, old: list[dict[str, Any]]) -> None:
        here = code_version()
        other = {(r.get("runsim_version"), r.get("git_sha")) for r in old} - {here}
        if other and not self.quiet:
            shown = ", ".join(f"{v}+{s}" for v, s in sorted(other, key=str)[:3])
            print(f"note: {len(old)} finished trials are reused; some were run by another code version ({shown}; "
                  f"this one: {here[0]}+{here[1]})", file=sys.stderr)

    def _execute(self, fn: TrialFn, todo: list[Trial], store: ResultStore, desc: str, timeout_s: float | None,
                 isolate: bool, columns: list[str] | None, total: int, initial: int) -> dict[str, dict[str, Any]]:
        from distributed import as_completed

        if interrupt.stop_requested():  # a stop that came between two stages
            signum = interrupt.stop_signal() or signal.SIGINT
            raise SweepStopped(signum, f"runsim: stopped by {interrupt.signal_name(signum)}: {initial} of {total} "
                                       f"trials of '{desc}' finished and kept in {store.path}; run the same command "
                                       "again to resume")
        client = self.client
        token = uuid.uuid4().hex[:8]
        futures = {client.submit(run_guarded, fn, t.config, t.seed, timeout_s, isolate, key=f"trial-{t.id}-{token}",
                                 pure=False): t for t in todo}
        ac = as_completed(list(futures))
        rows: dict[str, dict[str, Any]] = {}
        counts: dict[str, int] = {}
        bar = _bar(total, initial, desc, self.quiet)
        stopped: int | None = None
        try:
            with interrupt.catch_signals():
                while not ac.is_empty():
                    batch = ac.next_batch(block=False)
                    if batch:
                        new = [self._row(f, futures[f], columns) for f in batch if f.status != "cancelled"]
                        store.append(new)
                        for r in new:
                            rows[r["trial_id"]] = r
                            counts[r["status"]] = counts.get(r["status"], 0) + 1
                        if bar is not None:
                            bar.set_postfix_str(", ".join(f"{k} {v}" for k, v in sorted(counts.items())), refresh=False)
                            bar.update(len(new))
                    if interrupt.stop_requested():
                        stopped = interrupt.stop_signal()
                        break
                    if not batch:
                        time.sleep(_POLL_S)
        finally:
            left = [f for f in futures if not f.done()]
            if left:
                client.cancel(left)
            # rows of trials that finished in the meantime are kept too
            late = [f for f in futures if f.status == "finished" and futures[f].id not in rows]
            if late:
                new = [self._row(f, futures[f], columns) for f in late]
                store.append(new)
                rows.update({r["trial_id"]: r for r in new})
            if bar is not None:
                bar.close()
        if stopped is not None:
            kept = initial + len(rows)
            raise SweepStopped(stopped, f"runsim: stopped by {interrupt.signal_name(stopped)}: {kept} of {total} "
                                        f"trials of '{desc}' finished and kept in {store.path}; run the same command "
                                        "again to resume")
        return rows

    @staticmethod
    def _row(future: Any, trial: Trial, columns: list[str] | None) -> dict[str, Any]:
        if future.status == "finished":
            res = future.result()
        else:  # the task itself failed: the worker died (KilledWorker) or fn could not be unpickled there
            exc = future.exception()
            res = {"status": "crashed", "error": f"{type(exc).__name__}: {exc}", "row": {}, "wall_s": None,
                   "worker": None, "runsim_version": None, "git_sha": None}
        flat = flatten_config(trial.config)
        if columns is not None:
            flat = {k: v for k, v in flat.items() if _selected(k, columns)}
        return {
            "trial_id": trial.id, "trial_fn": trial.fn, "seed": trial.seed, "config_hash": trial.config_hash,
            "config_json": canonical_json(trial.config), "status": res["status"], "error": res["error"],
            "wall_s": res["wall_s"], "worker": res["worker"],
            "finished_at": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="milliseconds"),
            "runsim_version": res["runsim_version"], "git_sha": res["git_sha"],
            **{CONFIG_PREFIX + k: v for k, v in flat.items()}, **res["row"],
        }


def _selected(key: str, columns: Sequence[str]) -> bool:
    """``key`` is one of ``columns`` or an element / member of one (``a[0]`` of ``a``, ``a.b`` of ``a``)."""
    return any(key == c or key.startswith(c + "[") or key.startswith(c + ".") for c in columns)


def _config_columns(trials: list[Trial], given: Sequence[str] | None) -> list[str] | None:
    if given is not None:
        return list(given)
    if not trials:
        return None
    flats = [flatten_config(t.config) for t in trials]
    if max(len(f) for f in flats) <= FLATTEN_ALL_MAX_LEAVES:
        return None
    keys = sorted(set().union(*flats))
    return [k for k in keys if len({json.dumps(f.get(k), sort_keys=True) for f in flats}) > 1]


def _bar(total: int, initial: int, desc: str, quiet: bool) -> Any:
    from runsim.record import progress

    if quiet or not progress.enabled() or total == 0:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, desc=desc, unit="trial", file=sys.stderr, dynamic_ncols=True,
                smoothing=0.1, mininterval=0.5)


def _local_cluster(n_workers: int) -> Any:
    """A LocalCluster of ``n_workers`` processes, one thread each, its HTTP port chosen free (":0"), quiet logs.

    Its worker processes ignore SIGINT (Ctrl-C in a terminal reaches the whole process group;
    the sweep's own process stops them): SIGINT is ignored while they are spawned."""
    from distributed import LocalCluster

    main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
    try:
        return LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                            silence_logs=logging.ERROR)
    finally:
        if main:
            signal.signal(signal.SIGINT, old)


def map_rows(rows: Mapping[str, dict[str, Any]], key: Callable[[dict[str, Any]], Any]) -> dict[Any, dict[str, Any]]:
    """Rows re-keyed by ``key(row)`` (helper for experiments)."""
    return {key(r): r for r in rows.values()}
