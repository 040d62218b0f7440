"""Hydrodynamics: the fluid environment (currents, profiles, waves, free surface), added mass,
buoyancy and strip-theory drag (data tables in data/); the torque breakdown by effect is in
hydroarm.plant.breakdown."""

from hydroarm.hydro.environment import Environment
from hydroarm.hydro.profiles import CurrentProfile
from hydroarm.hydro.waves import Wave

__all__ = [
    "CurrentProfile",
    "Environment",
    "Wave",
]
