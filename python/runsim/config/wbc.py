"""Configs of the whole-body controller and of its closed-loop MuJoCo runs (frozen dataclasses).

Defaults: thesis Table A.5 for the weights and gains, /work/shared/kangaroo.md for the robot.
Range limits sit in the field metadata (:func:`runsim.config.spec`), so
``runsim.config.load_config(StandConfig, path)`` validates a TOML file. Where the thesis is
silent the default is our choice and the field's ``doc`` says so.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from runsim.config.base import spec

__all__ = ["WbcConfig", "SimConfig", "StandConfig", "SwingConfig", "to_settings"]

Vec3 = tuple[float, float, float]


@dataclasses.dataclass(frozen=True)
class WbcConfig:
    """Weights, gains and limits of ``runsim._core.wbc.WbcSettings`` (Table A.5 defaults)."""

    w_com: Vec3 = spec((100.0, 100.0, 100.0), min=0.0, length=3, doc="CoM task weight per axis (Table A.5)")
    w_torso: float = spec(220.0, min=0.0, doc="torso orientation weight (Table A.5)")
    kp_torso: Vec3 = spec((500.0, 800.0, 200.0), min=0.0, length=3, doc="torso stiffness, 1/s^2 (Table A.5)")
    kd_torso: Vec3 = spec((25.0, 25.0, 25.0), min=0.0, length=3, doc="torso damping, 1/s (Table A.5)")
    w_stance: float = spec(1000.0, min=0.0, doc="foot stance weight (Table A.5)")
    kd_stance: float = spec(0.0, min=0.0, doc="stance-foot drift damping, 1/s (ours; 0 = the thesis's bare zero acceleration; 20 stops the slow roll-up of a sole seen when the CoM sits over the other foot, at the price of a larger QP/simulator mismatch)")
    kp_stance_rot: float = spec(0.0, min=0.0, doc="stance-foot tilt stiffness, 1/s^2 (ours; 0 = thesis)")
    w_swing_max: float = spec(400.0, min=0.0, doc="swing foot weight at touch-down (Table A.5)")
    w_swing_min: float = spec(40.0, min=0.0, doc="swing foot weight at lift-off (our choice: 0.1 w_max)")
    kp_foot: Vec3 = spec((2000.0, 2000.0, 4000.0), min=0.0, length=3, doc="Table A.5")
    kd_foot: Vec3 = spec((70.0, 70.0, 150.0), min=0.0, length=3, doc="Table A.5")
    w_foot_rot_max: float = spec(150.0, min=0.0, doc="foot orientation weight (Table A.5)")
    w_foot_rot_min: float = spec(15.0, min=0.0, doc="at lift-off (our choice: 0.1 w_max)")
    kp_foot_rot: Vec3 = spec((500.0, 500.0, 1500.0), min=0.0, length=3, doc="Table A.5")
    kd_foot_rot: Vec3 = spec((80.0, 80.0, 200.0), min=0.0, length=3, doc="Table A.5")
    w_link: float = spec(1000.0, min=0.0, doc="closed-linkage weight (Table A.5)")
    w_reg_tau: float = spec(1e-4, gt=0.0, doc="torque regularisation (our choice)")
    w_reg_force: float = spec(1e-3, gt=0.0, doc="contact-force regularisation (our choice: spreads the load over the corners, keeps the CoP off the sole edges)")
    w_reg_link: float = spec(1e-4, gt=0.0, doc="linkage-force regularisation (our choice; the only curvature in the 2 directions of lambda that the planar linkage's redundant connect rows leave without effect: 1e-6 made the QP's Hessian fail Cholesky once w_stance >= 1500, see WbcSettings.w_reg_link)")
    mu: float = spec(0.6, gt=0.0, max=2.0, doc="friction coefficient of the pyramid (our choice; floor has 1)")
    fz_max_n: float = spec(1000.0, gt=0.0, doc="max normal force per contact point (our choice)")
    fz_min_n: float = spec(0.0, min=0.0, doc="min normal force per contact point in stance (thesis: 0; ours keeps the CoP off the sole's edge)")
    ramp_time_s: float = spec(0.03, min=0.0, max=1.0, doc="contact force ramp at touch-down/lift-off (our choice)")
    fallback_decay: float = spec(0.9, min=0.0, max=1.0, doc="fallback torque = decay * previous")
    qp_max_iterations: int = spec(200, min=1, doc="active-set iteration limit per tick")
    torque_limits: str = spec("robot", choices=("robot", "thesis"),
                              doc="robot: 80-230 N m / 1100 N (kangaroo.md); thesis: 1000 everywhere (Fig. 7.6)")


@dataclasses.dataclass(frozen=True)
class SimConfig:
    """Simulator settings: 1 kHz control as in the thesis, MuJoCo substeps per control tick."""

    model: str = spec("kangaroo", choices=("kangaroo",), doc="shipped model name")
    control_dt_s: float = spec(0.001, gt=0.0, max=0.01, doc="controller period (thesis: 1 kHz)")
    substeps: int = spec(1, min=1, max=10, doc="MuJoCo steps per control tick (2 = PAL's 0.5 ms)")


@dataclasses.dataclass(frozen=True)
class StandConfig:
    """Standing balance with an optional push on the torso (the CoM reference is fixed)."""

    duration_s: float = spec(10.0, gt=0.0, max=600.0)
    leg_length_m: float = spec(0.65, min=0.3, max=0.7, doc="initial leg length (our choice)")
    kp_com: Vec3 = spec((60.0, 60.0, 100.0), min=0.0, length=3, doc="CoM PD stiffness, 1/s^2 (our choice)")
    kd_com: Vec3 = spec((15.0, 15.0, 20.0), min=0.0, length=3, doc="CoM PD damping, 1/s (our choice)")
    push_force_n: Vec3 = spec((50.0, 0.0, 0.0), length=3, doc="push on the torso, world frame, N")
    push_start_s: float = spec(3.0, min=0.0)
    push_duration_s: float = spec(0.0, min=0.0, doc="0: no push; the issue's push is 0.2 s")
    video_fps: int = spec(25, min=1, max=120, doc="--video frames per second (25 divides the 1 kHz tick)")
    wbc: WbcConfig = spec(WbcConfig())
    sim: SimConfig = spec(SimConfig())


@dataclasses.dataclass(frozen=True)
class SwingConfig:
    """Stand on the left foot and move the right foot along a 5th-order swing trajectory."""

    leg_length_m: float = spec(0.65, min=0.3, max=0.7)
    kp_com: Vec3 = spec((60.0, 60.0, 100.0), min=0.0, length=3)
    kd_com: Vec3 = spec((15.0, 15.0, 20.0), min=0.0, length=3)
    shift_time_s: float = spec(1.5, gt=0.0, doc="time to move the CoM over the left foot (quintic)")
    settle_time_s: float = spec(0.5, min=0.0, doc="hold before lift-off")
    swing_time_s: float = spec(0.8, gt=0.0, doc="swing duration T_ft")
    step_m: Vec3 = spec((0.08, 0.0, 0.0), length=3, doc="target minus start of the swing foot")
    apex_m: float = spec(0.08, gt=0.0, max=0.3, doc="apex height above the start (errata 3.32: 0.10 default there)")
    hold_time_s: float = spec(1.0, min=0.0, doc="double stance after touch-down")
    com_margin_m: float = spec(0.0, doc="lateral CoM offset from the stance foot centre")
    video_fps: int = spec(25, min=1, max=120, doc="--video frames per second (25 divides the 1 kHz tick)")
    wbc: WbcConfig = spec(WbcConfig())
    sim: SimConfig = spec(SimConfig())


def to_settings(cfg: WbcConfig, dt_s: float) -> Any:
    """``runsim._core.wbc.WbcSettings`` from a :class:`WbcConfig` (validated by the C++ side)."""
    from runsim import _core

    s = _core.wbc.WbcSettings()
    for f in dataclasses.fields(cfg):
        if f.name in ("torque_limits",):
            continue
        name = {"fz_max_n": "fz_max", "fz_min_n": "fz_min", "ramp_time_s": "ramp_time"}.get(f.name, f.name)
        setattr(s, name, getattr(cfg, f.name))
    s.dt = dt_s
    s.validate()
    return s
