"""Hydrodynamics: the fluid environment (currents, profiles, waves, free surface), added mass,
buoyancy and strip-theory drag, and the torque breakdown by effect (data tables in data/)."""

from hydroarm.hydro.breakdown import (
    EFFECT_LABELS,
    EFFECTS,
    FluidPower,
    HydroBreakdown,
    breakdown_and_power,
    hydro_breakdown,
)
from hydroarm.hydro.environment import Environment
from hydroarm.hydro.profiles import CurrentProfile
from hydroarm.hydro.waves import Wave

__all__ = [
    "EFFECTS",
    "EFFECT_LABELS",
    "CurrentProfile",
    "Environment",
    "FluidPower",
    "HydroBreakdown",
    "Wave",
    "breakdown_and_power",
    "hydro_breakdown",
]
