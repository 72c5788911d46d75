"""Fall detection that can fire: the torso and legs collide with the floor (kangaroo.xml, class
"body"), so a fallen robot is caught by the body-contact rule, in the library and in the run loop."""

import dataclasses

import numpy as np
import pytest

pytest.importorskip("runsim._core")
mujoco = pytest.importorskip("mujoco")

from runsim.analysis.falls import FallDetector, floor_contacts  # noqa: E402
from runsim.sim import robot  # noqa: E402
from runsim.sim.mujoco_run import FallConfig  # noqa: E402

#: Only the body-contact rule: no height or tilt limit can fire.
CONTACT_ONLY = FallConfig(fall_height_m=0.0, fall_tilt_deg=180.0, body_contact=True)


def _lying(m, d, axis: str) -> None:
    """The standing pose tipped 90 deg forward (axis "y") or sideways ("x"), lowered until the
    first geom below the soles' level meets the floor plus 5 mm of penetration."""
    d.qpos[:] = robot.standing_qpos(m, leg_length_m=0.56)
    q = np.zeros(4)
    mujoco.mju_axisAngle2Quat(q, np.array([1.0, 0, 0]) if axis == "x" else np.array([0, 1.0, 0]), np.pi / 2)
    d.qpos[3:7] = q
    d.qpos[2] = 2.0
    mujoco.mj_forward(m, d)
    lowest = min(d.geom_xpos[g, 2] - m.geom_rbound[g] for g in range(1, m.ngeom))
    d.qpos[2] -= lowest + 0.05
    for _ in range(200):  # lower in 1 mm steps to first contact, then 5 mm more
        mujoco.mj_forward(m, d)
        if d.ncon:
            break
        d.qpos[2] -= 0.001
    d.qpos[2] -= 0.005
    mujoco.mj_forward(m, d)


def test_standing_robot_touches_the_floor_with_its_soles_only():
    m = robot.load_model("kangaroo")
    d = mujoco.MjData(m)
    d.qpos[:] = robot.standing_qpos(m, leg_length_m=0.56)
    mujoco.mj_forward(m, d)
    soles, others = floor_contacts(m, d)
    assert soles == [True, True] and others == []
    assert FallDetector(m).check(d) == ""


@pytest.mark.parametrize("axis", ["x", "y"])
def test_fallen_robot_is_caught_by_the_body_contact_rule(axis: str):
    m = robot.load_model("kangaroo")
    d = mujoco.MjData(m)
    _lying(m, d, axis)
    _, others = floor_contacts(m, d)
    assert others, "a robot lying on the floor touches it with its torso or legs"
    why = FallDetector(m, CONTACT_ONLY).check(d)
    assert why.endswith("the floor") and others[0] in why, why
    # without the rule the same state is no fall (the rule, not height or tilt, caught it)
    assert FallDetector(m, dataclasses.replace(CONTACT_ONLY, body_contact=False)).check(d) == ""


def test_body_geoms_do_not_collide_with_each_other_or_the_soles():
    m = robot.load_model("kangaroo")
    floor = m.geom("floor").id
    soles = {m.geom("sole_l").id, m.geom("sole_r").id}
    body = [g for g in range(m.ngeom) if m.geom_contype[g] or m.geom_conaffinity[g]]
    for i in body:
        for j in body:
            if i < j and floor not in (i, j):
                collide = (m.geom_contype[i] & m.geom_conaffinity[j]) or (m.geom_contype[j] & m.geom_conaffinity[i])
                assert not collide, (m.geom(i).name or m.geom_bodyid[i], m.geom(j).name or m.geom_bodyid[j])
    # the soles' contact is unchanged: contype 2, conaffinity 0, condim 3, against the floor's 2
    for s in soles:
        assert (m.geom_contype[s], m.geom_conaffinity[s], m.geom_condim[s]) == (2, 0, 3)
    assert m.geom_conaffinity[floor] & 2 and m.geom_contype[floor] == 0
    torso_and_legs = {m.body(int(m.geom_bodyid[g])).name for g in body if g != floor and g not in soles}
    assert {"base", "leg_l_knee", "leg_r_knee", "leg_l_femur", "leg_r_femur", "leg_l_3", "leg_r_3"} <= torso_and_legs


@pytest.mark.parametrize("body_contact", [True, False])
def test_run_loop_stops_a_fallen_robot_by_body_contact(body_contact: bool):
    from runsim import _core
    from runsim.sim.mujoco_run import MujocoRunConfig, build_loop

    cmj = _core.mujoco
    cfg = MujocoRunConfig(duration_s=0.1, fall=dataclasses.replace(CONTACT_ONLY, body_contact=body_contact))
    loop, m, d = build_loop(cfg)
    _lying(m, d, "x")
    loop.run(1)
    if body_contact:
        assert loop.status == cmj.LoopStatus.FELL_CONTACT, cmj.to_string(loop.status)
    else:  # the same state without the rule: no fall (height and tilt limits are off)
        assert loop.status == cmj.LoopStatus.RUNNING, cmj.to_string(loop.status)
