"""Model errors, sensing noise and actuation delay for robustness runs (``[perturb]`` of a run config).

:class:`PerturbConfig` is the ``perturb`` group of ``MujocoRunConfig``. Its defaults change
nothing. Three hooks apply it; each has one job and is the reference for the C++ closed loop:

* :func:`apply_model_perturbation` (``m``, cfg) edits the **simulated** robot's MjModel right
  after it is loaded and before its MjData is made: every body's mass and inertia times
  ``mass_scale``, the torso (base body) CoM moved by ``torso_com_offset_m`` (in the body frame),
  the sliding friction of the floor and of both soles times ``floor_friction`` (a factor on
  ``sim.floor_friction``, which the controller knows; MuJoCo takes the larger of two geoms'
  coefficients, so both sides are scaled), then ``mj_setConst`` so that
  the subtree masses agree. The controller must not see this model: its WbcModel mass, mass
  matrix, bias forces, Jacobians and CoM estimate come from the nominal model (an unperturbed
  copy stepped to the same qpos/qvel), which is what "unknown to the controller" means.
* :class:`SensingNoise` adds white Gaussian noise (``com_noise_m``, ``com_vel_noise_mps`` per
  axis, from ``numpy.random.default_rng(seed)``) to the CoM position and velocity that the
  planner is given each tick; applied by the closed loop.
* :class:`ActuationDelay` applies the torques of tick k at tick k + ``actuation_delay_ticks``
  (the first command is held for the first ticks); applied by the closed loop.

Nothing here allocates per tick (the noise and the delay write into buffers made once).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from runsim.config.base import spec

__all__ = ["PerturbConfig", "apply_model_perturbation", "SensingNoise", "ActuationDelay", "is_nominal"]


@dataclasses.dataclass(frozen=True)
class PerturbConfig:
    """Errors of the simulated robot that the controller does not know (module docstring)."""

    mass_scale: float = spec(1.0, gt=0.0, max=10.0,
                             doc="every body's mass and inertia times this (model mass error; 1 = none)")
    torso_com_offset_m: tuple[float, ...] = spec((0.0, 0.0, 0.0), length=3, min=-0.5, max=0.5,
                                                 doc="torso (base body) CoM shift in its own frame, m")
    floor_friction: float = spec(1.0, gt=0.0, max=5.0,
                                 doc="factor on the sliding friction of the floor and both soles (sim.floor_friction, "
                                     "which the WBC knows; 1 = none)")
    com_noise_m: float = spec(0.0, min=0.0, max=1.0,
                              doc="std of white noise on the measured CoM position, per axis, m (applied by the closed loop)")
    com_vel_noise_mps: float = spec(0.0, min=0.0, max=10.0,
                                    doc="std of white noise on the measured CoM velocity, per axis, m/s (applied by the closed loop)")
    actuation_delay_ticks: int = spec(0, min=0, max=100,
                                      doc="torques of tick k act at tick k + this (applied by the closed loop)")
    seed: int = spec(0, min=0, doc="seed of the sensing noise")

    def model_changed(self) -> bool:
        return self.mass_scale != 1.0 or any(self.torso_com_offset_m) or self.floor_friction != 1.0

    def loop_changed(self) -> bool:
        return self.com_noise_m > 0.0 or self.com_vel_noise_mps > 0.0 or self.actuation_delay_ticks > 0


def is_nominal(cfg: PerturbConfig) -> bool:
    """True when the config perturbs nothing."""
    return not (cfg.model_changed() or cfg.loop_changed())


def apply_model_perturbation(m: Any, cfg: PerturbConfig) -> dict[str, Any]:
    """Edit the simulated robot's ``mujoco.MjModel`` in place (module docstring); call it after
    ``robot.load_model`` and before ``mujoco.MjData(m)``. Returns what it did (for the log's attrs):
    ``{"mass_kg": [nominal, perturbed], "torso_com_offset_m", "floor_friction"}``."""
    import mujoco

    base = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "base"))
    floor = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "floor"))
    soles = [int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, n)) for n in ("sole_l", "sole_r")]
    if min(base, floor, *soles) < 0:
        raise ValueError("model: apply_model_perturbation needs the body 'base' and the geoms 'floor', 'sole_l', 'sole_r'")
    nominal = float(np.sum(m.body_mass))
    if cfg.mass_scale != 1.0:
        m.body_mass[:] *= cfg.mass_scale
        m.body_inertia[:] *= cfg.mass_scale
    if any(cfg.torso_com_offset_m):
        m.body_ipos[base] += np.asarray(cfg.torso_com_offset_m, dtype=float)
    if cfg.floor_friction != 1.0:
        for g in (floor, *soles):
            m.geom_friction[g, 0] *= cfg.floor_friction
    if cfg.model_changed():
        mujoco.mj_setConst(m, mujoco.MjData(m))  # body_subtreemass etc. from the new masses
    return {"mass_kg": [nominal, float(np.sum(m.body_mass))], "torso_com_offset_m": list(cfg.torso_com_offset_m),
            "floor_friction": cfg.floor_friction}


class SensingNoise:
    """Noise on the measured CoM position and velocity (module docstring).

    ``measure(com, com_vel)`` returns views of two internal buffers holding com + n_p and
    com_vel + n_v; the next call overwrites them."""

    def __init__(self, cfg: PerturbConfig) -> None:
        self.sd_p, self.sd_v = cfg.com_noise_m, cfg.com_vel_noise_mps
        self.rng = np.random.default_rng(cfg.seed)
        self.com = np.zeros(3)
        self.com_vel = np.zeros(3)
        self._n = np.zeros(6)

    def measure(self, com: np.ndarray, com_vel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self.rng.standard_normal(out=self._n)
        np.multiply(self._n[:3], self.sd_p, out=self.com)
        self.com += com
        np.multiply(self._n[3:], self.sd_v, out=self.com_vel)
        self.com_vel += com_vel
        return self.com, self.com_vel


class ActuationDelay:
    """A ring buffer of ``actuation_delay_ticks`` torque commands (module docstring).

    ``apply(tau)`` stores this tick's command and returns (a view of) the one to apply now."""

    def __init__(self, cfg: PerturbConfig, n_u: int) -> None:
        self.n = cfg.actuation_delay_ticks
        self.buf = np.zeros((self.n + 1, n_u))
        self.k = 0

    def apply(self, tau: np.ndarray) -> np.ndarray:
        if self.n == 0:
            return tau
        if self.k == 0:
            self.buf[:] = tau  # the first command is held until the delay has passed
        slot = self.k % (self.n + 1)
        self.buf[slot] = tau
        self.k += 1
        return self.buf[self.k % (self.n + 1)]
