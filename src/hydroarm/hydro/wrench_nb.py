"""The fluid's wrench on one link, compiled, for the recursions (rnea, aba).

The kernels carry the added mass inside the link inertia (I = I_RB + M_A) and so compute
I a + v ×* I v. The fluid's wrench on a link in a uniform current (DESIGN.md §4) is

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

from hydroarm.dynamics.spatial_nb import jit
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


@jit
def _crf_add(w, v, n, f, out, sign):
    """out += sign · ([ω; v] ×* [n; f]) = sign · [ω×n + v×f; ω×f]; all (3,)-like."""
    out[0] += sign * (w[1] * n[2] - w[2] * n[1] + v[1] * f[2] - v[2] * f[1])
    out[1] += sign * (w[2] * n[0] - w[0] * n[2] + v[2] * f[0] - v[0] * f[2])
    out[2] += sign * (w[0] * n[1] - w[1] * n[0] + v[0] * f[1] - v[1] * f[0])
    out[3] += sign * (w[1] * f[2] - w[2] * f[1])
    out[4] += sign * (w[2] * f[0] - w[0] * f[2])
    out[5] += sign * (w[0] * f[1] - w[1] * f[0])


@jit
def _mat6_mul(LHi, off, x, out):
    """out = LHi[off:off+36].reshape(6, 6) @ x."""
    for r in range(6):
        s = 0.0
        for k in range(6):
            s += LHi[off + 6 * r + k] * x[k]
        out[r] = s


@jit
def white_speed(s, g, w1, w2):
    """White's (1991) C_d(Re)·s with Re = g s and the per-segment constants w1 = 6.8 g^-0.89,
    w2 = 1.96 g^-0.5 (hydro/packing.py): 1.18 s + w1 s^0.11 + w2 √s − 0.0004 Re s/(1 + 3.64e-7
    Re²); the same number as drag_coefficient.cd_speed for kind 0, with one power fewer."""
    if s == 0.0:
        return 0.0
    re = g * s
    return 1.18 * s + w1 * s**0.11 + w2 * math.sqrt(s) - 0.0004 * re * s / (1.0 + 3.64e-7 * re * re)


@jit
def strip_drag(gx, gy, gz, S, TRE, TCD, cn, ca, nu):
    """(fx, fy, fz, |w_n|): the drag force of one strip, link coordinates, for the strip's
    velocity relative to the water w = (gx, gy, gz) and segment row S (hydro/packing.py):
    −cn C_d(Re)|w_n| w_n − ca |w_a| w_a e, cn = ½ ρ κ D ds and ca = ½ ρ π D C_f ds."""
    ex, ey, ez = S[S_E], S[S_E + 1], S[S_E + 2]
    D = S[S_D]
    ga = gx * ex + gy * ey + gz * ez
    nx, ny, nz = gx - ga * ex, gy - ga * ey, gz - ga * ez
    sp = math.sqrt(nx * nx + ny * ny + nz * nz)
    kind = int(S[S_KIND])
    if kind == 0 and S[S_G] > 0.0:
        c = -cn * white_speed(sp, S[S_G], S[S_W1], S[S_W2])
    else:
        c = -cn * cd_speed(kind, S[S_CD], TRE, TCD, int(S[S_T0]), int(S[S_T1]), sp, D, nu)
    fx, fy, fz = c * nx, c * ny, c * nz
    if ca != 0.0:
        fa = -ca * abs(ga) * ga
        fx += fa * ex
        fy += fa * ey
        fz += fa * ez
    return fx, fy, fz, sp


@jit
def drag_link(i, v, u, hyd, out):
    """out (6,) += the strip-theory drag wrench on link i (link coordinates, about its origin);
    v (6,) the link twist, u (3,) the current in link coordinates. Updates REMAX."""
    LH, SH, QP, TRE, TCD, ENV, REMAX = hyd[0], hyd[1], hyd[2], hyd[3], hyd[4], hyd[5], hyd[6]
    rho = ENV[E_RHO]
    nu = ENV[E_NU]
    wx, wy, wz = v[0], v[1], v[2]
    rx, ry, rz = v[3] - u[0], v[4] - u[1], v[5] - u[2]
    for k in range(int(LH[i, L_S0]), int(LH[i, L_S1])):
        S = SH[k]
        L = S[S_L]
        D = S[S_D]
        if L == 0.0 or D == 0.0:
            continue
        ex, ey, ez = S[S_E], S[S_E + 1], S[S_E + 2]
        cn = 0.5 * rho * D * S[S_KAPPA] * L
        ca = 0.5 * rho * math.pi * D * S[S_SKIN] * L
        q0 = int(S[S_QOFF])
        remax = REMAX[k]
        for j in range(q0, q0 + int(S[S_NPTS])):
            s = QP[j, 0] * L
            wgt = QP[j, 1]
            px, py, pz = S[S_P0] + s * ex, S[S_P0 + 1] + s * ey, S[S_P0 + 2] + s * ez
            # point velocity relative to the water: v_r + ω × p
            gx = rx + wy * pz - wz * py
            gy = ry + wz * px - wx * pz
            gz = rz + wx * py - wy * px
            fx, fy, fz, sp = strip_drag(gx, gy, gz, S, TRE, TCD, cn * wgt, ca * wgt, nu)
            out[0] += py * fz - pz * fy
            out[1] += pz * fx - px * fz
            out[2] += px * fy - py * fx
            out[3] += fx
            out[4] += fy
            out[5] += fz
            if nu > 0.0:
                re = sp * D / nu
                if re > remax:
                    remax = re
        REMAX[k] = remax


@jit
def munk_couples_link(i, v, u, hyd, out, sign):
    """out[0:3] += sign · Σ_segments w_m × (L m'_A w_m): the segments' Munk couples."""
    LH, SH = hyd[0], hyd[1]
    wx, wy, wz = v[0], v[1], v[2]
    rx, ry, rz = v[3] - u[0], v[4] - u[1], v[5] - u[2]
    for k in range(int(LH[i, L_S0]), int(LH[i, L_S1])):
        S = SH[k]
        px, py, pz = S[S_MID], S[S_MID + 1], S[S_MID + 2]
        gx = rx + wy * pz - wz * py
        gy = ry + wz * px - wx * pz
        gz = rz + wx * py - wy * px
        hx = S[S_LMA] * gx + S[S_LMA + 1] * gy + S[S_LMA + 2] * gz
        hy = S[S_LMA + 3] * gx + S[S_LMA + 4] * gy + S[S_LMA + 5] * gz
        hz = S[S_LMA + 6] * gx + S[S_LMA + 7] * gy + S[S_LMA + 8] * gz
        out[0] += sign * (gy * hz - gz * hy)
        out[1] += sign * (gz * hx - gx * hz)
        out[2] += sign * (gx * hy - gy * hx)


@jit
def hydro_link_wrench(i, v, gi, u, ud, hyd, out, W):
    """out (6,) = f_h of link i (module docstring): link twist v (6,), gravity gi (3,), current
    u and its rate ud (3,), all in link coordinates. W (4, 6) scratch. Allocation-free."""
    LH, ENV = hyd[0], hyd[5]
    LHi = LH[i]
    for k in range(6):
        out[k] = 0.0
    flow = u[0] != 0.0 or u[1] != 0.0 or u[2] != 0.0
    accel = ud[0] != 0.0 or ud[1] != 0.0 or ud[2] != 0.0
    if ENV[E_AM] != 0.0 and (flow or accel):
        # still water: every added-mass term is in the augmented inertia (nothing to add)
        x, h, vr = W[0], W[1], W[2]
        # M_A [0; u̇ + u × ω]
        x[0], x[1], x[2] = 0.0, 0.0, 0.0
        x[3] = ud[0] + u[1] * v[2] - u[2] * v[1]
        x[4] = ud[1] + u[2] * v[0] - u[0] * v[2]
        x[5] = ud[2] + u[0] * v[1] - u[1] * v[0]
        _mat6_mul(LHi, L_MA, x, h)
        for k in range(6):
            out[k] += h[k]
        # v ×* M_A v - v_r ×* M_A v_r
        _mat6_mul(LHi, L_MA, v, h)
        _crf_add(v[0:3], v[3:6], h[0:3], h[3:6], out, 1.0)
        for k in range(3):
            vr[k] = v[k]
            vr[3 + k] = v[3 + k] - u[k]
        _mat6_mul(LHi, L_MA, vr, h)
        _crf_add(vr[0:3], vr[3:6], h[0:3], h[3:6], out, -1.0)
    if ENV[E_AM] != 0.0 and ENV[E_MUNK] == 0.0:
        munk_couples_link(i, v, u, hyd, out, 1.0)
    if accel:
        x = W[3]
        x[0], x[1], x[2], x[3], x[4], x[5] = 0.0, 0.0, 0.0, ud[0], ud[1], ud[2]
        h = W[1]
        _mat6_mul(LHi, L_MFK, x, h)
        for k in range(6):
            out[k] += h[k]
    if ENV[E_BUOY] != 0.0:
        rv = LHi[L_RHOV]
        bx, by, bz = -rv * gi[0], -rv * gi[1], -rv * gi[2]
        cx, cy, cz = LHi[L_COB], LHi[L_COB + 1], LHi[L_COB + 2]
        out[0] += cy * bz - cz * by
        out[1] += cz * bx - cx * bz
        out[2] += cx * by - cy * bx
        out[3] += bx
        out[4] += by
        out[5] += bz
    if ENV[E_DRAG] != 0.0:
        drag_link(i, v, u, hyd, out)
