"""The chapter-5 experiments of the thesis as named jobs: ``runsim experiment NAME``.

Each experiment writes its runs (one folder each: log.npz, results, plots), its figures, and an
experiment-level ``results.json`` and ``results.md`` that set our numbers beside the thesis's.
"Converged", "diverged" and "fell" are decided by :mod:`runsim.metrics` (docs/metrics.md).

A stop (SIGINT/SIGTERM, runsim.record.interrupt) ends the experiment after the run in progress
has saved its log and partial results: the experiment's ``results.json`` then holds
``"outcome": "interrupted"`` and every finished run. ``runsim experiment NAME --out DIR
--resume`` continues it: runs whose results.json exists and is not interrupted are kept, the
others run again.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable

from runsim.config.base import from_dict, to_dict
from runsim.config.planner import PointMassConfig
from runsim.record import interrupt
from runsim.record.log import make_run_dir, start_run
from runsim.experiments.robot import monte_carlo, push_recovery, top_speed

__all__ = ["EXPERIMENTS", "run_pointmass_variant", "run_experiment", "Stopped"]

#: Runs finished by the experiment in progress (name -> results), and whether to keep the runs
#: an earlier, interrupted call finished (--resume).
_finished: dict[str, dict[str, Any]] = {}
_resume = False


class Stopped(Exception):
    """A stop was requested during a run of an experiment (its log and results are saved)."""

#: Thesis Fig. 5.12: converged footstep adjustment without / with CoP adaptation.
THESIS_CONVERGED_ADJ_MM = {"without CoP": 9.0, "with CoP": 1.8}
#: Thesis Fig. 5.6: the analytic planner diverges "after five steps" from v_ini = [0.46, -0.1, -0.2].
THESIS_ANALYTIC_STEPS = 5
HARD_STARTS = ((0.0, 0.0, 0.0), (-0.1, 0.1, 0.0), (-0.5, -0.4, 0.0))


def _base(quick: bool, duration_s: float) -> dict[str, Any]:
    data = to_dict(PointMassConfig())
    data["sim"]["duration_s"] = min(duration_s, 2.0) if quick else duration_s
    return data


def run_pointmass_variant(out: Path, name: str, data: dict[str, Any]) -> dict[str, Any]:
    """One point-mass run of the config mapping ``data`` into ``out/name``; its results."""
    from runsim.sim import pointmass
    from runsim.record import progress
    from runsim.record.rundir import clear_run_dir

    data = json.loads(json.dumps(data))  # deep copy
    data["name"] = name
    cfg = from_dict(PointMassConfig, data)
    done = out / name / "results.json"
    if _resume and done.is_file():
        kept = json.loads(done.read_text())
        if kept.get("outcome") != interrupt.INTERRUPTED:
            print(f"  {name}: kept from the earlier call (--resume)")
            _finished[name] = kept
            return kept
    if (out / name).is_dir():
        clear_run_dir(out / name)  # an interrupted run of an earlier call: run it again
    run_dir = start_run(name, out / name, cfg, cfg.sim.seed, {"job": "experiment", "run": name})
    with progress.track(int(round(cfg.sim.duration_s / cfg.sim.dt_s)), name, unit="s", scale=cfg.sim.dt_s):
        results = pointmass.run(cfg, run_dir)
    if results["outcome"] == interrupt.INTERRUPTED:
        raise Stopped(name)
    _finished[name] = results
    state = "diverged at %.2f s (%s)" % (results["diverged_at_s"], results["reason"]) \
        if results["outcome"] == "diverged" else ("converged" if results["converged"] else "completed")
    print(f"  {name}: {results['steps']} steps, {state}")
    return results


def _finish(out: Path, title: str, summary: dict[str, Any], table: list[list[str]], header: list[str],
            notes: list[str]) -> None:
    (out / "results.json").write_text(json.dumps(summary, indent=2, sort_keys=True, default=float) + "\n")
    lines = [f"# {title}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in table]
    lines += ["", *notes]
    (out / "results.md").write_text("\n".join(lines) + "\n")
    print(f"results in {out}/results.md")


def _fmt(v: Any, digits: int = 3) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return str(v)


def _outdir(name: str, out: Path | None) -> Path:
    return make_run_dir(f"experiment-{name}", out, plots=False)


def standstill(out: Path | None = None, quick: bool = False) -> int:
    """(a) standstill to 0.5 m/s with the optimal planner (Figs. 5.2-5.5)."""
    out = _outdir("standstill", out)
    print("experiment standstill: optimal planner from v_ini = 0")
    r = run_pointmass_variant(out, "optimal-standstill", _base(quick, 6.0))
    table = [["converged", _fmt(r["converged"]), "yes"],
             ["time to converge [s]", _fmt(r["time_to_converge_s"]), "-"],
             ["first-step adjustment [mm]", _fmt(r["adjustment_per_step_mm"][1] if r["steps"] > 1 else None), "-"],
             ["final adjustment [mm]", _fmt(1e3 * r["final_adjustment_m"] if r["final_adjustment_m"] is not None else None), "about 1.8"],
             ["mean v_x over last stride [m/s]", _fmt(r.get("mean_velocity_last_stride_mps", [None])[0]), "0.5 (commanded)"],
             ["peak F_leg,z [N]", _fmt(r["peak_leg_force_z_n"]), "-"]]
    _finish(out, "Experiment (a): standstill start, optimal planner", {"optimal-standstill": r}, table,
            ["metric", "runsim", "thesis"],
            ["Figures: optimal-standstill/plots/topview.png (Fig. 5.2), sideview.png (5.3), com_time.png (5.4),",
             "leg_force.png (5.5). Command: `runsim experiment standstill`."])
    return 0


def analytic_vs_optimal(out: Path | None = None, quick: bool = False) -> int:
    """(b) analytic vs optimal planner from v_ini = [0.46, -0.1, -0.2] (Figs. 5.6-5.7)."""
    out = _outdir("analytic-vs-optimal", out)
    print("experiment analytic-vs-optimal: v_ini = [0.46, -0.1, -0.2]")
    runs = {}
    for mode in ("analytic", "optimal"):
        data = _base(quick, 8.0)
        data["sim"]["v_ini_mps"] = [0.46, -0.1, -0.2]
        data["planner"]["footstep_mode"] = mode
        runs[mode] = run_pointmass_variant(out, f"{mode}-hard-start", data)
    a, o = runs["analytic"], runs["optimal"]
    table = [["analytic: outcome", a["outcome"] + (f" at {a['diverged_at_s']:.2f} s" if a["diverged_at_s"] else ""), "diverges"],
             ["analytic: steps before divergence", _fmt(a["steps_before_divergence"]), f"about {THESIS_ANALYTIC_STEPS}"],
             ["analytic: reason", a["reason"], "-"],
             ["optimal: outcome", o["outcome"], "stable"],
             ["optimal: converged", _fmt(o["converged"]), "yes"]]
    _finish(out, "Experiment (b): analytic vs optimal planner", runs, table, ["metric", "runsim", "thesis"],
            ["Figures: analytic-hard-start/plots/topview.png (Fig. 5.6), optimal-hard-start/plots/topview.png (Fig. 5.7).",
             "Command: `runsim experiment analytic-vs-optimal`."])
    return 0


def _hard_start_runs(out: Path, quick: bool) -> dict[str, dict[str, Any]]:
    runs = {}
    for v in HARD_STARTS:
        for cop in (True, False):
            data = _base(quick, 8.0)
            data["sim"]["v_ini_mps"] = list(v)
            data["planner"]["cop_adaptation"] = cop
            label = f"v_ini={list(v)} {'with' if cop else 'without'} CoP"
            name = "v{:+.1f}_{:+.1f}_{:+.1f}-{}".format(*v, "cop" if cop else "nocop")
            runs[label] = run_pointmass_variant(out, name, data)
    return runs


def hard_starts(out: Path | None = None, quick: bool = False) -> int:
    """(c)+(d) three hard starts with and without CoP adaptation (Figs. 5.8-5.12)."""
    from runsim.plots.pointmass import plot_adjustment_comparison

    out = _outdir("hard-starts", out)
    print("experiment hard-starts: v_ini in", HARD_STARTS, "with and without CoP adaptation")
    runs = _hard_start_runs(out, quick)
    series = {label: r["adjustment_per_step_mm"] for label, r in runs.items()}
    fig = plot_adjustment_comparison(series, out / "fig5_12_footstep_adjustment.png",
                                     "Footstep adjustment per step (Fig. 5.12)")
    table = []
    for label, r in runs.items():
        thesis = THESIS_CONVERGED_ADJ_MM["with CoP" if "with CoP" in label else "without CoP"]
        final = 1e3 * r["final_adjustment_m"] if r["final_adjustment_m"] is not None else None
        table.append([label, r["outcome"], _fmt(r["converged"]), _fmt(r["time_to_converge_s"]),
                      _fmt(final), f"about {thesis}"])
    _finish(out, "Experiments (c) and (d): hard starts with and without CoP adaptation", runs, table,
            ["run", "outcome", "converged", "time to converge [s]", "converged adjustment [mm]", "thesis [mm]"],
            [f"Figure: {fig.name} (Fig. 5.12); per run: <run>/plots/topview.png (Figs. 5.8-5.11).",
             "Command: `runsim experiment hard-starts`."])
    return 0


def hopping(out: Path | None = None, quick: bool = False) -> int:
    """(e) hopping with double-stance footsteps (section 4.3)."""
    out = _outdir("hopping", out)
    print("experiment hopping: double-stance footsteps from a standstill")
    data = _base(quick, 6.0)
    data["planner"]["gait"] = "hopping"
    r = run_pointmass_variant(out, "hopping-standstill", data)
    table = [["outcome", r["outcome"]], ["converged", _fmt(r["converged"])], ["steps", _fmt(r["steps"])],
             ["final adjustment [mm]", _fmt(1e3 * r["final_adjustment_m"] if r["final_adjustment_m"] is not None else None)]]
    _finish(out, "Experiment (e): hopping", {"hopping-standstill": r}, table, ["metric", "runsim"],
            ["Figure: hopping-standstill/plots/topview.png. Command: `runsim experiment hopping`."])
    return 0


def run_all(out: Path | None = None, quick: bool = False) -> int:
    """Every experiment above, each in its own folder under out."""
    base = make_run_dir("experiments", out, plots=False)
    for name, (func, _) in EXPERIMENTS.items():
        if name not in ("all", "monte-carlo"):  # the Monte Carlo is not a thesis experiment (1000 runs)
            func(out=base / name, quick=quick)
    return 0


def run_experiment(name: str, out: Path, quick: bool = False, resume: bool = False) -> int:
    """Run experiment ``name`` into ``out``; on a stop, write its partial results (module docstring)."""
    global _resume
    func, _ = EXPERIMENTS[name]
    _finished.clear()
    _resume = resume
    try:
        return int(func(out=out, quick=quick))
    except Stopped as exc:
        stopped_in = str(exc)
        summary = {"outcome": interrupt.INTERRUPTED, "interrupted_run": stopped_in, "finished": dict(_finished)}
        (out / "results.json").write_text(json.dumps(summary, indent=2, sort_keys=True, default=float) + "\n")
        lines = [f"# Experiment {name}: interrupted", "", f"Stopped during run {stopped_in} (its log and partial "
                 "results are in its folder). Finished runs:", ""]
        lines += [f"- {k}: {v.get('outcome')}" for k, v in _finished.items()] or ["- none"]
        lines += ["", f"Continue with `runsim experiment {name} --out {out} --resume`."]
        (out / "results.md").write_text("\n".join(lines) + "\n")
        return 0
    finally:
        _resume = False


def _unpolled(func: Callable[..., int]) -> Callable[..., int]:
    """A job whose loops do not poll runsim.record.interrupt (the robot sweeps on a process pool):
    a signal stops it at once (runsim.record.interrupt.unpolled)."""
    def call(*args: Any, **kwargs: Any) -> int:
        with interrupt.unpolled():
            return func(*args, **kwargs)
    call.__doc__ = func.__doc__
    return call


EXPERIMENTS: dict[str, tuple[Callable[..., int], str]] = {
    "standstill": (standstill, standstill.__doc__ or ""),
    "analytic-vs-optimal": (analytic_vs_optimal, analytic_vs_optimal.__doc__ or ""),
    "hard-starts": (hard_starts, hard_starts.__doc__ or ""),
    "hopping": (hopping, hopping.__doc__ or ""),
    # the robot sweeps run on runsim.sweep's engine, which polls for a stop itself (SweepStopped)
    "push-recovery": (push_recovery, push_recovery.__doc__ or ""),
    "top-speed": (top_speed, top_speed.__doc__ or ""),
    "monte-carlo": (monte_carlo, monte_carlo.__doc__ or ""),
    "all": (run_all, run_all.__doc__ or ""),
}
