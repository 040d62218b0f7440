"""6-D spatial algebra and rigid transforms (pure functions, no model).

Conventions (docs/conventions.md): spatial vectors are angular-first, ``[ω; v]``
(Featherstone). A homogeneous transform ``T`` (4×4) maps coordinates in the child frame to
coordinates in the parent frame: ``p_parent = R @ p_child + p``. Roll-pitch-yaw angles follow
URDF: ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


def skew(v: ArrayLike) -> Array:
    """The 3×3 cross-product matrix ``[v]×`` with ``skew(v) @ w == cross(v, w)``."""
    x, y, z = np.asarray(v, dtype=float)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def rot_x(angle: float) -> Array:
    """Rotation matrix about x by ``angle`` rad."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> Array:
    """Rotation matrix about y by ``angle`` rad."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> Array:
    """Rotation matrix about z by ``angle`` rad."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_axis(axis: ArrayLike, angle: float) -> Array:
    """Rotation by ``angle`` rad about the unit vector ``axis`` (Rodrigues)."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    K = skew(k)
    return np.eye(3) + np.sin(angle) * K + (1.0 - np.cos(angle)) * (K @ K)


def rpy_to_matrix(rpy: ArrayLike) -> Array:
    """URDF roll-pitch-yaw (rad) to a rotation matrix ``Rz(y) Ry(p) Rx(r)``."""
    r, p, y = np.asarray(rpy, dtype=float)
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def matrix_to_rpy(R: ArrayLike) -> Array:
    """Rotation matrix to URDF roll-pitch-yaw (rad); at pitch = ±90° roll is set to 0."""
    R = np.asarray(R, dtype=float)
    sp = -R[2, 0]
    if abs(sp) >= 1.0 - 1e-12:
        pitch = np.copysign(np.pi / 2.0, sp)
        roll = 0.0
        yaw = np.arctan2(-R[0, 1], R[1, 1])
    else:
        pitch = np.arcsin(np.clip(sp, -1.0, 1.0))
        roll = np.arctan2(R[2, 1], R[2, 2])
        yaw = np.arctan2(R[1, 0], R[0, 0])
    return np.array([roll, pitch, yaw])


def transform(R: ArrayLike | None = None, p: ArrayLike | None = None) -> Array:
    """Homogeneous 4×4 transform from a rotation ``R`` (default I) and a translation ``p``."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    if p is not None:
        T[:3, 3] = p
    return T


def transform_xyz_rpy(xyz: ArrayLike, rpy: ArrayLike) -> Array:
    """Homogeneous transform of a URDF ``<origin xyz rpy>``."""
    return transform(rpy_to_matrix(rpy), xyz)


def trans_x(a: float) -> Array:
    """Pure translation by ``a`` m along x."""
    return transform(p=(a, 0.0, 0.0))


def trans_z(d: float) -> Array:
    """Pure translation by ``d`` m along z."""
    return transform(p=(0.0, 0.0, d))


def hrot_x(angle: float) -> Array:
    """Homogeneous rotation about x."""
    return transform(rot_x(angle))


def hrot_z(angle: float) -> Array:
    """Homogeneous rotation about z."""
    return transform(rot_z(angle))


def inv_transform(T: ArrayLike) -> Array:
    """Inverse of a rigid homogeneous transform."""
    T = np.asarray(T, dtype=float)
    R = T[:3, :3]
    out = np.eye(4)
    out[:3, :3] = R.T
    out[:3, 3] = -R.T @ T[:3, 3]
    return out


def align_z_to(axis: ArrayLike) -> Array:
    """A rotation whose third column is the unit vector ``axis`` (maps z onto ``axis``)."""
    a = np.asarray(axis, dtype=float)
    a = a / np.linalg.norm(a)
    z = np.array([0.0, 0.0, 1.0])
    c = float(z @ a)
    if c > 1.0 - 1e-15:
        return np.eye(3)
    if c < -1.0 + 1e-15:
        return rot_x(np.pi)
    k = np.cross(z, a)
    return rot_axis(k, np.arctan2(np.linalg.norm(k), c))


def spatial_inertia(mass: float, com: ArrayLike, inertia_com: ArrayLike) -> Array:
    """6×6 spatial inertia about the frame origin, ``[ω; v]`` order.

    ``com`` is the centre of mass (m) and ``inertia_com`` the 3×3 inertia tensor about it
    (kg·m², ordinary tensor convention), both in the frame's axes.
    """
    c = skew(com)
    out = np.zeros((6, 6))
    out[:3, :3] = np.asarray(inertia_com, dtype=float) + mass * (c @ c.T)
    out[:3, 3:] = mass * c
    out[3:, :3] = mass * c.T
    out[3:, 3:] = mass * np.eye(3)
    return out


def shift_inertia(mass: float, com: ArrayLike, inertia_com: ArrayLike, T: ArrayLike):
    """Express a body's (mass, CoM, inertia about CoM) in a parent frame via transform ``T``.

    Returns ``(com_parent, inertia_com_parent)``; the mass is unchanged.
    """
    T = np.asarray(T, dtype=float)
    R = T[:3, :3]
    return R @ np.asarray(com, dtype=float) + T[:3, 3], R @ np.asarray(inertia_com) @ R.T


def combine_inertias(bodies) -> tuple[float, Array, Array]:
    """Sum rigid bodies given as (mass, com, inertia_com) in one frame.

    Returns the total ``(mass, com, inertia about the combined CoM)``. A total mass of zero gives
    the origin as CoM and the sum of the inertias.
    """
    m_tot = 0.0
    first = np.zeros(3)
    for m, c, _ in bodies:
        m_tot += m
        first += m * np.asarray(c, dtype=float)
    com = first / m_tot if m_tot > 0.0 else np.zeros(3)
    inertia = np.zeros((3, 3))
    for m, c, Ic in bodies:
        d = np.asarray(c, dtype=float) - com
        inertia += np.asarray(Ic, dtype=float) + m * (float(d @ d) * np.eye(3) - np.outer(d, d))
    return m_tot, com, inertia
