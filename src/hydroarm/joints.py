"""Joint models (Featherstone's ``jcalc``, RBDA §4.4): per joint type, everything the rest of
hydroarm needs to know of it, in one place.

For a joint of type ``jtype`` between a parent frame P (the joint's frame before it moves) and
a child frame C:

``NQ[jtype]``, ``NV[jtype]``
    the sizes of its configuration q and of its velocity v.
``joint_motion(jtype, q)``
    J(q) (4, 4), the child frame in the parent frame; ``joint_motions`` the same for a batch of
    1-DOF joints.
``motion_subspace(jtype)``
    S (6, nv), [ω; v] in the child frame: the child's twist relative to the parent is S v.
``integrate(jtype, q, v)``, ``difference(jtype, q0, q1)``
    q ⊕ v, the configuration reached from q by moving with the velocity v for unit time (for a
    free joint along the geodesic of SE(3): J(q ⊕ v) = J(q) · exp(v̂)), and its inverse,
    q0 ⊕ difference(q0, q1) = q1. For v·dt pass v times dt.

Types (their codes are what the packed models and the compiled kernels store):

============  ==  ==  ==============================================================
REVOLUTE       1   1  rotation by q (rad) about the z axis of P
PRISMATIC      1   1  translation by q (m) along the z axis of P
FIXED          0   0  J = I (a rigid attachment)
FREE           7   6  q = [x, y, z, qw, qx, qy, qz]: C's origin in P (m) and the unit
                      quaternion of C's orientation (P ← C, scalar first); v = [ω; v] C's
                      twist in C's coordinates, angular first (docs/conventions.md)
============  ==  ==  ==============================================================

A new joint type is a code here, its sizes, and one branch in each of the functions below (and
the compiled twin of ``joint_motion``, dynamics/kinematics_nb.py ``joint_transform``, for the
1-DOF types the kernels walk). Pure NumPy: importing this module imports no Numba.
"""

from __future__ import annotations

import math

import numpy as np

from hydroarm.errors import InputError

REVOLUTE, PRISMATIC, FIXED, FREE = 0, 1, 2, 3
#: the types' names, by code (model files and URDF use the first two)
NAMES = ("revolute", "prismatic", "fixed", "free")
#: configuration and velocity sizes, by code
NQ = (1, 1, 0, 7)
NV = (1, 1, 0, 6)

_S = {
    REVOLUTE: np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]]),
    PRISMATIC: np.array([[0.0], [0.0], [0.0], [0.0], [0.0], [1.0]]),
    FIXED: np.zeros((6, 0)),
    FREE: np.eye(6),
}
for _s in _S.values():
    _s.setflags(write=False)


def _check(jtype: int) -> int:
    if jtype not in (REVOLUTE, PRISMATIC, FIXED, FREE):
        raise InputError(f"joint type code {jtype!r} is not one of {dict(enumerate(NAMES))}")
    return int(jtype)


def motion_subspace(jtype: int) -> np.ndarray:
    """S (6, nv) of a joint of type ``jtype`` in its child frame, [ω; v] rows (read-only)."""
    return _S[_check(jtype)]


def joint_motions(jtype: np.ndarray, q: np.ndarray) -> np.ndarray:
    """J(q) (N, n, 4, 4) for a batch q (N, n) of n 1-DOF joints of types ``jtype`` (n,):
    rotations about z (REVOLUTE) or translations along z (PRISMATIC)."""
    N, n = q.shape
    Jq = np.zeros((N, n, 4, 4))
    Jq[..., 3, 3] = 1.0
    prism = np.asarray(jtype) == PRISMATIC
    c = np.where(prism, 1.0, np.cos(q))
    s = np.where(prism, 0.0, np.sin(q))
    Jq[..., 0, 0] = c
    Jq[..., 0, 1] = -s
    Jq[..., 1, 0] = s
    Jq[..., 1, 1] = c
    Jq[..., 2, 2] = 1.0
    Jq[..., 2, 3] = np.where(prism, q, 0.0)
    return Jq


def joint_motion(jtype: int, q) -> np.ndarray:
    """J(q) (4, 4) of one joint, its configuration ``q`` (NQ[jtype],)."""
    jtype = _check(jtype)
    q = np.asarray(q, dtype=float).reshape(NQ[jtype])
    if jtype in (REVOLUTE, PRISMATIC):
        return joint_motions(np.array([jtype]), q[None])[0, 0]
    T = np.eye(4)
    if jtype == FREE:
        T[:3, :3] = quat_to_matrix(q[3:7])
        T[:3, 3] = q[:3]
    return T


def integrate(jtype: int, q, v) -> np.ndarray:
    """q ⊕ v (NQ[jtype],) for a joint's configuration ``q`` and velocity ``v`` (NV[jtype],) times
    the time step (module docstring); a free joint's quaternion comes out unit."""
    jtype = _check(jtype)
    q = np.asarray(q, dtype=float).reshape(NQ[jtype])
    v = np.asarray(v, dtype=float).reshape(NV[jtype])
    if jtype != FREE:
        return q + v
    w, u = v[:3], v[3:]
    quat = q[3:7]
    R = quat_to_matrix(quat)
    out = np.empty(7)
    out[:3] = q[:3] + R @ (_left_jacobian(w) @ u)
    dq = np.empty(4)
    theta = math.sqrt(float(w @ w))
    dq[0] = math.cos(0.5 * theta)
    dq[1:] = w * (0.5 if theta < 1e-8 else math.sin(0.5 * theta) / theta)
    r = quat_multiply(quat, dq)
    out[3:] = r / math.sqrt(float(r @ r))
    return out


def difference(jtype: int, q0, q1) -> np.ndarray:
    """v (NV[jtype],) with integrate(jtype, q0, v) = q1: for a free joint the twist (in q0's
    child frame) of the shortest screw motion from q0 to q1."""
    jtype = _check(jtype)
    q0 = np.asarray(q0, dtype=float).reshape(NQ[jtype])
    q1 = np.asarray(q1, dtype=float).reshape(NQ[jtype])
    if jtype != FREE:
        return q1 - q0
    a = q0[3:7] / math.sqrt(float(q0[3:7] @ q0[3:7]))
    b = q1[3:7] / math.sqrt(float(q1[3:7] @ q1[3:7]))
    rel = quat_multiply(np.array([a[0], -a[1], -a[2], -a[3]]), b)  # a* ⊗ b
    if rel[0] < 0.0:
        rel = -rel  # the shorter way round
    s = math.sqrt(float(rel[1:] @ rel[1:]))
    theta = 2.0 * math.atan2(s, rel[0])
    w = rel[1:] * (2.0 if s < 1e-12 else theta / s)
    d = quat_to_matrix(a).T @ (q1[:3] - q0[:3])
    return np.concatenate([w, np.linalg.solve(_left_jacobian(w), d)])


def _left_jacobian(w: np.ndarray) -> np.ndarray:
    """V(ω) (3, 3) = Σ ω̂ᵏ/(k+1)!: the translation of exp([ω; u]^) is V(ω) u."""
    theta2 = float(w @ w)
    W = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if theta2 < 1e-16:
        return np.eye(3) + 0.5 * W + W @ W / 6.0
    theta = math.sqrt(theta2)
    a = (1.0 - math.cos(theta)) / theta2
    b = (theta - math.sin(theta)) / (theta2 * theta)
    return np.eye(3) + a * W + b * (W @ W)


def quat_to_matrix(quat) -> np.ndarray:
    """The rotation (3, 3) of a quaternion [w, x, y, z] (normalised first)."""
    w, x, y, z = np.asarray(quat, dtype=float) / math.sqrt(float(np.dot(quat, quat)))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def quat_multiply(a, b) -> np.ndarray:
    """The Hamilton product a ⊗ b of quaternions [w, x, y, z] (the rotation a, then b in a's
    frame: R(a ⊗ b) = R(a) R(b))."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ]
    )


__all__ = [
    "FIXED",
    "FREE",
    "NAMES",
    "NQ",
    "NV",
    "PRISMATIC",
    "REVOLUTE",
    "difference",
    "integrate",
    "joint_motion",
    "joint_motions",
    "motion_subspace",
    "quat_multiply",
    "quat_to_matrix",
]
