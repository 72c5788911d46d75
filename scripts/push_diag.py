#!/usr/bin/env python
"""Push diagnosis (issue 12): one push trial as `push_trial` runs it (0.5 m/s, robot limits, mid left
stance at 3.155 s, 10 s window), simulated with its whole log, and what saturates after the push:
actuators at >= 98 % of their limit (first and last tick), the touch-downs (landed foot against the
planner's target, CoM state, torso pitch), and every 50 ms the torso pitch, the CoM, the total normal
force and the friction use sum|f_xy| / sum f_z of the WBC's corner forces against the QP pyramid's
coefficient. Run-config overrides as key=value (JSON values), as scripts/push_probe.py.

usage: .venv/bin/python scripts/push_diag.py ANGLE_DEG DURATION_S IMPULSE_NS [key=value ...] [--npz PATH]"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from runsim.config.wbc import pyramid_mu
from runsim.experiments.robot import _base_config, push_overrides, push_start_s
from runsim.sim.mujoco_run import simulate


def torso_pitch_deg(quat_wxyz: np.ndarray) -> np.ndarray:
    w, x, y, z = quat_wxyz.T
    return np.degrees(np.arcsin(np.clip(2.0 * (w * y - z * x), -1.0, 1.0)))


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("angle_deg", type=float)
    ap.add_argument("duration_s", type=float)
    ap.add_argument("impulse_ns", type=float)
    ap.add_argument("overrides", nargs="*")
    ap.add_argument("--after", type=float, default=2.5, help="seconds after the push start to report (default 2.5)")
    ap.add_argument("--npz", default="", help="also save the log's channels here")
    ns = ap.parse_args()
    ov = {k: json.loads(v) for k, v in (s.split("=", 1) for s in ns.overrides)}
    c = {"angle_deg": ns.angle_deg, "duration_s": ns.duration_s, "cop_adaptation": True, "impulse_ns": ns.impulse_ns,
         "window_s": 10.0, "require_converged": True, "push_after_s": 3.0, "nocop_switch_s": 2.0, "overrides": ov}
    cfg = _base_config(push_overrides(c))
    out = simulate(cfg, record_frames=False)
    D = {k: v[:out.log.rows] for k, v in out.log.data.items()}
    t = D["t"][:, 0]
    dt = float(t[1] - t[0])
    t0 = push_start_s(cfg)
    t1 = min(out.fell_at_s if out.fell else np.inf, t0 + ns.after)
    m = (t >= t0) & (t <= t1)
    idx = np.where(m)[0]
    pitch = torso_pitch_deg(D["qpos"][:, 3:7])
    lim = np.asarray(out.tau_max)
    joints = out.log.labels["torques"]  # the actuators' names (mujoco_run.run_channels)
    hp_l, hp_r, ll_l, ll_r = (joints.index(j) for j in ("hip_pitch_l", "hip_pitch_r", "leg_length_l", "leg_length_r"))
    tau = D["torques"]
    n = cfg.planner.n_preview
    print(f"{ns.angle_deg:g} deg, {ns.duration_s:g} s, {ns.impulse_ns:g} N s ({cfg.push.force_n:.0f} N from {t0:.3f} s): "
          f"fell={out.fell} at {out.fell_at_s} ({out.reason}); torso pitch max {pitch[m].max():.1f} deg at "
          f"{t[m][pitch[m].argmax()]:.3f} s, min {pitch[m].min():.1f} deg at {t[m][pitch[m].argmin()]:.3f} s")
    sat = np.abs(tau[m]) >= 0.98 * lim
    for i in sorted(np.where(sat.any(0))[0], key=lambda i: t[m][sat[:, i]][0]):
        ts = t[m][sat[:, i]]
        print(f"  at its limit: {joints[i]:14s} {lim[i]:6.0f}: {sat[:, i].sum():4d} ticks, {ts[0]:.3f}-{ts[-1]:.3f} s")
    fc = D["foot_contact_actual"] > 0.5
    last_off = [-1.0, -1.0]
    for k in idx[1:]:
        for f in range(2):
            if fc[k, f] and not fc[k - 1, f] and t[k] - last_off[f] > 0.03:
                com, fp = D["com_pos"][k], D["foot_pos"][k, 3 * f:3 * f + 3]
                tx, ty = D["footstep_target"][k - 5, 0], D["footstep_target"][k - 5, n]
                print(f"  touch-down {'LR'[f]} {t[k]:.3f} s: foot ({fp[0]:.3f}, {fp[1]:.3f}), planner target "
                      f"({tx:.3f}, {ty:.3f}), CoM x {com[0]:.3f} z {com[2]:.3f} m, v ({D['com_vel'][k, 0]:.2f}, "
                      f"{D['com_vel'][k, 2]:.2f}) m/s, pitch {pitch[k]:.1f} deg")
            if not fc[k, f] and fc[k - 1, f]:
                last_off[f] = t[k]
    cf = D["contact_forces"].reshape(len(t), 8, 3)
    mu = pyramid_mu(cfg)
    print(f"  every 50 ms (friction use against the pyramid's {mu:.2f}):")
    for k in idx[::max(1, int(round(0.05 / dt)))]:
        fz = cf[k, :, 2].sum()
        use = np.hypot(cf[k, :, 0], cf[k, :, 1]).sum() / fz if fz > 1.0 else 0.0
        print(f"    {t[k]:.3f} s pitch {pitch[k]:6.1f} deg  CoM vx {D['com_vel'][k, 0]:5.2f} m/s z {D['com_pos'][k, 2]:.3f} m"
              f"  sum f_z {fz:5.0f} N  friction use {use:.2f}  hip pitch l/r {tau[k, hp_l]:6.1f} {tau[k, hp_r]:6.1f}"
              f"  leg length l/r {tau[k, ll_l]:6.0f} {tau[k, ll_r]:6.0f}")
    if ns.npz:
        np.savez(ns.npz, tau_max=lim, **D)
    return 0


if __name__ == "__main__":
    sys.exit(main())
