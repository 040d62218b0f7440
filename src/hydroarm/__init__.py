"""hydroarm: modelling and simulation of underwater robotic manipulators.

Import stays light: numpy, pydantic and the model code only; sympy, matplotlib and numba load
when the code that needs them runs.
"""

from hydroarm import trajectory
from hydroarm.base_motion import BaseMotion, ConstantAcceleration, ConstantVelocity, FixedBase
from hydroarm.dynamics import (
    coriolis_matrix,
    forward_dynamics,
    gravity_torque,
    inverse_dynamics,
    inverse_dynamics_details,
    mass_matrix,
)
from hydroarm.errors import HydroarmError, ModelError
from hydroarm.hydro import Environment, HydroBreakdown, hydro_breakdown
from hydroarm.kinematics import com_positions, fk, jacobian, link_poses
from hydroarm.kinematics.ik import IKSolution, UnreachableError, ik
from hydroarm.model import Model, load_model

__version__ = "0.1.0"


def export_urdf(model, path) -> None:
    """Write ``model`` (a Model, built-in name or file) as URDF to ``path`` (atomically)."""
    from hydroarm.model.urdf_export import export_urdf as _export

    _export(load_model(model), path)


__all__ = [
    "BaseMotion",
    "ConstantAcceleration",
    "ConstantVelocity",
    "FixedBase",
    "coriolis_matrix",
    "forward_dynamics",
    "gravity_torque",
    "inverse_dynamics",
    "inverse_dynamics_details",
    "mass_matrix",
    "Environment",
    "HydroBreakdown",
    "HydroarmError",
    "hydro_breakdown",
    "IKSolution",
    "Model",
    "ModelError",
    "__version__",
    "com_positions",
    "export_urdf",
    "fk",
    "ik",
    "jacobian",
    "link_poses",
    "load_model",
    "trajectory",
    "UnreachableError",
]
