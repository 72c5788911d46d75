"""The controller's inputs gathered from MuJoCo, and dynamics consistency in stance.

Truths: MuJoCo's own Jacobian routines and finite differences of its kinematics for the
gathered matrices; MuJoCo's forward dynamics (qacc after mj_step2 for the applied torques) for
the controller's predicted acceleration qdd = qdd_MB + Q u (thesis eq. 6.6).
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
_core = pytest.importorskip("runsim._core")

from runsim.sim import robot
from runsim.sim import wbc_sim  # noqa: E402
from runsim.config.wbc import StandConfig, WbcConfig  # noqa: E402


def _perturbed_state(seed: int = 0):
    m = robot.load_model()
    d = mujoco.MjData(m)
    d.qpos[:] = robot.standing_qpos(m)
    rng = np.random.default_rng(seed)
    d.qvel[:] = 0.3 * rng.standard_normal(m.nv)
    mujoco.mj_forward(m, d)
    return m, d


def test_gathered_jacobians_match_mujoco():
    m, d = _perturbed_state(1)
    g = robot.DynamicsGatherer(m, d)
    g.gather()
    idx = g.idx
    # mass matrix and h
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    np.testing.assert_allclose(g.M, M, atol=0)
    np.testing.assert_allclose(g.h, d.qfrc_bias - d.qfrc_passive, atol=0)
    # torso: the analytic [0, R, 0] equals MuJoCo's body rotation Jacobian, and Jdot qdot = 0
    jr = np.zeros((3, m.nv))
    mujoco.mj_jacBody(m, d, None, jr, idx.base_body)
    np.testing.assert_allclose(g.J_torso, jr, atol=1e-14)
    jdr = np.zeros((3, m.nv))
    mujoco.mj_jacDot(m, d, None, jdr, d.xpos[idx.base_body], idx.base_body)
    np.testing.assert_allclose(jdr @ d.qvel, g.dJqd_torso, atol=1e-12)
    # linkage Jacobian (read from MuJoCo's equality rows of efc_J): the difference of the point
    # Jacobians of the shank and ankle points, computed here with mj_jac
    eq_rows = np.flatnonzero(d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)
    np.testing.assert_array_equal(eq_rows, np.arange(6))
    ja, jb = np.zeros((3, m.nv)), np.zeros((3, m.nv))
    for k in range(2):
        mujoco.mj_jac(m, d, ja, None, d.site_xpos[idx.link_shank_sites[k]], idx.link_shank_bodies[k])
        mujoco.mj_jac(m, d, jb, None, d.site_xpos[idx.link_ankle_sites[k]], idx.link_ankle_bodies[k])
        np.testing.assert_allclose(g.J_link[3 * k : 3 * k + 3], ja - jb, atol=1e-12)


def test_jdot_qdot_matches_finite_differences():
    # (J(q + qdot h) - J(q - qdot h)) / 2h qdot  ~  Jdot qdot; central differences, O(h^2)
    m, d = _perturbed_state(2)
    g = robot.DynamicsGatherer(m, d)
    g.gather()
    dJ_feet, dJ_link = g.dJqd_feet.copy(), g.dJqd_link.copy()
    h = 1e-6
    q0 = d.qpos.copy()
    Js = []
    for sgn in (+1.0, -1.0):
        d.qpos[:] = q0
        mujoco.mj_integratePos(m, d.qpos, d.qvel, sgn * h)
        mujoco.mj_forward(m, d)
        g.gather()
        Js.append((g.J_feet.copy(), g.J_link.copy()))
    fd_feet = (Js[0][0] - Js[1][0]) / (2 * h) @ d.qvel
    fd_link = (Js[0][1] - Js[1][1]) / (2 * h) @ d.qvel
    # tolerance: O(h^2) truncation is ~1e-12; round-off of J/2h is ~1e-16/1e-6 * |qdot| ~ 1e-9
    tol = 1e-7
    err_f = np.abs(fd_feet - dJ_feet).max()
    err_l = np.abs(fd_link - dJ_link).max()
    assert err_f < tol, f"feet Jdot qdot residual {err_f:.3e} > {tol}"
    assert err_l < tol, f"link Jdot qdot residual {err_l:.3e} > {tol}"


# Dynamics consistency. The controller assumes rigid contacts and a rigid linkage; MuJoCo's are
# soft: each constraint's acceleration is a blend of its reference acceleration
# aref = -b v - k r (penetration and velocity of the constraint) and the unconstrained
# acceleration, weighted by the impedance d = 0.95..0.99 (contacts) and 0.99..0.999 (connect).
# The mismatch is therefore a few per cent of the accelerations involved plus the Baumgarte
# terms of the residual penetration velocity. Measured over 1.5 s of swaying stance with the
# default settings and the joint damping of before (0.5 / 0.1, see LOW_DAMPING): max |qacc - qdd|
# = 0.035 (rad/s^2 or m/s^2) for max |qdd| = 1.7, median relative error 2 %, 95th percentile
# 16 %. Thresholds: about 3x those numbers.
CONSISTENCY_ABS_TOL = 0.1  # rad/s^2 or m/s^2, infinity norm, every tick
CONSISTENCY_REL_MEDIAN_TOL = 0.06  # ||qacc - qdd|| / ||qdd||, median over ticks


def _sway_run(wbc: WbcConfig, n_ticks: int = 2000, settle: int = 500):
    cfg = StandConfig(wbc=wbc)
    loop = wbc_sim.ClosedLoop(cfg.wbc, cfg.sim)
    c0 = loop.com0.copy()
    c0[:2] = 0.5 * (loop.foot0[0, :2] + loop.foot0[1, :2])
    w, A = 2 * np.pi, 0.01  # 1 Hz, 1 cm sway in x and y, 0.5 cm in z
    shape = np.array([1.0, 1.0, 0.5])
    err, qdd = [], []
    t = 0.0

    def refs(lp):
        s, c = np.sin(w * t), np.cos(w * t)
        cr = c0 + A * s * shape
        lp.gather.update_com_velocity()
        xdd = -w * w * A * s * shape + 60 * (cr - lp.gather.com) + 15 * (A * w * c * shape - lp.gather.com_vel)
        lp.ctrl.set_com_acceleration(xdd)

    for i in range(n_ticks):
        t = i * cfg.sim.control_dt_s
        st = loop.tick(refs)
        assert st == _core.wbc.WbcStatus.OK, (i, st)
        if i >= settle:
            err.append(loop.d.qacc - loop.ctrl.qdd)
            qdd.append(loop.ctrl.qdd.copy())
    return np.array(err), np.array(qdd)


# With PAL's joint damping 6 (the default model, kangaroo.md) the same sway gives max |qacc - qdd|
# = 0.43 and a median relative error of 27 %: the light ankle links' damping makes their
# unconstrained acceleration large, and MuJoCo's soft contacts (impedance 0.95..0.99) let a part
# of it through (with the ankles' damping at 0.5 the error drops to 0.26 / 12 %). The strict
# check below therefore runs with the damping of before (0.5 actuated, 0.1 passive); the default
# model is checked against thresholds of about 2x its own measurement.
LOW_DAMPING = (0.5, 0.1)  # actuated, passive (N m s/rad, N s/m)
PAL_DAMPING_ABS_TOL = 1.0
PAL_DAMPING_REL_MEDIAN_TOL = 0.5


@pytest.fixture
def low_damping(monkeypatch):
    load = robot.load_model

    def load_low(*args, **kwargs):
        m = load(*args, **kwargs)
        passive = {int(m.jnt_dofadr[m.joint(f"{p}_{s}").id]) for p in robot.PASSIVE_JOINTS for s in robot.SIDES}
        for v in range(6, m.nv):
            m.dof_damping[v] = LOW_DAMPING[1] if v in passive else LOW_DAMPING[0]
        return m

    monkeypatch.setattr(wbc_sim.robot, "load_model", load_low)


def test_dynamics_consistency_in_stance(low_damping):
    err, qdd = _sway_run(WbcConfig())
    worst = np.abs(err).max()
    rel = np.linalg.norm(err, axis=1) / np.linalg.norm(qdd, axis=1)
    assert np.abs(qdd).max() > 0.5, "the sway must produce accelerations worth comparing"
    assert worst < CONSISTENCY_ABS_TOL, f"max |qacc - qdd| = {worst:.4f} > {CONSISTENCY_ABS_TOL}"
    med = float(np.median(rel))
    assert med < CONSISTENCY_REL_MEDIAN_TOL, f"median relative error {med:.4f} > {CONSISTENCY_REL_MEDIAN_TOL}"


def test_dynamics_consistency_in_stance_with_pals_damping():
    err, qdd = _sway_run(WbcConfig(), n_ticks=1000)
    worst = np.abs(err).max()
    med = float(np.median(np.linalg.norm(err, axis=1) / np.linalg.norm(qdd, axis=1)))
    assert worst < PAL_DAMPING_ABS_TOL and med < PAL_DAMPING_REL_MEDIAN_TOL, (worst, med)


def test_without_linkage_forces_the_prediction_is_wrong():
    # the closed linkage's constraint forces belong in the EoM: a controller that ignores them
    # (weight 0 and strong regularisation of lambda, i.e. lambda ~ 0) mispredicts by far more
    err_ok, _ = _sway_run(WbcConfig(), n_ticks=700, settle=500)
    err_bad, _ = _sway_run(WbcConfig(w_link=0.0, w_reg_link=1e6), n_ticks=700, settle=500)
    assert np.abs(err_bad).max() > 10 * np.abs(err_ok).max(), (np.abs(err_bad).max(), np.abs(err_ok).max())


# Rank of the linkage Jacobian: singular values below this count as zero (they are ~1e-16 of
# the nonzero ones, which are O(1) m/m; any value far below the smallest nonzero 0.6 would do).
LINK_RANK_TOL = 1e-9
# Relative tolerance on "H's eigenvalue in a null direction of J_link' equals w_reg_link": the
# eigensolver's error is ~eps * lambda_max ~ 1e-16 * 1e7 = 1e-9 absolute, 1e-5 of 1e-4.
HESSIAN_NULL_EIG_RTOL = 1e-3


def test_linkage_null_directions_are_held_by_the_regularisation_only():
    # MuJoCo's connect of a planar linkage gives 3 rows of which 2 are independent: J_link
    # (6 x nv) has rank 4, so lambda in null(J_link') does nothing and the QP's only curvature
    # there is w_reg_link (WbcSettings.w_reg_link). With the 1e-6 of before this made H so
    # ill-conditioned that its Cholesky failed once w_stance was raised to 1500.
    cfg = StandConfig()
    loop = wbc_sim.ClosedLoop(cfg.wbc, cfg.sim)
    assert loop.tick() == _core.wbc.WbcStatus.OK
    Jl = loop.gather.J_link
    sv = np.linalg.svd(Jl, compute_uv=False)
    rank = int(np.sum(sv > LINK_RANK_TOL * sv[0]))
    assert rank == 4, f"J_link singular values {sv}"
    _, _, Vt = np.linalg.svd(Jl.T)
    null = Vt[rank:]  # directions of lambda with J_link' lambda = 0
    # the task QP is over the free variables; in double stance all are free and lambda is last
    # (the QP solved has lambda condensed out: test_condensed_qp_is_the_task_qp below)
    H = np.asarray(loop.ctrl.task_qp_hessian)
    assert H.shape[0] == loop.ctrl.nu
    nl = Jl.shape[0]
    Hll = H[-nl:, -nl:]
    for v in null:
        # a lambda-only direction: u = [0, 0, v]; H u = (D' W D + R) u and D u = 0
        hu = H[:, -nl:] @ v
        np.testing.assert_allclose(hu[-nl:], cfg.wbc.w_reg_link * v, rtol=0, atol=HESSIAN_NULL_EIG_RTOL * cfg.wbc.w_reg_link)
        assert np.abs(hu[:-nl]).max() < HESSIAN_NULL_EIG_RTOL * cfg.wbc.w_reg_link
    assert np.allclose(Hll, Hll.T)


@pytest.mark.parametrize("swing", [(), ("RIGHT",), ("LEFT", "RIGHT")])
def test_condensed_qp_is_the_task_qp(swing):
    # the Kangaroo model's WBC problem: the QP solved (linkage forces condensed out, their
    # optimum recovered) against the task QP with lambda among the variables, solved cold by a
    # second solver: same torques and corner forces, same cost, same J_link' lambda
    cfg = StandConfig()
    loop = wbc_sim.ClosedLoop(cfg.wbc, cfg.sim)
    for _ in range(3):
        assert loop.tick() == _core.wbc.WbcStatus.OK
    for f in swing:
        loop.ctrl.set_foot_mode(getattr(_core.wbc.Foot, f), _core.wbc.FootMode.SWING, True)
    assert loop.tick() == _core.wbc.WbcStatus.OK
    c = loop.ctrl
    nl = loop.gather.J_link.shape[0]
    n, nq = c.task_qp_n, c.qp_n
    assert n == nq + nl and nq == c.n_act + 12 * (2 - len(swing))
    H, g = c.task_qp_hessian, c.task_qp_gradient
    A = np.zeros((len(c.inequality_upper), n))
    A[:, :nq] = c.inequality_matrix
    lb = np.concatenate([c.lower_bounds, np.full(nl, -np.inf)])
    ub = np.concatenate([c.upper_bounds, np.full(nl, np.inf)])
    s = _core.qp.QpSolver(n, 0, A.shape[0])
    st = s.solve(np.ascontiguousarray(H), g, A=A, l=np.full(A.shape[0], -np.inf), u=np.array(c.inequality_upper), lb=lb, ub=ub)
    assert st == _core.qp.QpStatus.OPTIMAL
    w = np.array(s.x)
    v = np.concatenate([np.asarray(c.u)[c.free_variables], c.link_forces])
    un = np.abs(v).max()
    # the task QP is badly conditioned (cond(H) ~7e10 in stance: lambda's redundant directions
    # held by w_reg_link alone), so the reference solve itself carries a forward error far above
    # 1e-9 relative (measured 1.7e-9 in double stance); 1e-8 relative is ~6x above what is seen
    assert np.abs(v[:nq] - w[:nq]).max() < 1e-8 * un
    Jl = loop.gather.J_link
    assert np.abs(Jl.T @ (v[nq:] - w[nq:])).max() < 1e-9 * np.abs(Jl).max() * un
    cost = lambda x: 0.5 * x @ H @ x + g @ x  # noqa: E731
    # the condensed solution is the minimiser: its cost is no higher than the reference's, up to
    # the rounding of evaluating a cost of ~1e7 from terms of ~1e10
    assert cost(v) - cost(w) <= 1e-12 * (abs(cost(w)) + 1.0)
    # and the QP solved is better conditioned than the task QP (H_ll's w_reg_link eigenvalues gone)
    assert np.linalg.cond(np.asarray(c.hessian)) < np.linalg.cond(H)
    # lambda is the minimiser given the rest: the task QP's lambda rows of stationarity vanish
    r = H[nq:] @ v + g[nq:]
    assert np.abs(r).max() < 1e-9 * (1.0 + np.abs(H).max() * un)


def test_tree_factorization_of_m_equals_the_dense_one_on_the_robot():
    # the WBC factors M as L' D L on MuJoCo's dof tree (WbcModel.dof_parent = dof_parentid) and
    # skips the exact zeros of J; on the Kangaroo model a second controller with M treated as dense
    # (dof_parent empty), fed every tick the same measurement, references and foot modes, must give
    # the same u and qdd: double stance, then a foot ramping out to swing
    from runsim.config.wbc import to_settings

    cfg = StandConfig()
    loop = wbc_sim.ClosedLoop(cfg.wbc, cfg.sim)
    tree = loop.model_args["dof_parent"]
    assert len(tree) == loop.m.nv and tree[0] == -1 and any(p != k - 1 for k, p in enumerate(tree) if k > 0)
    dense_model = _core.wbc.WbcModel(**dict(loop.model_args, dof_parent=[]))
    assert list(dense_model.dof_parent) == [] and list(_core.wbc.WbcModel(**loop.model_args).dof_parent) == tree
    dense = _core.wbc.WholeBodyController(dense_model, to_settings(cfg.wbc, cfg.sim))
    for k, f in enumerate(loop.feet):
        dense.set_foot_reference(f, loop.foot0[k], np.zeros(3), np.zeros(3), loop.foot_rot0[3 * k : 3 * k + 3], 0.0)
        dense.set_foot_mode(f, _core.wbc.FootMode.STANCE, True)
    dense.set_torso_reference(np.eye(3), np.zeros(3), np.zeros(3))
    worst = 0.0
    for k in range(60):
        if k == 30:  # the right foot starts to ramp out (both controllers)
            for c in (loop.ctrl, dense):
                c.set_foot_mode(_core.wbc.Foot.RIGHT, _core.wbc.FootMode.SWING, False)
        out = {}
        st = loop.tick(lambda lp: out.setdefault("st", dense.update(*lp.gather.update_args())))
        assert st == _core.wbc.WbcStatus.OK and out["st"] == _core.wbc.WbcStatus.OK
        u_t, u_d = np.asarray(loop.ctrl.u), np.asarray(dense.u)
        scale = 1.0 + np.abs(u_d).max()
        worst = max(worst, np.abs(u_t - u_d).max() / scale)
        assert np.allclose(np.asarray(loop.ctrl.qdd), np.asarray(dense.qdd), rtol=1e-7, atol=1e-7), k
    # the same QP up to rounding (cond(H) ~2e10: forward errors up to ~1e-16 x cond)
    assert worst < 1e-6, worst


@pytest.mark.parametrize("w_stance", [1500.0, 10000.0])
def test_stiffer_stance_weight_still_solves(w_stance):
    # with w_reg_link = 1e-6 every tick failed (QpStatus NOT_POSITIVE_DEFINITE) at these weights
    err, _ = _sway_run(WbcConfig(w_stance=w_stance), n_ticks=300, settle=200)  # asserts OK each tick
    assert np.all(np.isfinite(err))
