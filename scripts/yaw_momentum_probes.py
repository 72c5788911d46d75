"""On/off probes of the WBC's vertical angular-momentum task (docs/mujoco_run.md, "Vertical angular
momentum"): one top-speed trial (runsim.experiments.robot.speed_trial: ramp at 0.25 m/s^2 from a
standstill, hold 10 s, robot limits) or the four single pushes (push_trial: 0.2 s, mid left stance at
3.155 s, 0.5 m/s, recovered = no fall for 10 s after) with wbc.w_yaw_momentum set; one JSON line each.

  .venv/bin/python scripts/yaw_momentum_probes.py speed 2.5 --w 1000
  .venv/bin/python scripts/yaw_momentum_probes.py push --w 1000
"""

from __future__ import annotations

import argparse
import json

import runsim.experiments.robot as R


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("kind", choices=("speed", "push"))
    ap.add_argument("speed_mps", nargs="?", type=float, default=2.5)
    ap.add_argument("--w", type=float, default=0.0, help="wbc.w_yaw_momentum")
    ap.add_argument("--kd", type=float, default=None, help="wbc.kd_yaw_momentum (default: the field's)")
    a = ap.parse_args()
    ov = {"wbc.w_yaw_momentum": a.w} | ({} if a.kd is None else {"wbc.kd_yaw_momentum": a.kd})
    if a.kind == "speed":
        base = R._base_config
        R._base_config = lambda o: base({**o, **ov})  # speed_trial takes no overrides of its own
        r = R.speed_trial({"speed_mps": a.speed_mps, "limits": "robot", "acc_mps2": R.TOP_SPEED_ACC_MPS2,
                           "hold_s": R.TOP_SPEED_HOLD_S}, 0)
        keys = ("speed_mps", "fell", "fell_at_s", "reason", "held", "mean_speed_hold_mps", "max_abs_yaw_deg",
                "max_abs_yaw_rate_dps", "max_torso_tilt_deg", "saturated_last_0.5s")
        print(json.dumps({**ov, **{k: r[k] for k in keys}}))
        return
    for angle, j in ((0, 55.0), (0, 60.0), (90, 15.0), (90, 20.0)):
        c = {"angle_deg": angle, "duration_s": 0.2, "cop_adaptation": True, "impulse_ns": j, "window_s": 10.0,
             "require_converged": False, "push_after_s": 3.0, "nocop_switch_s": 2.0, "overrides": ov}
        r = R.push_trial(c, 0)
        print(json.dumps({**ov, "angle_deg": angle, "impulse_ns": j, "fell": r["fell"], "fell_at_s": r["fell_at_s"],
                          "recovered": r["recovered"]}), flush=True)


if __name__ == "__main__":
    main()
