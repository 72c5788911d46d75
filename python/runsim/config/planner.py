"""Planner and point-mass simulation configs (thesis Tables A.1-A.4), and their mapping to C++.

Defaults are the chapter-5 point-mass setting of Tables A.1/A.2 (2.5 Hz, 66 % stance:
T_s = 0.264 s, T_f = 0.136 s; errata "Timing"). ``configs/`` holds the other settings.
"""

from __future__ import annotations

from dataclasses import dataclass

from runsim.config.base import ConfigError, spec

__all__ = ["PlannerConfig", "DivergenceConfig", "PointMassSimConfig", "PointMassConfig", "make_planner_params"]


@dataclass(frozen=True)
class PlannerConfig:
    """Running planner (thesis ch. 3-4). SI units."""

    mass_kg: float = spec(40.0, gt=0.0, doc="robot mass m")
    n_preview: int = spec(5, min=2, max=10, doc="number of preview phases n")
    step_frequency_hz: float = spec(2.5, gt=0.0, max=10.0, doc="phases per second, T_p = 1 / f")
    stance_fraction: float = spec(0.66, gt=0.0, lt=1.0, doc="c_stance: T_s = c T_p, T_f = (1 - c) T_p")
    z_td_des_m: float = spec(0.83, gt=0.0, max=3.0, doc="desired touch-down CoM height")
    z_floor_m: float = spec(0.0, doc="floor height for the force focus point")
    n_focus_samples: int = spec(10, min=2, max=64, doc="force-focus sample points n_f")
    v_ref_mps: tuple[float, ...] = spec((0.5, 0.0, 0.0), length=3, min=-5.0, max=5.0, doc="commanded CoM velocity")
    chidot_to_n_des_mps: tuple[float, ...] = spec((0.0, 0.0), length=2, min=-5.0, max=5.0,
                                                  doc="desired final take-off velocity")
    chiddot_to_n_des_mps2: tuple[float, ...] = spec((0.0, 0.0), length=2, min=-50.0, max=50.0,
                                                    doc="final take-off acceleration")
    step_width_nominal_m: float = spec(0.25, min=0.0, max=1.0, doc="W_nom")
    swing_apex_height_m: float = spec(0.10, min=0.0, max=0.5, doc="swing-foot apex height")
    foot_height_m: float = spec(0.0, min=0.0, max=0.5, doc="height of the foot reference point above the floor in contact")
    min_replan_stance_s: float = spec(0.01, min=0.0, max=0.2,
                                      doc="below this remaining stance time the plan is held, not re-planned")
    footstep_mode: str = spec("optimal", choices=("analytic", "optimal"), doc="targets = desired, or footstep QP")
    desired_pattern: str = spec("grid", choices=("grid", "reanchor"), doc="desired-footstep layout (errata)")
    gait: str = spec("running", choices=("running", "hopping"), doc="single- or double-stance footsteps (sec. 4.3)")
    cop_adaptation: bool = spec(True, doc="footstep 1 free inside the stance foot in stance (sec. 4.2)")
    alpha_ft: float = spec(1e4, min=0.0, doc="QP weight of the footstep adjustment, i > 1 (and i = 1 in flight)")
    alpha_ft_first_stance: float = spec(0.0, min=0.0, doc="QP weight of footstep 1 in stance (errata: 0)")
    alpha_v: float = spec(1e3, min=0.0, doc="QP weight of the final take-off velocity error")
    step_length_max_m: float = spec(0.8, gt=0.0, doc="L_max")
    step_width_min_m: float = spec(0.12, min=0.0, doc="W_min")
    step_width_max_m: float = spec(0.55, gt=0.0, doc="W_max")
    foot_length_m: float = spec(0.21, gt=0.0, doc="stance-foot support rectangle, x")
    foot_width_m: float = spec(0.09, gt=0.0, doc="stance-foot support rectangle, y")
    region_polygon_edges: int = spec(16, min=4, max=64, doc="edges of the polygon inscribed in the half-ellipse")

    def validate(self, prefix: str) -> None:
        dot = f"{prefix}." if prefix else ""
        if self.step_width_max_m <= self.step_width_min_m:
            raise ConfigError(f"{dot}step_width_max_m: must be above step_width_min_m ({self.step_width_min_m}), "
                              f"got {self.step_width_max_m}")
        if self.min_replan_stance_s >= self.stance_time_s:
            raise ConfigError(f"{dot}min_replan_stance_s: must be below the stance time ({self.stance_time_s:.3f} s), "
                              f"got {self.min_replan_stance_s}")
        if self.z_td_des_m <= self.z_floor_m:
            raise ConfigError(f"{dot}z_td_des_m: must be above z_floor_m ({self.z_floor_m}), got {self.z_td_des_m}")

    @property
    def phase_time_s(self) -> float:
        return 1.0 / self.step_frequency_hz

    @property
    def stance_time_s(self) -> float:
        return self.stance_fraction / self.step_frequency_hz

    @property
    def flight_time_s(self) -> float:
        return (1.0 - self.stance_fraction) / self.step_frequency_hz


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


#: PlannerConfig keys that are PlannerParams fields of the same name, unit and meaning.
_SAME_NAME = (
    "mass_kg", "n_preview", "z_td_des_m", "z_floor_m", "n_focus_samples", "step_width_nominal_m",
    "swing_apex_height_m", "foot_height_m", "min_replan_stance_s", "cop_adaptation", "alpha_ft",
    "alpha_ft_first_stance", "alpha_v", "step_length_max_m", "step_width_min_m", "step_width_max_m",
    "foot_length_m", "foot_width_m", "region_polygon_edges",
)


def make_planner_params(cfg: PlannerConfig, dt_s: float):  # -> runsim._core.planner.PlannerParams
    """Translate a PlannerConfig into the C++ PlannerParams."""
    import numpy as np

    from runsim._core import planner as pl

    p = pl.PlannerParams()
    p.dt_s = dt_s
    for name in _SAME_NAME:
        setattr(p, name, getattr(cfg, name))
    p.stance_time_s = cfg.stance_time_s
    p.flight_time_s = cfg.flight_time_s
    p.v_ref = np.array(cfg.v_ref_mps, dtype=float)
    p.chidot_to_n_des = np.array(cfg.chidot_to_n_des_mps, dtype=float)
    p.chiddot_to_n_des = np.array(cfg.chiddot_to_n_des_mps2, dtype=float)
    # config strings name the enum members in lower case
    p.footstep_mode = pl.FootstepMode.__members__[cfg.footstep_mode.upper()]
    p.desired_pattern = pl.DesiredPattern.__members__[cfg.desired_pattern.upper()]
    p.gait = pl.Gait.__members__[cfg.gait.upper()]
    return p
