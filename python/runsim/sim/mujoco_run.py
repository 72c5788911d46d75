"""Closed-loop running of the Kangaroo-like biped in MuJoCo from a standstill (thesis ch. 7, Fig. 7.1).

One control tick at 1 kHz (``RunLoop.tick``)::

    mj_step1                      kinematics, M, bias forces, contacts at the current state
    gather                        controller inputs (runsim.robot.DynamicsGatherer)
    planner.update(t, c, cdot, a_ref(t - dt), feet)
                                  measured CoM position c = d.subtree_com[0] and velocity
                                  cdot = d.subtree_linvel[0] (mj_subtreeVel), the measured foot
                                  points (sole centres), and the *reference* CoM acceleration
                                  of the previous tick fed back as the measured one (thesis
                                  ch. 7: accelerometers are noisy); zero at t = 0 (a_ini, A.4)
    contact switching             planned contact flags + MuJoCo's sole/floor contacts
    wbc.update                    CoM acceleration, swing-foot and torso references
    ctrl = tau; mj_step2          MuJoCo integrates exactly the torques of that tick

Start (standstill): the robot stands on both feet; the planner is reset at t = 0 to the
touch-down of the left foot (phase 1 in stance) with the right foot lifting, exactly as in the
point-mass runs. The right foot's WBC mode switches to swing at the first tick, so its forces
ramp to zero over ``wbc.ramp_time_s`` while the CoM, which starts between the feet, is
accelerated over the left foot's CoP box by the planner.

Contact switching (our choice; the thesis says only that the contacts follow the planner's
phases). Per foot, a small state machine (:class:`ContactSwitch`):

* stance -> swing when the planner's planned contact of that foot turns false (take-off);
  lift-off time t_lo;
* swing -> stance at the *actual* touch-down: a sole geom touches the floor in MuJoCo (early or
  on time), accepted only after ``contact.early_fraction`` of the planned swing has elapsed so
  that the lifting foot's last contact does not count;
* landing (ours): the descending half of the swing's z reference ends at the floor height at
  the planned touch-down with a downward speed ``contact.landing_velocity_mps`` (0.8 m/s, about
  the body's own vertical speed at touch-down, g T_f / 2 = 0.93 m/s at 2 Hz) instead of the
  planner's rest-to-rest quintic (eq. 3.32), whose slow tail (3 mm above the floor 60 ms
  before landing) let the soft contact close 37-63 ms early while the planner still moved the
  target (:meth:`RunLoop._landing_z`); 0 restores the planner's profile;
* a late foot (planned touch-down passed, no contact yet) keeps its swing task: the reference
  stays at the target in x, y and keeps descending in z at max(``contact.late_descent_mps``,
  ``contact.landing_velocity_mps``); if
  contact still has not happened ``contact.late_timeout_s`` after the planned touch-down the
  foot is switched to stance anyway (counted in the results).

The planner's own clock is not changed by an early or late touch-down: it captures the stance
foot at its planned touch-down tick (fixed timing, thesis 3.3.1) from the measured foot point.

The swing weight rises linearly from ``w_swing_min`` at lift-off to ``w_swing_max`` at the
planned touch-down (thesis ch. 7: alpha_ft,min -> alpha_ft,max; the MuJoCo run's w_swing_max is
1000, not Table A.5's 400, see below).

Horizontal swing reference (ours, ``contact.swing_xy``, :meth:`RunLoop._swing_xy`): in the flight
after its lift-off a swing foot cannot be brought forward (no contact), so at the other foot's
touch-down it is ~10 cm behind the planner's quintic and its PD catch-up used to be paid by the
stance foot in the next ~110 ms. With ``blend`` (default) the x, y reference restarts at the
measured foot position and velocity at the first tick of the other foot's planned contact and
blends back into the planner's by the planned touch-down (docs/mujoco_run.md, "Fix: the swing's
horizontal reference"); ``planner`` restores the planner's quintic.
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from runsim.config.base import spec
from runsim.config.planner import PlannerConfig, make_planner_params
from runsim.config.wbc import SimConfig, WbcConfig
from runsim.record.interrupt import INTERRUPTED, poll

__all__ = ["RobotPlannerConfig", "ContactConfig", "FallConfig", "PushConfig", "PlannerSwitchConfig", "MujocoRunConfig", "ContactSwitch", "RunLoop",
           "simulate", "run_channels", "RunOutcome", "plot_run", "run_main", "view"]


@dataclasses.dataclass(frozen=True)
class RobotPlannerConfig(PlannerConfig):
    """Planner config with the chapter-7 defaults of Table A.3 (2 Hz, 62 % stance, n = 5,
    chidot_TO,n,des = [0.2, 0] m/s, footstep/CoP QP with alpha_ft,1 = 1e4 in flight / 0 in stance)."""

    mass_kg: float = spec(41.21, gt=0.0, doc="the model's total mass (kangaroo.md; the thesis rounds to 40 kg); "
                          "only scales the logged leg force, the WBC uses the model's mass")
    step_frequency_hz: float = spec(2.0, gt=0.0, max=10.0, doc="Table A.3: 2 Hz")
    z_td_des_m: float = spec(0.76, gt=0.0, max=3.0,
                             doc="desired touch-down CoM height; Table A.3 has 0.83 m, which our model cannot "
                                 "reach from a standstill (docs/mujoco_run.md): the first stance must rise "
                                 "~0.12 m above its start and the straight legs carry the CoM only to ~0.86 m")
    stance_fraction: float = spec(0.62, gt=0.0, lt=1.0, doc="Table A.3: 62 %")
    chidot_to_n_des_mps: tuple[float, ...] = spec((0.2, 0.0), length=2, min=-5.0, max=5.0,
                                                  doc="Table A.3: [0.2, 0] m/s")
    footstep_mode: str = spec("optimal", choices=("analytic", "optimal"), doc="ch. 7: optimal footsteps")
    min_replan_stance_s: float = spec(0.01, min=0.0, doc="no re-planning in the last part of a stance (planner guard)")


@dataclasses.dataclass(frozen=True)
class ContactConfig:
    """Contact switching between the planner's phases and MuJoCo's contacts (module docstring)."""

    early_touchdown: bool = spec(True, doc="switch a swing foot to stance at its first sole/floor contact")
    early_fraction: float = spec(0.5, min=0.0, max=1.0,
                                 doc="contacts count only after this fraction of the planned swing (descending half)")
    late_descent_mps: float = spec(0.3, min=0.0, max=5.0, doc="a late foot keeps descending at this speed")
    late_timeout_s: float = spec(0.05, min=0.0, max=0.5, doc="a foot still in the air this long after the planned touch-down is switched to stance")
    landing_velocity_mps: float = spec(0.8, min=0.0, max=2.0,
                                       doc="downward foot speed at the planned touch-down: the descending half of the "
                                           "swing's z reference becomes a quintic ending at the floor with this speed "
                                           "(0: the planner's quintic, which ends at rest and creeps in)")
    swing_xy: str = spec("blend", choices=("planner", "blend", "rebase"),
                         doc="horizontal swing reference (module docstring, RunLoop._swing_xy): planner = the "
                             "planner's quintic; blend = at the other foot's planned touch-down the reference "
                             "restarts at the measured foot position and velocity and blends back (quintic offset) "
                             "into the planner's by swing_xy_lead_s before the planned touch-down; rebase = from "
                             "that tick a quintic re-planned each tick from its own state to the planner's target")
    swing_xy_lead_s: float = spec(0.0, min=0.0, max=0.3,
                                  doc="blend/rebase: the offset / quintic ends this long before the planned touch-down")


@dataclasses.dataclass(frozen=True)
class FallConfig:
    """When the robot has fallen (docs/metrics.md); the run stops at the first such tick."""

    fall_height_m: float = spec(0.6, min=0.0, doc="base (torso) origin below this height (as runsim.wbc_sim)")
    fall_tilt_deg: float = spec(35.0, gt=0.0, max=180.0,
                                doc="torso z axis tilted more than this from vertical (wbc_sim: 0.6 rad)")
    body_contact: bool = spec(True, doc="any geom other than the two soles touching the floor is a fall")


@dataclasses.dataclass(frozen=True)
class PushConfig:
    """A push on the torso while running (thesis 7.1): a constant world-frame horizontal force
    ``d.xfrc_applied[base, :3]`` at the base body's CoM for ``duration_s``, starting at the middle
    of a stance of ``stance_foot`` by the planner's phase clock: the first tick at or after
    ``after_s`` at which phase 1 is that foot's stance and t_p,1 >= T_f + T_s / 2 (a stance that
    has passed its middle at ``after_s`` is skipped). The WBC and the planner are not told."""

    force_n: float = spec(0.0, min=0.0, max=1.0e5, doc="push magnitude |F|, N (0: no push)")
    angle_deg: float = spec(0.0, min=-360.0, max=360.0,
                            doc="direction of the force in the horizontal plane: 0 = +x (forward, the running "
                                "direction), 90 = +y (to the robot's left), counter-clockwise seen from above")
    duration_s: float = spec(0.2, gt=0.0, max=10.0, doc="push duration dt, s (thesis: 0.2 s and 0.8 s)")
    stance_foot: str = spec("left", choices=("left", "right"), doc="the push starts in the middle of this foot's stance")
    after_s: float = spec(3.0, min=0.0, doc="earliest push start, s (the gait has converged: 3.0 s at 2 Hz)")

    def force_vector(self) -> np.ndarray:
        """The world-frame force (3,), N."""
        a = math.radians(self.angle_deg)
        f = np.array([self.force_n * math.cos(a), self.force_n * math.sin(a), 0.0])
        f[np.abs(f) < 1e-12 * self.force_n] = 0.0  # exact zeros at multiples of 90 deg
        return f


@dataclasses.dataclass(frozen=True)
class PlannerSwitchConfig:
    """Replace the planner once, at a left touch-down, by one with another ``cop_adaptation``
    (a locomotion transition as in thesis 7.2, which switches controllers at the beginning of the
    left stance). Used to run without CoP adaptation: from a standstill with the CoM between the
    feet the planner needs the CoP in the left foot's box to start (with the CoP fixed at the
    foot's centre the robot falls sideways at ~1.3 s), so it starts with CoP adaptation and
    switches once running. The new planner is reset at that tick from the measured state (the
    swing foot's spline restarts from its measured position); the phase timing is unchanged."""

    enabled: bool = spec(False)
    after_s: float = spec(1.0, min=0.0, doc="switch at the first left touch-down (planner clock) at or after this time")
    cop_adaptation: bool = spec(False, doc="cop_adaptation of the planner after the switch")


@dataclasses.dataclass(frozen=True)
class MujocoRunConfig:
    """``runsim mujoco run``: run from a standstill at planner.v_ref_mps (Tables A.3-A.5)."""

    name: str = spec("mujoco-run")
    duration_s: float = spec(20.0, gt=0.0, max=600.0)
    leg_length_m: float = spec(0.56, min=0.3, max=0.714,
                               doc="initial standing leg length (0.56 m: CoM at 0.72 m, so that the first "
                                   "stance's rise of ~0.11 m stays within the legs' reach)")
    video_fps: int = spec(25, min=1, max=120, doc="frames per second of --video; 25 or 50 divide the 1 kHz tick "
                          "exactly (runsim.record.video)")
    planner: RobotPlannerConfig = spec(RobotPlannerConfig())
    contact: ContactConfig = spec(ContactConfig())
    fall: FallConfig = spec(FallConfig())
    push: PushConfig = spec(PushConfig())
    planner_switch: PlannerSwitchConfig = spec(PlannerSwitchConfig())
    # w_swing_max 1000 instead of Table A.5's 400 (ours, docs/mujoco_run.md "Swing-foot reference"): with the
    # blended swing reference the landing foot otherwise overshoots its target in the last flight
    # (placement 21 mm, touch-downs 8.5 ms late); a [wbc] table in a TOML file rebuilds WbcConfig from its
    # own defaults, so the shipped mujoco_run*.toml files state it too
    wbc: WbcConfig = spec(WbcConfig(w_swing_max=1000.0))
    sim: SimConfig = spec(SimConfig())


class ContactSwitch:
    """Per-foot stance/swing state machine between planned and actual contacts (module docstring).

    ``step(t, planned, actual)`` returns the mode the WBC should have at time t: True = stance.
    Counters ``early``, ``late`` and ``forced`` count touch-downs that came before the planned
    one, after it (but within the timeout), and that had to be forced by the timeout.
    """

    def __init__(self, cfg: ContactConfig, stance: bool, dt_s: float) -> None:
        self.cfg = cfg
        self.stance = stance
        self.dt = dt_s
        self.t_lo = 0.0
        self.swing_time = 0.0
        self.t_td_planned = math.inf  # planned touch-down of the current swing (set when the plan says contact)
        self.t_td_actual = math.nan
        self.early = 0
        self.late = 0
        self.forced = 0
        self.touchdown_offsets_s: list[float] = []  # actual - planned touch-down time per landing

    def lift(self, t: float, swing_time: float) -> None:
        self.stance = False
        self.t_lo = t
        self.swing_time = swing_time
        self.t_td_planned = t + swing_time

    def step(self, t: float, planned: bool, actual: bool) -> bool:
        if self.stance:
            return True
        c = self.cfg
        elapsed = t - self.t_lo
        if actual and c.early_touchdown and elapsed >= c.early_fraction * self.swing_time:
            self._land(t, forced=False)
        elif not actual and t >= self.t_td_planned + c.late_timeout_s - 1e-12:
            self._land(t, forced=True)
        elif actual and not c.early_touchdown and planned:
            self._land(t, forced=False)
        return self.stance

    def _land(self, t: float, forced: bool) -> None:
        offset = t - self.t_td_planned
        self.touchdown_offsets_s.append(offset)
        if forced:
            self.forced += 1
        elif offset < -0.5 * self.dt:
            self.early += 1
        elif offset > 0.5 * self.dt:
            self.late += 1
        self.stance = True
        self.t_td_actual = t

    def progress(self, t: float) -> float:
        """Swing progress in [0, 1] for the time-varying swing weight."""
        if self.swing_time <= 0.0:
            return 1.0
        return min(max((t - self.t_lo) / self.swing_time, 0.0), 1.0)


def run_channels(n: int) -> dict[str, list[str]]:
    """Channels of a MuJoCo run log: the point-mass channels (docs/log_format.md) plus robot channels."""
    from runsim.sim.pointmass import log_channels

    ch = log_channels(n)
    xyz = ["x", "y", "z"]
    feet = [f"{foot}.{a}" for foot in ("left", "right") for a in xyz]
    joints = [f"{j}_{s}" for s in ("l", "r") for j in ("hip_yaw", "hip_pitch", "hip_roll", "leg_length",
                                                        "ankle_pitch", "ankle_roll")]
    corners = [f"{foot}{c}.{a}" for foot in ("l", "r") for c in range(1, 5) for a in ("fx", "fy", "fz")]
    ch.update({
        "qpos": [f"q{i}" for i in range(23)],
        "qvel": [f"v{i}" for i in range(22)],
        "torques": joints,
        "contact_forces": corners,
        "mujoco_contact_fz": ["left", "right"],
        "foot_pos": feet,
        "foot_contact_actual": ["left", "right"],
        "wbc_stance": ["left", "right"],
        "contact_scale": ["left", "right"],
        "wbc_status": ["status"],
        "qp_iterations": ["iterations"],
        "torso_tilt": ["rad"],
        "base_pos": xyz,
        "wbc_foot_ref": feet,
        "push_force": xyz,
    })
    return ch


class RunLoop:
    """MuJoCo + planner + whole-body controller, one 1 kHz tick at a time (module docstring)."""

    def __init__(self, cfg: MujocoRunConfig) -> None:
        import mujoco

        from runsim.sim import robot
        from runsim._core import planner as pcore
        from runsim.sim.wbc_sim import ClosedLoop

        self.cfg = cfg
        self._mj = mujoco
        self.pcore = pcore
        self.cl = ClosedLoop(cfg.wbc, cfg.sim, cfg.leg_length_m)
        self.m, self.d, self.g, self.ctrl = self.cl.m, self.cl.d, self.cl.gather, self.cl.ctrl
        self.dt = cfg.sim.control_dt_s
        pc = cfg.planner
        params = make_planner_params(pc, self.dt)
        # the foot point (sole centre) stands at this height above the floor (soft contact: ~ -0.5 mm)
        self.foot_height_m = float(np.mean(self.g.foot_pos[:, 2]))
        params.foot_height_m = self.foot_height_m
        params.z_floor_m = pc.z_floor_m
        params.min_replan_stance_s = pc.min_replan_stance_s
        self.planner = pcore.RunningPlanner(params)
        # planner switch (PlannerSwitchConfig): the second planner is built at set-up
        self._next_planner = None
        self.switched_at_s: float | None = None
        if cfg.planner_switch.enabled:
            p2 = make_planner_params(dataclasses.replace(pc, cop_adaptation=cfg.planner_switch.cop_adaptation), self.dt)
            p2.foot_height_m, p2.z_floor_m, p2.min_replan_stance_s = self.foot_height_m, pc.z_floor_m, pc.min_replan_stance_s
            self._next_planner = pcore.RunningPlanner(p2)
        # push (PushConfig): world-frame force on the base body's CoM in [push_k0, push_k0 + push_ticks)
        self.base_id = self.cl.base_id
        self.push_vec = cfg.push.force_vector()
        self.push_ticks = int(round(cfg.push.duration_s / self.dt)) if cfg.push.force_n > 0.0 else 0
        self.push_foot = 0 if cfg.push.stance_foot == "left" else 1
        self.push_k0: int | None = None
        self.push_now = np.zeros(3)  # force applied during this tick's integration
        self.n = pc.n_preview
        self.prow_size = self.planner.log_row_size()
        self.Ts, self.Tf = pc.stance_time_s, pc.flight_time_s
        self.sw = [ContactSwitch(cfg.contact, True, self.dt), ContactSwitch(cfg.contact, True, self.dt)]
        self.planned_prev = [True, True]
        self.acc_fb = np.zeros(3)  # a_ini = 0 (Table A.4)
        self.k = 0
        self.soles = np.array([self.m.geom("sole_l").id, self.m.geom("sole_r").id])
        self.floor = self.m.geom("floor").id
        if self.floor != 0:
            raise ValueError("model: the floor must be geom 0 (contact detection relies on it)")
        self.body_contact = False
        ng = self.m.ngeom
        code = np.full(ng, 4, dtype=np.int64)
        code[self.soles[0]], code[self.soles[1]], code[self.floor] = 1, 2, 0
        self._pair_code = np.zeros((ng, ng), dtype=np.int64)
        self._pair_code[self.floor, :] = code
        self._pair_code[:, self.floor] = code
        if not (np.all(self.m.geom_condim[self.soles] == 3) and self.m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL):
            raise ValueError("model: sole_normal_forces assumes condim 3 soles and pyramidal cones")
        self._edge = np.arange(4)
        self.eye = np.eye(3)
        self.zero3 = np.zeros(3)
        self.foot_ref = np.zeros((2, 3))
        self.foot_vel = np.zeros((2, 3))
        self.foot_acc = np.zeros((2, 3))
        self.v_land = cfg.contact.landing_velocity_mps
        # horizontal swing reference of ContactConfig.swing_xy (blend/rebase, RunLoop._swing_xy)
        self.xy_mode = cfg.contact.swing_xy
        self.xy_lead = cfg.contact.swing_xy_lead_s
        self.xy_on = [False, False]  # past the rebase tick of this swing
        self.xy_state = np.zeros((2, 3, 2))  # per foot (x, y): blend: offset p, v, a at te_r; rebase: own state
        self.xy_t0 = [0.0, 0.0]  # the rebase tick t_r
        self.xy_T = [0.0, 0.0]  # te_end - te_r
        self.xy_sref = [0.0, 0.0]  # rebase: reference time of the own state, minus te_r
        self._xy_tmp = np.zeros((3, 2))
        self.zero2 = np.zeros(2)
        # a late foot keeps descending, no slower than it arrived (no velocity jump at the plan)
        self.v_late = max(cfg.contact.late_descent_mps, self.v_land)
        self.z_apex = params.z_floor_m + self.foot_height_m + pc.swing_apex_height_m
        self.z_land = params.z_floor_m + self.foot_height_m
        self.actual = [True, True]
        self.feet = self.cl.feet
        # the WBC enums: runsim._core.wbc (the bindings' submodule) or, in older builds, runsim._core itself
        self.core = getattr(self.cl.core, "wbc", self.cl.core)
        del robot

    def contacts(self) -> tuple[list[bool], bool]:
        """([left sole touches the floor, right sole touches], another geom touches the floor).

        One table look-up per contact: ``_pair_code[g1, g2]`` is 1 (left sole with the floor),
        2 (right sole), 4 (any other geom with the floor), 0 (no floor); OR-ed over the contacts.
        """
        geom = self.d.contact.geom
        if geom.shape[0] == 0:
            return [False, False], False
        code = int(np.bitwise_or.reduce(self._pair_code[geom[:, 0], geom[:, 1]]))
        return [bool(code & 1), bool(code & 2)], bool(code & 4)

    def sole_normal_forces(self) -> np.ndarray:
        """MuJoCo's normal contact force on each sole (2,), N, from the last mj_step2.

        Pyramidal cones: the normal force of a contact is the sum of its pyramid-edge forces
        (MuJoCo's mju_decodePyramid), so it is read from efc_force without mj_contactForce
        (checked against mj_contactForce in tests/python/test_mujoco_run.py).
        """
        con = self.d.contact
        out = np.zeros(2)
        if con.geom.shape[0] == 0:
            return out
        other = con.geom.max(axis=1)
        # pyramidal cone, condim 3 (the model's): 2 (dim - 1) = 4 edge forces per contact
        edges = self.d.efc_force[con.efc_address[:, None] + self._edge]
        fn = edges.sum(axis=1)
        out[0] = fn[other == self.soles[0]].sum()
        out[1] = fn[other == self.soles[1]].sum()
        return out

    def _landing_z(self, sw: "ContactSwitch", t: float, pos: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> None:
        """Descending half of a swing with a touch-down speed v = landing_velocity_mps.

        The planner's references are evaluated at te = t + dt and its landing (contact flag on)
        is the first te >= t_land, i.e. te_land = sw.t_td_planned + dt. Over the second half
        H = T_swing / 2 the z reference runs from the apex (at rest) to the floor height at
        te_land with velocity -v and zero acceleration:
            z = z_a + (z_f - z_a) b(x) - v H c(x),  x = (te - te_land + H) / H,
            b = 10x^3 - 15x^4 + 6x^5,  c = -4x^3 + 7x^4 - 3x^5
        (b: the rest-to-rest quintic; c: c(0) = c'(0) = c''(0) = c(1) = c''(1) = 0, c'(1) = 1).
        c < 0 on (0, 1), so z stays above the floor until te_land; 20 ms before it the foot is
        still ~v * 20 ms up instead of ~0.1 mm (rest-to-rest), so contact comes at the plan.
        """
        H = 0.5 * sw.swing_time
        x = (t + self.dt - (sw.t_td_planned + self.dt - H)) / H
        if x <= 0.0:
            return
        if x >= 1.0:
            pos[2], vel[2], acc[2] = self.z_land, -self.v_land, 0.0
            return
        x2 = x * x
        x3 = x2 * x
        dz = self.z_land - self.z_apex
        vh = self.v_land * H
        b, db, ddb = x3 * (10 - 15 * x + 6 * x2), x2 * (30 - 60 * x + 30 * x2), x * (60 - 180 * x + 120 * x2)
        c, dc, ddc = x3 * (-4 + 7 * x - 3 * x2), x2 * (-12 + 28 * x - 15 * x2), x * (-24 + 84 * x - 60 * x2)
        pos[2] = self.z_apex + dz * b - vh * c
        vel[2] = (dz * db - vh * dc) / H
        acc[2] = (dz * ddb - vh * ddc) / (H * H)

    @staticmethod
    def _quintic_to_rest(p0: np.ndarray, v0: np.ndarray, a0: np.ndarray, p1: np.ndarray, T: float, s: float,
                         pos: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> None:
        """Quintic from (p0, v0, a0) at 0 to (p1, 0, 0) at T, evaluated at s in [0, T] into pos/vel/acc."""
        h = p1 - p0
        T2 = T * T
        c3 = (20.0 * h - 12.0 * v0 * T - 3.0 * a0 * T2) / (2.0 * T2 * T)
        c4 = (-30.0 * h + 16.0 * v0 * T + 3.0 * a0 * T2) / (2.0 * T2 * T2)
        c5 = (12.0 * h - 6.0 * v0 * T - a0 * T2) / (2.0 * T2 * T2 * T)
        pos[:] = p0 + s * (v0 + s * (0.5 * a0 + s * (c3 + s * (c4 + s * c5))))
        vel[:] = v0 + s * (a0 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))
        acc[:] = a0 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))

    def _swing_xy(self, f: int, sw: "ContactSwitch", t: float, prow: np.ndarray, pos: np.ndarray,
                  vel: np.ndarray, acc: np.ndarray) -> None:
        """Horizontal swing reference of ``contact.swing_xy`` = blend / rebase (x, y of pos/vel/acc).

        Until the other foot's planned contact begins (the flight after lift-off) the reference is
        the planner's. At the first tick t_r with the other foot's planned contact (its touch-down,
        or the lift-off itself when the other foot stands, e.g. the first step) the measured foot
        point p_m and velocity v_m = J_foot qdot (x, y) are taken; with te = t + dt (the planner's
        reference time) and te_end = t_td_planned + dt - swing_xy_lead_s:

        * blend: reference = planner's + d(te), with d the quintic from (p_m - p_ref, v_m - v_ref, 0)
          at te_r = t_r + dt to (0, 0, 0) at te_end (p_ref, v_ref: the planner's at t_r): the reference
          equals the measured state at t_r and is the planner's again from te_end on;
        * rebase: like the planner's own swing, a quintic re-planned each tick from its own state at
          the previous reference time to the planner's current target footstep x_tgt (footstep 1
          for phase 1's stance foot, else footstep 2; log row 39 + 2 k) with zero velocity and
          acceleration at te_end, starting from (p_m, v_m, 0) at t_r; x_tgt at rest after te_end.
        """
        o = 1 - f
        st = self.xy_state[f]
        if not self.xy_on[f]:
            if prow[30 + o] <= 0.5:
                return
            g = self.g
            st[0] = g.foot_pos[f, :2]
            st[1] = g.J_feet[6 * f: 6 * f + 2] @ g.d.qvel
            st[2] = 0.0
            self.xy_on[f] = True
            self.xy_t0[f] = t
            self.xy_T[f] = sw.t_td_planned - self.xy_lead - t
            if self.xy_mode == "blend":
                st[0] -= pos[:2]
                st[1] -= vel[:2]
        T, s = self.xy_T[f], t - self.xy_t0[f]
        tmp = self._xy_tmp
        if self.xy_mode == "blend":
            if T > 1e-9 and s < T:
                self._quintic_to_rest(st[0], st[1], st[2], self.zero2, T, s, tmp[0], tmp[1], tmp[2])
                pos[:2] += tmp[0]
                vel[:2] += tmp[1]
                acc[:2] += tmp[2]
            return
        k = 0 if f == int(round(prow[33])) else 1
        tgt = prow[39 + 2 * k: 41 + 2 * k]
        # rebase: own state st at reference time t_r + s_ref (s_ref = -dt at t_r: the measured state at t_r)
        s_ref = self.xy_sref[f] if s > 0.0 else -self.dt
        T_rem, ds = T - s_ref, s - s_ref
        if T_rem <= 1e-9 or s >= T:
            pos[:2], vel[:2], acc[:2] = tgt, 0.0, 0.0
        else:
            self._quintic_to_rest(st[0], st[1], st[2], tgt, T_rem, min(ds, T_rem), tmp[0], tmp[1], tmp[2])
            pos[:2], vel[:2], acc[:2] = tmp[0], tmp[1], tmp[2]
        st[0], st[1], st[2] = pos[:2], vel[:2], acc[:2]
        self.xy_sref[f] = s

    def tick(self, prow: np.ndarray) -> tuple[Any, Any]:
        """One control tick at t = k dt; writes the planner's log row into ``prow``."""
        mj, m, d, g = self._mj, self.m, self.d, self.g
        t = self.k * self.dt
        mj.mj_step1(m, d)
        g.gather()
        g.update_com_velocity()
        if self.k == 0:
            state = self.pcore.PlannerInput()
            state.com_pos, state.com_vel, state.com_acc, state.foot_pos = g.com, g.com_vel, self.acc_fb, g.foot_pos
            pst = self.planner.reset(0.0, state, self.pcore.Foot.LEFT)
        else:
            pst = self.planner.update_arrays(t, g.com, g.com_vel, self.acc_fb, g.foot_pos)
        self.planner.log_row(prow)
        sc = self.cfg.planner_switch
        if (self._next_planner is not None and t >= sc.after_s - 1e-9 and prow[32] > 0.5 and prow[33] < 0.5
                and prow[35] < self.Tf + 0.5 * self.dt):
            # the old planner's left touch-down tick: the new planner starts here (PlannerSwitchConfig)
            state = self.pcore.PlannerInput()
            state.com_pos, state.com_vel, state.com_acc, state.foot_pos = g.com, g.com_vel, self.acc_fb, g.foot_pos
            self.planner, self._next_planner = self._next_planner, None
            pst = self.planner.reset(t, state, self.pcore.Foot.LEFT)
            self.planner.log_row(prow)
            self.switched_at_s = t
        if (self.push_ticks and self.push_k0 is None and t >= self.cfg.push.after_s - 1e-9 and prow[32] > 0.5
                and int(round(prow[33])) == self.push_foot and prow[35] >= self.Tf + 0.5 * self.Ts - 0.5 * self.dt):
            self.push_k0 = self.k  # the middle of that stance by the planner's clock
        if self.push_k0 is not None and self.k < self.push_k0 + self.push_ticks:
            self.push_now[:] = self.push_vec
        else:
            self.push_now[:] = 0.0
        d.xfrc_applied[self.base_id, :3] = self.push_now
        self.acc_fb[:] = prow[6:9]  # the reference acceleration is fed back (thesis ch. 7)
        actual, self.body_contact = self.contacts()
        self.actual = actual
        ctrl, core = self.ctrl, self.core
        ctrl.set_com_acceleration(self.acc_fb)
        for f in range(2):
            planned = prow[30 + f] > 0.5
            sw = self.sw[f]
            if sw.stance and self.planned_prev[f] and not planned:
                first = self.k == 0
                sw.lift(t, self.Ts + self.Tf if first else self.Ts + 2.0 * self.Tf)
                ctrl.set_foot_mode(self.feet[f], core.FootMode.SWING)
            self.planned_prev[f] = planned
            if not sw.stance:
                if sw.step(t, planned, actual[f]):
                    self.xy_on[f] = False
                    ctrl.set_foot_mode(self.feet[f], core.FootMode.STANCE)
                    continue
                pos = self.foot_ref[f]
                vel = self.foot_vel[f]
                acc = self.foot_acc[f]
                pos[:] = prow[12 + 3 * f: 15 + 3 * f]
                vel[:] = prow[18 + 3 * f: 21 + 3 * f]
                acc[:] = prow[24 + 3 * f: 27 + 3 * f]
                if self.xy_mode != "planner":
                    self._swing_xy(f, sw, t, prow, pos, vel, acc)
                if self.v_land > 0.0:
                    self._landing_z(sw, t, pos, vel, acc)
                late = t - sw.t_td_planned
                if late > 0.0:  # late touch-down: keep descending (module docstring)
                    pos[2] -= self.v_late * late
                    vel[2] = -self.v_late
                    acc[2] = 0.0
                ctrl.set_foot_reference(self.feet[f], pos, vel, acc, self.eye, sw.progress(t))
        wst = ctrl.update(*g.update_args())
        d.ctrl[:] = ctrl.tau
        mj.mj_step2(m, d)
        for _ in range(self.cfg.sim.substeps - 1):
            mj.mj_step(m, d)
        self.k += 1
        return pst, wst


@dataclasses.dataclass
class RunOutcome:
    """What :func:`simulate` returns: the log, why it stopped, frames for the video, timing."""

    log: Any  # runsim.record.TickLog
    fell: bool
    fell_at_s: float | None
    reason: str
    frames: np.ndarray  # (n_frames, nq) at cfg.video_fps
    wall_s: float
    switches: list[ContactSwitch]
    tau_max: np.ndarray
    foot_height_m: float
    model_mass_kg: float
    extra: dict[str, Any] = dataclasses.field(default_factory=dict)


def push_info(cfg: MujocoRunConfig, loop: RunLoop) -> dict[str, Any]:
    """The push and planner switch of a run as log attributes / results (None where absent)."""
    p = cfg.push
    k0 = loop.push_k0
    return {
        "push_force_n": [float(v) for v in loop.push_vec] if loop.push_ticks else None,
        "push_angle_deg": p.angle_deg if loop.push_ticks else None,
        "push_duration_s": loop.push_ticks * loop.dt if loop.push_ticks else None,
        "push_impulse_ns": p.force_n * loop.push_ticks * loop.dt if loop.push_ticks else None,
        "push_stance_foot": p.stance_foot if loop.push_ticks else None,
        "push_start_s": None if k0 is None else k0 * loop.dt,
        "push_end_s": None if k0 is None else (k0 + loop.push_ticks) * loop.dt,
        "planner_switch_s": loop.switched_at_s,
        "cop_adaptation_after_switch": cfg.planner_switch.cop_adaptation if loop.switched_at_s is not None else None,
    }


def _fall_reason(cfg: FallConfig, loop: RunLoop) -> str:
    d = loop.d
    if not np.all(np.isfinite(d.qpos)):
        return "non-finite state"
    if d.qpos[2] < cfg.fall_height_m:
        return f"base height {d.qpos[2]:.3f} m below {cfg.fall_height_m} m"
    tilt = math.degrees(math.acos(min(1.0, max(-1.0, float(loop.g.torso_rot[2, 2])))))
    if tilt > cfg.fall_tilt_deg:
        return f"torso tilt {tilt:.1f} deg above {cfg.fall_tilt_deg} deg"
    if cfg.body_contact and loop.body_contact:
        return "a geom other than the soles touches the floor"
    return ""


def simulate(cfg: MujocoRunConfig, log: Any = None, *, record_frames: bool = True) -> RunOutcome:
    """Run the closed loop for cfg.duration_s (stopping at a fall); fill a TickLog (run_channels)."""
    from runsim.record.log import TickLog

    loop = RunLoop(cfg)
    dt = loop.dt
    n_steps = int(round(cfg.duration_s / dt))
    n = loop.n
    if log is None:
        log = TickLog(n_steps, run_channels(n), attrs={
            "dt_s": dt, "n_preview": n, "kind": "mujoco", "v_ref_mps": list(cfg.planner.v_ref_mps),
            "gait": cfg.planner.gait, "torque_limits": cfg.wbc.torque_limits,
            "z_td_des_m": cfg.planner.z_td_des_m, "foot_height_m": loop.foot_height_m})
    # raw per-tick buffers, filled in the loop and turned into channels at the end (cheap per tick)
    P = np.zeros((n_steps, loop.prow_size))
    com = np.zeros((n_steps, 3))
    com_vel = np.zeros((n_steps, 3))
    com_acc = np.zeros((n_steps, 3))
    qpos = np.zeros((n_steps, loop.m.nq))
    qvel = np.zeros((n_steps, loop.m.nv))
    tau = np.zeros((n_steps, 12))
    fc = np.zeros((n_steps, 24))
    fz_mj = np.zeros((n_steps, 2))
    feet = np.zeros((n_steps, 6))
    act = np.zeros((n_steps, 2))
    wst = np.zeros((n_steps, 2))
    scale = np.zeros((n_steps, 2))
    wstat = np.zeros(n_steps)
    qpit = np.zeros(n_steps)
    tilt = np.zeros(n_steps)
    wref = np.zeros((n_steps, 6))
    push = np.zeros((n_steps, 3))
    frame_every = max(1, int(round(1.0 / (cfg.video_fps * dt))))
    frames = []
    fell, fell_at, reason = False, None, "completed"
    rows = 0
    g, d, ctrl = loop.g, loop.d, loop.ctrl
    left, right = loop.feet
    t0 = time.perf_counter()
    try:
        for k in range(n_steps):
            if record_frames and k % frame_every == 0:
                frames.append(d.qpos.copy())
            com_acc[k] = loop.acc_fb  # fed back at this tick (reference of the previous tick)
            qpos[k] = d.qpos
            qvel[k] = d.qvel
            _, ws = loop.tick(P[k])
            com[k] = g.com
            com_vel[k] = g.com_vel
            feet[k] = g.foot_pos.reshape(-1)
            tau[k] = ctrl.tau
            fc[k] = ctrl.contact_forces
            fz_mj[k] = loop.sole_normal_forces()
            act[k] = loop.actual
            wst[k] = (loop.sw[0].stance, loop.sw[1].stance)
            scale[k] = (ctrl.contact_scale(left), ctrl.contact_scale(right))
            wstat[k] = int(ws)
            qpit[k] = ctrl.qp_iterations
            tilt[k] = math.acos(min(1.0, max(-1.0, float(g.torso_rot[2, 2]))))
            wref[k] = loop.foot_ref.reshape(-1)
            push[k] = loop.push_now
            rows = k + 1
            why = _fall_reason(cfg.fall, loop)
            if why:
                fell, fell_at, reason = True, (k + 1) * dt, why
                break
            if poll(k + 1):  # SIGINT/SIGTERM under the CLI (runsim.record.interrupt): stop at this tick boundary
                reason = INTERRUPTED
                break
    finally:
        wall = time.perf_counter() - t0
        r = slice(0, rows)
        D = log.data
        D["t"][r, 0] = np.arange(rows) * dt
        D["status"][r, 0] = P[r, 38]
        D["com_pos"][r], D["com_vel"][r], D["com_acc"][r] = com[r], com_vel[r], com_acc[r]
        D["ref_com_pos"][r], D["ref_com_vel"][r], D["ref_com_acc"][r] = P[r, 0:3], P[r, 3:6], P[r, 6:9]
        D["leg_force"][r] = P[r, 9:12]
        D["ref_foot_pos"][r], D["ref_foot_vel"][r], D["ref_foot_acc"][r] = P[r, 12:18], P[r, 18:24], P[r, 24:30]
        D["foot_contact"][r] = P[r, 30:32]
        D["subphase"][r, 0], D["stance_foot"][r, 0] = P[r, 32], P[r, 33]
        D["phase_count"][r, 0], D["phase_time"][r, 0] = P[r, 34], P[r, 35]
        D["cop"][r] = P[r, 36:38]
        # planner log row after its 39 scalars, grouped by quantity (RunningPlanner.log_row_names):
        # target_i (x, y), desired_i (x, y), touch-down_i (x y z xd yd zd), take-off_i (same)
        i2, i6 = 39 + 2 * np.arange(n), 39 + 6 * np.arange(n)
        D["footstep_target"][r] = np.concatenate([P[r][:, i2], P[r][:, i2 + 1]], axis=1)
        D["footstep_desired"][r] = np.concatenate([P[r][:, i2 + 2 * n], P[r][:, i2 + 2 * n + 1]], axis=1)
        D["touch_down"][r] = np.concatenate([P[r][:, i6 + 4 * n + j] for j in range(6)], axis=1)
        D["take_off"][r] = np.concatenate([P[r][:, i6 + 10 * n + j] for j in range(6)], axis=1)
        D["qpos"][r], D["qvel"][r] = qpos[r], qvel[r]
        D["torques"][r], D["contact_forces"][r], D["mujoco_contact_fz"][r] = tau[r], fc[r], fz_mj[r]
        D["foot_pos"][r], D["foot_contact_actual"][r], D["wbc_stance"][r] = feet[r], act[r], wst[r]
        D["contact_scale"][r], D["wbc_status"][r, 0], D["qp_iterations"][r, 0] = scale[r], wstat[r], qpit[r]
        D["torso_tilt"][r, 0], D["base_pos"][r], D["wbc_foot_ref"][r] = tilt[r], qpos[r, 0:3], wref[r]
        D["push_force"][r] = push[r]
        log.rows = rows
        log.attrs.update(push_info(cfg, loop))
    return RunOutcome(log=log, fell=fell, fell_at_s=fell_at, reason=reason, frames=np.array(frames), wall_s=wall,
                      switches=loop.sw, tau_max=np.asarray(loop.cl.tau_max, dtype=float),
                      foot_height_m=loop.foot_height_m, model_mass_kg=float(np.sum(loop.m.body_mass)))


def plot_run(log_path: str | Path, out_dir: str | Path, title: str = "") -> list[Path]:
    """Figures like the thesis's Figs. 7.3-7.6, drawn from a saved log only.

    robot_topview.png (7.3a: CoM, planned target/desired footsteps, measured footprints at
    touch-down), robot_sideview.png (7.3b: measured and planned CoM height, z_TD,des),
    robot_feet.png (7.4: measured foot points against their references), robot_leg_force.png
    (7.5: planned leg force, the WBC's summed contact forces, MuJoCo's normal forces),
    robot_torques.png (7.6: joint torques with their limits), plus the point-mass figures of
    runsim.plots (same channels) for the planner's view.
    """
    from runsim.plots import pointmass as plots
    from runsim.record.log import load_log
    from runsim.analysis.robot_metrics import ACTUATORS, robot_steps

    plt = plots._plt()
    data, schema = load_log(log_path)
    attrs = schema["attrs"]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    n = int(attrs["n_preview"])
    t = data["t"][:, 0]
    pos = data["com_pos"]
    stance = data["subphase"][:, 0] > 0.5
    steps = robot_steps(data, n, float(attrs["z_td_des_m"]))
    lim = f"torque limits: {attrs.get('torque_limits')}"
    written = plots.plot_pointmass(log_path, out, title=title)

    fig, ax = plt.subplots(figsize=(11, 4.2))
    plots._draw_com(ax, pos[:, 0], pos[:, 1], stance, label="CoM (measured)")
    for s in steps:
        plots.draw_footprint(ax, *s["measured_foot_m"], s["foot"])
        ax.plot(*s["desired_m"], "o", mfc="none", color="k", ms=6)
        if s["target_before_m"] is not None:
            ax.plot(*s["target_before_m"], "x", color="k", ms=6)
    ax.plot([], [], "o", mfc="none", color="k", label="desired footstep")
    ax.plot([], [], "x", color="k", label="target footstep (planner, before touch-down)")
    for foot in ("left", "right"):
        # zero-size patch: a legend entry only
        ax.add_patch(plt.Rectangle((0, 0), 0, 0, color=plots._FOOT_COLORS[foot], alpha=0.35,
                                   label=f"{foot} foot (measured)"))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=5, loc="upper center", bbox_to_anchor=(0.5, -0.2))
    ax.set_title(f"{title} top view (stance solid, flight dashed)")
    written.append(plots._save(fig, out / "robot_topview.png"))

    fig, ax = plt.subplots(figsize=(11, 3.4))
    ax.plot(pos[:, 0], pos[:, 2], color="tab:red", lw=1.2, label="CoM (measured)")
    ax.plot(data["ref_com_pos"][:, 0], data["ref_com_pos"][:, 2], "--", color="k", lw=0.8, label="CoM reference")
    ax.axhline(float(attrs["z_td_des_m"]), color="0.5", ls="--", lw=1, label="z_TD,des")
    for s in steps[1:]:
        k = int(np.searchsorted(t, s["t_td_s"] - 1e-9))
        ax.plot(pos[k, 0], pos[k, 2], "v", color="tab:green", ms=5)
    ax.plot([], [], "v", color="tab:green", label="measured touch-down")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=4)
    ax.set_title(f"{title} side view")
    written.append(plots._save(fig, out / "robot_sideview.png"))

    fig, axes = plt.subplots(3, 2, figsize=(12, 7), sharex=True)
    for f, foot in enumerate(("left", "right")):
        for i, a in enumerate("xyz"):
            ax = axes[i, f]
            ax.plot(t, data["foot_pos"][:, 3 * f + i], lw=1.1, label="measured")
            ax.plot(t, data["ref_foot_pos"][:, 3 * f + i], "--", lw=1.0, label="planner reference")
            ax.fill_between(t, 0, 1, where=data["wbc_stance"][:, f] > 0.5, color="0.9",
                            transform=ax.get_xaxis_transform(), label="WBC stance")
            ax.set_ylabel(f"{foot} {a} [m]")
            ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.suptitle(f"{title} foot points against the references")
    written.append(plots._save(fig, out / "robot_feet.png"))

    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    fsum = data["contact_forces"].reshape(len(t), 8, 3).sum(axis=1)
    for i, a in enumerate("xyz"):
        axes[i].plot(t, data["leg_force"][:, i], lw=1.2, label="planned F_leg = m (a_ref + g)")
        axes[i].plot(t, fsum[:, i], "--", lw=1.0, label="WBC: sum of corner forces")
        if a == "z":
            axes[i].plot(t, data["mujoco_contact_fz"].sum(axis=1), ":", lw=1.0, label="MuJoCo normal forces")
        axes[i].set_ylabel(f"F_{a} [N]")
        axes[i].grid(alpha=0.3)
    axes[-1].legend(fontsize=7)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{title} leg forces")
    written.append(plots._save(fig, out / "robot_leg_force.png"))

    fig, axes = plt.subplots(3, 2, figsize=(12, 7), sharex=True)
    tau = data["torques"]
    tmax = attrs.get("tau_max")
    for j in range(6):
        ax = axes[j % 3, j // 3]
        ax.plot(t, tau[:, j], lw=1.0, label="left")
        ax.plot(t, tau[:, 6 + j], "--", lw=1.0, label="right")
        if tmax is not None:
            ax.axhline(tmax[j], color="r", lw=0.8)
            ax.axhline(-tmax[j], color="r", lw=0.8)
        unit = "N" if "length" in ACTUATORS[j] else "N m"
        ax.set_ylabel(f"{ACTUATORS[j][:-2]} [{unit}]", fontsize=8)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"{title} joint torques (limits in red; {lim})")
    written.append(plots._save(fig, out / "robot_torques.png"))

    if "push_force" in data and np.any(data["push_force"] != 0.0):
        # the push (PushConfig) and the measured CoM velocity around it
        fig, axes = plt.subplots(2, 1, figsize=(10, 5), sharex=True)
        on = np.any(data["push_force"] != 0.0, axis=1)
        for i, a in enumerate("xyz"):
            axes[0].plot(t, data["push_force"][:, i], lw=1.2, label=f"push F_{a}")
            axes[1].plot(t, data["com_vel"][:, i], lw=1.0, label=f"CoM v_{a} (measured)")
        for ax in axes:
            ax.fill_between(t, 0, 1, where=on, color="tab:red", alpha=0.12, transform=ax.get_xaxis_transform())
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, ncol=3)
        axes[0].set_ylabel("push on the torso [N]")
        axes[1].set_ylabel("[m/s]")
        axes[1].set_xlabel("t [s]")
        axes[0].set_title(f"{title} push (shaded) and CoM velocity")
        written.append(plots._save(fig, out / "robot_push.png"))
    return written


def run_main(run_dir: Path, cfg: MujocoRunConfig, *, video: bool = False) -> dict[str, Any]:
    """Simulate, write log.npz, results.json/.md, plots/ and (video) video/run.mp4 into run_dir.

    The video is rendered from log.npz in a second process (runsim.record.video) while this one
    writes the results and plots. A run stopped by SIGINT/SIGTERM (runsim.record.interrupt)
    keeps its log and results (outcome "interrupted") and skips plots and video.
    """
    from runsim.record import progress
    from runsim.record.log import write_results
    from runsim.analysis.robot_metrics import run_results

    run_dir = Path(run_dir)
    (run_dir / "plots").mkdir(parents=True, exist_ok=True)
    out = None
    try:
        with progress.track(int(round(cfg.duration_s / cfg.sim.control_dt_s)), cfg.name, unit="s",
                            scale=cfg.sim.control_dt_s):
            out = simulate(cfg, record_frames=False)
    finally:
        if out is not None:
            out.log.attrs["tau_max"] = [float(v) for v in out.tau_max]
            out.log.save(run_dir / "log.npz")
    data = {k: v[: out.log.rows] for k, v in out.log.data.items()}
    sw = out.switches
    offs = np.array([o for s in sw for o in s.touchdown_offsets_s])
    extra = {
        "name": cfg.name,
        "timing": {"step_frequency_hz": cfg.planner.step_frequency_hz, "stance_fraction": cfg.planner.stance_fraction,
                   "stance_time_s": cfg.planner.stance_time_s, "flight_time_s": cfg.planner.flight_time_s},
        "touchdowns": {"early": sum(s.early for s in sw), "late": sum(s.late for s in sw),
                       "forced_by_timeout": sum(s.forced for s in sw), "on_time": int(offs.size) - sum(s.early + s.late + s.forced for s in sw),
                       "offset_mean_ms": float(1e3 * offs.mean()) if offs.size else None,
                       "offset_min_ms": float(1e3 * offs.min()) if offs.size else None,
                       "offset_max_ms": float(1e3 * offs.max()) if offs.size else None},
        "foot_height_m": out.foot_height_m,
        "model_mass_kg": out.model_mass_kg,
        # the push and the planner switch (None where the run has none; PushConfig, PlannerSwitchConfig)
        **{k: out.log.attrs.get(k) for k in ("push_force_n", "push_angle_deg", "push_duration_s", "push_impulse_ns",
                                             "push_stance_foot", "push_start_s", "push_end_s", "planner_switch_s",
                                             "cop_adaptation_after_switch")},
    }
    results = run_results(data, out.log.attrs, phase_time_s=cfg.planner.phase_time_s, mu=cfg.wbc.mu,
                          tau_max=out.tau_max, fell=out.fell, fell_at_s=out.fell_at_s, reason=out.reason,
                          wall_s=out.wall_s, extra=extra)
    write_results(run_dir, results, title=f"{cfg.name}: MuJoCo run ({cfg.wbc.torque_limits} torque limits)")
    if out.reason == INTERRUPTED:
        return {"results": results, "plots": []}
    from runsim.record import video as vid

    mp4 = run_dir / "video" / "run.mp4"
    proc = vid.start_render(run_dir / "log.npz", mp4, vid.VideoSettings(fps=cfg.video_fps), cfg.sim.model) \
        if video else None
    files: dict[str, Any] = {}
    try:
        files["plots"] = [str(p) for p in plot_run(run_dir / "log.npz", run_dir / "plots", title=cfg.name)]
    finally:
        if proc is not None:
            code = vid.finish_render(proc)
            if code == 0:
                files["video"] = str(mp4)
            elif code < 128:
                from runsim.config.base import ConfigError

                raise ConfigError(f"--video: rendering {mp4} failed (exit {code}; the message above says why)")
    return {"results": results, **files}


def view(log_path: str | Path, cfg: MujocoRunConfig, *, speed: float = 1.0) -> bool:
    """Replay a logged run in the interactive ``mujoco.viewer`` (needs a display).

    Returns False (and says why) when no display exists: DISPLAY / WAYLAND_DISPLAY unset.
    """
    import os

    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        print("mujoco.viewer: no display (DISPLAY/WAYLAND_DISPLAY unset); use --video for an MP4")
        return False
    import mujoco
    import mujoco.viewer

    from runsim.sim import robot
    from runsim.record.log import load_log

    data, schema = load_log(log_path)
    m = robot.load_model(cfg.sim.model)
    d = mujoco.MjData(m)
    dt = float(schema["attrs"]["dt_s"])
    every = max(1, int(round(1.0 / (60.0 * dt))))
    with mujoco.viewer.launch_passive(m, d) as v:
        for q in data["qpos"][::every]:
            if not v.is_running():
                break
            t0 = time.perf_counter()
            d.qpos[:] = q
            mujoco.mj_forward(m, d)
            v.sync()
            time.sleep(max(0.0, every * dt / speed - (time.perf_counter() - t0)))
    return True
