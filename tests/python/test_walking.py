"""The DCM walking planner through the binding: config section, views, and a closed loop on the
ideal linear inverted pendulum (walk from standing at 0.4 m/s, stop, stand)."""

import dataclasses
import math

import numpy as np
import pytest

from runsim._core import planner as P
from runsim.config.check import cxx_config_error
from runsim.config.walking import WalkingConfig, make_walking_params


def _standing_state():
    s = P.PlannerInput()
    s.com_pos = np.array([0.0, 0.0, 0.72])
    s.com_vel = np.zeros(3)
    s.com_acc = np.zeros(3)
    s.foot_pos = np.array([[0.0, 0.125, 0.0], [0.0, -0.125, 0.0]])
    return s


def test_config_section_round_trips_to_the_cxx_params():
    cfg = dataclasses.replace(WalkingConfig(), v_ref_mps=(0.3, 0.0, 0.0), k_dcm=2.5)
    p = make_walking_params(cfg, dt_s=0.002)
    assert p.dt_s == 0.002 and p.k_dcm == 2.5 and tuple(p.v_ref) == (0.3, 0.0, 0.0)
    assert math.isclose(p.omega(), math.sqrt(p.gravity / p.com_height_m))


def test_a_cxx_rejection_names_the_config_key():
    cfg = dataclasses.replace(WalkingConfig(), double_support_s=0.1005)
    with pytest.raises(ValueError) as exc:
        P.WalkingPlanner(make_walking_params(cfg, dt_s=0.001))
    err = cxx_config_error(exc.value)
    assert err is not None and str(err).startswith("walking.double_support_s: must be a whole number of ticks")


def test_closed_loop_lipm_walks_and_stops_through_the_binding():
    params = make_walking_params(WalkingConfig(), dt_s=0.001)
    wp = P.WalkingPlanner(params)
    s = _standing_state()
    assert wp.reset(0.0, s) == P.PlannerStatus.OK
    out = wp.output
    x, v = np.array(s.com_pos), np.zeros(3)
    dt = params.dt_s
    x_at = {}
    for k in range(1, 14001):
        if k == 9000:
            wp.request_stop()
        w = out.omega
        cmp = out.cmp
        e = x[:2] - cmp
        c, sh = math.cosh(w * dt), math.sinh(w * dt)
        x[:2], v[:2] = cmp + e * c + v[:2] / w * sh, e * w * sh + v[:2] * c
        x[2] += v[2] * dt + 0.5 * out.com_acc[2] * dt * dt
        v[2] += out.com_acc[2] * dt
        assert wp.update_arrays(k * dt, x, v, out.foot_pos.copy()) == P.PlannerStatus.OK
        if k in (5000, 9000):
            x_at[k] = x[0]
    assert (x_at[9000] - x_at[5000]) / 4.0 == pytest.approx(0.4, abs=0.02)
    assert out.standing and out.phase == P.WalkPhase.STANDING
    assert np.linalg.norm(v[:2]) < 0.01
    assert out.foot_contact.tolist() == [True, True]
    with pytest.raises(ValueError):
        out.com_acc[0] = 1.0  # read-only view


def test_outputs_are_named_views_of_the_plan():
    wp = P.WalkingPlanner(make_walking_params(WalkingConfig(), dt_s=0.001))
    wp.reset(0.0, _standing_state())
    out = wp.output
    assert out.phase == P.WalkPhase.DOUBLE_SUPPORT and out.stance_foot == P.Foot.LEFT
    assert out.footsteps.shape == (2, out.n_steps) and out.n_steps == WalkingConfig().n_preview_steps + 1
    np.testing.assert_allclose(out.footsteps[:, 0], [0.0, 0.125])
    xi, xid, r = wp.sample_plan(0.0)
    np.testing.assert_allclose(xi, out.dcm_ref[:2], atol=1e-12)
    np.testing.assert_allclose(r, out.cmp_ref, atol=1e-12)
    np.testing.assert_allclose(xid, out.omega * (xi - r), atol=1e-12)
