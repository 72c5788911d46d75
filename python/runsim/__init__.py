"""runsim: real-time humanoid running (CoM planner with optimal footstep and CoP adaptation,
whole-body control) driven from Python, with MuJoCo as the simulator.

Importing the package does no work: every public name below is imported on first use (module
``__getattr__``), so ``import runsim`` loads neither the C++ core nor MuJoCo. How to drive the
planner, the QP, the whole-body controller and the closed loop from a script: docs/api.md.

=====================  ===============================================================
C++ core               ``RunningPlanner``, ``PlannerParams``, ``PlannerInput``, ``Foot``,
                       ``PlannerStatus``, ``QpSolver``, ``QpSettings``, ``QpStatus``,
                       ``WholeBodyController``, ``WbcModel``, ``WbcSettings``, ``WbcStatus``, ``WbcFoot``,
                       ``FootMode`` (``runsim._core``)
configs                ``PlannerConfig``, ``PointMassConfig``, ``DivergenceConfig``,
                       ``WbcConfig``, ``SimConfig``, ``StandConfig``, ``SwingConfig``,
                       ``MujocoRunConfig``, ``load_config``, ``from_dict``, ``ConfigError``,
                       ``make_planner_params``, ``wbc_settings``
simulation             ``simulate_pointmass``, ``simulate_run``, ``ClosedLoop``, ``load_model``,
                       ``standing_qpos``, ``wbc_model_arguments``
analysis               ``DivergenceDetector``, ``FallDetector``, ``steps_from_log``
records                ``TickLog``, ``load_log``, ``plot_log``
=====================  ===============================================================
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: public name -> (module, attribute)
_LAZY: dict[str, tuple[str, str]] = {
    # C++ core
    "RunningPlanner": ("runsim._core.planner", "RunningPlanner"),
    "PlannerParams": ("runsim._core.planner", "PlannerParams"),
    "PlannerInput": ("runsim._core.planner", "PlannerInput"),
    "PlannerStatus": ("runsim._core.planner", "PlannerStatus"),
    "Foot": ("runsim._core.planner", "Foot"),
    "QpSolver": ("runsim._core.qp", "QpSolver"),
    "QpSettings": ("runsim._core.qp", "QpSettings"),
    "QpStatus": ("runsim._core.qp", "QpStatus"),
    "WholeBodyController": ("runsim._core.wbc", "WholeBodyController"),
    "WbcModel": ("runsim._core.wbc", "WbcModel"),
    "WbcSettings": ("runsim._core.wbc", "WbcSettings"),
    "WbcStatus": ("runsim._core.wbc", "WbcStatus"),
    "WbcFoot": ("runsim._core.wbc", "Foot"),
    "FootMode": ("runsim._core.wbc", "FootMode"),
    # configs
    "ConfigError": ("runsim.config.base", "ConfigError"),
    "load_config": ("runsim.config.base", "load_config"),
    "from_dict": ("runsim.config.base", "from_dict"),
    "PlannerConfig": ("runsim.config.planner", "PlannerConfig"),
    "PointMassConfig": ("runsim.config.planner", "PointMassConfig"),
    "DivergenceConfig": ("runsim.config.planner", "DivergenceConfig"),
    "make_planner_params": ("runsim.config.planner", "make_planner_params"),
    "WbcConfig": ("runsim.config.wbc", "WbcConfig"),
    "SimConfig": ("runsim.config.wbc", "SimConfig"),
    "StandConfig": ("runsim.config.wbc", "StandConfig"),
    "SwingConfig": ("runsim.config.wbc", "SwingConfig"),
    "wbc_settings": ("runsim.config.wbc", "to_settings"),
    "MujocoRunConfig": ("runsim.sim.mujoco_run", "MujocoRunConfig"),
    # simulation
    "simulate_pointmass": ("runsim.sim.pointmass", "simulate"),
    "simulate_run": ("runsim.sim.mujoco_run", "simulate"),
    "ClosedLoop": ("runsim.sim.wbc_sim", "ClosedLoop"),
    "load_model": ("runsim.sim.robot", "load_model"),
    "standing_qpos": ("runsim.sim.robot", "standing_qpos"),
    "wbc_model_arguments": ("runsim.sim.robot", "wbc_model_arguments"),
    # analysis
    "DivergenceDetector": ("runsim.analysis.metrics", "DivergenceDetector"),
    "FallDetector": ("runsim.analysis.falls", "FallDetector"),
    "steps_from_log": ("runsim.analysis.metrics", "steps_from_log"),
    # records
    "TickLog": ("runsim.record.log", "TickLog"),
    "load_log": ("runsim.record.log", "load_log"),
    "plot_log": ("runsim.plots.by_kind", "plot_log"),
}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    try:
        module, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'runsim' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value  # the next access does not come here
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
