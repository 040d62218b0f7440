"""Composite-rigid-body algorithm for the joint-space mass matrix (RBDA §6.2), compiled.

    IC_i = I_i;  IC_{i-1} += Xup_iᵀ IC_i Xup_i           (i = n … 2)
    M_ii = S_iᵀ IC_i S_i + armature_i;  F = IC_i S_i;  M_ij = M_ji = S_jᵀ (Xᵀ…F)  (j < i)

Link inertias may be any symmetric 6×6 (added mass included).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.packing import COL_ARM, COL_I, COL_S
from hydroarm.dynamics.spatial_nb import (
    force_to_parent_add,
    inertia_to_parent_add,
    joint_transform,
)
from hydroarm.jit import jit, kernel


@kernel
def crba_core(rows, q, M, IC, Rs, ps, W):
    """M (n, n) for one configuration; IC (n, 6, 6), Rs (n, 3, 3), ps (n, 3), W (3, 6, 6)
    scratch."""
    n = rows.shape[0]
    for i in range(n):
        joint_transform(rows[i], q[i], Rs[i], ps[i])
        for r in range(6):
            for k in range(6):
                IC[i, r, k] = rows[i, COL_I + 6 * r + k]
    for i in range(n - 1, 0, -1):
        inertia_to_parent_add(Rs[i], ps[i], IC[i], IC[i - 1], W[0], W[1])
    F = W[2, 0]
    G = W[2, 1]
    for i in range(n):
        row = rows[i]
        for r in range(6):
            s = 0.0
            for k in range(6):
                s += IC[i, r, k] * row[COL_S + k]
            F[r] = s
        mii = 0.0
        for k in range(6):
            mii += row[COL_S + k] * F[k]
        M[i, i] = mii + row[COL_ARM]
        for j in range(i - 1, -1, -1):
            for k in range(6):
                G[k] = 0.0
            force_to_parent_add(Rs[j + 1], ps[j + 1], F, G)
            for k in range(6):
                F[k] = G[k]
            mij = 0.0
            for k in range(6):
                mij += rows[j, COL_S + k] * F[k]
            M[i, j] = mij
            M[j, i] = mij


@jit
def crba(rows, q, M):
    """M (n, n) for one configuration (the kernel entry point)."""
    n = rows.shape[0]
    crba_core(
        rows, q, M, np.empty((n, 6, 6)), np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((3, 6, 6))
    )


@jit
def crba_batch(rows, Q, MM):
    """M (N, n, n) for a batch of configurations (N, n)."""
    N, n = Q.shape
    IC = np.empty((n, 6, 6))
    Rs = np.empty((n, 3, 3))
    ps = np.empty((n, 3))
    W = np.empty((3, 6, 6))
    for k in range(N):
        crba_core(rows, Q[k], MM[k], IC, Rs, ps, W)
