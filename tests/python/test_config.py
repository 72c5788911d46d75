"""Config validation: unknown keys, wrong types and out-of-range values give one-line errors."""

from pathlib import Path

import pytest

from runsim.config.base import ConfigError, dump_toml, from_dict, load_config, to_dict
from runsim.config.planner import PointMassConfig


@pytest.mark.parametrize(
    ("data", "key", "problem"),
    [
        ({"planner": {"n_prevw": 5}}, "planner.n_prevw", "unknown key"),
        ({"bogus": 1}, "bogus", "unknown key"),
        ({"planner": {"n_preview": 1}}, "planner.n_preview", ">= 2"),
        ({"planner": {"n_preview": 11}}, "planner.n_preview", "<= 10"),
        ({"planner": {"n_preview": 2.5}}, "planner.n_preview", "integer"),
        ({"planner": {"n_preview": True}}, "planner.n_preview", "integer"),
        ({"planner": {"stance_fraction": 1.0}}, "planner.stance_fraction", "< 1.0"),
        ({"planner": {"footstep_mode": "magic"}}, "planner.footstep_mode", "one of"),
        ({"planner": {"cop_adaptation": "yes"}}, "planner.cop_adaptation", "true or false"),
        ({"sim": {"v_ini_mps": [0.0, 0.0]}}, "sim.v_ini_mps", "3 values"),
        ({"sim": {"v_ini_mps": [0.0, "a", 0.0]}}, "sim.v_ini_mps[1]", "number"),
        ({"sim": {"dt_s": -0.001}}, "sim.dt_s", "> 0.0"),
        ({"sim": 3}, "sim", "table"),
        ({"planner": {"step_width_min_m": 0.6}}, "planner.step_width_max_m", "above step_width_min_m"),
    ],
)
def test_bad_values_name_the_key(data, key, problem):
    with pytest.raises(ConfigError) as info:
        from_dict(PointMassConfig, data)
    msg = str(info.value)
    assert msg.startswith(key + ":"), msg
    assert problem in msg, msg
    assert "\n" not in msg


def test_defaults_are_table_a1(configs_dir):
    cfg = load_config(PointMassConfig, configs_dir / "pointmass.toml")
    # Table A.1: 2.5 Hz with 66 % stance -> T_s = 0.264 s, T_f = 0.136 s
    assert cfg.planner.stance_time_s == pytest.approx(0.264, abs=1e-12)
    assert cfg.planner.flight_time_s == pytest.approx(0.136, abs=1e-12)
    assert cfg.planner.n_preview == 5
    assert cfg.sim.x_ini_m == (0.0, 0.0, 0.85)


def test_every_shipped_config_loads(configs_dir):
    files = sorted(configs_dir.glob("pointmass*.toml"))
    assert files
    for path in files:
        load_config(PointMassConfig, path)


def test_resolved_config_round_trips(tmp_path: Path):
    cfg = from_dict(PointMassConfig, {"planner": {"n_preview": 4}, "sim": {"v_ini_mps": [0.1, 0.2, 0.0]}})
    dump_toml(cfg, tmp_path / "c.toml")
    again = load_config(PointMassConfig, tmp_path / "c.toml")
    assert again == cfg
    assert to_dict(again)["planner"]["n_preview"] == 4


def test_overrides_and_file_errors(tmp_path: Path):
    cfg = load_config(PointMassConfig, None, ["planner.n_preview=3", "sim.start_foot=right"])
    assert cfg.planner.n_preview == 3 and cfg.sim.start_foot == "right"
    with pytest.raises(ConfigError, match="not found"):
        load_config(PointMassConfig, tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[planner\nn = 1")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(PointMassConfig, bad)
