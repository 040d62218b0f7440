"""The fluid as one compiled force stage: ``fluid_stage`` and ``fluid_inertia``.

After the kinematics pass, for one state, the stage adds into fext[i] the fluid's external
wrench on every link i (link coordinates, about the link origin) and, when the fluid's added
mass varies with the state (field mode: a free surface, waves or a current profile, where
only the wetted part counts), writes Iadd[i] = M_A,wet and returns True. Otherwise it returns
False: the constant M_A is in the arm's inertias (``constant_added_mass`` gives it to the
packing). The recursions compute (I + M_A) a + v ×* (I + M_A) v, so the stage adds the part
of the fluid's wrench that is not in the inertia (docs/hydrodynamics.md),

    f_h = f_fluid + M_A a + v ×* M_A v
        = (M_A + M_FK) [0; u̇]                         fluid acceleration  (T_FLUID_ACCELERATION)
          + M_A [0; u × ω] − v_r ×* M_A v_r [+ Munk]  added-mass velocity (T_ADDED_MASS_CORIOLIS)
          + v ×* M_A v                                 the inertia's own   (T_ADDED_MASS_VELOCITY)
          + f_buoyancy + f_drag                        (T_BUOYANCY, T_DRAG)

with v_r = v − [0; u], u, u̇ the current and its world-frame rate in link coordinates; it
needs only the link velocity. [+ Munk]: with munk_moment off, each segment's potential-flow
couple w_m × (L m'_A w_m) (w_m its midpoint's velocity relative to the water) is added back
(taken out of −v_r ×* M_A v_r). Buoyancy −ρV g at the centre of buoyancy. Drag: strip theory
with the cross-flow principle, per Gauss point dF = −½ ρ κ D C_d(Re) |w_n| w_n ds, plus the
axial skin friction −½ ρ π D C_f |w_a| w_a e ds; the largest Re per segment goes to REMAX.

Uniform flow (no surface, no waves, no profile): u = R0ᵀ base[B_U] per link (R0 the link's
rotation in the mounting frame), no flow evaluation per point, no clipping. Field mode: per
segment the wetted part [s0, s1] of its axis (hydro/surface.py), over it the wetted added mass
(two Gauss points: exact), buoyancy, and per Gauss point the local flow (hydro/flow_nb.py
flow_at at the world point, time base[B_T]) for drag and the Morison force
[(ρA + m'_A) u̇_f]_n ds (T_FLUID_ACCELERATION); the velocity terms take the flow u_b at the
centre of buoyancy of the link's wetted part. The wetted part's buoyancy: fully wet, the
model's (volume, centre), overrides included; partly wet, the segments' wetted volume scaled
by the model's volume / the segments' volume, at the wetted axes' centroid shifted by (the
model's centre − the segments' centroid), so a `buoyancy_center` override is continuous
across the surface; a link without segments has all or nothing by whether its centre is
under the local surface.

Terms (``terms`` True): FT[i, T_*] (NTERMS, 6) the same f_h split as above (they sum to it
to round-off) and FP[i, P_*] (NPOWER,) W, link i's powers for the energy balance
(hydro/breakdown.py FluidPower): P_DISSIPATION Σ −F·w over the drag strips (w relative to the
local water); P_FLOW the moving water's power Σ F·u_f (drag) + vᵀ FT[T_FLUID_ACCELERATION]
+ [0; u × ω]ᵀ M_A [0; u]; P_MUNK ωᵀ (the Munk couples added back), 0 with the moment on.

Imports hydroarm.hydro's own modules, hydroarm.base_row and hydroarm.jit only (never
hydroarm.dynamics or hydroarm.plant).
"""

from __future__ import annotations

import math

from hydroarm.base_row import B_PV, B_RV, B_T, B_U, B_UD
from hydroarm.hydro.drag_coefficient import cd_speed
from hydroarm.hydro.flow_nb import flow_at
from hydroarm.hydro.fluid_arrays import (
    E_AM,
    E_BUOY,
    E_DRAG,
    E_FIELD,
    E_MUNK,
    E_NU,
    E_ON,
    E_RHO,
    NPOWER,
    NTERMS,
    fluid_model,
)
from hydroarm.hydro.surface import wet_interval
from hydroarm.jit import kernel

#: the terms of f_h (module docstring), rows of FT[i]
T_BUOYANCY, T_ADDED_MASS_CORIOLIS, T_FLUID_ACCELERATION, T_DRAG, T_ADDED_MASS_VELOCITY = range(5)
#: the per-link powers, entries of FP[i]
P_DISSIPATION, P_FLOW, P_MUNK = range(3)
assert NTERMS == 5 and NPOWER == 3

#: two Gauss-Legendre points on [0, 1] (the wetted added mass: exact for the quadratic Φᵀ m Φ)
_G2 = (0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0))


@kernel
def white_speed(s, g, w1, w2):
    """White's (1991) C_d(Re)·s with Re = g s and the per-segment constants w1 = 6.8 g^-0.89,
    w2 = 1.96 g^-0.5 (hydro/fluid_arrays.py): 1.18 s + w1 s^0.11 + w2 √s − 0.0004 Re s/(1 +
    3.64e-7 Re²); drag_coefficient.cd_speed's number for kind 0, with one power fewer."""
    if s == 0.0:
        return 0.0
    re = g * s
    return 1.18 * s + w1 * s**0.11 + w2 * math.sqrt(s) - 0.0004 * re * s / (1.0 + 3.64e-7 * re * re)


@kernel
def strip_drag(gx, gy, gz, ex, ey, ez, kind, cd, wg, w1, w2, TRE, TCD, t0, t1, D, cn, ca, nu):
    """(fx, fy, fz, |w_n|): the drag force of one strip of a segment (axis e, C_d kind and
    constant, White's g, w1, w2, its table rows [t0, t1) of TRE/TCD, diameter D; fields of
    hydro/fluid_arrays.py), link coordinates, for its velocity relative to the water w =
    (gx, gy, gz): −cn C_d(Re)|w_n| w_n − ca |w_a| w_a e, cn = ½ ρ κ D ds, ca = ½ ρ π D C_f ds.
    Scalars and the two tables only: called per strip."""
    ga = gx * ex + gy * ey + gz * ez
    nx, ny, nz = gx - ga * ex, gy - ga * ey, gz - ga * ez
    sp = math.sqrt(nx * nx + ny * ny + nz * nz)
    if kind == 0 and wg > 0.0:
        cds = white_speed(sp, wg, w1, w2)
    else:
        cds = cd_speed(kind, cd, TRE, TCD, t0, t1, sp, D, nu)
    c = -cn * cds
    fa = -ca * abs(ga) * ga
    return c * nx + fa * ex, c * ny + fa * ey, c * nz + fa * ez, sp


@kernel
def point_velocity(rx, ry, rz, w0, w1, w2, px, py, pz):
    """The velocity v_r + ω × p of the point p of a link whose twist relative to the water is
    [ω; v_r], as three scalars (link coordinates)."""
    return rx + w1 * pz - w2 * py, ry + w2 * px - w0 * pz, rz + w0 * py - w1 * px


@kernel
def _lin(M, x, y, z):
    """M (6, 6) @ [0, 0, 0, x, y, z] as six scalars."""
    return (
        M[0, 3] * x + M[0, 4] * y + M[0, 5] * z,
        M[1, 3] * x + M[1, 4] * y + M[1, 5] * z,
        M[2, 3] * x + M[2, 4] * y + M[2, 5] * z,
        M[3, 3] * x + M[3, 4] * y + M[3, 5] * z,
        M[4, 3] * x + M[4, 4] * y + M[4, 5] * z,
        M[5, 3] * x + M[5, 4] * y + M[5, 5] * z,
    )


@kernel
def _mat6_vec(M, x, out):
    """out = M (6, 6) x (6,)."""
    for r in range(6):
        s = 0.0
        for c in range(6):
            s += M[r, c] * x[c]
        out[r] = s


@kernel
def _crf_add(w0, w1, w2, v0, v1, v2, h, out, sign):
    """out += sign · ([ω; v] ×* h) = sign · [ω × h_n + v × h_f; ω × h_f]."""
    out[0] += sign * (w1 * h[2] - w2 * h[1] + v1 * h[5] - v2 * h[4])
    out[1] += sign * (w2 * h[0] - w0 * h[2] + v2 * h[3] - v0 * h[5])
    out[2] += sign * (w0 * h[1] - w1 * h[0] + v0 * h[4] - v1 * h[3])
    out[3] += sign * (w1 * h[5] - w2 * h[4])
    out[4] += sign * (w2 * h[3] - w0 * h[5])
    out[5] += sign * (w0 * h[4] - w1 * h[3])


@kernel
def _add_point_force(out, px, py, pz, fx, fy, fz):
    """out (6,) += [p × F; F]."""
    out[0] += py * fz - pz * fy
    out[1] += pz * fx - px * fz
    out[2] += px * fy - py * fx
    out[3] += fx
    out[4] += fy
    out[5] += fz


@kernel
def link_poses(parent, R, p, base, world, Rw, pw):
    """(Rw[i], pw[i]) = every link's pose, parents first: in the world (the vehicle's pose
    base[B_RV], base[B_PV] ∘ the mounting-frame pose) if ``world``, else in the mounting frame;
    R, p (n, 3, 3), (n, 3) the joint transforms ^{λ(i)}T_i."""
    for i in range(parent.shape[0]):
        j = int(parent[i])
        Ri, pi = R[i], p[i]
        for r in range(3):
            if j >= 0:
                a0, a1, a2 = Rw[j, r, 0], Rw[j, r, 1], Rw[j, r, 2]
                q = pw[j, r]
            elif world:
                a0, a1, a2 = base[B_RV + 3 * r], base[B_RV + 3 * r + 1], base[B_RV + 3 * r + 2]
                q = base[B_PV + r]
            else:
                a0, a1, a2 = 1.0 if r == 0 else 0.0, 1.0 if r == 1 else 0.0, 1.0 if r == 2 else 0.0
                q = 0.0
            pw[i, r] = q + (a0 * pi[0] + a1 * pi[1] + a2 * pi[2])
            for c in range(3):
                Rw[i, r, c] = a0 * Ri[0, c] + a1 * Ri[1, c] + a2 * Ri[2, c]


@kernel
def _world_point(Rw, pw, px, py, pz):
    """The world coordinates of the link point p of a link at world pose (Rw, pw)."""
    return (
        pw[0] + Rw[0, 0] * px + Rw[0, 1] * py + Rw[0, 2] * pz,
        pw[1] + Rw[1, 0] * px + Rw[1, 1] * py + Rw[1, 2] * pz,
        pw[2] + Rw[2, 0] * px + Rw[2, 1] * py + Rw[2, 2] * pz,
    )


@kernel
def _to_link(Rw, x, out):
    """out = Rwᵀ x: a world (or mounting-frame) vector in link coordinates."""
    for k in range(3):
        out[k] = Rw[0, k] * x[0] + Rw[1, k] * x[1] + Rw[2, k] * x[2]


@kernel
def _flow_link(FLOW, uw, duw, ul, dul, Rw, pw, px, py, pz, t):
    """ul, dul (3,) = the flow's velocity and acceleration at link point p, link coordinates,
    for a link at world pose (Rw, pw); uw, duw (3,) scratch (world)."""
    xw, yw, zw = _world_point(Rw, pw, px, py, pz)
    flow_at(xw, yw, zw, t, FLOW, uw, duw)
    _to_link(Rw, uw, ul)
    _to_link(Rw, duw, dul)


@kernel
def segment_wet_interval(p0x, p0y, p0z, ex, ey, ez, L, Rw, pw, t, FLOW):
    """(s0, s1): the wetted part of the segment from link point p0 along e for L of a link at
    world pose (Rw, pw), as fractions of its length."""
    ax, ay, az = _world_point(Rw, pw, p0x, p0y, p0z)
    bx, by, bz = _world_point(Rw, pw, p0x + L * ex, p0y + L * ey, p0z + L * ez)
    return wet_interval(ax, ay, az, bx, by, bz, t, FLOW)


@kernel
def _add_strip_mass(dM, px, py, pz, m, w):
    """dM += w Φ(p)ᵀ m Φ(p), Φ = [−[p]×, I], m (3, 3): a strip's added mass at point p."""
    P = ((0.0, -pz, py), (pz, 0.0, -px), (-py, px, 0.0))  # [p]×
    for r in range(3):
        for c in range(3):
            pm = 0.0  # (P m)[r, c]
            mp = 0.0  # (m P)[r, c]
            pmp = 0.0  # (P m P)[r, c]
            for k in range(3):
                pm += P[r][k] * m[k, c]
                mp += m[r, k] * P[k][c]
                s = 0.0
                for j in range(3):
                    s += P[r][j] * m[j, k]
                pmp += s * P[k][c]
            dM[r, c] -= w * pmp
            dM[r, 3 + c] += w * pm
            dM[3 + r, c] -= w * mp
            dM[3 + r, 3 + c] += w * m[r, c]


@kernel
def link_wet_added_mass(k0, k1, p0, e, L, D, LmA, FLOW, Rw, pw, t, dM):
    """dM (6, 6) = the added mass of the wetted parts of segments [k0, k1) (fields of
    hydro/fluid_arrays.py; 0 with added mass off, LmA = 0) of a link at world pose (Rw, pw),
    link coordinates."""
    for r in range(6):
        for c in range(6):
            dM[r, c] = 0.0
    for k in range(k0, k1):
        if L[k] == 0.0 or D[k] == 0.0:
            continue
        s0, s1 = segment_wet_interval(
            p0[k, 0], p0[k, 1], p0[k, 2], e[k, 0], e[k, 1], e[k, 2], L[k], Rw, pw, t, FLOW
        )
        if s1 <= s0:
            continue
        for gk in range(2):
            sg = L[k] * (s0 + (s1 - s0) * _G2[gk])
            _add_strip_mass(
                dM, p0[k, 0] + sg * e[k, 0], p0[k, 1] + sg * e[k, 1], p0[k, 2] + sg * e[k, 2],
                LmA[k], 0.5 * (s1 - s0),
            )  # fmt: skip


@kernel
def _wet_added_mass(fl, i, Rw, pw, t, dM):
    """dM = link i's wetted added mass (link_wet_added_mass on its fields of fl)."""
    k0 = int(fl.seg0[i])
    k1 = int(fl.seg1[i]) if fl.ENV[E_AM] != 0.0 else k0  # added mass off: none
    link_wet_added_mass(k0, k1, fl.p0, fl.e, fl.L, fl.D, fl.LmA, fl.FLOW, Rw, pw, t, dM)


@kernel
def fluid_inertia(FB, parent, base, R, p, Iadd, field):
    """Iadd[i] = every link's wetted added mass (field mode) and True; False, Iadd untouched,
    when the added mass is constant (in the arm's inertias) or there is no fluid. FB the
    fluid buffer, ``field`` its field_switch (None: not field mode, nothing compiled)."""
    fl = fluid_model(FB)
    if fl.ENV[E_ON] == 0.0 or fl.ENV[E_FIELD] == 0.0:
        return False
    if field is None:  # a caller that did not pass field_switch(FB): refuse loudly
        Iadd[0, 0, 0] = math.nan
        return True
    link_poses(parent, R, p, base, True, fl.Rw, fl.pw)
    for i in range(parent.shape[0]):
        _wet_added_mass(fl, i, fl.Rw[i], fl.pw[i], base[B_T], Iadd[i])
    return True


@kernel
def _uniform_terms(MA, MFK, v, u0, u1, u2, d0, d1, d2, am, drag, munk, FT, FP, x, h):
    """FT (NTERMS, 6), FP (NPOWER,): the terms and powers of a link in a uniform current u with
    rate u̇ (link coordinates), its buoyancy already in FT[T_BUOYANCY], its drag wrench
    ``drag`` (6-tuple) and Munk couples ``munk`` (3-tuple) summed by the caller; x, h (6,)
    scratch."""
    w0, w1, w2 = v[0], v[1], v[2]
    rx, ry, rz = v[3] - u0, v[4] - u1, v[5] - u2
    f0, f1, f2, f3, f4, f5 = drag
    m0, m1, m2 = munk
    for r in range(NTERMS):
        if r != T_BUOYANCY:
            for c in range(6):
                FT[r, c] = 0.0
    DR = FT[T_DRAG]
    DR[0], DR[1], DR[2], DR[3], DR[4], DR[5] = f0, f1, f2, f3, f4, f5
    FA, AMC, MAV = FT[T_FLUID_ACCELERATION], FT[T_ADDED_MASS_CORIOLIS], FT[T_ADDED_MASS_VELOCITY]
    y0, y1, y2, y3, y4, y5 = _lin(MFK, d0, d1, d2)
    FA[0], FA[1], FA[2], FA[3], FA[4], FA[5] = y0, y1, y2, y3, y4, y5
    kirchhoff = 0.0
    if am:
        y0, y1, y2, y3, y4, y5 = _lin(MA, d0, d1, d2)
        FA[0] += y0
        FA[1] += y1
        FA[2] += y2
        FA[3] += y3
        FA[4] += y4
        FA[5] += y5
        kirchhoff = _kirchhoff_terms(MA, v, u0, u1, u2, AMC, MAV, x, h)
        AMC[0] += m0
        AMC[1] += m1
        AMC[2] += m2
    FP[P_DISSIPATION] = -(w0 * f0 + w1 * f1 + w2 * f2 + rx * f3 + ry * f4 + rz * f5)
    FP[P_FLOW] = u0 * f3 + u1 * f4 + u2 * f5 + kirchhoff
    for c in range(6):
        FP[P_FLOW] += v[c] * FA[c]
    FP[P_MUNK] = w0 * m0 + w1 * m1 + w2 * m2


@kernel
def _kirchhoff_terms(M, v, u0, u1, u2, AMC, MAV, x, h):
    """AMC += M [0; u × ω] − v_r ×* M v_r and MAV += v ×* M v, v_r = v − [0; u] (M the link's
    added mass, 6 × 6); returns the flow's power through them, [0; u × ω]ᵀ M [0; u]. x, h
    (6,) scratch."""
    w0, w1, w2 = v[0], v[1], v[2]
    x[0], x[1], x[2] = 0.0, 0.0, 0.0
    x[3], x[4], x[5] = u1 * w2 - u2 * w1, u2 * w0 - u0 * w2, u0 * w1 - u1 * w0
    _mat6_vec(M, x, h)
    for r in range(6):
        AMC[r] += h[r]
    c3, c4, c5 = _lin(M, u0, u1, u2)[3:]
    power = x[3] * c3 + x[4] * c4 + x[5] * c5
    _mat6_vec(M, v, h)
    _crf_add(w0, w1, w2, v[3], v[4], v[5], h, MAV, 1.0)
    for r in range(3):
        x[r] = v[r]
    x[3], x[4], x[5] = v[3] - u0, v[4] - u1, v[5] - u2
    _mat6_vec(M, x, h)
    _crf_add(w0, w1, w2, x[3], x[4], x[5], h, AMC, -1.0)
    return power


@kernel
def _field_stage(fl, parent, base, R, p, v, g, fext, Iadd, terms, FT, FP):
    """fluid_stage in field mode (its arguments): the world poses, then per link i at its world
    pose (fl.Rw[i], fl.pw[i]): fext[i] += f_h, Iadd[i] = the wetted added mass, FT[i], FP[i]
    its terms if ``terms``. Updates REMAX."""
    link_poses(parent, R, p, base, True, fl.Rw, fl.pw)
    tt = base[B_T]
    for i in range(parent.shape[0]):
        it = i if terms else 0
        vi, gi, fi, dMi, FTi, FPi = v[i], g[i], fext[i], Iadd[i], FT[it], FP[it]
        ENV = fl.ENV
        rho = ENV[E_RHO]
        nu = ENV[E_NU]
        am = ENV[E_AM] != 0.0
        Rw, pw = fl.Rw[i], fl.pw[i]
        TT, PP, ul, dul, uw, duw, FLOW = fl.TT, fl.PP, fl.ul, fl.dul, fl.uw, fl.duw, fl.FLOW
        TRE, TCD = fl.TRE, fl.TCD
        for r in range(NTERMS):
            for c in range(6):
                TT[r, c] = 0.0
        for r in range(NPOWER):
            PP[r] = 0.0
        DR, FA, AMC = TT[T_DRAG], TT[T_FLUID_ACCELERATION], TT[T_ADDED_MASS_CORIOLIS]
        k0 = int(fl.seg0[i])
        k1 = int(fl.seg1[i]) if am else k0  # added mass off: none
        link_wet_added_mass(k0, k1, fl.p0, fl.e, fl.L, fl.D, fl.LmA, FLOW, Rw, pw, tt, dMi)
        wx, wy, wz = vi[0], vi[1], vi[2]
        vb = 0.0  # ρ V_wet of the segments, and its moment
        bmx, bmy, bmz = 0.0, 0.0, 0.0
        vfull = 0.0  # ρ V of the whole segments, and its moment
        fmx, fmy, fmz = 0.0, 0.0, 0.0
        for k in range(int(fl.seg0[i]), int(fl.seg1[i])):
            L = fl.L[k]
            D = fl.D[k]
            if L == 0.0 or D == 0.0:
                continue
            ex, ey, ez = fl.e[k, 0], fl.e[k, 1], fl.e[k, 2]
            p0x, p0y, p0z = fl.p0[k, 0], fl.p0[k, 1], fl.p0[k, 2]
            s0, s1 = segment_wet_interval(p0x, p0y, p0z, ex, ey, ez, L, Rw, pw, tt, FLOW)
            A = 0.25 * math.pi * D * D
            rv = rho * A * L
            vfull += rv
            fmx += rv * (p0x + 0.5 * L * ex)
            fmy += rv * (p0y + 0.5 * L * ey)
            fmz += rv * (p0z + 0.5 * L * ez)
            if s1 <= s0:
                continue
            Lw = L * (s1 - s0)
            mA = fl.LmA[k]  # L m'_A
            sm = L * 0.5 * (s0 + s1)  # the wetted part's buoyancy at the middle of its axis
            rv = rho * A * Lw
            vb += rv
            bmx += rv * (p0x + sm * ex)
            bmy += rv * (p0y + sm * ey)
            bmz += rv * (p0z + sm * ez)
            # strips on the wetted part: drag and the Morison fluid-acceleration force
            cn = 0.5 * rho * D * fl.kappa[k] * Lw
            ca = 0.5 * rho * math.pi * D * fl.skin[k] * Lw
            kind, cdc, t0, t1 = int(fl.kind[k]), fl.cd[k], int(fl.t0[k]), int(fl.t1[k])
            wg, wh1, wh2 = fl.wg[k], fl.w1[k], fl.w2[k]
            q0 = int(fl.qoff[k])
            remax = fl.REMAX[k]
            for j in range(q0, q0 + int(fl.npts[k])):
                s = L * (s0 + (s1 - s0) * fl.QP[j, 0])
                wgt = fl.QP[j, 1]
                px, py, pz = p0x + s * ex, p0y + s * ey, p0z + s * ez
                _flow_link(FLOW, uw, duw, ul, dul, Rw, pw, px, py, pz, tt)
                if ENV[E_DRAG] != 0.0:
                    gx = vi[3] - ul[0] + wy * pz - wz * py
                    gy = vi[4] - ul[1] + wz * px - wx * pz
                    gz = vi[5] - ul[2] + wx * py - wy * px
                    fx, fy, fz, sp = strip_drag(
                        gx, gy, gz, ex, ey, ez, kind, cdc, wg, wh1, wh2, TRE, TCD, t0, t1, D,
                        cn * wgt, ca * wgt, nu,
                    )  # fmt: skip
                    if nu > 0.0:
                        re = sp * D / nu
                        if re > remax:
                            remax = re
                    _add_point_force(DR, px, py, pz, fx, fy, fz)
                    PP[P_DISSIPATION] -= fx * gx + fy * gy + fz * gz
                    PP[P_FLOW] += fx * ul[0] + fy * ul[1] + fz * ul[2]
                # Morison: [(ρA + m'_A) u̇]_n ds; m'_A = (L m'_A)/L
                da = dul[0] * ex + dul[1] * ey + dul[2] * ez
                c = rho * A * Lw * wgt
                fx = c * (dul[0] - da * ex)
                fy = c * (dul[1] - da * ey)
                fz = c * (dul[2] - da * ez)
                if am:
                    c = (s1 - s0) * wgt
                    fx += c * (mA[0, 0] * dul[0] + mA[0, 1] * dul[1] + mA[0, 2] * dul[2])
                    fy += c * (mA[1, 0] * dul[0] + mA[1, 1] * dul[1] + mA[1, 2] * dul[2])
                    fz += c * (mA[2, 0] * dul[0] + mA[2, 1] * dul[1] + mA[2, 2] * dul[2])
                _add_point_force(FA, px, py, pz, fx, fy, fz)
            fl.REMAX[k] = remax
            if am and ENV[E_MUNK] == 0.0:
                # the wetted part's Munk couple w_m × (L_w m'_A w_m), w_m at its middle
                mx, my, mz = p0x + sm * ex, p0y + sm * ey, p0z + sm * ez
                _flow_link(FLOW, uw, duw, ul, dul, Rw, pw, mx, my, mz, tt)
                gx = vi[3] - ul[0] + wy * mz - wz * my
                gy = vi[4] - ul[1] + wz * mx - wx * mz
                gz = vi[5] - ul[2] + wx * my - wy * mx
                fr = s1 - s0
                hx = fr * (mA[0, 0] * gx + mA[0, 1] * gy + mA[0, 2] * gz)
                hy = fr * (mA[1, 0] * gx + mA[1, 1] * gy + mA[1, 2] * gz)
                hz = fr * (mA[2, 0] * gx + mA[2, 1] * gy + mA[2, 2] * gz)
                cx, cy, cz = gy * hz - gz * hy, gz * hx - gx * hz, gx * hy - gy * hx
                AMC[0] += cx
                AMC[1] += cy
                AMC[2] += cz
                PP[P_MUNK] += wx * cx + wy * cy + wz * cz
        # the wetted part's buoyancy rv (ρ V) and centre c (module docstring)
        rv = 0.0
        cx, cy, cz = fl.cob[i, 0], fl.cob[i, 1], fl.cob[i, 2]
        if vfull == 0.0:
            zw = _world_point(Rw, pw, cx, cy, cz)[2]
            s0, s1 = wet_interval(0.0, 0.0, zw, 0.0, 0.0, zw, tt, fl.FLOW)
            if s1 > s0:
                rv = fl.rhoV[i]
        elif vb >= vfull * (1.0 - 1e-15):
            rv = fl.rhoV[i]
        elif vb > 0.0:
            cx += (bmx - fmx * vb / vfull) / vb
            cy += (bmy - fmy * vb / vfull) / vb
            cz += (bmz - fmz * vb / vfull) / vb
            rv = vb * fl.rhoV[i] / vfull
        if ENV[E_BUOY] != 0.0 and rv > 0.0:
            _add_point_force(TT[T_BUOYANCY], cx, cy, cz, -rv * gi[0], -rv * gi[1], -rv * gi[2])
        if am:
            # the velocity terms with the flow at the wetted part's centre of buoyancy
            _flow_link(FLOW, uw, duw, ul, dul, Rw, pw, cx, cy, cz, tt)
            PP[P_FLOW] += _kirchhoff_terms(
                dMi, vi, ul[0], ul[1], ul[2], AMC, TT[T_ADDED_MASS_VELOCITY], fl.x6, fl.y6
            )
        for c in range(6):
            PP[P_FLOW] += vi[c] * FA[c]
        for r in range(NTERMS):
            for c in range(6):
                fi[c] += TT[r, c]
        if terms:
            for r in range(NTERMS):
                for c in range(6):
                    FTi[r, c] = TT[r, c]
            for r in range(NPOWER):
                FPi[r] = PP[r]


@kernel
def fluid_stage(FB, parent, base, R, p, v, g, fext, Iadd, terms, FT, FP, field):
    """fext[i] (n, 6) += the fluid's f_h on every link i (module docstring); in field mode
    Iadd[i] (n, 6, 6) = M_A,wet and True, else False (Iadd untouched). FB the fluid buffer
    (hydro/fluid_arrays.py; its FluidModel is built here), ``field`` its field_switch (None:
    the field path is not compiled), parent (n,) λ(i) (−1 the mounting frame), base the base row,
    R, p, v, g (n, 3, 3), (n, 3), (n, 6), (n, 3) from the kinematics pass (^{λ(i)}T_i, twist
    and gravity in link coordinates). With ``terms``, FT (n, NTERMS, 6) and FP (n, NPOWER) get
    the split and the powers (else they are not touched and may be any size). Updates REMAX.
    Allocation-free; no fluid (ENV[E_ON] = 0): returns False at once."""
    fl = fluid_model(FB)
    ENV = fl.ENV
    if ENV[E_ON] == 0.0:
        return False
    n = parent.shape[0]
    if ENV[E_FIELD] != 0.0:
        if field is not None:
            _field_stage(fl, parent, base, R, p, v, g, fext, Iadd, terms, FT, FP)
        else:  # a caller that did not pass field_switch(FB): refuse loudly
            fext[0, 0] = math.nan
        return True
    U0, U1, U2 = base[B_U], base[B_U + 1], base[B_U + 2]
    D0, D1, D2 = base[B_UD], base[B_UD + 1], base[B_UD + 2]
    moving = U0 != 0.0 or U1 != 0.0 or U2 != 0.0 or D0 != 0.0 or D1 != 0.0 or D2 != 0.0
    if moving:
        link_poses(parent, R, p, base, False, fl.Rw, fl.pw)
    rho = ENV[E_RHO]
    nu = ENV[E_NU]
    am = ENV[E_AM] != 0.0
    munk_off = am and ENV[E_MUNK] == 0.0
    drag = ENV[E_DRAG] != 0.0
    u0 = u1 = u2 = d0 = d1 = d2 = 0.0
    for i in range(n):  # uniform flow: link i in the current u, u̇ (link coordinates)
        if moving:
            Ri = fl.Rw[i]
            u0 = Ri[0, 0] * U0 + Ri[1, 0] * U1 + Ri[2, 0] * U2
            u1 = Ri[0, 1] * U0 + Ri[1, 1] * U1 + Ri[2, 1] * U2
            u2 = Ri[0, 2] * U0 + Ri[1, 2] * U1 + Ri[2, 2] * U2
            d0 = Ri[0, 0] * D0 + Ri[1, 0] * D1 + Ri[2, 0] * D2
            d1 = Ri[0, 1] * D0 + Ri[1, 1] * D1 + Ri[2, 1] * D2
            d2 = Ri[0, 2] * D0 + Ri[1, 2] * D1 + Ri[2, 2] * D2
        it = i if terms else 0
        vi, gi, fi, FTi, FPi = v[i], g[i], fext[i], FT[it], FP[it]
        MA = fl.MA[i]
        w0, w1, w2 = vi[0], vi[1], vi[2]
        v0, v1, v2 = vi[3], vi[4], vi[5]
        rx, ry, rz = v0 - u0, v1 - u1, v2 - u2
        o0 = o1 = o2 = o3 = o4 = o5 = 0.0
        flow = u0 != 0.0 or u1 != 0.0 or u2 != 0.0
        accel = d0 != 0.0 or d1 != 0.0 or d2 != 0.0
        if am and (flow or accel):
            # still water: every added-mass term is in the augmented inertia (nothing to add).
            # M_A [0; u̇ + u × ω] + v ×* M_A v − v_r ×* M_A v_r, the last two as
            # v ×* c + [0; u] ×* (h − c), c = M_A [0; u], h = M_A v, [0; u] ×* [n; f] = [u × f; 0]
            y0, y1, y2, y3, y4, y5 = _lin(
                MA, d0 + u1 * w2 - u2 * w1, d1 + u2 * w0 - u0 * w2, d2 + u0 * w1 - u1 * w0
            )
            c0, c1, c2, c3, c4, c5 = _lin(MA, u0, u1, u2)
            e3 = MA[3, 0] * w0 + MA[3, 1] * w1 + MA[3, 2] * w2 + MA[3, 3] * rx + MA[3, 4] * ry
            e4 = MA[4, 0] * w0 + MA[4, 1] * w1 + MA[4, 2] * w2 + MA[4, 3] * rx + MA[4, 4] * ry
            e5 = MA[5, 0] * w0 + MA[5, 1] * w1 + MA[5, 2] * w2 + MA[5, 3] * rx + MA[5, 4] * ry
            e3 += MA[3, 5] * rz
            e4 += MA[4, 5] * rz
            e5 += MA[5, 5] * rz
            o0 += y0 + w1 * c2 - w2 * c1 + v1 * c5 - v2 * c4 + u1 * e5 - u2 * e4
            o1 += y1 + w2 * c0 - w0 * c2 + v2 * c3 - v0 * c5 + u2 * e3 - u0 * e5
            o2 += y2 + w0 * c1 - w1 * c0 + v0 * c4 - v1 * c3 + u0 * e4 - u1 * e3
            o3 += y3 + w1 * c5 - w2 * c4
            o4 += y4 + w2 * c3 - w0 * c5
            o5 += y5 + w0 * c4 - w1 * c3
        if accel:
            # Froude-Krylov: M_FK [0; u̇]
            y0, y1, y2, y3, y4, y5 = _lin(fl.MFK[i], d0, d1, d2)
            o0 += y0
            o1 += y1
            o2 += y2
            o3 += y3
            o4 += y4
            o5 += y5
        b0 = b1 = b2 = b3 = b4 = b5 = 0.0
        if ENV[E_BUOY] != 0.0:
            rv = fl.rhoV[i]
            b3, b4, b5 = -rv * gi[0], -rv * gi[1], -rv * gi[2]
            cx, cy, cz = fl.cob[i, 0], fl.cob[i, 1], fl.cob[i, 2]
            b0, b1, b2 = cy * b5 - cz * b4, cz * b3 - cx * b5, cx * b4 - cy * b3
        # written out before the segment loop, so that only its own sums live through it
        fi[0] += o0 + b0
        fi[1] += o1 + b1
        fi[2] += o2 + b2
        fi[3] += o3 + b3
        fi[4] += o4 + b4
        fi[5] += o5 + b5
        if terms:
            B = FTi[T_BUOYANCY]
            B[0], B[1], B[2], B[3], B[4], B[5] = b0, b1, b2, b3, b4, b5
        m0 = m1 = m2 = 0.0  # the Munk couples added back
        f0 = f1 = f2 = f3 = f4 = f5 = 0.0  # drag
        for k in range(int(fl.seg0[i]), int(fl.seg1[i])):
            if munk_off:
                px, py, pz = fl.mid[k, 0], fl.mid[k, 1], fl.mid[k, 2]
                gx, gy, gz = point_velocity(rx, ry, rz, w0, w1, w2, px, py, pz)
                mA = fl.LmA[k]
                hx = mA[0, 0] * gx + mA[0, 1] * gy + mA[0, 2] * gz
                hy = mA[1, 0] * gx + mA[1, 1] * gy + mA[1, 2] * gz
                hz = mA[2, 0] * gx + mA[2, 1] * gy + mA[2, 2] * gz
                m0 += gy * hz - gz * hy
                m1 += gz * hx - gx * hz
                m2 += gx * hy - gy * hx
            L = fl.L[k]
            D = fl.D[k]
            if not drag or L == 0.0 or D == 0.0:
                continue
            ex, ey, ez = fl.e[k, 0], fl.e[k, 1], fl.e[k, 2]
            p0x, p0y, p0z = fl.p0[k, 0], fl.p0[k, 1], fl.p0[k, 2]
            cn = 0.5 * rho * D * fl.kappa[k] * L
            ca = 0.5 * rho * math.pi * D * fl.skin[k] * L
            kind, cdc, t0, t1 = int(fl.kind[k]), fl.cd[k], int(fl.t0[k]), int(fl.t1[k])
            wg, wh1, wh2 = fl.wg[k], fl.w1[k], fl.w2[k]
            q0 = int(fl.qoff[k])
            spmax = 0.0
            for j in range(q0, q0 + int(fl.npts[k])):
                s = fl.QP[j, 0] * L
                wgt = fl.QP[j, 1]
                px, py, pz = p0x + s * ex, p0y + s * ey, p0z + s * ez
                gx, gy, gz = point_velocity(rx, ry, rz, w0, w1, w2, px, py, pz)
                fx, fy, fz, sp = strip_drag(
                    gx, gy, gz, ex, ey, ez, kind, cdc, wg, wh1, wh2, fl.TRE, fl.TCD, t0, t1, D,
                    cn * wgt, ca * wgt, nu,
                )  # fmt: skip
                f0 += py * fz - pz * fy
                f1 += pz * fx - px * fz
                f2 += px * fy - py * fx
                f3 += fx
                f4 += fy
                f5 += fz
                if sp > spmax:
                    spmax = sp
            if nu > 0.0 and spmax * D / nu > fl.REMAX[k]:
                fl.REMAX[k] = spmax * D / nu
        fi[0] += m0 + f0
        fi[1] += m1 + f1
        fi[2] += m2 + f2
        fi[3] += f3
        fi[4] += f4
        fi[5] += f5
        if terms:
            _uniform_terms(
                MA, fl.MFK[i], vi, u0, u1, u2, d0, d1, d2, am, (f0, f1, f2, f3, f4, f5),
                (m0, m1, m2), FTi, FPi, fl.x6, fl.y6,
            )  # fmt: skip
    return False
