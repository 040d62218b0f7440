"""Built-in scenarios, shipped as TOML files beside this module: ``<name>.toml`` is the
scenario ``name`` (``hydroarm.sim.load_scenario(name)``). Add one by dropping a file here."""

from __future__ import annotations

from pathlib import Path

BUILTIN_DIR = Path(__file__).resolve().parent


def builtin_names() -> list[str]:
    """Names of the built-in scenarios, sorted."""
    return sorted(p.stem for p in BUILTIN_DIR.glob("*.toml"))


def builtin_path(name: str) -> Path | None:
    """The file of built-in scenario ``name``, or None."""
    return BUILTIN_DIR / f"{name}.toml" if name in builtin_names() else None
