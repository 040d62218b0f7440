"""The forward pass every algorithm starts from (compiled, allocation-free): the joint
transforms and, per link in link coordinates (RBDA §5.3, with λ(i) the parent of link i and X_i
the motion transform from λ(i) to i),

    v_i = X_i v_λ(i) + S_i q̇_i
    c_i = v_i ×m S_i q̇_i
    g_i = R_iᵀ g_λ(i)
    a_i = X_i a_λ(i) + S_i q̈_i + c_i              (only when asked: ``accel``)

with the mounting frame's v0, a0 and gravity from the base row (hydroarm.base_row) as λ = −1.
Reads an ArmModel, writes the ArmData fields R, p, v, c, g (and a); see dynamics/arrays.py.
"""

from __future__ import annotations

import numpy as np

from hydroarm.base_row import B_A0, B_G, B_SPATIAL_LEN, B_V0, B_VEC_LEN
from hydroarm.jit import kernel
from hydroarm.joints import PRISMATIC
from hydroarm.spatial_nb import crm_mul, motion_to_child, rotate_to_child


@kernel
def joint_transform(jtype, RA, pA, RB, pB, q_i, R, p):
    """(R, p) of ^{λ(i)}T_i(q_i) = (RA, pA) · J(q_i) · (RB, pB), link i's fields of the
    ArmModel (jtype a hydroarm.joints code, float-coded; RA, RB (3, 3), pA, pB (3,)): J of a
    1-DOF joint, the compiled twin of joints.joint_motion (tests/test_joints.py): a translation
    by q_i along z (PRISMATIC), else a rotation by q_i about z (REVOLUTE)."""
    if jtype == PRISMATIC:
        c, s, dz = 1.0, 0.0, q_i
    else:
        c, s, dz = np.cos(q_i), np.sin(q_i), 0.0
    # M = RA · Rz(q), one row at a time; then R = M · RB, p = pA + M · (pB + dz e_z)
    for r in range(3):
        a0 = RA[r, 0]
        a1 = RA[r, 1]
        m0 = a0 * c + a1 * s
        m1 = -a0 * s + a1 * c
        m2 = RA[r, 2]
        for k in range(3):
            R[r, k] = m0 * RB[0, k] + m1 * RB[1, k] + m2 * RB[2, k]
        p[r] = pA[r] + m0 * pB[0] + m1 * pB[1] + m2 * (pB[2] + dz)


@kernel
def kinematics_pass(m, d, q, qd, qdd, base, accel):
    """The forward pass (module docstring) for one state, parents first: d.R, d.p, d.v, d.c,
    d.g of every link and, if ``accel``, d.a (``qdd`` is not read otherwise)."""
    n = m.parent.shape[0]
    for i in range(n):
        R = d.R[i]
        p = d.p[i]
        joint_transform(m.jtype[i], m.RA[i], m.pA[i], m.RB[i], m.pB[i], q[i], R, p)
        lam = int(m.parent[i])
        v = d.v[i]
        if lam < 0:
            motion_to_child(R, p, base[B_V0 : B_V0 + B_SPATIAL_LEN], v)
            rotate_to_child(R, base[B_G : B_G + B_VEC_LEN], d.g[i])
            if accel:
                motion_to_child(R, p, base[B_A0 : B_A0 + B_SPATIAL_LEN], d.a[i])
        else:
            motion_to_child(R, p, d.v[lam], v)
            rotate_to_child(R, d.g[lam], d.g[i])
            if accel:
                motion_to_child(R, p, d.a[lam], d.a[i])
        S = m.S[i]
        for k in range(6):
            v[k] += S[k] * qd[i]
        c = d.c[i]
        crm_mul(v, S, c)
        for k in range(6):
            c[k] *= qd[i]
        if accel:
            a = d.a[i]
            for k in range(6):
                a[k] += S[k] * qdd[i]
                a[k] += c[k]
