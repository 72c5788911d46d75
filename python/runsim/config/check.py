"""Values that pass the Python validation but that the C++ side rejects, named by their config key.

The C++ components check their parameters when they are built and throw
``std::invalid_argument("PlannerParams.alpha_ft: must be finite and > 0")`` (Python sees a
ValueError). :func:`cxx_config_error` turns such a message into a :class:`ConfigError` that names
the config key (``planner.alpha_ft: must be finite and > 0 (rejected by the C++ planner)``);
:func:`preflight` builds the C++ parameter objects of a config before its run folder exists, so
that such an error stops the job before anything is written.
"""

from __future__ import annotations

import importlib
import re
from typing import Any

from runsim.config.base import ConfigError
from runsim.config.cxx import config_key

__all__ = ["cxx_config_error", "preflight"]

#: C++ parameter struct -> (config section, module and name of the section's config class, whose
#: C++ field table gives each field's key: runsim.config.cxx.config_key).
_STRUCTS: dict[str, tuple[str, str, str]] = {
    "PlannerParams": ("planner", "runsim.config.planner", "PlannerConfig"),
    "WbcSettings": ("wbc", "runsim.config.wbc", "WbcConfig"),
    "WalkingParams": ("walking", "runsim.config.walking", "WalkingConfig"),
}
_MESSAGE = re.compile(r"^(?P<struct>[A-Za-z]+)\.(?P<field>[A-Za-z_0-9]+): (?P<what>.+)$", re.S)


def cxx_config_error(exc: BaseException, prefix: str = "") -> ConfigError | None:
    """The ConfigError for a C++ parameter rejection (``exc``'s message), or None if it is not one.

    ``prefix`` is the config path of the section's parent (``""`` for the top level).
    """
    if not isinstance(exc, ValueError) or isinstance(exc, ConfigError):
        return None
    m = _MESSAGE.match(str(exc).strip())
    if m is None or m["struct"] not in _STRUCTS:
        return None
    section, module, name = _STRUCTS[m["struct"]]
    field = m["field"]
    key = config_key(getattr(importlib.import_module(module), name), field) or field
    path = key if "." in key else f"{section}.{key}"
    if prefix:
        path = f"{prefix}.{path}"
    what = m["what"].splitlines()[0]
    return ConfigError(f"{path}: {what} (rejected by the C++ {m['struct']}.{field})")


def preflight(cfg: Any) -> None:
    """Build the C++ parameter objects of ``cfg`` (a point-mass, MuJoCo run or stand/swing config)
    so that a value the C++ side rejects raises a ConfigError naming its key, before any run."""
    try:
        planner = getattr(cfg, "planner", None)
        if planner is not None:
            from runsim._core import planner as pcore
            from runsim.config.planner import make_planner_params

            sim = cfg.sim
            dt = getattr(sim, "dt_s", None) or getattr(sim, "control_dt_s")
            pcore.RunningPlanner(make_planner_params(planner, dt))
        wbc = getattr(cfg, "wbc", None)
        if wbc is not None:
            from runsim.config.wbc import to_settings

            to_settings(wbc, cfg.sim)
    except ValueError as exc:
        err = cxx_config_error(exc)
        if err is None:
            raise
        raise err from None
