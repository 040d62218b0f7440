"""The fluid's wrench on one link in a flow field with a free surface, compiled ("field mode").

Used instead of hydro/wrench_nb.py when the environment has a free surface, waves or a current
profile (ENV[E_FIELD] = 1). The arm buffer then holds the rigid inertias only, and this
function also returns the link's added mass over its wetted part, M_A,wet (6×6, link
coordinates), which the recursions add to the link inertia (quasi-static: no dM_A/dt term).

Per segment, the wetted part [s0, s1] of its axis (fractions of the length) comes from the
surface clipping (hydro/surface.py); over it:

- added mass M_A,wet = ∫ Φᵀ m'_A Φ ds (two Gauss points: exact);
- buoyancy ρ g V_wet, V_wet = π r² L (s1 − s0), at the middle of the wetted axis;
- per Gauss point (mapped onto [s0, s1]) with the local flow u_f, u̇_f (waves + current profile
  + schedule, world frame, flow_nb.flow_at): drag on the velocity relative to the local water,
  and the Morison fluid-acceleration force [(ρA + m'_A) u̇_f]_n ds;
- the velocity-product (Kirchhoff) terms with the flow u_b at the centre of buoyancy of the
  link's wetted part (the one buoyancy acts at, below), which is under water:
  M_A [0; u_b × ω] + v ×* M_A v − v_r ×* M_A v_r, v_r = v − [0; u_b].

The wetted part's buoyancy and its centre: fully wet, the model's (volume, centre) (overrides
included, as in hydro/wrench_nb.py); partly wet, the segments' wetted volume scaled by the
model's volume / the segments' volume, at the wetted axes' centroid shifted by (the model's
centre − the segments' centroid), so that a `buoyancy_center` override is continuous as the
link crosses the surface; a link without segments has all or nothing by whether its centre
is under the (local) surface.

With a uniform current and no surface this reproduces hydro/wrench_nb.py to round-off.
"""

from __future__ import annotations

import math

from hydroarm.hydro.flow_nb import flow_at
from hydroarm.hydro.packing import (
    E_BUOY,
    E_DRAG,
    E_MUNK,
    E_NU,
    E_RHO,
    L_COB,
    L_RHOV,
    L_S0,
    L_S1,
    S_D,
    S_E,
    S_KAPPA,
    S_L,
    S_LMA,
    S_NPTS,
    S_P0,
    S_QOFF,
    S_SKIN,
)
from hydroarm.hydro.surface import wet_interval
from hydroarm.hydro.wrench_nb import _crf_add, strip_drag
from hydroarm.jit import kernel

_G2 = (0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0))


@kernel
def _to_link(Rw, x, y, z, out):
    """out = Rwᵀ (x, y, z): a world vector in link coordinates."""
    for k in range(3):
        out[k] = Rw[0, k] * x + Rw[1, k] * y + Rw[2, k] * z


@kernel
def _add_strip_mass(dM, px, py, pz, m, w):
    """dM += w Φ(p)ᵀ m' Φ(p), Φ = [−[p]×, I], m' (3, 3) row-major flat (9,) in ``m``."""
    # P = [p]×
    P00, P01, P02 = 0.0, -pz, py
    P10, P11, P12 = pz, 0.0, -px
    P20, P21, P22 = -py, px, 0.0
    M = ((m[0], m[1], m[2]), (m[3], m[4], m[5]), (m[6], m[7], m[8]))
    P = ((P00, P01, P02), (P10, P11, P12), (P20, P21, P22))
    for r in range(3):
        for c in range(3):
            pm = 0.0  # (P m')[r, c]
            mp = 0.0  # (m' P)[r, c]
            for k in range(3):
                pm += P[r][k] * M[k][c]
                mp += M[r][k] * P[k][c]
            pmp = 0.0  # (P m' P)[r, c]
            for k in range(3):
                s = 0.0
                for j in range(3):
                    s += P[r][j] * M[j][k]
                pmp += s * P[k][c]
            dM[r, c] -= w * pmp
            dM[r, 3 + c] += w * pm
            dM[3 + r, c] -= w * mp
            dM[3 + r, 3 + c] += w * M[r][c]


@kernel
def segment_wet_interval(S, Rw, pw, t, FLOW):
    """(s0, s1): the wetted part of segment row S (hydro/packing.py) of a link at world pose
    (Rw, pw), as fractions of its length."""
    L = S[S_L]
    ex, ey, ez = S[S_E], S[S_E + 1], S[S_E + 2]
    p0x, p0y, p0z = S[S_P0], S[S_P0 + 1], S[S_P0 + 2]
    ax = pw[0] + Rw[0, 0] * p0x + Rw[0, 1] * p0y + Rw[0, 2] * p0z
    ay = pw[1] + Rw[1, 0] * p0x + Rw[1, 1] * p0y + Rw[1, 2] * p0z
    az = pw[2] + Rw[2, 0] * p0x + Rw[2, 1] * p0y + Rw[2, 2] * p0z
    qx, qy, qz = p0x + L * ex, p0y + L * ey, p0z + L * ez
    bx = pw[0] + Rw[0, 0] * qx + Rw[0, 1] * qy + Rw[0, 2] * qz
    by = pw[1] + Rw[1, 0] * qx + Rw[1, 1] * qy + Rw[1, 2] * qz
    bz = pw[2] + Rw[2, 0] * qx + Rw[2, 1] * qy + Rw[2, 2] * qz
    return wet_interval(ax, ay, az, bx, by, bz, t, FLOW)


@kernel
def link_wet_added_mass(i, Rw, pw, t, hyd, dM):
    """dM (6, 6) = M_A of link i's wetted parts (link coordinates; 0 when added mass is off)."""
    LH, SH, ENV, FLOW = hyd[0], hyd[1], hyd[5], hyd[7]
    for r in range(6):
        for c in range(6):
            dM[r, c] = 0.0
    if ENV[4] == 0.0:
        return
    for k in range(int(LH[i, L_S0]), int(LH[i, L_S1])):
        S = SH[k]
        L = S[S_L]
        if L == 0.0 or S[S_D] == 0.0:
            continue
        s0, s1 = segment_wet_interval(S, Rw, pw, t, FLOW)
        if s1 <= s0:
            continue
        mA = S[S_LMA : S_LMA + 9]
        ex, ey, ez = S[S_E], S[S_E + 1], S[S_E + 2]
        for g in range(2):
            sg = L * (s0 + (s1 - s0) * _G2[g])
            _add_strip_mass(
                dM, S[S_P0] + sg * ex, S[S_P0 + 1] + sg * ey, S[S_P0 + 2] + sg * ez, mA,
                0.5 * (s1 - s0),
            )  # fmt: skip


@kernel
def field_link_wrench(i, v, gi, Rw, pw, t, hyd, out, dM, W):
    """out (6,) = the external fluid wrench of link i as the recursions need it (module
    docstring) and dM (6, 6) = M_A,wet; v (6,) link twist, gi (3,) gravity (link coords),
    Rw (3, 3), pw (3,) the link's world pose, t (s). W (6, 6) scratch. Allocation-free."""
    LH, SH, QP, TRE, TCD, ENV, REMAX, FLOW = hyd
    rho = ENV[E_RHO]
    nu = ENV[E_NU]
    am = ENV[4] != 0.0
    for r in range(6):
        out[r] = 0.0
    link_wet_added_mass(i, Rw, pw, t, hyd, dM)
    uw, duw, ul, dul, tmp, vr = W[0], W[1], W[2], W[3], W[4], W[5]
    wx, wy, wz = v[0], v[1], v[2]
    vb = 0.0  # ρ V_wet of the segments, and its moment
    bmx, bmy, bmz = 0.0, 0.0, 0.0
    vfull = 0.0  # ρ V of the whole segments, and its moment
    fmx, fmy, fmz = 0.0, 0.0, 0.0
    for k in range(int(LH[i, L_S0]), int(LH[i, L_S1])):
        S = SH[k]
        L = S[S_L]
        D = S[S_D]
        if L == 0.0 or D == 0.0:
            continue
        ex, ey, ez = S[S_E], S[S_E + 1], S[S_E + 2]
        p0x, p0y, p0z = S[S_P0], S[S_P0 + 1], S[S_P0 + 2]
        s0, s1 = segment_wet_interval(S, Rw, pw, t, FLOW)
        A = 0.25 * math.pi * D * D
        rv = rho * A * L
        vfull += rv
        fmx += rv * (p0x + 0.5 * L * ex)
        fmy += rv * (p0y + 0.5 * L * ey)
        fmz += rv * (p0z + 0.5 * L * ez)
        if s1 <= s0:
            continue
        Lw = L * (s1 - s0)
        mA = S[S_LMA : S_LMA + 9]  # L m'_A
        # buoyancy of the wetted part at the middle of its axis
        sm = L * 0.5 * (s0 + s1)
        rv = rho * A * Lw
        vb += rv
        bmx += rv * (p0x + sm * ex)
        bmy += rv * (p0y + sm * ey)
        bmz += rv * (p0z + sm * ez)
        # strips on the wetted part: drag and the Morison fluid-acceleration force
        cn = 0.5 * rho * D * S[S_KAPPA] * Lw
        ca = 0.5 * rho * math.pi * D * S[S_SKIN] * Lw
        q0 = int(S[S_QOFF])
        remax = REMAX[k]
        for j in range(q0, q0 + int(S[S_NPTS])):
            s = L * (s0 + (s1 - s0) * QP[j, 0])
            wgt = QP[j, 1]
            px, py, pz = p0x + s * ex, p0y + s * ey, p0z + s * ez
            xw = pw[0] + Rw[0, 0] * px + Rw[0, 1] * py + Rw[0, 2] * pz
            yw = pw[1] + Rw[1, 0] * px + Rw[1, 1] * py + Rw[1, 2] * pz
            zw = pw[2] + Rw[2, 0] * px + Rw[2, 1] * py + Rw[2, 2] * pz
            flow_at(xw, yw, zw, t, FLOW, uw, duw)
            _to_link(Rw, uw[0], uw[1], uw[2], ul)
            _to_link(Rw, duw[0], duw[1], duw[2], dul)
            fx, fy, fz = 0.0, 0.0, 0.0
            if ENV[E_DRAG] != 0.0:
                gx = v[3] - ul[0] + wy * pz - wz * py
                gy = v[4] - ul[1] + wz * px - wx * pz
                gz = v[5] - ul[2] + wx * py - wy * px
                fx, fy, fz, sp = strip_drag(gx, gy, gz, SH, k, TRE, TCD, cn * wgt, ca * wgt, nu)
                if nu > 0.0:
                    re = sp * D / nu
                    if re > remax:
                        remax = re
            # Morison: [(ρA + m'_A) u̇]_n ds; m'_A = (L m'_A)/L
            da = dul[0] * ex + dul[1] * ey + dul[2] * ez
            c = rho * A * Lw * wgt
            fx += c * (dul[0] - da * ex)
            fy += c * (dul[1] - da * ey)
            fz += c * (dul[2] - da * ez)
            if am:
                c = (s1 - s0) * wgt
                fx += c * (mA[0] * dul[0] + mA[1] * dul[1] + mA[2] * dul[2])
                fy += c * (mA[3] * dul[0] + mA[4] * dul[1] + mA[5] * dul[2])
                fz += c * (mA[6] * dul[0] + mA[7] * dul[1] + mA[8] * dul[2])
            out[0] += py * fz - pz * fy
            out[1] += pz * fx - px * fz
            out[2] += px * fy - py * fx
            out[3] += fx
            out[4] += fy
            out[5] += fz
        REMAX[k] = remax
        if am and ENV[E_MUNK] == 0.0:
            # the wetted part's Munk couple w_m × (L_w m'_A w_m), w_m at its middle
            mx, my, mz = p0x + sm * ex, p0y + sm * ey, p0z + sm * ez
            xw = pw[0] + Rw[0, 0] * mx + Rw[0, 1] * my + Rw[0, 2] * mz
            yw = pw[1] + Rw[1, 0] * mx + Rw[1, 1] * my + Rw[1, 2] * mz
            zw = pw[2] + Rw[2, 0] * mx + Rw[2, 1] * my + Rw[2, 2] * mz
            flow_at(xw, yw, zw, t, FLOW, uw, duw)
            _to_link(Rw, uw[0], uw[1], uw[2], ul)
            gx = v[3] - ul[0] + wy * mz - wz * my
            gy = v[4] - ul[1] + wz * mx - wx * mz
            gz = v[5] - ul[2] + wx * my - wy * mx
            f = s1 - s0
            hx = f * (mA[0] * gx + mA[1] * gy + mA[2] * gz)
            hy = f * (mA[3] * gx + mA[4] * gy + mA[5] * gz)
            hz = f * (mA[6] * gx + mA[7] * gy + mA[8] * gz)
            out[0] += gy * hz - gz * hy
            out[1] += gz * hx - gx * hz
            out[2] += gx * hy - gy * hx
    # the wetted part's buoyancy rv (ρ V) and centre c (module docstring)
    rv = 0.0
    cx, cy, cz = LH[i, L_COB], LH[i, L_COB + 1], LH[i, L_COB + 2]
    if vfull == 0.0:
        zw = pw[2] + Rw[2, 0] * cx + Rw[2, 1] * cy + Rw[2, 2] * cz
        s0, s1 = wet_interval(0.0, 0.0, zw, 0.0, 0.0, zw, t, FLOW)
        if s1 > s0:
            rv = LH[i, L_RHOV]
    elif vb >= vfull * (1.0 - 1e-15):
        rv = LH[i, L_RHOV]
    elif vb > 0.0:
        cx += (bmx - fmx * vb / vfull) / vb
        cy += (bmy - fmy * vb / vfull) / vb
        cz += (bmz - fmz * vb / vfull) / vb
        rv = vb * LH[i, L_RHOV] / vfull
    if ENV[E_BUOY] != 0.0 and rv > 0.0:
        fbx, fby, fbz = -rv * gi[0], -rv * gi[1], -rv * gi[2]
        out[0] += cy * fbz - cz * fby
        out[1] += cz * fbx - cx * fbz
        out[2] += cx * fby - cy * fbx
        out[3] += fbx
        out[4] += fby
        out[5] += fbz
    if am:
        # Kirchhoff velocity terms with the flow at the wetted part's centre of buoyancy
        xw = pw[0] + Rw[0, 0] * cx + Rw[0, 1] * cy + Rw[0, 2] * cz
        yw = pw[1] + Rw[1, 0] * cx + Rw[1, 1] * cy + Rw[1, 2] * cz
        zw = pw[2] + Rw[2, 0] * cx + Rw[2, 1] * cy + Rw[2, 2] * cz
        flow_at(xw, yw, zw, t, FLOW, uw, duw)
        _to_link(Rw, uw[0], uw[1], uw[2], ul)
        # M_A [0; u × ω]
        tmp[0], tmp[1], tmp[2] = 0.0, 0.0, 0.0
        tmp[3] = ul[1] * wz - ul[2] * wy
        tmp[4] = ul[2] * wx - ul[0] * wz
        tmp[5] = ul[0] * wy - ul[1] * wx
        for r in range(6):
            s = 0.0
            for c in range(6):
                s += dM[r, c] * tmp[c]
            out[r] += s
        # v ×* M_A v − v_r ×* M_A v_r
        for r in range(6):
            s = 0.0
            for c in range(6):
                s += dM[r, c] * v[c]
            tmp[r] = s
        _crf_add(v[0:3], v[3:6], tmp[0:3], tmp[3:6], out, 1.0)
        for r in range(3):
            vr[r] = v[r]
            vr[3 + r] = v[3 + r] - ul[r]
        for r in range(6):
            s = 0.0
            for c in range(6):
                s += dM[r, c] * vr[c]
            tmp[r] = s
        _crf_add(vr[0:3], vr[3:6], tmp[0:3], tmp[3:6], out, -1.0)
