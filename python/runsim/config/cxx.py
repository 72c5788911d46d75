"""Config sections built from the C++ parameter tables (one declaration per parameter).

Each C++ parameter struct (``runsim._core.planner.PlannerParams``, ``runsim._core.wbc.WbcSettings``,
...) describes its members in a field table, ``Struct.fields()``: name, config key, type, unit,
default (the struct's initialiser), range or choices, doc. :func:`cxx_section` turns that table
into a frozen config dataclass whose fields carry the same defaults, ranges and docs, so a
parameter is declared once, in C++. A section may add Python-only keys (documented per-job
settings that the C++ struct does not have, e.g. the step frequency) and name C++ fields that
are *derived* from other keys instead of being keys themselves (e.g. ``dt_s`` from the
simulation's time step); every other C++ field is a key of the same name (or of the table's
``key`` where the config spells the unit, e.g. ``v_ref_mps``).

:func:`to_params` goes the other way: it fills a C++ struct from a section (derived fields are
the caller's). tests/python/test_params.py checks that every C++ field has a key or is derived,
and that the defaults and ranges agree.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Iterable, Mapping

from runsim.config.base import spec

__all__ = ["PY_TYPES", "field_spec", "cxx_section", "to_params", "config_key"]

#: Python type of a config value, by the table's type name.
PY_TYPES: dict[str, Any] = {"float": float, "int": int, "bool": bool, "enum": str, "vector": tuple[float, ...]}


def field_spec(f: Mapping[str, Any], **overrides: Any) -> Any:
    """The dataclass field (:func:`runsim.config.spec`) of one C++ table entry ``f``.

    ``overrides`` replaces entries of ``f`` (``default=..., doc=...``) for a per-job subclass.
    """
    f = {**f, **overrides}
    doc = f["doc"] + (f", {f['unit']}" if f["unit"] else "")
    length = f["size"] if f["type"] == "vector" else None
    return spec(f["default"], min=f["min"], max=f["max"], gt=f["gt"], lt=f["lt"], choices=f["choices"],
                length=length, doc=doc)


def cxx_section(name: str, table: Iterable[Mapping[str, Any]], *, module: str, doc: str,
                derived: Mapping[str, str] = {}, extra: Mapping[str, tuple[Any, Any, str]] = {},
                namespace: Mapping[str, Any] = {}) -> type:
    """A frozen dataclass with one field per C++ table entry (except ``derived``), in table order.

    ``derived`` maps C++ field names that are not keys to the key they are derived from (relative
    to the section, or from the top with a dot: ``sim.dt_s``; kept on the class as ``DERIVED``);
    ``extra`` maps Python-only keys to ``(type, spec field,
    after)``: each is inserted after the C++ field (or key) ``after`` ("" = first).
    ``namespace`` holds methods and properties (``validate``, derived-value properties).
    """
    fields: list[tuple[str, Any, Any]] = []
    placed = {after: [] for (_, _, after) in extra.values()}
    for key, (tp, fld, after) in extra.items():
        placed[after].append((key, tp, fld))
    fields.extend(placed.pop("", []))
    cxx: dict[str, str] = {}
    for f in table:
        if f["name"] not in derived:
            fields.append((f["key"], PY_TYPES[f["type"]], field_spec(f)))
            cxx[f["key"]] = f["name"]
        fields.extend(placed.pop(f["name"], []))
        fields.extend(placed.pop(f["key"], []) if f["key"] != f["name"] else [])
    if placed:
        raise TypeError(f"{name}: extra keys placed after unknown fields {sorted(placed)}")
    ns = dict(namespace)
    ns["DERIVED"] = dict(derived)
    ns["CXX_FIELDS"] = cxx  # config key -> C++ member
    cls = dataclasses.make_dataclass(name, fields, frozen=True, namespace=ns)
    cls.__module__ = module
    cls.__doc__ = doc
    return cls


def config_key(section_cls: type, cxx_field: str) -> str | None:
    """The config key of C++ field ``cxx_field`` in ``section_cls``: its own key, or for a derived
    field the key it comes from (``sim.dt_s``: from the top); None for an unknown field."""
    for key, member in section_cls.CXX_FIELDS.items():
        if member == cxx_field:
            return key
    return section_cls.DERIVED.get(cxx_field)


def to_params(cfg: Any, params: Any) -> Any:
    """Set every C++ member of ``params`` that ``cfg`` has a key for (enums by their lower-case
    member name, vectors as float arrays); derived members are left to the caller."""
    import numpy as np

    for key, member in type(cfg).CXX_FIELDS.items():
        value = getattr(cfg, key)
        current = getattr(params, member)
        if isinstance(value, str):
            value = type(current).__members__[value.upper()]
        elif isinstance(value, tuple):
            value = np.array(value, dtype=float)
        setattr(params, member, value)
    return params
