"""Trapezoidal velocity profiles: linear segments with parabolic blends (LSPB), synchronised.

All joints share the blend time t_b and the duration t_f. Joint i moves Δq_i = qf_i - q0_i with

    cruise velocity  v_i = Δq_i / (t_f - t_b),   blend acceleration  a_i = v_i / t_b,

accelerating on [0, t_b], cruising on [t_b, t_f - t_b] and decelerating on [t_f - t_b, t_f]
(0 < t_b ≤ t_f/2; t_b = t_f/2 is the triangular profile, which has no cruise).
"""

from __future__ import annotations

import math

import numpy as np

from hydroarm.trajectory.base import (
    PiecewisePolynomial,
    TrajectoryError,
    as_limits,
    check_duration,
)
from hydroarm.trajectory.polynomial import _boundary

#: Default blend time as a fraction of t_f when only t_f is given (cruise velocity 1.5 Δq/t_f).
DEFAULT_BLEND_FRACTION = 1.0 / 3.0
_RTOL = 1e-9


class Trapezoid(PiecewisePolynomial):
    """LSPB trajectory: 3 quadratic pieces [0, t_b], [t_b, t_f - t_b], [t_f - t_b, t_f]
    (2 pieces when triangular). ``blend_time`` t_b (s), ``velocity`` (n,) cruise velocities
    v_i (rad/s), ``acceleration`` (n,) blend accelerations a_i (rad/s², signed)."""

    kind = "trapezoidal"

    def __init__(self, breaks, coeffs, blend_time: float, velocity, acceleration):
        super().__init__(breaks, coeffs)
        self.blend_time = float(blend_time)
        self.velocity = np.asarray(velocity, dtype=float)
        self.acceleration = np.asarray(acceleration, dtype=float)
        self.velocity.setflags(write=False)
        self.acceleration.setflags(write=False)

    @property
    def triangular(self) -> bool:
        """True when there is no constant-velocity segment (t_b = t_f/2)."""
        return self._c.shape[0] == 2


def _model_qd_max(x):
    packed = getattr(x, "packed", None)
    return x if packed is None else packed.qd_max


def _minimum_time(D, V, A) -> tuple[float, float]:
    """(t_f, t_b) of the fastest common-blend profile: D (n,) ≥ 0 distances, V, A limits."""
    Tv = float(np.max(D / V))  # cruise time t_f - t_b needed by the velocity limits
    P = float(np.max(D / A))  # (t_f - t_b)·t_b needed by the acceleration limits
    T = max(Tv, math.sqrt(P))
    tb = P / T
    return T + tb, tb


def _infeasible(D, V, A, tf: float) -> str:
    """Why no common-blend profile reaches the goal in tf, naming the joint and the limit."""
    with np.errstate(divide="ignore", invalid="ignore"):
        rv = np.where(D > 0, D / V, 0.0)
        ra = np.where(D > 0, D / A, 0.0)
    iv, ia = int(np.argmax(rv)), int(np.argmax(ra))
    tf_min, _ = _minimum_time(D, V, A)
    tail = f"; the shortest tf for these limits is {tf_min:.6g} s"
    if rv[iv] >= tf * (1.0 - _RTOL):
        return (
            f"tf = {tf:g} s is too short: joint index {iv} moves {D[iv]:.6g} rad and needs a "
            f"velocity above {D[iv] / tf:.6g} rad/s, more than qd_max[{iv}] = {V[iv]:g} rad/s"
            + tail
        )
    if 4.0 * ra[ia] > tf * tf * (1.0 + _RTOL):
        return (
            f"tf = {tf:g} s is too short: joint index {ia} moves {D[ia]:.6g} rad and needs an "
            f"acceleration of at least {4.0 * D[ia] / tf**2:.6g} rad/s², more than "
            f"qdd_max[{ia}] = {A[ia]:g} rad/s²" + tail
        )
    tb = tf - rv[iv]
    a_need = D[ia] / ((tf - tb) * tb)
    return (
        f"tf = {tf:g} s is too short: at joint index {iv}'s qd_max = {V[iv]:g} rad/s the "
        f"blends last only {tb:.6g} s, so joint index {ia} would need an acceleration of "
        f"{a_need:.6g} rad/s², more than qdd_max[{ia}] = {A[ia]:g} rad/s²" + tail
    )


def trapezoidal(q0, qf, tf=None, qd_max=None, qdd_max=None) -> Trapezoid:
    """Synchronised LSPB from q0 to qf (n,), rad; all joints start and stop together.

    - ``tf`` only: blend time t_b = t_f/3 (cruise velocity 1.5·Δq/t_f).
    - limits only (``qd_max`` rad/s, ``qdd_max`` rad/s²; scalars or (n,), inf = none;
      ``qd_max`` may be a Model): the shortest t_f of any common-blend profile within every
      joint's limits; ``qdd_max`` is then required.
    - ``tf`` and limits: t_b is the feasible blend time closest to t_f/3; TrajectoryError
      naming the joint, the velocity or acceleration it would need and the limit if none is.
    """
    q0, qf = _boundary(q0, qf)
    n = q0.size
    dq = qf - q0
    D = np.abs(dq)
    V = as_limits(_model_qd_max(qd_max), "qd_max", n, "rad/s") if qd_max is not None else None
    A = as_limits(qdd_max, "qdd_max", n, "rad/s²") if qdd_max is not None else None
    Vc = np.full(n, np.inf) if V is None else V
    Ac = np.full(n, np.inf) if A is None else A

    if tf is None:
        if V is None and A is None:
            raise TrajectoryError("trapezoidal needs tf, or qd_max and qdd_max to find tf")
        if not np.any(D > 0.0):
            raise TrajectoryError(
                "q0 == qf for every joint: there is no motion to time; give tf for a "
                "stationary trajectory"
            )
        if not np.any(np.isfinite(Ac[D > 0.0])):
            raise TrajectoryError(
                "without tf, trapezoidal needs a finite qdd_max for a moving joint "
                "(with only velocity limits the minimum time needs infinite acceleration)"
            )
        T, tb = _minimum_time(D, Vc, Ac)
    else:
        T = check_duration(tf)
        tb = T * DEFAULT_BLEND_FRACTION
        if V is not None or A is not None:
            Tv = float(np.max(D / Vc))
            P = float(np.max(D / Ac))
            disc = T * T - 4.0 * P
            if Tv >= T * (1.0 - _RTOL) or disc < -(T * T) * _RTOL:
                raise TrajectoryError(_infeasible(D, Vc, Ac, T))
            tb_lo = 2.0 * P / (T + math.sqrt(max(disc, 0.0)))
            tb_hi = min(0.5 * T, T - Tv)
            if tb_lo > tb_hi * (1.0 + _RTOL):
                raise TrajectoryError(_infeasible(D, Vc, Ac, T))
            tb = min(max(tb, tb_lo), tb_hi)
            if tb <= 0.0:
                raise TrajectoryError(_infeasible(D, Vc, Ac, T))
    return _lspb(q0, qf, T, tb)


def _lspb(q0: np.ndarray, qf: np.ndarray, tf: float, tb: float) -> Trapezoid:
    """The common-blend LSPB with duration tf and blend time tb (0 < tb ≤ tf/2)."""
    triangular = tf - 2.0 * tb <= 1e-12 * tf
    if triangular:
        tb = 0.5 * tf
    v = (qf - q0) / (tf - tb)
    a = v / tb
    zero = np.zeros_like(q0)
    accel = np.stack([q0, zero, 0.5 * a], axis=1)
    decel = np.stack([qf - 0.5 * v * tb, v, -0.5 * a], axis=1)
    if triangular:
        breaks = [0.0, tb, tf]
        c = np.stack([accel, decel])
    else:
        cruise = np.stack([q0 + 0.5 * v * tb, v, zero], axis=1)
        breaks = [0.0, tb, tf - tb, tf]
        c = np.stack([accel, cruise, decel])
    return Trapezoid(breaks, c, tb, v, a)
