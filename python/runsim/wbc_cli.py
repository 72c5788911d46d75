"""``runsim mujoco JOB``: whole-body runs of the Kangaroo-like biped in MuJoCo.

Jobs:
    stand   balance for --duration seconds (default 10 s)
    push    stand and take a push on the torso (default 50 N for 0.2 s at t = 3 s)
    swing   stand on the left foot, the right foot tracks a 5th-order swing trajectory

Each run writes its folder (``--out``, default ``runs/<date>-mujoco-<job>``) with
``config.resolved.toml``, ``meta.json``, ``log.npz``, ``metrics.json``, ``plots/`` and, with
``--video``, ``video/<job>.mp4`` rendered off-screen.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .config import ConfigError, apply_overrides, dump_toml, from_dict

__all__ = ["main", "JOBS"]

JOBS = ("stand", "push", "swing")


def _load(cls: type, path: Path | None, overrides: list[str]) -> Any:
    import tomllib

    data: dict[str, Any] = {}
    if path is not None:
        try:
            data = tomllib.loads(Path(path).read_text())
        except FileNotFoundError:
            raise ConfigError(f"{path}: config file not found") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: not valid TOML ({exc})") from None
    apply_overrides(data, overrides)
    return data


def main(args: argparse.Namespace) -> int:
    """Dispatch a ``runsim mujoco`` job; returns the exit status."""
    from .record import make_run_dir, write_meta
    from .video import select_gl_backend

    if args.job not in JOBS:
        raise ConfigError(f"mujoco job {args.job!r}: unknown (known: {', '.join(JOBS)})")
    # before mujoco is imported anywhere: choose the off-screen GL backend
    select_gl_backend()
    from . import wbc_sim
    from .wbc_config import StandConfig, SwingConfig

    data = _load(StandConfig if args.job != "swing" else SwingConfig, args.config, list(args.set or ()))
    if args.duration is not None:
        if args.job == "swing":
            raise ConfigError("--duration: the swing job's length follows from its phase times")
        data["duration_s"] = args.duration
    if args.speed is not None:
        raise ConfigError(f"--speed: not used by the {args.job} job")
    if args.job == "push":
        data.setdefault("push_duration_s", 0.2)
    cfg = from_dict(SwingConfig if args.job == "swing" else StandConfig, data)
    run_dir = make_run_dir(f"mujoco-{args.job}", args.out)
    dump_toml(cfg, run_dir / "config.resolved.toml")
    write_meta(run_dir, 0, {"job": f"mujoco {args.job}", "torque_limits": cfg.wbc.torque_limits})
    run = wbc_sim.swing_main if args.job == "swing" else wbc_sim.stand_main
    result = run(run_dir, cfg, video=bool(args.video))
    metrics = result["metrics"]
    print(json.dumps({k: v for k, v in metrics.items() if not isinstance(v, (list, dict))}, indent=2))
    print(f"log, metrics and plots in {run_dir}" + (f"; video {result['video']}" if "video" in result else ""))
    return 1 if metrics.get("fell_at_s", -1.0) >= 0 else 0
