"""Closed-loop MuJoCo runs of the whole-body controller at 1 kHz: stand, push, one-foot swing.

Each control tick: ``mj_step1`` (kinematics, M, bias forces at the current state), gather the
controller's inputs (:class:`runsim.robot.DynamicsGatherer`), set the references, solve the
whole-body QP (``runsim._core.wbc.WholeBodyController``), write the torques to ``ctrl`` and finish
the step with ``mj_step2`` (plus ``substeps - 1`` plain ``mj_step``). ``d.qacc`` after
``mj_step2`` is MuJoCo's acceleration for exactly the torques of that tick, which the logs
compare with the controller's predicted acceleration.

Without the running planner the CoM acceleration command comes from a CoM PD law,
xdd_des = kp (c_ref - c) + kd (v_ref - v) + a_ref (our choice; gains in StandConfig).

Public entry points (for the CLI): :func:`run_stand`, :func:`run_swing` return a
:class:`RunResult`; :func:`stand_main` / :func:`swing_main` also write the run folder:
``log.npz`` (with its schema, kind ``stand``, ``push`` or ``swing``: :func:`to_ticklog`),
``results.json``/``results.md``, ``plots/`` (:func:`plot_log`, also ``runsim plot``) and, with
video, ``video/<name>.mp4``. Both loops poll :func:`runsim.record.interrupt.poll` at every tick
boundary: a stopped run keeps the ticks done, ``"outcome": "interrupted"``.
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

__all__ = ["ClosedLoop", "RunResult", "run_stand", "run_swing", "stand_main", "swing_main", "quintic", "plot_result",
           "to_ticklog", "plot_log", "log_channels"]

FALL_HEIGHT_M = 0.6  # base below this height: fallen (standing base height is about 0.93 m)
FALL_TILT_RAD = 0.6  # torso tilt beyond this: fallen


def quintic(p0: np.ndarray, p1: np.ndarray, T: float, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """5th-order polynomial from p0 to p1 in time T, zero velocity and acceleration at both ends.

    Returns position, velocity, acceleration at t (clamped to [0, T]).
    """
    s = min(max(t / T, 0.0), 1.0)
    dp = np.asarray(p1, dtype=float) - np.asarray(p0, dtype=float)
    b = 10 * s**3 - 15 * s**4 + 6 * s**5
    db = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
    ddb = (60 * s - 180 * s**2 + 120 * s**3) / T**2
    if t < 0.0 or t > T:
        db = ddb = 0.0
    return p0 + b * dp, db * dp, ddb * dp


class ClosedLoop:
    """MuJoCo model + data + gatherer + controller, stepped one control tick at a time."""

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
    """Logs of a closed-loop run (arrays of n_ticks rows) and summary metrics."""

    name: str
    log: dict[str, np.ndarray]
    metrics: dict[str, float]
    config: Any
    qpos: np.ndarray  # (n_frames, nq) for the video, sampled at video_fps
    frame_times: np.ndarray
    wall_s: float
    outcome: str = "completed"  # completed | interrupted (a fall does not stop these runs: metrics.fell_at_s)


def _alloc(n: int, nv: int, nq: int) -> dict[str, np.ndarray]:
    return {
        "t": np.zeros(n), "com": np.zeros((n, 3)), "com_ref": np.zeros((n, 3)), "com_vel": np.zeros((n, 3)),
        "base_pos": np.zeros((n, 3)), "torso_tilt": np.zeros(n), "tau": np.zeros((n, 12)),
        "f_ctrl": np.zeros((n, 24)), "fz_mujoco": np.zeros((n, 2)), "status": np.zeros(n, dtype=np.int32),
        "qp_iterations": np.zeros(n, dtype=np.int32), "qacc": np.zeros((n, nv)), "qdd_pred": np.zeros((n, nv)),
        "foot_pos": np.zeros((n, 2, 3)), "foot_ref": np.zeros((n, 2, 3)), "scale": np.zeros((n, 2)),
        "push": np.zeros((n, 3)), "xdd_des": np.zeros((n, 3)), "qpos": np.zeros((n, nq)),
    }


def _trim(log: dict[str, np.ndarray], rows: int) -> dict[str, np.ndarray]:
    """The first ``rows`` ticks of a log (a stopped run)."""
    return {k: v[:rows] for k, v in log.items()}


def _record(log: dict[str, np.ndarray], i: int, loop: ClosedLoop, t: float, com_ref: np.ndarray,
            xdd: np.ndarray, foot_ref: np.ndarray, st: Any, contacts: bool) -> None:
    d, c, g = loop.d, loop.ctrl, loop.gather
    log["t"][i] = t
    log["com"][i] = g.com
    log["com_vel"][i] = g.com_vel
    log["com_ref"][i] = com_ref
    log["xdd_des"][i] = xdd
    log["base_pos"][i] = d.qpos[:3]
    R = g.torso_rot
    log["torso_tilt"][i] = np.arccos(np.clip(R[2, 2], -1.0, 1.0))
    log["tau"][i] = c.tau
    log["f_ctrl"][i] = c.contact_forces
    if contacts:
        log["fz_mujoco"][i] = loop.contact_normal_forces()
    log["status"][i] = int(st)
    log["qp_iterations"][i] = c.qp_iterations
    log["qacc"][i] = d.qacc
    log["qdd_pred"][i] = c.qdd
    log["foot_pos"][i] = g.foot_pos
    log["foot_ref"][i] = foot_ref
    log["scale"][i] = (c.contact_scale(loop.feet[0]), c.contact_scale(loop.feet[1]))
    log["push"][i] = d.xfrc_applied[loop.base_id, :3]
    log["qpos"][i] = d.qpos


def _limit_metrics(log: dict[str, np.ndarray], tau_max: np.ndarray, mu: float) -> dict[str, float]:
    f = log["f_ctrl"].reshape(len(log["t"]), 8, 3)
    fz = f[..., 2]
    ft = np.abs(f[..., 0]) + np.abs(f[..., 1])  # the WBC's pyramid (MuJoCo's pyramidal cone)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(fz > 1e-9, ft / (mu * fz), 0.0)
    return {
        "max_torque_ratio": float(np.max(np.abs(log["tau"]) / tau_max)),
        "max_friction_ratio": float(np.max(ratio)),
        "min_fz_n": float(np.min(fz)),
        "max_tangent_when_unloaded_n": float(np.max(np.where(fz <= 1e-9, ft, 0.0))),
    }


def run_stand(cfg: StandConfig = StandConfig(), *, contacts: bool = True, name: str = "stand") -> RunResult:
    """Stand for ``cfg.duration_s`` with a fixed CoM reference; push the torso if configured.

    ``name`` ("stand" or "push") names the run in its log, plots and video."""
    loop = ClosedLoop(cfg.wbc, cfg.sim, cfg.leg_length_m)
    dt = cfg.sim.control_dt_s
    n = int(round(cfg.duration_s / dt))
    log = _alloc(n, loop.m.nv, loop.m.nq)
    com_ref = loop.com0.copy()
    com_ref[:2] = 0.5 * (loop.foot0[0, :2] + loop.foot0[1, :2])  # centre of the support polygon
    kp, kd = np.asarray(cfg.kp_com), np.asarray(cfg.kd_com)
    push = np.asarray(cfg.push_force_n, dtype=float)
    xdd = np.zeros(3)
    frame_every = max(1, int(round(1.0 / (cfg.video_fps * dt))))
    frames, ftimes = [], []
    fell_at = -1.0

    def refs(lp: ClosedLoop) -> None:
        lp.gather.update_com_velocity()
        np.multiply(kp, com_ref - lp.gather.com, out=xdd)
        xdd[:] += kd * (-lp.gather.com_vel)
        lp.ctrl.set_com_acceleration(xdd)

    t0 = time.perf_counter()
    for i in range(n):
        t = i * dt
        in_push = cfg.push_duration_s > 0 and cfg.push_start_s <= t < cfg.push_start_s + cfg.push_duration_s
        loop.d.xfrc_applied[loop.base_id, :3] = push if in_push else 0.0
        if i % frame_every == 0:
            frames.append(loop.d.qpos.copy())
            ftimes.append(t)
        st = loop.tick(refs)
        _record(log, i, loop, t, com_ref, xdd, loop.foot0, st, contacts)
        if fell_at < 0 and (loop.d.qpos[2] < FALL_HEIGHT_M or log["torso_tilt"][i] > FALL_TILT_RAD):
            fell_at = t
        if poll(i + 1):  # SIGINT/SIGTERM under the CLI (runsim.record.interrupt)
            log = _trim(log, i + 1)
            break
    wall = time.perf_counter() - t0
    stopped = len(log["t"]) < n
    metrics = _limit_metrics(log, loop.tau_max, pyramid_mu(cfg))
    err = log["com"][:, :2] - com_ref[:2]
    metrics.update({
        "fell_at_s": fell_at,
        "max_com_xy_error_m": float(np.max(np.linalg.norm(err, axis=1))),
        "final_com_xy_error_m": float(np.linalg.norm(err[-1])),
        "min_base_height_m": float(np.min(log["base_pos"][:, 2])),
        "max_torso_tilt_rad": float(np.max(log["torso_tilt"])),
        "n_not_ok": int(np.sum(log["status"] != 0)),
        "real_time_factor": len(log["t"]) * dt / wall,
    })
    return RunResult(name, log, metrics, cfg, np.array(frames), np.array(ftimes), wall,
                     INTERRUPTED if stopped else "completed")


def run_swing(cfg: SwingConfig = SwingConfig(), *, contacts: bool = True) -> RunResult:
    """Shift the CoM over the left foot, swing the right foot along quintics, put it down.

    Phases: shift (quintic CoM move over the left foot centre), settle, lift-off (right foot
    SWING: its forces ramp to zero), swing (x/y quintic from start to start + step; z quintic
    up to the apex in the first half and down to the target height in the second, errata 3.32),
    touch-down (STANCE, forces ramp up), hold.
    """
    from runsim import _core

    loop = ClosedLoop(cfg.wbc, cfg.sim, cfg.leg_length_m)
    dt = cfg.sim.control_dt_s
    t_lift = cfg.shift_time_s + cfg.settle_time_s
    t_td = t_lift + cfg.swing_time_s
    T = t_td + cfg.hold_time_s
    n = int(round(T / dt))
    log = _alloc(n, loop.m.nv, loop.m.nq)
    c_start = loop.com0.copy()
    c_start[:2] = 0.5 * (loop.foot0[0, :2] + loop.foot0[1, :2])
    c_goal = c_start.copy()
    c_goal[:2] = loop.foot0[0, :2] + np.array([0.0, -cfg.com_margin_m])
    p0 = loop.foot0[1].copy()
    p1 = p0 + np.asarray(cfg.step_m)
    apex = p0.copy()
    apex[:] = 0.5 * (p0 + p1)
    apex[2] = max(p0[2], p1[2]) + cfg.apex_m
    kp, kd = np.asarray(cfg.kp_com), np.asarray(cfg.kd_com)
    xdd = np.zeros(3)
    state = {"t": 0.0, "com_ref": c_start.copy(), "foot_ref": loop.foot0.copy()}
    rot_r = loop.foot_rot0[3:6].copy()
    frame_every = max(1, int(round(1.0 / (cfg.video_fps * dt))))
    frames, ftimes = [], []
    fell_at = -1.0
    right = _core.wbc.Foot.RIGHT

    def refs(lp: ClosedLoop) -> None:
        t = state["t"]
        c_ref, c_vel, c_acc = quintic(c_start, c_goal, cfg.shift_time_s, t)
        state["com_ref"] = c_ref
        lp.gather.update_com_velocity()
        xdd[:] = c_acc + kp * (c_ref - lp.gather.com) + kd * (c_vel - lp.gather.com_vel)
        lp.ctrl.set_com_acceleration(xdd)
        if t_lift <= t:
            ts = t - t_lift
            pxy, vxy, axy = quintic(p0, p1, cfg.swing_time_s, ts)
            half = 0.5 * cfg.swing_time_s
            if ts < half:
                pz, vz, az = quintic(p0, apex, half, ts)
            else:
                pz, vz, az = quintic(apex, p1, half, ts - half)
            pos = np.array([pxy[0], pxy[1], pz[2]])
            vel = np.array([vxy[0], vxy[1], vz[2]])
            acc = np.array([axy[0], axy[1], az[2]])
            prog = min(ts / cfg.swing_time_s, 1.0)
            lp.ctrl.set_foot_reference(right, pos, vel, acc, rot_r, prog)
            state["foot_ref"][1] = pos

    t0 = time.perf_counter()
    for i in range(n):
        t = i * dt
        state["t"] = t
        if abs(t - t_lift) < 0.5 * dt:
            loop.ctrl.set_foot_mode(right, _core.wbc.FootMode.SWING)
        if abs(t - t_td) < 0.5 * dt:
            loop.ctrl.set_foot_mode(right, _core.wbc.FootMode.STANCE)
        if i % frame_every == 0:
            frames.append(loop.d.qpos.copy())
            ftimes.append(t)
        st = loop.tick(refs)
        _record(log, i, loop, t, state["com_ref"], xdd, state["foot_ref"], st, contacts)
        if fell_at < 0 and (loop.d.qpos[2] < FALL_HEIGHT_M or log["torso_tilt"][i] > FALL_TILT_RAD):
            fell_at = t
        if poll(i + 1):  # SIGINT/SIGTERM under the CLI (runsim.record.interrupt)
            log = _trim(log, i + 1)
            break
    wall = time.perf_counter() - t0
    stopped = len(log["t"]) < n
    metrics = _limit_metrics(log, loop.tau_max, pyramid_mu(cfg))
    tt = log["t"]
    swing = (tt >= t_lift + cfg.wbc.ramp_time) & (tt < t_td)
    ferr = np.linalg.norm(log["foot_pos"][:, 1] - log["foot_ref"][:, 1], axis=1)
    end = min(int(np.searchsorted(tt, t_td)) - 1, len(tt) - 1)
    some = bool(np.any(swing))
    metrics.update({
        "fell_at_s": fell_at,
        # a run stopped before its swing has no swing metrics (None)
        "swing_rms_error_m": float(np.sqrt(np.mean(ferr[swing] ** 2))) if some else None,
        "swing_max_error_m": float(np.max(ferr[swing])) if some else None,
        "swing_end_error_m": float(ferr[end]) if some else None,
        "swing_apex_height_m": float(np.max(log["foot_pos"][swing, 1, 2]) - p0[2]) if some else None,
        "swing_mujoco_fz_max_n": (float(np.max(log["fz_mujoco"][swing, 1])) if contacts else float("nan")) if some else None,
        "final_foot_error_m": float(ferr[-1]),
        "n_not_ok": int(np.sum(log["status"] != 0)),
        "min_base_height_m": float(np.min(log["base_pos"][:, 2])),
        "max_torso_tilt_rad": float(np.max(log["torso_tilt"])),
        "real_time_factor": len(tt) * dt / wall,
        "t_lift_s": t_lift, "t_touchdown_s": t_td,
    })
    return RunResult("swing", log, metrics, cfg, np.array(frames), np.array(ftimes), wall,
                     INTERRUPTED if stopped else "completed")


def plot_result(res: RunResult, out_dir: Path) -> list[Path]:
    """Plots of a run (CoM, forces, torques, foot tracking) as PNG files in ``out_dir``."""
    return _plot(res.log, res.name, res.config.wbc.torque_limits, Path(out_dir), res.name)


def plot_log(log_path: str | Path, out_dir: str | Path, title: str = "") -> list[Path]:
    """The plots of :func:`plot_result`, drawn from a saved stand/push/swing log.npz only."""
    from runsim.record.log import load_log

    data, schema = load_log(log_path)
    attrs = schema["attrs"]
    L = {k: (v[:, 0] if v.shape[1] == 1 else v) for k, v in data.items()}
    L["foot_pos"] = data["foot_pos"].reshape(-1, 2, 3)
    L["foot_ref"] = data["foot_ref"].reshape(-1, 2, 3)
    return _plot(L, attrs["kind"], attrs["torque_limits"], Path(out_dir), title or attrs["kind"])


def _plot(L: dict[str, np.ndarray], name: str, torque_limits: str, out_dir: Path, title: str) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out_dir.mkdir(parents=True, exist_ok=True)
    t = L["t"]
    paths = []
    fig, ax = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    for j, lab in enumerate("xyz"):
        ax[0].plot(t, L["com"][:, j] - L["com_ref"][0, j] * (j == 2), label=f"CoM {lab}")
        ax[0].plot(t, L["com_ref"][:, j] - L["com_ref"][0, j] * (j == 2), "--", color=f"C{j}")
    ax[0].set_ylabel("CoM (z relative) [m]")
    ax[0].legend(loc="upper right", fontsize=8)
    fz = L["f_ctrl"].reshape(len(t), 8, 3)[..., 2]
    ax[1].plot(t, fz[:, :4].sum(1), label="left fz (WBC)")
    ax[1].plot(t, fz[:, 4:].sum(1), label="right fz (WBC)")
    ax[1].plot(t, L["fz_mujoco"][:, 0], ":", label="left fz (MuJoCo)")
    ax[1].plot(t, L["fz_mujoco"][:, 1], ":", label="right fz (MuJoCo)")
    ax[1].set_ylabel("normal force [N]")
    ax[1].legend(loc="upper right", fontsize=8)
    ax[2].plot(t, L["tau"])
    ax[2].set_ylabel("torque [N m / N]")
    ax[3].plot(t, np.linalg.norm(L["push"], axis=1), label="push |F| [N]")
    ax[3].plot(t, 100 * L["torso_tilt"], label="torso tilt [crad]")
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
            ax[j].plot(t, L["foot_pos"][:, 1, j], label=f"right foot {lab}")
            ax[j].plot(t, L["foot_ref"][:, 1, j], "--", label="reference")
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


def log_channels(nv: int, nq: int) -> dict[str, list[str]]:
    """Channels of a stand/push/swing log.npz (docs/log_format.md) and their column labels."""
    from runsim.analysis.robot_metrics import ACTUATORS

    xyz = ["x", "y", "z"]
    feet = [f"{foot}.{a}" for foot in ("left", "right") for a in xyz]
    corners = [f"{foot}{c}.{a}" for foot in ("l", "r") for c in range(1, 5) for a in ("fx", "fy", "fz")]
    return {
        "t": ["t"], "com": xyz, "com_ref": xyz, "com_vel": xyz, "base_pos": xyz, "torso_tilt": ["rad"],
        "tau": list(ACTUATORS), "f_ctrl": corners, "fz_mujoco": ["left", "right"], "status": ["status"],
        "qp_iterations": ["iterations"], "qacc": [f"v{i}" for i in range(nv)], "qdd_pred": [f"v{i}" for i in range(nv)],
        "foot_pos": feet, "foot_ref": feet, "scale": ["left", "right"], "push": xyz, "xdd_des": xyz,
        "qpos": [f"q{i}" for i in range(nq)],
    }


def to_ticklog(res: RunResult) -> Any:
    """The run's log as a :class:`runsim.record.log.TickLog` (schema kind = res.name)."""
    from runsim.record.log import TickLog

    L = res.log
    rows = len(L["t"])
    channels = log_channels(L["qacc"].shape[1], L["qpos"].shape[1])
    dt = res.config.sim.control_dt_s
    log = TickLog(rows, channels, attrs={"kind": res.name, "dt_s": dt, "torque_limits": res.config.wbc.torque_limits,
                                         "outcome": res.outcome})
    for name, cols in channels.items():
        log.data[name][:] = np.asarray(L[name], dtype=float).reshape(rows, len(cols))
    log.rows = rows
    return log


def run_results(res: RunResult) -> dict[str, Any]:
    """The results.json of a stand/push/swing run: its metrics, outcome and length."""
    fell = res.metrics.get("fell_at_s", -1.0) >= 0
    outcome = INTERRUPTED if res.outcome == INTERRUPTED else ("fell" if fell else "completed")
    dt = res.config.sim.control_dt_s
    return {"name": res.name, "outcome": outcome, "reason": INTERRUPTED if outcome == INTERRUPTED else
            (f"fell at {res.metrics['fell_at_s']:.3f} s" if fell else "completed"),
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
