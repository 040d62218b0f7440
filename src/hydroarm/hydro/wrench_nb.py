"""The fluid's wrench on one link, compiled, for the recursions (rnea, aba).

The kernels carry the added mass inside the link inertia (I = I_RB + M_A) and so compute
I a + v ×* I v. The fluid's wrench on a link in a uniform current (docs/hydrodynamics.md) is

    f_fluid = -M_A (a - a_c - v_c × v_r) - v_r ×* M_A v_r + M_FK a_c + f_buoyancy + f_drag,

with v_r = v - v_c, v_c = [0; u], a_c = [0; u̇] (u, u̇: the current and its world-frame rate,
in link coordinates). What the recursions must add as an external wrench is therefore

    f_h = f_fluid + M_A a + v ×* M_A v
        = M_A [0; u̇ + u × ω] + M_FK [0; u̇] + v ×* M_A v - v_r ×* M_A v_r
          + f_buoyancy + f_drag (+ the Munk couples, if switched off),

which needs only the link velocity: it is evaluated in the recursions' forward pass.
Buoyancy: -ρV g at the centre of buoyancy. Drag: strip theory with the cross-flow principle,
per Gauss point dF = -½ ρ κ D C_d(Re) |w_n| w_n ds with w the point's velocity relative to
the water and w_n its part normal to the axis, plus optional axial skin friction
-½ ρ π D C_f |w_a| w_a e ds. With the Munk moment off, each segment's potential-flow couple
w_m × (L m'_A w_m) (w_m: its midpoint's relative velocity) is taken back out.
"""

from __future__ import annotations

import math

from hydroarm.hydro.drag_coefficient import cd_speed
from hydroarm.hydro.packing import (
    E_AM,
    E_BUOY,
    E_DRAG,
    E_MUNK,
    E_NU,
    E_RHO,
    L_COB,
    L_MA,
    L_MFK,
    L_RHOV,
    L_S0,
    L_S1,
    S_CD,
    S_D,
    S_E,
    S_G,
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
    S_W1,
    S_W2,
)
from hydroarm.jit import kernel


@kernel
def _crf_add(w, v, n, f, out, sign):
    """out += sign · ([ω; v] ×* [n; f]) = sign · [ω×n + v×f; ω×f]; all (3,)-like."""
    out[0] += sign * (w[1] * n[2] - w[2] * n[1] + v[1] * f[2] - v[2] * f[1])
    out[1] += sign * (w[2] * n[0] - w[0] * n[2] + v[2] * f[0] - v[0] * f[2])
    out[2] += sign * (w[0] * n[1] - w[1] * n[0] + v[0] * f[1] - v[1] * f[0])
    out[3] += sign * (w[1] * f[2] - w[2] * f[1])
    out[4] += sign * (w[2] * f[0] - w[0] * f[2])
    out[5] += sign * (w[0] * f[1] - w[1] * f[0])


@kernel
def white_speed(s, g, w1, w2):
    """White's (1991) C_d(Re)·s with Re = g s and the per-segment constants w1 = 6.8 g^-0.89,
    w2 = 1.96 g^-0.5 (hydro/packing.py): 1.18 s + w1 s^0.11 + w2 √s − 0.0004 Re s/(1 + 3.64e-7
    Re²); the same number as drag_coefficient.cd_speed for kind 0, with one power fewer."""
    if s == 0.0:
        return 0.0
    re = g * s
    return 1.18 * s + w1 * s**0.11 + w2 * math.sqrt(s) - 0.0004 * re * s / (1.0 + 3.64e-7 * re * re)


@kernel
def point_velocity(rx, ry, rz, w0, w1, w2, px, py, pz):
    """The velocity v_r + ω × p of the point p of a link whose twist relative to the water is
    [ω; v_r], as three scalars (link coordinates)."""
    return rx + w1 * pz - w2 * py, ry + w2 * px - w0 * pz, rz + w0 * py - w1 * px


@kernel
def strip_drag(gx, gy, gz, SH, k, TRE, TCD, cn, ca, nu):
    """(fx, fy, fz, |w_n|): the drag force of one strip of segment k (row k of SH,
    hydro/packing.py), link coordinates, for its velocity relative to the water w = (gx, gy,
    gz): −cn C_d(Re)|w_n| w_n − ca |w_a| w_a e, cn = ½ ρ κ D ds and ca = ½ ρ π D C_f ds."""
    ex, ey, ez = SH[k, S_E], SH[k, S_E + 1], SH[k, S_E + 2]
    ga = gx * ex + gy * ey + gz * ez
    nx, ny, nz = gx - ga * ex, gy - ga * ey, gz - ga * ez
    sp = math.sqrt(nx * nx + ny * ny + nz * nz)
    if SH[k, S_KIND] == 0.0 and SH[k, S_G] > 0.0:
        cds = white_speed(sp, SH[k, S_G], SH[k, S_W1], SH[k, S_W2])
    else:
        cds = cd_speed(
            int(SH[k, S_KIND]), SH[k, S_CD], TRE, TCD, int(SH[k, S_T0]), int(SH[k, S_T1]), sp,
            SH[k, S_D], nu,
        )  # fmt: skip
    c = -cn * cds
    fa = -ca * abs(ga) * ga
    return c * nx + fa * ex, c * ny + fa * ey, c * nz + fa * ez, sp


@kernel
def _lin_cols(LH, i, off, x, y, z):
    """LH[i, off:off+36].reshape(6, 6) @ [0, 0, 0, x, y, z] as six scalars (a 6×6 inertia
    applied to a pure linear velocity or acceleration)."""
    o = off + 3
    return (
        LH[i, o] * x + LH[i, o + 1] * y + LH[i, o + 2] * z,
        LH[i, o + 6] * x + LH[i, o + 7] * y + LH[i, o + 8] * z,
        LH[i, o + 12] * x + LH[i, o + 13] * y + LH[i, o + 14] * z,
        LH[i, o + 18] * x + LH[i, o + 19] * y + LH[i, o + 20] * z,
        LH[i, o + 24] * x + LH[i, o + 25] * y + LH[i, o + 26] * z,
        LH[i, o + 30] * x + LH[i, o + 31] * y + LH[i, o + 32] * z,
    )


#: columns of the per-link fluid scratch FL (n, FL_LEN) that the recursions fill in their forward
#: pass (rnea.record_fluid_inputs) for fluid_wrenches: link twist v (6) | gravity (3) | current u
#: (3) | its rate u̇ (3), all in link coordinates
FL_V, FL_G, FL_U, FL_UD = 0, 6, 9, 12
FL_LEN = 15


@kernel
def fluid_wrenches(n, FL, hyd, out):
    """out[i] (n, 6) −= f_h of every link i < n (module docstring), from its twist, gravity,
    current and current rate in FL[i] (link coordinates); updates REMAX. One call per state.

    With c = M_A [0; u] and h = M_A v, the velocity terms reduce to
    v ×* M_A v − v_r ×* M_A v_r = v ×* c + [0; u] ×* (h − c), [0; u] ×* [n; f] = [u × f; 0].
    """
    LH, SH, QP, TRE, TCD, ENV, REMAX = hyd[0], hyd[1], hyd[2], hyd[3], hyd[4], hyd[5], hyd[6]
    rho = ENV[E_RHO]
    nu = ENV[E_NU]
    am = ENV[E_AM] != 0.0
    munk_off = am and ENV[E_MUNK] == 0.0
    buoy = ENV[E_BUOY] != 0.0
    drag = ENV[E_DRAG] != 0.0
    for i in range(n):
        w0, w1, w2 = FL[i, FL_V], FL[i, FL_V + 1], FL[i, FL_V + 2]
        v0, v1, v2 = FL[i, FL_V + 3], FL[i, FL_V + 4], FL[i, FL_V + 5]
        u0, u1, u2 = FL[i, FL_U], FL[i, FL_U + 1], FL[i, FL_U + 2]
        d0, d1, d2 = FL[i, FL_UD], FL[i, FL_UD + 1], FL[i, FL_UD + 2]
        rx, ry, rz = v0 - u0, v1 - u1, v2 - u2
        o0 = o1 = o2 = o3 = o4 = o5 = 0.0
        flow = u0 != 0.0 or u1 != 0.0 or u2 != 0.0
        accel = d0 != 0.0 or d1 != 0.0 or d2 != 0.0
        if am and (flow or accel):
            # still water: every added-mass term is in the augmented inertia (nothing to add)
            # M_A [0; u̇ + u × ω]
            y0, y1, y2, y3, y4, y5 = _lin_cols(
                LH, i, L_MA, d0 + u1 * w2 - u2 * w1, d1 + u2 * w0 - u0 * w2, d2 + u0 * w1 - u1 * w0
            )
            c0, c1, c2, c3, c4, c5 = _lin_cols(LH, i, L_MA, u0, u1, u2)
            # M_A v_r, force part: rows 3..5 of M_A applied to [ω; v − u]
            o = L_MA + 18
            e3 = LH[i, o] * w0 + LH[i, o + 1] * w1 + LH[i, o + 2] * w2
            e4 = LH[i, o + 6] * w0 + LH[i, o + 7] * w1 + LH[i, o + 8] * w2
            e5 = LH[i, o + 12] * w0 + LH[i, o + 13] * w1 + LH[i, o + 14] * w2
            e3 += LH[i, o + 3] * rx + LH[i, o + 4] * ry + LH[i, o + 5] * rz
            e4 += LH[i, o + 9] * rx + LH[i, o + 10] * ry + LH[i, o + 11] * rz
            e5 += LH[i, o + 15] * rx + LH[i, o + 16] * ry + LH[i, o + 17] * rz
            o0 += y0 + w1 * c2 - w2 * c1 + v1 * c5 - v2 * c4 + u1 * e5 - u2 * e4
            o1 += y1 + w2 * c0 - w0 * c2 + v2 * c3 - v0 * c5 + u2 * e3 - u0 * e5
            o2 += y2 + w0 * c1 - w1 * c0 + v0 * c4 - v1 * c3 + u0 * e4 - u1 * e3
            o3 += y3 + w1 * c5 - w2 * c4
            o4 += y4 + w2 * c3 - w0 * c5
            o5 += y5 + w0 * c4 - w1 * c3
        if accel:
            # Froude-Krylov: M_FK [0; u̇]
            y0, y1, y2, y3, y4, y5 = _lin_cols(LH, i, L_MFK, d0, d1, d2)
            o0 += y0
            o1 += y1
            o2 += y2
            o3 += y3
            o4 += y4
            o5 += y5
        if buoy:
            rv = LH[i, L_RHOV]
            bx, by, bz = -rv * FL[i, FL_G], -rv * FL[i, FL_G + 1], -rv * FL[i, FL_G + 2]
            cx, cy, cz = LH[i, L_COB], LH[i, L_COB + 1], LH[i, L_COB + 2]
            o0 += cy * bz - cz * by
            o1 += cz * bx - cx * bz
            o2 += cx * by - cy * bx
            o3 += bx
            o4 += by
            o5 += bz
        for k in range(int(LH[i, L_S0]), int(LH[i, L_S1])):
            if munk_off:
                # take the segment's potential-flow couple w_m × (L m'_A w_m) back out
                px, py, pz = SH[k, S_MID], SH[k, S_MID + 1], SH[k, S_MID + 2]
                gx, gy, gz = point_velocity(rx, ry, rz, w0, w1, w2, px, py, pz)
                hx = SH[k, S_LMA] * gx + SH[k, S_LMA + 1] * gy + SH[k, S_LMA + 2] * gz
                hy = SH[k, S_LMA + 3] * gx + SH[k, S_LMA + 4] * gy + SH[k, S_LMA + 5] * gz
                hz = SH[k, S_LMA + 6] * gx + SH[k, S_LMA + 7] * gy + SH[k, S_LMA + 8] * gz
                o0 += gy * hz - gz * hy
                o1 += gz * hx - gx * hz
                o2 += gx * hy - gy * hx
            L = SH[k, S_L]
            D = SH[k, S_D]
            if not drag or L == 0.0 or D == 0.0:
                continue
            # strip theory: Gauss points along the segment
            ex, ey, ez = SH[k, S_E], SH[k, S_E + 1], SH[k, S_E + 2]
            p0x, p0y, p0z = SH[k, S_P0], SH[k, S_P0 + 1], SH[k, S_P0 + 2]
            cn = 0.5 * rho * D * SH[k, S_KAPPA] * L
            ca = 0.5 * rho * math.pi * D * SH[k, S_SKIN] * L
            q0 = int(SH[k, S_QOFF])
            spmax = 0.0
            for j in range(q0, q0 + int(SH[k, S_NPTS])):
                s = QP[j, 0] * L
                wgt = QP[j, 1]
                px, py, pz = p0x + s * ex, p0y + s * ey, p0z + s * ez
                gx, gy, gz = point_velocity(rx, ry, rz, w0, w1, w2, px, py, pz)
                fx, fy, fz, sp = strip_drag(gx, gy, gz, SH, k, TRE, TCD, cn * wgt, ca * wgt, nu)
                o0 += py * fz - pz * fy
                o1 += pz * fx - px * fz
                o2 += px * fy - py * fx
                o3 += fx
                o4 += fy
                o5 += fz
                if sp > spmax:
                    spmax = sp
            if nu > 0.0 and spmax * D / nu > REMAX[k]:
                REMAX[k] = spmax * D / nu
        out[i, 0] -= o0
        out[i, 1] -= o1
        out[i, 2] -= o2
        out[i, 3] -= o3
        out[i, 4] -= o4
        out[i, 5] -= o5
