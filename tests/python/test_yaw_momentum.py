"""The WBC's vertical angular-momentum task (issue 12; cpp/wbc/centroidal_momentum.hpp).

* the centroidal angular momentum read off the joint-space inertia matrix alone (no simulator
  calls) equals MuJoCo's subtree angular momentum of the root, in random states of the model;
* its time derivative (finite differences of mj_step with no contact and no gravity torque about
  the CoM) is zero in flight and equals the moment of applied external forces about the CoM;
* closed loop (slow): 4 s on mu = 0.5 with the task on, slip per stance < 5 mm after the fourth
  stance (the QP's cost and the task's pull are tested in cpp/wbc, wbc_test).
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
_core = pytest.importorskip("runsim._core")

from runsim.sim import robot  # noqa: E402


def _random_state(m, d, rng):
    d.qpos[:] = m.qpos0
    d.qpos[0:3] = rng.normal(0.0, 0.3, 3) + np.array([0.0, 0.0, 1.5])
    q = rng.normal(size=4)
    d.qpos[3:7] = q / np.linalg.norm(q)
    d.qpos[7:] += rng.normal(0.0, 0.2, m.nq - 7)
    d.qvel[:] = rng.normal(0.0, 1.0, m.nv)
    mujoco.mj_forward(m, d)


def _lg_from_mass_matrix(m, d):
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)  # MuJoCo 4 signature: (m, d, dst)
    R = d.xmat[m.body("base").id].reshape(3, 3)
    return _core.wbc.centroidal_angular_momentum(M, d.qvel.copy(), R)


def test_centroidal_momentum_from_mass_matrix_is_mujocos():
    m = robot.load_model()
    d = mujoco.MjData(m)
    rng = np.random.default_rng(12)
    for _ in range(20):
        _random_state(m, d, rng)
        mujoco.mj_subtreeVel(m, d)
        root = m.body("base").id
        expect = d.subtree_angmom[root]
        got = _lg_from_mass_matrix(m, d)
        assert np.linalg.norm(expect) > 0.1  # a state with momentum to compare
        np.testing.assert_allclose(got, expect, rtol=0, atol=1e-9 * (1 + np.linalg.norm(expect)))


def test_base_rotation_is_any_bodys_angular_jacobian_block():
    # the WBC takes R from J_torso[:, 3:6]: the base-angular-velocity block of a body's angular
    # Jacobian is the base's rotation for every body of the tree
    m = robot.load_model()
    d = mujoco.MjData(m)
    _random_state(m, d, np.random.default_rng(3))
    R = d.xmat[m.body("base").id].reshape(3, 3)
    for name in ("base", "leg_l_3", "leg_r_1"):
        jr = np.zeros((3, m.nv))
        mujoco.mj_jacBody(m, d, None, jr, m.body(name).id)
        np.testing.assert_allclose(jr[:, 3:6], R, atol=1e-12)


def test_momentum_rate_by_finite_differences_is_the_external_moment():
    # in the air without gravity and contacts L_G is conserved; a force at a body point changes it
    # by (p - c) x F: finite differences of L_G from the mass matrix over one mj_step
    m = robot.load_model()
    m.opt.gravity[:] = 0.0
    # no contacts; the linkage's connect is off too: a random pose violates it, and the soft
    # constraint then pulls two points apart by a big internal force whose moment is not zero
    m.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT | mujoco.mjtDisableBit.mjDSBL_EQUALITY
    m.dof_damping[:] = 0.0
    m.opt.timestep = 1e-5
    d = mujoco.MjData(m)
    rng = np.random.default_rng(5)
    _random_state(m, d, rng)
    d.qvel[:] *= 0.1
    mujoco.mj_forward(m, d)
    foot = m.body("leg_l_5").id
    F = np.array([20.0, -35.0, 10.0])
    L0 = _lg_from_mass_matrix(m, d)
    p = d.xipos[foot].copy()
    c = d.subtree_com[0].copy()
    d.xfrc_applied[foot, :3] = F
    mujoco.mj_step(m, d)
    mujoco.mj_forward(m, d)
    L1 = _lg_from_mass_matrix(m, d)
    rate = (L1 - L0) / m.opt.timestep
    expect = np.cross(p - c, F)
    np.testing.assert_allclose(rate, expect, rtol=2e-3, atol=2e-3 * np.linalg.norm(expect))


# Closed loop on mu = 0.5 with the task on (docs/mujoco_run.md, "Vertical angular momentum"; off by
# default because it costs the 0.5 m/s run's footstep adjustment and the 2.5 m/s top speed). Observed
# over 20 s with w 1000, kd 30 (main 350355b + the task): slip 9.2 / 4.7 / 2.1 / 1.7 mm in the first
# four stances, then 0.9-1.2 mm; the same 4 s with the task off: 9.0 / 10.0 / 11.7 mm after the fourth.
YAW_TASK_MU05 = {"sim": {"floor_friction": 0.5}, "duration_s": 4.0,
                 "wbc": {"w_yaw_momentum": 1000.0, "kd_yaw_momentum": 30.0}}


@pytest.mark.slow
def test_yaw_momentum_task_stops_the_slip_on_mu_05():
    from runsim.analysis.robot_metrics import stance_slip
    from runsim.config.base import from_dict
    from runsim.sim import mujoco_run

    cfg = from_dict(mujoco_run.MujocoRunConfig, YAW_TASK_MU05)
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert not out.fell, f"fell at {out.fell_at_s} s: {out.reason}"
    data = {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}
    s = stance_slip(data)
    assert len(s) >= 6
    steady = max(x["slip_m"] for x in s[4:])
    assert steady < 0.005, f"slip per stance {1e3 * steady:.2f} mm after the fourth stance (issue 12 target: < 5 mm)"
