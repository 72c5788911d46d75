"""Friction: the WBC's pyramid is MuJoCo's cone, the WBC knows the floor's mu, slip per stance.

* the model's sole-floor contacts are condim 3 on a pyramidal cone, and MuJoCo's contact frame has
  the floor's normal and two world-horizontal tangents, so MuJoCo's cone |f_t1| + |f_t2| <= mu f_n
  is the WBC's |f_x| + |f_y| <= mu f_z (cpp/wbc, "Friction pyramid");
* sim.floor_friction reaches MuJoCo's contacts and the WBC's mu, the pyramid uses
  wbc.friction_margin of it;
* the slip metric (runsim.analysis.robot_metrics.stance_slip) on a log with a known motion;
* closed loop on mu = 0.5 (slow): no fall, every planned corner force inside MuJoCo's actual cone
  (computed from the contacts' own frames and coefficients), slip per stance bounded.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")
_core = pytest.importorskip("runsim._core")

from runsim.analysis.robot_metrics import stance_slip  # noqa: E402
from runsim.config.base import from_dict  # noqa: E402
from runsim.config.wbc import pyramid_mu, to_settings  # noqa: E402
from runsim.sim import mujoco_run, robot  # noqa: E402

MU_FLOOR = 0.5


def _sole_contacts(m, d):
    soles = {m.geom("sole_l").id, m.geom("sole_r").id}
    return [d.contact[i] for i in range(d.ncon) if {d.contact[i].geom1, d.contact[i].geom2} & soles]


def test_mujoco_cone_is_the_wbc_pyramid():
    cfg = from_dict(mujoco_run.MujocoRunConfig, {"sim": {"floor_friction": MU_FLOOR}})
    m, d = mujoco_run.initial_state(cfg)
    assert m.opt.cone == mujoco.mjtCone.mjCONE_PYRAMIDAL
    cons = _sole_contacts(m, d)
    assert len(cons) == 8  # the 4 corners of both soles
    for c in cons:
        assert c.dim == 3
        assert c.friction[0] == pytest.approx(MU_FLOOR)
        frame = c.frame.reshape(3, 3)  # rows: normal, t1, t2 (world)
        assert np.allclose(frame[0], [0, 0, 1], atol=1e-12)
        # the tangents are world-horizontal unit axes: the L1 cone in (t1, t2) is the L1 cone in (x, y)
        for t in frame[1:]:
            assert abs(t[2]) < 1e-12 and np.isclose(np.abs(t[:2]).max(), 1.0) and np.isclose(np.abs(t[:2]).min(), 0.0)
    # and the controller knows the floor: WbcSettings.mu = sim.floor_friction, pyramid = margin * mu
    s = to_settings(cfg.wbc, cfg.sim)
    assert s.mu == MU_FLOOR and s.mu_qp == pytest.approx(cfg.wbc.friction_margin * MU_FLOOR)
    assert pyramid_mu(cfg) == pytest.approx(s.mu_qp)


def test_mujoco_pyramid_edges_satisfy_the_diamond_rows():
    # MuJoCo's pyramidal cone is spanned by n +- mu t1, n +- mu t2 in the contact frame: map the
    # edges to world axes with a real contact frame and check them against the WBC's diamond
    # (|f_x| + |f_y| <= mu f_z, equality on the edges) and the square's corner against MuJoCo's
    cfg = from_dict(mujoco_run.MujocoRunConfig, {"sim": {"floor_friction": MU_FLOOR}})
    m, d = mujoco_run.initial_state(cfg)
    c = _sole_contacts(m, d)[0]
    frame = c.frame.reshape(3, 3)
    mu = c.friction[0]
    for sign in (1.0, -1.0):
        for t in (frame[1], frame[2]):
            e = frame[0] + sign * mu * t
            assert abs(e[0]) + abs(e[1]) == pytest.approx(mu * e[2], abs=1e-12)
    square_corner = np.array([mu, mu, 1.0])
    local = frame @ square_corner
    assert abs(local[1]) + abs(local[2]) > mu * local[0] * 1.4  # sqrt(2) times outside MuJoCo's cone


def test_stance_slip_of_a_known_motion():
    # two complete stances of the left foot (scale ramps 0 -> 1 -> 0) in which the foot point moves
    # 3 mm and 4 mm horizontally and the whole robot yaws by 2 degrees; a standstill stance at the
    # start and an unfinished one at the end do not count
    m = robot.load_model()
    q0 = robot.standing_qpos(m, leg_length_m=0.6)
    n = 400
    t = np.arange(n) * 1e-3
    scale = np.zeros((n, 2))
    scale[:40, 0] = 1.0  # standstill start (no touch-down): excluded
    scale[50:60, 0] = np.linspace(0.1, 1.0, 10)  # touch-down ramp, full from tick 59
    scale[60:150, 0] = 1.0
    scale[150:160, 0] = np.linspace(0.9, 0.0, 10)  # lift-off after tick 149
    scale[200:210, 0] = np.linspace(0.1, 1.0, 10)
    scale[210:300, 0] = 1.0
    scale[300:310, 0] = np.linspace(0.9, 0.0, 10)
    scale[350:360, 0] = np.linspace(0.1, 1.0, 10)
    scale[360:, 0] = 1.0  # still in stance at the end: excluded
    pos = np.zeros((n, 6))
    pos[59:150, 0] = np.linspace(0.0, 0.003, 150 - 59)  # 3 mm in x
    pos[150:, 0] = 0.003
    pos[209:300, 1] = np.linspace(0.0, 0.004, 300 - 209)  # 4 mm in y, path = distance
    pos[300:, 1] = 0.004
    qpos = np.tile(q0, (n, 1))
    yaw = np.zeros(n)
    yaw[209:300] = np.linspace(0.0, math.radians(2.0), 300 - 209)
    yaw[300:] = math.radians(2.0)
    qpos[:, 3] = np.cos(yaw / 2)  # base quaternion (w, x, y, z) of a pure yaw: the feet yaw with it
    qpos[:, 4:6] = 0.0
    qpos[:, 6] = np.sin(yaw / 2)
    data = {"t": t[:, None], "contact_scale": scale, "foot_pos": pos, "qpos": qpos}
    s = stance_slip(data)
    assert [x["foot"] for x in s] == ["left", "left"]
    assert s[0]["t_start_s"] == pytest.approx(0.059) and s[0]["t_end_s"] == pytest.approx(0.149)
    assert s[0]["slip_m"] == pytest.approx(0.003, abs=1e-12) and s[1]["slip_m"] == pytest.approx(0.004, abs=1e-12)
    assert s[1]["path_m"] == pytest.approx(0.004, abs=1e-12)
    assert s[0]["yaw_change_deg"] == pytest.approx(0.0, abs=1e-9)
    assert s[1]["yaw_change_deg"] == pytest.approx(2.0, abs=1e-6)


# The mu = 0.5 run (docs/mujoco_run.md, "Friction"): the run config's defaults with only the floor
# changed. Told mu = 0.5 < wbc.low_friction_mu, the WBC runs the yaw-momentum task (w 1000, kd 30).
# Observed slip per stance over 20 s (main 69535cc + that switch): 9.2 / 4.7 / 2.1 / 1.7 mm in the
# first four stances (the start), then 0.9-1.2 mm; the target is < 5 mm. Before the switch
# (the task off) 12.4 mm at the start and 8.5-11.2 mm steady. Bounds with margin at the start.
MU05_SETTINGS = {"sim": {"floor_friction": MU_FLOOR}, "duration_s": 4.0}
SLIP_START_TOL_M = 0.02
SLIP_STEADY_TOL_M = 0.005


@pytest.mark.slow
def test_runs_on_mu_05_inside_mujocos_cone():
    cfg = from_dict(mujoco_run.MujocoRunConfig, MU05_SETTINGS)
    out = mujoco_run.simulate(cfg, record_frames=False)
    assert not out.fell, f"fell at {out.fell_at_s} s: {out.reason}"
    data = {k: np.array(v[: out.log.rows]) for k, v in out.log.data.items()}
    # every planned corner force inside MuJoCo's cone of that floor, |f_t1| + |f_t2| <= mu f_n in
    # the contact frame of the model's sole contacts, and inside the WBC's own margin
    m, d = mujoco_run.initial_state(cfg)
    frame = _sole_contacts(m, d)[0].frame.reshape(3, 3)
    mu_sim = _sole_contacts(m, d)[0].friction[0]
    f = data["contact_forces"].reshape(-1, 8, 3) @ frame.T  # (normal, t1, t2) per corner
    excess = np.abs(f[..., 1]) + np.abs(f[..., 2]) - pyramid_mu(cfg) * f[..., 0]
    assert excess.max() <= 1e-6, f"outside the WBC's pyramid by {excess.max()} N"
    assert pyramid_mu(cfg) < mu_sim == MU_FLOOR
    s = stance_slip(data)
    assert len(s) >= 6  # 4 s at 2 Hz
    first = max(x["slip_m"] for x in s[:4])
    steady = max(x["slip_m"] for x in s[4:])
    assert first < SLIP_START_TOL_M, first
    assert steady < SLIP_STEADY_TOL_M, steady
