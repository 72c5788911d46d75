"""Sweep files: a base job and config, and a grid or random design over any config key.

A sweep file is TOML (docs/sweeps.md)::

    name = "preview-and-speed"      # default: the file's stem
    job = "pointmass"               # pointmass | mujoco-run | "package.module:function"
    base_config = "../configs/pointmass.toml"   # optional, relative to this file
    seeds = [0, 1]                  # or n_seeds = 4 (seeds 0..3); default [0]
    timeout_s = 120                 # per trial (default: none)

    [config]                        # overrides of the base config
    sim.duration_s = 3.0

    [grid]                          # every combination, in the order written (last key fastest)
    planner.n_preview = [3, 4, 5]
    "sim.v_ini_mps[0]" = [0.0, 0.2]

    [random]                        # n points drawn with numpy default_rng(seed)
    n = 20
    seed = 1
    planner.z_td_des_m = { uniform = [0.80, 0.90] }
    planner.n_preview = { choice = [4, 5] }

Keys are dotted paths into the job's config; ``key[i]`` is element i of an array. A table
inside ``[grid]``/``[random]`` that is not a distribution nests keys (TOML's own dotted keys do
this). Distributions: ``uniform``/``loguniform`` [lo, hi], ``normal`` [mean, sd], ``randint``
[lo, hi] (both inclusive), ``choice`` [values]. With both a grid and a random design the trials
are their product. Every trial's config is validated before anything runs (one line naming
the key, exit status 2).
"""

from __future__ import annotations

import itertools
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping

from runsim.config.base import ConfigError

__all__ = ["SweepSpec", "load_sweep", "set_path", "grid_points", "random_points", "DISTRIBUTIONS"]

DISTRIBUTIONS = ("uniform", "loguniform", "normal", "randint", "choice")
_TOP_KEYS = {"name", "job", "base_config", "seeds", "n_seeds", "timeout_s", "config", "grid", "random"}
_INDEX = re.compile(r"^(.*)\[(\d+)\]$")


@dataclass
class SweepSpec:
    """A parsed sweep file: where it came from, its job and its design points (override maps)."""

    path: Path | None
    name: str
    job: str
    base_config: Path | None
    base: dict[str, Any]
    points: list[dict[str, Any]]
    seeds: list[int]
    timeout_s: float | None
    keys: list[str] = field(default_factory=list)


def set_path(data: dict[str, Any], key: str, value: Any) -> None:
    """Set dotted ``key`` (``a.b``, ``a.b[1]``) in the nested mapping ``data``; ConfigError naming it."""
    parts = key.split(".")
    node: Any = data
    for i, part in enumerate(parts):
        m = _INDEX.match(part)
        name, idx = (m.group(1), int(m.group(2))) if m else (part, None)
        last = i == len(parts) - 1
        if idx is None:
            if last:
                node[name] = value
                return
            child = node.setdefault(name, {})
            if not isinstance(child, dict):
                raise ConfigError(f"{key}: {name} is not a table")
            node = child
            continue
        arr = node.get(name)
        if not isinstance(arr, list) or idx >= len(arr):
            raise ConfigError(f"{key}: {name} has no element {idx} (the base config must have that array)")
        if last:
            arr[idx] = value
            return
        node = arr[idx]
        if not isinstance(node, dict):
            raise ConfigError(f"{key}: element {idx} of {name} is not a table")


def _flat_design(table: Mapping[str, Any], prefix: str, is_leaf: Callable[[Any], bool], what: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in table.items():
        key = f"{prefix}.{k}" if prefix else str(k)
        if is_leaf(v):
            out[key] = v
        elif isinstance(v, dict):
            out.update(_flat_design(v, key, is_leaf, what))
        else:
            raise ConfigError(f"{what}.{key}: expected {'an array of values' if what == 'grid' else 'a distribution table'}, "
                              f"got {type(v).__name__} {v!r}")
    return out


def grid_points(grid: Mapping[str, Any]) -> tuple[list[str], list[dict[str, Any]]]:
    """Keys and every combination of a ``[grid]`` table (written order; the last key varies fastest)."""
    flat = _flat_design(grid, "", lambda v: isinstance(v, list), "grid")
    for k, vals in flat.items():
        if not vals:
            raise ConfigError(f"grid.{k}: no values")
    keys = list(flat)
    return keys, [dict(zip(keys, combo)) for combo in itertools.product(*(flat[k] for k in keys))]


def _is_dist(v: Any) -> bool:
    return isinstance(v, dict) and len(v) == 1 and next(iter(v)) in DISTRIBUTIONS


def _draw(rng: Any, key: str, dist: dict[str, Any]) -> Any:
    (kind, arg), = dist.items()
    if not isinstance(arg, list) or not arg:
        raise ConfigError(f"random.{key}.{kind}: expected an array, got {arg!r}")
    if kind == "choice":
        return arg[int(rng.integers(len(arg)))]
    if len(arg) != 2 or not all(isinstance(a, (int, float)) and not isinstance(a, bool) for a in arg):
        raise ConfigError(f"random.{key}.{kind}: expected two numbers, got {arg!r}")
    lo, hi = float(arg[0]), float(arg[1])
    if kind == "uniform":
        if not lo <= hi:
            raise ConfigError(f"random.{key}.uniform: lo > hi ({arg!r})")
        return float(rng.uniform(lo, hi))
    if kind == "loguniform":
        if not 0.0 < lo <= hi:
            raise ConfigError(f"random.{key}.loguniform: needs 0 < lo <= hi, got {arg!r}")
        return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
    if kind == "normal":
        if hi < 0.0:
            raise ConfigError(f"random.{key}.normal: the standard deviation must be >= 0, got {hi!r}")
        return float(rng.normal(lo, hi))
    if not (float(arg[0]).is_integer() and float(arg[1]).is_integer()) or lo > hi:
        raise ConfigError(f"random.{key}.randint: expected two integers lo <= hi, got {arg!r}")
    return int(rng.integers(int(lo), int(hi) + 1))


def random_points(random: Mapping[str, Any]) -> tuple[list[str], list[dict[str, Any]]]:
    """Keys and the ``n`` points of a ``[random]`` table, drawn point by point, keys in sorted order,
    from ``numpy.random.default_rng(seed)``: the same table gives the same points."""
    import numpy as np

    rest = {k: v for k, v in random.items() if k not in ("n", "seed")}
    n, seed = random.get("n"), random.get("seed", 0)
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        raise ConfigError(f"random.n: expected an integer >= 1, got {n!r}")
    if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
        raise ConfigError(f"random.seed: expected an integer >= 0, got {seed!r}")
    flat = _flat_design(rest, "", _is_dist, "random")
    if not flat:
        raise ConfigError("random: no keys to draw (key = {uniform = [lo, hi]}, ...)")
    rng = np.random.default_rng(seed)
    keys = sorted(flat)
    return keys, [{k: _draw(rng, k, flat[k]) for k in keys} for _ in range(n)]


def load_sweep(path: str | Path) -> SweepSpec:
    """Read and check a sweep file (module docstring); ConfigError with one line on any problem."""
    p = Path(path)
    try:
        with p.open("rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"{p}: sweep file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{p}: not valid TOML ({exc})") from None
    unknown = sorted(set(data) - _TOP_KEYS)
    if unknown:
        raise ConfigError(f"{unknown[0]}: unknown key of a sweep file (known: {', '.join(sorted(_TOP_KEYS))})")
    job = data.get("job")
    if not isinstance(job, str) or not job:
        raise ConfigError("job: a sweep file needs job = \"pointmass\", \"mujoco-run\" or \"module:function\"")
    base_config = None
    if "base_config" in data:
        base_config = (p.parent / str(data["base_config"])).resolve()
        if not base_config.is_file():
            raise ConfigError(f"base_config: {base_config}: file not found")
    if "seeds" in data and "n_seeds" in data:
        raise ConfigError("seeds: give seeds or n_seeds, not both")
    seeds = data.get("seeds", list(range(int(data.get("n_seeds", 1)))))
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0
                                                           for s in seeds):
        raise ConfigError(f"seeds: expected a non-empty array of integers >= 0, got {seeds!r}")
    timeout = data.get("timeout_s")
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float)) or timeout <= 0):
        raise ConfigError(f"timeout_s: expected a number > 0, got {timeout!r}")
    base = data.get("config", {})
    if not isinstance(base, dict):
        raise ConfigError("config: expected a table of config overrides")
    keys: list[str] = []
    points: list[dict[str, Any]] = [{}]
    if "grid" in data:
        gk, gp = grid_points(data["grid"])
        keys += gk
        points = gp
    if "random" in data:
        rk, rp = random_points(data["random"])
        keys += rk
        points = [{**g, **r} for r in rp for g in points]
    return SweepSpec(path=p, name=str(data.get("name", p.stem)), job=job, base_config=base_config, base=base,
                     points=points, seeds=[int(s) for s in seeds], timeout_s=None if timeout is None else float(timeout),
                     keys=keys)
