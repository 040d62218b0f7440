"""Articulated-body algorithm for forward dynamics (RBDA §7.3), compiled.

    pass 1: v_i, c_i = v_i ×m S_i q̇_i, IA_i = I_i, pA_i = v_i ×* I_i v_i - f_g,i - f_ext,i
    pass 2: U_i = IA_i S_i, d_i = S_iᵀ U_i + armature_i, u_i = τ_i - friction_i - S_iᵀ pA_i,
            IA_{i-1} += Xᵀ (IA_i - U_i U_iᵀ/d_i) X,  pA_{i-1} += Xᵀ (pA_i + Ia c_i + U_i u_i/d_i)
    pass 3: a'_i = X a_{i-1} + c_i,  q̈_i = (u_i - U_iᵀ a'_i)/d_i,  a_i = a'_i + S_i q̈_i

with the base's spatial acceleration a_0 and weight as explicit link wrenches (see rnea).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.packing import COL_ARM, COL_COM, COL_I, COL_MASS, COL_S
from hydroarm.dynamics.rnea import friction_torque
from hydroarm.dynamics.spatial_nb import (
    crf_mul_add,
    crm_mul,
    force_to_parent_add,
    inertia_to_parent_add,
    jit,
    joint_transform,
    mat6_vec_add,
    motion_to_child,
)


@jit
def aba_core(rows, q, qd, tau, base, fext, use_fext, friction, qdd, Rs, ps, V, C, IA, pA, U):
    """q̈ (n,) for one state; the other arrays are scratch of shapes (n,3,3), (n,3), (n,6),
    (n,6), (n,6,6), (n,6), (n,6)."""
    n = rows.shape[0]
    vp = base[0:6].copy()
    g = base[12:15].copy()
    gi = np.empty(3)
    Iv = np.empty(6)
    d = np.empty(n)
    u = np.empty(n)
    for i in range(n):
        row = rows[i]
        joint_transform(row, q[i], Rs[i], ps[i])
        R = Rs[i]
        motion_to_child(R, ps[i], vp, V[i])
        for k in range(6):
            V[i, k] += row[COL_S + k] * qd[i]
        crm_mul(V[i], row[COL_S : COL_S + 6], C[i])
        for k in range(6):
            C[i, k] *= qd[i]
        for r in range(6):
            for k in range(6):
                IA[i, r, k] = row[COL_I + 6 * r + k]
            Iv[r] = 0.0
            pA[i, r] = 0.0
        mat6_vec_add(row, COL_I, V[i], Iv)
        crf_mul_add(V[i], Iv, pA[i])
        for k in range(3):
            gi[k] = R[0, k] * g[0] + R[1, k] * g[1] + R[2, k] * g[2]
        m = row[COL_MASS]
        cx, cy, cz = row[COL_COM], row[COL_COM + 1], row[COL_COM + 2]
        wx, wy, wz = m * gi[0], m * gi[1], m * gi[2]
        pA[i, 0] -= cy * wz - cz * wy
        pA[i, 1] -= cz * wx - cx * wz
        pA[i, 2] -= cx * wy - cy * wx
        pA[i, 3] -= wx
        pA[i, 4] -= wy
        pA[i, 5] -= wz
        if use_fext:
            for k in range(6):
                pA[i, k] -= fext[i, k]
        for k in range(6):
            vp[k] = V[i, k]
        for k in range(3):
            g[k] = gi[k]
    Ia = np.empty((6, 6))
    pa = np.empty(6)
    for i in range(n - 1, -1, -1):
        row = rows[i]
        for r in range(6):
            s = 0.0
            for k in range(6):
                s += IA[i, r, k] * row[COL_S + k]
            U[i, r] = s
        di = row[COL_ARM]
        sp = 0.0
        for k in range(6):
            di += row[COL_S + k] * U[i, k]
            sp += row[COL_S + k] * pA[i, k]
        ui = tau[i] - sp
        if friction:
            ui -= friction_torque(row, qd[i])
        d[i] = di
        u[i] = ui
        if i > 0:
            for r in range(6):
                for k in range(6):
                    Ia[r, k] = IA[i, r, k] - U[i, r] * U[i, k] / di
            for r in range(6):
                s = pA[i, r] + U[i, r] * ui / di
                for k in range(6):
                    s += Ia[r, k] * C[i, k]
                pa[r] = s
            inertia_to_parent_add(Rs[i], ps[i], Ia, IA[i - 1])
            force_to_parent_add(Rs[i], ps[i], pa, pA[i - 1])
    ap = base[6:12].copy()
    a = np.empty(6)
    for i in range(n):
        row = rows[i]
        motion_to_child(Rs[i], ps[i], ap, a)
        for k in range(6):
            a[k] += C[i, k]
        ua = 0.0
        for k in range(6):
            ua += U[i, k] * a[k]
        qddi = (u[i] - ua) / d[i]
        qdd[i] = qddi
        for k in range(6):
            ap[k] = a[k] + row[COL_S + k] * qddi


@jit
def aba(rows, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ (n,) for one state (the kernel entry point)."""
    n = rows.shape[0]
    aba_core(
        rows,
        q,
        qd,
        tau,
        base,
        fext,
        use_fext,
        friction,
        qdd,
        np.empty((n, 3, 3)),
        np.empty((n, 3)),
        np.empty((n, 6)),
        np.empty((n, 6)),
        np.empty((n, 6, 6)),
        np.empty((n, 6)),
        np.empty((n, 6)),
    )


@jit
def aba_batch(rows, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD):
    """q̈ (N, n) for a batch of states."""
    N, n = Q.shape
    Rs = np.empty((n, 3, 3))
    ps = np.empty((n, 3))
    V = np.empty((n, 6))
    C = np.empty((n, 6))
    IA = np.empty((n, 6, 6))
    pA = np.empty((n, 6))
    U = np.empty((n, 6))
    for k in range(N):
        aba_core(
            rows,
            Q[k],
            QD[k],
            TAU[k],
            BASE[k],
            FEXT[k],
            use_fext,
            friction,
            QDD[k],
            Rs,
            ps,
            V,
            C,
            IA,
            pA,
            U,
        )
