"""
Inverse-dynamics whole-body controller (runsim::wbc, thesis ch. 6)
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import runsim._core.qp
import typing
__all__: list[str] = ['Foot', 'FootMode', 'WbcModel', 'WbcSettings', 'WbcStatus', 'WholeBodyController', 'centroidal_angular_momentum']
class Foot:
    """
    Foot index of the whole-body controller.
    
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
class FootMode:
    """
    Commanded foot mode; the contact scale ramps towards it.
    
    Members:
    
      STANCE : foot in contact: contact scale -> 1
    
      SWING : foot in the air: contact scale -> 0, forces fixed to zero
    """
    STANCE: typing.ClassVar[FootMode]
    SWING: typing.ClassVar[FootMode]
    __members__: typing.ClassVar[dict[str, FootMode]]
    @typing.overload
    def __eq__(self, other: FootMode) -> bool:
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
    def __ne__(self, other: FootMode) -> bool:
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
class WbcStatus:
    """
    Outcome of WholeBodyController.update().
    
    Members:
    
      OK : QP solved; tau is optimal
    
      INVALID_INPUT : NaN/Inf or wrong sizes in the inputs
    
      MASS_MATRIX_NOT_PD : M is not positive definite
    
      QP_INFEASIBLE : constraints conflict; see describe_conflicts()
    
      QP_MAX_ITERATIONS : QP iteration limit reached
    
      QP_FAILED : other QP failure
    
      MASS_MATRIX_NOT_TREE : M has an entry outside WbcModel.dof_parent's tree pattern (checked on the first update)
    """
    INVALID_INPUT: typing.ClassVar[WbcStatus]
    MASS_MATRIX_NOT_PD: typing.ClassVar[WbcStatus]
    MASS_MATRIX_NOT_TREE: typing.ClassVar[WbcStatus]
    OK: typing.ClassVar[WbcStatus]
    QP_FAILED: typing.ClassVar[WbcStatus]
    QP_INFEASIBLE: typing.ClassVar[WbcStatus]
    QP_MAX_ITERATIONS: typing.ClassVar[WbcStatus]
    __members__: typing.ClassVar[dict[str, WbcStatus]]
    @typing.overload
    def __eq__(self, other: WbcStatus) -> bool:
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
    def __ne__(self, other: WbcStatus) -> bool:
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
class WbcModel:
    """
    Robot description for the whole-body controller.
    """
    def __init__(self, nv: typing.SupportsInt | typing.SupportsIndex, actuated_dofs: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], tau_max: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], corners: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], mass: typing.SupportsFloat | typing.SupportsIndex, n_links: typing.SupportsInt | typing.SupportsIndex, dof_parent: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = []) -> None:
        """
        nv generalized velocities; actuated_dofs (n_act,) dof indices S selects; tau_max (n_act,) limits (N m / N); corners (2, 3, 4) contact corners in the foot frame relative to the foot point (m); mass (kg); n_links linkage point constraints; dof_parent (nv,) parent dof of each dof, -1 for the root (MuJoCo's dof_parentid: M's tree sparsity; empty: M dense). Raises ValueError naming a bad parameter.
        """
    @property
    def actuated_dofs(self) -> list[int]:
        ...
    @property
    def dof_parent(self) -> list[int]:
        ...
    @property
    def mass(self) -> float:
        ...
    @property
    def n_links(self) -> int:
        ...
    @property
    def nv(self) -> int:
        ...
    @property
    def tau_max(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class WbcSettings:
    """
    Weights, gains and limits of the controller (defaults: thesis Table A.5). fields() describes every attribute; validate() raises ValueError naming a bad field.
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
    def dt(self) -> float:
        """
        control period (advances the ramp), s
        """
    @dt.setter
    def dt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fallback_decay(self) -> float:
        """
        fallback torque = decay * previous torque
        """
    @fallback_decay.setter
    def fallback_decay(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def friction_margin(self) -> float:
        """
        fraction of mu the planned corner forces may use (ours; keeps them off MuJoCo's cone, where its soft contact creeps; docs/mujoco_run.md, Friction)
        """
    @friction_margin.setter
    def friction_margin(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fz_max(self) -> float:
        """
        max normal force per contact point (our choice), N
        """
    @fz_max.setter
    def fz_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fz_min(self) -> float:
        """
        min normal force per contact point in stance (thesis: 0; ours keeps the CoP off the sole's edge; <= fz_max), N
        """
    @fz_min.setter
    def fz_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kd_foot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        swing-foot velocity gain (Table A.5), 1/s
        """
    @kd_foot.setter
    def kd_foot(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def kd_foot_rot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        swing-foot angular damping (Table A.5), 1/s
        """
    @kd_foot_rot.setter
    def kd_foot_rot(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def kd_stance(self) -> float:
        """
        stance-foot drift damping (ours; 0 = the thesis's bare zero acceleration; 20 stops the slow roll-up of a sole seen when the CoM sits over the other foot, at the price of a larger QP/simulator mismatch), 1/s
        """
    @kd_stance.setter
    def kd_stance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kd_torso(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        torso angular damping (Table A.5), 1/s
        """
    @kd_torso.setter
    def kd_torso(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def kd_torso_push(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        torso angular damping per axis while a push is recovered (set_push_recovery; ours, issue 12; an axis at 0 keeps kd_torso's: all 0 = off), 1/s
        """
    @kd_torso_push.setter
    def kd_torso_push(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def kd_yaw_momentum(self) -> float:
        """
        damping of the vertical centroidal angular momentum by the feet (ours, issue 12), 1/s
        """
    @kd_yaw_momentum.setter
    def kd_yaw_momentum(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kd_yaw_momentum_low_friction(self) -> float:
        """
        yaw-momentum damping when mu < low_friction_mu (ours; mujoco_run_low_friction's), 1/s
        """
    @kd_yaw_momentum_low_friction.setter
    def kd_yaw_momentum_low_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kp_foot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        swing-foot position stiffness (Table A.5), 1/s^2
        """
    @kp_foot.setter
    def kp_foot(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def kp_foot_rot(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        swing-foot orientation stiffness (Table A.5), 1/s^2
        """
    @kp_foot_rot.setter
    def kp_foot_rot(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def kp_stance_rot(self) -> float:
        """
        stance-foot tilt stiffness (ours; 0 = thesis), 1/s^2
        """
    @kp_stance_rot.setter
    def kp_stance_rot(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kp_torso(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        torso orientation stiffness per world axis (Table A.5), 1/s^2
        """
    @kp_torso.setter
    def kp_torso(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def kp_torso_pitch_forward(self) -> float:
        """
        torso pitch stiffness while the torso leans forward of its reference (ours, issue 12; 0 = kp_torso's y for both signs, the thesis), 1/s^2
        """
    @kp_torso_pitch_forward.setter
    def kp_torso_pitch_forward(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kp_torso_push(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        torso stiffness per axis while a push is recovered (set_push_recovery; ours, issue 12; an axis at 0 keeps kp_torso's, after the kp_torso_pitch_forward rule: all 0 = off), 1/s^2
        """
    @kp_torso_push.setter
    def kp_torso_push(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def low_friction(self) -> bool:
        """
        mu < low_friction_mu: the yaw-momentum task's low-friction pair applies
        """
    @property
    def low_friction_mu(self) -> float:
        """
        below this known floor friction mu the yaw-momentum task runs with its low-friction weight and damping (ours, issue 12's Monte Carlo; 0 = never)
        """
    @low_friction_mu.setter
    def low_friction_mu(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mu(self) -> float:
        """
        friction coefficient of the floor as the controller knows it (the model's floor: 1); the pyramid |f_x| + |f_y| <= friction_margin mu f_z is MuJoCo's pyramidal cone
        """
    @mu.setter
    def mu(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mu_qp(self) -> float:
        """
        the friction pyramid's coefficient, friction_margin * mu
        """
    @property
    def qp_max_iterations(self) -> int:
        """
        active-set iteration limit per tick
        """
    @qp_max_iterations.setter
    def qp_max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def ramp_time(self) -> float:
        """
        contact force ramp at touch-down/lift-off (our choice), s
        """
    @ramp_time.setter
    def ramp_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_com(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        CoM (leg force) task weight per axis (Table A.5), 1/N^2
        """
    @w_com.setter
    def w_com(self, arg0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 1]"]) -> None:
        ...
    @property
    def w_foot_rot_max(self) -> float:
        """
        swing-foot orientation weight at touch-down (Table A.5)
        """
    @w_foot_rot_max.setter
    def w_foot_rot_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_foot_rot_min(self) -> float:
        """
        ... at lift-off (our choice: 0.1 w_foot_rot_max)
        """
    @w_foot_rot_min.setter
    def w_foot_rot_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_link(self) -> float:
        """
        closed-linkage task weight (Table A.5)
        """
    @w_link.setter
    def w_link(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_reg_force(self) -> float:
        """
        contact-force regularisation (our choice: spreads the load over the corners, keeps the CoP off the sole edges), 1/N^2
        """
    @w_reg_force.setter
    def w_reg_force(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_reg_link(self) -> float:
        """
        linkage-force regularisation (our choice; the only curvature in the 2 directions of lambda that the planar linkage's redundant connect rows leave without effect: 1e-6 made the QP's Hessian fail Cholesky once w_stance >= 1500), 1/N^2
        """
    @w_reg_link.setter
    def w_reg_link(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_reg_tau(self) -> float:
        """
        torque regularisation (our choice; makes the QP strictly convex)
        """
    @w_reg_tau.setter
    def w_reg_tau(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_stance(self) -> float:
        """
        stance-foot (zero 6D acceleration) weight (Table A.5)
        """
    @w_stance.setter
    def w_stance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_swing_max(self) -> float:
        """
        swing-foot position weight at touch-down (Table A.5)
        """
    @w_swing_max.setter
    def w_swing_max(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_swing_min(self) -> float:
        """
        swing-foot position weight at lift-off (our choice: 0.1 w_swing_max)
        """
    @w_swing_min.setter
    def w_swing_min(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_torso(self) -> float:
        """
        torso orientation weight (Table A.5)
        """
    @w_torso.setter
    def w_torso(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_yaw_momentum(self) -> float:
        """
        vertical centroidal angular-momentum task weight (ours, issue 12: the contact forces' moment about the CoM tracks -kd_yaw_momentum L_z; 0 = off, the thesis's tasks), 1/(N m)^2
        """
    @w_yaw_momentum.setter
    def w_yaw_momentum(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def w_yaw_momentum_low_friction(self) -> float:
        """
        yaw-momentum task weight when mu < low_friction_mu (ours; mujoco_run_low_friction's), 1/(N m)^2
        """
    @w_yaw_momentum_low_friction.setter
    def w_yaw_momentum_low_friction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_momentum_damping(self) -> float:
        """
        the yaw-momentum task's damping in force
        """
    @property
    def yaw_momentum_weight(self) -> float:
        """
        the yaw-momentum task's weight in force
        """
class WholeBodyController:
    """
    Inverse-dynamics whole-body controller (thesis ch. 6).
    """
    def __init__(self, model: WbcModel, settings: WbcSettings = ...) -> None:
        """
        Size every buffer; ValueError for bad parameters.
        """
    def contact_scale(self, foot: Foot) -> float:
        """
        Contact scale in [0, 1] (force bound factor).
        """
    def describe_conflicts(self) -> str:
        """
        Text naming the conflicting constraints after QP_INFEASIBLE.
        """
    def foot_mode(self, foot: Foot) -> FootMode:
        ...
    def reset(self) -> None:
        """
        Forget previous torques and the warm start.
        """
    def set_com_acceleration(self, xdd_des: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]) -> None:
        """
        Desired CoM acceleration (3,), world, m/s^2.
        """
    def set_com_position(self, com: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]) -> None:
        """
        Whole-body CoM (3,), world, m: the yaw-momentum task's moment arms.
        """
    def set_foot_mode(self, foot: Foot, mode: FootMode, immediate: bool = False) -> None:
        """
        Command STANCE or SWING; the contact scale ramps (immediate=True jumps).
        """
    def set_foot_reference(self, foot: Foot, pos: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], vel: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], acc: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], rot: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]", "flags.f_contiguous"], swing_progress: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Swing-foot reference: pos, vel, acc (3,) of the foot point, rot (3, 3) world from foot, swing_progress in [0, 1] (time-varying weight).
        """
    def set_friction_coefficient(self, mu: typing.SupportsFloat | typing.SupportsIndex, low_friction_switch: bool = True) -> None:
        """
        The floor friction assumed from now on (the pyramid, and with low_friction_switch the yaw-momentum task's pair; starts at settings.mu)
        """
    def set_push_recovery(self, on: bool) -> None:
        """
        A push is being recovered: the torso stiffness and damping are kp_torso_push / kd_torso_push on their non-zero axes.
        """
    def set_torso_reference(self, rot: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]", "flags.f_contiguous"], omega: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"], domega: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]) -> None:
        """
        Torso orientation reference.
        """
    def update(self, M: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], h: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], qdot: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], J_feet: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], dJqd_feet: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], foot_pos: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], foot_rot: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], J_torso: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], dJqd_torso: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"], torso_rot: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], J_link: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.c_contiguous"], dJqd_link: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]) -> WbcStatus:
        """
        One control tick: build and solve the QP of thesis eq. 6.16.
        
        M (nv, nv) mass matrix; h (nv,) = C qdot + gravity - passive forces; qdot (nv,);
        J_feet (12, nv) hybrid foot Jacobians at the foot points, rows [lin; ang] per foot, world;
        dJqd_feet (12,) Jdot qdot; foot_pos (2, 3); foot_rot (6, 3) the two world-from-foot rotations;
        J_torso (3, nv) torso angular Jacobian; dJqd_torso (3,); torso_rot (3, 3);
        J_link (3 n_links, nv) Jacobian of the linkage residuals; dJqd_link (3 n_links,).
        C-order float64 arrays are read without copies. Releases the GIL. Returns a WbcStatus; the
        command is in tau (the damped previous torques when the status is not OK).
        """
    @property
    def contact_forces(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        contact forces (24,) = 8 points x [fx, fy, fz], left foot first, world, N (copy)
        """
    @property
    def contact_points(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 8]"]:
        """
        contact point positions (3, 8), world, view
        """
    @property
    def free_variables(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        """
        index into u of each QP variable (copy)
        """
    @property
    def friction_coefficient(self) -> float:
        """
        The floor friction in force (settings.mu until set_friction_coefficient)
        """
    @property
    def gradient(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def hessian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]:
        """
        Hessian of the QP solved (qp_n x qp_n; linkage forces condensed out), view
        """
    @property
    def inequality_matrix(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]:
        ...
    @property
    def inequality_upper(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def link_forces(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        linkage constraint forces (3 n_links,) (copy)
        """
    @property
    def lower_bounds(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def n_act(self) -> int:
        ...
    @property
    def n_in(self) -> int:
        """
        friction rows
        """
    @property
    def nu(self) -> int:
        """
        number of decision variables
        """
    @property
    def num_conflicts(self) -> int:
        ...
    @property
    def push_recovery(self) -> bool:
        ...
    @property
    def qdd(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        predicted qdd (nv,), view
        """
    @property
    def qp_iterations(self) -> int:
        ...
    @property
    def qp_n(self) -> int:
        """
        variables of the QP solved (torques, loaded feet's corner forces)
        """
    @property
    def qp_status(self) -> runsim._core.qp.QpStatus:
        ...
    @property
    def status(self) -> WbcStatus:
        ...
    @property
    def switch_friction_coefficient(self) -> float:
        """
        The friction the low-friction switch looks at
        """
    @property
    def task_errors(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[5, 1]"]:
        """
        [com N, torso, foot L, foot R, linkage] infinity norms, view
        """
    @property
    def task_qp_gradient(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        gradient of the task QP (copy)
        """
    @property
    def task_qp_hessian(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Hessian of the task QP (linkage forces last) (copy)
        """
    @property
    def task_qp_n(self) -> int:
        """
        variables of the task QP before condensing: qp_n + 3 n_links
        """
    @property
    def tau(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        torque command (n_act,), view
        """
    @property
    def u(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        decision vector (nu,), view
        """
    @property
    def upper_bounds(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def yaw_momentum(self) -> float:
        """
        centroidal angular momentum about z of the last update, kg m^2/s
        """
    @property
    def yaw_momentum_rate(self) -> float:
        """
        the solution's contact moment about the CoM's vertical, N m
        """
def centroidal_angular_momentum(M: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, n]"], qdot: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[m, 1]"], R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Centroidal angular momentum (3,), world, kg m^2/s, from the joint-space inertia M (free base first: world linear, base-frame angular velocity), qdot and the base rotation R (world from base).
    """
