"""Composite-rigid-body algorithm for the joint-space mass matrix (RBDA §6.2), compiled.

With λ(i) the parent of link i and X_i the motion transform λ(i) → i:

    IC_i = I_i [+ Iadd_i];  IC_λ(i) += X_iᵀ IC_i X_i                 (i = n-1 … 0)
    M_ii = S_iᵀ IC_i S_i + armature_i;  F = IC_i S_i;
    M_ij = M_ji = S_jᵀ F after F ← X_kᵀ F along the path k = i, λ(i), … up to j (j ancestor of i)

and M_ij = 0 when neither link is the other's ancestor. Link inertias may be any symmetric 6×6;
Iadd (the ArmData's, ``use_iadd``) is an inertia addition a force stage computed (the wetted
added mass).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.arrays import arm_data, arm_data_size, arm_links, arm_model
from hydroarm.dynamics.kinematics_nb import joint_transform
from hydroarm.dynamics.rnea import link_inertia
from hydroarm.jit import jit, kernel
from hydroarm.spatial_nb import force_to_parent_add, inertia_to_parent_add


@kernel
def crba_core(m, d, q, use_iadd, M):
    """M (n, n) for configuration q; writes d.R, d.p (the joint transforms) and d.IC; reads
    d.Iadd when ``use_iadd``. Allocation-free."""
    n = m.parent.shape[0]
    for i in range(n):
        joint_transform(m.jtype[i], m.RA[i], m.pA[i], m.RB[i], m.pB[i], q[i], d.R[i], d.p[i])
        link_inertia(m.I[i], d.Iadd[i], use_iadd, d.IC[i])
        for k in range(n):
            M[i, k] = 0.0
    for i in range(n - 1, -1, -1):
        lam = int(m.parent[i])
        if lam >= 0:
            inertia_to_parent_add(d.R[i], d.p[i], d.IC[i], d.IC[lam], d.X66, d.Y66)
    F = d.x6
    G = d.y6
    for i in range(n):
        S = m.S[i]
        IC = d.IC[i]
        for r in range(6):
            s = 0.0
            for k in range(6):
                s += IC[r, k] * S[k]
            F[r] = s
        mii = 0.0
        for k in range(6):
            mii += S[k] * F[k]
        M[i, i] = mii + m.armature[i]
        j = i
        lam = int(m.parent[j])
        while lam >= 0:
            for k in range(6):
                G[k] = 0.0
            force_to_parent_add(d.R[j], d.p[j], F, G)
            for k in range(6):
                F[k] = G[k]
            j = lam
            Sj = m.S[j]
            mij = 0.0
            for k in range(6):
                mij += Sj[k] * F[k]
            M[i, j] = mij
            M[j, i] = mij
            lam = int(m.parent[j])


@kernel
def crba_buffers(AB, WS, Q, MM):
    """crba_core for every configuration k of Q (N, n) into MM (N, n, n), on the model buffer
    AB and the workspace buffer WS (dynamics/arrays.py)."""
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    for k in range(Q.shape[0]):
        crba_core(m, d, Q[k], np.bool_(False), MM[k])  # a bool: rnea_state


@kernel
def crba_one(AB, WS, q, M):
    """crba_core for one configuration on the buffers AB and WS."""
    m = arm_model(AB)
    crba_core(m, arm_data(WS, m.parent.shape[0]), q, np.bool_(False), M)


@jit
def crba(AB, q, M):
    """M (n, n) for one configuration without fluid (AB: dynamics/arrays.py pack_arm; an
    AB packed with a constant added mass gives that mass matrix)."""
    crba_one(AB, np.empty(arm_data_size(arm_links(AB))), q, M)


@jit
def crba_batch(AB, Q, MM):
    """M (N, n, n) for a batch of configurations (N, n)."""
    crba_buffers(AB, np.empty(arm_data_size(arm_links(AB))), Q, MM)
