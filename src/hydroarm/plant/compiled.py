"""The compiled plant: the kinematics pass, then the fluid stage, then the algorithm.

For one state, in the ArmData ``d`` of the ArmModel ``m`` (dynamics/arrays.py):

    inverse (RNEA):  kinematics_pass(accel=True) → fluid_stage → rnea_forces
    forward (ABA):   kinematics_pass(accel=False) → fluid_stage → aba_passes
    mass matrix:     joint transforms → fluid_inertia → crba_core

The stage (hydro/stage_adapter_nb.py) adds the fluid's external wrench to d.fext (after the
caller's own wrenches) and, when the added mass varies with the state (a free surface), writes
the wetted added mass into d.Iadd and says so; otherwise the constant added mass is in the arm's
inertias (the arm buffer AB packed with I_extra = M_A, plant/api.py ``arm_buffer``). The
algorithms know nothing of water.

Entry points (``jit``) take the arm buffer AB, the packed fluid ``hyd`` (hydro/packing.py) and
the states; each builds the named tuples once (m = arm_model(AB), the fluid with its scratch,
d = arm_data(WS, n)) and loops over the samples with one workspace. The per-state kernels
(``inverse_state``, ``forward_state``) serve the handle, the one-buffer entries
(plant/packed.py) and the stepping loop (sim/loop_nb.py).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.aba import aba_passes
from hydroarm.dynamics.arrays import arm_data, arm_data_size, arm_model
from hydroarm.dynamics.crba import crba_core
from hydroarm.dynamics.kinematics_nb import joint_transform, kinematics_pass
from hydroarm.dynamics.rnea import rnea_forces
from hydroarm.hydro.stage_adapter_nb import (
    adapter_scratch,
    adapter_scratch_size,
    fluid_inertia,
    fluid_on,
    fluid_stage,
)
from hydroarm.jit import jit, kernel


@kernel
def workspace_size(n):
    """Floats of the plant's flat workspace for an n-link arm: the ArmData and the fluid's
    scratch (``plant_workspace``)."""
    return arm_data_size(n) + adapter_scratch_size(n)


@jit
def plant_workspace(hyd, WS, n):
    """(fl, d): the fluid (``hyd`` and its scratch) and the ArmData, views into the flat
    workspace WS (``workspace_size(n)`` floats)."""
    d = arm_data(WS, n)
    k = arm_data_size(n)
    fl = (hyd, adapter_scratch(WS[k : k + adapter_scratch_size(n)], n))
    return fl, d


@kernel
def external_wrenches(fl, d, fext, use_fext):
    """d.fext = the caller's wrenches ``fext`` (n, 6) if ``use_fext``, else zero when the fluid
    will add its own; returns whether the algorithm must read d.fext."""
    fluid = fluid_on(fl)
    if use_fext or fluid:
        for i in range(d.fext.shape[0]):
            for k in range(6):
                d.fext[i, k] = fext[i, k] if use_fext else 0.0
    return use_fext or fluid


@kernel
def inverse_state(m, fl, d, q, qd, qdd, base, fext, use_fext, friction, tau):
    """τ (n,) for one state: the kinematics pass, the fluid stage, rnea_forces (module
    docstring). d keeps R, p, v, a, f of every link afterwards. Allocation-free."""
    ext = external_wrenches(fl, d, fext, use_fext)
    kinematics_pass(m, d, q, qd, qdd, base, True)
    wet = fluid_stage(fl, m.parent, base, d.R, d.p, d.v, d.g, d.fext, d.Iadd, False, d.IC, d.X66)
    rnea_forces(m, d, qd, qdd, ext, wet, friction, tau)


@kernel
def forward_state(m, fl, d, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ (n,) for one state: the kinematics pass, the fluid stage, aba_passes. Allocation-free."""
    ext = external_wrenches(fl, d, fext, use_fext)
    kinematics_pass(m, d, q, qd, qd, base, False)
    wet = fluid_stage(fl, m.parent, base, d.R, d.p, d.v, d.g, d.fext, d.Iadd, False, d.IC, d.X66)
    aba_passes(m, d, qd, tau, base, ext, wet, friction, qdd)


@kernel
def wet_inertia_state(m, fl, d, q, base):
    """d.R, d.p for configuration q and, when the added mass varies with the state, d.Iadd =
    the wetted added mass per link; returns whether it does (fluid_inertia)."""
    for i in range(m.parent.shape[0]):
        joint_transform(m, i, q[i], d.R[i], d.p[i])
    return fluid_inertia(fl, m.parent, base, d.R, d.p, d.Iadd)


@jit
def rnea(AB, hyd, q, qd, qdd, base, fext, use_fext, friction, tau):
    """τ (n,) for one state (base a base row, hydroarm.base_row; fext (n, 6), read if
    ``use_fext``)."""
    m = arm_model(AB)
    n = m.parent.shape[0]
    fl, d = plant_workspace(hyd, np.empty(workspace_size(n)), n)
    inverse_state(m, fl, d, q, qd, qdd, base, fext, use_fext, friction, tau)


@jit
def aba(AB, hyd, q, qd, tau, base, fext, use_fext, friction, qdd):
    """q̈ (n,) for one state."""
    m = arm_model(AB)
    n = m.parent.shape[0]
    fl, d = plant_workspace(hyd, np.empty(workspace_size(n)), n)
    forward_state(m, fl, d, q, qd, tau, base, fext, use_fext, friction, qdd)


@jit
def rnea_batch(AB, hyd, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU):
    """τ (N, n) for a batch of states; BASE (N, BASE_LEN), FEXT (N, n, 6)."""
    m = arm_model(AB)
    N, n = Q.shape
    fl, d = plant_workspace(hyd, np.empty(workspace_size(n)), n)
    for k in range(N):
        inverse_state(m, fl, d, Q[k], QD[k], QDD[k], BASE[k], FEXT[k], use_fext, friction, TAU[k])


@jit
def aba_batch(AB, hyd, Q, QD, TAU, BASE, FEXT, use_fext, friction, QDD):
    """q̈ (N, n) for a batch of states."""
    m = arm_model(AB)
    N, n = Q.shape
    fl, d = plant_workspace(hyd, np.empty(workspace_size(n)), n)
    for k in range(N):
        forward_state(m, fl, d, Q[k], QD[k], TAU[k], BASE[k], FEXT[k], use_fext, friction, QDD[k])


@jit
def rnea_details_batch(AB, hyd, Q, QD, QDD, BASE, FEXT, use_fext, friction, TAU, F, Rs, ps, V, A):
    """rnea_batch and, per sample, what the workspace keeps of its one pass: the joint
    wrenches F (N, n, 6), link transforms Rs (N, n, 3, 3), ps (N, n, 3), link velocities V and
    accelerations A (N, n, 6), link coordinates."""
    m = arm_model(AB)
    N, n = Q.shape
    fl, d = plant_workspace(hyd, np.empty(workspace_size(n)), n)
    for k in range(N):
        inverse_state(m, fl, d, Q[k], QD[k], QDD[k], BASE[k], FEXT[k], use_fext, friction, TAU[k])
        F[k] = d.f
        Rs[k] = d.R
        ps[k] = d.p
        V[k] = d.v
        A[k] = d.a


@jit
def crba_batch(AB, hyd, Q, BASE, MM):
    """M (N, n, n) per configuration, the wetted added mass included when it varies with the
    state (BASE (N, BASE_LEN) then places the arm against the surface); otherwise the arm's
    inertias (AB) hold the added mass and BASE is not read."""
    m = arm_model(AB)
    N, n = Q.shape
    fl, d = plant_workspace(hyd, np.empty(workspace_size(n)), n)
    for k in range(N):
        wet = wet_inertia_state(m, fl, d, Q[k], BASE[k])
        crba_core(m, d, Q[k], wet, MM[k])


@jit
def wet_added_mass_batch(AB, hyd, Q, BASE, DM):
    """DM (N, n, 6, 6): every link's wetted added mass per configuration (zero where the
    added mass does not vary with the state)."""
    m = arm_model(AB)
    N, n = Q.shape
    fl, d = plant_workspace(hyd, np.empty(workspace_size(n)), n)
    for k in range(N):
        if wet_inertia_state(m, fl, d, Q[k], BASE[k]):
            DM[k] = d.Iadd
        else:
            DM[k] = 0.0
