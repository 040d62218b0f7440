"""Articulated-body algorithm for forward dynamics (RBDA §7.3), compiled.

    pass 1: v_i, c_i = v_i ×m S_i q̇_i, IA_i = I_i, pA_i = v_i ×* I_i v_i - f_g,i - f_ext,i
    pass 2: U_i = IA_i S_i, d_i = S_iᵀ U_i + armature_i, u_i = τ_i - friction_i - S_iᵀ pA_i,
            IA_{i-1} += Xᵀ (IA_i - U_i U_iᵀ/d_i) X,  pA_{i-1} += Xᵀ (pA_i + Ia c_i + U_i u_i/d_i)
    pass 3: a'_i = X a_{i-1} + c_i,  q̈_i = (u_i - U_iᵀ a'_i)/d_i,  a_i = a'_i + S_i q̈_i

with the base's spatial acceleration a_0 and weight as explicit link wrenches (see rnea).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.packing import B_T, COL_ARM, COL_COM, COL_I, COL_MASS, COL_S
from hydroarm.dynamics.rnea import friction_torque, record_fluid_inputs, rotate_to_child
from hydroarm.dynamics.spatial_nb import (
    crf_mul_add,
    crm_mul,
    field_mode_start,
    force_to_parent_add,
    inertia_to_parent_add,
    joint_transform,
    mat6_vec_add,
    motion_to_child,
    view2,
    view3,
    world_pose_step,
)
from hydroarm.hydro.field_nb import field_link_wrench
from hydroarm.hydro.packing import E_FIELD, E_ON, VACUUM
from hydroarm.hydro.wrench_nb import FL_LEN, fluid_wrenches
from hydroarm.jit import jit, kernel

#: rows of the aba scratch W (…, 6)
ABA_W = 24


@kernel
def aba_core(rows, q, qd, tau, base, fext, use_fext, friction, hyd, qdd, ws):
    """q̈ (n,) for one state; ``hyd`` the packed fluid (see rnea); ``ws`` the scratch tuple of
    aba_views: Rs (n,3,3), ps (n,3), V, C (n,6), IA (n,6,6), pA, U (n,6), W (ABA_W, 6),
    W6 (3, 6, 6), du (n, 2), FL (n, FL_LEN). Allocation-free."""
    Rs, ps, V, C, IA, pA, U, W, W6, du, FL = ws
    n = rows.shape[0]
    vp, gg, Iv, pa, ap, a = W[0], W[1], W[2], W[3], W[4], W[5]
    uu, fh = W[6], W[7]
    g, gi = gg[0:3], gg[3:6]
    u, tmp, ud = uu[0:3], uu[3:6], W[8, 0:3]
    fluid = hyd[5][E_ON] != 0.0
    field = hyd[5][E_FIELD] != 0.0
    Rw, pw, dM, FW = W[9:12, 0:3], W[9:12, 3], W[12:18], W[18:24]
    if field:
        field_mode_start(base, Rw, pw)
    Ia = W6[0]
    for k in range(6):
        vp[k] = base[k]
    for k in range(3):
        g[k] = base[12 + k]
        u[k] = base[15 + k]
        ud[k] = base[18 + k]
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
        rotate_to_child(R, g, gi)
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
        if field:
            world_pose_step(Rw, pw, R, ps[i])
            field_link_wrench(i, V[i], gi, Rw, pw, base[B_T], hyd, fh, dM, FW)
            for r in range(6):
                for k in range(6):
                    IA[i, r, k] += dM[r, k]
                fh[r] = -fh[r]
            # pA += v ×* (dM v) − f_h  (no acceleration term: that is in IA)
            for r in range(6):
                s = 0.0
                for k in range(6):
                    s += dM[r, k] * V[i, k]
                Iv[r] = s
            crf_mul_add(V[i], Iv, pA[i])
            for k in range(6):
                pA[i, k] += fh[k]
        elif fluid:
            record_fluid_inputs(FL, i, R, V[i], gi, u, ud, tmp)
        for k in range(6):
            vp[k] = V[i, k]
        for k in range(3):
            g[k] = gi[k]
    if fluid and not field:
        fluid_wrenches(n, FL, hyd, pA)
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
        du[i, 0] = di
        du[i, 1] = ui
        if i > 0:
            for r in range(6):
                for k in range(6):
                    Ia[r, k] = IA[i, r, k] - U[i, r] * U[i, k] / di
            for r in range(6):
                s = pA[i, r] + U[i, r] * ui / di
                for k in range(6):
                    s += Ia[r, k] * C[i, k]
                pa[r] = s
            inertia_to_parent_add(Rs[i], ps[i], Ia, IA[i - 1], W6[1], W6[2])
            force_to_parent_add(Rs[i], ps[i], pa, pA[i - 1])
    for k in range(6):
        ap[k] = base[6 + k]
    for i in range(n):
        row = rows[i]
        motion_to_child(Rs[i], ps[i], ap, a)
        for k in range(6):
            a[k] += C[i, k]
        ua = 0.0
        for k in range(6):
            ua += U[i, k] * a[k]
        qddi = (du[i, 1] - ua) / du[i, 0]
        qdd[i] = qddi
        for k in range(6):
            ap[k] = a[k] + row[COL_S + k] * qddi


@kernel
def aba_workspace_size(n):
    """Length of the flat scratch buffer aba_views carves (float64 elements)."""
    return 9 * n + 3 * n + 6 * n * 2 + 36 * n + 6 * n * 2 + 6 * ABA_W + 108 + 2 * n + FL_LEN * n


@jit
def aba_views(buf, n):
    """The scratch arrays of aba_core, carved out of one flat buffer of aba_workspace_size(n)."""
    o = 0
    Rs = view3(buf, o, n, 3, 3)
    o += 9 * n
    ps = view2(buf, o, n, 3)
    o += 3 * n
    V = view2(buf, o, n, 6)
    o += 6 * n
    C = view2(buf, o, n, 6)
    o += 6 * n
    IA = view3(buf, o, n, 6, 6)
    o += 36 * n
    pA = view2(buf, o, n, 6)
    o += 6 * n
    U = view2(buf, o, n, 6)
    o += 6 * n
    W = view2(buf, o, ABA_W, 6)
    o += 6 * ABA_W
    W6 = view3(buf, o, 3, 6, 6)
    o += 108
    du = view2(buf, o, n, 2)
    o += 2 * n
    FL = view2(buf, o, n, FL_LEN)
    return Rs, ps, V, C, IA, pA, U, W, W6, du, FL


@jit
def aba_workspace(n):
    """The scratch arrays of aba_core, carved out of one allocation."""
    return aba_views(np.empty(aba_workspace_size(n)), n)


@jit
def aba(rows, q, qd, tau, base, fext, use_fext, friction, hyd, qdd):
    """q̈ (n,) for one state (the kernel entry point)."""
    ws = aba_workspace(rows.shape[0])
    aba_core(rows, q, qd, tau, base, fext, use_fext, friction, hyd, qdd, ws)


@jit
def aba_rigid(rows, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ (n,) for one state in vacuum: the rigid-body kernel entry point (no fluid arrays)."""
    ws = aba_workspace(rows.shape[0])
    LH, SH, QP, TRE, TCD, ENV, FLOW = VACUUM
    hyd = (LH, SH, QP, TRE, TCD, ENV, ws[9][0, 0:1], FLOW)  # REMAX: never written in vacuum
    aba_core(rows, q, qd, tau, base, fext, use_fext, friction, hyd, qdd, ws)


@jit
def aba_batch(rows, Q, QD, TAU, BASE, FEXT, use_fext, friction, hyd, QDD):
    """q̈ (N, n) for a batch of states."""
    ws = aba_workspace(Q.shape[1])
    for k in range(Q.shape[0]):
        aba_core(rows, Q[k], QD[k], TAU[k], BASE[k], FEXT[k], use_fext, friction, hyd, QDD[k], ws)
