"""The flow field compiled for the kernels (Numba, allocation-free): current profile ×
schedule + linear waves, and the wave elevation.

Pack once per environment, evaluate per point inside a kernel::

    flow = pack_flow(env)            # one read-only float64 array (cached on env)
    flow_at(x, y, z, t, flow, u, du) # u, du (3,) world m/s, m/s²
    eta = eta_at(x, y, t, flow)      # m above the still surface

The layout of ``flow`` (header columns ``F_*``, then the wave rows ``W_*``, the profile table,
the schedule) is in hydro/packing.py, ``flow_views`` splits it for NumPy. Pass ``flow`` as
a plain array argument: the helpers index it flat and take no views, so a call costs no
reference counting. The formulas are those of the NumPy path (hydro/waves.py,
hydro/profiles.py), which the tests compare to 1e-12.

Imports Numba: import this module only from compiled code paths.
"""

from __future__ import annotations

import math

from hydroarm.hydro.packing import (
    F_CUR,
    F_DEPTH,
    F_EXP,
    F_NPROF,
    F_NSCHED,
    F_NWAVES,
    F_OPV,
    F_OPZ,
    F_OSS,
    F_OST,
    F_OWAVES,
    F_PKIND,
    F_STRETCH,
    F_SURF,
    flow_views,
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
    WAVE_COLS,
)
from hydroarm.jit import kernel

__all__ = ["depth_factors_at", "eta_at", "flow_at", "flow_views", "pack_flow", "schedule_scale"]


@kernel
def schedule_scale(t, flow):
    """(s, ds/dt) of the packed piecewise-linear current schedule at time t (s): held beyond
    its ends, the right-hand slope at a breakpoint (as Environment.current_velocity)."""
    k = int(flow[F_NSCHED])
    ot = int(flow[F_OST])
    os_ = int(flow[F_OSS])
    if t != t:
        return t, t
    if k == 1:
        return flow[os_], 0.0
    if t < flow[ot]:
        return flow[os_], 0.0
    if t >= flow[ot + k - 1]:
        return flow[os_ + k - 1], 0.0
    lo = 0
    hi = k - 1
    while hi - lo > 1:  # times[lo] <= t < times[hi]
        mid = (lo + hi) // 2
        if flow[ot + mid] <= t:
            lo = mid
        else:
            hi = mid
    h = flow[ot + lo + 1] - flow[ot + lo]
    d = flow[os_ + lo + 1] - flow[os_ + lo]
    return flow[os_ + lo] + ((t - flow[ot + lo]) / h) * d, d / h


@kernel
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


@kernel
def eta_at(x, y, t, flow):
    """Wave elevation η (m above the still surface) at world (x, y) (m), time t (s); 0
    without waves."""
    eta = 0.0
    o = int(flow[F_OWAVES])
    for j in range(int(flow[F_NWAVES])):
        b = o + j * WAVE_COLS
        th = (
            flow[b + W_K] * (x * flow[b + W_COS] + y * flow[b + W_SIN])
            - flow[b + W_OMEGA] * t
            + flow[b + W_PHASE]
        )
        eta += flow[b + W_A] * math.cos(th)
    return eta


@kernel
def _profile(zr, flow):
    """The steady current (m/s, world) at height zr above the still surface (m)."""
    kind = int(flow[F_PKIND])
    if kind == P_UNIFORM:
        return flow[F_CUR], flow[F_CUR + 1], flow[F_CUR + 2]
    if kind == P_POWER:
        d = flow[F_DEPTH]
        zc = zr
        if zc < -d:
            zc = -d
        if zc > 0.0:
            zc = 0.0
        f = ((d + zc) / d) ** flow[F_EXP]
        return f * flow[F_CUR], f * flow[F_CUR + 1], f * flow[F_CUR + 2]
    n = int(flow[F_NPROF])
    oz = int(flow[F_OPZ])
    ov = int(flow[F_OPV])
    zeta = -zr
    if zeta <= flow[oz]:
        return flow[ov], flow[ov + 1], flow[ov + 2]
    if zeta >= flow[oz + n - 1]:
        b = ov + 3 * (n - 1)
        return flow[b], flow[b + 1], flow[b + 2]
    lo = 0
    hi = n - 1
    while hi - lo > 1:  # PZ[lo] <= zeta < PZ[hi]
        mid = (lo + hi) // 2
        if flow[oz + mid] <= zeta:
            lo = mid
        else:
            hi = mid
    r = zeta - flow[oz + lo]
    h = flow[oz + lo + 1] - flow[oz + lo]
    a = ov + 3 * lo
    return (
        (flow[a + 3] - flow[a]) / h * r + flow[a],
        (flow[a + 4] - flow[a + 1]) / h * r + flow[a + 1],
        (flow[a + 5] - flow[a + 2]) / h * r + flow[a + 2],
    )


@kernel
def flow_at(x, y, z, t, flow, out_u, out_du):
    """Write the fluid velocity (m/s) and local acceleration ∂u/∂t (m/s²), world frame, at
    world point (x, y, z) (m) and time t (s) into ``out_u`` (3,) and ``out_du`` (3,): the
    current (profile × schedule) plus the waves (hydro/waves.py for the stretching choices);
    ``flow`` = pack_flow(env). Allocation-free; not masked above the surface."""
    s, ds = schedule_scale(t, flow)
    zr = z - flow[F_SURF]
    vx, vy, vz = _profile(zr, flow)
    out_u[0] = vx * s
    out_u[1] = vy * s
    out_u[2] = vz * s
    out_du[0] = vx * ds
    out_du[1] = vy * ds
    out_du[2] = vz * ds
    m = int(flow[F_NWAVES])
    if m == 0:
        return
    d = flow[F_DEPTH]
    mode = int(flow[F_STRETCH])
    ze = zr
    if mode == 2:
        eta = eta_at(x, y, t, flow)
        ze = zr - eta if d < 0.0 else (zr - eta) * d / (d + eta)
    o = int(flow[F_OWAVES])
    for j in range(m):
        b = o + j * WAVE_COLS
        k = flow[b + W_K]
        cb = flow[b + W_COS]
        sb = flow[b + W_SIN]
        th = k * (x * cb + y * sb) - flow[b + W_OMEGA] * t + flow[b + W_PHASE]
        if mode == 1 and ze > 0.0:
            C0 = 1.0 if d < 0.0 else (1.0 + math.exp(-2.0 * k * d)) * flow[b + W_INVDEN]
            kz = k * ze
            C = C0 + kz
            S = 1.0 + kz * C0
        else:
            C, S = depth_factors_at(k, flow[b + W_INVDEN], ze, d)
        c = math.cos(th)
        sn = math.sin(th)
        aw = flow[b + W_AW]
        aw2 = flow[b + W_AW2]
        uh = aw * C * c
        ah = aw2 * C * sn
        out_u[0] += uh * cb
        out_u[1] += uh * sb
        out_u[2] += aw * S * sn
        out_du[0] += ah * cb
        out_du[1] += ah * sb
        out_du[2] -= aw2 * S * c
