"""The flow field compiled for the kernels (Numba, allocation-free): current profile ×
schedule + linear waves, and the wave elevation.

Pack once per environment, evaluate per point inside a kernel::

    flow = pack_flow(env)            # tuple of read-only float arrays (cached on env)
    flow_at(x, y, z, t, flow, u, du) # u, du (3,) world m/s, m/s²
    eta = eta_at(x, y, t, flow)      # m above the still surface

``flow`` is ``(FLOW_HDR, WAVES, PZ, PV, CURRENT, SCHED_T, SCHED_S)``: the header columns
``F_*`` (hydro/environment.py), the wave table columns ``W_*`` (hydro/waves.py), the profile
table PZ (k,) depth below the still surface (m) and PV (k, 3) current there (m/s), the
reference current (3,) and the schedule (times, scale). The formulas are those of the NumPy
path (hydro/waves.py, hydro/profiles.py), which the tests compare to 1e-12.

Imports Numba: import this module only from compiled code paths.
"""

from __future__ import annotations

import math

from hydroarm.dynamics.spatial_nb import jit
from hydroarm.hydro.environment import (
    F_DEPTH,
    F_EXP,
    F_NPROF,
    F_NWAVES,
    F_PKIND,
    F_STRETCH,
    F_SURF,
    pack_flow,
)
from hydroarm.hydro.profiles import P_POWER, P_UNIFORM
from hydroarm.hydro.waves import (
    W_A,
    W_AW,
    W_AW2,
    W_COS,
    W_INVDEN,
    W_K,
    W_OMEGA,
    W_PHASE,
    W_SIN,
)

__all__ = ["depth_factors_at", "eta_at", "flow_at", "pack_flow", "schedule_scale"]


@jit
def schedule_scale(t, times, scale):
    """(s, ds/dt) of the piecewise-linear schedule at time t (s): held beyond its ends, the
    right-hand slope at a breakpoint (as hydro/schedule_nb.current_at)."""
    k = times.shape[0]
    if t != t:
        return t, t
    if k == 1 or t < times[0]:
        return scale[0], 0.0
    if t >= times[k - 1]:
        return scale[k - 1], 0.0
    lo = 0
    hi = k - 1
    while hi - lo > 1:  # times[lo] <= t < times[hi]
        mid = (lo + hi) // 2
        if times[mid] <= t:
            lo = mid
        else:
            hi = mid
    h = times[lo + 1] - times[lo]
    d = scale[lo + 1] - scale[lo]
    return scale[lo] + ((t - times[lo]) / h) * d, d / h


@jit
def depth_factors_at(k, invden, zr, depth):
    """(C, S) = (cosh, sinh)(k(z'+d)) / sinh(kd) at height zr = z' above the still surface (m),
    held at the bed; ``depth`` < 0 is deep water (C = S = e^{kz'})."""
    if depth < 0.0:
        e = math.exp(k * zr)
        return e, e
    if zr < -depth:
        zr = -depth
    s = k * (zr + depth)
    e = math.exp(k * zr)
    return e * (1.0 + math.exp(-2.0 * s)) * invden, e * -math.expm1(-2.0 * s) * invden


@jit
def eta_at(x, y, t, flow):
    """Wave elevation η (m above the still surface) at world (x, y) (m), time t (s); 0
    without waves."""
    HDR, WAVES = flow[0], flow[1]
    eta = 0.0
    for j in range(int(HDR[F_NWAVES])):
        w = WAVES[j]
        th = w[W_K] * (x * w[W_COS] + y * w[W_SIN]) - w[W_OMEGA] * t + w[W_PHASE]
        eta += w[W_A] * math.cos(th)
    return eta


@jit
def flow_at(x, y, z, t, flow, out_u, out_du):
    """Write the fluid velocity (m/s) and local acceleration ∂u/∂t (m/s²), world frame, at
    world point (x, y, z) (m) and time t (s) into ``out_u`` (3,) and ``out_du`` (3,): the
    current (profile × schedule) plus the waves (hydro/waves.py for the stretching choices).
    Allocation-free; not masked above the surface."""
    HDR, WAVES, PZ, PV, CUR, ST, SS = flow
    s, ds = schedule_scale(t, ST, SS)
    kind = int(HDR[F_PKIND])
    zr = z - HDR[F_SURF]
    d = HDR[F_DEPTH]
    if kind == P_UNIFORM:
        vx, vy, vz = CUR[0], CUR[1], CUR[2]
    elif kind == P_POWER:
        zc = zr
        if zc < -d:
            zc = -d
        if zc > 0.0:
            zc = 0.0
        f = ((d + zc) / d) ** HDR[F_EXP]
        vx, vy, vz = f * CUR[0], f * CUR[1], f * CUR[2]
    else:
        n = int(HDR[F_NPROF])
        zeta = -zr
        if zeta <= PZ[0]:
            vx, vy, vz = PV[0, 0], PV[0, 1], PV[0, 2]
        elif zeta >= PZ[n - 1]:
            vx, vy, vz = PV[n - 1, 0], PV[n - 1, 1], PV[n - 1, 2]
        else:
            lo = 0
            hi = n - 1
            while hi - lo > 1:  # PZ[lo] <= zeta < PZ[hi]
                mid = (lo + hi) // 2
                if PZ[mid] <= zeta:
                    lo = mid
                else:
                    hi = mid
            r = zeta - PZ[lo]
            h = PZ[lo + 1] - PZ[lo]
            vx = (PV[lo + 1, 0] - PV[lo, 0]) / h * r + PV[lo, 0]
            vy = (PV[lo + 1, 1] - PV[lo, 1]) / h * r + PV[lo, 1]
            vz = (PV[lo + 1, 2] - PV[lo, 2]) / h * r + PV[lo, 2]
    out_u[0], out_u[1], out_u[2] = vx * s, vy * s, vz * s
    out_du[0], out_du[1], out_du[2] = vx * ds, vy * ds, vz * ds
    m = int(HDR[F_NWAVES])
    if m == 0:
        return
    mode = int(HDR[F_STRETCH])
    ze = zr
    if mode == 2:
        eta = eta_at(x, y, t, flow)
        ze = zr - eta if d < 0.0 else (zr - eta) * d / (d + eta)
    for j in range(m):
        w = WAVES[j]
        k = w[W_K]
        th = k * (x * w[W_COS] + y * w[W_SIN]) - w[W_OMEGA] * t + w[W_PHASE]
        if mode == 1 and ze > 0.0:
            C0 = 1.0 if d < 0.0 else (1.0 + math.exp(-2.0 * k * d)) * w[W_INVDEN]
            kz = k * ze
            C = C0 + kz
            S = 1.0 + kz * C0
        else:
            C, S = depth_factors_at(k, w[W_INVDEN], ze, d)
        c = math.cos(th)
        sn = math.sin(th)
        uh = w[W_AW] * C * c
        ah = w[W_AW2] * C * sn
        out_u[0] += uh * w[W_COS]
        out_u[1] += uh * w[W_SIN]
        out_u[2] += w[W_AW] * S * sn
        out_du[0] += ah * w[W_COS]
        out_du[1] += ah * w[W_SIN]
        out_du[2] -= w[W_AW2] * S * c
