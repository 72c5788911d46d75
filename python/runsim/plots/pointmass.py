"""Figures, drawn from saved logs only (never from live objects), like the thesis's Figs. 5.2-5.12."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from runsim.record.log import load_log

__all__ = ["draw_footprint", "plot_pointmass", "plot_adjustment_comparison", "FOOT_LENGTH_M", "FOOT_WIDTH_M"]

#: Foot contact rectangle of the thesis (Table A.2), used to draw footsteps.
FOOT_LENGTH_M = 0.21
FOOT_WIDTH_M = 0.09
_FOOT_COLORS = {"left": "tab:blue", "right": "tab:orange", "both": "tab:green"}


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _segments(mask: np.ndarray) -> list[tuple[int, int]]:
    """[start, end) index ranges where mask is constant, with its value at the start."""
    if mask.size == 0:
        return []
    edges = np.flatnonzero(np.diff(mask.astype(int))) + 1
    bounds = np.concatenate(([0], edges, [mask.size]))
    return [(int(a), int(b)) for a, b in zip(bounds[:-1], bounds[1:])]


def _draw_com(ax: Any, t_x: np.ndarray, t_y: np.ndarray, stance: np.ndarray, label: str = "CoM") -> None:
    first = True
    for a, b in _segments(stance):
        style = "-" if stance[a] else "--"
        ax.plot(t_x[a:b + 1], t_y[a:b + 1], style, color="tab:red", lw=1.3, label=label if first else None)
        first = False


def draw_footprint(ax: Any, x: float, y: float, foot: str, label: str | None = None) -> None:
    """The foot's contact rectangle (FOOT_LENGTH_M x FOOT_WIDTH_M) centred at (x, y), coloured by foot."""
    plt = _plt()
    ax.add_patch(plt.Rectangle((x - FOOT_LENGTH_M / 2, y - FOOT_WIDTH_M / 2), FOOT_LENGTH_M, FOOT_WIDTH_M,
                               color=_FOOT_COLORS[foot], alpha=0.35, label=label))


def plot_pointmass(log_path: str | Path, out_dir: str | Path, title: str = "") -> list[Path]:
    """Top view, side view, CoM against time, leg forces and footstep adjustment of one log."""
    from runsim.analysis import metrics

    plt = _plt()
    data, schema = load_log(log_path)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = int(schema["attrs"]["n_preview"])
    t = data["t"][:, 0]
    pos = data["com_pos"]
    stance = data["subphase"][:, 0] > 0.5
    steps = metrics.steps_from_log(data, n, str(schema["attrs"].get("gait", "running")))
    written: list[Path] = []

    # top view (Fig. 5.2): CoM, placed footsteps, desired (o) and target (x) footsteps, final preview
    fig, ax = plt.subplots(figsize=(10, 4.2))
    _draw_com(ax, pos[:, 0], pos[:, 1], stance)
    for s in steps:
        x, y = s["placed_m"]
        for fx, fy in s["feet_m"]:
            draw_footprint(ax, fx, fy, s["foot"])
        ax.plot(*s["desired_m"], "o", mfc="none", color="k", ms=6)
        ax.plot(x, y, "x", color="k", ms=6)
    if len(t):
        tgt, des = data["footstep_target"][-1], data["footstep_desired"][-1]
        ax.plot(tgt[:n], tgt[n:], "x", color="0.55", ms=6, label="preview targets")
        ax.plot(des[:n], des[n:], "o", mfc="none", color="0.55", ms=6, label="preview desired")
        td = data["touch_down"][-1].reshape(6, n)
        to = data["take_off"][-1].reshape(6, n)
        ax.plot(td[0], td[1], "v", color="0.4", ms=4, label="planned touch-down")
        ax.plot(to[0], to[1], "^", color="0.4", ms=4, label="planned take-off")
    ax.plot([], [], "o", mfc="none", color="k", label="desired footstep")
    ax.plot([], [], "x", color="k", label="placed footstep")
    # frame the travelled path and the placed footsteps: a diverging preview would dwarf them
    xs = np.concatenate([pos[:, 0], [s["placed_m"][0] for s in steps]]) if len(t) else np.zeros(1)
    ys = np.concatenate([pos[:, 1], [s["placed_m"][1] for s in steps]]) if len(t) else np.zeros(1)
    if len(t):
        tgt = data["footstep_target"][-1]
        xs = np.concatenate([xs, tgt[:n][np.abs(tgt[:n] - xs.mean()) < 3.0]])
    margin = 0.3
    ax.set_xlim(xs.min() - margin, xs.max() + margin)
    ax.set_ylim(ys.min() - margin, ys.max() + margin)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="box")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=6, loc="upper center", bbox_to_anchor=(0.5, -0.22))
    ax.set_title(f"{title} top view (stance solid, flight dashed)")
    written.append(_save(fig, out / "topview.png"))

    # side view (Fig. 5.3): x-z with touch-down / take-off heights
    fig, ax = plt.subplots(figsize=(10, 3.2))
    _draw_com(ax, pos[:, 0], pos[:, 2], stance)
    if len(t):
        ax.set_xlim(pos[:, 0].min() - 0.2, pos[:, 0].max() + 0.2)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.grid(alpha=0.3)
    ax.set_title(f"{title} side view")
    written.append(_save(fig, out / "sideview.png"))

    # CoM against time (Fig. 5.4)
    fig, axes = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
    for i, name in enumerate("xyz"):
        axes[i].plot(t, pos[:, i], color="tab:red", lw=1.2)
        axes[i].set_ylabel(f"{name} [m]")
        axes[i].grid(alpha=0.3)
        for a, b in _segments(stance):
            if not stance[a] and b > a:
                axes[i].axvspan(t[a], t[min(b, len(t) - 1)], color="0.9")
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{title} CoM (flight shaded)")
    written.append(_save(fig, out / "com_time.png"))

    # leg forces (Fig. 5.5)
    fig, axes = plt.subplots(3, 1, figsize=(9, 6), sharex=True)
    force = data["leg_force"]
    for i, name in enumerate("xyz"):
        axes[i].plot(t, force[:, i], lw=1.2)
        axes[i].set_ylabel(f"F_leg,{name} [N]")
        axes[i].grid(alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{title} commanded leg force F = m (a + g)")
    written.append(_save(fig, out / "leg_force.png"))

    # footstep adjustment per step (Fig. 5.12)
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.plot(range(1, len(steps) + 1), [1e3 * s["adjustment_m"] for s in steps], "o-")
    ax.set_xlabel("step")
    ax.set_ylabel("||x_ft - x_ft,des|| [mm]")
    ax.grid(alpha=0.3)
    ax.set_title(f"{title} footstep adjustment")
    written.append(_save(fig, out / "footstep_adjustment.png"))
    return written


def plot_adjustment_comparison(series: dict[str, list[float]], path: str | Path, title: str) -> Path:
    """Fig. 5.12: footstep adjustment per step (mm) for several runs, one line each."""
    plt = _plt()
    from matplotlib.ticker import MaxNLocator

    fig, ax = plt.subplots(figsize=(8, 4))
    # as the thesis: one colour per start, solid line and filled marker with CoP adaptation
    groups: dict[str, str] = {}
    for label, adj_mm in series.items():
        group = label.replace(" without CoP", "").replace(" with CoP", "")
        color = groups.setdefault(group, f"C{len(groups)}")
        with_cop = "with CoP" in label
        ax.plot(range(1, len(adj_mm) + 1), adj_mm, "o-" if with_cop else "o--", color=color,
                mfc=color if with_cop else "none", label=label, ms=4)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_xlabel("step")
    ax.set_ylabel("||x_ft - x_ft,des|| [mm]")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title(title)
    return _save(fig, Path(path))


def _save(fig: Any, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    import matplotlib.pyplot as plt

    plt.close(fig)
    return path
