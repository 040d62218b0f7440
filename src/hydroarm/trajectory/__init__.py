"""Joint trajectories: cubic (the paper's eq. 2-5), quintic, trapezoidal (LSPB), via points,
Cartesian straight lines; each samples q, q̇, q̈ at any array of times."""

from hydroarm.trajectory.base import PiecewisePolynomial, Sample, TrajectoryError
from hydroarm.trajectory.polynomial import Cubic, Quintic, cubic, quintic

__all__ = [
    "Cubic",
    "PiecewisePolynomial",
    "Quintic",
    "Sample",
    "TrajectoryError",
    "cubic",
    "quintic",
]
