"""The compiled plant: the kinematics pass, then the fluid stage, then the algorithm.

For one state, in the ArmData ``d`` of the ArmModel ``m`` (dynamics/arrays.py):

    inverse (RNEA):  kinematics_pass(accel=True) → fluid_stage → rnea_forces
    forward (ABA):   kinematics_pass(accel=False) → fluid_stage → aba_passes
    mass matrix:     joint transforms → fluid_inertia → crba_core

The stage (hydro/stage_nb.py) adds the fluid's external wrench to d.fext (after the
caller's own wrenches) and, when the added mass varies with the state (a free surface), writes
the wetted added mass into d.Iadd and says so; otherwise the constant added mass is in the arm's
inertias (the arm buffer AB packed with I_extra = M_A, plant/api.py ``arm_buffer``). The
algorithms know nothing of water.

Entry points (``jit``) take the arm buffer AB, the fluid buffer FB (hydro/fluid_arrays.py
``pack_fluid``; it holds the stage's scratch and REMAX, so one FB per thread) and the states;
each allocates one flat workspace WS and hands the buffers to a ``kernel`` (``*_buffers``) that
builds the named tuples once (m = arm_model(AB), fl = fluid_model(FB), d = arm_data(WS, n):
inlined views, no reference counts) and loops over the samples with that one workspace. The
per-state kernels (``inverse_state``, ``forward_state``) serve the handle, the one-buffer
entries (plant/packed.py) and the stepping loop (sim/loop_nb.py).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.aba import aba_passes
from hydroarm.dynamics.arrays import arm_data, arm_data_size, arm_links, arm_model
from hydroarm.dynamics.crba import crba_core
from hydroarm.dynamics.kinematics_nb import joint_transform, kinematics_pass
from hydroarm.dynamics.rnea import rnea_forces
from hydroarm.hydro.fluid_arrays import E_ON, fluid_model
from hydroarm.hydro.stage_nb import fluid_inertia, fluid_stage
from hydroarm.jit import jit, kernel, views


@kernel
def workspace_size(n):
    """Floats of the plant's flat workspace for an n-link arm: the ArmData (the fluid's
    scratch is in FB)."""
    return arm_data_size(n)


@views
def plant_workspace(FB, WS, n):
    """(fl, d): the FluidModel of FB and the ArmData of the flat workspace WS
    (``workspace_size(n)`` floats); inlined into its caller (hydroarm.jit.views)."""
    return fluid_model(FB), arm_data(WS, n)


@kernel
def external_wrenches(link_fext, fext, use_fext, fluid):
    """link_fext (n, 6) = the caller's wrenches ``fext`` if ``use_fext``, else zero when the
    fluid will add its own; returns whether the algorithm must read it. Arrays and flags only:
    a call passing the named tuples costs ≈ 0.1 µs each."""
    if use_fext or fluid:
        for i in range(link_fext.shape[0]):
            for k in range(6):
                link_fext[i, k] = fext[i, k] if use_fext else 0.0
    return use_fext or fluid


@kernel
def inverse_state(m, fl, d, q, qd, qdd, base, fext, use_fext, friction, tau):
    """τ (n,) for one state: the kinematics pass, the fluid stage, rnea_forces (module
    docstring). d keeps R, p, v, a, f of every link afterwards. Allocation-free."""
    fluid = fl.ENV[E_ON] != 0.0
    ext = external_wrenches(d.fext, fext, use_fext, fluid)
    kinematics_pass(m, d, q, qd, qdd, base, np.bool_(True))  # a bool, not a Literal[bool]
    wet = fluid and fluid_stage(
        fl, m.parent, base, d.R, d.p, d.v, d.g, d.fext, d.Iadd, np.bool_(False), d.IC, d.X66
    )
    rnea_forces(m, d, qd, qdd, ext, wet, friction, tau)


@kernel
def forward_state(m, fl, d, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ (n,) for one state: the kinematics pass, the fluid stage, aba_passes. Allocation-free."""
    fluid = fl.ENV[E_ON] != 0.0
    ext = external_wrenches(d.fext, fext, use_fext, fluid)
    kinematics_pass(m, d, q, qd, qd, base, np.bool_(False))
    wet = fluid and fluid_stage(
        fl, m.parent, base, d.R, d.p, d.v, d.g, d.fext, d.Iadd, np.bool_(False), d.IC, d.X66
    )
    aba_passes(m, d, qd, tau, base, ext, wet, friction, qdd)


@kernel
def wet_inertia_state(m, fl, d, q, base):
    """d.R, d.p for configuration q and, when the added mass varies with the state, d.Iadd =
    the wetted added mass per link; returns whether it does (fluid_inertia)."""
    for i in range(m.parent.shape[0]):
        joint_transform(m, i, q[i], d.R[i], d.p[i])
    return fluid_inertia(fl, m.parent, base, d.R, d.p, d.Iadd)


@kernel
def rnea_buffers(AB, FB, WS, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU):
    """inverse_state for every state k of a batch (row k of each argument)."""
    m = arm_model(AB)
    fl, d = plant_workspace(FB, WS, m.parent.shape[0])
    for k in range(Q.shape[0]):
        inverse_state(m, fl, d, Q[k], QD[k], QDD[k], BASE[k], FEXT[k], use_fext, friction, TAU[k])


@kernel
def aba_buffers(AB, FB, WS, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD):
    """forward_state for every state k of a batch."""
    m = arm_model(AB)
    fl, d = plant_workspace(FB, WS, m.parent.shape[0])
    for k in range(Q.shape[0]):
        forward_state(m, fl, d, Q[k], QD[k], TAU[k], BASE[k], FEXT[k], use_fext, friction, QDD[k])


@jit
def rnea(AB, FB, q, qd, qdd, base, fext, use_fext, friction, tau):
    """τ (n,) for one state (base a base row, hydroarm.base_row; fext (n, 6), read if
    ``use_fext``)."""
    WS = np.empty(workspace_size(arm_links(AB)))
    rnea_buffers(AB, FB, WS, q[None], qd[None], qdd[None], base[None], fext[None], use_fext,
                 friction, tau[None])  # fmt: skip


@jit
def aba(AB, FB, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ (n,) for one state."""
    WS = np.empty(workspace_size(arm_links(AB)))
    aba_buffers(AB, FB, WS, q[None], qd[None], tau[None], base[None], fext[None], use_fext,
                friction, qdd[None])  # fmt: skip


@jit
def rnea_batch(AB, FB, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU):
    """τ (N, n) for a batch of states; BASE (N, BASE_LEN), FEXT (N, n, 6)."""
    WS = np.empty(workspace_size(arm_links(AB)))
    rnea_buffers(AB, FB, WS, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU)


@jit
def aba_batch(AB, FB, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD):
    """q̈ (N, n) for a batch of states."""
    WS = np.empty(workspace_size(arm_links(AB)))
    aba_buffers(AB, FB, WS, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD)


@kernel
def details_buffers(AB, FB, WS, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU, F, Rs, ps, V, A):
    """inverse_state per sample, then what the workspace keeps of its one pass
    (rnea_details_batch)."""
    m = arm_model(AB)
    n = m.parent.shape[0]
    fl, d = plant_workspace(FB, WS, n)
    for k in range(Q.shape[0]):
        inverse_state(m, fl, d, Q[k], QD[k], QDD[k], BASE[k], FEXT[k], use_fext, friction, TAU[k])
        for i in range(n):
            for c in range(6):
                F[k, i, c] = d.f[i, c]
                V[k, i, c] = d.v[i, c]
                A[k, i, c] = d.a[i, c]
            for r in range(3):
                ps[k, i, r] = d.p[i, r]
                for c in range(3):
                    Rs[k, i, r, c] = d.R[i, r, c]


@jit
def rnea_details_batch(AB, FB, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU, F, Rs, ps, V, A):
    """rnea_batch and, per sample, what the workspace keeps of its one pass: the joint
    wrenches F (N, n, 6), link transforms Rs (N, n, 3, 3), ps (N, n, 3), link velocities V and
    accelerations A (N, n, 6), link coordinates."""
    WS = np.empty(workspace_size(arm_links(AB)))
    details_buffers(AB, FB, WS, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU, F, Rs, ps, V, A)


@kernel
def crba_wet_buffers(AB, FB, WS, Q, BASE, MM):
    """M per configuration, the wetted added mass included when it varies (crba_batch)."""
    m = arm_model(AB)
    fl, d = plant_workspace(FB, WS, m.parent.shape[0])
    for k in range(Q.shape[0]):
        wet = wet_inertia_state(m, fl, d, Q[k], BASE[k])
        crba_core(m, d, Q[k], wet, MM[k])


@jit
def crba_batch(AB, FB, Q, BASE, MM):
    """M (N, n, n) per configuration, the wetted added mass included when it varies with the
    state (BASE (N, BASE_LEN) then places the arm against the surface); otherwise the arm's
    inertias (AB) hold the added mass and BASE is not read."""
    WS = np.empty(workspace_size(arm_links(AB)))
    crba_wet_buffers(AB, FB, WS, Q, BASE, MM)


@kernel
def wet_added_mass_buffers(AB, FB, WS, Q, BASE, DM):
    """DM[k] per configuration (wet_added_mass_batch)."""
    m = arm_model(AB)
    n = m.parent.shape[0]
    fl, d = plant_workspace(FB, WS, n)
    for k in range(Q.shape[0]):
        wet = wet_inertia_state(m, fl, d, Q[k], BASE[k])
        for i in range(n):
            for r in range(6):
                for c in range(6):
                    DM[k, i, r, c] = d.Iadd[i, r, c] if wet else 0.0


@jit
def wet_added_mass_batch(AB, FB, Q, BASE, DM):
    """DM (N, n, 6, 6): every link's wetted added mass per configuration (zero where the
    added mass does not vary with the state)."""
    WS = np.empty(workspace_size(arm_links(AB)))
    wet_added_mass_buffers(AB, FB, WS, Q, BASE, DM)


@kernel
def fluid_terms_buffers(AB, FB, WS, Q, QD, QDD, BASE, FT, FP, V, A, DM):
    """The kinematics pass and the fluid stage with its terms per state (fluid_terms_batch)."""
    m = arm_model(AB)
    n = m.parent.shape[0]
    fl, d = plant_workspace(FB, WS, n)
    for k in range(Q.shape[0]):
        kinematics_pass(m, d, Q[k], QD[k], QDD[k], BASE[k], np.bool_(True))
        for i in range(n):
            for c in range(6):
                d.fext[i, c] = 0.0
        wet = fluid_stage(fl, m.parent, BASE[k], d.R, d.p, d.v, d.g, d.fext, d.Iadd,
                          np.bool_(True), FT[k], FP[k])  # fmt: skip
        for i in range(n):
            for c in range(6):
                V[k, i, c] = d.v[i, c]
                A[k, i, c] = d.a[i, c]
            for r in range(6):
                for c in range(6):
                    DM[k, i, r, c] = d.Iadd[i, r, c] if wet else 0.0


@jit
def fluid_terms_batch(AB, FB, Q, QD, QDD, BASE, FT, FP, V, A, DM):
    """Per state k: the fluid stage's wrench split by effect FT (N, n, NTERMS, 6) and the
    per-link powers FP (N, n, NPOWER) (hydro/stage_nb.py T_*, P_*; zero where the stage writes
    nothing: vacuum), the link velocities V and accelerations A (N, n, 6) and the wetted added
    mass DM (N, n, 6, 6) (zero where the added mass does not vary with the state). What
    plant/breakdown.py reads."""
    WS = np.empty(workspace_size(arm_links(AB)))
    fluid_terms_buffers(AB, FB, WS, Q, QD, QDD, BASE, FT, FP, V, A, DM)
