"""The Kangaroo-like biped: load the MJCF by name and gather the whole-body controller's inputs.

:func:`load_model` returns a ``mujoco.MjModel`` of a model shipped in ``runsim/models``;
:class:`KangarooIndices` names its joints, bodies and sites; :func:`standing_qpos` builds a
pose with the feet flat on the floor and the passive linkage closed; :class:`DynamicsGatherer`
fills preallocated numpy buffers with everything ``runsim._core.wbc.WholeBodyController.update``
needs (mass matrix, bias forces, foot/torso/linkage Jacobians and Jdot qdot) with as few
MuJoCo calls as possible (one ``mj_jac``/``mj_jacDot`` pair per foot, two ``mj_jacDot`` per
linkage, one ``mj_fullM``; the linkage Jacobian is read from MuJoCo's ``efc_J``).

Conventions: world frame z up; a foot's "foot point" is the centre of its sole (site
``foot_X``), its corners are the sites ``foot_X_c1..c4`` (0.21 x 0.09 m); foot Jacobians are
the hybrid Jacobians of thesis eq. 6.12, rows [linear; angular] in the world frame.

MuJoCo is imported lazily so that importing :mod:`runsim` does no work.
"""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    import mujoco

__all__ = [
    "MODELS",
    "TORQUE_LIMITS",
    "model_path",
    "load_model",
    "KangarooIndices",
    "close_linkage",
    "level_soles",
    "standing_qpos",
    "DynamicsGatherer",
    "wbc_model_arguments",
]

#: Models shipped in the package, by name.
MODELS: dict[str, str] = {"kangaroo": "kangaroo.xml"}

#: Torque-limit configurations: "robot" = the actuators' own limits in the MJCF
#: (80-230 N m revolute, 1100 N prismatic; kangaroo.md), "thesis" = 1000 on every joint (Fig. 7.6).
TORQUE_LIMITS = ("robot", "thesis")
THESIS_TORQUE_LIMIT = 1000.0

SIDES = ("l", "r")
#: Actuated joints per leg, in actuator order.
LEG_JOINTS = ("hip_yaw", "hip_pitch", "hip_roll", "leg_length", "ankle_pitch", "ankle_roll")
PASSIVE_JOINTS = ("femur", "knee")


def model_path(name: str = "kangaroo") -> Path:
    """Path of a shipped MJCF by name. Raises ValueError for an unknown name."""
    if name not in MODELS:
        raise ValueError(f"model name: unknown model {name!r}, choose one of {sorted(MODELS)}")
    return Path(str(resources.files("runsim") / "models" / MODELS[name]))


def load_model(
    name: str = "kangaroo", *, timestep_s: float | None = None, torque_limits: str = "robot",
    floor_friction: float | None = None,
) -> "mujoco.MjModel":
    """Load a shipped model by name.

    Args:
        name: key of :data:`MODELS`.
        timestep_s: simulator timestep (default: the MJCF's 1 ms).
        torque_limits: "robot" (the actuators' own ranges) or "thesis" (1000 N m / N everywhere).
        floor_friction: sliding friction coefficient of the geoms "floor", "sole_l" and "sole_r"
            (default: the MJCF's 1). MuJoCo takes the larger of two geoms' coefficients, so all
            three are set.
    """
    import mujoco

    if torque_limits not in TORQUE_LIMITS:
        raise ValueError(f"torque_limits: must be one of {TORQUE_LIMITS}, got {torque_limits!r}")
    m = mujoco.MjModel.from_xml_path(str(model_path(name)))
    if timestep_s is not None:
        if not (0.0 < timestep_s <= 0.01):
            raise ValueError(f"timestep_s: must be in (0, 0.01] s, got {timestep_s!r}")
        m.opt.timestep = timestep_s
    if floor_friction is not None:
        if not (0.0 < floor_friction <= 5.0):
            raise ValueError(f"floor_friction: must be in (0, 5], got {floor_friction!r}")
        for g in ("floor", "sole_l", "sole_r"):
            m.geom(g).friction[0] = floor_friction
    if torque_limits == "thesis":
        m.actuator_ctrlrange[:, 0] = -THESIS_TORQUE_LIMIT
        m.actuator_ctrlrange[:, 1] = THESIS_TORQUE_LIMIT
    return m


@dataclasses.dataclass(frozen=True)
class KangarooIndices:
    """Ids and addresses of the model's named elements (left = index 0, right = index 1)."""

    base_body: int
    foot_bodies: tuple[int, int]
    foot_sites: tuple[int, int]
    corner_sites: tuple[tuple[int, int, int, int], tuple[int, int, int, int]]
    link_shank_sites: tuple[int, int]
    link_shank_bodies: tuple[int, int]
    link_ankle_sites: tuple[int, int]
    link_ankle_bodies: tuple[int, int]
    actuated_dofs: tuple[int, ...]  # dof address of each actuator's joint, actuator order
    actuated_qpos: tuple[int, ...]
    passive_qpos: tuple[tuple[int, int], tuple[int, int]]  # (femur, knee) per leg
    passive_dofs: tuple[tuple[int, int], tuple[int, int]]

    @staticmethod
    def of(m: "mujoco.MjModel") -> "KangarooIndices":
        import mujoco

        def oid(kind: Any, name: str) -> int:
            i = mujoco.mj_name2id(m, kind, name)
            if i < 0:
                raise ValueError(f"model: element {name!r} missing")
            return int(i)

        body, site, joint = mujoco.mjtObj.mjOBJ_BODY, mujoco.mjtObj.mjOBJ_SITE, mujoco.mjtObj.mjOBJ_JOINT
        act_j = [int(m.actuator_trnid[a, 0]) for a in range(m.nu)]
        return KangarooIndices(
            base_body=oid(body, "base"),
            foot_bodies=tuple(oid(body, f"leg_{s}_5") for s in SIDES),  # type: ignore[arg-type]
            foot_sites=tuple(oid(site, f"foot_{s}") for s in SIDES),  # type: ignore[arg-type]
            corner_sites=tuple(tuple(oid(site, f"foot_{s}_c{c}") for c in range(1, 5)) for s in SIDES),  # type: ignore[arg-type]
            link_shank_sites=tuple(oid(site, f"link_shank_{s}") for s in SIDES),  # type: ignore[arg-type]
            link_shank_bodies=tuple(oid(body, f"leg_{s}_knee") for s in SIDES),  # type: ignore[arg-type]
            link_ankle_sites=tuple(oid(site, f"link_ankle_{s}") for s in SIDES),  # type: ignore[arg-type]
            link_ankle_bodies=tuple(oid(body, f"leg_{s}_4") for s in SIDES),  # type: ignore[arg-type]
            actuated_dofs=tuple(int(m.jnt_dofadr[j]) for j in act_j),
            actuated_qpos=tuple(int(m.jnt_qposadr[j]) for j in act_j),
            passive_qpos=tuple(  # type: ignore[arg-type]
                tuple(int(m.jnt_qposadr[oid(joint, f"{p}_{s}")]) for p in PASSIVE_JOINTS) for s in SIDES
            ),
            passive_dofs=tuple(  # type: ignore[arg-type]
                tuple(int(m.jnt_dofadr[oid(joint, f"{p}_{s}")]) for p in PASSIVE_JOINTS) for s in SIDES
            ),
        )


def close_linkage(m: "mujoco.MjModel", d: "mujoco.MjData", *, tol_m: float = 1e-12, max_iter: int = 50) -> float:
    """Solve the passive femur/knee angles so that each leg's `connect` residual vanishes.

    Gauss-Newton on the two passive angles of each leg (the residual lies in the leg's sagittal
    plane: two equations, two unknowns), all other joints held. Modifies ``d.qpos`` and runs
    ``mj_kinematics``. Returns the largest residual norm left, in metres.
    """
    import mujoco

    idx = KangarooIndices.of(m)
    jacp_a = np.zeros((3, m.nv))
    jacp_b = np.zeros((3, m.nv))
    worst = 0.0
    for leg in range(2):
        qa = list(idx.passive_qpos[leg])
        va = list(idx.passive_dofs[leg])
        for _ in range(max_iter):
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            pa = d.site_xpos[idx.link_shank_sites[leg]]
            pb = d.site_xpos[idx.link_ankle_sites[leg]]
            r = pa - pb
            if np.linalg.norm(r) < tol_m:
                break
            mujoco.mj_jac(m, d, jacp_a, None, pa, idx.link_shank_bodies[leg])
            mujoco.mj_jac(m, d, jacp_b, None, pb, idx.link_ankle_bodies[leg])
            J = (jacp_a - jacp_b)[:, va]
            step = np.linalg.lstsq(J, -r, rcond=None)[0]
            d.qpos[qa] += step
        mujoco.mj_kinematics(m, d)
        worst = max(worst, float(np.linalg.norm(d.site_xpos[idx.link_shank_sites[leg]] - d.site_xpos[idx.link_ankle_sites[leg]])))
    return worst


def level_soles(m: "mujoco.MjModel", d: "mujoco.MjData", *, tol_rad: float = 1e-12, max_iter: int = 50) -> float:
    """Solve each leg's ankle pitch and roll so that its sole's normal is the world z axis.

    Gauss-Newton on the two ankle angles of each leg (two equations: the x and y components of
    the foot frame's z axis; the ankle-roll axis is tilted, so roll and pitch both enter), every
    other joint held. The ankle joints do not move the linkage's ankle point, so this can run
    before :func:`close_linkage`. Modifies ``d.qpos``, runs ``mj_kinematics``; returns the
    largest tilt left (rad).
    """
    import mujoco

    idx = KangarooIndices.of(m)
    jacr = np.zeros((3, m.nv))
    worst = 0.0
    for leg, side in enumerate(SIDES):
        joints = [m.joint(f"{j}_{side}").id for j in ("ankle_pitch", "ankle_roll")]
        qa = [int(m.jnt_qposadr[j]) for j in joints]
        va = [int(m.jnt_dofadr[j]) for j in joints]
        body = idx.foot_bodies[leg]
        for _ in range(max_iter):
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            z = d.xmat[body].reshape(3, 3)[:, 2]
            if np.hypot(z[0], z[1]) < tol_rad:
                break
            mujoco.mj_jacBody(m, d, None, jacr, body)
            # dz = omega x z per unit joint velocity; keep the x and y rows
            J = np.cross(jacr[:, va].T, z).T[:2]
            d.qpos[qa] += np.linalg.lstsq(J, -z[:2], rcond=None)[0]
        mujoco.mj_kinematics(m, d)
        z = d.xmat[body].reshape(3, 3)[:, 2]
        worst = max(worst, float(np.arcsin(min(1.0, np.hypot(z[0], z[1])))))
    return worst


def standing_qpos(
    m: "mujoco.MjModel",
    *,
    leg_length_m: float = 0.65,
    hip_roll_rad: float = 0.0,
    penetration_m: float = 0.0005,
) -> np.ndarray:
    """A standing pose: torso upright, both legs of length ``leg_length_m``, soles flat on the floor.

    Joint values are taken relative to the model's reference pose (qpos0: the ankle pitch's ref is
    PAL's 0.34 rad of a level sole). The ankle pitch and roll are then solved so that the soles
    are level (:func:`level_soles`; with zero hip roll they stay at the reference); the base height
    is set so that the lowest sole corner is ``penetration_m`` below the floor (MuJoCo's soft
    contact carries the robot at a small penetration, so starting there avoids a drop).
    """
    import mujoco

    lo, hi = 0.132, 0.714
    if not (lo <= leg_length_m <= hi):
        raise ValueError(f"leg_length_m: must be in [{lo}, {hi}] m, got {leg_length_m!r}")
    idx = KangarooIndices.of(m)
    d = mujoco.MjData(m)
    q = d.qpos
    q[:] = m.qpos0
    q[0:3] = (0.0, 0.0, 1.0)
    q[3:7] = (1.0, 0.0, 0.0, 0.0)
    per_leg = {"hip_yaw": 0.0, "hip_pitch": 0.0, "hip_roll": hip_roll_rad, "leg_length": leg_length_m,
               "ankle_pitch": 0.0, "ankle_roll": 0.0}
    for a in range(m.nu):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, a)
        joint = name.rsplit("_", 1)[0]
        sign = 1.0 if name.endswith("_l") or joint not in ("hip_roll", "ankle_roll") else -1.0
        # relative to the joint's reference (MJCF `ref`, qpos0): the ankle pitch's is PAL's 0.34 rad
        # offset of a level sole, the others are 0
        q[idx.actuated_qpos[a]] = m.qpos0[idx.actuated_qpos[a]] + sign * per_leg[joint]
    tilt = level_soles(m, d)
    if tilt > 1e-9:
        raise RuntimeError(f"standing_qpos: soles not level (tilt {tilt:.3e} rad)")
    # linear approximation of the linkage as the Newton start (kangaroo.md)
    for leg in range(2):
        q[idx.passive_qpos[leg][0]] = 1.69435 * leg_length_m - 0.096145
        q[idx.passive_qpos[leg][1]] = 3.38877 * leg_length_m - 0.19229
    resid = close_linkage(m, d)
    if resid > 1e-9:
        raise RuntimeError(f"standing_qpos: linkage did not close (residual {resid:.3e} m)")
    mujoco.mj_kinematics(m, d)
    zmin = min(float(d.site_xpos[s][2]) for legc in idx.corner_sites for s in legc)
    q[2] -= zmin + penetration_m
    return q.copy()


def wbc_model_arguments(m: "mujoco.MjModel") -> dict[str, Any]:
    """The arguments of ``runsim._core.wbc.WbcModel`` for this MuJoCo model.

    Returns nv, actuated_dofs, tau_max (from the actuators' ctrlrange), the corner offsets of
    each foot relative to its foot point in the foot frame (2 x 3 x 4), the total mass, the
    number of linkage constraints (the model's `connect` equalities) and the dof tree
    (``dof_parentid``: the sparsity of M that the controller's factorization uses).
    """
    import mujoco

    idx = KangarooIndices.of(m)
    corners = np.zeros((2, 3, 4))
    for k in range(2):
        body = idx.foot_bodies[k]
        if m.site_bodyid[idx.foot_sites[k]] != body:
            raise ValueError("model: foot site is not on the foot body")
        p0 = m.site_pos[idx.foot_sites[k]]
        for c, s in enumerate(idx.corner_sites[k]):
            if m.site_bodyid[s] != body:
                raise ValueError("model: corner site is not on the foot body")
            # site frames are not rotated relative to the foot body here (checked in test_model)
            corners[k, :, c] = m.site_pos[s] - p0
    tau_max = np.minimum(-m.actuator_ctrlrange[:, 0], m.actuator_ctrlrange[:, 1]).astype(float)
    n_links = int(np.sum(m.eq_type == mujoco.mjtEq.mjEQ_CONNECT))
    return {
        "nv": int(m.nv),
        "actuated_dofs": list(idx.actuated_dofs),
        "tau_max": tau_max,
        "corners": corners,
        "mass": float(np.sum(m.body_mass)),
        "n_links": n_links,
        "dof_parent": [int(p) for p in m.dof_parentid],
    }


class DynamicsGatherer:
    """Preallocated buffers with the controller's inputs, refreshed by :meth:`gather`.

    Call :meth:`gather` after ``mj_step1`` (or ``mj_forward``) so that ``qM``, ``qfrc_bias``,
    ``qfrc_passive``, ``cvel`` and the kinematics describe the current state. The buffers are
    C-order float64 arrays that the bindings read without copying:

    * ``M`` (nv x nv), ``h = qfrc_bias - qfrc_passive`` (nv), ``qvel`` is ``d.qvel`` itself;
    * ``J_feet`` (12 x nv, rows [lin; ang] per foot at the sole centre), ``dJqd_feet`` (12);
    * ``foot_pos`` (2 x 3), ``foot_rot`` (6 x 3);
    * ``J_torso`` (3 x nv), ``dJqd_torso`` (3), ``torso_rot`` (3 x 3): the free joint's angular
      velocity is expressed in the base frame, so J_torso = [0, R, 0] and Jdot_torso qdot =
      R (omega_b x omega_b) = 0 (checked against mj_jacBody/mj_jacDot in the tests);
    * ``J_link`` (6 x nv) and ``dJqd_link`` (6): Jacobian of p_shank - p_ankle per leg.
    """

    def __init__(self, m: "mujoco.MjModel", d: "mujoco.MjData") -> None:
        self.m = m
        self.d = d
        self.idx = KangarooIndices.of(m)
        nv = m.nv
        self.M = np.zeros((nv, nv))
        self.h = np.zeros(nv)
        self.J_feet = np.zeros((12, nv))
        self.Jd_feet = np.zeros((12, nv))
        self.dJqd_feet = np.zeros(12)
        self.foot_pos = np.zeros((2, 3))
        self.foot_rot = np.zeros((6, 3))
        self.J_torso = np.zeros((3, nv))
        self.dJqd_torso = np.zeros(3)
        self.torso_rot = np.zeros((3, 3))
        self.J_link = np.zeros((6, nv))
        self.Jd_link = np.zeros((6, nv))
        self.dJqd_link = np.zeros(6)
        self._jdb = np.zeros((6, nv))  # ankle-point Jdot (translational), rows 3k..3k+2
        self.com = np.zeros(3)
        self.com_vel = np.zeros(3)
        self._n_link_entries = self._check_linkage_rows()
        self._foot_sites = np.array(self.idx.foot_sites)
        self._foot_rot9 = self.foot_rot.reshape(2, 9)  # a view: rows 3k..3k+2 are foot k's R

    def _check_linkage_rows(self) -> int:
        """The linkage Jacobian is read from efc_J: check that its first 6 rows are the two
        connects (site1 = shank point, site2 = ankle point, left then right, always active)
        and that MuJoCo's constraint Jacobian is dense. Returns 6 nv."""
        import mujoco

        m, idx = self.m, self.idx
        dense = m.opt.jacobian == mujoco.mjtJacobian.mjJAC_DENSE or (
            m.opt.jacobian == mujoco.mjtJacobian.mjJAC_AUTO and m.nv < 60)
        ok = dense and m.neq == 2 and all(
            m.eq_type[k] == mujoco.mjtEq.mjEQ_CONNECT and m.eq_objtype[k] == mujoco.mjtObj.mjOBJ_SITE
            and m.eq_obj1id[k] == idx.link_shank_sites[k] and m.eq_obj2id[k] == idx.link_ankle_sites[k]
            for k in range(2))
        if not ok:
            raise ValueError("model: the linkage must be two always-active site connects (shank point, ankle point; "
                             "left, right) and the constraint Jacobian dense (DynamicsGatherer reads efc_J)")
        return 6 * m.nv

    def gather(self) -> None:
        """Refresh every buffer from the current MjData (see the class docstring).

        9 MuJoCo calls: ``mj_fullM``, per foot one ``mj_jac`` + one ``mj_jacDot`` at the sole
        centre, per leg two ``mj_jacDot`` (linkage points). The linkage Jacobian is MuJoCo's own
        row block of the two ``connect`` equalities in ``efc_J`` (dense, the first 6 rows; its
        definition J(site1) - J(site2) is ours, checked in the constructor and against mj_jac in
        tests/python/test_wbc_dynamics.py).
        """
        import mujoco

        m, d, idx = self.m, self.d, self.idx
        mujoco.mj_fullM(m, d, self.M)  # MuJoCo 4.0 signature: (m, d, dst)
        np.subtract(d.qfrc_bias, d.qfrc_passive, out=self.h)
        xpos, xmat = d.site_xpos, d.site_xmat
        J, Jd, Jl, Jdl, jdb = self.J_feet, self.Jd_feet, self.J_link, self.Jd_link, self._jdb
        for k in range(2):
            site, body = idx.foot_sites[k], idx.foot_bodies[k]
            pt = xpos[site]
            r0 = 6 * k
            mujoco.mj_jac(m, d, J[r0 : r0 + 3], J[r0 + 3 : r0 + 6], pt, body)
            mujoco.mj_jacDot(m, d, Jd[r0 : r0 + 3], Jd[r0 + 3 : r0 + 6], pt, body)
            # linkage: shank point on the knee body minus ankle point on the ankle-pitch body
            s3 = slice(3 * k, 3 * k + 3)
            mujoco.mj_jacDot(m, d, Jdl[s3], None, xpos[idx.link_shank_sites[k]], idx.link_shank_bodies[k])
            mujoco.mj_jacDot(m, d, jdb[s3], None, xpos[idx.link_ankle_sites[k]], idx.link_ankle_bodies[k])
        np.take(xpos, self._foot_sites, axis=0, out=self.foot_pos)
        np.take(xmat, self._foot_sites, axis=0, out=self._foot_rot9)  # (2, 9) view of foot_rot
        Jl[:] = d.efc_J[: self._n_link_entries].reshape(Jl.shape)
        np.subtract(Jdl, jdb, out=Jdl)
        np.dot(Jd, d.qvel, out=self.dJqd_feet)
        np.dot(Jdl, d.qvel, out=self.dJqd_link)
        R = d.xmat[idx.base_body].reshape(3, 3)
        self.torso_rot[:] = R
        self.J_torso[:, 3:6] = R
        # com and its velocity (for the stance/CoM stabiliser, not the controller's inputs)
        self.com[:] = d.subtree_com[0]

    def update_com_velocity(self) -> None:
        """Whole-body CoM velocity into ``com_vel`` (one ``mj_subtreeVel``)."""
        import mujoco

        mujoco.mj_subtreeVel(self.m, self.d)
        self.com_vel[:] = self.d.subtree_linvel[0]

    def update_args(self) -> tuple[np.ndarray, ...]:
        """The arguments of ``WholeBodyController.update`` in order (views, no copies)."""
        return (self.M, self.h, self.d.qvel, self.J_feet, self.dJqd_feet, self.foot_pos, self.foot_rot,
                self.J_torso, self.dJqd_torso, self.torso_rot, self.J_link, self.dJqd_link)
