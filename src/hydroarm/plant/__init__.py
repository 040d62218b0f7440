"""The plant: the arm in its fluid. Composes the kinematics pass, the fluid stage and the
dynamics algorithms (compiled entry points in ``compiled.py``), the public dynamics functions
(``api.py``), the prepared handle (``handle.py``), the one-buffer entry points
(``packed.py``) and the torque breakdown by effect (``breakdown.py``). It imports
hydroarm.dynamics and hydroarm.hydro; neither imports it."""

from hydroarm.plant.api import (
    InverseDynamicsDetails,
    coriolis_matrix,
    forward_dynamics,
    gravity_torque,
    inverse_dynamics,
    inverse_dynamics_details,
    joint_friction,
    mass_matrix,
)
from hydroarm.plant.breakdown import (
    EFFECT_LABELS,
    EFFECTS,
    FluidPower,
    HydroBreakdown,
    breakdown_and_power,
    hydro_breakdown,
)

__all__ = [
    "EFFECTS",
    "EFFECT_LABELS",
    "FluidPower",
    "HydroBreakdown",
    "InverseDynamicsDetails",
    "breakdown_and_power",
    "coriolis_matrix",
    "forward_dynamics",
    "gravity_torque",
    "hydro_breakdown",
    "inverse_dynamics",
    "inverse_dynamics_details",
    "joint_friction",
    "mass_matrix",
]
