"""Linear (Airy) waves in finite or infinite depth: components, dispersion, kinematics (NumPy).

A component of height H (m), period T (s), direction β (rad, the direction of propagation in
the world x-y plane, from +x towards +y) and phase φ (rad) has amplitude a = H/2, angular
frequency ω = 2π/T, wave number k from the dispersion relation ω² = g k tanh(k d) (deep water,
d = ∞: ω² = g k), and phase function

    θ(x, y, t) = k (x cos β + y sin β) − ω t + φ          (x, y world, m; t s)

Elevation above the still surface and particle kinematics (world frame; z' = z − surface_z,
the height above the still surface, −d ≤ z' ≲ η):

    η   = a cos θ
    u_h = a ω C(z') cos θ     along (cos β, sin β)        C = cosh(k(z'+d)) / sinh(kd)
    w   = a ω S(z') sin θ     vertical                    S = sinh(k(z'+d)) / sinh(kd)
    ∂u_h/∂t = a ω² C sin θ,   ∂w/∂t = −a ω² S cos θ       (deep water: C = S = e^{kz'})

The acceleration is the local one, ∂u/∂t: linear theory drops the convective terms (u·∇)u,
which are of second order in the wave steepness ka. Components are summed (superposition).

Points above the still surface (z' > 0, inside a crest) — ``stretching``:

- ``"none"`` (default): the formulas above evaluated at the point itself (the common choice;
  C and S grow like e^{kz'} there, a slight overestimate in crests);
- ``"extrapolate"``: linear extrapolation from z' = 0, C ≈ C(0) + k z' S(0), S ≈ S(0) + k z' C(0);
- ``"wheeler"``: Wheeler stretching, every point evaluated at z_s = (z' − η) d / (d + η)
  (deep water: z_s = z' − η), which maps the wetted column [−d, η] onto [−d, 0]; the
  acceleration is ∂u/∂t at the stretched point (the rate of change of z_s is neglected). It uses
  the summed η, so it is not a superposition of the components' own fields.

Below the bed (z' < −d) the kinematics are held at their bed values. C and S are evaluated as
e^{kz'} (1 ± e^{−2k(z'+d)}) / (1 − e^{−2kd}) (expm1 for the differences), which neither
overflows in deep water nor loses accuracy in shallow water.

The dispersion relation is solved by Newton's method on x tanh x = ω² d / g (x = kd) from
Fenton & McKee's (1990) explicit approximation kd ≈ y coth(y^{3/4})^{2/3}, y = ω² d/g
(within 1.7 %), to machine precision (a relative residual of a few 1e-16).

The packed wave table ``(m, WAVE_COLS)`` used here and by the compiled ``hydro/flow_nb.py``
has columns ``W_A`` a (m) | ``W_K`` k (rad/m) | ``W_OMEGA`` ω (rad/s) | ``W_COS``, ``W_SIN``
cos β, sin β | ``W_PHASE`` φ (rad) | ``W_INVDEN`` 1 / (1 − e^{−2kd}) (1 in deep water)
| ``W_AW`` a ω (m/s) | ``W_AW2`` a ω² (m/s²).

This module imports NumPy only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from hydroarm.validation import InputError

#: at most this many wave components in one environment
MAX_WAVES = 1000
STRETCHING = ("none", "extrapolate", "wheeler")

W_A, W_K, W_OMEGA, W_COS, W_SIN, W_PHASE, W_INVDEN, W_AW, W_AW2 = range(9)
WAVE_COLS = 9

_WAVE_KEYS = ("height", "period", "direction", "direction_deg", "phase", "phase_deg")


def _is_number(x) -> bool:
    return isinstance(x, int | float | np.integer | np.floating) and not isinstance(
        x, bool | np.bool_
    )


def _check_wave(height, period, direction, phase, where: str) -> tuple[float, ...]:
    """The four values as floats, or InputError naming ``where.<key>``."""
    out = []
    for key, v, unit in (
        ("height", height, "m"),
        ("period", period, "s"),
        ("direction", direction, "rad"),
        ("phase", phase, "rad"),
    ):
        if not _is_number(v) or not math.isfinite(v):
            raise InputError(f"{where}.{key} must be a finite number ({unit}), got {v!r}")
        out.append(float(v) + 0.0)
    if out[0] < 0.0:
        raise InputError(f"{where}.height must be >= 0 (m, crest to trough), got {height!r}")
    if out[1] <= 0.0:
        raise InputError(f"{where}.period must be > 0 (s), got {period!r}")
    return tuple(out)


@dataclass(frozen=True)
class Wave:
    """One linear wave component: ``height`` H (m, crest to trough, >= 0), ``period`` T (s,
    > 0), ``direction`` β (rad, direction of propagation in the world x-y plane, from +x
    towards +y), ``phase`` φ (rad; η = H/2 · cos(k(x cos β + y sin β) − ωt + φ))."""

    height: float
    period: float
    direction: float = 0.0
    phase: float = 0.0

    def __post_init__(self) -> None:
        vals = _check_wave(self.height, self.period, self.direction, self.phase, "Wave")
        for key, v in zip(("height", "period", "direction", "phase"), vals, strict=True):
            object.__setattr__(self, key, v)

    @property
    def amplitude(self) -> float:
        """a = H/2 (m)."""
        return 0.5 * self.height

    @property
    def omega(self) -> float:
        """ω = 2π/T (rad/s)."""
        return 2.0 * math.pi / self.period

    def wave_number(self, depth: float | None = None, g: float = 9.81) -> float:
        """k (rad/m) in water of ``depth`` (m, None = deep) under gravity ``g`` (m/s²)."""
        return float(wave_number(self.omega, depth, g))

    def wavelength(self, depth: float | None = None, g: float = 9.81) -> float:
        """λ = 2π/k (m)."""
        return 2.0 * math.pi / self.wave_number(depth, g)

    def to_dict(self) -> dict[str, float]:
        """Plain floats for a scenario file (angles in rad)."""
        return {
            "height": self.height,
            "period": self.period,
            "direction": self.direction,
            "phase": self.phase,
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "wave") -> Wave:
        """From a table with ``height``, ``period`` and optionally ``direction`` (rad) or
        ``direction_deg``, ``phase`` (rad) or ``phase_deg``. Errors name ``where.<key>``."""
        if isinstance(d, Wave):
            return d
        if not isinstance(d, Mapping):
            raise InputError(
                f"{where} must be a table with height, period, direction, phase, got {d!r}"
            )
        for key in d:
            if key not in _WAVE_KEYS:
                raise InputError(
                    f"unknown key {f'{where}.{key}'!r}; allowed: {', '.join(_WAVE_KEYS)}"
                )
        for key in ("height", "period"):
            if key not in d:
                raise InputError(f"{where}.{key} is missing")
        angles = {}
        for key in ("direction", "phase"):
            deg = f"{key}_deg"
            if key in d and deg in d:
                raise InputError(f"{where}: give {key} (rad) or {deg}, not both")
            if deg in d:
                v = d[deg]
                if not _is_number(v) or not math.isfinite(v):
                    raise InputError(f"{where}.{deg} must be a finite number (°), got {v!r}")
                angles[key] = math.radians(float(v))
            else:
                angles[key] = d.get(key, 0.0)
        vals = _check_wave(d["height"], d["period"], angles["direction"], angles["phase"], where)
        return cls(*vals)


# -------------------------------------------------------------------- dispersion
def fenton_start(y: np.ndarray) -> np.ndarray:
    """Fenton & McKee (1990): kd ≈ y · coth(y^{3/4})^{2/3} for y = ω² d / g (within 1.7 %)."""
    y = np.asarray(y, dtype=float)
    return y / np.tanh(y**0.75) ** (2.0 / 3.0)


def wave_number(omega, depth: float | None = None, g: float = 9.81) -> np.ndarray:
    """Wave number k (rad/m) solving ω² = g k tanh(k d) to machine precision for angular
    frequencies ``omega`` (rad/s, > 0, any shape), water ``depth`` d (m, > 0; None = deep
    water, k = ω²/g) and gravity ``g`` (m/s², > 0). Newton on x tanh x = ω²d/g from Fenton's
    start; a float for a scalar ``omega``."""
    w = np.asarray(omega, dtype=float)
    if depth is None:
        k = w * w / g
    else:
        y = w * w * (depth / g)
        x = fenton_start(y)
        for _ in range(30):
            th = np.tanh(x)
            dx = (x * th - y) / (th + x * (1.0 - th * th))
            x = x - dx
            if np.all(np.abs(dx) <= 1e-16 * x):
                break
        k = x / depth
    return k[()] if k.ndim == 0 else k


def wave_table(waves, depth: float | None, g: float) -> np.ndarray:
    """The packed (m, WAVE_COLS) table of ``waves`` (Wave components) in water of ``depth``
    (m, None = deep) under gravity ``g`` (m/s²); columns in the module docstring."""
    m = len(waves)
    T = np.zeros((m, WAVE_COLS))
    if m == 0:
        return T
    a = np.array([w.amplitude for w in waves])
    omega = np.array([w.omega for w in waves])
    beta = np.array([w.direction for w in waves])
    k = np.atleast_1d(wave_number(omega, depth, g))
    T[:, W_A] = a
    T[:, W_K] = k
    T[:, W_OMEGA] = omega
    T[:, W_COS] = np.cos(beta)
    T[:, W_SIN] = np.sin(beta)
    T[:, W_PHASE] = [w.phase for w in waves]
    T[:, W_INVDEN] = 1.0 if depth is None else 1.0 / -np.expm1(-2.0 * k * depth)
    T[:, W_AW] = a * omega
    T[:, W_AW2] = a * omega * omega
    return T


# -------------------------------------------------------------------- kinematics
def depth_factors(k: float, invden: float, zr, depth: float | None):
    """C = cosh(k(z'+d))/sinh(kd) and S = sinh(k(z'+d))/sinh(kd) at heights ``zr`` = z' (m)
    above the still surface, held at the bed below it (deep water: C = S = e^{kz'}); arrays."""
    zr = np.asarray(zr, dtype=float)
    if depth is None:
        e = np.exp(k * zr)
        return e, e
    zr = np.maximum(zr, -depth)
    s = k * (zr + depth)
    e = np.exp(k * zr)
    return e * (1.0 + np.exp(-2.0 * s)) * invden, e * -np.expm1(-2.0 * s) * invden


def elevation(table: np.ndarray, x, y, t) -> np.ndarray:
    """η (m, above the still surface) at world (x, y) (m) and time t (s), broadcast."""
    x, y, t = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, t)))
    eta = np.zeros(x.shape)
    for row in table:
        th = row[W_K] * (x * row[W_COS] + y * row[W_SIN]) - row[W_OMEGA] * t + row[W_PHASE]
        eta += row[W_A] * np.cos(th)
    return eta


def kinematics(
    table: np.ndarray, depth: float | None, stretching: str, x, y, zr, t
) -> tuple[np.ndarray, np.ndarray]:
    """Summed wave particle velocity (..., 3) (m/s) and local acceleration ∂u/∂t (..., 3)
    (m/s², world frame) at world (x, y), height ``zr`` = z − surface_z above the still surface
    (m) and time t (s), all broadcast; ``stretching`` as in the module docstring."""
    x, y, zr, t = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, zr, t)))
    u = np.zeros(x.shape + (3,))
    du = np.zeros(x.shape + (3,))
    if table.shape[0] == 0:
        return u, du
    ze = zr
    if stretching == "wheeler":
        eta = elevation(table, x, y, t)
        ze = zr - eta if depth is None else (zr - eta) * depth / (depth + eta)
    for row in table:
        k = row[W_K]
        th = k * (x * row[W_COS] + y * row[W_SIN]) - row[W_OMEGA] * t + row[W_PHASE]
        if stretching == "extrapolate":
            C, S = depth_factors(k, row[W_INVDEN], np.minimum(ze, 0.0), depth)
            C0 = 1.0 if depth is None else (1.0 + math.exp(-2.0 * k * depth)) * row[W_INVDEN]
            above = ze > 0.0
            kz = k * ze
            C = np.where(above, C0 + kz, C)
            S = np.where(above, 1.0 + kz * C0, S)
        else:
            C, S = depth_factors(k, row[W_INVDEN], ze, depth)
        c, s = np.cos(th), np.sin(th)
        uh = row[W_AW] * C * c
        ah = row[W_AW2] * C * s
        u[..., 0] += uh * row[W_COS]
        u[..., 1] += uh * row[W_SIN]
        u[..., 2] += row[W_AW] * S * s
        du[..., 0] += ah * row[W_COS]
        du[..., 1] += ah * row[W_SIN]
        du[..., 2] -= row[W_AW2] * S * c
    return u, du
