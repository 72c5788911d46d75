"""Sweep engine overhead and scaling (BENCHMARKS.md, "Sweep engine").

    python3 benchmarks/python/bench_sweep.py [--quick] [--out DIR] [--push | --push-only]
                                             [--estimate-from runs/push-recovery-full/push_trials.parquet]

1. per-trial overhead: K trials of a trial that returns at once (``null``) and of a point-mass
   run (``pointmass``, 0.5 s simulated) on a 1-worker LocalCluster, each run in a forked child
   (default) and in the worker thread (``isolate=False``), against the same calls made bare in
   this process; overhead = engine wall per trial - bare wall per trial;
2. scaling: the same point-mass trials (and K MuJoCo runs of ``--mujoco-s`` simulated seconds)
   on 1 and on 2 workers; speed-up = wall(1) / wall(2).

3. push trials (``--push``; ``--push-only`` runs only this part): a fixed set of real push-recovery
   trials (runsim.experiments.robot.push_trial, full definition: 10 s window, converged) of the
   grid (angles x impulses, 0.2 s, with CoP; recovered and falling ones) run bare in this process
   (a straight run each), on 1 worker in thread mode (straight, no fork), on 1 and 2 workers
   forked (each continuing the worker's shared unpushed prefix); per-trial overhead = engine wall
   per trial - bare wall per trial, the saving of the shared prefix = thread - fork, scaling =
   wall(1 worker) / wall(2 workers). A linear cost model wall = a + b x (simulated seconds not
   taken from the prefix) is fitted to the forked trials' rows; ``--estimate-from TABLE`` applies
   it to the trials of an earlier full push-recovery table (its outcomes decide each trial's
   simulated time; settings whose baseline is not recovered are counted with and without the
   skip of their coarse grid) and prints the estimated full-grid wall on 2 workers.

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
        inner = [r.get("run_wall_s", r.get("sim_wall_s")) for r in res.rows.values()]
        if all(v is not None for v in inner):
            _SPLIT[f"{fn.__name__}_{workers}w_{'fork' if isolate else 'thread'}"] = float(
                statistics.median(r["wall_s"] - v for r, v in zip(res.rows.values(), inner)))
        _ROWS[f"{fn.__name__}_{workers}w_{'fork' if isolate else 'thread'}"] = list(res.rows.values())
        _SPLIT[f"{fn.__name__}_{workers}w_{'fork' if isolate else 'thread'}_trial_wall"] = float(
            statistics.median(r["wall_s"] for r in res.rows.values()))
    return start, wall / len(configs)


_SPLIT: dict[str, float] = {}
_ROWS: dict[str, list[dict[str, Any]]] = {}

#: the fixed push trial set: directions x impulses at 0.2 s with CoP (J = 20 is recovered in every
#: direction on the measured grid, 60 in some, 150 in none)
PUSH_ANGLES, PUSH_IMPULSES = (0, 90, 180, 270), (20.0, 60.0, 150.0)
QUICK_PUSH_ANGLES, QUICK_PUSH_IMPULSES = (0, 180), (20.0, 150.0)


def _push_configs(quick: bool) -> list[dict[str, Any]]:
    from runsim.experiments import robot

    angles, js = (QUICK_PUSH_ANGLES, QUICK_PUSH_IMPULSES) if quick else (PUSH_ANGLES, PUSH_IMPULSES)
    return [robot._trial_config(robot.PUSH_SWEEP, a, 0.2, True, j) for a in angles for j in js]


def _fit(rows: list[dict[str, Any]]) -> tuple[float, float]:
    """Least squares wall_s = a + b x (simulated_s - prefix_shared_s) over ok rows."""
    import numpy as np

    x = np.array([r["simulated_s"] - r["prefix_shared_s"] for r in rows])
    y = np.array([r["wall_s"] for r in rows])
    A = np.vstack([np.ones_like(x), x]).T
    (a, b), *_ = np.linalg.lstsq(A, y, rcond=None)
    return float(a), float(b)


def _estimate(table: Path, a: float, b: float, prefix_s: float, prefix_build_s: float, workers: int,
              speedup: float) -> list[str]:
    """The full grid's wall from an earlier table's trials and the fitted per-trial cost."""
    import pyarrow.parquet as pq

    rows = [r for r in pq.read_table(table).to_pylist() if r["status"] == "ok"]
    base = {(r["cfg.duration_s"], r["cfg.cop_adaptation"]): r["recovered"] for r in rows if r["cfg.impulse_ns"] == 0.0}
    cost = [a + b * max(0.0, r["simulated_s"] - prefix_s) for r in rows]
    kept = [c for c, r in zip(cost, rows)
            if r["cfg.impulse_ns"] == 0.0 or base.get((r["cfg.duration_s"], r["cfg.cop_adaptation"]), True)]
    builds = 2 * len(base) * prefix_build_s  # at most one prefix per key and duration on each of 2 workers
    out = []
    for what, cs in (("every coarse level (as in that table)", cost), ("skipping settings with a failed baseline", kept)):
        cpu = sum(cs) + builds
        out.append(f"estimated full grid, {what}: {len(cs)} trials, {cpu:.0f} s of worker time (1 worker) -> on {workers} "
                   f"workers {cpu / speedup:.0f} s ({cpu / speedup / 60:.1f} min) at the measured speed-up {speedup:.2f}x, "
                   f"{cpu / workers:.0f} s ({cpu / workers / 60:.1f} min) at {workers}x")
    out.append(f"  (from {table}: {len(rows)} ok trials; baselines recovered: "
               + ", ".join(f"dt={d:g} CoP {'on' if c else 'off'}: {v}" for (d, c), v in sorted(base.items())) + ")")
    return out


def paired_prefix(reps: int) -> tuple[dict[str, Any], list[str]]:
    """The shared prefix's saving per trial, paired in this process: a recovered push (20 N s forward)
    and a falling one (150 N s forward), each run ``reps`` times alternately straight (``_run_recovery``,
    a bare in-process run) and forked from the prefix (``run_guarded`` with the prefix prepared
    beforehand: fork + continue + analysis), so both see the same load."""
    from runsim.experiments import robot
    from runsim.sweep.trial import run_guarded

    out: dict[str, Any] = {}
    lines = []
    for tag, j in (("recovered", 20.0), ("falls", 150.0)):
        c = robot._trial_config(robot.PUSH_SWEEP, 0, 0.2, True, j)
        robot.push_prepare(c)
        straight, forked = [], []
        for _ in range(reps):
            t0 = time.perf_counter()
            row = robot._run_recovery(c)
            straight.append(time.perf_counter() - t0)
            res = run_guarded(robot.push_trial, c, 0)
            assert res["status"] == "ok" and res["row"]["prefix_shared_s"] > 0, res
            forked.append(res["wall_s"])
        ratio = [f / s_ for f, s_ in zip(forked, straight)]
        out[tag] = {"impulse_ns": j, "recovered": row["recovered"], "simulated_s": row["simulated_s"],
                    "straight_s": straight, "forked_from_prefix_s": forked, "ratio": ratio}
        lines.append(f"paired, {tag} ({j:g} N s forward, {row['simulated_s']:.2f} s simulated): straight median "
                     f"{statistics.median(straight):.3f} s [{min(straight):.3f}, {max(straight):.3f}], forked from the "
                     f"prefix {statistics.median(forked):.3f} s [{min(forked):.3f}, {max(forked):.3f}]; ratio median "
                     f"{statistics.median(ratio):.2f} [{min(ratio):.2f}, {max(ratio):.2f}] ({reps} pairs)")
    robot._PREFIXES.clear()
    return out, lines


def push_bench(quick: bool, estimate_from: Path | None) -> tuple[dict[str, Any], list[str]]:
    from runsim.experiments import robot

    configs = _push_configs(quick)
    out: dict[str, Any] = {"push_trials": len(configs), "push_configs": configs}
    out["paired"], paired_lines = paired_prefix(2 if quick else 5)
    robot._run_recovery(configs[0])  # warm-up (imports, first build)
    t0 = time.perf_counter()
    bare = [robot._run_recovery(c) for c in configs]
    out["bare_push_s"] = (time.perf_counter() - t0) / len(configs)
    t0 = time.perf_counter()
    robot.push_prepare(configs[0])
    out["prefix_build_s"] = time.perf_counter() - t0
    robot._PREFIXES.clear()
    _, out["engine_push_1w_thread_s"] = _engine(robot.push_trial, configs, 1, False)
    _, out["engine_push_1w_fork_s"] = _engine(robot.push_trial, configs, 1)
    _, out["engine_push_2w_fork_s"] = _engine(robot.push_trial, configs, 2)
    fork_rows = [r for r in _ROWS["push_trial_1w_fork"] if r["status"] == "ok"]
    a, b = _fit(fork_rows)
    out["push_cost_model"] = {"a_s": a, "b_s_per_sim_s": b}
    out["outcomes"] = [{"angle_deg": c["angle_deg"], "impulse_ns": c["impulse_ns"], "recovered": r["recovered"],
                        "simulated_s": r["simulated_s"]} for c, r in zip(configs, bare)]
    sp = out["engine_push_1w_fork_s"] / out["engine_push_2w_fork_s"]
    n_rec = sum(1 for r in bare if r["recovered"])
    sim = sum(r["simulated_s"] for r in bare) / len(bare)
    lines = [f"push trials ({len(configs)}: {n_rec} recovered, mean {sim:.2f} s simulated): bare straight "
             f"{out['bare_push_s']:.3f} s/trial; engine 1 worker thread (straight) {out['engine_push_1w_thread_s']:.3f} "
             f"(overhead {1e3 * (out['engine_push_1w_thread_s'] - out['bare_push_s']):+.0f} ms); 1 worker fork (shared "
             f"prefix) {out['engine_push_1w_fork_s']:.3f} ({1e3 * (out['engine_push_1w_fork_s'] - out['bare_push_s']):+.0f} "
             f"ms vs bare); 2 workers fork {out['engine_push_2w_fork_s']:.3f} s/trial -> speed-up {sp:.2f}x",
             f"prefix build (3.0 s simulated, once per worker and key) {out['prefix_build_s']:.3f} s; cost model of a "
             f"forked trial: wall = {a:.3f} s + {b:.4f} s x (simulated s after the prefix)", *paired_lines]
    if estimate_from is not None:
        lines += _estimate(estimate_from, a, b, 3.0, out["prefix_build_s"], 2, sp)
    return out, lines


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--out", type=Path)
    ap.add_argument("--mujoco-s", type=float, default=1.0)
    ap.add_argument("--push", action="store_true", help="also measure push-recovery trials (part 3)")
    ap.add_argument("--push-only", action="store_true", help="measure only push-recovery trials (part 3)")
    ap.add_argument("--estimate-from", type=Path, help="an earlier push_trials.parquet to estimate the full grid from")
    args = ap.parse_args(argv)
    if args.push_only:
        load0 = os.getloadavg()
        out, lines = push_bench(args.quick, args.estimate_from)
        out.update({"load_before": load0, "load_after": os.getloadavg(), "worker_side_s": dict(_SPLIT)})
        lines.insert(0, f"load average before {load0[0]:.2f}, after {out['load_after'][0]:.2f}")
        lines.append("worker side, median per trial (trial wall incl. fork minus the run's own wall): "
                     + ", ".join(f"{k} {1e3 * v:.1f} ms" for k, v in sorted(_SPLIT.items())))
        print("\n".join(lines))
        if args.out:
            args.out.mkdir(parents=True, exist_ok=True)
            (args.out / "bench_sweep_push.json").write_text(json.dumps(out, indent=2, default=str) + "\n")
        return 0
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
    push_lines: list[str] = []
    if args.push:
        pout, push_lines = push_bench(args.quick, args.estimate_from)
        out.update(pout)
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
    lines += push_lines
    out["worker_side_s"] = dict(_SPLIT)
    print("\n".join(lines))
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "bench_sweep.json").write_text(json.dumps(out, indent=2, default=str) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
