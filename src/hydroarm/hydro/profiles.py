"""Depth profiles of the current (NumPy).

A profile shapes the steady current vector u_c (``Environment.current``, world m/s) over the
water column; the ``current_schedule`` then scales the result in time:

- ``power``: u_c · ((d + z')/d)^α, the power law measured from the bed (α = 1/7 by default,
  z' = z − surface_z the height above the still surface, d the water depth): u_c at the still
  surface, 0 at the bed, (1/2)^α · u_c at mid depth; held at u_c above the still surface and
  at 0 below the bed. Needs ``surface_z`` and ``depth``.
- ``table``: rows of depth below the still surface ζ = surface_z − z (m, strictly increasing)
  and either a speed ``factor`` (times u_c) or a ``velocity`` (3,) per row (world m/s; the
  table then replaces u_c, which must be 0); linear interpolation in ζ, held constant beyond
  the first and last rows. Needs ``surface_z``.

Profiles are evaluated at the still-water geometry (no stretching under waves). The local
acceleration of the profiled current is u(z) · scale'(t): for a horizontal current that
varies only with z the convective term (u·∇)u vanishes, so that is exact.

The packed table used here and by the compiled ``hydro/flow_nb.py`` is ``PZ`` (k,) the
depths ζ (m) and ``PV`` (k, 3) the current at each (m/s, world, before the schedule).

This module imports NumPy only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from hydroarm.validation import InputError

#: at most this many rows in a profile table
MAX_PROFILE_ROWS = 10000
PROFILE_KINDS = ("power", "table")
#: packed profile kinds (FLOW_HDR[F_PKIND])
P_UNIFORM, P_POWER, P_TABLE = 0, 1, 2

_KEYS = ("kind", "exponent", "depth", "factor", "velocity")


def _is_number(x) -> bool:
    return isinstance(x, int | float | np.integer | np.floating) and not isinstance(
        x, bool | np.bool_
    )


def _ro(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float) + 0.0
    a.setflags(write=False)
    return a


def _array(v, where: str, ndim: int) -> np.ndarray:
    try:
        a = np.array(v, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where} must be numbers, got {v!r}") from None
    shape = "(k,)" if ndim == 1 else "(k, 3)"
    if a.ndim != ndim or a.shape[0] < 1 or (ndim == 2 and a.shape[1] != 3):
        raise InputError(f"{where} must have shape {shape} with k >= 1, got shape {a.shape}")
    if a.shape[0] > MAX_PROFILE_ROWS:
        raise InputError(f"{where} has {a.shape[0]} rows; at most {MAX_PROFILE_ROWS} allowed")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{where} must be finite, got {a.tolist()}")
    return _ro(a)


@dataclass(frozen=True, eq=False)
class CurrentProfile:
    """How the current varies with depth: ``kind`` "power" (``exponent`` α > 0, default 1/7)
    or "table" (``depth`` (k,) m below the still surface, strictly increasing, and exactly one
    of ``factor`` (k,) or ``velocity`` (k, 3) m/s world). See the module docstring."""

    kind: str = "power"
    exponent: float = 1.0 / 7.0
    depth: np.ndarray | None = None
    factor: np.ndarray | None = None
    velocity: np.ndarray | None = None

    def __post_init__(self) -> None:
        self._validate("current_profile")

    def _validate(self, where: str) -> None:
        set_ = object.__setattr__
        if self.kind not in PROFILE_KINDS:
            raise InputError(
                f"{where}.kind must be one of {', '.join(PROFILE_KINDS)}, got {self.kind!r}"
            )
        if self.kind == "power":
            a = self.exponent
            if not _is_number(a) or not math.isfinite(a) or a <= 0:
                raise InputError(f"{where}.exponent must be a finite number > 0, got {a!r}")
            set_(self, "exponent", float(a))
            for key in ("depth", "factor", "velocity"):
                if getattr(self, key) is not None:
                    raise InputError(f"{where}.{key} belongs to a table profile, not 'power'")
            return
        if self.depth is None:
            raise InputError(f"{where}.depth (m below the still surface) is missing")
        z = _array(self.depth, f"{where}.depth", 1)
        steps = np.diff(z)
        if np.any(steps <= 0):
            i = int(np.argmax(steps <= 0))
            raise InputError(
                f"{where}.depth must be strictly increasing, got depth[{i}]={z[i]:g} and "
                f"depth[{i + 1}]={z[i + 1]:g}"
            )
        set_(self, "depth", z)
        if (self.factor is None) == (self.velocity is None):
            raise InputError(f"{where} needs exactly one of factor or velocity")
        key = "factor" if self.factor is not None else "velocity"
        vals = _array(getattr(self, key), f"{where}.{key}", 1 if key == "factor" else 2)
        if vals.shape[0] != z.shape[0]:
            raise InputError(
                f"{where}.{key} must have one row per depth ({z.shape[0]}), got {vals.shape[0]}"
            )
        set_(self, key, vals)
        set_(self, "exponent", 1.0 / 7.0)

    # ---------------------------------------------------------------- constructors
    @classmethod
    def power(cls, exponent: float = 1.0 / 7.0) -> CurrentProfile:
        """The power law u_c ((d + z')/d)^exponent measured from the bed."""
        return cls("power", exponent)

    @classmethod
    def table(cls, depth, factor=None, velocity=None) -> CurrentProfile:
        """A table against depth below the still surface (m): a speed ``factor`` (k,) or a
        ``velocity`` (k, 3) (m/s, world) per row."""
        return cls("table", depth=depth, factor=factor, velocity=velocity)

    @property
    def replaces_current(self) -> bool:
        """True for a velocity table (the table is the current; ``current`` must be 0)."""
        return self.velocity is not None

    def velocity_table(self, current: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(PZ (k,), PV (k, 3)): the table's depths (m) and current vectors (m/s, world) for
        the reference current ``current`` (3,); a power law gives ([0], [current])."""
        if self.kind == "power":
            return _ro([0.0]), _ro(np.asarray(current, dtype=float)[None, :])
        if self.velocity is not None:
            return self.depth, self.velocity
        return self.depth, _ro(self.factor[:, None] * np.asarray(current, dtype=float)[None, :])

    # ---------------------------------------------------------------- files
    def to_dict(self) -> dict[str, Any]:
        """Plain types for a scenario file; ``from_dict`` inverts it."""
        if self.kind == "power":
            return {"kind": "power", "exponent": self.exponent}
        d: dict[str, Any] = {"kind": "table", "depth": [float(x) for x in self.depth]}
        if self.factor is not None:
            d["factor"] = [float(x) for x in self.factor]
        else:
            d["velocity"] = [[float(x) for x in row] for row in self.velocity]
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], where: str = "current_profile") -> CurrentProfile:
        """From a table: ``{kind="power", exponent=...}`` or ``{kind="table", depth=[...],
        factor=[...]}`` (or ``velocity=[[u, v, w], ...]``). Errors name ``where.<key>``."""
        if isinstance(d, CurrentProfile):
            return d
        if not isinstance(d, Mapping):
            raise InputError(f"{where} must be a table with a 'kind', got {d!r}")
        for key in d:
            if key not in _KEYS:
                raise InputError(f"unknown key {f'{where}.{key}'!r}; allowed: {', '.join(_KEYS)}")
        if "kind" not in d:
            raise InputError(f"{where}.kind is missing ('power' or 'table')")
        kw = dict(d)
        for key in ("depth", "factor", "velocity"):
            v = kw.get(key)
            if v is not None and not isinstance(v, list | tuple | np.ndarray):
                raise InputError(f"{where}.{key} must be a list of numbers, got {v!r}")
        if d["kind"] == "table" and "exponent" in kw:
            raise InputError(f"{where}.exponent belongs to a 'power' profile, not 'table'")
        obj = object.__new__(cls)
        for f in _KEYS:
            object.__setattr__(obj, f, kw.get(f, 1.0 / 7.0 if f == "exponent" else None))
        obj._validate(where)
        return obj

    # ---------------------------------------------------------------- value semantics
    def _key(self) -> tuple:
        def tup(a):
            return None if a is None else tuple(float(x) for x in np.ravel(a))

        return (self.kind, self.exponent, tup(self.depth), tup(self.factor), tup(self.velocity))

    def __eq__(self, other) -> bool:
        if not isinstance(other, CurrentProfile):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __repr__(self) -> str:
        if self.kind == "power":
            return f"CurrentProfile(power, exponent={self.exponent:.6g})"
        what = "factor" if self.factor is not None else "velocity"
        return f"CurrentProfile(table, {self.depth.shape[0]} rows of {what})"


def profile_current(
    kind: int, exponent: float, depth: float, PZ: np.ndarray, PV: np.ndarray, current, zr
) -> np.ndarray:
    """The steady current (..., 3) (m/s, world, before the schedule) at heights ``zr`` = z −
    surface_z above the still surface (m, any shape): packed ``kind`` (P_UNIFORM, P_POWER,
    P_TABLE), power ``exponent``, water ``depth`` (m; used by the power law), table ``PZ``,
    ``PV``, reference ``current`` (3,)."""
    zr = np.asarray(zr, dtype=float)
    cur = np.asarray(current, dtype=float)
    if kind == P_UNIFORM:
        return np.broadcast_to(cur, zr.shape + (3,)).copy()
    if kind == P_POWER:
        zc = np.minimum(np.maximum(zr, -depth), 0.0)
        f = ((depth + zc) / depth) ** exponent
        return f[..., None] * cur
    zeta = -zr
    out = np.empty(zr.shape + (3,))
    for j in range(3):
        out[..., j] = np.interp(zeta, PZ, PV[:, j])
    return out
