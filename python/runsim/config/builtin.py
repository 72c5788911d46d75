"""The built-in configs (``python/runsim/configs/*.toml``), found by name from any folder.

``--config mujoco_run`` means the built-in ``configs/mujoco_run.toml`` unless a file of that
name exists where the command runs: a path that exists always wins, a bare name (no folder,
with or without ``.toml``) that does not exist is looked up here. ``runsim config list`` and
``runsim config show NAME`` print them.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["CONFIG_DIR", "list_configs", "builtin_path", "resolve_config_path", "describe"]

#: Folder of the shipped configs (installed with the package).
CONFIG_DIR = Path(__file__).resolve().parent.parent / "configs"


def list_configs() -> list[str]:
    """Names of the built-in configs, sorted (``mujoco_run``, ``pointmass``, ...)."""
    return sorted(p.stem for p in CONFIG_DIR.glob("*.toml"))


def builtin_path(name: str) -> Path | None:
    """``configs/<name>.toml`` if ``name`` (with or without ``.toml``) is a built-in config, else None."""
    stem = name[:-5] if name.endswith(".toml") else name
    if not stem or "/" in stem or "\\" in stem or stem.startswith("."):
        return None
    path = CONFIG_DIR / f"{stem}.toml"
    return path if path.is_file() else None


def resolve_config_path(path: str | Path) -> Path:
    """The file that ``--config path`` means: ``path`` if it exists, else the built-in config of
    that name, else ``path`` itself (whose reading then fails with "not found")."""
    p = Path(path)
    if p.exists():
        return p
    if len(p.parts) == 1:
        found = builtin_path(p.name)
        if found is not None:
            return found
    return p


def describe(name: str, width: int = 100) -> str:
    """A built-in config's leading comment (its summary) on one line of at most ``width`` characters."""
    path = builtin_path(name)
    if path is None:
        return ""
    words: list[str] = []
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.strip()
        if not line.startswith("#"):
            break
        words.append(line.lstrip("#").strip())
    text = " ".join(w for w in words if w)
    if len(text) <= width:
        return text
    return text[: text.rfind(" ", 0, width - 3)] + " ..."
