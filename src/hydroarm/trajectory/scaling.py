"""Exact velocity/acceleration peaks of piecewise polynomials and uniform time scaling.

Stretching time by k (t → k·t) keeps the path and divides velocities by k and accelerations
by k²: the coefficients become c_j / k^j and the breaks k·breaks.
"""

from __future__ import annotations

import math

import numpy as np

from hydroarm.trajectory.base import PiecewisePolynomial, TrajectoryError, as_limits

_RTOL = 1e-12


def derivative_coefficients(c: np.ndarray, order: int = 1) -> np.ndarray:
    """Coefficients (m, n, k-order) of the order-th derivative of (m, n, k), lowest first."""
    k = c.shape[-1]
    if order >= k:
        return np.zeros(c.shape[:-1] + (1,))
    j = np.arange(order, k, dtype=float)
    factor = np.ones_like(j)
    for r in range(order):
        factor *= j - r
    return c[..., order:] * factor


def _peak_abs(c: np.ndarray, breaks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(max |p|, time of the max) per joint over all pieces: (n,) each, for c (m, n, k).

    Candidates are the piece end points and the real parts of the roots of p' clipped into
    [0, h_j]; every candidate lies in the piece, so the result is never above the true peak.
    """
    m, n, k = c.shape
    h = np.diff(breaks)
    peak, when = np.zeros(n), np.zeros(n)
    dc = derivative_coefficients(c) if k > 2 else None
    for j in range(m):
        for i in range(n):
            cands = [0.0, h[j]]
            if dc is not None:
                d = np.trim_zeros(dc[j, i], "b")
                if d.size >= 2:
                    cands.extend(np.clip(np.polynomial.polynomial.polyroots(d).real, 0, h[j]))
            tau = np.array(cands)
            vals = np.abs(np.polynomial.polynomial.polyval(tau, c[j, i]))
            best = int(np.argmax(vals))
            if vals[best] > peak[i]:
                peak[i], when[i] = vals[best], breaks[j] + tau[best]
    return peak, when


def peaks(traj: PiecewisePolynomial, order: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """Exact max |dᵒq/dtᵒ| of every joint and the time it is reached: ((n,), (n,) s)."""
    c = _check_traj(traj).piece_coefficients
    return _peak_abs(derivative_coefficients(c, order), traj.breaks)


def _check_traj(traj) -> PiecewisePolynomial:
    if not isinstance(traj, PiecewisePolynomial):
        raise TrajectoryError(f"traj must be a PiecewisePolynomial, got {type(traj).__name__}")
    return traj


def peak_velocity(traj: PiecewisePolynomial) -> np.ndarray:
    """Exact max |q̇| of every joint over the trajectory, (n,) rad/s."""
    return peaks(traj, 1)[0]


def peak_acceleration(traj: PiecewisePolynomial) -> np.ndarray:
    """Exact max |q̈| of every joint over the trajectory, (n,) rad/s²."""
    return peaks(traj, 2)[0]


class ScaledTrajectory(PiecewisePolynomial):
    """``source`` stretched uniformly in time: q(t) = source.q(t / factor).

    ``factor`` is this scaling's k; ``time_scale`` the total stretch from the unscaled
    trajectory (``source.time_scale · factor``).
    """

    def __init__(self, source: PiecewisePolynomial, factor: float):
        k = float(factor)
        powers = np.arange(source.piece_coefficients.shape[2])
        super().__init__(k * source.breaks, source.piece_coefficients / k**powers)
        self.source = source
        self.factor = k
        self.time_scale = source.time_scale * k
        self.kind = f"{source.kind}, time-scaled ×{k:.6g}"


def time_scale_factor(traj: PiecewisePolynomial, qd_max=None, qdd_max=None) -> float:
    """Smallest k ≥ 1 with peak |q̇|/k ≤ qd_max and peak |q̈|/k² ≤ qdd_max for every joint."""
    traj = _check_traj(traj)
    n = traj.n
    k = 1.0
    if qd_max is not None:
        packed = getattr(qd_max, "packed", None)
        V = as_limits(qd_max if packed is None else packed.qd_max, "qd_max", n, "rad/s")
        k = max(k, float(np.max(peak_velocity(traj) / V)))
    if qdd_max is not None:
        A = as_limits(qdd_max, "qdd_max", n, "rad/s²")
        k = max(k, math.sqrt(float(np.max(peak_acceleration(traj) / A))))
    return k


def scale_to_limits(traj: PiecewisePolynomial, qd_max, qdd_max=None) -> PiecewisePolynomial:
    """The same path stretched in time by the smallest k ≥ 1 that keeps every joint within
    ``qd_max`` (rad/s; scalar, (n,), inf = none, or a Model: its ``packed.qd_max``) and
    ``qdd_max`` (rad/s², optional).

    Returns ``traj`` itself when it is already within the limits (k = 1), else a
    ScaledTrajectory; either reports the total stretch as ``.time_scale``.
    """
    k = time_scale_factor(traj, qd_max, qdd_max)
    if k <= 1.0 + _RTOL:
        return traj
    return ScaledTrajectory(traj, k)
