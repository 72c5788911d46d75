"""Validated configuration: frozen, nested dataclasses loaded from TOML.

Every config section is a frozen dataclass whose fields carry their type and, in the field
metadata, their admissible range. :func:`load_config` reads a TOML file (stdlib ``tomllib``),
rejects unknown keys, checks types and ranges, and returns the dataclass. Any problem raises
:class:`ConfigError` with a one-line message that names the offending key path, e.g.::

    planner.n_preview: must be >= 2, got 1

Range metadata (all optional), written with :func:`spec`::

    n_preview: int = spec(5, min=2, max=10, doc="number of preview phases n")
    mode: str = spec("optimal", choices=("analytic", "optimal"))
    v_ref_mps: tuple[float, ...] = spec((0.5, 0.0, 0.0), length=3)

``min``/``max`` are inclusive; ``gt``/``lt`` are exclusive bounds.
Everything is in SI units; names carry a unit suffix (``_s``, ``_m``, ``_mps``...) where a
value could be misread.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import tomli_w

__all__ = ["ConfigError", "spec", "read_config_data", "load_config", "from_dict", "to_dict", "dump_toml", "apply_overrides"]

T = TypeVar("T")


class ConfigError(ValueError):
    """A config value is unknown, of the wrong type or out of range. The message is one line."""


def spec(
    default: Any,
    *,
    min: float | None = None,  # noqa: A002 - mirrors the TOML vocabulary
    max: float | None = None,  # noqa: A002
    gt: float | None = None,
    lt: float | None = None,
    choices: tuple[Any, ...] | None = None,
    length: int | None = None,
    doc: str = "",
) -> Any:
    """A dataclass field with a default and validation metadata (see the module docstring)."""
    meta = {"min": min, "max": max, "gt": gt, "lt": lt, "choices": choices, "length": length, "doc": doc}
    if isinstance(default, (list, dict)):
        raise TypeError("use tuples for sequence defaults so that configs stay immutable")
    if dataclasses.is_dataclass(default):
        return dataclasses.field(default_factory=lambda: default, metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _check_number(path: str, value: Any, want_int: bool) -> float | int:
    # bool is a subclass of int in Python: never accept it for a number
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"{path}: expected {'an integer' if want_int else 'a number'}, got {type(value).__name__} {value!r}")
    if want_int:
        if isinstance(value, float):
            raise ConfigError(f"{path}: expected an integer, got float {value!r}")
        return int(value)
    if not math.isfinite(float(value)):
        raise ConfigError(f"{path}: must be finite, got {value!r}")
    return float(value)


def _check_range(path: str, value: Any, meta: typing.Mapping[str, Any]) -> None:
    items = value if isinstance(value, tuple) else (value,)
    for item in items:
        if isinstance(item, str):
            continue
        if meta.get("min") is not None and item < meta["min"]:
            raise ConfigError(f"{path}: must be >= {meta['min']}, got {value!r}")
        if meta.get("max") is not None and item > meta["max"]:
            raise ConfigError(f"{path}: must be <= {meta['max']}, got {value!r}")
        if meta.get("gt") is not None and not item > meta["gt"]:
            raise ConfigError(f"{path}: must be > {meta['gt']}, got {value!r}")
        if meta.get("lt") is not None and not item < meta["lt"]:
            raise ConfigError(f"{path}: must be < {meta['lt']}, got {value!r}")
    if meta.get("choices") is not None and value not in meta["choices"]:
        options = ", ".join(repr(c) for c in meta["choices"])
        raise ConfigError(f"{path}: must be one of {options}, got {value!r}")


def _convert(path: str, tp: Any, value: Any, meta: typing.Mapping[str, Any]) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, dict):
            raise ConfigError(f"{path}: expected a table, got {type(value).__name__} {value!r}")
        return from_dict(tp, value, prefix=path)
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{path}: expected true or false, got {type(value).__name__} {value!r}")
        return value
    if tp is int or tp is float:
        return _check_number(path, value, want_int=tp is int)
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{path}: expected a string, got {type(value).__name__} {value!r}")
        return value
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{path}: expected an array, got {type(value).__name__} {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            item_types = [args[0]] * len(value)
        else:
            item_types = list(args)
            if len(item_types) != len(value):
                raise ConfigError(f"{path}: expected {len(item_types)} values, got {len(value)}")
        if meta.get("length") is not None and len(value) != meta["length"]:
            raise ConfigError(f"{path}: expected {meta['length']} values, got {len(value)}")
        return tuple(_convert(f"{path}[{i}]", t, v, {}) for i, (t, v) in enumerate(zip(item_types, value)))
    if origin in (typing.Union, types.UnionType):
        raise TypeError(f"{path}: optional/union config fields are not supported")
    raise TypeError(f"{path}: unsupported config field type {_type_name(tp)}")


def from_dict(cls: type[T], data: typing.Mapping[str, Any], prefix: str = "", base: Any = None) -> T:
    """Build and validate dataclass ``cls`` from a (TOML-parsed) mapping; missing keys keep defaults.

    The defaults are those of ``base`` (an instance of ``cls``) when given, else the class's. A
    table for a nested section overrides that section field by field on top of the enclosing
    default (``MujocoRunConfig.wbc = WbcConfig(w_swing_max=1000)`` keeps 1000 under a ``[wbc]``
    table that does not set it), not on top of the nested class's own defaults.
    """
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    for key in data:
        if key not in fields:
            path = f"{prefix}.{key}" if prefix else key
            known = ", ".join(sorted(fields))
            raise ConfigError(f"{path}: unknown key (known keys here: {known})")
    kwargs: dict[str, Any] = {}
    for name, fld in fields.items():
        if name not in data:
            continue
        path = f"{prefix}.{name}" if prefix else name
        tp = hints[name]
        if dataclasses.is_dataclass(tp) and isinstance(data[name], dict):
            if base is not None:
                default = getattr(base, name)
            elif fld.default_factory is not dataclasses.MISSING:
                default = fld.default_factory()
            else:
                default = None if fld.default is dataclasses.MISSING else fld.default
            value = from_dict(type(default) if default is not None else tp, data[name], prefix=path, base=default)
        else:
            value = _convert(path, tp, data[name], fld.metadata)
        _check_range(path, value, fld.metadata)
        kwargs[name] = value
    obj = dataclasses.replace(base, **kwargs) if base is not None else cls(**kwargs)
    check = getattr(obj, "validate", None)
    if callable(check):
        # cross-field checks: validate() raises ConfigError naming the key
        check(prefix)
    return obj


def read_config_data(path: str | Path | None = None, overrides: typing.Sequence[str] = ()) -> dict[str, Any]:
    """The raw mapping of a TOML file ({} when ``path`` is None) with ``key=value`` overrides applied.

    ``path`` may name a built-in config (``mujoco_run``: :mod:`runsim.config.builtin`).

    For callers that adjust the mapping before :func:`from_dict` validates it.
    """
    data: dict[str, Any] = {}
    if path is not None:
        from runsim.config.builtin import list_configs, resolve_config_path

        p = resolve_config_path(path)
        try:
            data = tomllib.loads(p.read_bytes().decode("utf-8"))
        except FileNotFoundError:
            raise ConfigError(f"{p}: config file not found (built-in configs: {', '.join(list_configs())})") from None
        except IsADirectoryError:
            raise ConfigError(f"{p}: is a folder, not a config file") from None
        except PermissionError:
            raise ConfigError(f"{p}: config file not readable (permission denied)") from None
        except UnicodeDecodeError as exc:
            raise ConfigError(f"{p}: not a text (UTF-8) TOML file (byte {exc.start}: {exc.reason})") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{p}: not valid TOML ({exc})") from None
        except OSError as exc:
            raise ConfigError(f"{p}: cannot read the config file ({exc.strerror or exc})") from None
    apply_overrides(data, overrides)
    return data


def load_config(cls: type[T], path: str | Path | None = None, overrides: typing.Sequence[str] = ()) -> T:
    """Load ``cls`` from a TOML file (defaults when ``path`` is None) and apply ``key=value`` overrides."""
    return from_dict(cls, read_config_data(path, overrides))


def apply_overrides(data: dict[str, Any], overrides: typing.Sequence[str]) -> None:
    """Apply ``section.key=value`` strings (value parsed as TOML, else taken as a string) in place."""
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"{item}: an override must look like section.key=value")
        key, raw = item.split("=", 1)
        key = key.strip()
        try:
            value = tomllib.loads(f"v = {raw}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw
        node = data
        parts = key.split(".")
        for part in parts[:-1]:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"{key}: {part} is not a table")
            node = child
        node[parts[-1]] = value


def to_dict(obj: Any) -> dict[str, Any]:
    """The config as a plain mapping (tuples become lists), ready for TOML or JSON."""
    out: dict[str, Any] = {}
    for fld in dataclasses.fields(obj):
        value = getattr(obj, fld.name)
        if dataclasses.is_dataclass(value):
            out[fld.name] = to_dict(value)
        elif isinstance(value, tuple):
            out[fld.name] = [to_dict(v) if dataclasses.is_dataclass(v) else v for v in value]
        else:
            out[fld.name] = value
    return out


def dump_toml(obj: Any, path: str | Path) -> None:
    """Write the fully resolved config (every default spelled out) as TOML."""
    with Path(path).open("wb") as fh:
        tomli_w.dump(to_dict(obj), fh)
