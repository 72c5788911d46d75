"""Parameters are declared once, in C++: every C++ field has a config key (or is derived from one),
and the config's defaults, ranges and docs are the C++ table's."""

import dataclasses
import math

import pytest

from runsim._core import control as C
from runsim._core import planner as P
from runsim._core import wbc as W
from runsim.config.base import ConfigError, from_dict, load_config
from runsim.config.cxx import config_key
from runsim.config.planner import PlannerConfig, PointMassConfig, make_planner_params
from runsim.config.walking import WalkingConfig
from runsim.config.wbc import SimConfig, StandConfig, SwingConfig, WbcConfig, to_settings
from runsim.sim.mujoco_run import (ComEstimatorConfig, ContactConfig, FrictionObserverConfig, MujocoRunConfig, PlannerSwitchConfig,
                                   PushGateConfig, controller_settings)

#: (C++ struct, config section, Python-only keys of the section)
_CONTACT_KEYS = {f["key"] for f in C.ContactSettings.fields()}
_SWING_KEYS = {f["key"] for f in C.SwingSettings.fields()}
SECTIONS = [
    (P.PlannerParams, PlannerConfig, {"step_frequency_hz", "stance_fraction"}),
    (W.WbcSettings, WbcConfig, {"torque_limits"}),
    # the run's [contact] table holds the contact switch's and the swing reference's fields
    (C.ContactSettings, ContactConfig, _SWING_KEYS),
    (C.SwingSettings, ContactConfig, _CONTACT_KEYS),
    (C.PlannerSwitchSettings, PlannerSwitchConfig, set()),
    (P.WalkingParams, WalkingConfig, set()),
    (C.ComEstimatorSettings, ComEstimatorConfig, set()),
    (C.FrictionObserverSettings, FrictionObserverConfig, set()),
    (C.PushGateSettings, PushGateConfig, set()),
]


def _meta(cfg_cls, key):
    return {f.name: f for f in dataclasses.fields(cfg_cls)}[key]


@pytest.mark.parametrize(("cxx", "section", "python_only"), SECTIONS,
                         ids=["planner", "wbc", "contact", "swing", "planner_switch", "walking", "com_estimator",
                              "friction_observer", "push_gate"])
def test_every_cxx_field_has_a_config_key_with_its_default_and_range(cxx, section, python_only):
    table = cxx.fields()
    keys = {f.name for f in dataclasses.fields(section)}
    covered = set()
    for f in table:
        if f["name"] in section.DERIVED:
            # derived from another key (documented on the section), e.g. dt_s from sim.dt_s
            src = section.DERIVED[f["name"]]
            assert src.startswith("sim.") or src in keys, (f["name"], src)
            continue
        key = f["key"]
        assert key in keys, f"C++ {cxx.__name__}.{f['name']} has no config key"
        covered.add(key)
        meta = _meta(section, key)
        default = section.__dataclass_fields__[key].default
        assert default == f["default"], (key, default, f["default"])
        for bound in ("min", "max", "gt", "lt", "choices"):
            assert meta.metadata[bound] == f[bound], (key, bound, meta.metadata[bound], f[bound])
        assert meta.metadata["doc"].startswith(f["doc"]), key
        if f["type"] == "vector":
            assert meta.metadata["length"] == f["size"], key
    # every other key is a documented Python-only one
    assert keys - covered == python_only


def test_config_defaults_are_the_cxx_defaults():
    # the config's C++ structs equal default-constructed ones (Tables A.1/A.2 with optimal footsteps, A.5)
    params = make_planner_params(PlannerConfig(), dt_s=0.001)
    default = P.PlannerParams()
    for f in P.PlannerParams.fields():
        a, b = getattr(params, f["name"]), getattr(default, f["name"])
        if f["name"] in ("stance_time_s", "flight_time_s"):
            # 0.66 / 2.5 and 0.34 / 2.5 are the C++ 0.264 and 0.136 to rounding: the same ticks
            assert round(a / params.dt_s) == round(b / default.dt_s), f["name"]
            assert a == pytest.approx(b, abs=1e-15), f["name"]
        elif f["type"] == "vector":
            assert tuple(a) == tuple(b), f["name"]
        else:
            assert a == b, f["name"]
    assert PlannerConfig().footstep_mode == "optimal" and default.footstep_mode == P.FootstepMode.OPTIMAL
    settings = to_settings(WbcConfig(), SimConfig())
    for f in W.WbcSettings.fields():
        a, b = getattr(settings, f["name"]), getattr(W.WbcSettings(), f["name"])
        assert (tuple(a) == tuple(b)) if f["type"] == "vector" else a == b, f["name"]


def test_balance_fields_are_the_stand_and_swing_keys():
    # the balance controller's table (runsim mujoco stand | push | swing): every field is a SwingConfig
    # key with the C++ default, range and doc; StandConfig has its gains; the Python-only keys are
    # the run's own (pose, length, video, sections)
    for section, only in ((SwingConfig, {"leg_length_m", "hold_time_s", "video_fps", "wbc", "sim"}),
                          (StandConfig, {"duration_s", "leg_length_m", "push_force_n", "push_start_s",
                                         "push_duration_s", "video_fps", "wbc", "sim"})):
        keys = {f.name for f in dataclasses.fields(section)}
        covered = set()
        for f in C.BalanceSettings.fields():
            if section is StandConfig and f["name"] not in ("kp_com", "kd_com"):
                continue
            assert f["key"] in keys, f"C++ BalanceSettings.{f['name']} has no {section.__name__} key"
            covered.add(f["key"])
            meta = _meta(section, f["key"])
            assert section.__dataclass_fields__[f["key"]].default == f["default"], f["key"]
            for bound in ("min", "max", "gt", "lt", "choices"):
                assert meta.metadata[bound] == f[bound], (f["key"], bound)
            assert meta.metadata["doc"].startswith(f["doc"]), f["key"]
        assert keys - covered == only, section.__name__
    # and the settings built from the default configs are default-constructed C++ ones
    from runsim.sim.wbc_sim import balance_settings

    b, default = balance_settings(SwingConfig()), C.BalanceSettings()
    for f in C.BalanceSettings.fields():
        a, d = getattr(b, f["name"]), getattr(default, f["name"])
        assert (tuple(a) == tuple(d)) if f["type"] == "vector" else a == d, f["name"]
    assert b.mode == C.BalanceMode.SWING and balance_settings(StandConfig()).mode == C.BalanceMode.STAND


def test_former_disagreements_are_gone():
    # alpha_ft > 0 and n_focus_samples >= 2 (one sample has no spread) on both sides
    for data, key in ((({"planner": {"alpha_ft": 0.0}}), "planner.alpha_ft"),
                      ({"planner": {"n_focus_samples": 1}}, "planner.n_focus_samples")):
        with pytest.raises(ConfigError, match="^" + key.replace(".", r"\.") + ": must be"):
            from_dict(PointMassConfig, data)
    p = P.PlannerParams()
    p.n_focus_samples = 1
    with pytest.raises(ValueError, match="n_focus_samples: must be >= 2"):
        p.validate()


def test_a_wbc_table_overrides_field_by_field(tmp_path):
    # MujocoRunConfig's WBC default has w_swing_max = 1000 (not Table A.5's 400): a [wbc] table
    # that sets another key keeps it
    assert MujocoRunConfig().wbc.w_swing_max == 1000.0
    f = tmp_path / "c.toml"
    f.write_text("[wbc]\nw_torso = 200.0\n")
    cfg = load_config(MujocoRunConfig, f)
    assert cfg.wbc.w_swing_max == 1000.0 and cfg.wbc.w_torso == 200.0
    # a nested table on top of the nested default as well; a fresh section keeps the class default
    assert from_dict(MujocoRunConfig, {"planner": {"n_preview": 4}}).planner.z_td_des_m == 0.76
    assert from_dict(StandConfig, {"wbc": {"w_torso": 1.0}}).wbc.w_swing_max == 400.0


def test_config_key_names_derived_and_renamed_fields():
    assert config_key(PlannerConfig, "v_ref") == "v_ref_mps"
    assert config_key(PlannerConfig, "flight_time_s") == "stance_fraction"
    assert config_key(PlannerConfig, "dt_s") == "sim.dt_s"
    assert config_key(WbcConfig, "fz_max") == "fz_max"
    assert config_key(WbcConfig, "dt") == "sim.control_dt_s"


def test_field_table_ranges_are_enforced_by_cxx_validate():
    # every bounded C++ field: just outside its bound is rejected by validate(), naming the field
    for cxx in (P.PlannerParams, W.WbcSettings, C.BalanceSettings):
        for f in cxx.fields():
            bad = None
            for bound, step in (("max", 1.0), ("lt", 0.0), ("min", -1.0), ("gt", 0.0)):
                if f[bound] is not None:
                    bad = f[bound] + step
                    break
            if bad is None or f["type"] in ("bool", "enum"):
                continue
            s = cxx()
            setattr(s, f["name"], [bad] * f["size"] if f["type"] == "vector" else type(f["default"])(bad))
            with pytest.raises(ValueError, match=rf"^{cxx.__name__}\.{f['name']}: must be"):
                s.validate()
            assert math.isfinite(bad)


def test_controller_settings_of_the_default_run_are_the_cxx_defaults():
    # the run config's controller settings equal default-constructed C++ structs, field by field
    s = controller_settings(MujocoRunConfig())
    for part, cxx in (("contact", C.ContactSettings), ("swing", C.SwingSettings),
                      ("planner_switch", C.PlannerSwitchSettings), ("push_gate", C.PushGateSettings)):
        default = cxx()
        for f in cxx.fields():
            assert getattr(getattr(s, part), f["name"]) == getattr(default, f["name"]), (part, f["name"])
    # and a value set in the config arrives in C++
    cfg = from_dict(MujocoRunConfig, {"contact": {"swing_xy": "rebase", "late_timeout_s": 0.02},
                                      "planner_switch": {"enabled": True, "after_s": 2.5},
                                      "push_gate": {"lateral_dv_min_mps": 0.3}})
    s = controller_settings(cfg)
    assert s.swing.swing_xy == C.SwingXy.REBASE and s.contact.late_timeout_s == 0.02
    assert s.planner_switch.enabled and s.planner_switch.after_s == 2.5
    assert s.push_gate.lateral_dv_min_mps == 0.3
