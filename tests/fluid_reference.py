"""The fluid's wrench on every link, term by term, in plain NumPy from the formulas of
docs/hydrodynamics.md: the independent reference of the compiled stage (hydro/stage_nb.py).

Read from the model (model.packed, hydro/added_mass.py) and the environment (its NumPy flow
field, hydro/surface.py's NumPy clipping) only, never from the stage's packed buffer. Per
link i, in link coordinates about its origin, the stage's convention f_h = Σ terms:

- "buoyancy": −ρ V g at the centre of buoyancy (field mode: the wetted part's, see below);
- "fluid_acceleration": (M_A + M_FK) [0; u̇] (uniform); Σ_strips [(ρA + m'_A) u̇_f]_n ds at the
  strips' points (field mode: the Morison force on the wetted part);
- "added_mass_coriolis": M [0; u × ω] − v_r ×* M v_r (+ the Munk couples w_m × (L m'_A w_m)
  with munk_moment off), v_r = v − [0; u], M = M_A (field mode: the wetted M_A and the flow
  at the wetted part's centre of buoyancy);
- "added_mass_velocity": v ×* M v (what the augmented inertia computes and the stage adds back);
- "drag": strip theory, −½ ρ κ D C_d(Re)|w_n| w_n ds − ½ ρ π D C_f |w_a| w_a e ds;

and the powers (W): "dissipation" Σ −F·w (drag), "flow" Σ F·u_f + vᵀ f_fa +
[0; u × ω]ᵀ M [0; u], "munk" ωᵀ (the Munk couples).
"""

from __future__ import annotations

import numpy as np

from hydroarm.hydro.added_mass import (
    added_mass_matrices,
    froude_krylov_matrices,
    segment_spatial_inertia,
    strip_mass_per_length,
)
from hydroarm.hydro.drag_coefficient import cd_speed_np, finite_length_factor
from hydroarm.hydro.surface import wetted_interval
from hydroarm.model.model import DRAG_KINDS, Model

TERMS = ("buoyancy", "added_mass_coriolis", "fluid_acceleration", "drag", "added_mass_velocity")
POWERS = ("dissipation", "flow", "munk")
#: Gauss points per segment unless the model says (hydro/packing.py DEFAULT_POINTS)
POINTS = 6


def crf(v: np.ndarray, f: np.ndarray) -> np.ndarray:
    """v ×* f = [ω × n + v × f; ω × f]."""
    return np.concatenate([np.cross(v[:3], f[:3]) + np.cross(v[3:], f[3:]), np.cross(v[:3], f[3:])])


def point_wrench(p: np.ndarray, F: np.ndarray) -> np.ndarray:
    """[p × F; F]."""
    return np.concatenate([np.cross(p, F), F])


def field_mode(env) -> bool:
    return env.surface_z is not None or bool(env.waves) or env.current_profile is not None


def segments(model: Model, env) -> list[dict]:
    """Every segment's geometry, strips (fractions s and weights w of its length) and
    coefficients, from model.packed."""
    P = model.packed
    out = []
    for k in range(P.seg_link.shape[0]):
        p0, p1 = P.seg_start[k], P.seg_end[k]
        L = float(np.linalg.norm(p1 - p0))
        e = (p1 - p0) / L if L > 0 else np.array([0.0, 0.0, 1.0])
        D = float(P.seg_diameter[k])
        if P.seg_lumped[k]:
            s, w = np.array([0.5]), np.array([1.0])
        else:
            x, w = np.polynomial.legendre.leggauss(int(P.seg_points[k] or POINTS))
            s, w = 0.5 * (x + 1.0), 0.5 * w
        t0, t1 = P.seg_table[k]
        mA = (
            strip_mass_per_length(e, 0.5 * D, env.density, P.seg_ca[k], P.seg_ca_axial[k])
            if env.added_mass
            else np.zeros((3, 3))
        )
        out.append(
            dict(
                link=int(P.seg_link[k]), p0=p0, e=e, L=L, D=D, s=s, w=w, mA=mA,
                kind=DRAG_KINDS[int(P.seg_drag_kind[k])], cd=float(P.seg_cd[k]),
                tre=P.table_re[int(t0) : int(t1)], tcd=P.table_cd[int(t0) : int(t1)],
                kappa=float(finite_length_factor(L / D)) if P.seg_finite[k] and D > 0 else 1.0,
                skin=float(P.seg_skin[k]),
            )
        )  # fmt: skip
    return out


def strip_drag(sg: dict, g: np.ndarray, ds: np.ndarray, env) -> tuple[np.ndarray, np.ndarray]:
    """Drag forces (k, 3) on strips of lengths ds (k,) moving at g (k, 3) relative to the
    water, and their |w_n| (k,)."""
    rho, nu, D, e = env.density, env.viscosity, sg["D"], sg["e"]
    ga = g @ e
    gn = g - ga[:, None] * e
    sp = np.linalg.norm(gn, axis=-1)
    cs = cd_speed_np(sg["kind"], sp, D, nu, cd=sg["cd"], table_re=sg["tre"], table_cd=sg["tcd"])
    F = -(0.5 * rho * D * sg["kappa"]) * (ds * cs)[:, None] * gn
    F -= (0.5 * rho * np.pi * D * sg["skin"]) * (ds * np.abs(ga) * ga)[:, None] * e
    return F, sp


def _kirchhoff(M: np.ndarray, v: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """(M [0; u × ω] − v_r ×* M v_r, v ×* M v, [0; u × ω]ᵀ M [0; u])."""
    z = np.zeros(3)
    x = np.concatenate([z, np.cross(u, v[:3])])
    vr = v - np.concatenate([z, u])
    return M @ x - crf(vr, M @ vr), crf(v, M @ v), float(x @ M @ np.concatenate([z, u]))


def fluid_terms(model: Model, env, Tw: np.ndarray, V: np.ndarray, t: float) -> dict:
    """The reference at one state: link world poses Tw (n, 4, 4), twists V (n, 6) (link
    coordinates), time t. Returns {"terms": (n, 5, 6) in TERMS order, "powers": (n, 3) in
    POWERS order, "Iadd": (n, 6, 6) wetted added mass in field mode else None, "remax": (m,)}."""
    P = model.packed
    n = P.n
    rho, nu = env.density, env.viscosity
    field = field_mode(env)
    terms = np.zeros((n, len(TERMS), 6))
    powers = np.zeros((n, len(POWERS)))
    segs = segments(model, env)
    remax = np.zeros(len(segs))
    MA = added_mass_matrices(model, rho) if env.added_mass else np.zeros((n, 6, 6))
    MFK = froude_krylov_matrices(model, rho)
    rhoV, cob = rho * P.volume, P.cob
    Iadd = np.zeros((n, 6, 6)) if field else None
    g_w = np.asarray(env.gravity, dtype=float)
    B, AMC, FA, DR, MAV = range(5)
    for i in range(n):
        R, p, v = Tw[i, :3, :3], Tw[i, :3, 3], V[i]
        G = R.T @ g_w
        mine = [(k, sg) for k, sg in enumerate(segs) if sg["link"] == i]
        if not field:
            if env.has_current:
                u, ud = R.T @ env.current_velocity(t), R.T @ env.current_acceleration(t)
            else:
                u, ud = np.zeros(3), np.zeros(3)
            if env.buoyancy:
                terms[i, B] = point_wrench(cob[i], -rhoV[i] * G)
            ac = np.concatenate([np.zeros(3), ud])
            terms[i, FA] = (MA[i] + MFK[i]) @ ac
            if env.added_mass:
                terms[i, AMC], terms[i, MAV], powers[i, 1] = _kirchhoff(MA[i], v, u)
            for k, sg in mine:
                if env.added_mass and not env.munk_moment:
                    mid = sg["p0"] + 0.5 * sg["L"] * sg["e"]
                    wm = v[3:] - u + np.cross(v[:3], mid)
                    c = np.cross(wm, (sg["L"] * sg["mA"]) @ wm)
                    terms[i, AMC, :3] += c
                    powers[i, 2] += v[:3] @ c
                if not env.drag or sg["L"] == 0.0 or sg["D"] == 0.0:
                    continue
                pts = sg["p0"] + (sg["s"] * sg["L"])[:, None] * sg["e"]
                g = v[3:] - u + np.cross(v[:3], pts)
                F, sp = strip_drag(sg, g, sg["L"] * sg["w"], env)
                terms[i, DR] += point_wrench(pts, F).reshape(2, -1, 3).sum(axis=1).ravel()
                powers[i, 0] -= np.sum(F * g)
                powers[i, 1] += np.sum(F @ u)
                remax[k] = sp.max() * sg["D"] / nu if nu > 0 else 0.0
            powers[i, 1] += v @ terms[i, FA]
            continue
        # field mode: each segment's wetted part [s0, s1]
        vb, bm, vfull, fm = 0.0, np.zeros(3), 0.0, np.zeros(3)
        for k, sg in mine:
            L, D, e, p0 = sg["L"], sg["D"], sg["e"], sg["p0"]
            if L == 0.0 or D == 0.0:
                continue
            A = 0.25 * np.pi * D * D
            vfull += rho * A * L
            fm += rho * A * L * (p0 + 0.5 * L * e)
            s0, s1 = wetted_interval(R @ p0 + p, R @ (p0 + L * e) + p, env, t)
            s0, s1 = float(s0), float(s1)
            if s1 <= s0:
                continue
            frac = s1 - s0
            if env.added_mass:
                Iadd[i] += segment_spatial_inertia(p0 + s0 * L * e, p0 + s1 * L * e, sg["mA"])
            sm = 0.5 * (s0 + s1) * L
            vb += rho * A * L * frac
            bm += rho * A * L * frac * (p0 + sm * e)
            pts = p0 + (L * (s0 + frac * sg["s"]))[:, None] * e
            pw = pts @ R.T + p
            ul = env.flow_velocity(pw, t) @ R
            dul = env.flow_acceleration(pw, t) @ R
            ds = L * frac * sg["w"]
            if env.drag:
                g = v[3:] - ul + np.cross(v[:3], pts)
                F, sp = strip_drag(sg, g, ds, env)
                terms[i, DR] += np.concatenate([np.cross(pts, F).sum(0), F.sum(0)])
                powers[i, 0] -= np.sum(F * g)
                powers[i, 1] += np.sum(F * ul)
                remax[k] = sp.max() * D / nu if nu > 0 else 0.0
            Ffa = rho * A * ds[:, None] * (dul - (dul @ e)[:, None] * e) + ds[:, None] * (
                dul @ sg["mA"].T
            )
            terms[i, FA] += np.concatenate([np.cross(pts, Ffa).sum(0), Ffa.sum(0)])
            if env.added_mass and not env.munk_moment:
                mid = p0 + sm * e
                um = R.T @ env.flow_velocity(R @ mid + p, t)
                wm = v[3:] - um + np.cross(v[:3], mid)
                c = np.cross(wm, frac * (L * sg["mA"]) @ wm)
                terms[i, AMC, :3] += c
                powers[i, 2] += v[:3] @ c
        # the wetted part's buoyancy and its centre (docs/hydrodynamics.md, "Free surface")
        c = cob[i].copy()
        if vfull == 0.0:
            cw = R @ c + p
            s0, s1 = wetted_interval(cw, cw, env, t)
            rv = rhoV[i] if float(s1) > float(s0) else 0.0
        elif vb >= vfull * (1.0 - 1e-15):
            rv = rhoV[i]
        elif vb > 0.0:
            c = bm / vb + (cob[i] - fm / vfull)
            rv = vb / vfull * rhoV[i]
        else:
            rv = 0.0
        if env.buoyancy and rv > 0.0:
            terms[i, B] = point_wrench(c, -rv * G)
        if env.added_mass:
            ub = R.T @ env.flow_velocity(R @ c + p, t)
            amc, terms[i, MAV], kf = _kirchhoff(Iadd[i], v, ub)
            terms[i, AMC] += amc
            powers[i, 1] += kf
        powers[i, 1] += v @ terms[i, FA]
    return {"terms": terms, "powers": powers, "Iadd": Iadd, "remax": remax}
