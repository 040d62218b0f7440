"""Built-in models, shipped as TOML files beside this module."""

from __future__ import annotations

from pathlib import Path

BUILTIN_DIR = Path(__file__).resolve().parent


def builtin_names() -> list[str]:
    """Names of the built-in models (``hydroarm.load_model(name)``)."""
    return sorted(p.stem for p in BUILTIN_DIR.glob("*.toml"))


def builtin_path(name: str) -> Path | None:
    """The file of built-in model ``name``, or None."""
    p = BUILTIN_DIR / f"{name}.toml"
    return p if name in builtin_names() else None
