"""The ``runsim`` command line: one console script, one subcommand per job.

    runsim pointmass [--config F|NAME] [--out DIR] [--force] [--set KEY=VALUE ...]
    runsim experiment NAME [--out DIR] [--force|--resume] [--quick]   (runsim experiment --list)
    runsim mujoco stand|push|swing|run|walk|transition|stop|hop [--config F|NAME] [--video] ... (whole-body runs in MuJoCo)
    runsim config list | show NAME                                     (the built-in configs)
    runsim sweep SWEEP.toml [--out DIR] [--workers N | --scheduler ADDR]  (grid/random designs on dask)
    runsim bench qp|planner|closed_loop [--quick] [--out DIR]
    runsim plot LOG|RUN_DIR [--out DIR]

Every job writes one run folder (default: a fresh runs/<date>-<name>; an existing non-empty
--out is refused unless --force clears it). Long jobs show a progress bar on stderr (-q: none).

Exit status: 0 done; 1 the run diverged or the robot fell; 2 a user error (one line naming the
problem: a config key, a file, a folder); 70 an internal error (a bug: traceback shown);
130 / 143 stopped by SIGINT (Ctrl-C) / SIGTERM, with the log and partial results saved.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from pathlib import Path
from typing import Any, Callable, Sequence

from runsim.config.base import ConfigError

__all__ = ["main"]

EXIT_OK = 0
EXIT_DIVERGED = 1
EXIT_USAGE = 2
EXIT_BUG = 70  # sysexits.h EX_SOFTWARE

def claim_out(args: argparse.Namespace, name: str, *, resume: bool = False) -> Path:
    """The job's run folder from ``--out``/``--force``/``--resume`` (runsim.record.rundir)."""
    from runsim.record.rundir import claim_run_dir

    return claim_run_dir(args.out, name, force=bool(getattr(args, "force", False)),
                         resume=resume and bool(getattr(args, "resume", False)))


def _cmd_pointmass(args: argparse.Namespace) -> int:
    from runsim.sim import pointmass
    from runsim.config.base import load_config
    from runsim.config.builtin import builtin_path, resolve_config_path
    from runsim.config.check import preflight
    from runsim.config.planner import PointMassConfig
    from runsim.record import progress
    from runsim.record.log import start_run

    path = resolve_config_path(args.config) if args.config else builtin_path("pointmass")
    cfg = load_config(PointMassConfig, path, args.set or ())
    preflight(cfg)
    run_dir = start_run(cfg.name, claim_out(args, cfg.name), cfg, cfg.sim.seed, {"job": "pointmass", "config": str(path)})
    with progress.track(int(round(cfg.sim.duration_s / cfg.sim.dt_s)), cfg.name, unit="s", scale=cfg.sim.dt_s):
        results = pointmass.run(cfg, run_dir)
    _print_outcome(results, run_dir)
    return EXIT_DIVERGED if results["outcome"] == "diverged" and not args.allow_divergence else EXIT_OK


def _print_outcome(results: dict[str, Any], run_dir: Path) -> None:
    if results["outcome"] == "interrupted":
        return  # main() prints the one line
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
    from runsim.sweep.jobs import set_engine_defaults

    set_engine_defaults(n_workers=args.workers, scheduler=args.scheduler, quiet=args.quiet)
    out = claim_out(args, f"experiment-{args.name}", resume=True)
    return experiments.run_experiment(args.name, out, quick=args.quick, resume=bool(args.resume))


def _cmd_sweep(args: argparse.Namespace) -> int:
    from runsim.sweep.jobs import run_sweep_file

    return run_sweep_file(args.sweep, out=args.out, n_workers=args.workers, scheduler=args.scheduler, quiet=args.quiet,
                          timeout_s=args.timeout, retry_failed=args.retry_failed, isolate=not args.no_isolate,
                          force=args.force)


def _engine_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--workers", type=int, metavar="N", help="local dask workers (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="use an existing dask cluster, e.g. tcp://host:8786 (README)")


def _cmd_config(args: argparse.Namespace) -> int:
    from runsim.config.builtin import builtin_path, describe, list_configs

    if args.action == "list":
        for name in list_configs():
            print(f"{name:32s} {describe(name)}")
        return EXIT_OK
    if not args.name:
        raise ConfigError("config show: name a config (runsim config list shows them)")
    path = builtin_path(args.name)
    if path is None:
        raise ConfigError(f"config {args.name!r}: no such built-in config (known: {', '.join(list_configs())})")
    print(f"# {path}")
    sys.stdout.write(path.read_text(encoding="utf-8"))
    return EXIT_OK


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
    from runsim.plots.by_kind import plot_log

    log = Path(args.log)
    if log.is_dir() and (log / "log.npz").is_file():
        log = log / "log.npz"
    out = Path(args.out) if args.out else log.parent / "plots"
    for p in plot_log(log, out, title=log.parent.name):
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
    p.add_argument("--config", help="TOML file or built-in config name (default: pointmass; runsim config list)")
    _out_args(p)
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a config value, e.g. --set planner.n_preview=4 (repeatable)")
    p.add_argument("--allow-divergence", action="store_true", help="exit 0 even when the run diverges")
    p.set_defaults(func=_cmd_pointmass)

    p = sub.add_parser("experiment", help="a named experiment of the thesis (runsim experiment --list)")
    p.add_argument("name", nargs="?", help="experiment name")
    p.add_argument("--list", action="store_true", help="list the experiments")
    _out_args(p, "output folder (default: a fresh runs/<date>-experiment-<name>)")
    p.add_argument("--resume", action="store_true",
                   help="continue in an existing --out: keep the runs that finished, redo the others")
    p.add_argument("--quick", action="store_true", help="short runs (smoke test)")
    _engine_args(p)
    p.set_defaults(func=_cmd_experiment)

    p = sub.add_parser("sweep", help="a grid or random design over any config key, on dask (docs/sweeps.md)",
                       description="Run a sweep file's trials on a dask cluster into a Parquet table; a rerun skips "
                                   "the trials that finished (docs/sweeps.md).")
    p.add_argument("sweep", help="sweep file (TOML: job, config, [grid] or [random])")
    p.add_argument("--out", type=Path, help="sweep folder (default: runs/sweep-<name>; reused to resume)")
    p.add_argument("--force", action="store_true", help="drop the folder's earlier trials first")
    _engine_args(p)
    p.add_argument("--timeout", type=float, metavar="S", help="per-trial timeout in seconds (default: the file's timeout_s)")
    p.add_argument("--retry-failed", action="store_true", help="run again the trials recorded as error/timeout/crashed")
    p.add_argument("--no-isolate", action="store_true", help="run trials in the worker itself (no crash isolation, no timeout)")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("config", help="the built-in configs: runsim config list | show NAME")
    p.add_argument("action", choices=("list", "show"))
    p.add_argument("name", nargs="?", help="config name (show)")
    p.set_defaults(func=_cmd_config)

    p = sub.add_parser("bench", help="benchmarks (results go to BENCHMARKS.md by hand)")
    p.add_argument("what", choices=("qp", "planner", "closed_loop"),
                   help="benchmarks/python/bench_<what>.py of the source checkout")
    p.add_argument("--quick", action="store_true")
    p.add_argument("--out", type=Path)
    p.set_defaults(func=_cmd_bench)

    p = sub.add_parser("plot", help="redraw the figures of a log (point mass, MuJoCo run, stand/push/swing)")
    p.add_argument("log", help="path to log.npz, or its run folder")
    p.add_argument("--out", type=Path)
    p.set_defaults(func=_cmd_plot)

    p = sub.add_parser("mujoco", help="whole-body runs of the Kangaroo-like biped in MuJoCo")
    p.add_argument("job", help="stand | push | swing | run | walk | transition | stop | hop")
    p.add_argument("--config", help="TOML file or built-in config name (run: default mujoco_run)")
    _out_args(p)
    p.add_argument("--duration", type=float)
    p.add_argument("--speed", type=float)
    p.add_argument("--video", action="store_true", help="render an MP4 off-screen (in a second process)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.set_defaults(func=_cmd_mujoco)
    for sp in sub.choices.values():
        sp.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    return parser


def _out_args(p: argparse.ArgumentParser, help_out: str = "run folder (default: a fresh runs/<date>-<name>)") -> None:
    p.add_argument("--out", type=Path, help=help_out)
    p.add_argument("--force", action="store_true", help="clear a non-empty --out run folder first")


def _stopped_line(signum: int) -> str:
    from runsim.record.interrupt import signal_name
    from runsim.record.rundir import claimed

    run_dir = claimed()
    where = f"; log and partial results (outcome 'interrupted') in {run_dir}" if run_dir is not None else ""
    return f"runsim: stopped by {signal_name(signum)}{where}"


def main(argv: Sequence[str] | None = None) -> int:
    """The ``runsim`` command; returns the exit status (module docstring)."""
    from runsim.record import interrupt, progress, rundir

    args = _parser().parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    progress.set_enabled(not args.quiet)
    rundir.forget()
    with interrupt.catch_signals():
        try:
            code = func(args)
        except ConfigError as exc:
            print(f"runsim: error: {exc}", file=sys.stderr)
            return EXIT_USAGE
        except (interrupt.Interrupted, KeyboardInterrupt) as exc:
            signum = getattr(exc, "signum", None) or interrupt.stop_signal() or 2
            # a sweep's own line says how many trials were kept (runsim.sweep.engine.SweepStopped)
            print(getattr(exc, "message", None) or _stopped_line(signum), file=sys.stderr)
            return interrupt.exit_status(signum)
        except BrokenPipeError:
            # stdout closed early (runsim config list | head): not an error; silence the flush at exit
            import os

            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            return 128 + 13  # SIGPIPE, as a shell reports it
        except Exception:  # noqa: BLE001 - anything else is ours to fix
            return _bug()
        if interrupt.stop_requested():
            signum = interrupt.stop_signal()
            assert signum is not None
            print(_stopped_line(signum), file=sys.stderr)
            return interrupt.exit_status(signum)
        return code


def _bug() -> int:
    traceback.print_exc()
    print("runsim: internal error: this is a bug in runsim, not in your input; please report it with the "
          "traceback above", file=sys.stderr)
    return EXIT_BUG


if __name__ == "__main__":
    sys.exit(main())
