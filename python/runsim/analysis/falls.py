"""Fall detection for one's own MuJoCo loops: the rules of docs/metrics.md ("Fell"), on MjData.

The robot has fallen at the first state where any of these holds (the defaults of
:class:`runsim.sim.mujoco_run.FallConfig`, the same rules the ``runsim mujoco run`` loop stops at):

* the state is not finite;
* the base (torso) origin is below ``fall_height_m`` (0.6 m);
* the torso's z axis is tilted more than ``fall_tilt_deg`` (35 deg) from the vertical;
* a geom other than the two soles touches the floor (``body_contact``): the torso, pelvis,
  hips, thighs, leg-length rods, femurs and knees collide with the floor for this
  (python/runsim/models/kangaroo.xml, class "body").

Example::

    detector = FallDetector(m)            # m: runsim.sim.robot.load_model()
    ...
    mujoco.mj_step(m, d)
    why = detector.check(d)               # "" while standing or running
    if why:
        print("fell:", why)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["FallDetector", "floor_contacts"]


def floor_contacts(m: Any, d: Any) -> tuple[list[bool], list[str]]:
    """([left sole touches the floor, right sole touches], names of the bodies of the other geoms
    touching the floor) from ``d.contact`` (after mj_forward / mj_step)."""
    import mujoco

    floor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    soles = (mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "sole_l"),
             mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "sole_r"))
    on = [False, False]
    others: list[str] = []
    for i in range(d.ncon):
        g1, g2 = int(d.contact.geom[i, 0]), int(d.contact.geom[i, 1])
        if floor not in (g1, g2):
            continue
        g = g2 if g1 == floor else g1
        if g in soles:
            on[soles.index(g)] = True
        else:
            name = m.body(int(m.geom_bodyid[g])).name
            if name not in others:
                others.append(name)
    return on, others


class FallDetector:
    """The fall rules of the module docstring for a model ``m``; ``check(d)`` returns why or ''."""

    def __init__(self, m: Any, cfg: Any = None) -> None:
        import mujoco

        from runsim.sim.mujoco_run import FallConfig

        self.m = m
        self.cfg = cfg if cfg is not None else FallConfig()
        self.base = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base")
        if self.base < 0:
            raise ValueError("model: no body named 'base' (the torso)")

    def check(self, d: Any) -> str:
        """Why the state in ``d`` is a fall (one line), or '' if it is not."""
        c = self.cfg
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            return "non-finite state"
        z = float(d.xpos[self.base, 2])
        if z < c.fall_height_m:
            return f"base height {z:.3f} m below {c.fall_height_m} m"
        tilt = math.degrees(math.acos(min(1.0, max(-1.0, float(d.xmat[self.base, 8])))))
        if tilt > c.fall_tilt_deg:
            return f"torso tilt {tilt:.1f} deg above {c.fall_tilt_deg} deg"
        if c.body_contact:
            _, others = floor_contacts(self.m, d)
            if others:
                return f"{', '.join(others)} touch{'es' if len(others) == 1 else ''} the floor"
        return ""
