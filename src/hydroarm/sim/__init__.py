"""Simulation: scenarios (what to run) and the simulator that runs them.

The names load their modules on first use (PEP 562): the simulator's modules and a
Scenario's classes load without the scenario files' code (pydantic).
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "ControllerSpec": "hydroarm.sim.scenario",
    "LimitSpec": "hydroarm.sim.scenario",
    "OutputSpec": "hydroarm.sim.scenario",
    "Scenario": "hydroarm.sim.scenario",
    "apply_overrides": "hydroarm.sim.scenario",
    "load_scenario": "hydroarm.sim.scenario",
}

__all__ = list(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'hydroarm.sim' has no attribute {name!r}")
    value = getattr(importlib.import_module(_EXPORTS[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
