"""DCM walking planner config section, built from the C++ ``WalkingParams`` field table.

One key per ``WalkingParams`` field (same name, default, range and doc, from
``WalkingParams.fields()``; ``v_ref`` is spelled ``v_ref_mps``) except the tick ``dt_s``, which is
the run's time step. The C++ side also checks that the phase times are whole ticks.
"""

from __future__ import annotations

from typing import Any

from runsim._core import planner as _planner_core
from runsim.config.cxx import cxx_section, to_params

__all__ = ["WalkingConfig", "WALKING_DERIVED", "make_walking_params"]

#: WalkingParams fields that are not config keys -> the key they are derived from.
WALKING_DERIVED = {"dt_s": "sim.dt_s"}

#: DCM walking (Englsberger et al., Egle et al.; thesis [5], [26]), SI units.
WalkingConfig = cxx_section(
    "WalkingConfig", _planner_core.WalkingParams.fields(), module=__name__,
    doc="DCM walking planner. SI units. Built from the C++ WalkingParams table (runsim.config.cxx).",
    derived=WALKING_DERIVED,
)


def make_walking_params(cfg: Any, dt_s: float):  # -> runsim._core.planner.WalkingParams
    """The C++ WalkingParams of a WalkingConfig (every key; dt_s from the run's time step)."""
    p = to_params(cfg, _planner_core.WalkingParams())
    p.dt_s = dt_s
    return p
