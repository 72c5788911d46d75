"""The friction observer (cpp/control/friction_observer.hpp; issue 12's Monte Carlo, where the floor is
drawn in [0.5, 1] and the controller is told the nominal 1).

* On the nominal floor the default 0.5 m/s run never gives it evidence (its only slides are at the
  pyramid's own edge, max_pyramid_share): with it on, the run's log is the same bit for bit.
* On mu = 0.5 told 0.5 the estimate cannot go lower (mu_min = 0.5): the run is the same bit for bit.
* Closed loop, CI-sized: Monte-Carlo trial 80 (seed 0: floor 0.523, a 33.8 N s push at 178 deg over
  0.20 s) told the nominal floor falls at 4.26 s (main edd7be8; trial 77, the first choice, falls at
  4.18 s on 495a826 but no longer with the sideways-push roll damping); with the observer its soles'
  slides during the start-up lower the estimate (1 -> 0.85 -> ... -> 0.5) before the push, the WBC's
  pyramid and its low-friction switch follow, and it runs through the push. Over the first 200
  trials of seed 0 the observer is no better than without (docs/mujoco_run.md), so it stays off.
"""

from __future__ import annotations

import numpy as np
import pytest

from runsim.experiments import robot as exp
from runsim.sim import mujoco_run

ON = {"friction_observer.enabled": True}


def _run(ov):
    cfg = exp._base_config(ov)
    out = mujoco_run.simulate(cfg, record_frames=False)
    return out, {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}


def test_observer_is_off_by_default_and_derived_from_cxx():
    cfg = mujoco_run.MujocoRunConfig()
    assert not cfg.friction_observer.enabled
    s = mujoco_run.controller_settings(exp._base_config(ON))
    assert s.friction_observer.enabled and s.friction_observer.mu_min == cfg.friction_observer.mu_min == 0.5
    assert s.friction_observer.drive_low_friction_switch and s.friction_observer.step_factor == 0.85


@pytest.mark.parametrize("floor", [1.0, 0.5])
def test_observer_leaves_the_told_floor_runs_bit_for_bit(floor):
    base = {"duration_s": 3.0, "sim.floor_friction": floor}
    off, d_off = _run(base)
    on, d_on = _run({**base, **ON})
    assert not off.fell and not on.fell
    assert on.log.attrs["friction_observer_mu"] == floor
    if floor == 1.0:
        assert on.log.attrs["friction_observer_events"] == 0  # its slides are at the pyramid's edge only
    assert d_on.keys() == d_off.keys()
    for k in d_off:
        assert np.array_equal(d_on[k], d_off[k], equal_nan=True), k


def _trial_80(observer: bool):
    i = 80
    c = exp.draw_mc_configs(i + 1, 0, window_s=1.6, overrides=ON if observer else None)[i]
    assert c["factors"]["floor_friction"] == pytest.approx(0.523, abs=1e-3)
    return exp.mc_trial(c, i)


def test_mc_trial_80_falls_told_the_nominal_floor_and_runs_with_the_observer():
    without = _trial_80(False)
    assert without["fell"] and without["fell_at_s"] < without["push_end_s"] + 1.0, without["reason"]
    with_ = _trial_80(True)
    assert not with_["fell"], with_["reason"]
    assert with_["simulated_s"] > without["fell_at_s"] + 0.5
    # the estimate went down towards the floor before the push
    assert with_["friction_observer_mu"] < 0.75  # below wbc.low_friction_mu: the switch is on
    assert with_["friction_observer_first_event_s"] < with_["push_start_s"]
