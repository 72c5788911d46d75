"""runsim: real-time humanoid running (CoM planner with optimal footstep and CoP adaptation,
whole-body control) driven from Python, with MuJoCo as the simulator.

Importing the package does no work: the C++ core is ``runsim._core``; the simulator front ends
(:mod:`runsim.pointmass`, :mod:`runsim.wbc_sim`) import MuJoCo only when used.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
