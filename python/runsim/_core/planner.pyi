"""
CoM running planner (thesis ch. 3) and footstep QP (ch. 4)
"""
from __future__ import annotations
import numpy
import numpy.typing
import typing
__all__: list[str] = ['DesiredPattern', 'Foot', 'FootstepMode', 'Gait', 'MAX_FOCUS_SAMPLES', 'MAX_PREVIEW', 'MAX_WALK_STEPS', 'PlannerInput', 'PlannerOutput', 'PlannerParams', 'PlannerStatus', 'RunningPlanner', 'Subphase', 'WalkPhase', 'WalkingOutput', 'WalkingParams', 'WalkingPlanner', 'to_string']
class Foot:
    """
    Which foot
    
    Members:
    
      LEFT
    
      RIGHT
    """
    LEFT: typing.ClassVar[Foot]
    RIGHT: typing.ClassVar[Foot]
    __members__: typing.ClassVar[dict[str, Foot]]
    @typing.overload
    def __eq__(self, other: Foot) -> bool:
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
    def __ne__(self, other: Foot) -> bool:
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
class Subphase:
    """
    Subphase of a running phase
    
    Members:
    
      FLIGHT
    
      STANCE
    """
    FLIGHT: typing.ClassVar[Subphase]
    STANCE: typing.ClassVar[Subphase]
    __members__: typing.ClassVar[dict[str, Subphase]]
    @typing.overload
    def __eq__(self, other: Subphase) -> bool:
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
    def __ne__(self, other: Subphase) -> bool:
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
class FootstepMode:
    """
    How target footsteps are chosen
    
    Members:
    
      ANALYTIC : targets = desired footsteps (ch. 3)
    
      OPTIMAL : footstep/CoP QP (ch. 4)
    """
    ANALYTIC: typing.ClassVar[FootstepMode]
    OPTIMAL: typing.ClassVar[FootstepMode]
    __members__: typing.ClassVar[dict[str, FootstepMode]]
    @typing.overload
    def __eq__(self, other: FootstepMode) -> bool:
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
    def __ne__(self, other: FootstepMode) -> bool:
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
class DesiredPattern:
    """
    Layout of the desired footsteps
    
    Members:
    
      GRID : fixed grid from the initial stance foot
    
      REANCHOR : re-anchored at the last placed foot
    """
    GRID: typing.ClassVar[DesiredPattern]
    REANCHOR: typing.ClassVar[DesiredPattern]
    __members__: typing.ClassVar[dict[str, DesiredPattern]]
    @typing.overload
    def __eq__(self, other: DesiredPattern) -> bool:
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
    def __ne__(self, other: DesiredPattern) -> bool:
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
class Gait:
    """
    Locomotion gait
    
    Members:
    
      RUNNING
    
      HOPPING
    """
    HOPPING: typing.ClassVar[Gait]
    RUNNING: typing.ClassVar[Gait]
    __members__: typing.ClassVar[dict[str, Gait]]
    @typing.overload
    def __eq__(self, other: Gait) -> bool:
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
    def __ne__(self, other: Gait) -> bool:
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
class PlannerStatus:
    """
    Outcome of RunningPlanner.update()
    
    Members:
    
      OK
    
      INVALID_INPUT
    
      SINGULAR
    
      QP_FAILED
    
      DIVERGED : walking: the DCM error exceeds dcm_error_max_m
    """
    DIVERGED: typing.ClassVar[PlannerStatus]
    INVALID_INPUT: typing.ClassVar[PlannerStatus]
    OK: typing.ClassVar[PlannerStatus]
    QP_FAILED: typing.ClassVar[PlannerStatus]
    SINGULAR: typing.ClassVar[PlannerStatus]
    __members__: typing.ClassVar[dict[str, PlannerStatus]]
    @typing.overload
    def __eq__(self, other: PlannerStatus) -> bool:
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
    def __ne__(self, other: PlannerStatus) -> bool:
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
class PlannerParams:
    """
    Planner parameters, SI units; defaults from thesis Tables A.1/A.2 with optimal footsteps. fields() describes every attribute; validate() or RunningPlanner(params) raise ValueError naming a bad field.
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
    def alpha_ft(self) -> float:
        """
        QP weight of the footstep adjustment, i > 1 (and i = 1 in flight), 1/m^2
        """
    @alpha_ft.setter
    def alpha_ft(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def alpha_ft_first_stance(self) -> float:
        """
        QP weight of footstep 1 in stance (errata: 0), 1/m^2
        """
    @alpha_ft_first_stance.setter
    def alpha_ft_first_stance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def alpha_v(self) -> float:
        """
        QP weight of the final take-off velocity error, s^2/m^2
        """
    @alpha_v.setter
    def alpha_v(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def chiddot_to_n_des(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        final take-off acceleration, m/s^2
        """
    @chiddot_to_n_des.setter
    def chiddot_to_n_des(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def chidot_to_n_des(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        desired final take-off velocity (QP cost), m/s
        """
    @chidot_to_n_des.setter
    def chidot_to_n_des(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[2, 1]"]) -> None:
        ...
    @property
    def cop_adaptation(self) -> bool:
        """
        footstep 1 free inside the stance foot in stance (sec. 4.2)
        """
    @cop_adaptation.setter
    def cop_adaptation(self, arg0: bool) -> None:
        ...
    @property
    def desired_pattern(self) -> DesiredPattern:
        """
        desired-footstep layout (errata)
        """
    @desired_pattern.setter
    def desired_pattern(self, arg0: DesiredPattern) -> None:
        ...
    @property
    def dt_s(self) -> float:
        """
        sampling time = one tick; references are at t + dt, s
        """
    @dt_s.setter
    def dt_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def flight_time_s(self) -> float:
        """
        flight time T_f before every stance (whole ticks), s
        """
    @flight_time_s.setter
    def flight_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_height_m(self) -> float:
        """
        height of the foot reference point above the floor in contact (a robot's foot frame may sit slightly below its sole: negative), m
        """
    @foot_height_m.setter
    def foot_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_length_m(self) -> float:
        """
        stance-foot support rectangle (CoP region), x, m
        """
    @foot_length_m.setter
    def foot_length_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_width_m(self) -> float:
        """
        stance-foot support rectangle (CoP region), y, m
        """
    @foot_width_m.setter
    def foot_width_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def footstep_mode(self) -> FootstepMode:
        """
        targets = desired footsteps (ch. 3), or the footstep/CoP QP (ch. 4)
        """
    @footstep_mode.setter
    def footstep_mode(self, arg0: FootstepMode) -> None:
        ...
    @property
    def gait(self) -> Gait:
        """
        single- or double-stance footsteps (sec. 4.3)
        """
    @gait.setter
    def gait(self, arg0: Gait) -> None:
        ...
    @property
    def gravity(self) -> float:
        """
        g (gravity vector [0, 0, -g]), m/s^2
        """
    @gravity.setter
    def gravity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lateral_cost_min(self) -> float:
        """
        lateral recovery: on while the re-plan's lateral footstep cost (eq. 4.1's y terms) is at least this
        """
    @lateral_cost_min.setter
    def lateral_cost_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lateral_recovery(self) -> bool:
        """
        lateral recovery (ours, issue 12): while the lateral footstep cost is large, the regions use lateral_width_min_m instead of W_min (and, with lateral_timing, the stance duration is adapted)
        """
    @lateral_recovery.setter
    def lateral_recovery(self, arg0: bool) -> None:
        ...
    @property
    def lateral_timing(self) -> bool:
        """
        lateral recovery: also adapt phase 1's stance duration (the step-timing search, gated on the lateral cost)
        """
    @lateral_timing.setter
    def lateral_timing(self, arg0: bool) -> None:
        ...
    @property
    def lateral_width_min_m(self) -> float:
        """
        lateral recovery: W_min while it is on (negative: the next foot may cross the stance foot's line), m
        """
    @lateral_width_min_m.setter
    def lateral_width_min_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mass_kg(self) -> float:
        """
        robot mass m (Table A.1), kg
        """
    @mass_kg.setter
    def mass_kg(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_replan_stance_s(self) -> float:
        """
        optional guard: below this remaining stance time the plan is held, not re-planned (0: re-plan every tick, thesis 3.3.1), s
        """
    @min_replan_stance_s.setter
    def min_replan_stance_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def n_focus_samples(self) -> int:
        """
        force-focus sample points n_f (interior midpoints of the stance; 1 sample has no spread, so the focus cost is singular)
        """
    @n_focus_samples.setter
    def n_focus_samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def n_preview(self) -> int:
        """
        number of preview phases n
        """
    @n_preview.setter
    def n_preview(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def reanchor_decel_mps2(self) -> float:
        """
        speed re-anchoring: rate of the command's return, m/s^2
        """
    @reanchor_decel_mps2.setter
    def reanchor_decel_mps2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reanchor_dv_mps(self) -> float:
        """
        speed re-anchoring: velocity error that re-anchors, m/s
        """
    @reanchor_dv_mps.setter
    def reanchor_dv_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reanchor_on_error(self) -> bool:
        """
        speed re-anchoring (ours, issue 12; thesis Fig. 7.8): a measured horizontal CoM velocity more than reanchor_dv_mps off the command becomes the command, the desired footsteps re-anchored at the last placed foot, and the command returns at reanchor_decel_mps2
        """
    @reanchor_on_error.setter
    def reanchor_on_error(self, arg0: bool) -> None:
        ...
    @property
    def reanchor_v_max_mps(self) -> float:
        """
        speed re-anchoring: largest effective command, m/s
        """
    @reanchor_v_max_mps.setter
    def reanchor_v_max_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def region_polygon_edges(self) -> int:
        """
        edges of the polygon inscribed in the half-ellipse
        """
    @region_polygon_edges.setter
    def region_polygon_edges(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def stance_time_max_s(self) -> float:
        """
        step timing: longest stance (whole ticks), s
        """
    @stance_time_max_s.setter
    def stance_time_max_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stance_time_min_s(self) -> float:
        """
        step timing: shortest stance (whole ticks), s
        """
    @stance_time_min_s.setter
    def stance_time_min_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stance_time_s(self) -> float:
        """
        stance time T_s of every phase (whole ticks), s
        """
    @stance_time_s.setter
    def stance_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_length_max_m(self) -> float:
        """
        L_max, footstep region semi-axis along x, m
        """
    @step_length_max_m.setter
    def step_length_max_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_timing(self) -> bool:
        """
        step-timing adaptation (ours; thesis future work 2): in stance, phase 1's stance duration chosen by the footstep cost of the re-plan
        """
    @step_timing.setter
    def step_timing(self, arg0: bool) -> None:
        ...
    @property
    def step_width_max_m(self) -> float:
        """
        W_max (> W_min), m
        """
    @step_width_max_m.setter
    def step_width_max_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width_min_m(self) -> float:
        """
        W_min, m
        """
    @step_width_min_m.setter
    def step_width_min_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width_nominal_m(self) -> float:
        """
        nominal step width W_nom, m
        """
    @step_width_nominal_m.setter
    def step_width_nominal_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def swing_apex_height_m(self) -> float:
        """
        swing-foot apex above max(start, target), m
        """
    @swing_apex_height_m.setter
    def swing_apex_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def timing_cost_min(self) -> float:
        """
        step timing: no search while the re-plan's footstep cost (eq. 4.1 terms) is below this
        """
    @timing_cost_min.setter
    def timing_cost_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def timing_freeze_s(self) -> float:
        """
        step timing: no change with less stance than this left, s
        """
    @timing_freeze_s.setter
    def timing_freeze_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def timing_min_gain(self) -> float:
        """
        step timing: relative cost decrease needed to change the stance duration (hysteresis)
        """
    @timing_min_gain.setter
    def timing_min_gain(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def timing_step_s(self) -> float:
        """
        step timing: spacing of the candidate stance durations (whole ticks), s
        """
    @timing_step_s.setter
    def timing_step_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def v_ref(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        commanded CoM velocity (z ignored), m/s
        """
    @v_ref.setter
    def v_ref(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def z_floor_m(self) -> float:
        """
        floor height for the force focus point, m
        """
    @z_floor_m.setter
    def z_floor_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def z_td_des_m(self) -> float:
        """
        desired touch-down CoM height z_TD,des, m
        """
    @z_td_des_m.setter
    def z_td_des_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class PlannerInput:
    """
    Measured state at time t (world frame, SI).
    """
    def __init__(self) -> None:
        ...
    @property
    def com_acc(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        CoM acceleration (3,), m/s^2
        """
    @com_acc.setter
    def com_acc(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def com_pos(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        CoM position (3,), m
        """
    @com_pos.setter
    def com_pos(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def com_vel(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        CoM velocity (3,), m/s
        """
    @com_vel.setter
    def com_vel(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def foot_pos(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 3]"]:
        """
        foot positions (2, 3) [left; right], m (a copy: assign the whole array)
        """
    @foot_pos.setter
    def foot_pos(self, arg1: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"]) -> None:
        ...
class PlannerOutput:
    """
    Planner output of one tick; references at t + dt. Arrays are live read-only numpy views into the planner (the next update overwrites them: copy() to keep one); scalars are values.
    """
    @property
    def com_acc(self) -> numpy.ndarray:
        """
        reference CoM acceleration (3,), m/s^2
        """
    @property
    def com_pos(self) -> numpy.ndarray:
        """
        reference CoM position (3,), m
        """
    @property
    def com_vel(self) -> numpy.ndarray:
        """
        reference CoM velocity (3,), m/s
        """
    @property
    def cop(self) -> numpy.ndarray:
        """
        force focus point of phase 1 (2,), m
        """
    @property
    def foot_acc(self) -> numpy.ndarray:
        """
        foot reference accelerations (2, 3), m/s^2
        """
    @property
    def foot_contact(self) -> numpy.ndarray:
        """
        planned contact [left, right] at t + dt (2,), bool
        """
    @property
    def foot_pos(self) -> numpy.ndarray:
        """
        foot reference positions (2, 3) [left; right], m
        """
    @property
    def foot_vel(self) -> numpy.ndarray:
        """
        foot reference velocities (2, 3), m/s
        """
    @property
    def footstep_desired(self) -> numpy.ndarray:
        """
        desired footsteps (2, n), m
        """
    @property
    def footstep_target(self) -> numpy.ndarray:
        """
        target footsteps (2, n), m
        """
    @property
    def lateral_cost(self) -> float:
        """
        its lateral (y) share
        """
    @property
    def lateral_recovery(self) -> bool:
        """
        the lateral recovery is on
        """
    @property
    def leg_force(self) -> numpy.ndarray:
        """
        F_leg = m (a + [0, 0, g]) (3,), N
        """
    @property
    def n(self) -> int:
        """
        number of preview phases
        """
    @property
    def next_touchdown_tick(self) -> int:
        """
        tick of phase 2's touch-down
        """
    @property
    def phase_count(self) -> int:
        """
        completed phases since reset
        """
    @property
    def phase_tick(self) -> int:
        """
        t_p,1 in ticks
        """
    @property
    def phase_ticks(self) -> int:
        """
        T_p,1 in ticks (step timing may change it)
        """
    @property
    def phase_time_s(self) -> float:
        """
        t_p,1 at time t, s
        """
    @property
    def qp_iterations(self) -> int:
        """
        footstep QP iterations (0: analytic)
        """
    @property
    def replanned(self) -> bool:
        """
        False when the optional near-take-off guard held the plan
        """
    @property
    def stance_foot(self) -> Foot:
        """
        stance foot of preview phase 1
        """
    @property
    def status(self) -> PlannerStatus:
        """
        PlannerStatus of the producing update
        """
    @property
    def subphase(self) -> Subphase:
        """
        Subphase of the plan at t + dt (tick clock)
        """
    @property
    def take_off(self) -> numpy.ndarray:
        """
        take-off waypoints (6, n): [pos; vel]
        """
    @property
    def tick(self) -> int:
        """
        tick of time t: round(t / dt)
        """
    @property
    def timing_cost(self) -> float:
        """
        footstep cost (eq. 4.1 terms) of the last re-plan
        """
    @property
    def touch_down(self) -> numpy.ndarray:
        """
        touch-down waypoints (6, n): [pos; vel]
        """
class RunningPlanner:
    """
    Online CoM running planner. update() re-plans from the measured state and evaluates the references at t + dt; it never allocates or raises.
    """
    def __init__(self, params: PlannerParams) -> None:
        """
        Validate params (ValueError naming the field) and size the workspace.
        """
    def horizon_s(self) -> float:
        """
        time from the last update to the last take-off, s
        """
    def reset(self, t0: typing.SupportsFloat | typing.SupportsIndex, state: PlannerInput, stance_foot: Foot) -> PlannerStatus:
        """
        Start at the touch-down of stance_foot (the other foot lifting at t0); runs one update. Returns its PlannerStatus.
        """
    def sample_plan(self, tau: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], Subphase]:
        """
        Evaluate the current plan tau s after the last update: (pos, vel, acc, Subphase).
        """
    def set_velocity(self, v_ref: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> None:
        """
        a new commanded CoM velocity (3,) from the next update (z ignored)
        """
    def update(self, t: typing.SupportsFloat | typing.SupportsIndex, state: PlannerInput) -> PlannerStatus:
        """
        One tick at time t from the measured PlannerInput; returns a PlannerStatus.
        """
    def update_arrays(self, t: typing.SupportsFloat | typing.SupportsIndex, com_pos: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], com_vel: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], com_acc: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], foot_pos: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"]) -> PlannerStatus:
        """
        update() from numpy arrays: com_pos/vel/acc (3,), foot_pos (2, 3) [left; right].
        """
    @property
    def affine_G(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        G (2n, n) of S_TO = G X_ft + h (per axis, same G for x and y; positions relative to affine_origin)
        """
    @property
    def affine_h(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        h (2n, 2): columns x, y (positions relative to affine_origin)
        """
    @property
    def affine_origin(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        xy of the horizon's frame (the last stance foot): S_TO - [origin; 0] = G (X - origin) + h (2,), m
        """
    @property
    def commanded_velocity(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        the command of set_velocity() (2,); params.v_ref is the effective one
        """
    @property
    def output(self) -> PlannerOutput:
        """
        PlannerOutput of the last update (overwritten by the next one)
        """
    @property
    def params(self) -> PlannerParams:
        """
        a copy of the parameters
        """
    @property
    def reanchor_count(self) -> int:
        """
        speed re-anchorings since reset
        """
    @property
    def reanchored(self) -> bool:
        """
        the effective command is re-anchored (PlannerParams.reanchor_on_error)
        """
class WalkPhase:
    """
    Phase of the walking planner
    
    Members:
    
      STANDING
    
      DOUBLE_SUPPORT
    
      SINGLE_SUPPORT
    """
    DOUBLE_SUPPORT: typing.ClassVar[WalkPhase]
    SINGLE_SUPPORT: typing.ClassVar[WalkPhase]
    STANDING: typing.ClassVar[WalkPhase]
    __members__: typing.ClassVar[dict[str, WalkPhase]]
    @typing.overload
    def __eq__(self, other: WalkPhase) -> bool:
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
    def __ne__(self, other: WalkPhase) -> bool:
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
class WalkingParams:
    """
    DCM walking parameters, SI units. fields() describes every attribute; validate() or WalkingPlanner(params) raise ValueError naming a bad field.
    """
    @staticmethod
    def fields() -> list:
        """
        The parameter table: one dict per field (name, key, type, size, unit, default, min, max, gt, lt, choices, doc); the defaults are those of a default-constructed struct.
        """
    def __init__(self) -> None:
        ...
    def omega(self) -> float:
        """
        sqrt(gravity / com_height_m), 1/s
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad field.
        """
    @property
    def acc_max_mps2(self) -> float:
        """
        the command ramps to its target at this rate, m/s^2
        """
    @acc_max_mps2.setter
    def acc_max_mps2(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def com_height_m(self) -> float:
        """
        constant CoM height above the floor (omega = sqrt(g / z)), m
        """
    @com_height_m.setter
    def com_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dcm_error_max_m(self) -> float:
        """
        status diverged while the DCM error exceeds this, m
        """
    @dcm_error_max_m.setter
    def dcm_error_max_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def double_support_s(self) -> float:
        """
        double-support time T_ds (whole ticks), s
        """
    @double_support_s.setter
    def double_support_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def dt_s(self) -> float:
        """
        sampling time = one tick; references are at t + dt, s
        """
    @dt_s.setter
    def dt_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def final_double_support_s(self) -> float:
        """
        final CMP shift to the centre of the feet at a stop (whole ticks), s
        """
    @final_double_support_s.setter
    def final_double_support_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_height_m(self) -> float:
        """
        foot reference point above the floor in contact, m
        """
    @foot_height_m.setter
    def foot_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_length_m(self) -> float:
        """
        foot support rectangle (CMP clamp), x, m
        """
    @foot_length_m.setter
    def foot_length_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def foot_width_m(self) -> float:
        """
        foot support rectangle (CMP clamp), y, m
        """
    @foot_width_m.setter
    def foot_width_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gravity(self) -> float:
        """
        g (gravity vector [0, 0, -g]), m/s^2
        """
    @gravity.setter
    def gravity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def height_settle_s(self) -> float:
        """
        CoM height quintic after a reset, s
        """
    @height_settle_s.setter
    def height_settle_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def k_dcm(self) -> float:
        """
        DCM gain: r_cmp = r_ref + k_dcm (xi - xi_ref), > 1
        """
    @k_dcm.setter
    def k_dcm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kd_z(self) -> float:
        """
        vertical CoM PD, velocity gain, 1/s
        """
    @kd_z.setter
    def kd_z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kp_z(self) -> float:
        """
        vertical CoM PD, position gain, 1/s^2
        """
    @kp_z.setter
    def kp_z(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mass_kg(self) -> float:
        """
        robot mass (leg force output), kg
        """
    @mass_kg.setter
    def mass_kg(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def n_preview_steps(self) -> int:
        """
        planned footsteps after the current stance foot
        """
    @n_preview_steps.setter
    def n_preview_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def single_support_s(self) -> float:
        """
        single-support time T_ss (whole ticks, >= 2), s
        """
    @single_support_s.setter
    def single_support_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stand_dcm_tol_m(self) -> float:
        """
        standing once the DCM error is below this ..., m
        """
    @stand_dcm_tol_m.setter
    def stand_dcm_tol_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stand_vel_tol_mps(self) -> float:
        """
        ... and the horizontal CoM speed below this, m/s
        """
    @stand_vel_tol_mps.setter
    def stand_vel_tol_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def start_double_support_s(self) -> float:
        """
        initial weight shift from standing (whole ticks), s
        """
    @start_double_support_s.setter
    def start_double_support_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_adjust_max_m(self) -> float:
        """
        step adjustment: largest move of the swing target when the CMP is clamped (0: off), m
        """
    @step_adjust_max_m.setter
    def step_adjust_max_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_adjust_window(self) -> float:
        """
        share of the single support in which the swing target may move
        """
    @step_adjust_window.setter
    def step_adjust_window(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_length_max_m(self) -> float:
        """
        largest path displacement per step, m
        """
    @step_length_max_m.setter
    def step_length_max_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width_m(self) -> float:
        """
        nominal lateral distance W between the feet, m
        """
    @step_width_m.setter
    def step_width_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_width_min_m(self) -> float:
        """
        an adjusted footstep stays this far lateral of the stance foot, m
        """
    @step_width_min_m.setter
    def step_width_min_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def swing_apex_height_m(self) -> float:
        """
        swing apex above max(lift-off, landing height), m
        """
    @swing_apex_height_m.setter
    def swing_apex_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def v_ref(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        commanded CoM speed (z ignored), m/s
        """
    @v_ref.setter
    def v_ref(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def z_floor_m(self) -> float:
        """
        floor height, m
        """
    @z_floor_m.setter
    def z_floor_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class WalkingOutput:
    """
    Walking planner output of one tick. CoM and foot references at t + dt; DCM/CMP values of the control law at t; phase fields at t + dt. Arrays are live read-only numpy views (copy() to keep one).
    """
    @property
    def cmp(self) -> numpy.ndarray:
        """
        commanded (clamped) CMP (2,), m
        """
    @property
    def cmp_clamped(self) -> bool:
        """
        the feedback CMP was outside the support polygon
        """
    @property
    def cmp_ref(self) -> numpy.ndarray:
        """
        reference CMP (2,), m
        """
    @property
    def com_acc(self) -> numpy.ndarray:
        """
        commanded CoM acceleration over [t, t + dt], DCM and height feedback included (3,), m/s^2
        """
    @property
    def com_pos(self) -> numpy.ndarray:
        """
        measured CoM advanced by com_acc to t + dt (3,), m
        """
    @property
    def com_vel(self) -> numpy.ndarray:
        """
        CoM velocity at t + dt (3,), m/s
        """
    @property
    def dcm(self) -> numpy.ndarray:
        """
        measured DCM [x, y] and CoM height z (3,), m
        """
    @property
    def dcm_dot_ref(self) -> numpy.ndarray:
        """
        reference DCM velocity (2,), m/s
        """
    @property
    def dcm_ref(self) -> numpy.ndarray:
        """
        reference DCM [x, y] and CoM height reference z (3,), m
        """
    @property
    def foot_acc(self) -> numpy.ndarray:
        """
        foot reference accelerations (2, 3), m/s^2
        """
    @property
    def foot_contact(self) -> numpy.ndarray:
        """
        planned contact [left, right] at t + dt (2,), bool
        """
    @property
    def foot_pos(self) -> numpy.ndarray:
        """
        foot reference positions (2, 3) [left; right], m
        """
    @property
    def foot_vel(self) -> numpy.ndarray:
        """
        foot reference velocities (2, 3), m/s
        """
    @property
    def footsteps(self) -> numpy.ndarray:
        """
        planned footsteps (2, n_steps), current stance foot first, m
        """
    @property
    def leg_force(self) -> numpy.ndarray:
        """
        m (com_acc + [0, 0, g]) (3,), N
        """
    @property
    def n_steps(self) -> int:
        """
        footsteps in `footsteps`
        """
    @property
    def omega(self) -> float:
        """
        sqrt(g / com_height_m), 1/s
        """
    @property
    def phase(self) -> WalkPhase:
        """
        WalkPhase at t + dt
        """
    @property
    def phase_time_s(self) -> float:
        """
        time since the start of tick t's phase (0 on its first tick), s
        """
    @property
    def stance_foot(self) -> Foot:
        """
        single-support foot at t + dt (double support: the foot that stays)
        """
    @property
    def standing(self) -> bool:
        """
        stopped with both feet down and the DCM settled
        """
    @property
    def status(self) -> PlannerStatus:
        """
        PlannerStatus of the producing update
        """
    @property
    def step_adjust(self) -> numpy.ndarray:
        """
        offset of the swing target from the planned footstep (step adjustment) (2,), m
        """
    @property
    def step_count(self) -> int:
        """
        touch-downs since reset, at t
        """
    @property
    def stopping(self) -> bool:
        """
        a stop is requested
        """
    @property
    def tick(self) -> int:
        """
        tick of time t: round(t / dt)
        """
    @property
    def v_cmd(self) -> numpy.ndarray:
        """
        ramped command at t (2,), m/s
        """
class WalkingPlanner:
    """
    DCM walking planner. update() never allocates or raises; the GIL is released while it runs.
    """
    def __init__(self, params: WalkingParams) -> None:
        """
        Validate params (ValueError naming the field).
        """
    def command_at(self, t: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]:
        """
        ramped command at absolute time t (2,), m/s
        """
    def request_stop(self) -> None:
        """
        Ramp to zero, place the last foot beside the stance foot, bring the DCM to the centre and stand.
        """
    def reset(self, t0: typing.SupportsFloat | typing.SupportsIndex, state: PlannerInput) -> PlannerStatus:
        """
        Standing start: both feet planted at the measured positions; steps (right foot first) when the commanded speed is non-zero. Runs one update; returns its PlannerStatus.
        """
    def reset_single_support(self, t0: typing.SupportsFloat | typing.SupportsIndex, state: PlannerInput, stance_foot: Foot, swing_foot_vel: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> PlannerStatus:
        """
        Hand-over from running: stance_foot touched down at t0, the other foot in the air at state.foot_pos moving with swing_foot_vel (3,). Runs one update.
        """
    def sample_plan(self, tau: typing.SupportsFloat | typing.SupportsIndex) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[2, 1]"]]:
        """
        DCM reference, its velocity and the reference CMP tau s after the last update.
        """
    def set_velocity(self, v_ref: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> None:
        """
        New target speed (3,) (z ignored), ramped by acc_max_mps2 from the next update.
        """
    def update(self, t: typing.SupportsFloat | typing.SupportsIndex, state: PlannerInput) -> PlannerStatus:
        """
        One tick at time t from the measured PlannerInput; returns a PlannerStatus.
        """
    def update_arrays(self, t: typing.SupportsFloat | typing.SupportsIndex, com_pos: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], com_vel: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], foot_pos: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"]) -> PlannerStatus:
        """
        update() from numpy arrays: com_pos/vel (3,), foot_pos (2, 3) [left; right].
        """
    @property
    def output(self) -> WalkingOutput:
        """
        WalkingOutput of the last update (overwritten by the next one)
        """
    @property
    def params(self) -> WalkingParams:
        """
        a copy of the parameters (phase times rounded to whole ticks)
        """
def to_string(status: PlannerStatus) -> str:
    """
    Name of a PlannerStatus.
    """
MAX_FOCUS_SAMPLES: int = 64
MAX_PREVIEW: int = 10
MAX_WALK_STEPS: int = 16
