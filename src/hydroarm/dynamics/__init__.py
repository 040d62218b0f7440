"""Dynamics: compiled RNEA, CRBA and ABA, the paper's Lagrange formulation, symbolic
derivation, Coriolis matrix and energy."""

from hydroarm.dynamics.api import (
    InverseDynamicsDetails,
    coriolis_matrix,
    forward_dynamics,
    gravity_torque,
    inverse_dynamics,
    inverse_dynamics_details,
    joint_friction,
    mass_matrix,
)

__all__ = [
    "InverseDynamicsDetails",
    "coriolis_matrix",
    "forward_dynamics",
    "gravity_torque",
    "inverse_dynamics",
    "inverse_dynamics_details",
    "joint_friction",
    "mass_matrix",
]
