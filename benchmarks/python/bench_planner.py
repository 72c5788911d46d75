"""``runsim bench planner`` (or ``python benchmarks/python/bench_planner.py``): time the planner tick through the Python binding.

The pure C++ figure comes from the C++ benchmark binary (benchmarks/cpp, see BENCHMARKS.md); this
one measures what a Python simulation loop pays per tick, and, in the same run, the cost of a
binding call that does no work (``output`` property access), so that the binding overhead can be
told apart from the planner's own time. The loop is the point-mass loop of experiment (a), so every
tick re-plans from a realistic state (stance and flight, take-offs, the footstep QP).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the scripts' shared helpers (also under `runsim bench`)
from machine import cpu_name  # noqa: E402

__all__ = ["planner"]




def _stats(ns: np.ndarray) -> dict[str, float]:
    us = ns / 1e3
    return {"median_us": float(np.median(us)), "p99_us": float(np.percentile(us, 99)),
            "p25_us": float(np.percentile(us, 25)), "p75_us": float(np.percentile(us, 75)),
            "max_us": float(np.max(us)), "ticks": int(us.size)}


def _time_mode(mode: str, ticks: int) -> dict[str, Any]:
    from runsim._core import planner as pl
    from runsim.config.base import from_dict
    from runsim.config.planner import PointMassConfig, make_planner_params

    cfg = from_dict(PointMassConfig, {"planner": {"footstep_mode": mode}})
    planner = pl.RunningPlanner(make_planner_params(cfg.planner, cfg.sim.dt_s))
    state = pl.PlannerInput()
    state.com_pos = np.array(cfg.sim.x_ini_m)
    state.com_vel = np.array(cfg.sim.v_ini_mps)
    state.com_acc = np.zeros(3)
    state.foot_pos = np.array([cfg.sim.foot_left_m, cfg.sim.foot_right_m])
    planner.reset(0.0, state, pl.Foot.LEFT)
    update_ns = np.empty(ticks)
    empty_ns = np.empty(ticks)
    clock = time.perf_counter_ns
    for k in range(ticks):
        t = k * cfg.sim.dt_s
        t0 = clock()
        planner.update(t, state)
        t1 = clock()
        out = planner.output
        t2 = clock()
        update_ns[k] = t1 - t0
        empty_ns[k] = t2 - t1
        state.com_pos, state.com_vel, state.com_acc = out.com_pos, out.com_vel, out.com_acc
        state.foot_pos = out.foot_pos
    return {"update": _stats(update_ns), "binding_call_without_work": _stats(empty_ns)}


def planner(out: str | Path, quick: bool = False) -> dict[str, Any]:
    """Time update() of the analytic and the optimal planner (n = 5) along a 6 s point-mass run."""
    ticks = 1000 if quick else 6000
    results: dict[str, Any] = {"machine": cpu_name(), "ticks_per_mode": ticks, "n_preview": 5,
                               "command": "runsim bench planner" + (" --quick" if quick else "")}
    for mode in ("analytic", "optimal"):
        results[mode] = _time_mode(mode, ticks)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_planner.json").write_text(json.dumps(results, indent=2) + "\n")
    lines = ["| planner | update median [us] | p99 [us] | IQR [us] | empty binding call median [us] |",
             "|---|---|---|---|---|"]
    for mode in ("analytic", "optimal"):
        u, e = results[mode]["update"], results[mode]["binding_call_without_work"]
        lines.append(f"| {mode} | {u['median_us']:.2f} | {u['p99_us']:.2f} | {u['p25_us']:.2f}-{u['p75_us']:.2f} "
                     f"| {e['median_us']:.2f} |")
    table = "\n".join(lines)
    (out / "bench_planner.md").write_text(f"Machine: {results['machine']}\n\n{table}\n")
    print(table)
    print(f"(machine: {results['machine']}; written to {out})")
    return results


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="bench_planner", description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer ticks (smoke test)")
    ap.add_argument("--out", type=Path, default=Path("runs/bench-planner"))
    args = ap.parse_args(argv)
    planner(args.out, quick=args.quick)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
