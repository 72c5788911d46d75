"""Benchmark of the whole-body controller tick and of the 1 kHz closed loop (MuJoCo + WBC).

Run:  python3 benchmarks/python/bench_wbc.py [--ticks 3000]
Prints median / p10 / p90 / p99 in microseconds of: mj_step alone, gathering the dynamics
(DynamicsGatherer.gather), the QP tick (WholeBodyController.update), the controller tick
(gather + CoM velocity + update), the closed-loop tick (mj_step1 + controller tick + mj_step2),
and the real-time factor of the logged 10 s stand (run_stand, with all logging).
Standing robot, robot's own torque limits, 1 ms step, 1 substep. Wall-clock numbers are noisy
on a shared machine: compare runs made back to back on the same machine only.
"""

from __future__ import annotations

import argparse
import platform
import subprocess
import time

import numpy as np


def stats(ns: np.ndarray) -> str:
    us = ns / 1e3
    p = np.percentile(us, [50, 10, 90, 99])
    return f"median {p[0]:7.1f} us   p10 {p[1]:7.1f}   p90 {p[2]:7.1f}   p99 {p[3]:7.1f}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ticks", type=int, default=3000)
    n = ap.parse_args().ticks
    import mujoco

    from runsim.sim import wbc_sim
    from runsim.config.wbc import StandConfig

    cfg = StandConfig()
    loop = wbc_sim.ClosedLoop(cfg.wbc, cfg.sim)
    for _ in range(500):  # settle
        loop.tick()
    m, d, g, c = loop.m, loop.d, loop.gather, loop.ctrl
    args = g.update_args()
    clock = time.perf_counter_ns
    res = {k: np.zeros(n) for k in ("step", "gather", "update", "ctrl", "loop")}
    for i in range(n):
        t0 = clock()
        mujoco.mj_step(m, d)
        res["step"][i] = clock() - t0
    for i in range(n):
        mujoco.mj_step1(m, d)
        t0 = clock()
        g.gather()
        t1 = clock()
        c.update(*args)
        t2 = clock()
        res["gather"][i] = t1 - t0
        res["update"][i] = t2 - t1
        d.ctrl[:] = c.tau
        mujoco.mj_step2(m, d)
    for i in range(n):
        mujoco.mj_step1(m, d)
        t0 = clock()
        g.gather()
        g.update_com_velocity()
        c.update(*args)
        res["ctrl"][i] = clock() - t0
        d.ctrl[:] = c.tau
        mujoco.mj_step2(m, d)
    for i in range(n):
        t0 = clock()
        loop.tick()
        res["loop"][i] = clock() - t0
    cpu = subprocess.run("lscpu | grep 'Model name'", shell=True, capture_output=True, text=True).stdout.strip()
    print(f"machine: {cpu} ({platform.python_implementation()} {platform.python_version()}, mujoco {mujoco.__version__})")
    print(f"QP size: n = {c.nu}, n_in = {c.n_in}, bounds = {c.nu}; QP iterations last tick = {c.qp_iterations}")
    print(f"mj_step (1 ms)                      {stats(res['step'])}")
    print(f"gather dynamics                     {stats(res['gather'])}")
    print(f"WBC update (QP build + solve)       {stats(res['update'])}")
    print(f"controller tick (gather + update)   {stats(res['ctrl'])}")
    print(f"closed-loop tick (step + ctrl)      {stats(res['loop'])}   -> {1e6 / np.median(res['loop'] / 1e3) / 1e3:.1f}x real time")
    r = wbc_sim.run_stand(StandConfig(duration_s=10.0))
    print(f"run_stand 10 s with full logging: wall {r.wall_s:.2f} s -> {r.metrics['real_time_factor']:.1f}x real time")


if __name__ == "__main__":
    main()
