"""The model packed for the compiled dynamics kernels: one float row per joint.

Row layout (``COL_*`` offsets), all in SI units; joint i's transform from its parent's frame
is ^{i-1}T_i(q) = (R_A, p_A) · J(q) · (R_B, p_B), with the model's base transform folded into
joint 1's A, so the kernels work in the arm's mounting frame (the frame ``model.base`` is
relative to):

    R_A (9, row-major) | p_A (3) | R_B (9) | p_B (3) | S (6, motion subspace in link coords)
    | I (36, spatial inertia about the link origin, [ω; v], row-major) | viscous | coulomb
    | epsilon | armature | mass | com (3) | joint type (0 revolute, 1 prismatic)

``I`` may be any symmetric positive-definite 6×6 (added mass enters there); ``mass`` and
``com`` are the rigid body's own, for the weight, which acts on them only.
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.arrays import motion_subspace
from hydroarm.model.model import Model

COL_RA, COL_PA, COL_RB, COL_PB, COL_S, COL_I = 0, 9, 12, 21, 24, 30
COL_VISC, COL_COUL, COL_EPS, COL_ARM, COL_MASS, COL_COM, COL_TYPE = 66, 67, 68, 69, 70, 71, 74
NCOL = 75


def pack_rows(model: Model, I_spatial: np.ndarray | None = None) -> np.ndarray:
    """The (n, NCOL) kernel array of ``model``; ``I_spatial`` (n, 6, 6) overrides the rigid
    spatial inertias (e.g. rigid + added mass)."""
    P = model.packed
    n = P.n
    rows = np.zeros((n, NCOL))
    I_all = P.I_spatial if I_spatial is None else I_spatial
    for i in range(n):
        A = P.T_base @ P.A[i] if i == 0 else P.A[i]
        B = P.B[i]
        r = rows[i]
        r[COL_RA : COL_RA + 9] = A[:3, :3].ravel()
        r[COL_PA : COL_PA + 3] = A[:3, 3]
        r[COL_RB : COL_RB + 9] = B[:3, :3].ravel()
        r[COL_PB : COL_PB + 3] = B[:3, 3]
        r[COL_S : COL_S + 6] = motion_subspace(int(P.joint_type[i]), B)
        r[COL_I : COL_I + 36] = I_all[i].ravel()
        r[COL_VISC] = P.viscous[i]
        r[COL_COUL] = P.coulomb[i]
        r[COL_EPS] = P.epsilon[i]
        r[COL_ARM] = P.armature[i]
        r[COL_MASS] = P.mass[i]
        r[COL_COM : COL_COM + 3] = P.com[i]
        r[COL_TYPE] = float(P.joint_type[i])
    rows.setflags(write=False)
    return rows


def kernel_rows(model: Model) -> np.ndarray:
    """The rigid kernel array of ``model``, built once per model."""
    return model.derived("dynamics.rows.rigid", pack_rows)
