"""The closed running loop against a bare MuJoCo step of the same model, in one process and minute.

Run:  .venv/bin/python benchmarks/python/bench_closed_loop.py [--reps 5] [--seconds 3] [--out DIR]
      (or ``runsim bench closed_loop``)

Each repetition, interleaved so that both see the same machine load:
  * bare:     ``mujoco.mj_step(m, d, nstep=N)`` from the standing start (MuJoCo's own C loop, no
              controller, no Python per step): the cost of the physics alone;
  * running:  the C++ closed loop (runsim._core.mujoco.ClosedLoop, planner + contact switch + swing
              references + WBC + MuJoCo + the full per-tick log) run from Python in chunks of
              ``CHUNK_TICKS``, N ticks of running from a standstill at 0.5 m/s (configs/mujoco_run.toml);
  * walking:  the same C++ closed loop walking from a standstill at 0.4 m/s (configs/mujoco_walk.toml:
              the DCM walking planner behind the same controller step), N ticks;
  * standing: the same C++ closed loop around the balance controller (runsim._core.mujoco.
              ClosedLoop.balance: the `runsim mujoco stand` job, CoM PD law + WBC + MuJoCo + the full
              per-tick log; runsim.sim.wbc_sim.build_balance_loop), N ticks standing still.
It prints the median and spread of the per-tick cost of each, the ratios running / bare,
walking / bare and standing / bare (per repetition, then their median), the split of the running tick (physics,
gather, planner, WBC, log; from the loop's own timers) and the machine's load.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics as st
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the scripts' shared helpers (also under `runsim bench`)
from machine import cpu_name  # noqa: E402




def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="bench_closed_loop", description=__doc__.splitlines()[0])
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--seconds", type=float, default=3.0, help="simulated seconds per run")
    ap.add_argument("--quick", action="store_true", help="2 repetitions of 1 s")
    ap.add_argument("--out", type=Path, default=Path("runs/bench-closed-loop"))
    args = ap.parse_args(argv)
    if args.quick:
        args.reps, args.seconds = 2, 1.0
    import mujoco

    from runsim._core import mujoco as cmj
    from runsim.config.base import load_config
    from runsim.config.wbc import StandConfig
    from runsim.sim import mujoco_run, wbc_sim

    cfg_path = Path(mujoco_run.__file__).resolve().parents[1] / "configs" / "mujoco_run.toml"
    cfg = load_config(mujoco_run.MujocoRunConfig, cfg_path, [f"duration_s={args.seconds}"])
    walk_cfg = load_config(mujoco_run.MujocoRunConfig, cfg_path.with_name("mujoco_walk.toml"), [f"duration_s={args.seconds}"])
    n = int(round(args.seconds / cfg.sim.control_dt_s))
    rows: list[dict[str, float]] = []
    split = {"physics_ns": 0, "gather_ns": 0, "planner_ns": 0, "wbc_ns": 0, "log_ns": 0}
    split_stand = {"physics_ns": 0, "gather_ns": 0, "wbc_ns": 0, "log_ns": 0}
    load0 = os.getloadavg()
    for rep in range(args.reps):
        m, d = mujoco_run.initial_state(cfg)
        t0 = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n)
        bare = (time.perf_counter() - t0) / n

        def closed_loop(c: object, build: object = mujoco_run.build_loop) -> tuple[float, object]:
            loop, _, _ = build(c, n)
            t0 = time.perf_counter()
            while loop.ticks < n and loop.status == cmj.LoopStatus.RUNNING:
                loop.run(min(mujoco_run.CHUNK_TICKS, n - loop.ticks))
            tick = (time.perf_counter() - t0) / max(loop.ticks, 1)
            if loop.ticks < n:
                raise SystemExit(f"bench_closed_loop: the run stopped at tick {loop.ticks}: {loop.status}")
            return tick, loop

        run, loop = closed_loop(cfg)
        for k, v in loop.timing().items():
            if k in split:
                split[k] += v
        walk, _ = closed_loop(walk_cfg)

        stand_tick, sloop = closed_loop(StandConfig(duration_s=args.seconds, push_duration_s=0.0),
                                        build=wbc_sim.build_balance_loop)
        for k, v in sloop.timing().items():
            if k in split_stand:
                split_stand[k] += v
        rows.append({"bare_us": 1e6 * bare, "running_us": 1e6 * run, "walking_us": 1e6 * walk,
                     "standing_us": 1e6 * stand_tick, "running_ratio": run / bare, "walking_ratio": walk / bare,
                     "standing_ratio": stand_tick / bare})
        print(f"rep {rep}: bare {1e6 * bare:6.1f} us  running {1e6 * run:6.1f} us ({run / bare:.2f}x)  "
              f"walking {1e6 * walk:6.1f} us ({walk / bare:.2f}x)  "
              f"standing {1e6 * stand_tick:6.1f} us ({stand_tick / bare:.2f}x)", flush=True)
    load1 = os.getloadavg()
    total = sum(split.values())

    def s(key: str) -> str:
        v = [r[key] for r in rows]
        return f"{st.median(v):.2f} (min {min(v):.2f}, max {max(v):.2f})"

    md = [
        f"Machine: {cpu_name()}, {os.cpu_count()} cores; load average {load0[0]:.2f} before, {load1[0]:.2f} after; "
        f"{args.reps} interleaved repetitions of {args.seconds:g} s ({n} ticks) each.",
        "",
        "| what | per tick, us: median (min, max) | ratio to bare mj_step: median (min, max) |",
        "|---|---|---|",
        f"| bare `mj_step` (same model, standing start) | {s('bare_us')} | 1 |",
        f"| running: C++ closed loop with its full log | {s('running_us')} | {s('running_ratio')} |",
        f"| walking: the same loop, DCM walking at 0.4 m/s | {s('walking_us')} | {s('walking_ratio')} |",
        f"| standing: the same loop, balance controller (`runsim mujoco stand`) | {s('standing_us')} | {s('standing_ratio')} |",
        "",
        "Split of the running tick (the loop's own steady_clock timers, all repetitions): "
        + ", ".join(f"{k[:-3]} {100 * v / total:.0f} %" for k, v in split.items()) + ".",
        "Split of the standing tick: "
        + ", ".join(f"{k[:-3]} {100 * v / sum(split_stand.values()):.0f} %" for k, v in split_stand.items()) + ".",
    ]
    text = "\n".join(md)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "bench_closed_loop.md").write_text(text + "\n")
    (args.out / "bench_closed_loop.json").write_text(json.dumps({"rows": rows, "split_ns": split, "split_stand_ns": split_stand, "ticks": n,
                                                                 "load": [load0, load1]}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
