"""MuJoCo runs of the whole-body controller without the planner: stand, push, one-foot swing.

The jobs run in the one C++ closed loop (``runsim._core.mujoco.ClosedLoop.balance``; cpp/mujoco,
docs/architecture.md), the same loop as ``runsim mujoco run`` with the balance controller
(cpp/control/balance_controller.hpp) in place of the running controller::

    mj_step1                 kinematics, M, bias forces, contacts at the current state
    KangarooPlant.gather     Measurement: dynamics, measured CoM state, foot points, sole contacts
    BalanceController.step   CoM PD law xdd_des = a_ref + kp (c_ref - c) + kd (v_ref - v) (gains in
                             StandConfig / SwingConfig), scheduled foot modes and the swing-foot
                             quintic -> whole-body QP -> torques
    push schedule            d.xfrc_applied of the base from push_start_s for push_duration_s
    ctrl = tau; mj_step2     MuJoCo integrates exactly the torques of that tick
    log row, fall test       into preallocated buffers; the run stops at the first fallen tick

stand: c_ref at the centre of the support polygon (the middle of the two foot points). swing:
c_ref moves along a quintic over the left foot; the right foot lifts (SWING: its forces ramp to
zero), follows x/y quintics from start to start + step and a z quintic up to the apex and down to
the target (errata 3.32), then touches down (STANCE, forces ramp up) and the robot holds.

The log has the channels of the running log (docs/log_format.md, ``kind`` stand, push or swing;
the planner's footstep channels are NaN), the fall test is the loop's (FallSettings defaults,
docs/metrics.md), results.json/results.md are written by runsim.record.log.write_results.

Public entry points (for the CLI): :func:`run_stand`, :func:`run_swing` return a
:class:`RunResult`; :func:`stand_main` / :func:`swing_main` also write the run folder:
``log.npz``, ``results.json``/``results.md``, ``plots/`` (:func:`plot_log`, also ``runsim plot``)
and, with video, ``video/<name>.mp4``. Between chunks of CHUNK_TICKS ticks the runs poll
:func:`runsim.record.interrupt.poll`: a stopped run keeps the ticks done, ``"outcome": "interrupted"``.

:class:`ClosedLoop` is a thin Python reference of one WBC tick (gather in Python, WBC in C++),
used by the WBC's dynamics tests and docs/api.md, not by the jobs.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np

from runsim.sim import robot
from runsim.config.wbc import SimConfig, StandConfig, SwingConfig, WbcConfig, pyramid_mu, to_settings
from runsim.record.interrupt import INTERRUPTED, poll

__all__ = ["ClosedLoop", "RunResult", "run_stand", "run_swing", "stand_main", "swing_main", "balance_settings",
           "build_balance_loop", "plot_result", "to_ticklog", "plot_log", "run_results"]

#: ticks per call into the C++ loop: between calls Python may be interrupted (Ctrl-C, SIGTERM)
CHUNK_TICKS = 1000


class ClosedLoop:
    """A thin Python reference of one WBC tick: MuJoCo model + data + gatherer + controller.

    Not the jobs' loop (they run in C++, :func:`run_stand`, :func:`run_swing`): the tests of the
    WBC's dynamics (tests/python/test_wbc_dynamics.py) and docs/api.md drive the WBC through it
    with their own references, one tick at a time from Python."""

    def __init__(self, wbc: WbcConfig, sim: SimConfig, leg_length_m: float = 0.65) -> None:
        import mujoco

        from runsim import _core

        self._mj = mujoco
        self.core = _core.wbc  # the whole-body controller submodule
        self.sim = sim
        self.m = robot.load_model(sim.model, timestep_s=sim.control_dt_s / sim.substeps, torque_limits=wbc.torque_limits,
                                 floor_friction=sim.floor_friction)
        self.d = mujoco.MjData(self.m)
        self.d.qpos[:] = robot.standing_qpos(self.m, leg_length_m=leg_length_m)
        mujoco.mj_forward(self.m, self.d)
        self.gather = robot.DynamicsGatherer(self.m, self.d)
        self.gather.gather()
        self.model_args = robot.wbc_model_arguments(self.m)
        self.ctrl = _core.wbc.WholeBodyController(_core.wbc.WbcModel(**self.model_args), to_settings(wbc, sim))
        self.base_id = self.gather.idx.base_body
        self.feet = (_core.wbc.Foot.LEFT, _core.wbc.Foot.RIGHT)
        self.foot0 = self.gather.foot_pos.copy()
        self.foot_rot0 = self.gather.foot_rot.copy()
        self.torso_rot0 = self.gather.torso_rot.copy()
        for k, f in enumerate(self.feet):
            self.ctrl.set_foot_reference(f, self.foot0[k], np.zeros(3), np.zeros(3), self.foot_rot0[3 * k : 3 * k + 3], 0.0)
            self.ctrl.set_foot_mode(f, _core.wbc.FootMode.STANCE, True)
        # torso reference: upright, the initial heading
        self.ctrl.set_torso_reference(np.eye(3), np.zeros(3), np.zeros(3))
        mujoco.mj_subtreeVel(self.m, self.d)
        self.com0 = self.d.subtree_com[0].copy()
        self.tau_max = np.asarray(self.model_args["tau_max"])

    def tick(self, set_refs: Callable[["ClosedLoop"], None] | None = None) -> Any:
        """One control tick; ``set_refs(self)`` runs after gathering, before the QP."""
        mj, m, d = self._mj, self.m, self.d
        mj.mj_step1(m, d)
        self.gather.gather()
        if set_refs is not None:
            set_refs(self)
        st = self.ctrl.update(*self.gather.update_args())
        d.ctrl[:] = self.ctrl.tau
        mj.mj_step2(m, d)
        for _ in range(self.sim.substeps - 1):
            mj.mj_step(m, d)
        return st

    def contact_normal_forces(self) -> np.ndarray:
        """MuJoCo's total normal contact force on each foot (2,), N (from the last step's data)."""
        mj = self._mj
        out = np.zeros(2)
        f6 = np.zeros(6)
        soles = [self.m.geom(n).id for n in ("sole_l", "sole_r")]
        for i in range(self.d.ncon):
            c = self.d.contact[i]
            for k, g in enumerate(soles):
                if c.geom1 == g or c.geom2 == g:
                    mj.mj_contactForce(self.m, self.d, i, f6)
                    out[k] += f6[0]
        return out


@dataclasses.dataclass
class RunResult:
    """A finished stand/push/swing run: its log (channel -> array of the ticks reached, the C++
    loop's channels, docs/log_format.md), summary metrics, and why it stopped."""

    name: str
    log: dict[str, np.ndarray]
    metrics: dict[str, Any]
    config: Any
    qpos: np.ndarray  # (n_frames, nq) for the video, sampled at video_fps
    frame_times: np.ndarray
    wall_s: float
    outcome: str = "completed"  # completed | fell | interrupted
    reason: str = "completed"
    attrs: dict[str, Any] = dataclasses.field(default_factory=dict)  # the log's attrs


def balance_settings(cfg: StandConfig | SwingConfig) -> Any:
    """``runsim._core.control.BalanceSettings`` of a stand or swing config (mode from its type)."""
    from runsim._core import control

    b = control.BalanceSettings()
    swing = isinstance(cfg, SwingConfig)
    b.mode = control.BalanceMode.SWING if swing else control.BalanceMode.STAND
    b.kp_com = np.asarray(cfg.kp_com, dtype=float)
    b.kd_com = np.asarray(cfg.kd_com, dtype=float)
    if swing:
        for key in ("shift_time_s", "settle_time_s", "swing_time_s", "apex_m", "com_margin_m"):
            setattr(b, key, float(getattr(cfg, key)))
        b.step_m = np.asarray(cfg.step_m, dtype=float)
    b.validate()
    return b


def _loop_settings(cfg: StandConfig | SwingConfig) -> Any:
    """``runsim._core.mujoco.LoopSettings``: substeps, the push (stand/push), the default fall test."""
    from runsim._core import mujoco as cmj

    s = cmj.LoopSettings()
    s.substeps = cfg.sim.substeps
    if isinstance(cfg, StandConfig) and cfg.push_duration_s > 0.0 and np.any(np.asarray(cfg.push_force_n) != 0.0):
        s.push.force = np.asarray(cfg.push_force_n, dtype=float)
        s.push.duration_s = cfg.push_duration_s
        s.push.after_s = cfg.push_start_s
    return s


def _n_ticks(cfg: StandConfig | SwingConfig) -> int:
    if isinstance(cfg, SwingConfig):
        return int(round((cfg.shift_time_s + cfg.settle_time_s + cfg.swing_time_s + cfg.hold_time_s)
                         / cfg.sim.control_dt_s))
    return int(round(cfg.duration_s / cfg.sim.control_dt_s))


def build_balance_loop(cfg: StandConfig | SwingConfig, capacity: int | None = None) -> tuple[Any, Any, Any]:
    """(loop, MjModel, MjData): the C++ balance loop of a stand or swing config at its initial
    state (standing on both feet with legs of cfg.leg_length_m); the loop keeps model and data alive."""
    import mujoco

    from runsim._core import mujoco as cmj

    m = robot.load_model(cfg.sim.model, timestep_s=cfg.sim.control_dt_s / cfg.sim.substeps,
                         torque_limits=cfg.wbc.torque_limits, floor_friction=cfg.sim.floor_friction)
    # a non-finite state stays non-finite (the loop's fall test reports it), no silent reset
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    d = mujoco.MjData(m)
    d.qpos[:] = robot.standing_qpos(m, leg_length_m=cfg.leg_length_m)
    mujoco.mj_forward(m, d)
    n = _n_ticks(cfg) if capacity is None else capacity
    loop = cmj.ClosedLoop.balance(m, d, balance_settings(cfg), to_settings(cfg.wbc, cfg.sim), _loop_settings(cfg), n)
    return loop, m, d


def _limit_metrics(L: dict[str, np.ndarray], tau_max: np.ndarray, mu: float) -> dict[str, float]:
    f = L["contact_forces"].reshape(len(L["t"]), 8, 3)
    fz = f[..., 2]
    ft = np.abs(f[..., 0]) + np.abs(f[..., 1])  # the WBC's pyramid (MuJoCo's pyramidal cone)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(fz > 1e-9, ft / (mu * fz), 0.0)
    return {
        "max_torque_ratio": float(np.max(np.abs(L["torques"]) / tau_max)),
        "max_friction_ratio": float(np.max(ratio)),
        "min_fz_n": float(np.min(fz)),
        "max_tangent_when_unloaded_n": float(np.max(np.where(fz <= 1e-9, ft, 0.0))),
    }


def _simulate(cfg: StandConfig | SwingConfig, name: str) -> RunResult:
    """Run the C++ balance loop for the config's length (stopping at a fall or an interrupt)."""
    from runsim._core import mujoco as cmj
    from runsim.sim.mujoco_run import FallConfig, fall_reason

    dt = cfg.sim.control_dt_s
    n = _n_ticks(cfg)
    loop, m, _ = build_balance_loop(cfg, n)
    views = loop.log_channels()
    interrupted = False
    t0 = time.perf_counter()
    while loop.status == cmj.LoopStatus.RUNNING and loop.ticks < n:
        loop.run(min(CHUNK_TICKS, n - loop.ticks))
        if poll(int(loop.ticks)):  # SIGINT/SIGTERM under the CLI: stop at this chunk's tick boundary
            interrupted = True
            break
    wall = time.perf_counter() - t0
    rows = int(loop.ticks)
    st = loop.status
    fell = st not in (cmj.LoopStatus.RUNNING, cmj.LoopStatus.COMPLETED)
    reason = fall_reason(loop, FallConfig()) if fell else (INTERRUPTED if interrupted else "completed")
    outcome = "fell" if fell else (INTERRUPTED if interrupted else "completed")
    L = {k: np.array(v[:rows]) for k, v in views.items()}  # a copy: the loop may go away
    tau_max = np.asarray(loop.tau_max, dtype=float)
    every = max(1, int(round(1.0 / (cfg.video_fps * dt))))
    metrics: dict[str, Any] = _limit_metrics(L, tau_max, pyramid_mu(cfg))
    metrics.update({
        "fell_at_s": rows * dt if fell else -1.0,
        "min_base_height_m": float(np.min(L["base_pos"][:, 2])),
        "max_torso_tilt_rad": float(np.max(L["torso_tilt"])),
        "n_not_ok": int(np.sum(L["wbc_status"] != 0)),
        "real_time_factor": rows * dt / wall,
    })
    if isinstance(cfg, SwingConfig):
        metrics.update(_swing_metrics(L, cfg, int(loop.lift_tick), int(loop.touchdown_tick)))
    else:
        err = L["com_pos"][:, :2] - L["ref_com_pos"][:, :2]
        metrics["max_com_xy_error_m"] = float(np.max(np.linalg.norm(err, axis=1)))
        metrics["final_com_xy_error_m"] = float(np.linalg.norm(err[-1]))
        k0, ticks = int(loop.push_start_tick), int(loop.push_ticks)
        metrics["push_start_s"] = k0 * dt if k0 >= 0 else None
        metrics["push_impulse_ns"] = float(np.linalg.norm(cfg.push_force_n)) * ticks * dt if ticks else None
    # gait "standing": no planner, no footsteps to draw (runsim.record.video)
    attrs = {"kind": name, "dt_s": dt, "n_preview": int(L["footstep_target"].shape[1] // 2), "gait": "standing",
             "torque_limits": cfg.wbc.torque_limits, "outcome": outcome, "tau_max": [float(v) for v in tau_max],
             "foot_height_m": float(loop.foot_height)}
    return RunResult(name, L, metrics, cfg, L["qpos"][::every].copy(), L["t"][::every, 0].copy(), wall, outcome, reason,
                     attrs)


def _swing_metrics(L: dict[str, np.ndarray], cfg: SwingConfig, k_lift: int, k_td: int) -> dict[str, Any]:
    """Tracking of the right foot's reference in the swing (after the lift-off ramp) and at its end."""
    dt = cfg.sim.control_dt_s
    tt = L["t"][:, 0]
    t_lift = cfg.shift_time_s + cfg.settle_time_s  # the switch ticks k_lift, k_td are these rounded to ticks
    t_td = t_lift + cfg.swing_time_s
    swing = (tt >= t_lift + cfg.wbc.ramp_time) & (tt < t_td)
    ferr = np.linalg.norm(L["foot_pos"][:, 3:6] - L["ref_foot_pos"][:, 3:6], axis=1)
    end = min(k_td - 1, len(tt) - 1)
    some = bool(np.any(swing))
    z0 = L["foot_pos"][0, 5]
    return {
        # a run stopped before its swing has no swing metrics (None)
        "swing_rms_error_m": float(np.sqrt(np.mean(ferr[swing] ** 2))) if some else None,
        "swing_max_error_m": float(np.max(ferr[swing])) if some else None,
        "swing_end_error_m": float(ferr[end]) if some else None,
        "swing_apex_height_m": float(np.max(L["foot_pos"][swing, 5]) - z0) if some else None,
        "swing_mujoco_fz_max_n": float(np.max(L["mujoco_contact_fz"][swing, 1])) if some else None,
        "final_foot_error_m": float(ferr[-1]),
        "t_lift_s": t_lift, "t_touchdown_s": t_td,
    }


def run_stand(cfg: StandConfig = StandConfig(), *, name: str = "stand") -> RunResult:
    """Stand for ``cfg.duration_s`` with a fixed CoM reference; push the torso if configured.

    ``name`` ("stand" or "push") names the run in its log, plots and video."""
    return _simulate(cfg, name)


def run_swing(cfg: SwingConfig = SwingConfig()) -> RunResult:
    """Shift the CoM over the left foot, swing the right foot along quintics, put it down
    (module docstring; phases shift, settle, lift-off, swing, touch-down, hold)."""
    return _simulate(cfg, "swing")


def plot_result(res: RunResult, out_dir: Path) -> list[Path]:
    """Plots of a run (CoM, forces, torques, foot tracking) as PNG files in ``out_dir``."""
    return _plot(res.log, res.name, res.config.wbc.torque_limits, Path(out_dir), res.name)


def plot_log(log_path: str | Path, out_dir: str | Path, title: str = "") -> list[Path]:
    """The plots of :func:`plot_result`, drawn from a saved stand/push/swing log.npz only."""
    from runsim.record.log import load_log

    data, schema = load_log(log_path)
    attrs = schema["attrs"]
    return _plot(data, attrs["kind"], attrs["torque_limits"], Path(out_dir), title or attrs["kind"])


def _plot(L: dict[str, np.ndarray], name: str, torque_limits: str, out_dir: Path, title: str) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    t = L["t"][:, 0]
    com, ref = L["com_pos"], L["ref_com_pos"]
    paths = []
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for j, lab in enumerate("xyz"):
        ax[0].plot(t, com[:, j] - ref[0, j] * (j == 2), label=f"CoM {lab}")
        ax[0].plot(t, ref[:, j] - ref[0, j] * (j == 2), "--", color=f"C{j}")
    ax[0].set_ylabel("CoM (z relative) [m]")
    ax[0].legend(loc="upper right", fontsize=8)
    fz = L["contact_forces"].reshape(len(t), 8, 3)[..., 2]
    ax[1].plot(t, fz[:, :4].sum(1), label="left fz (WBC)")
    ax[1].plot(t, fz[:, 4:].sum(1), label="right fz (WBC)")
    ax[1].plot(t, L["mujoco_contact_fz"][:, 0], ":", label="left fz (MuJoCo)")
    ax[1].plot(t, L["mujoco_contact_fz"][:, 1], ":", label="right fz (MuJoCo)")
    ax[1].set_ylabel("normal force [N]")
    ax[1].legend(loc="upper right", fontsize=8)
    ax[2].plot(t, L["torques"])
    ax[2].set_ylabel("torque [N m / N]")
    ax[3].plot(t, np.linalg.norm(L["push_force"], axis=1), label="push |F| [N]")
    ax[3].plot(t, 100 * L["torso_tilt"][:, 0], label="torso tilt [crad]")
    ax[3].set_xlabel("t [s]")
    ax[3].legend(loc="upper right", fontsize=8)
    fig.suptitle(f"{title}: torque limits = {torque_limits}")
    fig.tight_layout()
    p = out_dir / f"{name}_overview.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    if name == "swing":
        fig, ax = plt.subplots(3, 1, figsize=(9, 7), sharex=True)
        for j, lab in enumerate("xyz"):
            ax[j].plot(t, L["foot_pos"][:, 3 + j], label=f"right foot {lab}")
            ax[j].plot(t, L["ref_foot_pos"][:, 3 + j], "--", label="reference")
            ax[j].set_ylabel(f"{lab} [m]")
            ax[j].legend(loc="upper right", fontsize=8)
        ax[2].set_xlabel("t [s]")
        fig.suptitle("swing foot tracking (5th-order reference)")
        fig.tight_layout()
        p = out_dir / "swing_foot.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths


def to_ticklog(res: RunResult) -> Any:
    """The run's log as a :class:`runsim.record.log.TickLog`: the channels of the running log
    (runsim.sim.mujoco_run.run_channels), schema kind = res.name."""
    from runsim.record.log import TickLog
    from runsim.sim.mujoco_run import run_channels

    rows = len(res.log["t"])
    channels = run_channels(int(res.attrs["n_preview"]))
    log = TickLog(0, channels, attrs=dict(res.attrs))
    if set(channels) != set(res.log):
        raise RuntimeError(f"log channels of the C++ loop differ from run_channels: {sorted(set(channels) ^ set(res.log))}")
    log.data = res.log
    log.rows = rows
    return log


def run_results(res: RunResult) -> dict[str, Any]:
    """The results.json of a stand/push/swing run: its metrics, outcome and length."""
    dt = res.config.sim.control_dt_s
    return {"name": res.name, "outcome": res.outcome, "reason": res.reason,
            "simulated_s": len(res.log["t"]) * dt, "ticks": len(res.log["t"]), "torque_limits": res.config.wbc.torque_limits,
            "wall_s": res.wall_s, **res.metrics}


def _write(res: RunResult, out_dir: Path, video: bool) -> dict[str, Any]:
    from runsim.record.log import write_results

    out_dir.mkdir(parents=True, exist_ok=True)
    log_path = out_dir / "log.npz"
    to_ticklog(res).save(log_path)
    results = run_results(res)
    files: dict[str, Any] = {"results": results, "log": str(log_path)}
    proc = None
    if video and res.outcome != INTERRUPTED:
        from runsim.record import video as vid

        mp4 = out_dir / "video" / f"{res.name}.mp4"
        proc = vid.start_render(log_path, mp4, vid.VideoSettings(fps=res.config.video_fps), res.config.sim.model)
    write_results(out_dir, results, title=f"{res.name}: MuJoCo {res.name} ({res.config.wbc.torque_limits} torque limits)")
    try:
        if res.outcome != INTERRUPTED:
            files["plots"] = [str(p) for p in plot_log(log_path, out_dir / "plots", title=res.name)]
    finally:
        if proc is not None:
            from runsim.record import video as vid

            vid.collect_render(proc, mp4, files)
    return files


def _main(run: Callable[[], RunResult], n_ticks: int, dt: float, name: str, out_dir: str | Path,
          video: bool) -> dict[str, Any]:
    from runsim.record import progress
    from runsim.record import video as vid

    vid.select_gl_backend()
    with progress.track(n_ticks, name, unit="s", scale=dt):
        res = run()
    return {"metrics": res.metrics, **_write(res, Path(out_dir), video)}


def stand_main(out_dir: str | Path, cfg: StandConfig = StandConfig(), *, video: bool = True,
               name: str = "stand") -> dict[str, Any]:
    """Run :func:`run_stand` and write its run folder into out_dir (module docstring); ``name`` is
    "stand" or "push" (the push job: video/push.mp4, plots titled "push").

    Sets MUJOCO_GL=egl unless set (effective only if MuJoCo is not imported yet: the CLI should
    call :func:`runsim.video.select_gl_backend` first).
    """
    n = int(round(cfg.duration_s / cfg.sim.control_dt_s))
    return _main(lambda: run_stand(cfg, name=name), n, cfg.sim.control_dt_s, name, out_dir, video)


def swing_main(out_dir: str | Path, cfg: SwingConfig = SwingConfig(), *, video: bool = True) -> dict[str, Any]:
    """Run :func:`run_swing` and write its run folder into out_dir (as :func:`stand_main`)."""
    T = cfg.shift_time_s + cfg.settle_time_s + cfg.swing_time_s + cfg.hold_time_s
    n = int(round(T / cfg.sim.control_dt_s))
    return _main(lambda: run_swing(cfg), n, cfg.sim.control_dt_s, "swing", out_dir, video)
