"""Hydrodynamics: the fluid environment (currents, profiles, waves, free surface), added mass,
buoyancy and strip-theory drag, and the torque breakdown by effect (data tables in data/)."""

from hydroarm.hydro.breakdown import EFFECTS, HydroBreakdown, hydro_breakdown
from hydroarm.hydro.environment import Environment
from hydroarm.hydro.profiles import CurrentProfile
from hydroarm.hydro.waves import Wave

__all__ = ["EFFECTS", "CurrentProfile", "Environment", "HydroBreakdown", "Wave", "hydro_breakdown"]
