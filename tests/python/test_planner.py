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


def test_log_row_in_place() -> None:
    pl = P.RunningPlanner(P.PlannerParams())
    pl.reset(0.0, make_state(), P.Foot.LEFT)
    names = pl.log_row_names()
    assert len(names) == pl.log_row_size() == 39 + 16 * 5
    assert len(set(names)) == len(names)
    log = np.full((4, pl.log_row_size()), np.nan)
    pl.log_row(log[2])  # a row of a C-order array: written in place
    o = pl.output
    np.testing.assert_array_equal(log[2, names.index("com_pos_x") : names.index("com_pos_z") + 1], o.com_pos)
    assert log[2, names.index("target2_y")] == o.footstep_target[1, 1]
    assert log[2, names.index("to5_zd")] == o.take_off[5, 4]
    assert np.isnan(log[1]).all()
    with pytest.raises(ValueError):
        pl.log_row(np.zeros(3))
    with pytest.raises(TypeError):
        pl.log_row(np.zeros(pl.log_row_size(), dtype=np.float32))  # no silent conversion


def test_affine_map_reproduces_take_off_states() -> None:
    pl = P.RunningPlanner(P.PlannerParams())
    pl.reset(0.0, make_state(), P.Foot.LEFT)
    o = pl.output
    G_, h = pl.affine_G, pl.affine_h
    for axis in range(2):
        s_to = G_ @ o.footstep_target[axis] + h[:, axis]
        np.testing.assert_allclose(s_to[0::2], o.take_off[axis], atol=1e-9)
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
