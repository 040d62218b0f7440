"""Models: the constant Model, its file format, loaders and exporters.

The names load their modules on first use (PEP 562): unpickling a Model needs
hydroarm.model.model only, not the file format's code (pydantic).
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "Body": "hydroarm.model.model",
    "DragModel": "hydroarm.model.model",
    "Joint": "hydroarm.model.model",
    "Link": "hydroarm.model.model",
    "Model": "hydroarm.model.model",
    "PackedModel": "hydroarm.model.model",
    "Payload": "hydroarm.model.model",
    "Segment": "hydroarm.model.model",
    "build_model": "hydroarm.model.build",
    "parse_spec": "hydroarm.model.build",
    "load_model": "hydroarm.model.loader",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'hydroarm.model' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
