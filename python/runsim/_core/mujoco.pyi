"""
The MuJoCo plant and closed loop in C++ (runsim::mujoco)
"""
from __future__ import annotations
import numpy
import numpy.typing
import runsim._core.control
import runsim._core.planner
import runsim._core.wbc
import typing
__all__: list[str] = ['ClosedLoop', 'FallSettings', 'KangarooPlant', 'LoopSettings', 'LoopStatus', 'MUJOCO_VERSION_HEADER', 'PerturbSettings', 'PushSettings', 'SetPushStatus', 'mujoco_version', 'to_string']
class LoopStatus:
    """
    Why the closed loop stopped
    
    Members:
    
      RUNNING
    
      COMPLETED
    
      NON_FINITE
    
      FELL_HEIGHT
    
      FELL_TILT
    
      FELL_CONTACT
    """
    COMPLETED: typing.ClassVar[LoopStatus]
    FELL_CONTACT: typing.ClassVar[LoopStatus]
    FELL_HEIGHT: typing.ClassVar[LoopStatus]
    FELL_TILT: typing.ClassVar[LoopStatus]
    NON_FINITE: typing.ClassVar[LoopStatus]
    RUNNING: typing.ClassVar[LoopStatus]
    __members__: typing.ClassVar[dict[str, LoopStatus]]
    @typing.overload
    def __eq__(self, other: LoopStatus) -> bool:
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
    def __ne__(self, other: LoopStatus) -> bool:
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
class SetPushStatus:
    """
    Outcome of ClosedLoop.set_push
    
    Members:
    
      OK
    
      INVALID
    
      TOO_LATE
    """
    INVALID: typing.ClassVar[SetPushStatus]
    OK: typing.ClassVar[SetPushStatus]
    TOO_LATE: typing.ClassVar[SetPushStatus]
    __members__: typing.ClassVar[dict[str, SetPushStatus]]
    @typing.overload
    def __eq__(self, other: SetPushStatus) -> bool:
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
    def __ne__(self, other: SetPushStatus) -> bool:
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
class PushSettings:
    """
    A push on the torso, scheduled by the planner's phase clock
    """
    def __init__(self) -> None:
        ...
    @property
    def after_s(self) -> float:
        ...
    @after_s.setter
    def after_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def duration_s(self) -> float:
        ...
    @duration_s.setter
    def duration_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def force(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @force.setter
    def force(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def stance_foot(self) -> int:
        ...
    @stance_foot.setter
    def stance_foot(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class FallSettings:
    """
    When the robot has fallen (docs/metrics.md)
    """
    body_contact: bool
    def __init__(self) -> None:
        ...
    @property
    def fall_height_m(self) -> float:
        ...
    @fall_height_m.setter
    def fall_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fall_tilt_deg(self) -> float:
        ...
    @fall_tilt_deg.setter
    def fall_tilt_deg(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PerturbSettings:
    """
    Sensing noise and actuation delay (runsim.sim.perturb)
    """
    def __init__(self) -> None:
        ...
    @property
    def actuation_delay_ticks(self) -> int:
        ...
    @actuation_delay_ticks.setter
    def actuation_delay_ticks(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def com_noise_m(self) -> float:
        ...
    @com_noise_m.setter
    def com_noise_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def com_vel_noise_mps(self) -> float:
        ...
    @com_vel_noise_mps.setter
    def com_vel_noise_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class LoopSettings:
    """
    Substeps, the push schedule, the fall test, noise and delay
    """
    fall: FallSettings
    perturb: PerturbSettings
    push: PushSettings
    def __init__(self) -> None:
        ...
    @property
    def substeps(self) -> int:
        ...
    @substeps.setter
    def substeps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
class KangarooPlant:
    """
    The biped in MuJoCo as the controller's plant: fills a Measurement through MuJoCo's C API. Takes a mujoco.MjModel and MjData (kept alive).
    """
    def __init__(self, model: typing.Any, data: typing.Any) -> None:
        ...
    def gather(self, measurement: runsim._core.control.Measurement) -> None:
        """
        Fill the measurement from the current MjData (after mj_step1 or mj_forward).
        """
    def sole_normal_forces(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        ...
    def wbc_model(self) -> runsim._core.wbc.WbcModel:
        ...
    @property
    def body_contact(self) -> bool:
        ...
    @property
    def foot_height(self) -> float:
        ...
    @property
    def n_links(self) -> int:
        ...
    @property
    def nv(self) -> int:
        ...
class ClosedLoop:
    """
    KangarooPlant -> RunningController -> MuJoCo at 1 kHz, logged into preallocated buffers. Takes a mujoco.MjModel and MjData (kept alive by the loop) whose initial state is set. ClosedLoop.balance(...) builds the same loop around the BalanceController (stand, push, swing).
    """
    @staticmethod
    def balance(model: typing.Any, data: typing.Any, balance: runsim._core.control.BalanceSettings, wbc: runsim._core.wbc.WbcSettings, loop: LoopSettings, capacity: typing.SupportsInt | typing.SupportsIndex) -> ClosedLoop:
        """
        The balance loop (runsim mujoco stand | push | swing): KangarooPlant -> BalanceController -> MuJoCo, the same log, push schedule (at loop.push.after_s) and fall test. Raises ValueError naming a bad parameter.
        """
    def __init__(self, model: typing.Any, data: typing.Any, planner: runsim._core.planner.PlannerParams, wbc: runsim._core.wbc.WbcSettings, controller: runsim._core.control.ControllerSettings, loop: LoopSettings, capacity: typing.SupportsInt | typing.SupportsIndex, nominal_model: typing.Any = None) -> None:
        """
        nominal_model: the MjModel the controller believes in when the simulated one carries model errors (None: the simulated model).
        """
    def log_channels(self) -> dict:
        """
        Every log channel as a (capacity, width) numpy view of the loop's buffer (rows filled: ticks).
        """
    def run(self, n: typing.SupportsInt | typing.SupportsIndex) -> LoopStatus:
        """
        Run up to n more ticks (releases the GIL); returns the LoopStatus.
        """
    def set_push(self, push: PushSettings) -> SetPushStatus:
        """
        Replace the push schedule before it can have acted (no push started, every tick run before the new push's earliest tick); continuing then gives the run of a loop built with it, bit for bit. Returns a SetPushStatus (nothing changes unless OK).
        """
    def timing(self) -> dict:
        """
        Accumulated wall time per stage over the ticks run, ns (physics = mj_step1 + mj_step2).
        """
    @property
    def controller(self) -> runsim._core.control.RunningController:
        """
        the RunningController (None in a balance loop)
        """
    @property
    def controller_mass_kg(self) -> float:
        """
        the total mass of the controller's (nominal) model
        """
    @property
    def fall_value(self) -> float:
        ...
    @property
    def foot_height(self) -> float:
        ...
    @property
    def lift_tick(self) -> int:
        """
        balance swing: the tick the right foot switches to SWING (-1: none)
        """
    @property
    def push_earliest_tick(self) -> int:
        """
        first tick at which the current push may start (t >= after_s); no earlier tick depends on it
        """
    @property
    def push_start_tick(self) -> int:
        ...
    @property
    def push_ticks(self) -> int:
        ...
    @property
    def status(self) -> LoopStatus:
        ...
    @property
    def tau_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def ticks(self) -> int:
        ...
    @property
    def touchdown_tick(self) -> int:
        """
        balance swing: the tick the right foot switches back to STANCE (-1: none)
        """
def mujoco_version() -> str:
    """
    Version of the libmujoco loaded in this process.
    """
@typing.overload
def to_string(arg0: LoopStatus) -> str:
    ...
@typing.overload
def to_string(arg0: SetPushStatus) -> str:
    ...
MUJOCO_VERSION_HEADER: int = 4001000
