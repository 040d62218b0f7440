"""Hydrodynamics: the fluid environment, added mass, buoyancy and strip-theory drag, and the
torque breakdown by effect (data tables in data/)."""

from hydroarm.hydro.breakdown import EFFECTS, HydroBreakdown, hydro_breakdown
from hydroarm.hydro.environment import Environment

__all__ = ["EFFECTS", "Environment", "HydroBreakdown", "hydro_breakdown"]
