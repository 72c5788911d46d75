"""runsim.sim.perturb: model errors, sensing noise and actuation delay (the hooks of [perturb]).

Truths: after mass_scale s the model's total mass is s times the nominal and MuJoCo's subtree
mass agrees with it; a torso CoM offset d moves the whole-body CoM by m_torso d / m_total (the
definition of a centre of mass); the friction of a sole-floor contact is the configured value;
the noise has the configured standard deviation (sample estimate within 5 standard errors) and
repeats with its seed; the delay returns each command exactly one tick later.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from runsim.config.base import ConfigError, from_dict  # noqa: E402
from runsim.sim import robot  # noqa: E402
from runsim.sim.perturb import ActuationDelay, PerturbConfig, SensingNoise, apply_model_perturbation, is_nominal  # noqa: E402


def _com(m):
    d = mujoco.MjData(m)
    d.qpos[:] = robot.standing_qpos(m, leg_length_m=0.56)
    mujoco.mj_forward(m, d)
    return d.subtree_com[0].copy(), d


def test_defaults_change_nothing():
    m0, m1 = robot.load_model(), robot.load_model()
    info = apply_model_perturbation(m1, PerturbConfig())
    assert is_nominal(PerturbConfig())
    assert np.array_equal(m0.body_mass, m1.body_mass) and np.array_equal(m0.geom_friction, m1.geom_friction)
    assert info["mass_kg"][0] == info["mass_kg"][1]


def test_mass_scale_and_torso_com_offset():
    m0, m1 = robot.load_model(), robot.load_model()
    c0, _ = _com(m0)
    base = m0.body("base").id
    off = np.array([0.02, -0.01, 0.015])
    info = apply_model_perturbation(m1, from_dict(PerturbConfig, {"mass_scale": 1.1, "torso_com_offset_m": list(off)}))
    total0 = float(np.sum(m0.body_mass))
    assert info["mass_kg"] == pytest.approx([total0, 1.1 * total0], rel=1e-12)
    assert m1.body_subtreemass[0] == pytest.approx(1.1 * total0, rel=1e-12)  # mj_setConst ran
    assert np.allclose(m1.body_inertia, 1.1 * m0.body_inertia, rtol=1e-12)
    c1, d1 = _com(m1)
    R = d1.xmat[base].reshape(3, 3)  # the offset is in the torso's frame (upright: R ~ I)
    want = c0 + m0.body_mass[base] / total0 * (R @ off)  # scaling every mass alike leaves the CoM where it was
    assert np.allclose(c1, want, atol=1e-9), (c1 - want)


def test_floor_friction_reaches_the_sole_contacts():
    # the perturbation is a factor on the configured floor friction (sim.floor_friction)
    for base, factor in ((None, 0.55), (0.8, 0.55), (0.5, 1.0)):
        m = robot.load_model(floor_friction=base)
        apply_model_perturbation(m, from_dict(PerturbConfig, {"floor_friction": factor}))
        _, d = _com(m)
        soles = {m.geom("sole_l").id, m.geom("sole_r").id}
        mujoco.mj_forward(m, d)
        mus = [d.contact[i].friction[0] for i in range(d.ncon) if {d.contact[i].geom1, d.contact[i].geom2} & soles]
        assert mus and np.allclose(mus, (1.0 if base is None else base) * factor), (base, factor, mus)


def test_sensing_noise_statistics_and_seed():
    cfg = from_dict(PerturbConfig, {"com_noise_m": 0.004, "com_vel_noise_mps": 0.03, "seed": 9})
    a, b = SensingNoise(cfg), SensingNoise(cfg)
    c, v = np.array([0.1, 0.2, 0.8]), np.array([0.5, 0.0, 0.0])
    n = 20000
    P, V = np.zeros((n, 3)), np.zeros((n, 3))
    for k in range(n):
        p, q = a.measure(c, v)
        P[k], V[k] = p, q
        p2, q2 = b.measure(c, v)
        assert np.array_equal(p, p2) and np.array_equal(q, q2)  # same seed, same noise
    # standard error of a sample std: sd / sqrt(2 n)
    for X, mean, sd in ((P, c, 0.004), (V, v, 0.03)):
        assert np.all(np.abs(X.mean(axis=0) - mean) < 5 * sd / np.sqrt(n))
        assert np.all(np.abs(X.std(axis=0) - sd) < 5 * sd / np.sqrt(2 * n))


def test_one_tick_actuation_delay():
    delay = ActuationDelay(from_dict(PerturbConfig, {"actuation_delay_ticks": 1}), 2)
    taus = [np.array([k, -k], dtype=float) for k in range(1, 6)]
    applied = [delay.apply(t).copy() for t in taus]
    assert np.array_equal(applied[0], taus[0])  # the first command is held
    for k in range(1, 5):
        assert np.array_equal(applied[k], taus[k - 1])
    none = ActuationDelay(PerturbConfig(), 2)
    assert none.apply(taus[2]) is taus[2]


@pytest.mark.parametrize("data, match", [
    ({"mass_scale": 0.0}, "perturb.mass_scale: must be > 0"),
    ({"torso_com_offset_m": [0.0, 0.1]}, "perturb.torso_com_offset_m: expected 3 values"),
    ({"actuation_delay_ticks": 1.5}, "perturb.actuation_delay_ticks: expected an integer"),
])
def test_bad_perturb_config_names_the_key(data, match):
    from runsim.sim.mujoco_run import MujocoRunConfig

    with pytest.raises(ConfigError, match=match):
        from_dict(MujocoRunConfig, {"perturb": data})
