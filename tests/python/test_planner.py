"""Small checks of the runsim._core.planner binding (the heavy correctness tests are C++ gtests)."""

import numpy as np
import pytest

from runsim._core import planner as P

G = 9.81


def make_state(vx: float = 0.5) -> "P.PlannerInput":
    s = P.PlannerInput()
    s.com_pos = np.array([0.0, 0.0, 0.85])
    s.com_vel = np.array([vx, 0.0, 0.0])
    s.foot_pos = np.array([[0.0, 0.1, 0.0], [0.0, -0.1, 0.0]])
    return s


def test_params_defaults_and_validation() -> None:
    p = P.PlannerParams()
    # Table A.1/A.2 defaults
    assert p.n_preview == 5 and p.mass_kg == 40.0
    np.testing.assert_array_equal(p.v_ref, [0.5, 0.0, 0.0])
    p.n_preview = 1
    with pytest.raises(ValueError, match="n_preview"):
        P.RunningPlanner(p)


def test_update_matches_output_and_leg_force() -> None:
    params = P.PlannerParams()
    pl = P.RunningPlanner(params)
    assert pl.reset(0.0, make_state(), P.Foot.LEFT) == P.PlannerStatus.OK
    o = pl.output
    assert o.n == 5 and o.footstep_target.shape == (2, 5) and o.take_off.shape == (6, 5)
    assert o.foot_pos.shape == (2, 3)
    # the output is the plan at t + dt, and F = m (a + [0, 0, g])
    pos, vel, acc, sub = pl.sample_plan(params.dt_s)
    np.testing.assert_allclose(o.com_pos, pos, atol=1e-15)
    np.testing.assert_allclose(o.leg_force, params.mass_kg * (acc + [0, 0, G]), rtol=1e-12)
    assert sub == P.Subphase.STANCE == o.subphase
    # fast path from arrays gives the same result as update(PlannerInput)
    pl2 = P.RunningPlanner(params)
    pl2.reset(0.0, make_state(), P.Foot.LEFT)
    # output vectors are live read-only views: copy before the next update overwrites them
    cp, cv, ca, fp = o.com_pos.copy(), o.com_vel.copy(), o.com_acc.copy(), o.foot_pos
    assert not o.com_pos.flags.writeable
    s = make_state()
    s.com_pos, s.com_vel, s.com_acc, s.foot_pos = cp, cv, ca, fp
    assert pl.update(0.001, s) == P.PlannerStatus.OK
    assert pl2.update_arrays(0.001, cp, cv, ca, fp) == P.PlannerStatus.OK
    np.testing.assert_array_equal(pl.output.com_acc, pl2.output.com_acc)


def test_bad_input_status() -> None:
    pl = P.RunningPlanner(P.PlannerParams())
    pl.reset(0.0, make_state(), P.Foot.LEFT)
    s = make_state()
    s.com_vel = np.array([np.nan, 0.0, 0.0])
    assert pl.update(0.001, s) == P.PlannerStatus.INVALID_INPUT
    with pytest.raises(ValueError):
        pl.update_arrays(0.002, np.zeros(2), np.zeros(3), np.zeros(3), np.zeros((2, 3)))


def test_affine_map_reproduces_take_off_states() -> None:
    pl = P.RunningPlanner(P.PlannerParams())
    pl.reset(0.0, make_state(), P.Foot.LEFT)
    o = pl.output
    G_, h, org = pl.affine_G, pl.affine_h, pl.affine_origin
    np.testing.assert_array_equal(org, make_state().foot_pos[0, :2])  # the stance foot
    for axis in range(2):
        # positions relative to the horizon's origin: S_TO - [o; 0] = G (X - o) + h
        s_to = G_ @ (o.footstep_target[axis] - org[axis]) + h[:, axis]
        np.testing.assert_allclose(s_to[0::2] + org[axis], o.take_off[axis], atol=1e-9)
        np.testing.assert_allclose(s_to[1::2], o.take_off[3 + axis], atol=1e-9)


def test_footstep_qp_mode_keeps_cop_in_foot() -> None:
    params = P.PlannerParams()
    params.footstep_mode = P.FootstepMode.OPTIMAL
    pl = P.RunningPlanner(params)
    assert pl.reset(0.0, make_state(vx=0.0), P.Foot.LEFT) == P.PlannerStatus.OK
    o = pl.output
    assert o.qp_iterations >= 0
    # standstill start: the CoP moves inside the left foot's 0.21 x 0.09 support rectangle
    half = np.array([params.foot_length_m, params.foot_width_m]) / 2
    assert np.all(np.abs(o.cop - [0.0, 0.1]) <= half + 1e-9)
    assert np.linalg.norm(o.cop - [0.0, 0.1]) > 1e-3


def test_output_fields_are_named_read_only_views() -> None:
    pl = P.RunningPlanner(P.PlannerParams())
    pl.reset(0.0, make_state(), P.Foot.LEFT)
    o = pl.output
    shapes = {"com_pos": (3,), "com_vel": (3,), "com_acc": (3,), "leg_force": (3,), "foot_pos": (2, 3),
              "foot_vel": (2, 3), "foot_acc": (2, 3), "foot_contact": (2,), "cop": (2,),
              "footstep_target": (2, 5), "footstep_desired": (2, 5), "touch_down": (6, 5), "take_off": (6, 5)}
    views = {}
    for name, shape in shapes.items():
        a = getattr(o, name)
        assert isinstance(a, np.ndarray) and a.shape == shape, name
        assert not a.flags.writeable, name
        with pytest.raises(ValueError):
            a[...] = 0  # read-only
        # no copy: two reads are the same memory, owned by the output
        assert np.shares_memory(a, getattr(o, name)), name
        views[name] = a
    assert views["foot_contact"].dtype == np.bool_ and views["foot_contact"].tolist() == [True, False]
    assert o.tick == 0 and o.phase_tick == round(o.phase_time_s / pl.params.dt_s)
    # the views show the next update (live), and keep the planner alive
    before = {k: v.copy() for k, v in views.items()}
    pl.update(0.001, make_state())
    assert not np.array_equal(before["com_pos"], views["com_pos"])
    np.testing.assert_array_equal(views["com_pos"], pl.output.com_pos)
    del pl, o
    assert np.isfinite(views["take_off"]).all()


def test_fields_table_matches_attributes() -> None:
    # every field of the table is an attribute with the table's default
    p = P.PlannerParams()
    for f in P.PlannerParams.fields():
        value = getattr(p, f["name"])
        if f["type"] == "enum":
            assert value.name.lower() == f["default"], f["name"]
            assert tuple(m.lower() for m in type(value).__members__) == f["choices"], f["name"]
        elif f["type"] == "vector":
            assert tuple(value) == f["default"] and len(value) == f["size"], f["name"]
        else:
            assert value == f["default"], f["name"]
    p.alpha_ft = 0.0
    with pytest.raises(ValueError, match=r"^PlannerParams\.alpha_ft: must be > 0, got 0$"):
        p.validate()
