"""Exact velocity/acceleration peaks of piecewise polynomials and uniform time scaling.

Stretching time by k (t → k·t) keeps the path and divides velocities by k and accelerations
by k²: the coefficients become c_j / k^j and the breaks k·breaks.
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from hydroarm.errors import ReynoldsRangeWarning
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


# ---------------------------------------------------------------------------- effort limits
#: Samples of the path per trajectory (plus its break points) at which the torque is checked.
EFFORT_SAMPLES = 400
#: The largest stretch looked for; beyond it the motion is taken as unreachable.
MAX_EFFORT_STRETCH = 1.0e4
_EFFORT_RTOL = 1e-9


def _path_samples(traj: PiecewisePolynomial, samples: int) -> np.ndarray:
    """Path times u in [0, duration]: ``samples`` evenly spaced and every break point."""
    u = np.linspace(0.0, traj.duration, max(int(samples), 2))
    return np.unique(np.concatenate([u, traj.breaks]))


def required_torque(
    traj: PiecewisePolynomial,
    model,
    s: float,
    env=None,
    base=None,
    samples: int = EFFORT_SAMPLES,
    friction: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """(t (T,) s, τ (T, n)): the inverse dynamics of ``model`` (its joint friction with
    ``friction``) in ``env`` on ``base`` along ``traj`` stretched in time by ``s``, at the
    times t = s·u of the path samples u (every break point and ``samples`` evenly spaced):
    q(u), q̇(u)/s, q̈(u)/s², the environment and the base at t."""
    from hydroarm.plant.api import inverse_dynamics

    u = _path_samples(_check_traj(traj), samples)
    q, qd, qdd = traj.sample(u)
    t = s * u
    tau = inverse_dynamics(
        model, q, qd / s, qdd / (s * s), env=env, base=base, t=t, friction=friction
    )
    return t, tau


def effort_scale_factor(
    traj: PiecewisePolynomial,
    model,
    env=None,
    base=None,
    samples: int = EFFORT_SAMPLES,
    friction: bool = True,
) -> float:
    """The smallest uniform stretch s ≥ 1 with |τ_required(t; s)| ≤ the model's effort limits
    (``packed.tau_max``; inf = none) at every path sample (``required_torque``).

    Stretching divides q̇ by s and q̈ by s², so the inertial, Coriolis, drag and friction terms
    shrink while the weight, the buoyancy and the current's drag on the arm at rest do not: s
    is found by doubling from 1 until the samples are within the limits, then bisection to a
    relative 1e-9 (the returned s is within them; a step below it is not). TrajectoryError when
    no s up to MAX_EFFORT_STRETCH is: naming the joint whose static torque alone exceeds its
    limit, or saying how far short the largest stretch falls.
    """
    traj = _check_traj(traj)
    limit = np.asarray(model.packed.tau_max, dtype=float)

    def excess(s: float) -> np.ndarray:
        """max over the samples of |τ_i| / limit_i per joint (n,); the trial motions' notes
        (a Reynolds number beyond a C_d correlation's range at a rejected speed) are not the
        run's, so they are not shown."""
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ReynoldsRangeWarning)
            tau = required_torque(traj, model, s, env, base, samples, friction)[1]
        return np.max(np.abs(tau) / limit, axis=0)

    if not np.any(np.isfinite(limit)) or np.all(excess(1.0) <= 1.0):
        return 1.0
    lo, hi = 1.0, 2.0
    while np.any(excess(hi) > 1.0):
        lo, hi = hi, 2.0 * hi
        if hi > MAX_EFFORT_STRETCH:
            raise TrajectoryError(_unreachable(traj, model, env, base, samples, friction, limit))
    while hi - lo > _EFFORT_RTOL * hi:
        mid = 0.5 * (lo + hi)
        if np.any(excess(mid) > 1.0):
            lo = mid
        else:
            hi = mid
    return hi


def _unreachable(traj, model, env, base, samples, friction, limit) -> str:
    """Why no stretch up to MAX_EFFORT_STRETCH brings ``traj`` within the effort limits."""
    from hydroarm.plant.api import inverse_dynamics

    u = _path_samples(traj, samples)
    q = traj.sample(u).q
    zero = np.zeros_like(q)
    t = MAX_EFFORT_STRETCH * u
    static = inverse_dynamics(model, q, zero, zero, env=env, base=base, t=t, friction=friction)
    ratio = np.abs(static) / limit
    k, i = np.unravel_index(int(np.argmax(ratio)), ratio.shape)
    j = model.joints[i]
    unit = "N" if j.type == "prismatic" else "N·m"
    if ratio[k, i] > 1.0:
        return (
            f"joint {j.name!r}: its static torque alone (weight, buoyancy and the current, at "
            f"rest) is {static[k, i]:.4g} {unit} at q = {q[k, i]:.4g} (path time {u[k]:.4g} s), "
            f"beyond its effort limit {limit[i]:.4g} {unit}: no time scaling brings the motion "
            "within the effort limits"
        )
    return (
        f"the motion needs a time stretch beyond ×{MAX_EFFORT_STRETCH:g} to stay within the "
        f"effort limits (joint {j.name!r} comes closest to its limit at rest, "
        f"{abs(static[k, i]):.4g} of {limit[i]:.4g} {unit})"
    )


def scale_to_effort(
    traj: PiecewisePolynomial,
    model,
    env=None,
    base=None,
    samples: int = EFFORT_SAMPLES,
    friction: bool = True,
) -> PiecewisePolynomial:
    """The same path stretched in time by ``effort_scale_factor`` (the smallest s ≥ 1 whose
    required torque, fluid included, is within the model's effort limits at the samples):
    ``traj`` itself when s = 1, else a ScaledTrajectory."""
    s = effort_scale_factor(traj, model, env, base, samples, friction)
    if s <= 1.0 + _RTOL:
        return traj
    return ScaledTrajectory(traj, s)
