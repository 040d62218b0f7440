"""τ split by physical effect: ``hydro_breakdown``.

Each effect is a set of link wrenches f_i (what the joints must supply, link coordinates about
the link origins); its torque is the recursions' backward pass τ_j = S_jᵀ Σ_{i≥j} ʲX_iᵀ f_i,
evaluated here with NumPy from the link poses (fk) and motion (rnea_details). The fluid wrenches
are computed here from the formulas of docs/hydrodynamics.md independently of the compiled kernel
(hydro/wrench_nb.py), so the sum of the parts equal to inverse_dynamics' τ is a real check:

- inertia: I_RB a⁰ (+ armature q̈), a⁰ the link accelerations with q̇ = 0 and v₀ = 0;
- coriolis: the rest of the rigid motion terms, I_RB (a − a⁰) + v ×* I_RB v;
- gravity: −weight; buoyancy: −(ρ V (−g)) at the centre of buoyancy;
- added_mass: M_A a;  added_mass_coriolis: v_r ×* M_A v_r − M_A (v_c × v_r), which holds the
  Munk moment (Munk couples taken out when the environment's munk_moment is off); at q̇ = 0 in
  a steady current it is the current's Munk moment v_c ×* M_A v_c alone (docs/hydrodynamics.md,
  "The Munk moment in a steady current");
- fluid_acceleration: −(M_A + M_FK) a_c;  drag: −(strip-theory drag);  friction.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from hydroarm.hydro.packing import (
    E_NU,
    E_RHO,
    L_COB,
    L_MA,
    L_MFK,
    L_RHOV,
    S_CD,
    S_D,
    S_E,
    S_KAPPA,
    S_KIND,
    S_L,
    S_LMA,
    S_MID,
    S_NPTS,
    S_P0,
    S_QOFF,
    S_SKIN,
    S_T0,
    S_T1,
)
from hydroarm.model.model import DRAG_KINDS, PRISMATIC, Model

EFFECTS = (
    "inertia",
    "coriolis",
    "gravity",
    "buoyancy",
    "added_mass",
    "added_mass_coriolis",
    "drag",
    "fluid_acceleration",
    "friction",
)

#: the effects as the figures and the terminal name them for people; added_mass_coriolis holds
#: the Munk moment (docs/hydrodynamics.md, "The Munk moment in a steady current")
EFFECT_LABELS = {name: name.replace("_", " ") for name in EFFECTS} | {
    "added_mass_coriolis": "added-mass Coriolis, incl. the Munk moment"
}


@dataclass(frozen=True)
class HydroBreakdown:
    """Joint torques by effect, each (n,) or (N, n) (N·m / N); they sum to ``total``, the
    inverse-dynamics τ. Names in EFFECTS order."""

    inertia: np.ndarray
    coriolis: np.ndarray
    gravity: np.ndarray
    buoyancy: np.ndarray
    added_mass: np.ndarray
    added_mass_coriolis: np.ndarray
    drag: np.ndarray
    fluid_acceleration: np.ndarray
    friction: np.ndarray
    total: np.ndarray

    def as_dict(self) -> dict[str, np.ndarray]:
        """{effect: τ part} in EFFECTS order, then "total"."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class FluidPower:
    """The fluid's power on the arm (W), () or (N,), split for the energy balance
    (docs/simulation.md, "The energy balance"):

    - ``dissipation``: what drag dissipates in the flow relative to the water, Σ −F·w over the
      strips (F the strip's drag, w its velocity relative to the local water); ≥ 0 strip by
      strip, the same in any frame;
    - ``flow``: the power the moving water puts into the arm: drag's share Σ F·u_f (u_f the
      local water velocity), the fluid acceleration's (Froude-Krylov and the added mass of
      the accelerating water), and the added-mass velocity terms' [0; u × ω]ᵀ M_A [0; u] per
      link. Zero in still water;
    - ``munk``: with ``munk_moment`` off, the power of the Munk couples taken out of the
      added-mass velocity terms (what the potential flow would have stored, any sign: the
      switch makes the fluid non-conservative, in still water too); 0 with it on.

    With the breakdown's torques, q̇·(τ_drag + τ_added_mass_coriolis + τ_fluid_acceleration) =
    dissipation − flow − munk on a fixed base; the rest of the fluid's work is stored (the
    fluid kinetic energy ½ q̇ᵀ M_A q̇, the buoyancy's potential)."""

    dissipation: np.ndarray
    flow: np.ndarray
    munk: np.ndarray


def _crf(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """v ×* f for (..., 6) arrays, [ω; v] ×* [n; f] = [ω×n + v×f; ω×f]."""
    w, u = v[..., :3], v[..., 3:]
    n, f0 = f[..., :3], f[..., 3:]
    return np.concatenate([np.cross(w, n) + np.cross(u, f0), np.cross(w, f0)], axis=-1)


def _point_wrench(p: np.ndarray, F: np.ndarray) -> np.ndarray:
    """[p × F; F] for forces F at points p (..., 3)."""
    return np.concatenate([np.cross(p, F), F], axis=-1)


def project(model: Model, F: np.ndarray, T: np.ndarray, f: np.ndarray) -> np.ndarray:
    """τ (N, n) of link wrenches f (N, n, 6) (link coordinates, about the link origins) given
    the joint frames F and link poses T (N, n, 4, 4) in the mounting frame:
    τ_j = S_jᵀ Σ_{i≥j} f_i, all in the mounting frame (S_j from joint j's frame)."""
    R, p = T[..., :3, :3], T[..., :3, 3]
    F0 = np.einsum("tnij,tnj->tni", R, f[..., 3:])
    N0 = np.einsum("tnij,tnj->tni", R, f[..., :3]) + np.cross(p, F0)
    Fc = np.cumsum(F0[:, ::-1], axis=1)[:, ::-1]
    Nc = np.cumsum(N0[:, ::-1], axis=1)[:, ::-1]
    z, o = F[..., :3, 2], F[..., :3, 3]
    rot = np.einsum("tni,tni->tn", z, Nc - np.cross(o, Fc))
    lin = np.einsum("tni,tni->tn", z, Fc)
    return np.where(model.packed.joint_type == PRISMATIC, lin, rot)


def _strip_drag(S: np.ndarray, g: np.ndarray, ds: np.ndarray, rho: float, nu: float, TRE, TCD):
    """Drag forces (..., k, 3) on the strips of segment row S (hydro/packing.py) at relative
    velocities g (..., k, 3), strip lengths ds (..., k): −½ ρ κ D C_d(Re)|w_n| w_n ds −
    ½ ρ π D C_f |w_a| w_a e ds (link coordinates; the formula of hydro/wrench_nb.py)."""
    from hydroarm.hydro.drag_coefficient import cd_speed_np

    e, D = S[S_E : S_E + 3], S[S_D]
    ga = g @ e
    gn = g - ga[..., None] * e
    sp = np.linalg.norm(gn, axis=-1)
    kind = DRAG_KINDS[int(S[S_KIND])]
    t0, t1 = int(S[S_T0]), int(S[S_T1])
    cs = cd_speed_np(kind, sp, D, nu, cd=S[S_CD], table_re=TRE[t0:t1], table_cd=TCD[t0:t1])
    F = -(0.5 * rho * D * S[S_KAPPA]) * (ds * cs)[..., None] * gn
    return F - (0.5 * rho * np.pi * D * S[S_SKIN]) * (ds * np.abs(ga) * ga)[..., None] * e


def _drag_power(F: np.ndarray, g: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(dissipation, flow power) (...,) W of strip forces F (..., k, 3) on strips moving at g
    relative to water that moves at u: −Σ F·g ≥ 0 strip by strip (F opposes g), and Σ F·u.
    Their difference is minus the drag's power on the strips, Σ F·(g + u)."""
    return -np.einsum("...ki,...ki->...", F, g), np.einsum("...ki,...ki->...", F, u)


def drag_wrenches(
    model: Model, hyd, V: np.ndarray, U: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Strip-theory drag wrenches (N, n, 6) on the links (link coordinates) for link twists V
    (N, n, 6) and the current U (N, n, 3) in link coordinates (NumPy; see hydro/wrench_nb.py),
    with the drag's dissipation in the relative flow and the current's share of its power,
    (N,) W each (_drag_power)."""
    LH, SH, QP, TRE, TCD, ENV = hyd[:6]
    rho, nu = ENV[E_RHO], ENV[E_NU]
    P = model.packed
    out = np.zeros(V.shape[:-1] + (6,))
    loss, flow = np.zeros(V.shape[0]), np.zeros(V.shape[0])
    for k in range(SH.shape[0]):
        S = SH[k]
        L, D = S[S_L], S[S_D]
        if L == 0.0 or D == 0.0:
            continue
        i = int(P.seg_link[k])
        e = S[S_E : S_E + 3]
        q0, npts = int(S[S_QOFF]), int(S[S_NPTS])
        s, w = QP[q0 : q0 + npts, 0] * L, QP[q0 : q0 + npts, 1]
        p = S[S_P0 : S_P0 + 3] + s[:, None] * e  # (k, 3)
        g = (V[:, i, None, 3:] - U[:, i, None]) + np.cross(V[:, i, None, :3], p)  # (N, k, 3)
        Fp = _strip_drag(S, g, L * w, rho, nu, TRE, TCD)
        out[:, i] += _point_wrench(p, Fp).sum(axis=-2)
        d, f = _drag_power(Fp, g, np.broadcast_to(U[:, i, None], g.shape))
        loss += d
        flow += f
    return out, loss, flow


def munk_couples(model: Model, hyd, V: np.ndarray, U: np.ndarray) -> np.ndarray:
    """Σ_segments [w_m × (L m'_A w_m); 0] per link (N, n, 6): the potential-flow couples."""
    SH = hyd[1]
    P = model.packed
    out = np.zeros(V.shape[:-1] + (6,))
    for k in range(SH.shape[0]):
        i = int(P.seg_link[k])
        mid = SH[k, S_MID : S_MID + 3]
        wm = V[:, i, 3:] - U[:, i] + np.cross(V[:, i, :3], mid)
        out[:, i, :3] += np.cross(wm, wm @ SH[k, S_LMA : S_LMA + 9].reshape(3, 3).T)
    return out


def _kirchhoff_flow_power(M: np.ndarray, V: np.ndarray, u: np.ndarray) -> np.ndarray:
    """The flow's power (N,) W through the added-mass velocity terms of links with added mass
    M (n or N, n, 6, 6), twists V (N, n, 6) in water moving at u (N, n, 3): Σ_links
    [0; u × ω]ᵀ M [0; u] = −V·(v_r ×* M v_r − M [0; u × ω]), v_r = V − [0; u] (as v_r·(v_r ×* h)
    = 0); docs/simulation.md, "The energy balance"."""
    zero = np.zeros_like(u)
    c = np.concatenate([zero, u], axis=-1)
    x = np.concatenate([zero, np.cross(u, V[..., :3])], axis=-1)
    return np.einsum("tni,tni->t", x, (M @ c[..., None])[..., 0])


def _power(V: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Σ_links V·f (N,) W of link wrenches f on links moving at V (N, n, 6), link coordinates."""
    return np.einsum("tni,tni->t", V, f)


def _field_parts(model: Model, env, hyd, Tw: np.ndarray, V: np.ndarray, A: np.ndarray, ts):
    """Link wrenches (N, n, 6) per fluid effect in field mode (free surface, waves, current
    profile), NumPy, from the formulas of hydro/field_nb.py: over each segment's wetted part
    [s0, s1], the wetted added mass, buoyancy at the wetted axis' middle, per Gauss point the
    local flow for drag and the Morison force [(ρA + m'_A) u̇]_n ds, and the velocity-product
    terms with the flow at the wetted part's centre of buoyancy (a `buoyancy_center` override
    shifts it, and the buoyancy, by the same amount partly wet as fully wet). Tw (N, n, 4, 4)
    link poses in the world. Also {"dissipation", "flow"} (N,) W: the drag's dissipation and
    the flow's power through drag and the added-mass velocity terms (FluidPower; the fluid
    acceleration's and the Munk couples' are the caller's, from the wrenches)."""
    from hydroarm.hydro.added_mass import segment_spatial_inertia
    from hydroarm.hydro.surface import wetted_interval

    LH, SH, QP, TRE, TCD, ENV = hyd[:6]
    rho, nu = ENV[E_RHO], ENV[E_NU]
    P = model.packed
    N, n = V.shape[:2]
    R, p = Tw[..., :3, :3], Tw[..., :3, 3]
    Rt = np.swapaxes(R, -1, -2)
    out = {k: np.zeros((N, n, 6)) for k in ("buoyancy", "am", "amc", "drag", "fa", "munk")}
    power = {"dissipation": np.zeros(N), "flow": np.zeros(N)}
    DM = np.zeros((N, n, 6, 6))
    vb = np.zeros((N, n))
    bm = np.zeros((N, n, 3))
    vfull = np.zeros(n)
    fm = np.zeros((n, 3))  # ρ V of the whole segments, and its moment
    tcol = np.asarray(ts, dtype=float)
    G = np.einsum("tnji,j->tni", R, np.asarray(env.gravity, dtype=float))
    for k in range(SH.shape[0]):
        S = SH[k]
        L, D = S[S_L], S[S_D]
        if L == 0.0 or D == 0.0:
            continue
        i = int(P.seg_link[k])
        e = S[S_E : S_E + 3]
        p0 = S[S_P0 : S_P0 + 3]
        Aa = 0.25 * np.pi * D * D
        vfull[i] += rho * Aa * L
        fm[i] += rho * Aa * L * (p0 + 0.5 * L * e)
        a_w = np.einsum("tij,j->ti", R[:, i], p0) + p[:, i]
        b_w = np.einsum("tij,j->ti", R[:, i], p0 + L * e) + p[:, i]
        s0, s1 = wetted_interval(a_w, b_w, env, tcol)
        wet = s1 > s0
        mA = SH[k, S_LMA : S_LMA + 9].reshape(3, 3)  # L m'_A
        for tk in np.flatnonzero(wet):
            if env.added_mass:
                DM[tk, i] += segment_spatial_inertia(
                    p0 + s0[tk] * L * e, p0 + s1[tk] * L * e, mA / L
                )
        frac = np.where(wet, s1 - s0, 0.0)
        sm = 0.5 * (s0 + s1) * L
        rv = rho * Aa * L * frac
        vb[:, i] += rv
        bm[:, i] += rv[:, None] * (p0 + sm[:, None] * e)
        # strips on the wetted part
        q0, npts = int(S[S_QOFF]), int(S[S_NPTS])
        xi, w = QP[q0 : q0 + npts, 0], QP[q0 : q0 + npts, 1]
        sp = L * (s0[:, None] + frac[:, None] * xi)  # (N, k)
        pts = p0 + sp[..., None] * e  # (N, k, 3) link coords
        pw = np.einsum("tij,tkj->tki", R[:, i], pts) + p[:, i, None]
        uw = env.flow_velocity(pw, tcol[:, None])
        duw = env.flow_acceleration(pw, tcol[:, None])
        ul = np.einsum("tij,tkj->tki", Rt[:, i], uw)
        dul = np.einsum("tij,tkj->tki", Rt[:, i], duw)
        ds = (L * frac)[:, None] * w  # (N, k)
        if env.drag:
            g = V[:, i, None, 3:] - ul + np.cross(V[:, i, None, :3], pts)
            F = _strip_drag(S, g, ds, rho, nu, TRE, TCD)
            out["drag"][:, i] += _point_wrench(pts, F).sum(axis=-2)
            d, f = _drag_power(F, g, ul)
            power["dissipation"] += d
            power["flow"] += f
        dan = dul - (dul @ e)[..., None] * e
        Ffa = rho * Aa * ds[..., None] * dan
        if env.added_mass:
            Ffa = Ffa + ds[..., None] * (dul @ (mA / L).T)
        out["fa"][:, i] += _point_wrench(pts, Ffa).sum(axis=-2)
        if env.added_mass and not env.munk_moment:
            mid = p0 + sm[:, None] * e
            midw = np.einsum("tij,tj->ti", R[:, i], mid) + p[:, i]
            um = np.einsum("tij,tj->ti", Rt[:, i], env.flow_velocity(midw, tcol))
            gm = V[:, i, 3:] - um + np.cross(V[:, i, :3], mid)
            hm = frac[:, None] * (gm @ mA.T)
            out["munk"][:, i, :3] += np.cross(gm, hm)
    # the wetted part's buoyancy and centre, as hydro/field_nb.py: all wet -> the model's
    # volume and centre; partly wet -> the volume scaled, at the wetted axes' centroid shifted
    # by (the model's centre - the segments' centroid); no segments -> all or nothing at the CoB
    rhoV, cob = LH[:, L_RHOV], LH[:, L_COB : L_COB + 3]
    allwet = vb >= vfull * (1.0 - 1e-15)
    part = (vb > 0) & ~allwet
    shift = cob - fm / np.where(vfull > 0, vfull, 1.0)[:, None]
    c = np.where(part[..., None], bm / np.where(vb > 0, vb, 1.0)[..., None] + shift, cob)
    rv = np.where(allwet, rhoV, np.where(part, vb * rhoV / np.where(vfull > 0, vfull, 1), 0))
    noseg = vfull == 0.0
    if noseg.any():
        cobw = np.einsum("tnij,nj->tni", R, cob) + p
        s0c, s1c = wetted_interval(cobw, cobw, env, tcol[:, None])
        rv = np.where(noseg, np.where(s1c > s0c, rhoV, 0.0), rv)
        c = np.where(noseg[:, None], cob, c)
    if env.buoyancy:
        out["buoyancy"] = _point_wrench(c, -rv[..., None] * G)
    if env.added_mass:
        out["am"] = np.einsum("tnij,tnj->tni", DM, A)
        cw = np.einsum("tnij,tnj->tni", R, c) + p  # the wetted part's centre, world
        ub = np.einsum("tnij,tnj->tni", Rt, env.flow_velocity(cw, tcol[:, None]))
        zero3 = np.zeros((N, n, 3))
        Vr = V - np.concatenate([zero3, ub], axis=-1)
        vcxvr = np.concatenate([zero3, np.cross(ub, V[..., :3])], axis=-1)
        h = np.einsum("tnij,tnj->tni", DM, Vr)
        out["amc"] = _crf(Vr, h) - np.einsum("tnij,tnj->tni", DM, vcxvr) - out["munk"]
        power["flow"] += _kirchhoff_flow_power(DM, V, ub)
    return out, power


def hydro_breakdown(
    model: Model, q, qd, qdd, env, base=None, t=0.0, friction: bool = True
) -> HydroBreakdown:
    """τ (n,) or (N, n) for the motion q, q̇, q̈ in ``env`` on ``base`` at ``t``, split by
    effect (module docstring); the parts sum to ``inverse_dynamics`` with the same arguments."""
    return breakdown_and_power(model, q, qd, qdd, env, base, t, friction)[0]


def breakdown_and_power(
    model: Model, q, qd, qdd, env, base=None, t=0.0, friction: bool = True
) -> tuple[HydroBreakdown, FluidPower]:
    """``hydro_breakdown`` with the same arguments, and the fluid's power split into the drag's
    dissipation in the relative flow and the flow's power on the arm (FluidPower)."""
    from hydroarm.base_motion import as_base_motion
    from hydroarm.base_row import B_G, B_RV, B_UD, B_V0, B_VEC_LEN
    from hydroarm.dynamics.arrays import pack_arm
    from hydroarm.dynamics.rnea import rnea_batch_rigid
    from hydroarm.hydro.packing import E_FIELD, E_ON, hydro_arrays
    from hydroarm.kinematics.fk import chain_frames
    from hydroarm.plant.api import (
        as_environment,
        as_states,
        base_array,
        fluid_arrays,
        gravity_of,
        inverse_dynamics,
        joint_friction,
        sample_times,
    )
    from hydroarm.plant.compiled import rnea_details_batch

    (Q, QD, QDD), single = as_states(model, [("q", q), ("qd", qd), ("qdd", qdd)])
    N, n = Q.shape
    env = as_environment(env)
    bm = as_base_motion(base)
    _, hyd = fluid_arrays(model, env)
    vac = hydro_arrays(model, None)
    AB = pack_arm(model)
    B = base_array(bm, t, N, env)
    ts = sample_times(t, N)
    fext0 = np.zeros((N, n, 6))
    Z = np.zeros((N, n))
    # rigid parts with the compiled RNEA (checked against Pinocchio in the tests)
    still = slice(B_G, B_UD + B_VEC_LEN)  # gravity, current and its rate: zero
    Bi = B.copy()
    Bi[:, B_V0 : B_V0 + 6] = 0.0
    Bi[:, still] = 0.0
    inertia = np.empty((N, n))
    rnea_batch_rigid(AB, Q, Z, QDD, Bi, fext0, False, False, inertia)
    Bm = B.copy()
    Bm[:, still] = 0.0
    motion = np.empty((N, n))
    rnea_batch_rigid(AB, Q, QD, QDD, Bm, fext0, False, False, motion)
    Bg = np.zeros_like(B)
    Bg[:, B_G : B_G + B_VEC_LEN] = B[:, B_G : B_G + B_VEC_LEN]
    Bg[:, B_RV:] = B[:, B_RV:]  # the vehicle's pose and the time
    gravity = np.empty((N, n))
    rnea_batch_rigid(AB, Q, Z, Z, Bg, fext0, False, False, gravity)
    parts = {name: np.zeros((N, n)) for name in EFFECTS}
    parts["inertia"], parts["coriolis"], parts["gravity"] = inertia, motion - inertia, gravity
    if friction:
        parts["friction"] = joint_friction(model, QD)
    dissipation, flow, munk = np.zeros(N), np.zeros(N), np.zeros(N)
    LH, ENV = hyd[0], hyd[5]
    if ENV[E_ON] and ENV[E_FIELD]:
        Fj, Tall = chain_frames(model, Q)
        tau_k = np.empty((N, n))
        W, Rs, ps = np.empty((N, n, 6)), np.empty((N, n, 3, 3)), np.empty((N, n, 3))
        V, A = np.empty((N, n, 6)), np.empty((N, n, 6))
        rnea_details_batch(AB, vac, Q, QD, QDD, B, fext0, False, False, tau_k, W, Rs, ps, V, A)
        if bm.moving:
            poses = np.array([bm.state(float(tk)).pose for tk in ts])
        else:
            poses = np.broadcast_to(bm.state(0.0).pose, (N, 4, 4))
        Tw = np.einsum("tij,tnjk->tnik", poses, Tall)
        f, power = _field_parts(model, env, hyd, Tw, V, A, ts)
        dissipation = power["dissipation"]
        flow = power["flow"] + _power(V, f["fa"])
        munk = _power(V, f["munk"])
        parts["buoyancy"] = project(model, Fj, Tall, -f["buoyancy"])
        parts["added_mass"] = project(model, Fj, Tall, f["am"])
        parts["added_mass_coriolis"] = project(model, Fj, Tall, f["amc"])
        parts["fluid_acceleration"] = project(model, Fj, Tall, -f["fa"])
        parts["drag"] = project(model, Fj, Tall, -f["drag"])
    elif ENV[E_ON]:
        MA = LH[:, L_MA : L_MA + 36].reshape(n, 6, 6)
        MFK = LH[:, L_MFK : L_MFK + 36].reshape(n, 6, 6)
        rhoV, cob = LH[:, L_RHOV], LH[:, L_COB : L_COB + 3]
        Fj, Tall = chain_frames(model, Q)
        g_w = gravity_of(env)
        tau_k = np.empty((N, n))
        W, Rs, ps = np.empty((N, n, 6)), np.empty((N, n, 3, 3)), np.empty((N, n, 3))
        V, A = np.empty((N, n, 6)), np.empty((N, n, 6))
        rnea_details_batch(AB, vac, Q, QD, QDD, B, fext0, False, False, tau_k, W, Rs, ps, V, A)
        if bm.moving:
            Rv = np.array([bm.state(float(tk)).pose[:3, :3] for tk in ts])
        else:
            Rv = np.broadcast_to(bm.state(0.0).pose[:3, :3], (N, 3, 3))
        Rw = np.einsum("tij,tnjk->tnik", Rv, Tall[..., :3, :3])  # link axes in the world
        G = np.einsum("tnji,j->tni", Rw, g_w)
        if env.has_current:
            U = np.einsum("tnji,tj->tni", Rw, np.broadcast_to(env.current_velocity(ts), (N, 3)))
            Ud = np.einsum(
                "tnji,tj->tni", Rw, np.broadcast_to(env.current_acceleration(ts), (N, 3))
            )
        else:
            U = Ud = np.zeros((N, n, 3))
        if env.buoyancy:
            fb = _point_wrench(cob, -rhoV[:, None] * G)
            parts["buoyancy"] = project(model, Fj, Tall, -fb)
        zero3 = np.zeros((N, n, 3))
        vc = np.concatenate([zero3, U], axis=-1)
        ac = np.concatenate([zero3, Ud], axis=-1)
        Vr = V - vc
        vcxvr = np.concatenate([zero3, np.cross(U, V[..., :3])], axis=-1)  # v_c × v_r
        if env.added_mass:
            parts["added_mass"] = project(model, Fj, Tall, np.einsum("nij,tnj->tni", MA, A))
            h = np.einsum("nij,tnj->tni", MA, Vr)
            f_c = _crf(Vr, h) - np.einsum("nij,tnj->tni", MA, vcxvr)
            if not env.munk_moment:
                couples = munk_couples(model, hyd, V, U)
                f_c -= couples
                munk = _power(V, couples)
            parts["added_mass_coriolis"] = project(model, Fj, Tall, f_c)
            flow += _kirchhoff_flow_power(MA, V, U)
        f_fa = -np.einsum("nij,tnj->tni", MA + MFK, ac)
        parts["fluid_acceleration"] = project(model, Fj, Tall, f_fa)
        flow -= _power(V, f_fa)
        if env.drag:
            fd, dissipation, flow_drag = drag_wrenches(model, hyd, V, U)
            parts["drag"] = project(model, Fj, Tall, -fd)
            flow += flow_drag
    total = inverse_dynamics(model, Q, QD, QDD, env=env, base=bm, t=t, friction=friction)
    out = {name: (v[0] if single else v) for name, v in parts.items()}
    power = FluidPower(*(x[0] if single else x for x in (dissipation, flow, munk)))
    return HydroBreakdown(**out, total=total[0] if single else total), power
