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
from hydroarm.dynamics.handle import Dynamics

__all__ = [
    "Dynamics",
    "InverseDynamicsDetails",
    "coriolis_matrix",
    "forward_dynamics",
    "gravity_torque",
    "inverse_dynamics",
    "inverse_dynamics_details",
    "joint_friction",
    "mass_matrix",
]
