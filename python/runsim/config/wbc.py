"""Configs of the whole-body controller and of its closed-loop MuJoCo runs (frozen dataclasses).

Defaults: thesis Table A.5 for the weights and gains, /work/shared/kangaroo.md for the robot.
The WBC section is built from the C++ ``WbcSettings`` field table (:mod:`runsim.config.cxx`).
Range limits sit in the field metadata (:func:`runsim.config.spec`), so
``runsim.config.load_config(StandConfig, path)`` validates a TOML file. Where the thesis is
silent the default is our choice and the field's ``doc`` says so.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from runsim._core import control as _control_core
from runsim._core import wbc as _wbc_core
from runsim.config.base import spec
from runsim.config.cxx import cxx_section, field_spec, to_params

__all__ = ["WbcConfig", "WBC_DERIVED", "SimConfig", "StandConfig", "SwingConfig", "to_settings", "pyramid_mu"]

Vec3 = tuple[float, float, float]

#: The balance controller's field table (runsim._core.control.BalanceSettings): the gains and swing
#: keys of StandConfig / SwingConfig take their default, range and doc from it.
_BALANCE = {f["name"]: f for f in _control_core.BalanceSettings.fields()}


def _balance(name: str) -> Any:
    return field_spec(_BALANCE[name])


#: WbcSettings fields that are not config keys -> the key they are derived from: the control period,
#: and the floor's friction coefficient that the controller knows (its pyramid uses
#: wbc.friction_margin times it; docs/mujoco_run.md, "Friction").
WBC_DERIVED = {"dt": "sim.control_dt_s", "mu": "sim.floor_friction"}

#: Weights, gains and limits of ``runsim._core.wbc.WbcSettings``: one key per C++ field (same
#: name, default, range and doc, from ``WbcSettings.fields()``; Table A.5 defaults) plus
#: ``torque_limits``, which picks the model's actuator limits.
WbcConfig = cxx_section(
    "WbcConfig", _wbc_core.WbcSettings.fields(), module=__name__,
    doc="Weights, gains and limits of runsim._core.wbc.WbcSettings (Table A.5 defaults), built from its "
        "C++ field table (runsim.config.cxx), plus torque_limits.",
    derived=WBC_DERIVED,
    extra={"torque_limits": (str, spec("robot", choices=("robot", "thesis"),
                                       doc="robot: 80-230 N m / 1100 N (kangaroo.md); thesis: 1000 everywhere (Fig. 7.6)"),
                             "qp_max_iterations")},
)


@dataclasses.dataclass(frozen=True)
class SimConfig:
    """Simulator settings: 1 kHz control as in the thesis, MuJoCo substeps per control tick."""

    model: str = spec("kangaroo", choices=("kangaroo",), doc="shipped model name")
    control_dt_s: float = spec(0.001, gt=0.0, max=0.01, doc="controller period (thesis: 1 kHz)")
    substeps: int = spec(1, min=1, max=10, doc="MuJoCo steps per control tick (2 = PAL's 0.5 ms)")
    floor_friction: float = spec(1.0, gt=0.0, max=5.0,
                                 doc="sliding friction coefficient of the floor and both soles (the MJCF: 1); "
                                     "the WBC knows it (WbcSettings.mu) and plans within wbc.friction_margin of it")


@dataclasses.dataclass(frozen=True)
class StandConfig:
    """Standing balance with an optional push on the torso (the CoM reference is fixed). The gains are
    runsim._core.control.BalanceSettings fields (defaults, ranges and docs from its C++ table)."""

    duration_s: float = spec(10.0, gt=0.0, max=600.0)
    leg_length_m: float = spec(0.65, min=0.3, max=0.7, doc="initial leg length (our choice)")
    kp_com: Vec3 = _balance("kp_com")
    kd_com: Vec3 = _balance("kd_com")
    push_force_n: Vec3 = spec((50.0, 0.0, 0.0), length=3, doc="push on the torso, world frame, N")
    push_start_s: float = spec(3.0, min=0.0)
    push_duration_s: float = spec(0.0, min=0.0, doc="0: no push; the issue's push is 0.2 s")
    video_fps: int = spec(25, min=1, max=120, doc="--video frames per second (25 divides the 1 kHz tick)")
    wbc: WbcConfig = spec(WbcConfig())
    sim: SimConfig = spec(SimConfig())


@dataclasses.dataclass(frozen=True)
class SwingConfig:
    """Stand on the left foot and move the right foot along a 5th-order swing trajectory. The gains
    and swing keys are runsim._core.control.BalanceSettings fields (from its C++ table)."""

    leg_length_m: float = spec(0.65, min=0.3, max=0.7)
    kp_com: Vec3 = _balance("kp_com")
    kd_com: Vec3 = _balance("kd_com")
    shift_time_s: float = _balance("shift_time_s")
    settle_time_s: float = _balance("settle_time_s")
    swing_time_s: float = _balance("swing_time_s")
    step_m: Vec3 = _balance("step_m")
    apex_m: float = _balance("apex_m")
    hold_time_s: float = spec(1.0, min=0.0, doc="double stance after touch-down")
    com_margin_m: float = _balance("com_margin_m")
    video_fps: int = spec(25, min=1, max=120, doc="--video frames per second (25 divides the 1 kHz tick)")
    wbc: WbcConfig = spec(WbcConfig())
    sim: SimConfig = spec(SimConfig())


def to_settings(cfg: Any, sim: SimConfig) -> Any:
    """``runsim._core.wbc.WbcSettings`` from a :data:`WbcConfig` and the run's :class:`SimConfig`,
    which gives the derived fields (:data:`WBC_DERIVED`); validated by the C++ side."""
    s = to_params(cfg, _wbc_core.WbcSettings())
    s.dt = sim.control_dt_s
    s.mu = sim.floor_friction
    s.validate()
    return s


def pyramid_mu(cfg: Any) -> float:
    """The WBC's friction-pyramid coefficient of a job config with ``wbc`` and ``sim`` sections:
    wbc.friction_margin * sim.floor_friction (WbcSettings.mu_qp)."""
    return cfg.wbc.friction_margin * cfg.sim.floor_friction
