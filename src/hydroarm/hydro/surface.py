"""Clipping a cylinder segment at the free surface, analytically (NumPy and compiled).

A segment is its axis from world point p0 to p1 (m) with radius r (m). Its wetted part is the
sub-interval [s0, s1] ⊆ [0, 1] of the axis (fractions of the length from p0) below the free
surface z = surface_z + η(x, y, t):

- the surface is treated locally as the horizontal plane z = h through the surface point above
  the axis's crossing: for a still surface h = surface_z exactly; with waves h is found by a
  fixed number (``CLIP_ITERATIONS`` = 4) of fixed-point steps s ← crossing of the plane
  z = surface_z + η(x(s), y(s), t), started from the still-water crossing. A vertical segment is
  exact after one step; an inclined one converges like (wave slope × cot(inclination))^n.
  A segment wholly below the lowest trough (surface_z − Σ H/2) or above the highest crest skips
  the iteration (the same result, no η evaluations);
  A fixed count keeps [s0, s1] continuous in p0, p1 and t (no data-dependent stopping);
- a horizontal segment (z0 == z1) is wholly wet or wholly dry by its axis against h at its
  midpoint: the one case where the axis rule jumps;
- an empty part is the degenerate interval at the segment's lower end (s0 == s1), so the
  centre stays continuous as the volume goes to 0; without a surface the segment is all wet.

Volume and centre of buoyancy are those strip theory sees: the axis clipped, V = π r² L
(s1 − s0) at the middle of the wetted axis, p0 + (s0 + s1)/2 (p1 − p0) — not the exact volume
of a cylinder cut by an oblique plane. Continuity as a link crosses the surface is what
matters; for a vertical link buoyancy is then linear in the submerged length.

Compiled, for a kernel (``flow = pack_flow(env)``, one float array; world end points)::

    s0, s1 = wet_interval(x0, y0, z0, x1, y1, z1, t, flow)
    s0, s1, volume = clip_cylinder(x0, y0, z0, x1, y1, z1, r, t, flow, centre_out)

Imports Numba (the NumPy functions here too); hydro/environment.py does not import it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hydroarm.hydro.flow_nb import eta_at
from hydroarm.hydro.packing import F_AMP, F_HAS_SURF, F_NWAVES, F_SURF, flow_views, pack_flow
from hydroarm.jit import kernel
from hydroarm.validation import InputError

if TYPE_CHECKING:
    from hydroarm.hydro.environment import Environment

#: fixed-point steps for the wetted interval under waves
CLIP_ITERATIONS = 4

__all__ = [
    "CLIP_ITERATIONS",
    "SegmentClip",
    "clip_cylinder",
    "clip_segment",
    "wet_interval",
    "wetted_interval",
]


class SegmentClip(NamedTuple):
    """A clipped segment (arrays of the broadcast shape ...): ``s0``, ``s1`` the wetted part
    of the axis (fractions of the length from p0), ``length`` the wetted axis length (m),
    ``volume`` π r² · length (m³), ``centre`` (..., 3) the middle of the wetted axis (world,
    m)."""

    s0: np.ndarray
    s1: np.ndarray
    length: np.ndarray
    volume: np.ndarray
    centre: np.ndarray


def _ends(p0, p1) -> tuple[np.ndarray, np.ndarray]:
    try:
        a, b = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"p0, p1 must be arrays of numbers (m), got {p0!r}, {p1!r}") from None
    if a.ndim < 1 or a.shape[-1] != 3 or b.ndim < 1 or b.shape[-1] != 3:
        raise InputError(f"p0, p1 must have shape (..., 3), got {a.shape} and {b.shape}")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise InputError("p0, p1 must be finite (m)")
    return np.broadcast_arrays(a, b)


def wetted_interval(p0, p1, env: Environment, t=0.0) -> tuple[np.ndarray, np.ndarray]:
    """(s0, s1): the wetted part of the axes from world ``p0`` to ``p1`` (..., 3) (m) at
    time(s) ``t`` (s, broadcastable) in ``env``, as fractions of the length (module
    docstring)."""
    a, b = _ends(p0, p1)
    tt = np.asarray(t, dtype=float)
    shape = np.broadcast_shapes(a.shape[:-1], tt.shape)
    if env.surface_z is None:
        return np.zeros(shape), np.ones(shape)
    a = np.broadcast_to(a, shape + (3,))
    b = np.broadcast_to(b, shape + (3,))
    surf = env.surface_z
    z0, dz = a[..., 2], b[..., 2] - a[..., 2]
    flat = dz == 0.0
    safe = np.where(flat, 1.0, dz)
    with np.errstate(over="ignore"):  # a nearly horizontal axis: ±inf, clipped to 0 or 1
        s = np.where(flat, 0.5, np.clip((surf - z0) / safe, 0.0, 1.0))
        h = np.full(shape, surf)
        amp = flow_views(pack_flow(env)).hdr[F_AMP]
        near = (np.maximum(z0, b[..., 2]) >= surf - amp) & (np.minimum(z0, b[..., 2]) <= surf + amp)
        if env.has_waves and near.any():
            d = b - a
            for _ in range(CLIP_ITERATIONS):
                x = a[..., 0] + s * d[..., 0]
                y = a[..., 1] + s * d[..., 1]
                h = np.where(near, surf + env.surface_elevation(np.stack([x, y], -1), tt), surf)
                s = np.where(flat, 0.5, np.clip((h - z0) / safe, 0.0, 1.0))
    wet = z0 <= h
    s0 = np.where(flat, np.where(wet, 0.0, 0.5), np.where(dz > 0.0, 0.0, s))
    s1 = np.where(flat, np.where(wet, 1.0, 0.5), np.where(dz > 0.0, s, 1.0))
    return s0, s1


def clip_segment(p0, p1, radius, env: Environment, t=0.0) -> SegmentClip:
    """The wetted part of cylinders with axes from world ``p0`` to ``p1`` (..., 3) (m) and
    ``radius`` (m, broadcastable) at time(s) ``t`` (s) in ``env``, as strip theory sees it:
    interval, wetted axis length, volume π r² L_wet and its centre (module docstring)."""
    a, b = _ends(p0, p1)
    r = np.asarray(radius, dtype=float)
    if not np.all(np.isfinite(r)) or np.any(r < 0):
        raise InputError(f"radius must be finite and >= 0 (m), got {radius!r}")
    s0, s1 = wetted_interval(a, b, env, t)
    d = b - a
    L = np.linalg.norm(d, axis=-1)
    length = L * (s1 - s0)
    volume = math.pi * r * r * length
    centre = a + (0.5 * (s0 + s1))[..., None] * d
    return SegmentClip(s0, s1, length, volume + 0.0 * length, centre)


# -------------------------------------------------------------------- compiled
@kernel
def wet_interval(x0, y0, z0, x1, y1, z1, t, flow):
    """(s0, s1): the wetted part of the axis from world (x0, y0, z0) to (x1, y1, z1) (m) at
    time t (s), fractions of the length; ``flow`` = pack_flow(env). Allocation-free."""
    if flow[F_HAS_SURF] == 0.0:
        return 0.0, 1.0
    surf = flow[F_SURF]
    dz = z1 - z0
    flat = dz == 0.0
    s = 0.5 if flat else min(max((surf - z0) / dz, 0.0), 1.0)
    h = surf
    amp = flow[F_AMP]
    if flow[F_NWAVES] > 0.0 and max(z0, z1) >= surf - amp and min(z0, z1) <= surf + amp:
        for _ in range(CLIP_ITERATIONS):
            h = surf + eta_at(x0 + s * (x1 - x0), y0 + s * (y1 - y0), t, flow)
            if not flat:
                s = min(max((h - z0) / dz, 0.0), 1.0)
    if flat:
        if z0 <= h:
            return 0.0, 1.0
        return 0.5, 0.5
    if dz > 0.0:
        return 0.0, s
    return s, 1.0


@kernel
def clip_cylinder(x0, y0, z0, x1, y1, z1, r, t, flow, out_c):
    """(s0, s1, volume): ``wet_interval`` and the strip-theory wetted volume π r² L (s1 − s0)
    (m³) of the cylinder of radius r (m); its centre (middle of the wetted axis, world m) is
    written into ``out_c`` (3,). Allocation-free."""
    s0, s1 = wet_interval(x0, y0, z0, x1, y1, z1, t, flow)
    dx, dy, dz = x1 - x0, y1 - y0, z1 - z0
    L = math.sqrt(dx * dx + dy * dy + dz * dz)
    sm = 0.5 * (s0 + s1)
    out_c[0] = x0 + sm * dx
    out_c[1] = y0 + sm * dy
    out_c[2] = z0 + sm * dz
    return s0, s1, math.pi * r * r * (L * (s1 - s0))
