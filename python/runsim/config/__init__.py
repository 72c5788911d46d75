"""Configs: frozen dataclasses read from TOML, validated with one line naming the key.

:mod:`runsim.config.base` holds the machinery (``spec``, ``load_config``, ``ConfigError``);
:mod:`runsim.config.planner` and :mod:`runsim.config.wbc` the parameter groups of the planner and
the whole-body controller.
"""

from runsim.config.base import (ConfigError, apply_overrides, dump_toml, from_dict, load_config, read_config_data,
                                spec, to_dict)

__all__ = ["ConfigError", "spec", "read_config_data", "load_config", "from_dict", "to_dict", "dump_toml",
           "apply_overrides"]
