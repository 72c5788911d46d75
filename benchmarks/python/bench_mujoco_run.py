"""Closed-loop running tick (planner + WBC + MuJoCo, runsim.mujoco_run): bare RunLoop.tick vs simulate() with the full log; 5 interleaved repetitions of 2 s from a standstill, robot limits. Run: python3 benchmarks/python/bench_mujoco_run.py"""
import time, numpy as np, statistics as st
from runsim.sim.mujoco_run import MujocoRunConfig, RunLoop, simulate
cfg = MujocoRunConfig(duration_s=2.0)
bare, logged = [], []
for rep in range(5):
    loop = RunLoop(cfg); P = np.zeros((2000, loop.prow_size))
    t0 = time.perf_counter()
    for k in range(2000): loop.tick(P[k])
    bare.append(2.0 / (time.perf_counter() - t0))
    o = simulate(cfg, record_frames=False)
    logged.append(2.0 / o.wall_s)
for name, v in (("bare tick", bare), ("simulate (with log)", logged)):
    print(f"{name}: real-time factor median {st.median(v):.2f}x, min {min(v):.2f}, max {max(v):.2f}; "
          f"per tick median {1e6 / (1000 * st.median(v)):.0f} us")
