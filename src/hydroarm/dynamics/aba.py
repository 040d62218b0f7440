"""Articulated-body algorithm for forward dynamics (RBDA §7.3), compiled.

After the forward pass (dynamics/kinematics_nb.py: v_i, c_i = v_i ×m S_i q̇_i, g_i), with λ(i)
the parent of link i and X_i the motion transform λ(i) → i:

    pass 1: IA_i = I_i [+ Iadd_i],  pA_i = v_i ×* IA_i v_i - f_g,i - f_ext,i
    pass 2 (i = n-1 … 0): U_i = IA_i S_i, D_i = S_iᵀ U_i + armature_i,
            u_i = τ_i - friction_i - S_iᵀ pA_i,  Ia = IA_i - U_i U_iᵀ/D_i,
            IA_λ(i) += X_iᵀ Ia X_i,  pA_λ(i) += X_iᵀ (pA_i + Ia c_i + U_i u_i/D_i)
    pass 3 (i = 0 … n-1): a'_i = X_i a_λ(i) + c_i,  q̈_i = (u_i - U_iᵀ a'_i)/D_i,
            a_i = a'_i + S_i q̈_i

with the base's spatial acceleration a_0 (the base row) as a_λ for the roots, and weight and
the external wrenches as explicit link wrenches (see rnea). Iadd and f_ext come from the
ArmData, as in rnea.
"""

from __future__ import annotations

import numpy as np

from hydroarm.base_row import B_A0, B_SPATIAL_LEN
from hydroarm.dynamics.arrays import arm_data, arm_data_size, arm_links, arm_model
from hydroarm.dynamics.kinematics_nb import kinematics_pass
from hydroarm.dynamics.rnea import friction_torque, link_inertia, subtract_weight
from hydroarm.jit import jit, kernel
from hydroarm.spatial_nb import (
    crf_mul_add,
    force_to_parent_add,
    inertia_to_parent_add,
    motion_to_child,
)


@kernel
def aba_passes(m, d, qd, tau, base, use_fext, use_iadd, friction, qdd):
    """q̈ (n,) for one state, after kinematics_pass(..., accel=False) and any force stage:
    passes 1-3 (module docstring). Writes d.IA, d.pA, d.U, d.D, d.u and d.a (the link
    accelerations); reads d.fext / d.Iadd when ``use_fext`` / ``use_iadd``. Allocation-free."""
    n = m.parent.shape[0]
    Iv = d.x6
    for i in range(n):
        IA = d.IA[i]
        pA = d.pA[i]
        v = d.v[i]
        link_inertia(m.I[i], d.Iadd[i], use_iadd, IA)
        for r in range(6):
            s = 0.0
            for k in range(6):
                s += IA[r, k] * v[k]
            Iv[r] = s
            pA[r] = 0.0
        crf_mul_add(v, Iv, pA)
        subtract_weight(m.mass[i], m.com[i], d.g[i], pA)
        if use_fext:
            for k in range(6):
                pA[k] -= d.fext[i, k]
    Ia = d.X66
    pa = d.y6
    for i in range(n - 1, -1, -1):
        S = m.S[i]
        IA = d.IA[i]
        pA = d.pA[i]
        U = d.U[i]
        for r in range(6):
            s = 0.0
            for k in range(6):
                s += IA[r, k] * S[k]
            U[r] = s
        di = m.armature[i]
        sp = 0.0
        for k in range(6):
            di += S[k] * U[k]
            sp += S[k] * pA[k]
        ui = tau[i] - sp
        if friction:
            ui -= friction_torque(m.viscous[i], m.coulomb[i], m.epsilon[i], qd[i])
        d.D[i] = di
        d.u[i] = ui
        lam = int(m.parent[i])
        if lam >= 0:
            c = d.c[i]
            for r in range(6):
                for k in range(6):
                    Ia[r, k] = IA[r, k] - U[r] * U[k] / di
            for r in range(6):
                s = pA[r] + U[r] * ui / di
                for k in range(6):
                    s += Ia[r, k] * c[k]
                pa[r] = s
            inertia_to_parent_add(d.R[i], d.p[i], Ia, d.IA[lam], d.Y66, d.Z66)
            force_to_parent_add(d.R[i], d.p[i], pa, d.pA[lam])
    for i in range(n):
        a = d.a[i]
        lam = int(m.parent[i])
        if lam < 0:
            motion_to_child(d.R[i], d.p[i], base[B_A0 : B_A0 + B_SPATIAL_LEN], a)
        else:
            motion_to_child(d.R[i], d.p[i], d.a[lam], a)
        c = d.c[i]
        U = d.U[i]
        for k in range(6):
            a[k] += c[k]
        ua = 0.0
        for k in range(6):
            ua += U[k] * a[k]
        qddi = (d.u[i] - ua) / d.D[i]
        qdd[i] = qddi
        S = m.S[i]
        for k in range(6):
            a[k] += S[k] * qddi


@kernel
def aba_state(m, d, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ for one rigid state: fext (n, 6) (read if ``use_fext``) copied into d.fext, the
    forward pass without accelerations, aba_passes."""
    if use_fext:
        for i in range(m.parent.shape[0]):
            for k in range(6):
                d.fext[i, k] = fext[i, k]
    kinematics_pass(m, d, q, qd, qd, base, np.bool_(False))  # bool values: rnea_state
    aba_passes(m, d, qd, tau, base, use_fext, np.bool_(False), friction, qdd)


@kernel
def aba_buffers(AB, WS, q, qd, tau, base, fext, use_fext, friction, qdd):
    """aba_state on the model buffer AB and the workspace buffer WS (dynamics/arrays.py)."""
    m = arm_model(AB)
    aba_state(m, arm_data(WS, m.parent.shape[0]), q, qd, tau, base, fext, use_fext, friction, qdd)


@jit
def aba_rigid(AB, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ (n,) for one state without fluid (AB: dynamics/arrays.py pack_arm; base a base row;
    fext (n, 6), read if ``use_fext``). One scratch allocation."""
    WS = np.empty(arm_data_size(arm_links(AB)))
    aba_buffers(AB, WS, q, qd, tau, base, fext, use_fext, friction, qdd)


@kernel
def aba_batch_buffers(AB, WS, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD):
    """aba_state for every state k of a batch (row k of each argument)."""
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    for k in range(Q.shape[0]):
        aba_state(m, d, Q[k], QD[k], TAU[k], BASE[k], FEXT[k], use_fext, friction, QDD[k])


@jit
def aba_batch_rigid(AB, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD):
    """q̈ (N, n) for a batch of states; BASE (N, BASE_LEN), FEXT (N, n, 6)."""
    WS = np.empty(arm_data_size(arm_links(AB)))
    aba_batch_buffers(AB, WS, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD)
