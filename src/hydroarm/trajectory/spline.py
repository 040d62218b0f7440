"""Trajectories through via points q_0 … q_m at times t_0 < … < t_m.

- ``"spline"``: the clamped cubic spline, C2, with end velocities qd0 and qdf.
- ``"quintic"``: one quintic per segment, C2. The velocity at an interior via point j is the
  mean of the adjacent segment slopes s = Δq/Δt, or 0 where the slope changes sign (or is 0)
  so the path does not overshoot a turning point; every via-point acceleration is 0.

The times are shifted to start at 0: sample at ``t - traj.t0``.
"""

from __future__ import annotations

import numpy as np

from hydroarm.trajectory.base import PiecewisePolynomial, TrajectoryError, as_joint_vector
from hydroarm.trajectory.polynomial import quintic

METHODS = ("spline", "quintic")


class ViaPoints(PiecewisePolynomial):
    """A trajectory through via points: ``points`` (m+1, n), ``times`` (m+1,) as given (s),
    ``t0`` = times[0] (s; breaks = times - t0), ``method`` "spline" or "quintic"."""

    def __init__(self, breaks, coeffs, points, times, method: str):
        super().__init__(breaks, coeffs)
        self.points = np.array(points, dtype=float)
        self.times = np.array(times, dtype=float)
        self.points.setflags(write=False)
        self.times.setflags(write=False)
        self.t0 = float(self.times[0])
        self.method = method
        self.kind = "cubic spline" if method == "spline" else "quintic via points"


def _points_times(points, times) -> tuple[np.ndarray, np.ndarray]:
    try:
        P = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryError(f"points must be numbers, got {points!r}") from None
    if P.ndim == 1:
        P = P[:, None]
    if P.ndim != 2:
        raise TrajectoryError(f"points must be (m+1, n) (one row per via point), got {P.shape}")
    if P.shape[0] < 2:
        raise TrajectoryError(f"points needs at least 2 via points, got {P.shape[0]}")
    if P.shape[1] < 1:
        raise TrajectoryError("points has no joints")
    if not np.all(np.isfinite(P)):
        row = int(np.argmax(~np.all(np.isfinite(P), axis=1)))
        raise TrajectoryError(f"points must be finite, got {P[row].tolist()} at row {row}")
    t = as_joint_vector(times, "times")
    if t.size != P.shape[0]:
        raise TrajectoryError(f"times has {t.size} entries but points has {P.shape[0]} rows")
    dt = np.diff(t)
    if np.any(dt <= 0.0):
        j = int(np.argmax(dt <= 0.0))
        raise TrajectoryError(
            f"times must increase strictly, but times[{j + 1}] = {t[j + 1]:g} s "
            f"follows times[{j}] = {t[j]:g} s"
        )
    return P, t


def _end_velocity(v, name: str, n: int) -> np.ndarray:
    vv = as_joint_vector(v, name)
    if vv.size == 1 and n > 1:
        vv = np.full(n, vv[0])
    if vv.size != n:
        raise TrajectoryError(f"{name} has {vv.size} entries, expected {n}")
    return vv


def via_point_velocities(points: np.ndarray, h: np.ndarray, qd0, qdf) -> np.ndarray:
    """Via-point velocities (m+1, n) of the "quintic" method; ``h`` (m,) segment durations."""
    s = np.diff(points, axis=0) / h[:, None]  # (m, n) segment slopes
    v = np.empty_like(points)
    v[0], v[-1] = qd0, qdf
    same_sign = s[:-1] * s[1:] > 0.0
    v[1:-1] = np.where(same_sign, 0.5 * (s[:-1] + s[1:]), 0.0)
    return v


def via_points(points, times, method: str = "spline", qd0=0.0, qdf=0.0) -> ViaPoints:
    """Trajectory through ``points`` (m+1, n) rad (a 1-D array: one joint) at ``times``
    (m+1,) s, strictly increasing from any t_0 (shifted to 0, kept as ``.t0``).

    ``method`` "spline" (clamped cubic spline, coefficients (m, n, 4)) or "quintic"
    (quintic blends, (m, n, 6)); ``qd0``/``qdf`` end velocities (rad/s, scalar or (n,)).
    """
    if method not in METHODS:
        raise TrajectoryError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    P, t = _points_times(points, times)
    n = P.shape[1]
    v0 = _end_velocity(qd0, "qd0", n)
    vf = _end_velocity(qdf, "qdf", n)
    breaks = t - t[0]
    h = np.diff(breaks)
    if method == "spline":
        from scipy.interpolate import CubicSpline

        cs = CubicSpline(breaks, P, axis=0, bc_type=((1, v0), (1, vf)))
        # scipy: c[k, j, i] highest order first; ours: (pieces, joints, order) lowest first.
        c = np.transpose(cs.c[::-1], (1, 2, 0))
    else:
        v = via_point_velocities(P, h, v0, vf)
        c = np.stack(
            [quintic(P[j], P[j + 1], h[j], v[j], v[j + 1]).coefficients for j in range(h.size)]
        )
    return ViaPoints(breaks, c, P, t, method)
