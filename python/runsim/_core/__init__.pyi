"""
runsim C++ core: dense active-set QP, running planner, whole-body controller.
"""
from __future__ import annotations
from . import qp
from . import planner
from . import wbc
from . import control
from . import mujoco
__all__: list[str] = ['control', 'mujoco', 'planner', 'qp', 'wbc']
