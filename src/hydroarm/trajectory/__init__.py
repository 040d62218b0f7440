"""Joint trajectories: cubic (the paper's eq. 2-5), quintic, trapezoidal (LSPB), via points,
Cartesian straight lines; each samples q, q̇, q̈ at any array of times."""

from hydroarm.trajectory.base import PiecewisePolynomial, Sample, TrajectoryError
from hydroarm.trajectory.cartesian import CartesianLine, cartesian_line
from hydroarm.trajectory.polynomial import Cubic, Quintic, cubic, quintic
from hydroarm.trajectory.scaling import (
    ScaledTrajectory,
    effort_scale_factor,
    peak_acceleration,
    peak_velocity,
    peaks,
    required_torque,
    scale_to_effort,
    scale_to_limits,
    time_scale_factor,
)
from hydroarm.trajectory.spline import ViaPoints, via_points
from hydroarm.trajectory.trapezoid import Trapezoid, trapezoidal

__all__ = [
    "CartesianLine",
    "cartesian_line",
    "Cubic",
    "PiecewisePolynomial",
    "Quintic",
    "Sample",
    "ScaledTrajectory",
    "TrajectoryError",
    "Trapezoid",
    "ViaPoints",
    "cubic",
    "effort_scale_factor",
    "peak_acceleration",
    "peak_velocity",
    "peaks",
    "quintic",
    "required_torque",
    "scale_to_effort",
    "scale_to_limits",
    "time_scale_factor",
    "trapezoidal",
    "via_points",
]
