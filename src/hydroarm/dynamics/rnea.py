"""Recursive Newton-Euler inverse dynamics (Featherstone, RBDA §5.3), compiled.

After the forward pass (dynamics/kinematics_nb.py, with accelerations), per link i in link
coordinates, about the link origin, with λ(i) its parent and X_i the motion transform λ(i) → i:

    f_i = (I_i + Iadd_i) a_i + v_i ×* (I_i + Iadd_i) v_i - f_g,i - f_ext,i
    τ_i = S_iᵀ f_i (+ armature_i q̈_i + friction_i(q̇_i)),   f_λ(i) += X_iᵀ f_i   (i = n-1 … 0)

The base (mounting frame) moves with spatial velocity v_0 and spatial acceleration a_0, in its
own coordinates (the base row, hydroarm.base_row). Weight is an explicit wrench
f_g,i = [c_i × m_i g_i; m_i g_i] on the rigid mass (never through the base acceleration), so an
inertia that includes added mass feels no gravity. f_i is the wrench link λ(i) exerts on link i
through joint i. Iadd (``use_iadd``) and f_ext (``use_fext``) are plain inputs in the ArmData
(dynamics/arrays.py): the caller's external wrenches and whatever a force stage (the fluid,
hydro/) put there; nothing here knows what they are.
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.arrays import arm_data, arm_data_size, arm_links, arm_model
from hydroarm.dynamics.kinematics_nb import kinematics_pass
from hydroarm.jit import jit, kernel
from hydroarm.spatial_nb import crf_mul_add, force_to_parent_add


@kernel
def friction_torque(b, Fc, eps, qd_i):
    """Viscous + smooth Coulomb friction b q̇ + F_c tanh(q̇/ε) of a joint (N·m or N) at q̇_i."""
    return b * qd_i + Fc * np.tanh(qd_i / eps)


@kernel
def subtract_weight(mi, com, gi, f):
    """f -= f_g = [c × m g; m g]: a link's weight, its mass mi (kg) at its CoM com (3,) under
    gravity gi (3,), link coords. (Helpers take the arrays they read, not the ArmModel: a
    tuple argument is flattened into its members' words at every call, compile time.)"""
    cx, cy, cz = com[0], com[1], com[2]
    wx, wy, wz = mi * gi[0], mi * gi[1], mi * gi[2]
    f[0] -= cy * wz - cz * wy
    f[1] -= cz * wx - cx * wz
    f[2] -= cx * wy - cy * wx
    f[3] -= wx
    f[4] -= wy
    f[5] -= wz


@kernel
def link_inertia(I, Iadd, use_iadd, out):
    """out (6, 6) = I + Iadd, or I alone unless ``use_iadd``: a link's inertia with its
    addition (CRBA's composite and ABA's articulated inertias start from it)."""
    for r in range(6):
        for k in range(6):
            out[r, k] = I[r, k] + Iadd[r, k] if use_iadd else I[r, k]


@kernel
def inertia_products(I, Iadd, use_iadd, a, v, Ia, Iv):
    """Ia = (I [+ Iadd]) a and Iv = (I [+ Iadd]) v for 6×6 inertias and 6-vectors."""
    for r in range(6):
        s = 0.0
        t = 0.0
        for k in range(6):
            w = I[r, k] + Iadd[r, k] if use_iadd else I[r, k]
            s += w * a[k]
            t += w * v[k]
        Ia[r] = s
        Iv[r] = t


@kernel
def rnea_forces(m, d, qd, qdd, use_fext, use_iadd, friction, tau):
    """τ (n,) and d.f (the joint wrenches) for one state, after
    kinematics_pass(..., accel=True) and any force stage (module docstring). Reads d.a, d.v,
    d.g, d.R, d.p, and d.fext / d.Iadd when ``use_fext`` / ``use_iadd``; ``qd`` only for the
    friction. Allocation-free."""
    n = m.parent.shape[0]
    Iv = d.x6
    for i in range(n):
        f = d.f[i]
        v = d.v[i]
        inertia_products(m.I[i], d.Iadd[i], use_iadd, d.a[i], v, f, Iv)
        crf_mul_add(v, Iv, f)
        subtract_weight(m.mass[i], m.com[i], d.g[i], f)
        if use_fext:
            for k in range(6):
                f[k] -= d.fext[i, k]
    for i in range(n - 1, -1, -1):
        f = d.f[i]
        S = m.S[i]
        t = 0.0
        for k in range(6):
            t += S[k] * f[k]
        t += m.armature[i] * qdd[i]
        if friction:
            t += friction_torque(m.viscous[i], m.coulomb[i], m.epsilon[i], qd[i])
        tau[i] = t
        lam = int(m.parent[i])
        if lam >= 0:
            force_to_parent_add(d.R[i], d.p[i], f, d.f[lam])


@kernel
def rnea_state(m, d, q, qd, qdd, base, fext, use_fext, friction, tau):
    """τ for one rigid state: fext (n, 6) (read if ``use_fext``) copied into d.fext, the
    forward pass, rnea_forces."""
    if use_fext:
        for i in range(m.parent.shape[0]):
            for k in range(6):
                d.fext[i, k] = fext[i, k]
    # np.bool_: bool values, not constants (a constant is typed Literal[bool], one more
    # compilation of the callee per value: docs/architecture.md, one signature per kernel)
    kinematics_pass(m, d, q, qd, qdd, base, np.bool_(True))
    rnea_forces(m, d, qd, qdd, use_fext, np.bool_(False), friction, tau)


@kernel
def rnea_buffers(AB, WS, q, qd, qdd, base, fext, use_fext, friction, tau):
    """rnea_state on the model buffer AB and the workspace buffer WS (dynamics/arrays.py),
    their views built here, without reference counts."""
    m = arm_model(AB)
    rnea_state(m, arm_data(WS, m.parent.shape[0]), q, qd, qdd, base, fext, use_fext, friction, tau)


@jit
def rnea_rigid(AB, q, qd, qdd, base, fext, use_fext, friction, tau):
    """τ (n,) for one state without fluid; AB the packed arm (dynamics/arrays.py pack_arm),
    base a base row (hydroarm.base_row), fext (n, 6) external wrenches on the links (link
    coords, about the origin; read if ``use_fext``). One scratch allocation."""
    WS = np.empty(arm_data_size(arm_links(AB)))
    rnea_buffers(AB, WS, q, qd, qdd, base, fext, use_fext, friction, tau)


@kernel
def rnea_batch_buffers(AB, WS, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU):
    """rnea_state for every state k of a batch (row k of each argument)."""
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    for k in range(Q.shape[0]):
        rnea_state(m, d, Q[k], QD[k], QDD[k], BASE[k], FEXT[k], use_fext, friction, TAU[k])


@jit
def rnea_batch_rigid(AB, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU):
    """τ (N, n) for a batch of states; BASE (N, BASE_LEN), FEXT (N, n, 6)."""
    WS = np.empty(arm_data_size(arm_links(AB)))
    rnea_batch_buffers(AB, WS, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU)
