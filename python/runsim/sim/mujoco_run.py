"""Closed-loop running of the Kangaroo-like biped in MuJoCo from a standstill (thesis ch. 7, Fig. 7.1).

The loop runs in C++ (``runsim._core.mujoco.ClosedLoop``, cpp/mujoco; docs/architecture.md)::

    mj_step1                 kinematics, M, bias forces, contacts at the current state
    KangarooPlant.gather     Measurement: dynamics, measured CoM state, foot points, sole contacts
    RunningController.step   planner.update(t, c, cdot, a_ref(t - dt), feet) -> contact switch and
                             swing-foot references per foot -> whole-body QP -> torques (cpp/control)
    push schedule            d.xfrc_applied of the base (PushConfig), decided by the planner's clock
    ctrl = tau; mj_step2     MuJoCo integrates exactly the torques of that tick
    log row, fall test       into preallocated buffers; the run stops at the first fallen tick

This module holds the run's configuration (dataclasses validated from TOML), builds the loop from
it, runs it in chunks of :data:`CHUNK_TICKS` ticks (so that Ctrl-C and SIGTERM are seen between
chunks), and draws the figures. The measured CoM is ``d.subtree_com[0]`` with velocity
``d.subtree_linvel[0]``; the planner is fed the *reference* CoM acceleration of the previous tick
as the measured one (thesis ch. 7), zero at t = 0 (a_ini, Table A.4).

Start (standstill): the robot stands on both feet; the planner is reset at t = 0 to the
touch-down of the left foot (phase 1 in stance) with the right foot lifting. The right foot's WBC
mode switches to swing at the first tick, so its forces ramp to zero over ``wbc.ramp_time``
while the planner accelerates the CoM, which starts between the feet, over the left foot's CoP box.

Contact switching (ours; cpp/control/contact_switch.hpp): the WBC's contact ramp of a lifting
foot starts ``contact.unload_lead_s`` (= ``wbc.ramp_time``) before the planner's take-off, so it
carries no force there; stance -> swing at the planner's take-off; swing -> stance at the measured touch-down after ``contact.early_fraction`` of the
swing, or ``contact.late_timeout_s`` after the planned one. The planner's clock never moves
(fixed timing, thesis 3.3.1). Swing-foot reference (ours; cpp/control/swing_reference.hpp): the
lift-off speed (``contact.lift_velocity_mps``), the landing profile
(``contact.landing_velocity_mps``), the horizontal blend from the measured foot
state (``contact.swing_xy``) and the late descent; docs/mujoco_run.md says why each exists and
what it changed. The swing weight rises linearly from ``w_swing_min`` at lift-off to
``w_swing_max`` at the planned touch-down (the MuJoCo run's w_swing_max is 1000, not Table A.5's 400).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from runsim.config.base import spec
from runsim.config.cxx import cxx_section
from runsim.config.planner import PlannerConfig, make_planner_params
from runsim.config.wbc import SimConfig, WbcConfig, pyramid_mu
from runsim.sim.perturb import PerturbConfig
from runsim.record.interrupt import INTERRUPTED, poll

__all__ = ["RobotPlannerConfig", "ContactConfig", "FallConfig", "PushConfig", "PlannerSwitchConfig", "ComEstimatorConfig",
           "FrictionObserverConfig",
           "MujocoRunConfig",
           "controller_settings", "loop_settings", "initial_state", "build_loop", "CHUNK_TICKS", "fall_reason",
           "simulate", "start_loop", "advance_loop", "finish_loop", "RunState", "n_steps_of", "run_channels",
           "RunOutcome", "plot_run", "run_main", "view"]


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
    min_replan_stance_s: float = spec(0.0, min=0.0, doc="no re-planning in the last part of a stance (planner guard; 0: re-plan every tick, thesis 3.3.1)")
    stance_time_max_s: float = spec(0.31, gt=0.0,
                                    doc="step timing (planner.step_timing, off by default): the longest adapted "
                                        "stance; T_s = 0.31 s at 2 Hz / 62 %, so a push can only shorten a stance "
                                        "(lengthening cost 40 N s backward in 0.8 s, docs/mujoco_run.md)")
    lateral_recovery: bool = spec(True, doc="lateral recovery (on in robot runs; the C++ default is off): while the "
                                  "lateral footstep cost is large the regions use lateral_width_min_m and the stance "
                                  "duration is adapted; sideways pushes 15-35 -> 35-65 N s, the unpushed run "
                                  "bit-identical (docs/mujoco_run.md, \"Lateral pushes: the lateral recovery\")")


def _control_core() -> Any:
    from runsim._core import control

    return control


#: Contact switching and the swing-foot reference between the planner's phases and MuJoCo's
#: contacts (module docstring): one key per field of the C++ ``control::ContactSettings`` and
#: ``control::SwingSettings`` (names, defaults, ranges and docs from their field tables).
ContactConfig = cxx_section(
    "ContactConfig", [*_control_core().ContactSettings.fields(), *_control_core().SwingSettings.fields()],
    module=__name__,
    doc="Contact switch and swing-foot reference (runsim._core.control.ContactSettings and SwingSettings), "
        "built from their C++ field tables (runsim.config.cxx).")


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


#: Replace the planner once, at a left touch-down, by one with another ``cop_adaptation`` (a
#: locomotion transition as in thesis 7.2, which switches controllers at the beginning of the left
#: stance). Used to run without CoP adaptation: from a standstill with the CoM between the feet the
#: planner needs the CoP in the left foot's box to start (with the CoP fixed at the foot's centre
#: the robot falls sideways at ~1.3 s), so it starts with CoP adaptation and switches once running.
#: The new planner is reset at that tick from the measured state; the phase timing is unchanged.
#: One key per field of the C++ ``control::PlannerSwitchSettings``.
PlannerSwitchConfig = cxx_section(
    "PlannerSwitchConfig", _control_core().PlannerSwitchSettings.fields(), module=__name__,
    doc="One planner switch at a left touch-down (runsim._core.control.PlannerSwitchSettings), built from its "
        "C++ field table.")

#: The CoM state given to the planner: measured, or a complementary filter of it (ours,
#: cpp/control/com_estimator.hpp). One key per field of the C++ ``control::ComEstimatorSettings``.
ComEstimatorConfig = cxx_section(
    "ComEstimatorConfig", _control_core().ComEstimatorSettings.fields(), module=__name__,
    doc="CoM estimate for the planner (runsim._core.control.ComEstimatorSettings), built from its C++ field table.")

#: The floor friction the WBC assumes, lowered online when a loaded stance foot slides (ours, issue 12;
#: cpp/control/friction_observer.hpp). One key per field of the C++ ``control::FrictionObserverSettings``.
FrictionObserverConfig = cxx_section(
    "FrictionObserverConfig", _control_core().FrictionObserverSettings.fields(), module=__name__,
    doc="Online floor-friction estimate (runsim._core.control.FrictionObserverSettings), built from its C++ field "
        "table.")


#: The run attributes a run with the friction observer on adds (its state at the end), in this order.
FRICTION_OBSERVER_ATTRS = ("friction_observer_mu", "friction_observer_events", "friction_observer_first_event_s",
                           "friction_observer_first_ratio", "friction_observer_ignored")


def friction_observer_attrs(fo: Any) -> dict[str, Any]:
    """The :data:`FRICTION_OBSERVER_ATTRS` of an observer (runsim._core.control.FrictionObserver)."""
    first = None if fo.first_event_s < 0 else float(fo.first_event_s)
    vals = (float(fo.mu), int(fo.events), first, float(fo.first_ratio), int(fo.ignored))
    return dict(zip(FRICTION_OBSERVER_ATTRS, vals))


#: When the WBC's torso push gains (wbc.kp/kd_torso_push) act: a measured sideways push (ours, issue 12;
#: cpp/control/running_controller.hpp). One key per field of the C++ ``control::PushGateSettings``.
PushGateConfig = cxx_section(
    "PushGateConfig", _control_core().PushGateSettings.fields(), module=__name__,
    doc="The push state of the WBC's torso push gains (runsim._core.control.PushGateSettings), built from its C++ "
        "field table.")


def _planner_core() -> Any:
    from runsim._core import planner

    return planner


#: WalkingParams members a run derives (the loop and the schedule set them): not config keys.
RUN_WALKING_DERIVED = {
    "dt_s": "sim.control_dt_s",
    "mass_kg": "planner.mass_kg",
    "z_floor_m": "planner.z_floor_m",
    "foot_height_m": "the model's foot point, as planner.foot_height_m (the closed loop measures it)",
    "v_ref": "schedule.segments (the walking segments' v_mps)",
    "acc_max_mps2": "schedule.acc_mps2 (one rate limit for the command of every gait)",
}

#: The DCM walking planner of a run (used when the schedule walks; docs/gaits.md): one key per
#: field of the C++ ``planner::WalkingParams`` except those in RUN_WALKING_DERIVED.
RunWalkingConfig = cxx_section(
    "RunWalkingConfig", _planner_core().WalkingParams.fields(), module=__name__, derived=RUN_WALKING_DERIVED,
    doc="DCM walking planner of a MuJoCo run (runsim._core.planner.WalkingParams), built from its C++ field table; "
        "the tick, mass, floor, foot height, speed and its rate limit come from the run (RUN_WALKING_DERIVED).")


def make_run_walking_params(cfg: Any, run: Any) -> Any:
    """``runsim._core.planner.WalkingParams`` of a run: the [walking] keys plus the derived members."""
    from runsim.config.cxx import to_params

    p = to_params(cfg, _planner_core().WalkingParams())
    p.dt_s = run.sim.control_dt_s
    p.mass_kg = run.planner.mass_kg
    p.z_floor_m = run.planner.z_floor_m
    if run.schedule.acc_mps2 > 0.0:
        p.acc_max_mps2 = run.schedule.acc_mps2
    return p


GAITS = ("running", "hopping", "walking", "standing")


@dataclasses.dataclass(frozen=True)
class GaitSegmentConfig:
    """One segment of the gait schedule: from ``t_s`` on, this gait at this commanded speed."""

    t_s: float = spec(0.0, min=0.0, doc="start of the segment, s (a change of gait waits for the next hand-over "
                                        "point: a left stance)")
    gait: str = spec("running", choices=GAITS, doc="running, hopping (alone only), walking, or standing (the end)")
    v_mps: tuple[float, ...] = spec((0.0, 0.0, 0.0), length=3, min=-5.0, max=5.0,
                                   doc="commanded CoM velocity from t_s on (z ignored), m/s")


@dataclasses.dataclass(frozen=True)
class ScheduleConfig:
    """Gaits and commanded speeds over time (runsim._core.control.GaitSchedule; docs/gaits.md).
    Empty (no segments): the planner's own v_ref_mps from a standstill, the planner's gait throughout.
    With segments the commanded speed starts at zero (standing) and follows the segments' speeds,
    rate-limited by ``acc_mps2``."""

    acc_mps2: float = spec(0.5, min=0.0, max=20.0, doc="rate limit of the commanded speed, m/s^2 (0: steps)")
    segments: tuple[GaitSegmentConfig, ...] = spec(())

    def validate(self, prefix: str = "") -> None:
        from runsim.config.base import ConfigError

        where = f"{prefix}." if prefix else ""
        try:
            gait_schedule(self).validate()
        except ValueError as exc:
            raise ConfigError(f"{where}segments: {str(exc).removeprefix('GaitSchedule: ')}") from None


def gait_schedule(cfg: ScheduleConfig) -> Any:
    """``runsim._core.control.GaitSchedule`` of a schedule config."""
    c = _control_core()
    g = c.GaitSchedule()
    g.acc_mps2 = cfg.acc_mps2
    kinds = {"running": c.GaitKind.RUNNING, "hopping": c.GaitKind.HOPPING, "walking": c.GaitKind.WALKING,
             "standing": c.GaitKind.STANDING}
    for seg in cfg.segments:
        g.add(c.GaitSegment(seg.t_s, kinds[seg.gait], np.asarray(seg.v_mps, dtype=float)))
    return g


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
    # on in MuJoCo runs (ours; the C++ default is off, the thesis's direct measurement): the planner gets a
    # complementary filter of the measured CoM state, so white sensing noise is not fed into the footsteps
    # (docs/mujoco_run.md, "Monte Carlo"); a [com_estimator] table in a TOML file starts from the C++ defaults
    com_estimator: ComEstimatorConfig = spec(ComEstimatorConfig(enabled=True))
    # the WBC's floor friction lowered by stance slip (off: the told sim.floor_friction throughout)
    friction_observer: FrictionObserverConfig = spec(FrictionObserverConfig())
    # when wbc.kp/kd_torso_push act: the lateral recovery on after a measured sideways push (its footstep
    # cost's lateral share no longer asked for by default; the unpushed 2.75 m/s run's own lateral errors
    # no longer open it)
    push_gate: PushGateConfig = spec(PushGateConfig())
    schedule: ScheduleConfig = spec(ScheduleConfig())
    # the DCM walking planner (used when the schedule walks; runsim.config.walking, docs/gaits.md)
    walking: RunWalkingConfig = spec(RunWalkingConfig())
    # model errors unknown to the controller, sensing noise, actuation delay (runsim.sim.perturb): the model
    # edit is apply_model_perturbation on the simulated MjModel; noise and delay are applied by the closed loop
    perturb: PerturbConfig = spec(PerturbConfig())
    # w_swing_max 1000 instead of Table A.5's 400 (ours, docs/mujoco_run.md "Swing-foot reference"): with the
    # blended swing reference the landing foot otherwise overshoots its target in the last flight
    # (placement 21 mm, touch-downs 8.5 ms late); a [wbc] table in a TOML file rebuilds WbcConfig from its
    # own defaults, so the shipped mujoco_run*.toml files state it too. Torso yaw stiffness 50 instead of
    # Table A.5's 200 (ours, docs/mujoco_run.md "Friction"): with 200 the stance foot is asked for up to
    # ~45 N m of yaw moment after each touch-down to stop the torso's yaw swing, which a floor of mu = 0.5
    # cannot carry (the robot fell at 2.3 s); 50 lets the torso absorb it. Torso roll damping 150 instead
    # of kd_torso's 25 while a sideways push is recovered (ours, issue 12; the C++ default is off;
    # docs/mujoco_run.md "Lateral pushes: torso roll damping"): the push state is a measured sideways
    # push (push_gate); the unpushed runs never enter it (the 2.75 m/s ramped top-speed run did under
    # the footstep-cost gate alone, push_gate.lateral_dv_min_mps = 0 with lateral_share_min = 0.5, and ran
    # slower with it)
    wbc: WbcConfig = spec(WbcConfig(w_swing_max=1000.0, kp_torso=(500.0, 800.0, 50.0),
                                    kd_torso_push=(150.0, 0.0, 0.0)))
    sim: SimConfig = spec(SimConfig())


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
        "gait": ["gait"],
        "v_cmd": xyz,
    })
    return ch


@dataclasses.dataclass
class RunOutcome:
    """What :func:`simulate` returns: the log, why it stopped, frames for the video, timing."""

    log: Any  # runsim.record.TickLog
    fell: bool
    fell_at_s: float | None
    reason: str
    frames: np.ndarray  # (n_frames, nq) at cfg.video_fps
    wall_s: float
    switches: list[dict[str, Any]]  # per foot: touch-down statistics of the C++ contact switch
    tau_max: np.ndarray
    foot_height_m: float
    model_mass_kg: float
    extra: dict[str, Any] = dataclasses.field(default_factory=dict)


def _fill(params: Any, section: Any) -> Any:
    """Set every member of a C++ settings struct from the section's key of the same field."""
    for f in type(params).fields():
        value = getattr(section, f["key"])
        if isinstance(value, str):  # an enum, by the lower-case name of its member
            value = type(getattr(params, f["name"])).__members__[value.upper()]
        setattr(params, f["name"], value)
    return params


def controller_settings(cfg: MujocoRunConfig) -> Any:
    """``runsim._core.control.ControllerSettings`` of a run config (contact switch, swing, planner switch)."""
    s = _control_core().ControllerSettings()
    _fill(s.contact, cfg.contact)
    _fill(s.swing, cfg.contact)
    _fill(s.planner_switch, cfg.planner_switch)
    _fill(s.com_estimator, cfg.com_estimator)
    _fill(s.friction_observer, cfg.friction_observer)
    _fill(s.push_gate, cfg.push_gate)
    s.schedule = gait_schedule(cfg.schedule)
    s.walking = make_run_walking_params(cfg.walking, cfg)
    s.validate()
    return s


def loop_settings(cfg: MujocoRunConfig) -> Any:
    """``runsim._core.mujoco.LoopSettings``: substeps, the push schedule (PushConfig) and the fall test."""
    from runsim._core import mujoco as cmj

    s = cmj.LoopSettings()
    s.substeps = cfg.sim.substeps
    p = cfg.push
    s.push.force = cfg.push.force_vector() if p.force_n > 0.0 else np.zeros(3)
    s.push.duration_s = p.duration_s
    s.push.stance_foot = 0 if p.stance_foot == "left" else 1
    s.push.after_s = p.after_s
    s.fall.fall_height_m = cfg.fall.fall_height_m
    s.fall.fall_tilt_deg = cfg.fall.fall_tilt_deg
    s.fall.body_contact = cfg.fall.body_contact
    q = cfg.perturb
    s.perturb.com_noise_m = q.com_noise_m
    s.perturb.com_vel_noise_mps = q.com_vel_noise_mps
    s.perturb.actuation_delay_ticks = q.actuation_delay_ticks
    s.perturb.seed = q.seed
    return s


def initial_state(cfg: MujocoRunConfig, *, perturbed: bool = False) -> tuple[Any, Any]:
    """(MjModel, MjData) standing still on both feet with legs of cfg.leg_length_m (mj_forward done).

    ``perturbed``: the simulated robot with cfg.perturb's model errors (runsim.sim.perturb); the
    pose is the same (the errors change masses and friction, not the geometry)."""
    import mujoco

    from runsim.sim import robot
    from runsim.sim.perturb import apply_model_perturbation

    m = robot.load_model(cfg.sim.model, timestep_s=cfg.sim.control_dt_s / cfg.sim.substeps,
                         torque_limits=cfg.wbc.torque_limits, floor_friction=cfg.sim.floor_friction)
    # a non-finite state stays non-finite (the loop's fall test reports it) instead of MuJoCo's
    # silent reset to qpos0
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    q0 = robot.standing_qpos(m, leg_length_m=cfg.leg_length_m)
    if perturbed:
        apply_model_perturbation(m, cfg.perturb)
    d = mujoco.MjData(m)
    d.qpos[:] = q0
    mujoco.mj_forward(m, d)
    return m, d


def build_loop(cfg: MujocoRunConfig, capacity: int | None = None) -> tuple[Any, Any, Any]:
    """(loop, MjModel, MjData): the C++ closed loop (``runsim._core.mujoco.ClosedLoop``) of a run
    config at its initial state; the loop keeps the model and data alive. With model errors in
    cfg.perturb the simulated robot (the returned model) carries them and the controller sees the
    nominal model (an unperturbed copy put in the simulated state each tick); sensing noise and
    actuation delay are applied by the loop."""
    from runsim._core import mujoco as cmj
    from runsim.config.wbc import to_settings

    nominal = None
    if cfg.perturb.model_changed():
        m, d = initial_state(cfg, perturbed=True)
        nominal, _ = initial_state(cfg)
    else:
        m, d = initial_state(cfg)
    dt = cfg.sim.control_dt_s
    params = make_planner_params(cfg.planner, dt)  # every planner key, z_floor_m and min_replan_stance_s too
    n = int(round(cfg.duration_s / dt)) if capacity is None else capacity
    loop = cmj.ClosedLoop(m, d, params, to_settings(cfg.wbc, cfg.sim), controller_settings(cfg), loop_settings(cfg), n,
                          nominal)
    return loop, m, d


def _run_attrs(cfg: MujocoRunConfig, loop: Any) -> dict[str, Any]:
    """The push and the planner switch of a finished run as log attributes / results (None where absent)."""
    p = cfg.push
    k0, ticks, dt = int(loop.push_start_tick), int(loop.push_ticks), cfg.sim.control_dt_s
    sw = float(loop.controller.planner_switch_time)
    switched = not math.isnan(sw)
    q = cfg.perturb
    applied = None
    if q.model_changed() or q.loop_changed():  # what the loop applied (runsim.sim.perturb)
        applied = dataclasses.asdict(q)
    extra: dict[str, Any] = {}
    if cfg.friction_observer.enabled:  # only then: the attributes of a run without it stay as they were
        extra = friction_observer_attrs(loop.controller.friction_observer)
    return {
        **extra,
        "perturb_applied": applied,
        "push_force_n": [float(v) for v in cfg.push.force_vector()] if ticks else None,
        "push_angle_deg": p.angle_deg if ticks else None,
        "push_duration_s": ticks * dt if ticks else None,
        "push_impulse_ns": p.force_n * ticks * dt if ticks else None,
        "push_stance_foot": p.stance_foot if ticks else None,
        "push_start_s": None if k0 < 0 else k0 * dt,
        "push_end_s": None if k0 < 0 else (k0 + ticks) * dt,
        "planner_switch_s": sw if switched else None,
        "cop_adaptation_after_switch": cfg.planner_switch.cop_adaptation if switched else None,
    }


#: ticks per call into the C++ loop: between calls Python may be interrupted (Ctrl-C, SIGTERM)
CHUNK_TICKS = 1000


def fall_reason(loop: Any, fall: FallConfig) -> str:
    """One line saying why the loop's fall test stopped the run (every job's, running or balance)."""
    from runsim._core import mujoco as cmj

    st = loop.status
    if st == cmj.LoopStatus.FELL_HEIGHT:
        return f"base height {loop.fall_value:.3f} m below {fall.fall_height_m} m"
    if st == cmj.LoopStatus.FELL_TILT:
        return f"torso tilt {loop.fall_value:.1f} deg above {fall.fall_tilt_deg} deg"
    return cmj.to_string(st)


def n_steps_of(cfg: MujocoRunConfig) -> int:
    """Ticks of a run of cfg.duration_s."""
    return int(round(cfg.duration_s / cfg.sim.control_dt_s))


@dataclasses.dataclass
class RunState:
    """A closed loop between :func:`start_loop` and :func:`finish_loop`: the loop, its model, the log
    whose channels are views of the loop's buffers, the run's length, and the wall time spent in
    :func:`advance_loop` so far."""

    cfg: MujocoRunConfig
    loop: Any
    model: Any
    log: Any
    n_steps: int
    wall_s: float = 0.0
    interrupted: bool = False


def start_loop(cfg: MujocoRunConfig, log: Any = None, capacity: int | None = None) -> RunState:
    """Build the C++ closed loop of cfg at its initial state (nothing run yet); ``capacity``: log
    rows to allocate (default: the run's own ticks; more lets the state serve longer runs)."""
    from runsim.record.log import TickLog

    dt = cfg.sim.control_dt_s
    n_steps = n_steps_of(cfg)
    loop, m, _ = build_loop(cfg, max(n_steps, capacity or 0))
    n = cfg.planner.n_preview
    if log is None:
        log = TickLog(0, run_channels(n), attrs={
            "dt_s": dt, "n_preview": n, "kind": "mujoco", "v_ref_mps": list(cfg.planner.v_ref_mps),
            "gait": cfg.planner.gait, "torque_limits": cfg.wbc.torque_limits,
            "z_td_des_m": cfg.planner.z_td_des_m, "foot_height_m": float(loop.foot_height)})
    views = loop.log_channels()
    if set(views) != set(log.labels):
        raise RuntimeError(f"log channels of the C++ loop differ from run_channels: {sorted(set(views) ^ set(log.labels))}")
    log.data = views
    log.n_steps = n_steps
    return RunState(cfg=cfg, loop=loop, model=m, log=log, n_steps=n_steps)


def advance_loop(state: RunState, until_tick: int | None = None) -> RunState:
    """Run the loop in chunks of CHUNK_TICKS up to ``until_tick`` (default: the run's end), a fall
    or an interrupt (runsim.record.interrupt, polled between chunks)."""
    from runsim._core import mujoco as cmj

    loop, log = state.loop, state.log
    end = state.n_steps if until_tick is None else min(int(until_tick), state.n_steps)
    t0 = time.perf_counter()
    try:
        while not state.interrupted and loop.status == cmj.LoopStatus.RUNNING and loop.ticks < end:
            loop.run(min(CHUNK_TICKS, end - loop.ticks))
            log.rows = int(loop.ticks)
            if poll(log.rows):  # SIGINT/SIGTERM under the CLI: stop at this chunk's tick boundary
                state.interrupted = True
    finally:
        state.wall_s += time.perf_counter() - t0
        log.rows = int(loop.ticks)
    return state


def finish_loop(state: RunState, *, record_frames: bool = True) -> RunOutcome:
    """The outcome of a run that :func:`advance_loop` has taken to its end (or a fall / interrupt)."""
    from runsim._core import mujoco as cmj

    cfg, loop, log, m = state.cfg, state.loop, state.log, state.model
    dt = cfg.sim.control_dt_s
    log.rows = int(loop.ticks)
    log.attrs.update(_run_attrs(cfg, loop))
    st = loop.status
    fell = st not in (cmj.LoopStatus.RUNNING, cmj.LoopStatus.COMPLETED)
    if fell:
        reason = fall_reason(loop, cfg.fall)
    else:
        reason = INTERRUPTED if state.interrupted else "completed"
    frames = np.zeros((0, 0))
    if record_frames:
        every = max(1, int(round(1.0 / (cfg.video_fps * dt))))
        frames = np.array(log.data["qpos"][: log.rows : every])
    ctrl = loop.controller
    stats = [ctrl.touchdown_stats(f) for f in range(2)]
    return RunOutcome(log=log, fell=fell, fell_at_s=log.rows * dt if fell else None, reason=reason, frames=frames,
                      wall_s=state.wall_s, switches=stats, tau_max=np.asarray(loop.tau_max, dtype=float),
                      foot_height_m=float(loop.foot_height), model_mass_kg=float(np.sum(m.body_mass)),
                      extra={"interrupted": state.interrupted})


def simulate(cfg: MujocoRunConfig, log: Any = None, *, record_frames: bool = True) -> RunOutcome:
    """Run the C++ closed loop for cfg.duration_s (stopping at a fall); the log's channels are
    views of the loop's own buffers (run_channels). Between chunks of CHUNK_TICKS ticks the
    interrupt flag is polled (runsim.record.interrupt: a stopped run has reason "interrupted").
    The same as :func:`start_loop`, :func:`advance_loop`, :func:`finish_loop` in turn; a caller
    may advance a loop part of the way, keep it, and continue it later (a shared prefix:
    runsim.experiments.robot)."""
    state = start_loop(cfg, log)
    try:
        advance_loop(state)
    finally:
        state.log.attrs.update(_run_attrs(cfg, state.loop))
    return finish_loop(state, record_frames=record_frames)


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
    sw = out.switches  # per foot: runsim._core.control touch-down statistics
    count = sum(s["count"] for s in sw)
    early, late, forced = (sum(s[k] for s in sw) for k in ("early", "late", "forced"))
    extra = {
        "name": cfg.name,
        "timing": {"step_frequency_hz": cfg.planner.step_frequency_hz, "stance_fraction": cfg.planner.stance_fraction,
                   "stance_time_s": cfg.planner.stance_time_s, "flight_time_s": cfg.planner.flight_time_s},
        "touchdowns": {"early": early, "late": late, "forced_by_timeout": forced, "on_time": count - early - late - forced,
                       "offset_mean_ms": float(1e3 * sum(s["offset_sum_s"] for s in sw) / count) if count else None,
                       "offset_min_ms": float(1e3 * min(s["offset_min_s"] for s in sw)) if count else None,
                       "offset_max_ms": float(1e3 * max(s["offset_max_s"] for s in sw)) if count else None},
        "foot_height_m": out.foot_height_m,
        "model_mass_kg": out.model_mass_kg,
        # the push and the planner switch (None where the run has none; PushConfig, PlannerSwitchConfig)
        **{k: out.log.attrs.get(k) for k in ("push_force_n", "push_angle_deg", "push_duration_s", "push_impulse_ns",
                                             "push_stance_foot", "push_start_s", "push_end_s", "planner_switch_s",
                                             "cop_adaptation_after_switch")},
    }
    results = run_results(data, out.log.attrs, phase_time_s=cfg.planner.phase_time_s, mu=pyramid_mu(cfg),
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
        if cfg.schedule.segments:
            # a gait schedule: the run as a time series of snapshots (thesis Fig. 7.10)
            ok, why = vid.gl_available()
            if ok:
                files["plots"].append(str(vid.render_snapshots(run_dir / "log.npz", run_dir / "plots" / "robot_snapshots.png",
                                                               model=cfg.sim.model, title=cfg.name)))
            else:
                print(f"robot_snapshots.png skipped: {why}")
    finally:
        if proc is not None:
            vid.collect_render(proc, mp4, files)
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
