"""The fluid as one force stage, over today's kernels (until hydro/stage_nb.py replaces them).

The design's stage (docs/architecture.md) with its signature,

    fluid_stage(fl, parent, base, R, p, v, g, fext, Iadd, terms, FT, FP) -> bool
    fluid_inertia(fl, parent, base, R, p, Iadd) -> bool

computed by the kernels the recursions called until now: hydro/wrench_nb.fluid_wrenches in
uniform flow and hydro/field_nb.field_link_wrench / link_wet_added_mass in field mode (a free
surface, waves or a current profile), so every number stays as it was. After the kinematics
pass it adds into fext[i] the fluid's external wrench on link i that is not in the inertia,

    f_h = f_fluid + M_A a + v ×* M_A v     (needs only v; wrench_nb.py's docstring),

and in field mode writes Iadd[i] = M_A,wet (the added mass of link i's wetted part) and
returns True; in uniform flow the constant M_A is in the arm's inertias (plant/api.py packs
the arm with I_extra = M_A) and it returns False, as it does at once without a fluid.

``fl`` is the adapter's fluid: ``(hyd, scratch)`` with ``hyd`` the packed fluid of
hydro/packing.py (LH, SH, QP, TRE, TCD, ENV, REMAX, FLOW; REMAX written) and ``scratch`` the
per-link arrays the old kernels need (``adapter_scratch``): FLS (n, FL_LEN) the inputs of
fluid_wrenches, RW (n, 3, 3) and PW (n, 3) each link's world pose, W6 (6, 6), fh (6,).
``terms``/FT/FP (the breakdown by effect) are not supported here: FT and FP are not written
(plant/breakdown.py keeps its NumPy terms until the stage lands).
"""

from __future__ import annotations

from hydroarm.base_row import B_PV, B_RV, B_T, B_U, B_UD, B_VEC_LEN
from hydroarm.hydro.field_nb import field_link_wrench, link_wet_added_mass
from hydroarm.hydro.packing import E_FIELD, E_ON
from hydroarm.hydro.wrench_nb import FL_G, FL_LEN, FL_U, FL_UD, FL_V, fluid_wrenches
from hydroarm.jit import kernel, views
from hydroarm.spatial_nb import carve, rotate_to_child, world_pose_step

#: floats of the adapter's scratch per link (FLS, RW, PW) and shared (W6, fh)
SCRATCH_PER_LINK = FL_LEN + 9 + 3
SCRATCH_SHARED = 36 + 6


@kernel
def adapter_scratch_size(n):
    """Length of the flat scratch buffer adapter_scratch carves for an n-link arm."""
    return SCRATCH_PER_LINK * n + SCRATCH_SHARED


@views
def adapter_scratch(buf, o, n):
    """(FLS, RW, PW, W6, fh): the adapter's scratch as views into ``buf`` from offset ``o``
    (inlined into its caller: in a kernel, the views cost no reference counts)."""
    FLS = carve(buf, o, (n, FL_LEN))
    o += FL_LEN * n
    RW = carve(buf, o, (n, 3, 3))
    o += 9 * n
    PW = carve(buf, o, (n, 3))
    o += 3 * n
    W6 = carve(buf, o, (6, 6))
    o += 36
    fh = carve(buf, o, (6,))
    return FLS, RW, PW, W6, fh


@kernel
def fluid_on(fl):
    """Whether ``fl`` has a fluid at all (vacuum: the stage returns at once)."""
    return fl[0][5][E_ON] != 0.0


@kernel
def world_poses(parent, base, R, p, RW, PW):
    """RW[i], PW[i]: every link's world pose, (base[B_RV], base[B_PV]) ∘ its mounting-frame
    pose, parents first."""
    for i in range(parent.shape[0]):
        lam = int(parent[i])
        for r in range(3):
            if lam < 0:
                PW[i, r] = base[B_PV + r]
                for c in range(3):
                    RW[i, r, c] = base[B_RV + 3 * r + c]
            else:
                PW[i, r] = PW[lam, r]
                for c in range(3):
                    RW[i, r, c] = RW[lam, r, c]
        world_pose_step(RW[i], PW[i], R[i], p[i])


@kernel
def fluid_stage(fl, parent, base, R, p, v, g, fext, Iadd, terms, FT, FP):
    """fext[i] += f_h of every link; in field mode Iadd[i] = M_A,wet and True (module
    docstring). ``terms``, FT, FP: not supported by the adapter (never written)."""
    hyd, scratch = fl
    ENV = hyd[5]
    if ENV[E_ON] == 0.0:
        return False
    n = parent.shape[0]
    FLS, RW, PW, W6, fh = scratch
    if ENV[E_FIELD] != 0.0:
        world_poses(parent, base, R, p, RW, PW)
        for i in range(n):
            field_link_wrench(i, v[i], g[i], RW[i], PW[i], base[B_T], hyd, fh, Iadd[i], W6)
            for k in range(6):
                fext[i, k] += fh[k]
        return True
    # uniform flow: each link's twist, gravity, current and current rate, link coordinates
    for i in range(n):
        lam = int(parent[i])
        F = FLS[i]
        if lam < 0:
            rotate_to_child(R[i], base[B_U : B_U + B_VEC_LEN], F[FL_U : FL_U + 3])
            rotate_to_child(R[i], base[B_UD : B_UD + B_VEC_LEN], F[FL_UD : FL_UD + 3])
        else:
            rotate_to_child(R[i], FLS[lam, FL_U : FL_U + 3], F[FL_U : FL_U + 3])
            rotate_to_child(R[i], FLS[lam, FL_UD : FL_UD + 3], F[FL_UD : FL_UD + 3])
        for k in range(3):
            F[FL_G + k] = g[i, k]
        for k in range(6):
            F[FL_V + k] = v[i, k]
    # fluid_wrenches subtracts f_h; negating fext around it adds f_h exactly
    for i in range(n):
        for k in range(6):
            fext[i, k] = -fext[i, k]
    fluid_wrenches(n, FLS, hyd, fext)
    for i in range(n):
        for k in range(6):
            fext[i, k] = -fext[i, k]
    return False


@kernel
def fluid_inertia(fl, parent, base, R, p, Iadd):
    """Iadd[i] = M_A,wet of every link and True in field mode (R, p: the joint transforms of
    the configuration); False, nothing written, otherwise (the constant M_A is in the arm's
    inertias)."""
    hyd, scratch = fl
    ENV = hyd[5]
    if ENV[E_ON] == 0.0 or ENV[E_FIELD] == 0.0:
        return False
    RW, PW = scratch[1], scratch[2]
    world_poses(parent, base, R, p, RW, PW)
    for i in range(parent.shape[0]):
        link_wet_added_mass(i, RW[i], PW[i], base[B_T], hyd, Iadd[i])
    return True
