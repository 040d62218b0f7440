"""Geometric Jacobian of a point fixed on a link, in the base frame."""

from __future__ import annotations

import numpy as np

from hydroarm.joints import motion_subspace
from hydroarm.kinematics.fk import chain_frames
from hydroarm.model.model import Model
from hydroarm.validation import InputError, as_configuration


def point_jacobians(
    model: Model, q: np.ndarray, link: int, points: np.ndarray, F: np.ndarray | None = None
) -> np.ndarray:
    """Jacobians (N, 6, n), rows [ω; v], of points (N, 3) in base coordinates on ``link``.

    ``q`` is a batch (N, n); joints after ``link`` have zero columns. ``F`` are the joint
    frames of ``q`` if the caller has them already (fk.chain_frames).
    """
    if F is None:
        F, _ = chain_frames(model, q)
    N, n = q.shape
    Jac = np.zeros((N, 6, n))
    for j in model.ancestors(link):
        # the joint's S ([ω; v], joint frame; hydroarm.joints) in the base frame, at the points
        s = motion_subspace(int(model.packed.joint_type[j]))[:, 0]
        R = F[:, j, :3, :3]
        w = R @ s[:3]
        Jac[:, :3, j] = w
        Jac[:, 3:, j] = R @ s[3:] + np.cross(w, points - F[:, j, :3, 3])
    return Jac


def jacobian(model: Model, q, link: int | str = -1, point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Geometric Jacobian (6, n), rows [ω; v], of a point fixed on a link, in the base frame.

    ``point`` is in the link's frame (m). Batch q (N, n) gives (N, 6, n). ``link`` is an index
    (default the last link) or a name.
    """
    qb, single = as_configuration(model, q)
    i = model.link_index(link)
    p = np.asarray(point, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InputError(f"point must be 3 finite numbers (m, link frame), got {point!r}")
    F, T = chain_frames(model, qb)
    pw = T[:, i, :3, :3] @ p + T[:, i, :3, 3]
    Jac = point_jacobians(model, qb, i, pw, F)
    return Jac[0] if single else Jac


def jacobian_dot_qd(model: Model, q, qd, link: int | str = -1, point=(0.0, 0.0, 0.0)):
    """J̇(q, q̇)·q̇ (6,), rows [α; a]: the angular and classical linear acceleration of a point
    fixed on a link when q̈ = 0, base frame. So ``a_point = J q̈ + J̇ q̇``.

    Computed exactly by the spatial recursion A_k = A_{k-1} + (V_{k-1} ×) S_k q̇_k (world
    coordinates; S_k is fixed in link k-1). Batches (N, n) give (N, 6).
    """
    qb, single = as_configuration(model, q)
    qdb, single_d = as_configuration(model, qd, "qd")
    if single != single_d or qb.shape != qdb.shape:
        raise InputError(f"q {np.shape(q)} and qd {np.shape(qd)} must have the same shape")
    i = model.link_index(link)
    p = np.asarray(point, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InputError(f"point must be 3 finite numbers (m, link frame), got {point!r}")
    F, T = chain_frames(model, qb)
    N = qb.shape[0]
    w = np.zeros((N, 3))  # spatial velocity V = [w; v0] (v0: velocity of the world origin)
    v0 = np.zeros((N, 3))
    alpha = np.zeros((N, 3))  # spatial acceleration A = [alpha; a0]
    a0 = np.zeros((N, 3))
    for k in model.ancestors(i):  # root first: V_{k-1} is k's parent's
        # the joint's S (hydroarm.joints) in the base frame, about the base origin
        s = motion_subspace(int(model.packed.joint_type[k]))[:, 0]
        R = F[:, k, :3, :3]
        s_w = R @ s[:3]
        s_v = R @ s[3:] + np.cross(F[:, k, :3, 3], s_w)
        qdk = qdb[:, k : k + 1]
        # crm(V) S = [w × s_w; w × s_v + v0 × s_w]
        alpha += np.cross(w, s_w) * qdk
        a0 += (np.cross(w, s_v) + np.cross(v0, s_w)) * qdk
        w = w + s_w * qdk
        v0 = v0 + s_v * qdk
    pw = np.einsum("kij,j->ki", T[:, i, :3, :3], p) + T[:, i, :3, 3]
    pdot = v0 + np.cross(w, pw)
    acc = a0 + np.cross(alpha, pw) + np.cross(w, pdot)
    out = np.concatenate([alpha, acc], axis=1)
    return out[0] if single else out
