"""τ split by physical effect: ``hydro_breakdown``.

Each effect is a set of link wrenches f_i (what the joints must supply, link coordinates about
the link origins); its torque is the recursions' backward pass τ_j = S_jᵀ Σ_{i≥j} ʲX_iᵀ f_i,
evaluated here with NumPy from the link poses (fk) and motion (rnea_details). The fluid wrenches
are computed here from the formulas of DESIGN.md §4 independently of the compiled kernel
(hydro/wrench_nb.py), so the sum of the parts equal to inverse_dynamics' τ is a real check:

- inertia: I_RB a⁰ (+ armature q̈), a⁰ the link accelerations with q̇ = 0 and v₀ = 0;
- coriolis: the rest of the rigid motion terms, I_RB (a − a⁰) + v ×* I_RB v;
- gravity: −weight; buoyancy: −(ρ V (−g)) at the centre of buoyancy;
- added_mass: M_A a;  added_mass_coriolis: v_r ×* M_A v_r − M_A (v_c × v_r) (Munk couples taken
  out when the environment's munk_moment is off);
- fluid_acceleration: −(M_A + M_FK) a_c;  drag: −(strip-theory drag);  friction.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from hydroarm.hydro.packing import (
    L_MA,
    L_MFK,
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


def drag_wrenches(model: Model, hyd, V: np.ndarray, U: np.ndarray) -> np.ndarray:
    """Strip-theory drag wrenches (N, n, 6) on the links (link coordinates) for link twists V
    (N, n, 6) and the current U (N, n, 3) in link coordinates (NumPy; see hydro/wrench_nb.py)."""
    from hydroarm.hydro.drag_coefficient import cd_speed_np

    LH, SH, QP, TRE, TCD, ENV = hyd[:6]
    rho, nu = ENV[0], ENV[1]
    P = model.packed
    out = np.zeros(V.shape[:-1] + (6,))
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
        ga = g @ e
        gn = g - ga[..., None] * e
        sp = np.linalg.norm(gn, axis=-1)
        kind = DRAG_KINDS[int(S[S_KIND])]
        t0, t1 = int(S[S_T0]), int(S[S_T1])
        cs = cd_speed_np(kind, sp, D, nu, cd=S[S_CD], table_re=TRE[t0:t1], table_cd=TCD[t0:t1])
        Fp = -(0.5 * rho * D * S[S_KAPPA] * L) * (w * cs)[..., None] * gn
        Fp -= (0.5 * rho * np.pi * D * S[S_SKIN] * L) * (w * np.abs(ga) * ga)[..., None] * e
        out[:, i] += _point_wrench(p, Fp).sum(axis=-2)
    return out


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


def hydro_breakdown(
    model: Model, q, qd, qdd, env, base=None, t=0.0, friction: bool = True
) -> HydroBreakdown:
    """τ (n,) or (N, n) for the motion q, q̇, q̈ in ``env`` on ``base`` at ``t``, split by
    effect (module docstring); the parts sum to ``inverse_dynamics`` with the same arguments."""
    from hydroarm.base_motion import as_base_motion
    from hydroarm.dynamics.api import (
        _fluid,
        _states,
        as_environment,
        base_array,
        gravity_of,
        inverse_dynamics,
        joint_friction,
        sample_times,
    )
    from hydroarm.dynamics.packing import kernel_rows
    from hydroarm.dynamics.rnea import rnea_batch, rnea_details_batch
    from hydroarm.hydro.packing import hydro_arrays
    from hydroarm.kinematics.fk import _chain

    (Q, QD, QDD), single = _states(model, [("q", q), ("qd", qd), ("qdd", qdd)])
    N, n = Q.shape
    env = as_environment(env)
    bm = as_base_motion(base)
    _, hyd = _fluid(model, env)
    vac = hydro_arrays(model, None)
    rows = kernel_rows(model)
    B = base_array(bm, t, N, env)
    ts = sample_times(t, N)
    fext0 = np.zeros((N, n, 6))
    Z = np.zeros((N, n))
    # rigid parts with the compiled RNEA (checked against Pinocchio in the tests)
    Bi = B.copy()
    Bi[:, :6] = 0.0
    Bi[:, 12:21] = 0.0
    inertia = np.empty((N, n))
    rnea_batch(rows, Q, Z, QDD, Bi, fext0, False, False, vac, inertia)
    Bm = B.copy()
    Bm[:, 12:21] = 0.0
    motion = np.empty((N, n))
    rnea_batch(rows, Q, QD, QDD, Bm, fext0, False, False, vac, motion)
    Bg = np.zeros_like(B)
    Bg[:, 12:15] = B[:, 12:15]
    Bg[:, 21:] = B[:, 21:]
    gravity = np.empty((N, n))
    rnea_batch(rows, Q, Z, Z, Bg, fext0, False, False, vac, gravity)
    parts = {name: np.zeros((N, n)) for name in EFFECTS}
    parts["inertia"], parts["coriolis"], parts["gravity"] = inertia, motion - inertia, gravity
    if friction:
        parts["friction"] = joint_friction(model, QD)
    LH, ENV = hyd[0], hyd[5]
    if ENV[6]:
        MA = LH[:, L_MA : L_MA + 36].reshape(n, 6, 6)
        MFK = LH[:, L_MFK : L_MFK + 36].reshape(n, 6, 6)
        rhoV, cob = LH[:, 72], LH[:, 73:76]
        Fj, Tall = _chain(model, Q)
        g_w = gravity_of(env)
        tau_k = np.empty((N, n))
        W, Rs, ps = np.empty((N, n, 6)), np.empty((N, n, 3, 3)), np.empty((N, n, 3))
        V, A = np.empty((N, n, 6)), np.empty((N, n, 6))
        rnea_details_batch(rows, Q, QD, QDD, B, fext0, False, False, vac, tau_k, W, Rs, ps, V, A)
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
                f_c -= munk_couples(model, hyd, V, U)
            parts["added_mass_coriolis"] = project(model, Fj, Tall, f_c)
        f_fa = -np.einsum("nij,tnj->tni", MA + MFK, ac)
        parts["fluid_acceleration"] = project(model, Fj, Tall, f_fa)
        if env.drag:
            parts["drag"] = project(model, Fj, Tall, -drag_wrenches(model, hyd, V, U))
    total = inverse_dynamics(model, Q, QD, QDD, env=env, base=bm, t=t, friction=friction)
    out = {name: (v[0] if single else v) for name, v in parts.items()}
    return HydroBreakdown(**out, total=total[0] if single else total)
