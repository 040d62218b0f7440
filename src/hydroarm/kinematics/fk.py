"""Forward kinematics: poses of every link frame, joint frame, centre of mass and the tool.

Poses are in the arm's base frame: the frame in which the model's ``base`` transform places
DH frame 0 (with the default identity base, DH frame 0 itself). One configuration q (n,) gives
(n, 4, 4); a batch (N, n) gives (N, n, 4, 4).
"""

from __future__ import annotations

import numpy as np

from hydroarm.joints import joint_motions
from hydroarm.model.model import Model
from hydroarm.validation import as_configuration


def chain_frames(model: Model, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(joint frames, link frames) of a validated batch ``q`` (N, n): each (N, n, 4, 4), in the
    arm's base frame; joint frame i is ``T_{i-1} · A_i · J(q_i)``, link frame i that times
    ``B_i``. No checks: validate ``q`` first (validation.as_configuration)."""
    P = model.packed
    N, n = q.shape
    Jq = joint_motions(P.joint_type, q)
    F = np.empty((N, n, 4, 4))
    T = np.empty((N, n, 4, 4))
    base = np.broadcast_to(P.T_base, (N, 4, 4))
    for i in range(n):
        lam = int(P.parent[i])  # parents come before their children
        prev = base if lam < 0 else T[:, lam]
        F[:, i] = prev @ P.A[i] @ Jq[:, i]
        T[:, i] = F[:, i] @ P.B[i]
        prev = T[:, i]
    return F, T


def link_poses(model: Model, q) -> np.ndarray:
    """Pose of each link frame in the base frame: (n, 4, 4), or (N, n, 4, 4) for a batch."""
    qb, single = as_configuration(model, q)
    T = chain_frames(model, qb)[1]
    return T[0] if single else T


def joint_frames(model: Model, q) -> np.ndarray:
    """Frame of each joint (its z-axis is the joint axis, its origin on the axis), base frame.

    Joint i's frame is ``T_{i-1} · A_i · J(q_i)``: (n, 4, 4) or (N, n, 4, 4).
    """
    qb, single = as_configuration(model, q)
    F = chain_frames(model, qb)[0]
    return F[0] if single else F


def com_positions(model: Model, q) -> np.ndarray:
    """Centre of mass of each link (payload merged into the last), base frame (m).

    (n, 3), or (N, n, 3) for a batch.
    """
    qb, single = as_configuration(model, q)
    T = chain_frames(model, qb)[1]
    c = np.einsum("knij,nj->kni", T[..., :3, :3], model.packed.com) + T[..., :3, 3]
    return c[0] if single else c


def fk(model: Model, q) -> np.ndarray:
    """Tool pose in the base frame: (4, 4), or (N, 4, 4) for a batch (N, n)."""
    qb, single = as_configuration(model, q)
    T = chain_frames(model, qb)[1][:, model.tool_index] @ model.packed.T_tool
    return T[0] if single else T
