"""The speed-error rule of divergence (docs/metrics.md) allows for the start: at v_ref >= 2 m/s
from a standstill it no longer trips on the first tick (issue 13), and it still trips on a
real runaway."""

import numpy as np
import pytest

pytest.importorskip("runsim._core")

from runsim.analysis.metrics import DivergenceDetector  # noqa: E402
from runsim.config.base import from_dict  # noqa: E402
from runsim.config.planner import DivergenceConfig, PointMassConfig  # noqa: E402

Z = np.array([0.0, 0.0, 0.85])
F = np.array([0.0, 0.0, 400.0])
FOOT = np.zeros(2)


def _check(det: DivergenceDetector, vx: float) -> str:
    return det.check(Z, np.array([vx, 0.0, 0.0]), F, False, FOOT)


def test_speed_rule_waits_for_the_speed_to_come_within_the_limit():
    det = DivergenceDetector(DivergenceConfig(max_speed_error_mps=2.0), v_ref_xy=(3.0, 0.0))
    assert _check(det, 0.0) == ""  # error 3 m/s at the start: allowed
    assert _check(det, 0.5) == ""  # accelerating
    assert not det.speed_rule_armed
    assert _check(det, 1.5) == ""  # error 1.5 m/s: now within the limit, the rule is armed
    assert det.speed_rule_armed
    assert "above 2.0 m/s" in _check(det, 0.9)  # error 2.1 m/s once armed: diverged


def test_speed_rule_before_it_is_armed_trips_when_the_start_gets_worse():
    det = DivergenceDetector(DivergenceConfig(max_speed_error_mps=2.0), v_ref_xy=(3.0, 0.0))
    assert _check(det, 0.0) == ""
    assert _check(det, -1.9) == ""  # error 4.9 m/s: less than 2 m/s worse than the start
    assert "grew by more than 2.0 m/s" in _check(det, -2.1)  # running away backwards


def test_pointmass_from_standstill_at_2_5_mps_does_not_diverge_at_the_first_tick():
    from runsim.sim.pointmass import simulate

    cfg = from_dict(PointMassConfig, {"sim": {"duration_s": 3.0}, "planner": {"v_ref_mps": [2.5, 0.0, 0.0]}})
    res = simulate(cfg)
    assert not res.diverged, (res.diverged_at_s, res.reason)
    d = res.log.data
    rows = res.log.rows
    assert rows == 3000
    assert d["com_vel"][rows - 1, 0] > 1.5  # it did accelerate towards 2.5 m/s
