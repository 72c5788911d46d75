"""Sweep engine overhead and scaling (BENCHMARKS.md, "Sweep engine").

    python3 benchmarks/python/bench_sweep.py [--quick] [--out DIR]

1. per-trial overhead: K trials of a trial that returns at once (``null``) and of a point-mass
   run (``pointmass``, 0.5 s simulated) on a 1-worker LocalCluster, each run in a forked child
   (default) and in the worker thread (``isolate=False``), against the same calls made bare in
   this process; overhead = engine wall per trial - bare wall per trial;
2. scaling: the same point-mass trials (and K MuJoCo runs of ``--mujoco-s`` simulated seconds)
   on 1 and on 2 workers; speed-up = wall(1) / wall(2).

Cluster start-up is timed on its own and not counted per trial. The load average before and
after is printed: the machine is shared.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from runsim.config.base import from_dict, to_dict
from runsim.sweep.engine import Engine
from runsim.sweep.jobs import mujoco_run_trial, pointmass_trial
from runsim.sweep.store import ResultStore


def null_trial(config: dict[str, Any], seed: int) -> dict[str, Any]:
    return {"x": float(config["i"]) + seed}


def _pm_config(i: int, duration: float) -> dict[str, Any]:
    from runsim.config.planner import PointMassConfig

    return to_dict(from_dict(PointMassConfig, {"sim": {"duration_s": duration, "v_ini_mps": [0.001 * i, 0.0, 0.0]}}))


def _mj_config(i: int, duration: float) -> dict[str, Any]:
    from runsim.sim.mujoco_run import MujocoRunConfig

    return to_dict(from_dict(MujocoRunConfig, {"duration_s": duration, "planner": {"v_ref_mps": [0.5 + 0.001 * i, 0.0, 0.0]}}))


def _bare(fn: Any, configs: list[dict[str, Any]]) -> float:
    t0 = time.perf_counter()
    for c in configs:
        fn(c, 0)
    return (time.perf_counter() - t0) / len(configs)


def _engine(fn: Any, configs: list[dict[str, Any]], workers: int, isolate: bool = True) -> tuple[float, float]:
    """(start-up s, wall per trial s) of one fresh stage on a fresh LocalCluster; the rows' worker-side
    split (trial wall - the run's own wall) goes to _SPLIT."""
    t0 = time.perf_counter()
    with Engine(n_workers=workers, quiet=True) as eng:
        eng.client.run(lambda: None)
        start = time.perf_counter() - t0
        # warm-up: one trial per worker (imports, preload) before timing
        eng.run(fn, [(c, 1) for c in configs[:workers]], ResultStore(tempfile.mkdtemp()), isolate=isolate)
        store = ResultStore(tempfile.mkdtemp())
        t1 = time.perf_counter()
        res = eng.run(fn, [(c, 0) for c in configs], store, isolate=isolate)
        wall = time.perf_counter() - t1
        assert all(r["status"] == "ok" for r in res.rows.values()), [r["error"] for r in res.rows.values()]
        inner = [r.get("run_wall_s") for r in res.rows.values()]
        if all(v is not None for v in inner):
            _SPLIT[f"{fn.__name__}_{workers}w_{'fork' if isolate else 'thread'}"] = float(
                statistics.median(r["wall_s"] - r["run_wall_s"] for r in res.rows.values()))
        _SPLIT[f"{fn.__name__}_{workers}w_{'fork' if isolate else 'thread'}_trial_wall"] = float(
            statistics.median(r["wall_s"] for r in res.rows.values()))
    return start, wall / len(configs)


_SPLIT: dict[str, float] = {}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", type=Path)
    ap.add_argument("--mujoco-s", type=float, default=1.0)
    args = ap.parse_args(argv)
    k = 8 if args.quick else 40
    load0 = os.getloadavg()
    out: dict[str, Any] = {"k": k, "load_before": load0}
    null = [{"i": i} for i in range(k)]
    pm = [_pm_config(i, 0.5) for i in range(k)]
    mj = [_mj_config(i, args.mujoco_s) for i in range(max(4, k // 4))]
    # bare calls in this process (after one warm-up call each)
    null_trial(null[0], 1)
    pointmass_trial(pm[0], 1)
    mujoco_run_trial(mj[0], 1)
    out["bare_null_s"] = _bare(null_trial, null)
    out["bare_pointmass_s"] = _bare(pointmass_trial, pm)
    out["bare_mujoco_s"] = _bare(mujoco_run_trial, mj)
    for iso in (True, False):
        tag = "fork" if iso else "thread"
        out[f"start_1w_s"], out[f"engine_null_1w_{tag}_s"] = _engine(null_trial, null, 1, iso)
        _, out[f"engine_pointmass_1w_{tag}_s"] = _engine(pointmass_trial, pm, 1, iso)
    out["start_2w_s"], out["engine_pointmass_2w_fork_s"] = _engine(pointmass_trial, pm, 2)
    _, out["engine_mujoco_1w_fork_s"] = _engine(mujoco_run_trial, mj, 1)
    _, out["engine_mujoco_2w_fork_s"] = _engine(mujoco_run_trial, mj, 2)
    out["load_after"] = os.getloadavg()
    lines = [f"K = {k} trials per measurement; load average before {load0[0]:.2f}, after {out['load_after'][0]:.2f}",
             f"cluster start-up: 1 worker {out['start_1w_s']:.2f} s, 2 workers {out['start_2w_s']:.2f} s"]
    for what, bare in (("null", out["bare_null_s"]), ("pointmass", out["bare_pointmass_s"])):
        for tag in ("fork", "thread"):
            e = out[f"engine_{what}_1w_{tag}_s"]
            lines.append(f"{what:9s} 1 worker, {tag:6s}: {1e3 * e:8.1f} ms/trial, bare {1e3 * bare:8.1f} ms -> overhead "
                         f"{1e3 * (e - bare):7.1f} ms")
    lines.append(f"mujoco {args.mujoco_s:g} s: bare {out['bare_mujoco_s']:.3f} s/trial; engine 1 worker "
                 f"{out['engine_mujoco_1w_fork_s']:.3f}, 2 workers {out['engine_mujoco_2w_fork_s']:.3f} s/trial -> speed-up "
                 f"{out['engine_mujoco_1w_fork_s'] / out['engine_mujoco_2w_fork_s']:.2f}x")
    lines.append(f"pointmass 0.5 s: engine 1 worker {out['engine_pointmass_1w_fork_s']:.3f}, 2 workers "
                 f"{out['engine_pointmass_2w_fork_s']:.3f} s/trial -> speed-up "
                 f"{out['engine_pointmass_1w_fork_s'] / out['engine_pointmass_2w_fork_s']:.2f}x")
    lines.append("worker side, median per trial (trial wall on the worker incl. fork; minus the run's own wall where it "
                 "reports one): " + ", ".join(f"{k} {1e3 * v:.1f} ms" for k, v in sorted(_SPLIT.items())))
    out["worker_side_s"] = dict(_SPLIT)
    print("\n".join(lines))
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "bench_sweep.json").write_text(json.dumps(out, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
