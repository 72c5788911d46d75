"""``runsim mujoco JOB``: whole-body runs of the Kangaroo-like biped in MuJoCo.

Jobs:
    stand   balance for --duration seconds (default 10 s)
    push    stand and take a push on the torso (default 50 N for 0.2 s at t = 3 s)
    swing   stand on the left foot, the right foot tracks a 5th-order swing trajectory
    run     run from a standstill at --speed m/s for --duration s (thesis ch. 7; runsim.mujoco_run):
            log.npz, results.json/.md, plots/ (Figs. 7.3-7.6) and, with --video, video/run.mp4;
            --view opens mujoco.viewer where a display exists (RUNSIM_VIEW=1)
    walk        DCM walking from a standstill at 0.4 m/s (config mujoco_walk; --speed sets it)
    transition  walk to run: walk to 0.4 m/s, hand over at a left stance, run up to 1.0 m/s
                (thesis Fig. 7.10; config mujoco_walk_run)
    stop        run to walk to stop: run at 1.0 m/s, slow down, walk, stand (config mujoco_run_stop)
    hop         hopping (thesis 4.3) from a standstill at 0.3 m/s (config mujoco_hop; --speed sets it;
                results.json "hopping": both feet's landing and take-off spreads)
            The gait jobs are the run job with a [schedule] (docs/gaits.md); their plots add
            robot_snapshots.png (a time series of snapshots, Fig. 7.10)

Each run writes its folder (``--out``, default a fresh ``runs/<date>-mujoco-<job>``) with
``config.resolved.toml``, ``meta.json``, ``log.npz`` (with its schema: ``runsim plot`` draws
it), ``results.json``, ``results.md``, ``plots/`` and, with ``--video``, ``video/<job>.mp4``
rendered off-screen in a second process (runsim.record.video).
"""

from __future__ import annotations

import argparse
import json

from runsim.config.base import ConfigError, from_dict, read_config_data
from runsim.record.interrupt import INTERRUPTED

__all__ = ["main", "JOBS"]

#: The gait jobs: the run job with a built-in config whose [schedule] walks, hands over or stops.
GAIT_JOBS = {"walk": "mujoco_walk", "transition": "mujoco_walk_run", "stop": "mujoco_run_stop",
             "hop": "mujoco_hop"}
JOBS = ("stand", "push", "swing", "run", *GAIT_JOBS)


def main(args: argparse.Namespace) -> int:
    """Dispatch a ``runsim mujoco`` job; returns the exit status."""
    from runsim.cli import claim_out
    from runsim.config.check import preflight
    from runsim.record.log import start_run
    from runsim.record.video import select_gl_backend

    if args.job not in JOBS:
        raise ConfigError(f"mujoco job {args.job!r}: unknown (known: {', '.join(JOBS)})")
    # before mujoco is imported anywhere: choose the off-screen GL backend
    select_gl_backend()
    if args.job == "run" or args.job in GAIT_JOBS:
        return _run_job(args)
    from runsim.sim import wbc_sim
    from runsim.config.wbc import StandConfig, SwingConfig

    data = read_config_data(args.config, list(args.set or ()))
    if args.duration is not None:
        if args.job == "swing":
            raise ConfigError("--duration: the swing job's length follows from its phase times")
        data["duration_s"] = args.duration
    if args.speed is not None:
        raise ConfigError(f"--speed: not used by the {args.job} job")
    if args.job == "push":
        data.setdefault("push_duration_s", 0.2)
    cfg = from_dict(SwingConfig if args.job == "swing" else StandConfig, data)
    preflight(cfg)
    run_dir = start_run(f"mujoco-{args.job}", claim_out(args, f"mujoco-{args.job}"), cfg, 0,
                        {"job": f"mujoco {args.job}", "torque_limits": cfg.wbc.torque_limits})
    if args.job == "swing":
        result = wbc_sim.swing_main(run_dir, cfg, video=bool(args.video))
    else:
        result = wbc_sim.stand_main(run_dir, cfg, video=bool(args.video), name=args.job)
    r = result["results"]
    if r["outcome"] == INTERRUPTED:
        return 0  # runsim.cli.main prints the one line and exits 130 / 143
    print(json.dumps({k: v for k, v in r.items() if not isinstance(v, (list, dict))}, indent=2))
    print(f"log, results and plots in {run_dir}" + (f"; video {result['video']}" if "video" in result else ""))
    return 1 if r["outcome"] == "fell" else 0


def _run_job(args: argparse.Namespace) -> int:
    """``runsim mujoco run``: closed-loop running from a standstill (runsim.mujoco_run)."""
    import os

    from runsim.cli import claim_out
    from runsim.config.check import preflight
    from runsim.sim import mujoco_run
    from runsim.record.log import start_run

    config = args.config if args.config is not None else GAIT_JOBS.get(args.job)
    data = read_config_data(config, list(args.set or ()))
    if args.duration is not None:
        data["duration_s"] = args.duration
    segments = data.get("schedule", {}).get("segments", [])
    if args.job == "hop" and not (segments and all(isinstance(g, dict) and g.get("gait") == "hopping"
                                                   for g in segments)):
        raise ConfigError("mujoco hop: the config needs a [schedule] whose segments are all hopping (see mujoco_hop)")
    if args.speed is not None:
        if args.job in ("walk", "hop") and len(segments) == 1:
            segments[0]["v_mps"] = [float(args.speed), 0.0, 0.0]
        elif segments:
            raise ConfigError(f"--speed: the {args.job} job's speeds are its config's [schedule] segments")
        else:
            planner = data.setdefault("planner", {})
            planner["v_ref_mps"] = [float(args.speed), 0.0, 0.0]
    cfg = from_dict(mujoco_run.MujocoRunConfig, data)
    preflight(cfg)
    run_dir = start_run(cfg.name, claim_out(args, cfg.name), cfg, 0,
                        {"job": f"mujoco {args.job}", "torque_limits": cfg.wbc.torque_limits})
    result = mujoco_run.run_main(run_dir, cfg, video=bool(args.video))
    r = result["results"]
    if r["outcome"] == INTERRUPTED:
        return 0  # runsim.cli.main prints the one line and exits 130 / 143
    keys = ("outcome", "reason", "simulated_s", "torque_limits", "steps", "converged", "time_to_converge_s",
            "mean_speed_x_mps", "mean_td_height_error_mm", "placement_error_max_mm", "max_torque_ratio",
            "max_friction_ratio", "real_time_factor")
    print(json.dumps({k: r.get(k) for k in keys}, indent=2))
    if cfg.schedule.segments:
        g = r["gaits"]
        for seg in g["segments"]:
            print(f"{seg['gait']:>8}: {seg['t_start_s']:6.2f} - {seg['t_end_s']:6.2f} s, mean speed "
                  f"{seg['mean_speed_x_mps']:.2f} m/s" if seg["mean_speed_x_mps"] is not None else f"{seg['gait']:>8}")
        for sw in g["switches"]:
            print(f"hand-over {sw['from']} -> {sw['to']} at {sw['t_s']:.3f} s: CoM reference jump "
                  f"{sw['com_ref_position_jump_mm']:.3f} mm, {sw['com_ref_velocity_jump_mps']:.4f} m/s")
        print(f"standing at the end: {g['standing_at_end']} (speed {g['final_speed_mps']:.4f} m/s)")
    if r.get("hopping"):
        h = r["hopping"]
        print(f"hops: {h['hops']}; both feet land within {h['landing_spread_max_ms']} ms and lift off within "
              f"{h['takeoff_spread_max_ms']} ms of each other")
    print(f"log, results and plots in {run_dir}" + (f"; video {result['video']}" if "video" in result else ""))
    if os.environ.get("RUNSIM_VIEW") == "1":
        mujoco_run.view(run_dir / "log.npz", cfg)
    return 1 if r["fell"] else 0
