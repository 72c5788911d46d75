"""
The running controller as one step (runsim::control)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import runsim._core.planner
import runsim._core.wbc
import typing
__all__: list[str] = ['BalanceMode', 'BalanceSettings', 'ComEstimatorSettings', 'ContactSettings', 'ControllerSettings', 'FrictionObserver', 'FrictionObserverInput', 'FrictionObserverSettings', 'GaitKind', 'GaitSchedule', 'GaitSegment', 'Measurement', 'PlannerSwitchSettings', 'PushGateSettings', 'RunningController', 'SwingSettings', 'SwingXy']
class SwingXy:
    """
    Horizontal swing reference
    
    Members:
    
      PLANNER : the planner's quintic
    
      BLEND : restart at the measured foot state, blend back into the planner's
    
      REBASE : a quintic re-planned each tick from its own state to the target
    """
    BLEND: typing.ClassVar[SwingXy]
    PLANNER: typing.ClassVar[SwingXy]
    REBASE: typing.ClassVar[SwingXy]
    __members__: typing.ClassVar[dict[str, SwingXy]]
    @typing.overload
    def __eq__(self, other: SwingXy) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SwingXy) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ContactSettings:
    """
    Contact switch between planned and measured contacts
    """
    early_touchdown: bool
    @staticmethod
    def fields() -> list:
        """
        The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, lt, choices, doc); the defaults are those of a default-constructed struct.
        """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def early_fraction(self) -> float:
        ...
    @early_fraction.setter
    def early_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def late_timeout_s(self) -> float:
        ...
    @late_timeout_s.setter
    def late_timeout_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def unload_lead_s(self) -> float:
        ...
    @unload_lead_s.setter
    def unload_lead_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SwingSettings:
    """
    Swing-foot reference on top of the planner's spline
    """
    swing_xy: SwingXy
    @staticmethod
    def fields() -> list:
        """
        The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, lt, choices, doc); the defaults are those of a default-constructed struct.
        """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def landing_velocity_mps(self) -> float:
        ...
    @landing_velocity_mps.setter
    def landing_velocity_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def late_descent_mps(self) -> float:
        ...
    @late_descent_mps.setter
    def late_descent_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lift_velocity_mps(self) -> float:
        ...
    @lift_velocity_mps.setter
    def lift_velocity_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def swing_xy_lead_s(self) -> float:
        ...
    @swing_xy_lead_s.setter
    def swing_xy_lead_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PlannerSwitchSettings:
    """
    One planner switch at a left touch-down
    """
    cop_adaptation: bool
    enabled: bool
    @staticmethod
    def fields() -> list:
        """
        The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, lt, choices, doc); the defaults are those of a default-constructed struct.
        """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def after_s(self) -> float:
        ...
    @after_s.setter
    def after_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class GaitKind:
    """
    The gaits behind the controller step
    
    Members:
    
      RUNNING : the running planner, single-stance footsteps
    
      HOPPING : the running planner with double-stance footsteps (alone only)
    
      WALKING : the DCM walking planner
    
      STANDING : walking brought to a stop, both feet down
    """
    HOPPING: typing.ClassVar[GaitKind]
    RUNNING: typing.ClassVar[GaitKind]
    STANDING: typing.ClassVar[GaitKind]
    WALKING: typing.ClassVar[GaitKind]
    __members__: typing.ClassVar[dict[str, GaitKind]]
    @typing.overload
    def __eq__(self, other: GaitKind) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: GaitKind) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class GaitSegment:
    """
    From t_s on: this gait at this commanded speed
    """
    gait: GaitKind
    def __init__(self, t_s: typing.SupportsFloat | typing.SupportsIndex, gait: GaitKind, v_ref: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def t_s(self) -> float:
        ...
    @t_s.setter
    def t_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def v_ref(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @v_ref.setter
    def v_ref(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
class GaitSchedule:
    """
    Gaits and commanded speeds over time (cpp/control/gait_schedule.hpp)
    """
    def __init__(self) -> None:
        ...
    def active(self, t: typing.SupportsFloat | typing.SupportsIndex) -> int:
        ...
    def add(self, segment: GaitSegment) -> None:
        ...
    def segments(self) -> list[GaitSegment]:
        ...
    def validate(self) -> None:
        ...
    @property
    def acc_mps2(self) -> float:
        ...
    @acc_mps2.setter
    def acc_mps2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def n(self) -> int:
        ...
class ComEstimatorSettings:
    """
    CoM estimate given to the planner
    """
    enabled: bool
    use_wbc_forces: bool
    @staticmethod
    def fields() -> list:
        """
        The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, lt, choices, doc); the defaults are those of a default-constructed struct.
        """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def pos_time_constant_s(self) -> float:
        ...
    @pos_time_constant_s.setter
    def pos_time_constant_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def vel_time_constant_s(self) -> float:
        ...
    @vel_time_constant_s.setter
    def vel_time_constant_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class FrictionObserverSettings:
    """
    online floor-friction estimate from stance slip
    """
    drive_low_friction_switch: bool
    enabled: bool
    @staticmethod
    def fields() -> list:
        """
        The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, lt, choices, doc); the defaults are those of a default-constructed struct.
        """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def max_pyramid_share(self) -> float:
        ...
    @max_pyramid_share.setter
    def max_pyramid_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_corner_share(self) -> float:
        ...
    @min_corner_share.setter
    def min_corner_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_normal_force_n(self) -> float:
        ...
    @min_normal_force_n.setter
    def min_normal_force_n(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mu_min(self) -> float:
        ...
    @mu_min.setter
    def mu_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def ratio_factor(self) -> float:
        ...
    @ratio_factor.setter
    def ratio_factor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def slip_speed_mps(self) -> float:
        ...
    @slip_speed_mps.setter
    def slip_speed_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def slip_time_s(self) -> float:
        ...
    @slip_time_s.setter
    def slip_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_factor(self) -> float:
        ...
    @step_factor.setter
    def step_factor(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class FrictionObserverInput:
    """
    one tick of the friction observer's input
    """
    def __init__(self) -> None:
        ...
    @property
    def contact_scale(self) -> typing.Annotated[list[float], "FixedSize(2)"]:
        ...
    @contact_scale.setter
    def contact_scale(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(2)"]) -> None:
        ...
    @property
    def force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 8]"]:
        ...
    @force.setter
    def force(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 8]"]) -> None:
        ...
    @property
    def point_vel(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 8]"]:
        ...
    @point_vel.setter
    def point_vel(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 8]"]) -> None:
        ...
    @property
    def pyramid_mu(self) -> float:
        ...
    @pyramid_mu.setter
    def pyramid_mu(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sole_contact(self) -> typing.Annotated[list[bool], "FixedSize(2)"]:
        ...
    @sole_contact.setter
    def sole_contact(self, arg0: typing.Annotated[collections.abc.Sequence[bool], "FixedSize(2)"]) -> None:
        ...
class FrictionObserver:
    """
    floor friction estimate, lowered by stance slip
    """
    def __init__(self, settings: FrictionObserverSettings, dt_s: typing.SupportsFloat | typing.SupportsIndex, mu_told: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def reset(self) -> None:
        ...
    def update(self, input: FrictionObserverInput, t: typing.SupportsFloat | typing.SupportsIndex) -> bool:
        """
        One tick; True if it lowered mu.
        """
    @property
    def events(self) -> int:
        ...
    @property
    def first_event_s(self) -> float:
        ...
    @property
    def first_ratio(self) -> float:
        ...
    @property
    def ignored(self) -> int:
        ...
    @property
    def last_ratio(self) -> float:
        ...
    @property
    def mu(self) -> float:
        ...
    @property
    def sliding(self) -> typing.Annotated[list[bool], "FixedSize(2)"]:
        ...
    @property
    def slip_ticks(self) -> int:
        ...
class PushGateSettings:
    """
    when the WBC's torso push gains act: a measured sideways push
    """
    @staticmethod
    def fields() -> list:
        """
        The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, lt, choices, doc); the defaults are those of a default-constructed struct.
        """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def hold_s(self) -> float:
        ...
    @hold_s.setter
    def hold_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lateral_dv_min_mps(self) -> float:
        ...
    @lateral_dv_min_mps.setter
    def lateral_dv_min_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lateral_share_min(self) -> float:
        ...
    @lateral_share_min.setter
    def lateral_share_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def window_s(self) -> float:
        ...
    @window_s.setter
    def window_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class ControllerSettings:
    """
    Settings of the controller's own glue
    """
    com_estimator: ComEstimatorSettings
    contact: ContactSettings
    friction_observer: FrictionObserverSettings
    planner_switch: PlannerSwitchSettings
    push_gate: PushGateSettings
    schedule: GaitSchedule
    swing: SwingSettings
    walking: runsim._core.planner.WalkingParams
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        ...
class BalanceMode:
    """
    What the balance controller does (cpp/control/balance_controller.hpp)
    
    Members:
    
      STAND : hold the CoM over the centre of the support polygon
    
      SWING : shift the CoM over the left foot, swing the right foot, put it down
    """
    STAND: typing.ClassVar[BalanceMode]
    SWING: typing.ClassVar[BalanceMode]
    __members__: typing.ClassVar[dict[str, BalanceMode]]
    @typing.overload
    def __eq__(self, other: BalanceMode) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: BalanceMode) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class BalanceSettings:
    """
    CoM PD gains and the swing schedule of the balance controller
    """
    mode: BalanceMode
    @staticmethod
    def fields() -> list:
        """
        The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, lt, choices, doc); the defaults are those of a default-constructed struct.
        """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def apex_m(self) -> float:
        ...
    @apex_m.setter
    def apex_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def com_margin_m(self) -> float:
        ...
    @com_margin_m.setter
    def com_margin_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kd_com(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @kd_com.setter
    def kd_com(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def kp_com(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @kp_com.setter
    def kp_com(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def settle_time_s(self) -> float:
        ...
    @settle_time_s.setter
    def settle_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_time_s(self) -> float:
        ...
    @shift_time_s.setter
    def shift_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_m(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @step_m.setter
    def step_m(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def swing_time_s(self) -> float:
        ...
    @swing_time_s.setter
    def swing_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Measurement:
    """
    The measured state and dynamics of one tick. The array attributes are writable numpy views into the C++ struct: fill them in place (a[:] = ...).
    """
    def __init__(self, nv: typing.SupportsInt | typing.SupportsIndex, n_links: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def J_feet(self) -> numpy.ndarray:
        ...
    @property
    def J_link(self) -> numpy.ndarray:
        ...
    @property
    def J_torso(self) -> numpy.ndarray:
        ...
    @property
    def M(self) -> numpy.ndarray:
        ...
    @property
    def com_pos(self) -> numpy.ndarray:
        ...
    @property
    def com_vel(self) -> numpy.ndarray:
        ...
    @property
    def dJqd_feet(self) -> numpy.ndarray:
        ...
    @property
    def dJqd_link(self) -> numpy.ndarray:
        ...
    @property
    def dJqd_torso(self) -> numpy.ndarray:
        ...
    @property
    def foot_pos(self) -> numpy.ndarray:
        ...
    @property
    def foot_rot(self) -> numpy.ndarray:
        ...
    @property
    def h(self) -> numpy.ndarray:
        ...
    @property
    def n_links(self) -> int:
        ...
    @property
    def nv(self) -> int:
        ...
    @property
    def qvel(self) -> numpy.ndarray:
        ...
    @property
    def sole_contact(self) -> typing.Annotated[list[bool], "FixedSize(2)"]:
        ...
    @sole_contact.setter
    def sole_contact(self, arg1: typing.Annotated[collections.abc.Sequence[bool], "FixedSize(2)"]) -> None:
        ...
    @property
    def torso_rot(self) -> numpy.ndarray:
        ...
class RunningController:
    """
    planner -> swing/contact references -> WBC, one step per control period
    """
    def __init__(self, model: runsim._core.wbc.WbcModel, planner: runsim._core.planner.PlannerParams, wbc: runsim._core.wbc.WbcSettings, settings: ControllerSettings = ...) -> None:
        """
        Raises ValueError naming a bad parameter.
        """
    def foot_reference(self, foot: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    def reset(self) -> None:
        ...
    def stance(self, foot: typing.SupportsInt | typing.SupportsIndex) -> bool:
        ...
    def step(self, measurement: Measurement) -> None:
        """
        One tick at t = tick * dt (releases the GIL); the command is in tau.
        """
    def touchdown_stats(self, foot: typing.SupportsInt | typing.SupportsIndex) -> dict:
        ...
    @property
    def dt(self) -> float:
        ...
    @property
    def friction_observer(self) -> FrictionObserver:
        ...
    @property
    def gait(self) -> GaitKind:
        """
        the active gait
        """
    @property
    def gait_switch_time(self) -> float:
        """
        time of the last gait hand-over (NaN: none)
        """
    @property
    def lateral_push_dv(self) -> float:
        """
        the measured lateral push of this tick, m/s (PushGateSettings)
        """
    @property
    def plan(self) -> runsim._core.planner.PlannerOutput:
        ...
    @property
    def planner_ns(self) -> int:
        """
        accumulated planner time, ns
        """
    @property
    def planner_status(self) -> runsim._core.planner.PlannerStatus:
        ...
    @property
    def planner_switch_time(self) -> float:
        ...
    @property
    def push_state(self) -> bool:
        """
        the push state sent to the WBC this tick (PushGateSettings)
        """
    @property
    def tau(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def tick(self) -> int:
        ...
    @property
    def walking_plan(self) -> runsim._core.planner.WalkingOutput:
        """
        the walking planner's output (None: the schedule does not walk)
        """
    @property
    def wbc(self) -> runsim._core.wbc.WholeBodyController:
        ...
    @property
    def wbc_ns(self) -> int:
        """
        accumulated WBC time (references + QP), ns
        """
    @property
    def wbc_status(self) -> runsim._core.wbc.WbcStatus:
        ...
