"""``runsim plot``: the figures of any run's log.npz, chosen by the kind its schema names.

=========  ============================================  =================================
kind       written by                                    figures
=========  ============================================  =================================
pointmass  ``runsim pointmass``, the ch. 5 experiments   :func:`runsim.plots.pointmass.plot_pointmass`
mujoco     ``runsim mujoco run``, the robot experiments  :func:`runsim.sim.mujoco_run.plot_run`
stand      ``runsim mujoco stand``                       :func:`runsim.sim.wbc_sim.plot_log`
push       ``runsim mujoco push``                        :func:`runsim.sim.wbc_sim.plot_log`
swing      ``runsim mujoco swing``                       :func:`runsim.sim.wbc_sim.plot_log`
=========  ============================================  =================================

A log that cannot be read, is not a runsim log or lacks a channel its kind needs raises
:class:`runsim.config.ConfigError` with one line.
"""

from __future__ import annotations

from pathlib import Path

from runsim.config.base import ConfigError

__all__ = ["KINDS", "plot_log"]

KINDS = ("pointmass", "mujoco", "stand", "push", "swing")


def plot_log(log_path: str | Path, out_dir: str | Path, title: str = "") -> list[Path]:
    """Draw the figures of ``log_path`` into ``out_dir``; returns the files written."""
    from runsim.record.log import load_log

    log_path = Path(log_path)
    _, schema = load_log(log_path)  # checks the file: one line if it is not a runsim log
    kind = schema.get("attrs", {}).get("kind")
    if kind not in KINDS:
        raise ConfigError(f"{log_path}: log of unknown kind {kind!r} (known: {', '.join(KINDS)})")
    try:
        if kind == "pointmass":
            from runsim.plots.pointmass import plot_pointmass

            return plot_pointmass(log_path, out_dir, title=title)
        if kind == "mujoco":
            from runsim.sim.mujoco_run import plot_run

            return plot_run(log_path, out_dir, title=title)
        from runsim.sim.wbc_sim import plot_log as plot_wbc

        return plot_wbc(log_path, out_dir, title=title)
    except KeyError as exc:
        raise ConfigError(f"{log_path}: a {kind} log needs the channel or attribute {exc.args[0]!r}, which this "
                          "one lacks") from None
