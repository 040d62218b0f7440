"""Hydrodynamics: fluid environment, added mass, buoyancy, drag (data tables in data/)."""
