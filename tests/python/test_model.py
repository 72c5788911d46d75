"""The shipped Kangaroo-like MJCF against the public facts (/work/shared/kangaroo.md).

Every expected number below is copied from kangaroo.md (the fact table), not from the model.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from runsim.sim import robot  # noqa: E402

# fact table: per-body masses (kg); the model must carry them exactly (they are typed in)
FACT_TOTAL_MASS_KG = 41.21  # printed with 2 decimals -> tolerance 0.005 kg
MASS_TOL_KG = 0.005
FACT_LEG_LENGTH_RANGE_M = (0.132, 0.714)
FACT_FOOT_CONTACT_M = (0.21, 0.09)  # controller's contact rectangle (thesis Table A.4)
FACT_SOLE_BOX_M = (0.24, 0.09, 0.016)  # PAL's sole box ("about"; typed in as given)
FACT_HEIGHT_M = 1.45  # "about 1.45 m tall": accept +-5 cm
HEIGHT_TOL_M = 0.05
# actuator limits (N m, N for the leg length)
FACT_LIMITS = {"hip_yaw": 80.0, "hip_pitch": 230.0, "hip_roll": 139.0, "leg_length": 1100.0,
               "ankle_pitch": 140.0, "ankle_roll": 82.0}
GEOM_TOL_M = 1e-9  # sites and sizes are typed in: exact up to float parsing


@pytest.fixture(scope="module")
def model():
    return robot.load_model("kangaroo")


def test_load_by_name_and_unknown_name():
    m = robot.load_model("kangaroo")
    assert m.nv == 22 and m.nu == 12 and m.neq == 2
    with pytest.raises(ValueError, match="model name"):
        robot.load_model("atlas")
    with pytest.raises(ValueError, match="torque_limits"):
        robot.load_model("kangaroo", torque_limits="huge")
    with pytest.raises(ValueError, match="timestep_s"):
        robot.load_model("kangaroo", timestep_s=0.0)


def test_total_mass_matches_facts(model):
    total = float(np.sum(model.body_mass))
    assert abs(total - FACT_TOTAL_MASS_KG) < MASS_TOL_KG, f"mass {total} vs {FACT_TOTAL_MASS_KG}"
    base = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "base")
    assert model.body_mass[base] == pytest.approx(16.768, abs=1e-12)
    femur = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "leg_l_femur")
    assert model.body_mass[femur] == pytest.approx(3.946, abs=1e-12)


def test_leg_length_range_and_limits(model):
    for side in ("l", "r"):
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"leg_length_{side}")
        assert model.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE
        np.testing.assert_allclose(model.jnt_range[j], FACT_LEG_LENGTH_RANGE_M, atol=GEOM_TOL_M)
        for joint, lim in FACT_LIMITS.items():
            a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{joint}_{side}")
            np.testing.assert_allclose(model.actuator_ctrlrange[a], (-lim, lim), atol=0)
    thesis = robot.load_model("kangaroo", torque_limits="thesis")
    np.testing.assert_allclose(thesis.actuator_ctrlrange, np.tile([-1000.0, 1000.0], (12, 1)))


def test_leg_length_is_hip_to_ankle_distance(model):
    # the slide coordinate is the hip-to-ankle distance: moving it by dL moves the ankle by dL
    q = robot.standing_qpos(model, leg_length_m=0.6)
    d = mujoco.MjData(model)
    d.qpos[:] = q
    mujoco.mj_kinematics(model, d)
    hip = d.xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "leg_l_length")]
    ankle = d.site_xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "link_ankle_l")]
    slide_origin_z = d.xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "leg_l_3")][2] - 0.09
    assert abs((slide_origin_z - ankle[2]) - 0.6) < 1e-9
    assert np.linalg.norm(hip - ankle) < 1e-12  # the slide body sits at the ankle


def test_foot_contact_rectangle(model):
    idx = robot.KangarooIndices.of(model)
    for k in range(2):
        c = np.array([model.site_pos[s] for s in idx.corner_sites[k]])
        assert np.all(model.site_quat[list(idx.corner_sites[k])] == np.array([1.0, 0, 0, 0]))
        length = c[:, 0].max() - c[:, 0].min()
        width = c[:, 1].max() - c[:, 1].min()
        assert abs(length - FACT_FOOT_CONTACT_M[0]) < GEOM_TOL_M and abs(width - FACT_FOOT_CONTACT_M[1]) < GEOM_TOL_M
        # the corners lie in the sole's bottom plane, inside PAL's sole box, centred on it
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"sole_{'lr'[k]}")
        half = model.geom_size[g]
        np.testing.assert_allclose(2 * half, FACT_SOLE_BOX_M, atol=GEOM_TOL_M)
        assert np.all(model.geom_quat[g] == np.array([1.0, 0, 0, 0]))
        np.testing.assert_allclose(c[:, :2].mean(axis=0), model.geom_pos[g][:2], atol=GEOM_TOL_M)
        bottom = model.geom_pos[g][2] - half[2]
        np.testing.assert_allclose(c[:, 2], bottom, atol=GEOM_TOL_M)
        assert abs(bottom - (-0.042)) < GEOM_TOL_M  # sole 0.042 m below the ankle axis


def test_standing_pose_closed_flat_and_height(model):
    q = robot.standing_qpos(model, leg_length_m=0.69)
    d = mujoco.MjData(model)
    d.qpos[:] = q
    mujoco.mj_forward(model, d)
    idx = robot.KangarooIndices.of(model)
    # linkage closed (connect residual), to the Newton tolerance
    for k in range(2):
        r = d.site_xpos[idx.link_shank_sites[k]] - d.site_xpos[idx.link_ankle_sites[k]]
        assert np.linalg.norm(r) < 1e-9, f"linkage residual {np.linalg.norm(r)}"
    # passive angles near the fact sheet's init keyframe (femur 1.14, knee 2.29 at L = 0.69);
    # 0.05 rad: our closure is exact while the fact sheet's keyframe carries a 4 mm gap
    for k in range(2):
        fq, kq = idx.passive_qpos[k]
        assert abs(d.qpos[fq] - 1.14) < 0.05 and abs(d.qpos[kq] - 2.29) < 0.05, (d.qpos[fq], d.qpos[kq])
    # soles flat on the floor: all 8 corners at the same height, at the requested penetration
    z = np.array([d.site_xpos[s][2] for c in idx.corner_sites for s in c])
    np.testing.assert_allclose(z, -0.0005, atol=1e-9)
    # height: top of the torso geom ~1.45 m with the leg at 0.69 and the feet on the floor
    top = max(d.geom_xpos[g][2] + model.geom_size[g][2] for g in range(model.ngeom) if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX)
    assert abs(top - FACT_HEIGHT_M) < HEIGHT_TOL_M, f"height {top}"
    # whole-body CoM about 0.88 m above the floor when the soles are 2.5 cm up (fact sheet): here the
    # soles touch the floor, so expect 0.88 - 0.025 within 3 cm (our link shapes are guesses)
    assert abs(d.subtree_com[0][2] - (0.88 - 0.025)) < 0.03, d.subtree_com[0]
    assert abs(d.subtree_com[0][1]) < 0.005


def test_only_soles_touch_the_floor(model):
    q = robot.standing_qpos(model)
    d = mujoco.MjData(model)
    d.qpos[:] = q
    mujoco.mj_forward(model, d)
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    soles = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in ("sole_l", "sole_r")}
    assert d.ncon == 8, d.ncon  # box-plane: the 4 sole corners per foot
    for c in d.contact[: d.ncon]:
        assert {c.geom1, c.geom2} - soles == {floor}



# ---- model facts against kangaroo.md, each read from the compiled MjModel ----
FACT_ANKLE_PITCH_RANGE_DEG = 42.5  # +- about PAL's zero
FACT_ANKLE_PITCH_LEVEL_RAD = 0.34  # the sole is level at this ankle pitch in PAL's model
DEG = np.pi / 180.0


def _joint(model, name):
    return model.joint(name).id


def _sole_normal_tilt(model, q):
    """Angle (rad) between each sole's normal and the world z axis at pose q."""
    d = mujoco.MjData(model)
    d.qpos[:] = q
    mujoco.mj_kinematics(model, d)
    out = []
    for s in ("l", "r"):
        zaxis = d.geom_xmat[model.geom(f"sole_{s}").id].reshape(3, 3)[:, 2]
        out.append(float(np.arccos(np.clip(zaxis[2], -1.0, 1.0))))
    return out


def test_ankle_pitch_range_is_pals_about_its_offset(model):
    for s in ("l", "r"):
        j = _joint(model, f"ankle_pitch_{s}")
        np.testing.assert_allclose(model.jnt_range[j], (-FACT_ANKLE_PITCH_RANGE_DEG * DEG, FACT_ANKLE_PITCH_RANGE_DEG * DEG),
                                   atol=1e-6)
        assert model.qpos0[model.jnt_qposadr[j]] == pytest.approx(FACT_ANKLE_PITCH_LEVEL_RAD, abs=1e-12)
    # upright torso, straight vertical legs (hip joints 0), ankle pitch 0.34: the soles are level;
    # at ankle pitch 0 they are pitched by 0.34 rad
    q = model.qpos0.copy()
    q[3:7] = (1.0, 0.0, 0.0, 0.0)
    np.testing.assert_allclose(_sole_normal_tilt(model, q), 0.0, atol=1e-9)
    for s in ("l", "r"):
        q[model.jnt_qposadr[_joint(model, f"ankle_pitch_{s}")]] = 0.0
    np.testing.assert_allclose(_sole_normal_tilt(model, q), FACT_ANKLE_PITCH_LEVEL_RAD, atol=1e-9)


FACT_ANKLE_ROLL_AXIS = (-0.9397, 0.0, 0.3420)  # in PAL's foot frame at PAL's zero ankle pitch
FACT_ANKLE_ROLL_AXIS_TOL = 1e-4  # printed with 4 decimals


def test_ankle_roll_axis_is_pals_tilted_axis(model):
    # PAL's zero ankle pitch, upright torso, hips at 0: the ankle-pitch frame is the world frame,
    # so the compiled model's world joint axis (d.xaxis) is the fact's axis
    d = mujoco.MjData(model)
    d.qpos[:] = model.qpos0
    for s in ("l", "r"):
        d.qpos[model.jnt_qposadr[_joint(model, f"ankle_pitch_{s}")]] = 0.0
    mujoco.mj_kinematics(model, d)
    for s in ("l", "r"):
        axis = d.xaxis[_joint(model, f"ankle_roll_{s}")]
        np.testing.assert_allclose(axis, FACT_ANKLE_ROLL_AXIS, atol=FACT_ANKLE_ROLL_AXIS_TOL)
        # 20 deg above the horizontal
        assert np.degrees(np.arcsin(axis[2])) == pytest.approx(20.0, abs=0.01)


def test_standing_pose_levels_the_soles_with_hip_roll(model):
    # the tilted roll axis couples roll and yaw: standing_qpos solves pitch and roll for level soles
    q = robot.standing_qpos(model, leg_length_m=0.6, hip_roll_rad=0.1)
    np.testing.assert_allclose(_sole_normal_tilt(model, q), 0.0, atol=1e-9)
    d = mujoco.MjData(model)
    d.qpos[:] = q
    mujoco.mj_kinematics(model, d)
    idx = robot.KangarooIndices.of(model)
    z = np.array([d.site_xpos[s][2] for c in idx.corner_sites for s in c])
    assert z.min() == pytest.approx(-0.0005, abs=1e-9)


def test_contact_is_as_stiff_as_the_model_says(model):
    # the sole/floor contacts MuJoCo builds (solref, solimp combined from both geoms) carry the
    # sole class's own parameters
    q = robot.standing_qpos(model)
    d = mujoco.MjData(model)
    d.qpos[:] = q
    mujoco.mj_forward(model, d)
    sole = model.geom("sole_l").id
    assert d.ncon == 8
    for c in d.contact[: d.ncon]:
        np.testing.assert_allclose(c.solref, model.geom_solref[sole], atol=0)
        np.testing.assert_allclose(c.solimp, model.geom_solimp[sole], atol=0)
    assert model.geom_solref[sole][0] <= 0.004  # time constant (s): nearly rigid feet


FACT_DAMPING = 6.0  # PAL: every joint (N m s/rad, N s/m); not the free joint (kangaroo.md)
FACT_FRICTIONLOSS = 1.0  # PAL: every joint; the model leaves it out (documented deviation)


def test_joint_damping_is_pals_and_the_base_is_free(model):
    for j in range(model.njnt):
        dofs = range(model.jnt_dofadr[j], model.jnt_dofadr[j] + (6 if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE else 1))
        for v in dofs:
            if model.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE:
                assert model.dof_damping[v] == 0.0 and model.dof_frictionloss[v] == 0.0
            else:
                assert model.dof_damping[v] == FACT_DAMPING, model.joint(j).name
                # the deviation: no frictionloss (the controller cannot model it)
                assert model.dof_frictionloss[v] == 0.0 != FACT_FRICTIONLOSS


# kinematic tree (kangaroo.md): body origins in the parent frame (left leg; the right mirrors y)
FACT_BODY_POS = {
    "leg_l_1": (-0.01602, 0.08, -0.0585),
    "leg_l_2": (0.015024, 0.0, -0.0925),
    "leg_l_3": (0.0, 0.0, 0.0),
    "leg_l_length": (0.0, 0.0669, -0.09),
    "leg_l_femur": (0.0, 0.0669, -0.09),
    "leg_l_knee": (0.129945, 0.0, -0.357092),
}
FACT_FEMUR_M = 0.38  # knee 0.38 m along the femur
FACT_SHANK_M = 0.38  # linkage point 0.38 m along the shank, at (-0.130, 0, -0.357) in the knee frame
FACT_RANGES_DEG = {  # left leg; the right leg's hip yaw is mirrored
    "hip_yaw_l": (-15.0, 40.0), "hip_yaw_r": (-40.0, 15.0), "hip_pitch_l": (-42.5, 42.5),
    "hip_roll_l": (-27.0, 27.0), "ankle_roll_l": (-27.0, 27.0), "femur_l": (10.0, 70.0), "knee_l": (20.0, 140.0),
}
FACT_MASSES_KG = {"base": 16.768, "leg_l_1": 2.895, "leg_l_2": 0.0905, "leg_l_3": 3.452, "leg_l_length": 0.1,
                  "leg_l_4": 0.0906, "leg_l_5": 0.6216, "leg_l_femur": 3.946, "leg_l_knee": 1.024}
FACT_LEG_MASS_KG = 12.22  # printed with 2 decimals
FACT_LINKAGE_SOLREF = (0.002, 1.0)
RANGE_TOL_DEG = 1e-4  # ranges typed in radians with 6 decimals


def test_kinematic_tree_segment_lengths(model):
    for name, pos in FACT_BODY_POS.items():
        for side, sy in (("l", 1.0), ("r", -1.0)):
            b = model.body(name.replace("_l", "_" + side, 1))
            np.testing.assert_allclose(model.body_pos[b.id], np.array(pos) * (1.0, sy, 1.0), atol=GEOM_TOL_M)
    for side in ("l", "r"):
        knee = model.body(f"leg_{side}_knee")
        assert np.linalg.norm(model.body_pos[knee.id]) == pytest.approx(FACT_FEMUR_M, abs=5e-4)
        shank = model.site(f"link_shank_{side}")
        assert model.site_bodyid[shank.id] == knee.id
        assert np.linalg.norm(model.site_pos[shank.id]) == pytest.approx(FACT_SHANK_M, abs=5e-4)
        # the linkage's ankle point is the ankle-pitch body's origin
        ankle = model.site(f"link_ankle_{side}")
        assert model.site_bodyid[ankle.id] == model.body(f"leg_{side}_4").id
        np.testing.assert_allclose(model.site_pos[ankle.id], 0.0, atol=0)


def test_joint_ranges_match_facts(model):
    for name, (lo, hi) in FACT_RANGES_DEG.items():
        names = [name] if name.startswith("hip_yaw") else [name, name[:-1] + "r"]
        for n in names:
            np.testing.assert_allclose(np.degrees(model.jnt_range[_joint(model, n)]), (lo, hi), atol=RANGE_TOL_DEG)
            assert model.jnt_limited[_joint(model, n)]


def test_body_masses_match_facts(model):
    for name, mass in FACT_MASSES_KG.items():
        assert model.body(name).mass[0] == pytest.approx(mass, abs=1e-12), name
        if name != "base":
            assert model.body(name.replace("_l", "_r", 1)).mass[0] == pytest.approx(mass, abs=1e-12)
    for side in ("l", "r"):
        leg = sum(model.body_mass[b] for b in range(model.nbody) if model.body(b).name.startswith(f"leg_{side}_"))
        assert leg == pytest.approx(FACT_LEG_MASS_KG, abs=0.005)


def test_linkage_is_a_connect_with_pals_solref(model):
    for k in range(model.neq):
        assert model.eq_type[k] == mujoco.mjtEq.mjEQ_CONNECT
        np.testing.assert_allclose(model.eq_solref[k], FACT_LINKAGE_SOLREF, atol=0)


def test_simulation_settings_as_pals_where_adopted(model):
    # Newton, 50 iterations, tolerance 1e-10, pyramidal cone, dense Jacobians (as PAL); the
    # timestep is the thesis's 1 kHz (PAL: 0.5 ms, a documented deviation)
    assert model.opt.solver == mujoco.mjtSolver.mjSOL_NEWTON
    assert model.opt.iterations == 50 and model.opt.tolerance == 1e-10
    assert model.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    assert model.opt.jacobian == mujoco.mjtJacobian.mjJAC_DENSE
    assert model.opt.timestep == 0.001


def test_joint_speed_limits_are_not_in_the_model(model):
    # kangaroo.md: 3.87 rad/s (revolute), 10 m/s (prismatic). MuJoCo has no joint velocity limit,
    # and the model adds nothing that would act as one (no velocity-dependent actuator gain or
    # bias): the limit is a documented deviation, the run's peak speeds are measured against it in
    # docs/mujoco_run.md. This test fails when someone models it, so that the docs are updated.
    assert np.all(model.actuator_biastype == mujoco.mjtBias.mjBIAS_NONE)
    assert np.all(model.actuator_gaintype == mujoco.mjtGain.mjGAIN_FIXED)
