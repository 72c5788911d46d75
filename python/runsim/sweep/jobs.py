"""Built-in trial functions of ``runsim sweep`` and the command itself.

* ``job = "pointmass"``: :func:`pointmass_trial`, a point-mass run (runsim.sim.pointmass) of a
  ``PointMassConfig`` mapping; its row is the run's results.json, flattened.
* ``job = "mujoco-run"``: :func:`mujoco_run_trial`, a closed-loop MuJoCo run
  (runsim.sim.mujoco_run.simulate, no log or figures written) of a ``MujocoRunConfig`` mapping;
  the trial's seed becomes ``perturb.seed`` (the noise of runsim.sim.perturb).
* ``job = "package.module:function"``: any importable ``fn(config, seed) -> row``.

Both built-in jobs are deterministic for a given config; their seed only matters where the
config draws noise.
"""

from __future__ import annotations

import importlib
import json
import shutil
import sys
import time
from pathlib import Path
from typing import Any, Callable, Mapping

from runsim.config.base import ConfigError, from_dict, read_config_data, to_dict

__all__ = ["JOBS", "flat_results", "pointmass_trial", "mujoco_run_trial", "resolve_job", "run_sweep_file",
           "set_engine_defaults", "engine_defaults"]

_DEFAULTS: dict[str, Any] = {"n_workers": None, "scheduler": None, "quiet": False}


def set_engine_defaults(**kwargs: Any) -> None:
    """Engine options for the experiments run by the CLI (``--workers``, ``--scheduler``, ``-q``)."""
    for k, v in kwargs.items():
        if k not in _DEFAULTS:
            raise KeyError(k)
        _DEFAULTS[k] = v


def engine_defaults() -> dict[str, Any]:
    from runsim.record import progress

    return {**_DEFAULTS, "quiet": bool(_DEFAULTS["quiet"]) or not progress.enabled()}


def flat_results(results: Mapping[str, Any], prefix: str = "", skip: tuple[str, ...] = ("step_records",)) -> dict[str, Any]:
    """A results mapping as one flat row: nested mappings as ``a.b``, arrays of scalars as JSON
    strings; arrays of tables (per-step records) and the keys in ``skip`` are left out; a key that
    is an engine column (``wall_s``) gets the prefix ``run_``."""
    from runsim.sweep.trial import ENGINE_COLUMNS

    out: dict[str, Any] = {}
    for k, v in results.items():
        if k in skip:
            continue
        key = f"{prefix}{k}"
        if key in ENGINE_COLUMNS:
            key = "run_" + key
        if isinstance(v, Mapping):
            out.update(flat_results(v, key + ".", skip))
        elif isinstance(v, (list, tuple)):
            if all(x is None or isinstance(x, (bool, int, float, str)) for x in v):
                out[key] = json.dumps(list(v))
        elif v is None or isinstance(v, (bool, int, float, str)):
            out[key] = v
        else:
            item = getattr(v, "item", None)
            out[key] = item() if callable(item) else str(v)
    return out


def pointmass_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """One point-mass run of ``config`` (a PointMassConfig mapping); its results as a row."""
    from runsim.analysis.metrics import pointmass_results
    from runsim.config.planner import PointMassConfig
    from runsim.sim import pointmass

    cfg = from_dict(PointMassConfig, config)
    res = pointmass.simulate(cfg)
    results = pointmass_results(res.log, cfg, res.diverged, res.diverged_at_s, res.reason)
    return flat_results(results)


#: imported in each worker before its first fork (runsim.sweep.trial): the C++ core and MuJoCo take
#: ~0.1-0.5 s to import, which every trial's child would pay again
PRELOAD_POINTMASS = ("runsim._core", "runsim.config.planner", "runsim.sim.pointmass", "runsim.analysis.metrics")
PRELOAD_MUJOCO = ("mujoco", "runsim._core", "runsim.sim.robot", "runsim.sim.mujoco_run", "runsim.analysis.metrics",
                  "runsim.analysis.robot_metrics")
pointmass_trial.preload = PRELOAD_POINTMASS  # type: ignore[attr-defined]


def mujoco_run_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    """One closed-loop MuJoCo run of ``config`` (a MujocoRunConfig mapping, seed -> perturb.seed)."""
    import numpy as np

    from runsim.analysis.robot_metrics import run_results
    from runsim.config.wbc import pyramid_mu
    from runsim.sim.mujoco_run import MujocoRunConfig, simulate

    data = json.loads(json.dumps(config))
    if "perturb" in to_dict(from_dict(MujocoRunConfig, {})):
        data.setdefault("perturb", {})["seed"] = int(seed)
    cfg = from_dict(MujocoRunConfig, data)
    out = simulate(cfg, record_frames=False)
    logd = {k: v[: out.log.rows] for k, v in out.log.data.items()}
    results = run_results(logd, out.log.attrs, phase_time_s=cfg.planner.phase_time_s, mu=pyramid_mu(cfg),
                          tau_max=np.asarray(out.tau_max), fell=out.fell, fell_at_s=out.fell_at_s, reason=out.reason,
                          wall_s=out.wall_s)
    return flat_results(results)


mujoco_run_trial.preload = PRELOAD_MUJOCO  # type: ignore[attr-defined]


def _pointmass_cls() -> type:
    from runsim.config.planner import PointMassConfig

    return PointMassConfig


def _mujoco_cls() -> type:
    from runsim.sim.mujoco_run import MujocoRunConfig

    return MujocoRunConfig


#: job name -> (trial function, config dataclass factory)
JOBS: dict[str, tuple[Callable[[dict[str, Any], int], dict[str, Any]], Callable[[], type]]] = {
    "pointmass": (pointmass_trial, _pointmass_cls),
    "mujoco-run": (mujoco_run_trial, _mujoco_cls),
}


def resolve_job(job: str) -> tuple[Callable[[dict[str, Any], int], Any], type | None]:
    """(trial function, config class or None) of a sweep file's ``job``."""
    if job in JOBS:
        fn, cls = JOBS[job]
        return fn, cls()
    if ":" not in job:
        raise ConfigError(f"job: unknown job {job!r} (built-in: {', '.join(JOBS)}; or 'package.module:function')")
    mod, _, name = job.partition(":")
    try:
        fn = getattr(importlib.import_module(mod), name)
    except (ImportError, AttributeError) as exc:
        raise ConfigError(f"job: cannot import {job!r} ({exc})") from None
    if not callable(fn):
        raise ConfigError(f"job: {job!r} is not callable")
    return fn, None


def _trial_configs(spec: Any, cls: type | None) -> list[dict[str, Any]]:
    from runsim.sweep.design import set_path

    base = read_config_data(spec.base_config) if spec.base_config else {}
    base = _merge(base, spec.base)
    if cls is not None:
        base = to_dict(from_dict(cls, base))  # validated, every default spelled out
    out = []
    for point in spec.points:
        data = json.loads(json.dumps(base))
        for key, value in point.items():
            set_path(data, key, value)
        if cls is not None:
            try:
                data = to_dict(from_dict(cls, data))
            except ConfigError as exc:
                raise ConfigError(f"design point {point}: {exc}") from None
        out.append(data)
    return out


def _merge(a: dict[str, Any], b: Mapping[str, Any]) -> dict[str, Any]:
    out = json.loads(json.dumps(a))
    for k, v in b.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = json.loads(json.dumps(v))
    return out


def summary_lines(name: str, res: Any, total_wall_s: float, n_workers: int, table: Path) -> list[str]:
    """The end-of-sweep summary (also used by the experiments)."""
    c = res.counts()
    status = ", ".join(f"{k} {v}" for k, v in sorted(c.items()))
    per = f", {total_wall_s / len(res.ran):.2f} s wall per trial" if res.ran else ""
    lines = [f"sweep {name}: {len(res.rows)} trials ({len(res.reused)} kept from an earlier run, {len(res.ran)} run now): "
             f"{status}; {total_wall_s:.1f} s on {n_workers} workers{per}", f"table: {table}"]
    bad = [r for r in res.rows.values() if r["status"] != "ok"]
    for r in bad[:5]:
        lines.append(f"  {r['status']}: trial {r['trial_id']} (seed {r['seed']}): {r['error']}")
    if len(bad) > 5:
        lines.append(f"  ... and {len(bad) - 5} more (column 'error' of the table)")
    return lines


def run_sweep_file(path: str | Path, *, out: str | Path | None = None, n_workers: int | None = None,
                   scheduler: str | None = None, quiet: bool = False, timeout_s: float | None = None,
                   retry_failed: bool = False, isolate: bool = True, force: bool = False) -> int:
    """``runsim sweep CONFIG``: run the sweep file's trials that have no row in ``out`` yet.

    Writes ``out/trials/*.parquet`` as trials finish, ``out/results.parquet`` (this design's
    trials, in design order), ``out/sweep.toml`` (a copy of the file) and ``out/summary.json``.
    Returns 0 when every trial is ``ok``, 1 when some failed (recorded in the table)."""
    from runsim.sweep.design import load_sweep
    from runsim.sweep.engine import Engine
    from runsim.sweep.store import ResultStore, StoreLocked
    from runsim.sweep.trial import Trial, fn_name

    spec = load_sweep(path)
    fn, cls = resolve_job(spec.job)
    configs = _trial_configs(spec, cls)
    trials = [Trial(fn_name(fn), c, s) for c in configs for s in spec.seeds]
    folder = Path(out) if out is not None else Path("runs") / f"sweep-{spec.name}"
    if force and folder.exists():
        shutil.rmtree(folder / "trials", ignore_errors=True)
        (folder / "results.parquet").unlink(missing_ok=True)
    store = ResultStore(folder)
    try:
        store.lock()
    except StoreLocked as exc:
        raise ConfigError(str(exc)) from None
    try:
        if spec.path is not None:
            shutil.copyfile(spec.path, folder / "sweep.toml")
        timeout = timeout_s if timeout_s is not None else spec.timeout_s
        cols = spec.keys if cls is not None else None  # a full run config: only the swept keys as columns
        t0 = time.perf_counter()
        with Engine(n_workers=n_workers, scheduler=scheduler, quiet=quiet) as eng:
            if not quiet:
                print(f"sweep {spec.name}: {len(trials)} trials of {spec.job} ({len(spec.points)} design points x "
                      f"{len(spec.seeds)} seeds) on {eng.n_workers} workers; folder {folder}", file=sys.stderr)
            res = eng.run(fn, trials, store, desc=spec.name, timeout_s=timeout, isolate=isolate,
                          retry_failed=retry_failed, config_columns=cols)
            workers = eng.n_workers
        wall = time.perf_counter() - t0
        table = store.consolidate(order=[t.id for t in trials])
        lines = summary_lines(spec.name, res, wall, workers, table)
        summary = {"name": spec.name, "job": spec.job, "trials": len(res.rows), "run_now": len(res.ran),
                   "reused": len(res.reused), "counts": res.counts(), "wall_s": wall, "workers": workers,
                   "timeout_s": timeout, "design_keys": spec.keys, "seeds": spec.seeds, "table": str(table)}
        (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        print("\n".join(lines))
        return 0 if all(r["status"] == "ok" for r in res.rows.values()) else 1
    finally:
        store.unlock()
