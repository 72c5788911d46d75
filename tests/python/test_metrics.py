"""The step / divergence / convergence definitions of runsim.metrics on logs built by hand."""

import numpy as np
import pytest

from runsim.analysis.metrics import CONVERGED_ADJ_SPREAD_M, DivergenceDetector, convergence, steps_from_log
from runsim.config.planner import DivergenceConfig


def _synthetic_log(adjustments, n=2, ticks_per_phase=10, flight_ticks=4):
    """A log of len(adjustments) steps alternating feet; step j placed `adjustments[j]` m off in y."""
    rows = len(adjustments) * ticks_per_phase
    d = {
        "t": np.arange(rows, dtype=float)[:, None] * 1e-3,
        "subphase": np.zeros((rows, 1)),
        "stance_foot": np.zeros((rows, 1)),
        "ref_foot_pos": np.zeros((rows, 6)),
        "footstep_desired": np.zeros((rows, 2 * n)),
        "cop": np.zeros((rows, 2)),
        "com_vel": np.tile([0.5, 0.0], (rows, 1)),
    }
    for j, adj in enumerate(adjustments):
        a, b = j * ticks_per_phase, (j + 1) * ticks_per_phase
        start = a if j == 0 else a + flight_ticks  # step 1 starts in stance
        foot = j % 2
        d["subphase"][start:b] = 1.0
        d["stance_foot"][a:b] = foot
        desired = np.array([0.2 * j, 0.1 if foot == 0 else -0.15])
        d["footstep_desired"][a:b, 0] = desired[0]
        d["footstep_desired"][a:b, n] = desired[1]
        d["ref_foot_pos"][a:b, 3 * foot] = desired[0]
        d["ref_foot_pos"][a:b, 3 * foot + 1] = desired[1] + adj
        d["cop"][a:b] = [desired[0] + 0.01, desired[1] + adj]
    return d


def test_steps_are_touch_downs_with_their_adjustment():
    adj = [0.0, 0.05, 0.02, 0.009, 0.009, 0.009]
    steps = steps_from_log(_synthetic_log(adj), n=2)
    assert len(steps) == len(adj)
    assert [s["foot"] for s in steps] == ["left", "right"] * 3
    np.testing.assert_allclose([s["adjustment_m"] for s in steps], adj, atol=1e-12)
    # the CoP offset is measured from the placed foot
    np.testing.assert_allclose(steps[3]["cop_offset_mean_m"], [0.01, 0.0], atol=1e-12)
    assert steps[1]["t_td_s"] == pytest.approx((10 + 4) * 1e-3)


def test_convergence_needs_a_steady_adjustment():
    v_ref = np.array([0.5, 0.0])
    steady = [0.0, 0.05, 0.02, 0.009, 0.009, 0.009]
    data = _synthetic_log(steady)
    res = convergence(steps_from_log(data, 2), data, v_ref, phase_time_s=0.01, diverged=False)
    assert res["converged"]
    # converged from step 4 on (the first of the equal ones)
    assert res["time_to_converge_s"] == pytest.approx(steps_from_log(data, 2)[3]["t_td_s"])
    drifting = [0.0, 0.05, 0.02, 0.009, 0.009 + 2 * CONVERGED_ADJ_SPREAD_M, 0.009]
    data = _synthetic_log(drifting)
    assert not convergence(steps_from_log(data, 2), data, v_ref, 0.01, False)["converged"]
    # a diverged run never counts as converged
    data = _synthetic_log(steady)
    assert not convergence(steps_from_log(data, 2), data, v_ref, 0.01, True)["converged"]
    # nor one that runs at the wrong speed
    data["com_vel"][:] = [0.3, 0.0]
    assert not convergence(steps_from_log(data, 2), data, v_ref, 0.01, False)["converged"]


def test_divergence_detector_names_each_criterion():
    cfg = DivergenceConfig()
    det = DivergenceDetector(cfg, np.array([0.5, 0.0]))
    ok_force = [0.0, 0.0, 400.0]
    assert det.check([0, 0, 0.85], [0.5, 0, 0], ok_force, True, [0.0, 0.0]) == ""
    assert "height" in det.check([0, 0, 0.2], [0.5, 0, 0], ok_force, True, [0, 0])
    assert "speed error" in det.check([0, 0, 0.85], [3.0, 0, 0], ok_force, True, [0, 0])
    assert "from the stance foot" in det.check([0.7, 0, 0.85], [0.5, 0, 0], ok_force, True, [0, 0])
    # the offset only counts in stance
    assert det.check([0.7, 0, 0.85], [0.5, 0, 0], ok_force, False, [0, 0]) == ""
    assert "friction cone" in det.check([0, 0, 0.85], [0.5, 0, 0], [500.0, 0, 400.0], True, [0, 0])
    assert "non-finite" in det.check([np.nan, 0, 0.85], [0.5, 0, 0], ok_force, True, [0, 0])
