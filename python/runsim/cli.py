"""The ``runsim`` command line: one console script, one subcommand per job.

    runsim pointmass [--config F] [--out DIR] [--set KEY=VALUE ...]
    runsim experiment NAME [--out DIR] [--quick]      (runsim experiment --list)
    runsim mujoco stand|run ...                        (whole-body runs in MuJoCo)
    runsim bench qp|planner [--quick] [--out DIR]
    runsim plot LOG [--out DIR]

Configuration errors print one line naming the key and exit with status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any, Callable, Sequence

from runsim.config.base import ConfigError

__all__ = ["main"]

EXIT_OK = 0
EXIT_DIVERGED = 1
EXIT_USAGE = 2


def _builtin_config(name: str) -> Path:
    return Path(__file__).resolve().parent / "configs" / name


def _cmd_pointmass(args: argparse.Namespace) -> int:
    from runsim.sim import pointmass
    from runsim.config.base import load_config
    from runsim.config.planner import PointMassConfig
    from runsim.record.log import start_run

    path = args.config if args.config else _builtin_config("pointmass.toml")
    cfg = load_config(PointMassConfig, path, args.set or ())
    run_dir = start_run(cfg.name, args.out, cfg, cfg.sim.seed, {"job": "pointmass", "config": str(path)})
    results = pointmass.run(cfg, run_dir)
    _print_outcome(results, run_dir)
    return EXIT_DIVERGED if results["outcome"] == "diverged" and not args.allow_divergence else EXIT_OK


def _print_outcome(results: dict[str, Any], run_dir: Path) -> None:
    if results["outcome"] == "diverged":
        print(f"{results['name']}: diverged at t = {results['diverged_at_s']:.3f} s after "
              f"{results['steps']} steps: {results['reason']}")
    else:
        conv = "converged" if results.get("converged") else "did not converge"
        print(f"{results['name']}: completed {results['simulated_s']:.2f} s, {results['steps']} steps, {conv}")
    print(f"log, results and plots in {run_dir}")


def _cmd_experiment(args: argparse.Namespace) -> int:
    from runsim.experiments import pointmass as experiments

    if args.list or not args.name:
        for name, (_, doc) in experiments.EXPERIMENTS.items():
            print(f"{name:14s} {doc}")
        return EXIT_OK
    if args.name not in experiments.EXPERIMENTS:
        known = ", ".join(experiments.EXPERIMENTS)
        raise ConfigError(f"experiment {args.name!r}: unknown (known: {known})")
    func, _ = experiments.EXPERIMENTS[args.name]
    return int(func(out=args.out, quick=args.quick))


def _benchmark_script(what: str) -> Path:
    """benchmarks/python/bench_<what>.py of the source checkout (benchmarks are not installed).

    Looked up under $RUNSIM_REPO, the current folder and its parents, then the package's own
    checkout (an editable install)."""
    import os

    name = Path("benchmarks") / "python" / f"bench_{what}.py"
    roots = [Path(os.environ["RUNSIM_REPO"])] if os.environ.get("RUNSIM_REPO") else []
    cwd = Path.cwd().resolve()
    roots += [cwd, *cwd.parents, *Path(__file__).resolve().parents]
    for root in roots:
        if (root / name).is_file():
            return root / name
    raise ConfigError(f"bench {what}: {name} not found; benchmarks live in the source checkout, not the installed "
                      "package: run from the repository or set RUNSIM_REPO")


def _cmd_bench(args: argparse.Namespace) -> int:
    import importlib.util

    path = _benchmark_script(args.what)
    spec = importlib.util.spec_from_file_location(f"runsim_bench_{args.what}", path)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    argv = (["--quick"] if args.quick else []) + (["--out", str(args.out)] if args.out else [])
    return int(mod.main(argv) or 0)


def _cmd_plot(args: argparse.Namespace) -> int:
    from runsim.plots import pointmass as plots

    log = Path(args.log)
    if not log.is_file():
        raise ConfigError(f"{log}: no such log file")
    out = Path(args.out) if args.out else log.parent / "plots"
    for p in plots.plot_pointmass(log, out, title=log.parent.name):
        print(p)
    return EXIT_OK


def _cmd_mujoco(args: argparse.Namespace) -> int:
    from runsim import cli_mujoco as wbc_cli

    return int(wbc_cli.main(args))


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="runsim", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("pointmass", help="point-mass run with ideal tracking (thesis ch. 5)",
                       description="Run the planner on a point mass with ideal tracking; write log, results, plots.")
    p.add_argument("--config", type=Path, help="TOML config (default: the built-in configs/pointmass.toml)")
    p.add_argument("--out", type=Path, help="run folder (default: runs/<date>-<name>)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a config value, e.g. --set planner.n_preview=4 (repeatable)")
    p.add_argument("--allow-divergence", action="store_true", help="exit 0 even when the run diverges")
    p.set_defaults(func=_cmd_pointmass)

    p = sub.add_parser("experiment", help="a named experiment of the thesis (runsim experiment --list)")
    p.add_argument("name", nargs="?", help="experiment name")
    p.add_argument("--list", action="store_true", help="list the experiments")
    p.add_argument("--out", type=Path, help="output folder (default: runs/<date>-experiment-<name>)")
    p.add_argument("--quick", action="store_true", help="short runs (smoke test)")
    p.set_defaults(func=_cmd_experiment)

    p = sub.add_parser("bench", help="benchmarks (results go to BENCHMARKS.md by hand)")
    p.add_argument("what", choices=("qp", "planner"))
    p.add_argument("--quick", action="store_true")
    p.add_argument("--out", type=Path)
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("plot", help="redraw the figures of a point-mass log")
    p.add_argument("log", help="path to log.npz")
    p.add_argument("--out", type=Path)
    p.set_defaults(func=_cmd_plot)

    p = sub.add_parser("mujoco", help="whole-body runs of the Kangaroo-like biped in MuJoCo")
    p.add_argument("job", help="stand | push | swing | run")
    p.add_argument("--config", type=Path)
    p.add_argument("--out", type=Path)
    p.add_argument("--duration", type=float)
    p.add_argument("--speed", type=float)
    p.add_argument("--video", action="store_true", help="render an MP4 off-screen")
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.set_defaults(func=_cmd_mujoco)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except ConfigError as exc:
        print(f"runsim: error: {exc}", file=sys.stderr)
        return EXIT_USAGE


if __name__ == "__main__":
    sys.exit(main())
