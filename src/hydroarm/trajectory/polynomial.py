"""Point-to-point polynomials: cubic (the paper's eq. 2-5) and quintic."""

from __future__ import annotations

import numpy as np

from hydroarm.trajectory.base import (
    PiecewisePolynomial,
    TrajectoryError,
    as_joint_vector,
    check_duration,
)


def _boundary(q0, qf, *others):
    a = as_joint_vector(q0, "q0")
    b = as_joint_vector(qf, "qf")
    if a.size != b.size:
        raise TrajectoryError(f"q0 has {a.size} joints but qf has {b.size}")
    out = [a, b]
    for name, v in others:
        vv = as_joint_vector(v, name)
        if vv.size == 1 and a.size > 1:
            vv = np.full(a.size, vv[0])
        if vv.size != a.size:
            raise TrajectoryError(f"{name} has {vv.size} entries, expected {a.size}")
        out.append(vv)
    return out


class Cubic(PiecewisePolynomial):
    """θ(t) = a0 + a1 t + a2 t² + a3 t³ through (q0, qd0) at 0 and (qf, qdf) at tf."""

    kind = "cubic"


class Quintic(PiecewisePolynomial):
    """Quintic through position, velocity and acceleration at both ends."""

    kind = "quintic"


def cubic(q0, qf, tf, qd0=0.0, qdf=0.0) -> Cubic:
    """Cubic from q0 to qf in tf seconds with end velocities qd0, qdf (default 0).

    With zero end velocities these are the paper's eq. (5): a0 = θ0, a1 = 0,
    a2 = 3(θf-θ0)/tf², a3 = -2(θf-θ0)/tf³. ``.coefficients`` is (n, 4), lowest order first.
    """
    T = check_duration(tf)
    q0, qf, v0, vf = _boundary(q0, qf, ("qd0", qd0), ("qdf", qdf))
    dq = qf - q0
    a2 = (3.0 * dq - (2.0 * v0 + vf) * T) / T**2
    a3 = (-2.0 * dq + (v0 + vf) * T) / T**3
    c = np.stack([q0, v0, a2, a3], axis=1)
    return Cubic([0.0, T], c[None])


def quintic(q0, qf, tf, qd0=0.0, qdf=0.0, qdd0=0.0, qddf=0.0) -> Quintic:
    """Quintic from q0 to qf in tf seconds with end velocities and accelerations.

    ``.coefficients`` is (n, 6), lowest order first.
    """
    T = check_duration(tf)
    q0, qf, v0, vf, a0, af = _boundary(
        q0, qf, ("qd0", qd0), ("qdf", qdf), ("qdd0", qdd0), ("qddf", qddf)
    )
    h = qf - q0
    c3 = (20 * h - (8 * vf + 12 * v0) * T - (3 * a0 - af) * T**2) / (2 * T**3)
    c4 = (-30 * h + (14 * vf + 16 * v0) * T + (3 * a0 - 2 * af) * T**2) / (2 * T**4)
    c5 = (12 * h - 6 * (vf + v0) * T + (af - a0) * T**2) / (2 * T**5)
    c = np.stack([q0, v0, a0 / 2.0, c3, c4, c5], axis=1)
    return Quintic([0.0, T], c[None])
