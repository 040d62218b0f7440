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

Every kernel takes the flat buffers: the arm buffer AB, the fluid buffer FB
(hydro/fluid_arrays.py ``pack_fluid``; it holds the stage's scratch and REMAX, so one FB per
thread), a workspace WS (``workspace_size(n)`` floats, one per thread) and ``field``, FB's
``field_switch`` (None: the stage's field path is not compiled). The per-state kernels
(``inverse_state``, ``forward_state``, ``wet_inertia_state``) build the named views where they
use them (m = arm_model(AB), d = arm_data(WS, n): inlined, no reference counts; the stage
builds its FluidModel itself) and serve the batch kernels (``*_buffers``, one state per row),
the handle, the one-buffer entries (plant/packed.py) and the stepping loop (sim/loop_nb.py).
The batch functions (``*_batch``) are plain Python: they allocate WS and call the kernel.

Why buffers and not the named tuples across calls: Numba passes a tuple of arrays as its
flattened members (a FluidModel is about 300 machine words) and lowers and optimises that at
every call site and in every callee, in Python; with the tuples passed from the loop to the
plant and on to the stage, the first run compiled for about a minute (docs/architecture.md,
"Compile time"). Views carved from a buffer cost nothing at run time.
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.aba import aba_passes
from hydroarm.dynamics.arrays import arm_data, arm_data_size, arm_links, arm_model
from hydroarm.dynamics.crba import crba_core
from hydroarm.dynamics.kinematics_nb import joint_transform, kinematics_pass
from hydroarm.dynamics.rnea import rnea_forces
from hydroarm.hydro.fluid_arrays import E_ON, field_switch, fluid_env
from hydroarm.hydro.stage_nb import fluid_inertia, fluid_stage
from hydroarm.jit import jit, kernel


@kernel
def workspace_size(n):
    """Floats of the plant's flat workspace for an n-link arm: the ArmData (the fluid's
    scratch is in FB)."""
    return arm_data_size(n)


def new_workspace(AB: np.ndarray) -> np.ndarray:
    """A workspace WS for the arm buffer AB (one per thread)."""
    return np.empty(workspace_size(arm_links(AB)))


@kernel
def external_wrenches(link_fext, fext, use_fext, fluid):
    """link_fext (n, 6) = the caller's wrenches ``fext`` if ``use_fext``, else zero when the
    fluid will add its own; returns whether the algorithm must read it."""
    if use_fext or fluid:
        for i in range(link_fext.shape[0]):
            for k in range(6):
                link_fext[i, k] = fext[i, k] if use_fext else 0.0
    return use_fext or fluid


@kernel
def inverse_state(AB, FB, WS, q, qd, qdd, base, fext, use_fext, friction, tau, field):
    """τ (n,) for one state: the kinematics pass, the fluid stage, rnea_forces (module
    docstring). WS keeps R, p, v, a, f of every link afterwards (arm_data). Allocation-free."""
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    fluid = fluid_env(FB)[E_ON] != 0.0
    ext = external_wrenches(d.fext, fext, use_fext, fluid)
    kinematics_pass(m, d, q, qd, qdd, base, np.bool_(True))  # a bool, not a Literal[bool]
    wet = fluid and fluid_stage(
        FB, m.parent, base, d.R, d.p, d.v, d.g, d.fext, d.Iadd, np.bool_(False), d.IC, d.X66,
        field,
    )  # fmt: skip
    rnea_forces(m, d, qd, qdd, ext, wet, friction, tau)


@kernel
def forward_state(AB, FB, WS, q, qd, tau, base, fext, use_fext, friction, qdd, field):
    """q̈ (n,) for one state: the kinematics pass, the fluid stage, aba_passes. Allocation-free."""
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    fluid = fluid_env(FB)[E_ON] != 0.0
    ext = external_wrenches(d.fext, fext, use_fext, fluid)
    kinematics_pass(m, d, q, qd, qd, base, np.bool_(False))
    wet = fluid and fluid_stage(
        FB, m.parent, base, d.R, d.p, d.v, d.g, d.fext, d.Iadd, np.bool_(False), d.IC, d.X66,
        field,
    )  # fmt: skip
    aba_passes(m, d, qd, tau, base, ext, wet, friction, qdd)


@kernel
def wet_inertia_state(AB, FB, WS, q, base, field):
    """WS's R, p for configuration q and, when the added mass varies with the state, its Iadd
    = the wetted added mass per link; returns whether it does (fluid_inertia)."""
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    for i in range(m.parent.shape[0]):
        joint_transform(m.jtype[i], m.RA[i], m.pA[i], m.RB[i], m.pB[i], q[i], d.R[i], d.p[i])
    return fluid_inertia(FB, m.parent, base, d.R, d.p, d.Iadd, field)


@kernel
def rnea_buffers(AB, FB, WS, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU, field):
    """inverse_state for every state k of a batch (row k of each argument)."""
    for k in range(Q.shape[0]):
        inverse_state(AB, FB, WS, Q[k], QD[k], QDD[k], BASE[k], FEXT[k], use_fext, friction,
                      TAU[k], field)  # fmt: skip


@kernel
def aba_buffers(AB, FB, WS, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD, field):
    """forward_state for every state k of a batch."""
    for k in range(Q.shape[0]):
        forward_state(AB, FB, WS, Q[k], QD[k], TAU[k], BASE[k], FEXT[k], use_fext, friction,
                      QDD[k], field)  # fmt: skip


def rnea_batch(AB, FB, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU):
    """τ (N, n) for a batch of states; BASE (N, BASE_LEN) base rows (hydroarm.base_row),
    FEXT (N, n, 6) read if ``use_fext``."""
    rnea_buffers(AB, FB, new_workspace(AB), Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU,
                 field_switch(FB))  # fmt: skip


def aba_batch(AB, FB, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD):
    """q̈ (N, n) for a batch of states."""
    aba_buffers(AB, FB, new_workspace(AB), Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD,
                field_switch(FB))  # fmt: skip


@kernel
def details_buffers(
    AB, FB, WS, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU, F, Rs, ps, V, A, field
):
    """inverse_state per sample, then what the workspace keeps of its one pass
    (rnea_details_batch)."""
    n = arm_links(AB)
    d = arm_data(WS, n)
    for k in range(Q.shape[0]):
        inverse_state(AB, FB, WS, Q[k], QD[k], QDD[k], BASE[k], FEXT[k], use_fext, friction,
                      TAU[k], field)  # fmt: skip
        for i in range(n):
            for c in range(6):
                F[k, i, c] = d.f[i, c]
                V[k, i, c] = d.v[i, c]
                A[k, i, c] = d.a[i, c]
            for r in range(3):
                ps[k, i, r] = d.p[i, r]
                for c in range(3):
                    Rs[k, i, r, c] = d.R[i, r, c]


def rnea_details_batch(AB, FB, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU, F, Rs, ps, V, A):
    """rnea_batch and, per sample, what the workspace keeps of its one pass: the joint
    wrenches F (N, n, 6), link transforms Rs (N, n, 3, 3), ps (N, n, 3), link velocities V and
    accelerations A (N, n, 6), link coordinates."""
    details_buffers(AB, FB, new_workspace(AB), Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU,
                    F, Rs, ps, V, A, field_switch(FB))  # fmt: skip


@kernel
def crba_wet_buffers(AB, FB, WS, Q, BASE, MM, field):
    """M per configuration, the wetted added mass included when it varies (crba_batch)."""
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    for k in range(Q.shape[0]):
        wet = wet_inertia_state(AB, FB, WS, Q[k], BASE[k], field)
        crba_core(m, d, Q[k], wet, MM[k])


def crba_batch(AB, FB, Q, BASE, MM):
    """M (N, n, n) per configuration, the wetted added mass included when it varies with the
    state (BASE (N, BASE_LEN) then places the arm against the surface); otherwise the arm's
    inertias (AB) hold the added mass and BASE is not read."""
    crba_wet_buffers(AB, FB, new_workspace(AB), Q, BASE, MM, field_switch(FB))


@kernel
def wet_added_mass_buffers(AB, FB, WS, Q, BASE, DM, field):
    """DM[k] per configuration (wet_added_mass_batch)."""
    n = arm_links(AB)
    d = arm_data(WS, n)
    for k in range(Q.shape[0]):
        wet = wet_inertia_state(AB, FB, WS, Q[k], BASE[k], field)
        for i in range(n):
            for r in range(6):
                for c in range(6):
                    DM[k, i, r, c] = d.Iadd[i, r, c] if wet else 0.0


def wet_added_mass_batch(AB, FB, Q, BASE, DM):
    """DM (N, n, 6, 6): every link's wetted added mass per configuration (zero where the
    added mass does not vary with the state)."""
    wet_added_mass_buffers(AB, FB, new_workspace(AB), Q, BASE, DM, field_switch(FB))


@kernel
def fluid_terms_buffers(AB, FB, WS, Q, QD, QDD, BASE, FT, FP, V, A, DM, field):
    """The kinematics pass and the fluid stage with its terms per state (fluid_terms_batch)."""
    m = arm_model(AB)
    n = m.parent.shape[0]
    d = arm_data(WS, n)
    for k in range(Q.shape[0]):
        kinematics_pass(m, d, Q[k], QD[k], QDD[k], BASE[k], np.bool_(True))
        for i in range(n):
            for c in range(6):
                d.fext[i, c] = 0.0
        wet = fluid_stage(FB, m.parent, BASE[k], d.R, d.p, d.v, d.g, d.fext, d.Iadd,
                          np.bool_(True), FT[k], FP[k], field)  # fmt: skip
        for i in range(n):
            for c in range(6):
                V[k, i, c] = d.v[i, c]
                A[k, i, c] = d.a[i, c]
            for r in range(6):
                for c in range(6):
                    DM[k, i, r, c] = d.Iadd[i, r, c] if wet else 0.0


def fluid_terms_batch(AB, FB, Q, QD, QDD, BASE, FT, FP, V, A, DM):
    """Per state k: the fluid stage's wrench split by effect FT (N, n, NTERMS, 6) and the
    per-link powers FP (N, n, NPOWER) (hydro/stage_nb.py T_*, P_*; zero where the stage writes
    nothing: vacuum), the link velocities V and accelerations A (N, n, 6) and the wetted added
    mass DM (N, n, 6, 6) (zero where the added mass does not vary with the state). What
    plant/breakdown.py reads."""
    fluid_terms_buffers(AB, FB, new_workspace(AB), Q, QD, QDD, BASE, FT, FP, V, A, DM,
                        field_switch(FB))  # fmt: skip


@jit
def rnea(AB, FB, q, qd, qdd, base, fext, use_fext, friction, tau):
    """τ (n,) for one state (base a base row, hydroarm.base_row; fext (n, 6), read if
    ``use_fext``), for any FB: the stage's field path is compiled too (it runs only in field
    mode)."""
    WS = np.empty(workspace_size(arm_links(AB)))
    inverse_state(AB, FB, WS, q, qd, qdd, base, fext, use_fext, friction, tau, np.bool_(True))


@jit
def aba(AB, FB, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ (n,) for one state, for any FB (as ``rnea``)."""
    WS = np.empty(workspace_size(arm_links(AB)))
    forward_state(AB, FB, WS, q, qd, tau, base, fext, use_fext, friction, qdd, np.bool_(True))


def _leaf_arguments(AB: np.ndarray):
    """(m, d, base, z, out): the ArmModel of AB, an ArmData on a zero workspace, a zero base
    row, zero (n,) arrays, as the per-state kernels pass them to the leaves."""
    from hydroarm.base_row import BASE_LEN

    n = arm_links(AB)
    m, d = arm_model(AB), arm_data(np.zeros(workspace_size(n)), n)
    return m, d, np.zeros((1, BASE_LEN))[0], np.zeros(n), np.zeros(n)


def compile_stage_leaf(AB: np.ndarray, FB: np.ndarray) -> None:
    """Compile (or load) the fluid stage for the buffers AB, FB with the argument types
    inverse_state and forward_state pass it (field_switch(FB)'s), so that they find it
    compiled: hydroarm.first_run compiles the plant's leaves in two processes so (this one
    and compile_algorithm_leaves, about equal halves). Computes nothing of use (a zero state).
    tests/test_first_run.py checks that a run afterwards compiles no second signature."""
    m, d, base, _, _ = _leaf_arguments(AB)
    fluid_stage(FB, m.parent, base, d.R, d.p, d.v, d.g, d.fext, d.Iadd, np.bool_(False), d.IC,
                d.X66, field_switch(FB))  # fmt: skip


def compile_state_kernels(AB: np.ndarray, FB: np.ndarray) -> None:
    """Compile (or load) inverse_state and forward_state for the buffers AB, FB with the
    argument types the loop and the batch kernels pass them (their leaves found compiled:
    compile_stage_leaf, compile_algorithm_leaves)."""
    n = arm_links(AB)
    WS, fext = new_workspace(AB), np.zeros((n, 6))
    _, _, base, z, out = _leaf_arguments(AB)
    no = np.bool_(False)
    inverse_state(AB, FB, WS, z, z, z, base, fext, no, no, out, field_switch(FB))
    forward_state(AB, FB, WS, z, z, z, base, fext, no, no, out, field_switch(FB))


def compile_algorithm_leaves(AB: np.ndarray) -> None:
    """Compile (or load) the kinematics pass, RNEA and ABA for the arm buffer AB with the
    argument types the per-state kernels pass them (compile_stage_leaf's other half)."""
    m, d, base, z, out = _leaf_arguments(AB)
    kinematics_pass(m, d, z, z, z, base, np.bool_(True))
    rnea_forces(m, d, z, z, False, False, False, out)
    aba_passes(m, d, z, out, base, False, False, False, out)
