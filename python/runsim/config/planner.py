"""Planner and point-mass simulation configs (thesis Tables A.1-A.4), and their mapping to C++.

The planner section is built from the C++ ``PlannerParams`` field table (:mod:`runsim.config.cxx`):
names, defaults, ranges and docs are declared once, in cpp/planner. Defaults are the chapter-5
point-mass setting of Tables A.1/A.2 with optimal footsteps (2.5 Hz, 66 % stance: T_s = 0.264 s,
T_f = 0.136 s; errata "Timing"). ``configs/`` holds the other settings.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from runsim._core import planner as _planner_core
from runsim.config.base import ConfigError, spec
from runsim.config.cxx import cxx_section, to_params

__all__ = ["PlannerConfig", "PLANNER_DERIVED", "DivergenceConfig", "PointMassSimConfig", "PointMassConfig",
           "make_planner_params"]


def _validate(self: Any, prefix: str) -> None:
    dot = f"{prefix}." if prefix else ""
    if self.step_width_max_m <= self.step_width_min_m:
        raise ConfigError(f"{dot}step_width_max_m: must be above step_width_min_m ({self.step_width_min_m}), "
                          f"got {self.step_width_max_m}")
    if self.min_replan_stance_s >= self.stance_time_s:
        raise ConfigError(f"{dot}min_replan_stance_s: must be below the stance time ({self.stance_time_s:.3f} s), "
                          f"got {self.min_replan_stance_s}")
    if self.z_td_des_m <= self.z_floor_m:
        raise ConfigError(f"{dot}z_td_des_m: must be above z_floor_m ({self.z_floor_m}), got {self.z_td_des_m}")


#: PlannerParams fields that are not config keys -> the key they are derived from: the run's time
#: step (sim.dt_s; sim.control_dt_s in robot runs), T_s = stance_fraction / step_frequency_hz and
#: T_f = (1 - stance_fraction) / step_frequency_hz (Table A.1 gives the frequency and stance share).
PLANNER_DERIVED = {"dt_s": "sim.dt_s", "stance_time_s": "stance_fraction", "flight_time_s": "stance_fraction"}

#: Running planner (thesis ch. 3-4), SI units: one key per ``PlannerParams`` field (same name,
#: default, range and doc, from ``PlannerParams.fields()``), except the phase times, which are
#: given as the thesis gives them, by step frequency and stance share (Tables A.1/A.3).
PlannerConfig = cxx_section(
    "PlannerConfig", _planner_core.PlannerParams.fields(), module=__name__,
    doc="Running planner (thesis ch. 3-4). SI units. Built from the C++ PlannerParams table "
        "(runsim.config.cxx); step_frequency_hz and stance_fraction give T_s and T_f.",
    derived=PLANNER_DERIVED,
    extra={
        "step_frequency_hz": (float, spec(2.5, gt=0.0, max=10.0, doc="phases per second, T_p = 1 / f"), "n_preview"),
        "stance_fraction": (float, spec(0.66, gt=0.0, lt=1.0, doc="c_stance: T_s = c T_p, T_f = (1 - c) T_p"),
                            "n_preview"),
    },
    namespace={
        "validate": _validate,
        "phase_time_s": property(lambda self: 1.0 / self.step_frequency_hz),
        "stance_time_s": property(lambda self: self.stance_fraction / self.step_frequency_hz),
        "flight_time_s": property(lambda self: (1.0 - self.stance_fraction) / self.step_frequency_hz),
    },
)


@dataclass(frozen=True)
class DivergenceConfig:
    """When a point-mass run counts as diverged (docs/metrics.md). The run stops there."""

    max_com_foot_offset_m: float = spec(0.6, gt=0.0, doc="horizontal CoM distance from the stance footstep")
    max_speed_error_mps: float = spec(2.0, gt=0.0, doc="|horizontal CoM velocity - v_ref|")
    min_com_height_m: float = spec(0.3, min=0.0, doc="CoM height below which the robot has fallen")
    friction_mu: float = spec(1.0, gt=0.0, doc="leg-force cone: |F_xy| <= mu F_z + tolerance in stance")
    friction_tolerance_n: float = spec(50.0, min=0.0, doc="slack of the cone check near touch-down/take-off")


@dataclass(frozen=True)
class PointMassSimConfig:
    """Point-mass simulation with ideal tracking (thesis Fig. 5.1)."""

    duration_s: float = spec(6.0, gt=0.0, max=600.0)
    dt_s: float = spec(0.001, gt=0.0, max=0.01, doc="simulation = planner sampling time")
    seed: int = spec(0, min=0, doc="reserved: the point-mass run is deterministic")
    x_ini_m: tuple[float, ...] = spec((0.0, 0.0, 0.85), length=3)
    v_ini_mps: tuple[float, ...] = spec((0.0, 0.0, 0.0), length=3, min=-5.0, max=5.0)
    a_ini_mps2: tuple[float, ...] = spec((0.0, 0.0, 0.0), length=3, min=-50.0, max=50.0)
    foot_left_m: tuple[float, ...] = spec((0.0, 0.1, 0.0), length=3)
    foot_right_m: tuple[float, ...] = spec((0.0, -0.1, 0.0), length=3)
    start_foot: str = spec("left", choices=("left", "right"), doc="stance foot at t = 0 (touch-down)")


@dataclass(frozen=True)
class PointMassConfig:
    """A whole point-mass run: ``runsim pointmass --config F``."""

    name: str = spec("pointmass")
    sim: PointMassSimConfig = spec(PointMassSimConfig())
    planner: PlannerConfig = spec(PlannerConfig())
    divergence: DivergenceConfig = spec(DivergenceConfig())


def make_planner_params(cfg: Any, dt_s: float):  # -> runsim._core.planner.PlannerParams
    """The C++ PlannerParams of a PlannerConfig (every key of the same C++ field; the derived
    fields from the phase timing and the run's time step)."""
    p = to_params(cfg, _planner_core.PlannerParams())
    p.dt_s = dt_s
    p.stance_time_s = cfg.stance_time_s
    p.flight_time_s = cfg.flight_time_s
    return p
