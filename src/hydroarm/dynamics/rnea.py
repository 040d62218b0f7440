"""Recursive Newton-Euler inverse dynamics (Featherstone, RBDA §5.3), compiled.

Per link i, in link coordinates, with Xup the motion transform from link i-1 (the mounting
frame for i = 1) and S_i the motion subspace:

    v_i = Xup_i v_{i-1} + S_i q̇_i
    a_i = Xup_i a_{i-1} + S_i q̈_i + v_i ×m S_i q̇_i
    f_i = I_i a_i + v_i ×* I_i v_i - f_g,i - f_ext,i
    τ_i = S_iᵀ f_i (+ armature_i q̈_i + friction_i(q̇_i)),   f_{i-1} += Xup_iᵀ f_i

The base (mounting frame) moves with spatial velocity v_0 and spatial acceleration a_0, in its
own coordinates. Weight is an explicit wrench f_g,i = [c_i × m_i g_i; m_i g_i] on the rigid
mass (never through the base acceleration), so an inertia I_i that includes added mass feels no
gravity. f_i is the wrench link i-1 exerts on link i through joint i (link-i coordinates,
about link i's origin).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.packing import (
    B_T,
    COL_ARM,
    COL_COM,
    COL_COUL,
    COL_EPS,
    COL_I,
    COL_MASS,
    COL_S,
    COL_VISC,
)
from hydroarm.dynamics.spatial_nb import (
    crf_mul_add,
    crm_mul,
    field_mode_start,
    force_to_parent_add,
    joint_transform,
    mat6_vec_add,
    motion_to_child,
    view2,
    view3,
    world_pose_step,
)
from hydroarm.hydro.field_nb import field_link_wrench
from hydroarm.hydro.packing import E_FIELD, E_ON, VACUUM
from hydroarm.hydro.wrench_nb import FL_G, FL_LEN, FL_U, FL_UD, FL_V, fluid_wrenches
from hydroarm.jit import jit, kernel

#: rows of the rnea workspace W (…, 6)
RNEA_W = 25


@kernel
def add_inertia_terms(dM, v, a, f, tmp):
    """f += dM a + v ×* (dM v): the inertia and velocity terms of an extra 6×6 inertia."""
    for r in range(6):
        s = 0.0
        t = 0.0
        for c in range(6):
            s += dM[r, c] * a[c]
            t += dM[r, c] * v[c]
        f[r] += s
        tmp[r] = t
    crf_mul_add(v, tmp, f)


@kernel
def rotate_to_child(R, x, out):
    """out = Rᵀ x for 3-vectors (a free vector from the parent's to the child's axes)."""
    for k in range(3):
        out[k] = R[0, k] * x[0] + R[1, k] * x[1] + R[2, k] * x[2]


@kernel
def record_fluid_inputs(FL, i, R, v, gi, u, ud, tmp):
    """FL[i] = link i's inputs of wrench_nb.fluid_wrenches: its twist v (6,), gravity gi (3,),
    the current u and its rate ud (3,); u and ud arrive in the parent's axes (R: child to
    parent) and leave in link i's, for the next link (tmp (3,) scratch)."""
    rotate_to_child(R, u, tmp)
    for k in range(3):
        u[k] = tmp[k]
    rotate_to_child(R, ud, tmp)
    for k in range(3):
        ud[k] = tmp[k]
        FL[i, FL_G + k] = gi[k]
        FL[i, FL_U + k] = u[k]
        FL[i, FL_UD + k] = ud[k]
    for k in range(6):
        FL[i, FL_V + k] = v[k]


@kernel
def friction_torque(row, qd):
    """Viscous + smooth Coulomb friction b q̇ + F_c tanh(q̇/ε) of one joint (N·m or N)."""
    return row[COL_VISC] * qd + row[COL_COUL] * np.tanh(qd / row[COL_EPS])


@kernel
def rnea_core(rows, q, qd, qdd, base, fext, use_fext, friction, hyd, tau, F, Rs, ps, W, FL):
    """One state: τ (n,) and the joint wrenches F (n, 6); Rs (n,3,3), ps (n,3) get the link
    transforms; ``hyd`` the packed fluid (hydro/packing.py; ENV[E_ON] = 0: none); W
    (RNEA_W, 6) and FL (n, FL_LEN) are scratch. Allocation-free."""
    n = rows.shape[0]
    v, a, vp, ap, tmp, Iv, gg = W[0], W[1], W[2], W[3], W[4], W[5], W[6]
    uu, fh = W[7], W[8]
    g, gi = gg[0:3], gg[3:6]
    u, ui, ud = uu[0:3], uu[3:6], W[9, 0:3]
    fluid = hyd[5][E_ON] != 0.0
    field = hyd[5][E_FIELD] != 0.0
    Rw, pw, dM, FW = W[10:13, 0:3], W[10:13, 3], W[13:19], W[19:25]
    if field:
        field_mode_start(base, Rw, pw)
    for k in range(6):
        vp[k] = base[k]
        ap[k] = base[6 + k]
    for k in range(3):
        g[k] = base[12 + k]
        u[k] = base[15 + k]
        ud[k] = base[18 + k]
    for i in range(n):
        row = rows[i]
        R = Rs[i]
        p = ps[i]
        joint_transform(row, q[i], R, p)
        motion_to_child(R, p, vp, v)
        motion_to_child(R, p, ap, a)
        for k in range(6):
            s = row[COL_S + k]
            v[k] += s * qd[i]
            a[k] += s * qdd[i]
        crm_mul(v, row[COL_S : COL_S + 6], tmp)
        for k in range(6):
            a[k] += tmp[k] * qd[i]
        rotate_to_child(R, g, gi)
        f = F[i]
        for k in range(6):
            f[k] = 0.0
            Iv[k] = 0.0
        mat6_vec_add(row, COL_I, a, f)
        mat6_vec_add(row, COL_I, v, Iv)
        crf_mul_add(v, Iv, f)
        m = row[COL_MASS]
        cx, cy, cz = row[COL_COM], row[COL_COM + 1], row[COL_COM + 2]
        wx, wy, wz = m * gi[0], m * gi[1], m * gi[2]
        f[0] -= cy * wz - cz * wy
        f[1] -= cz * wx - cx * wz
        f[2] -= cx * wy - cy * wx
        f[3] -= wx
        f[4] -= wy
        f[5] -= wz
        if use_fext:
            for k in range(6):
                f[k] -= fext[i, k]
        if field:
            world_pose_step(Rw, pw, R, p)
            field_link_wrench(i, v, gi, Rw, pw, base[B_T], hyd, fh, dM, FW)
            add_inertia_terms(dM, v, a, f, tmp)
            for k in range(6):
                f[k] -= fh[k]
        elif fluid:
            record_fluid_inputs(FL, i, R, v, gi, u, ud, ui)
        for k in range(6):
            vp[k] = v[k]
            ap[k] = a[k]
        for k in range(3):
            g[k] = gi[k]
    if fluid and not field:
        fluid_wrenches(n, FL, hyd, F)
    for i in range(n - 1, -1, -1):
        row = rows[i]
        f = F[i]
        t = 0.0
        for k in range(6):
            t += row[COL_S + k] * f[k]
        t += row[COL_ARM] * qdd[i]
        if friction:
            t += friction_torque(row, qd[i])
        tau[i] = t
        if i > 0:
            force_to_parent_add(Rs[i], ps[i], f, F[i - 1])


@jit
def rnea(rows, q, qd, qdd, base, fext, use_fext, friction, hyd, tau):
    """τ (n,) for one state (the kernel entry point)."""
    n = rows.shape[0]
    F = np.empty((n, 6))
    Rs = np.empty((n, 3, 3))
    ps = np.empty((n, 3))
    W = np.empty((RNEA_W, 6))
    FL = np.empty((n, FL_LEN))
    rnea_core(rows, q, qd, qdd, base, fext, use_fext, friction, hyd, tau, F, Rs, ps, W, FL)


@kernel
def rnea_workspace_size(n):
    """Length of the flat scratch buffer rnea_views carves (float64 elements)."""
    return 6 * n + 9 * n + 3 * n + 6 * RNEA_W + FL_LEN * n


@jit
def rnea_views(buf, n):
    """(F, Rs, ps, W, FL): rnea_core's scratch carved out of one flat buffer."""
    F = view2(buf, 0, n, 6)
    Rs = view3(buf, 6 * n, n, 3, 3)
    ps = view2(buf, 15 * n, n, 3)
    W = view2(buf, 18 * n, RNEA_W, 6)
    FL = view2(buf, 18 * n + 6 * RNEA_W, n, FL_LEN)
    return F, Rs, ps, W, FL


@jit
def rnea_rigid(rows, q, qd, qdd, base, fext, use_fext, friction, tau):
    """τ (n,) for one state in vacuum: the rigid-body kernel entry point (no fluid arrays to
    pass; one scratch allocation)."""
    n = rows.shape[0]
    F, Rs, ps, W, FL = rnea_views(np.empty(rnea_workspace_size(n)), n)
    LH, SH, QP, TRE, TCD, ENV, FLOW = VACUUM
    hyd = (LH, SH, QP, TRE, TCD, ENV, W[0, 0:1], FLOW)
    rnea_core(rows, q, qd, qdd, base, fext, use_fext, friction, hyd, tau, F, Rs, ps, W, FL)


@jit
def rnea_batch(rows, Q, QD, QDD, BASE, FEXT, use_fext, friction, hyd, TAU):
    """τ (N, n) for a batch of states; BASE (N, BASE_LEN); FEXT (N, n, 6)."""
    N, n = Q.shape
    F = np.empty((n, 6))
    Rs = np.empty((n, 3, 3))
    ps = np.empty((n, 3))
    W = np.empty((RNEA_W, 6))
    FL = np.empty((n, FL_LEN))
    for k in range(N):
        rnea_core(
            rows,
            Q[k],
            QD[k],
            QDD[k],
            BASE[k],
            FEXT[k],
            use_fext,
            friction,
            hyd,
            TAU[k],
            F,
            Rs,
            ps,
            W,
            FL,
        )


@jit
def rnea_details(rows, q, qd, qdd, base, fext, use_fext, friction, hyd, tau, F, Rs, ps, V, A):
    """τ, joint wrenches F (n,6), link transforms and link spatial velocities V and
    accelerations A (n, 6), link coordinates."""
    n = rows.shape[0]
    W = np.empty((RNEA_W, 6))
    FL = np.empty((n, FL_LEN))
    rnea_core(rows, q, qd, qdd, base, fext, use_fext, friction, hyd, tau, F, Rs, ps, W, FL)
    vp = base[0:6].copy()
    ap = base[6:12].copy()
    tmp = np.empty(6)
    for i in range(n):
        row = rows[i]
        motion_to_child(Rs[i], ps[i], vp, V[i])
        motion_to_child(Rs[i], ps[i], ap, A[i])
        for k in range(6):
            V[i, k] += row[COL_S + k] * qd[i]
            A[i, k] += row[COL_S + k] * qdd[i]
        crm_mul(V[i], row[COL_S : COL_S + 6], tmp)
        for k in range(6):
            A[i, k] += tmp[k] * qd[i]
            vp[k] = V[i, k]
            ap[k] = A[i, k]


@jit
def rnea_details_batch(rows, Q, QD, QDD, BASE, FEXT, use_fext, friction, hyd, TAU, F, Rs, ps, V, A):
    """rnea_details for a batch: TAU (N, n), F (N, n, 6), Rs (N, n, 3, 3), ps (N, n, 3),
    V and A (N, n, 6)."""
    for k in range(Q.shape[0]):
        rnea_details(
            rows, Q[k], QD[k], QDD[k], BASE[k], FEXT[k], use_fext, friction, hyd, TAU[k], F[k],
            Rs[k], ps[k], V[k], A[k],
        )  # fmt: skip
