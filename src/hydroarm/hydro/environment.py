"""The fluid environment: density, viscosity, gravity, a current (uniform or with a depth
profile, optionally scaled in time), a free surface with linear waves, and switches for the
hydrodynamic effects.

An ``Environment`` is an immutable pydantic dataclass, validated when it is built (each field
by its type and constraints, the rules between fields once after them; every problem is one
``InputError`` line). Presets give the ITTC properties of seawater and fresh water (ITTC
Recommended Procedures and Guidelines 7.5-02-01-03 (2011), "Fresh Water and Seawater
Properties"), air at 20 °C and vacuum::

    env = Environment.seawater(15, current=(0.5, 0.0, 0.0))
    env.current_velocity(2.0)       # (3,) world m/s

The flow field (current profile × schedule + waves) at any world point::

    env = Environment.seawater(surface_z=0.0, depth=30.0, current=(0.5, 0, 0),
                               current_profile={"kind": "power"},
                               waves=[{"height": 1.0, "period": 6.0, "direction_deg": 30}])
    env.flow_velocity(points, t)      # (..., 3) world m/s
    env.surface_elevation(xy, t)      # (...) η, m above surface_z

This module imports NumPy and pydantic only; the compiled helpers for the kernels live in
``hydroarm.hydro.flow_nb`` (``flow_at``, ``eta_at`` on the packed flow array of
``hydroarm.hydro.packing.pack_flow``) and
``hydroarm.hydro.surface`` (segment clipping).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from functools import cached_property
from typing import TYPE_CHECKING, Annotated, Any, Literal

import numpy as np
from pydantic import (
    BeforeValidator,
    ConfigDict,
    Field,
    PlainValidator,
    ValidationError,
    ValidationInfo,
)
from pydantic.dataclasses import dataclass
from pydantic_core import ArgsKwargs, PydanticCustomError

from hydroarm.errors import InputError
from hydroarm.hydro.profiles import CurrentProfile, profile_current
from hydroarm.hydro.waves import MAX_WAVES, STRETCHING, W_K, Wave, elevation, kinematics

if TYPE_CHECKING:
    from hydroarm.hydro.packing import FlowViews

# ITTC 7.5-02-01-03 (2011), Table 3: standard seawater (absolute salinity 35.16504 g/kg) at
# 0.101325 MPa: temperature (°C), density (kg/m³, rounded here to 0.1 kg/m³),
# kinematic viscosity (m²/s). The ITTC table starts at 1 °C.
_SEAWATER_ITTC = (
    (1, 1028.1, 1.7926e-06),
    (2, 1028.0, 1.7341e-06),
    (3, 1027.9, 1.6787e-06),
    (4, 1027.8, 1.6262e-06),
    (5, 1027.7, 1.5762e-06),
    (6, 1027.6, 1.5288e-06),
    (7, 1027.5, 1.4836e-06),
    (8, 1027.3, 1.4406e-06),
    (9, 1027.2, 1.3995e-06),
    (10, 1027.0, 1.3604e-06),
    (11, 1026.8, 1.3230e-06),
    (12, 1026.6, 1.2873e-06),
    (13, 1026.4, 1.2532e-06),
    (14, 1026.2, 1.2205e-06),
    (15, 1026.0, 1.1892e-06),
    (16, 1025.8, 1.1592e-06),
    (17, 1025.6, 1.1304e-06),
    (18, 1025.3, 1.1028e-06),
    (19, 1025.1, 1.0763e-06),
    (20, 1024.8, 1.0508e-06),
    (21, 1024.5, 1.0263e-06),
    (22, 1024.3, 1.0027e-06),
    (23, 1024.0, 9.8002e-07),
    (24, 1023.7, 9.5818e-07),
    (25, 1023.4, 9.3713e-07),
    (26, 1023.1, 9.1683e-07),
    (27, 1022.8, 8.9726e-07),
    (28, 1022.4, 8.7837e-07),
    (29, 1022.1, 8.6014e-07),
    (30, 1021.8, 8.4253e-07),
)

# ITTC 7.5-02-01-03 (2011), Table 1: fresh water at 0.101325 MPa. ITTC tabulates the IAPWS-95
# density and the IAPWS 2008 viscosity; these rows were evaluated from those formulations and
# agree with the ITTC entries (e.g. 15 °C: 999.1026 kg/m³, 1.1386e-6 m²/s; 20 °C: 998.2072,
# 1.0034e-6). Density rounded to 0.1 kg/m³.
_FRESHWATER_ITTC = (
    (0, 999.8, 1.7920e-06),
    (1, 999.9, 1.7312e-06),
    (2, 999.9, 1.6736e-06),
    (3, 1000.0, 1.6191e-06),
    (4, 1000.0, 1.5673e-06),
    (5, 1000.0, 1.5182e-06),
    (6, 999.9, 1.4716e-06),
    (7, 999.9, 1.4272e-06),
    (8, 999.9, 1.3849e-06),
    (9, 999.8, 1.3447e-06),
    (10, 999.7, 1.3063e-06),
    (11, 999.6, 1.2697e-06),
    (12, 999.5, 1.2347e-06),
    (13, 999.4, 1.2012e-06),
    (14, 999.2, 1.1692e-06),
    (15, 999.1, 1.1386e-06),
    (16, 998.9, 1.1093e-06),
    (17, 998.8, 1.0811e-06),
    (18, 998.6, 1.0542e-06),
    (19, 998.4, 1.0283e-06),
    (20, 998.2, 1.0034e-06),
    (21, 998.0, 9.7950e-07),
    (22, 997.8, 9.5653e-07),
    (23, 997.5, 9.3442e-07),
    (24, 997.3, 9.1315e-07),
    (25, 997.0, 8.9266e-07),
    (26, 996.8, 8.7291e-07),
    (27, 996.5, 8.5388e-07),
    (28, 996.2, 8.3552e-07),
    (29, 995.9, 8.1781e-07),
    (30, 995.6, 8.0071e-07),
)

AIR_DENSITY = 1.204  # kg/m³, dry air at 20 °C, 101.325 kPa
AIR_VISCOSITY = 1.516e-5  # m²/s, dry air at 20 °C

_PRESETS = ("vacuum", "air", "seawater", "freshwater")
_SWITCHES = ("added_mass", "buoyancy", "drag", "munk_moment")
_REYNOLDS_KINDS = ("white", "cheng", "table")


def _ro(a) -> np.ndarray:
    out = np.array(a, dtype=float) + 0.0  # + 0.0 turns -0.0 into 0.0
    out.setflags(write=False)
    return out


def _is_number(x) -> bool:
    return isinstance(x, int | float | np.integer | np.floating) and not isinstance(
        x, bool | np.bool_
    )


def _water(table, temperature_c, what: str) -> tuple[float, float]:
    """(density, viscosity) at ``temperature_c`` by linear interpolation in the ITTC table."""
    t = np.array([r[0] for r in table], dtype=float)
    if not _is_number(temperature_c) or not math.isfinite(temperature_c):
        raise InputError(
            f"{what} temperature_c must be a finite number (°C), got {temperature_c!r}"
        )
    T = float(temperature_c)
    if not t[0] <= T <= t[-1]:
        raise InputError(
            f"{what} temperature_c={T:g} °C is outside the ITTC table range "
            f"[{t[0]:g}, {t[-1]:g}] °C"
        )
    rho = float(np.interp(T, t, [r[1] for r in table]))
    nu = float(np.interp(T, t, [r[2] for r in table]))
    return rho, nu


def _preset(preset: str, temperature_c: float = 15.0) -> dict[str, Any]:
    """The density, viscosity and name of a preset (``_PRESETS``)."""
    if preset == "vacuum":
        return {"density": 0.0, "viscosity": 0.0, "name": "vacuum"}
    if preset == "air":
        return {"density": AIR_DENSITY, "viscosity": AIR_VISCOSITY, "name": "air 20 °C"}
    table = _SEAWATER_ITTC if preset == "seawater" else _FRESHWATER_ITTC
    rho, nu = _water(table, temperature_c, preset)
    return {"density": rho, "viscosity": nu, "name": f"{preset} {float(temperature_c):g} °C"}


def _schedule_eval(times: np.ndarray, scale: np.ndarray, t: np.ndarray):
    """Scale factor and its right-hand time derivative at the times ``t`` (arrays)."""
    k = times.shape[0]
    s = np.empty_like(t)
    ds = np.zeros_like(t)
    before = t < times[0]
    after = t >= times[-1]
    nan = np.isnan(t)
    s[before] = scale[0]
    s[after] = scale[-1]
    s[nan] = np.nan
    inside = ~(before | after | nan)
    if k > 1 and inside.any():
        ti = t[inside]
        i = np.searchsorted(times, ti, side="right") - 1
        h = times[i + 1] - times[i]
        d = scale[i + 1] - scale[i]
        s[inside] = scale[i] + ((ti - times[i]) / h) * d
        ds[inside] = d / h
    return s, ds


# -------------------------------------------------------------------- field types
# Each field is checked once, by its type: pydantic for plain numbers, flags and names (the
# ``description`` is the message's "must be ..."), a validator below for arrays, the profile
# and the waves. The rules between fields are ``Environment.__post_init__``.

#: the pydantic error type of a validator's value of the wrong kind (``from_dict`` then names
#: the TOML type the key must have); its context's ``message`` is the constructor's text
_WRONG_TYPE = "environment_type"


def _number(v: Any) -> Any:
    """NumPy and Python numbers as floats (-0.0 as 0.0); anything else is left for the type."""
    return float(v) + 0.0 if _is_number(v) else v


def _flag(v: Any) -> Any:
    """A NumPy bool as a bool; anything else is left for the type."""
    return bool(v) if isinstance(v, np.bool_) else v


def _vec3(v: Any, info: ValidationInfo) -> np.ndarray:
    """Three finite numbers as a read-only float (3,) array."""
    where = f"Environment.{info.field_name}"
    try:
        arr = np.array(v, dtype=float)
    except (TypeError, ValueError):
        msg = f"{where} must be 3 numbers, got {v!r}"
        raise PydanticCustomError(_WRONG_TYPE, "{message}", {"message": msg}) from None
    if arr.shape != (3,):
        msg = f"{where} must have shape (3,), got shape {arr.shape}: {v!r}"
        raise PydanticCustomError(_WRONG_TYPE, "{message}", {"message": msg})
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{where} must be finite, got {arr.tolist()}")
    return _ro(arr)


def _schedule(sched: Any) -> tuple[np.ndarray, np.ndarray] | None:
    """None, or (times (k,), scale (k,)) as read-only float arrays, times strictly rising."""
    if sched is None:
        return None
    where = "Environment.current_schedule"
    if isinstance(sched, str | bytes | Mapping) or not hasattr(sched, "__len__") or len(sched) != 2:
        raise InputError(f"{where} must be a pair (times, scale) or None, got {sched!r}")
    out = []
    for name, a in zip(("times", "scale"), sched, strict=True):
        try:
            arr = np.array(a, dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{where} {name} must be numbers, got {a!r}") from None
        if arr.ndim != 1 or arr.shape[0] < 1:
            raise InputError(f"{where} {name} must be a 1-D array of length >= 1, got {a!r}")
        if not np.all(np.isfinite(arr)):
            raise InputError(f"{where} {name} must be finite, got {arr.tolist()}")
        out.append(_ro(arr))
    times, scale = out
    if times.shape != scale.shape:
        raise InputError(
            f"{where} times and scale must have the same length, got {times.shape[0]} and "
            f"{scale.shape[0]}"
        )
    steps = np.diff(times)
    if np.any(steps <= 0):
        i = int(np.argmax(steps <= 0))
        raise InputError(
            f"{where} times must be strictly increasing, got times[{i}]={times[i]:g} and "
            f"times[{i + 1}]={times[i + 1]:g}"
        )
    return times, scale


def _profile(v: Any) -> CurrentProfile | None:
    """None, a CurrentProfile, or its table (``CurrentProfile.from_dict``)."""
    if v is None:
        return None
    if not isinstance(v, CurrentProfile | Mapping):
        msg = f"Environment.current_profile must be a table with a 'kind', got {v!r}"
        raise PydanticCustomError(_WRONG_TYPE, "{message}", {"message": msg})
    return CurrentProfile.from_dict(v, "Environment.current_profile")


def _waves(v: Any) -> tuple[Wave, ...]:
    """At most MAX_WAVES components, each a Wave or its table (``Wave.from_dict``)."""
    if isinstance(v, str | bytes | Mapping | Wave) or not hasattr(v, "__len__"):
        msg = f"Environment.waves must be a list of wave components (tables), got {v!r}"
        raise PydanticCustomError(_WRONG_TYPE, "{message}", {"message": msg})
    if len(v) > MAX_WAVES:
        raise InputError(f"Environment.waves has {len(v)} components; at most {MAX_WAVES} allowed")
    return tuple(Wave.from_dict(w, f"Environment.waves[{i}]") for i, w in enumerate(v))


Density = Annotated[
    float,
    BeforeValidator(_number),
    Field(ge=0.0, allow_inf_nan=False, description="a finite number >= 0 (kg/m³)"),
]
Viscosity = Annotated[
    float,
    BeforeValidator(_number),
    Field(ge=0.0, allow_inf_nan=False, description="a finite number >= 0 (m²/s)"),
]
Switch = Annotated[bool, BeforeValidator(_flag), Field(description="True or False")]
Name = Annotated[str, Field(description="a string")]
SurfaceZ = Annotated[
    Annotated[float, BeforeValidator(_number), Field(allow_inf_nan=False)] | None,
    Field(description="a finite number (m) or None"),
]
Depth = Annotated[
    Annotated[float, BeforeValidator(_number), Field(gt=0.0, allow_inf_nan=False)] | None,
    Field(description="> 0 and finite (m), or None"),
]
Stretching = Annotated[
    Literal["none", "extrapolate", "wheeler"],
    Field(description=f"one of {', '.join(STRETCHING)}"),
]

if TYPE_CHECKING:
    Vector3 = np.ndarray
    Schedule = tuple[np.ndarray, np.ndarray] | None
    Profile = CurrentProfile | None
    Waves = tuple[Wave, ...]
else:  # the validators say what these are; pydantic need not build schemas for their types
    Vector3 = Annotated[Any, PlainValidator(_vec3)]
    Schedule = Annotated[Any, PlainValidator(_schedule)]
    Profile = Annotated[Any, PlainValidator(_profile)]
    Waves = Annotated[Any, PlainValidator(_waves)]

#: What ``from_dict`` says a key of a scenario file's table must be when its type is wrong.
_TOML_TYPES = {
    "density": "a number",
    "viscosity": "a number",
    "gravity": "a list of 3 numbers",
    "current": "a list of 3 numbers",
    "current_schedule": "a table with 'times' and 'scale' lists",
    **dict.fromkeys(_SWITCHES, "true or false"),
    "name": "a string",
    "surface_z": "a number (m)",
    "depth": "a number (m)",
    "current_profile": "a table with 'kind' ('power' or 'table')",
    "waves": "a list of tables (height, period, direction_deg, phase)",
    "wave_stretching": f"one of {', '.join(STRETCHING)}",
}


@dataclass(
    frozen=True,
    eq=False,
    config=ConfigDict(strict=True, extra="forbid", arbitrary_types_allowed=True),
)
class Environment:
    """The fluid around the arm, in world coordinates (SI).

    ``density`` ρ (kg/m³, 0 = no fluid), ``viscosity`` ν (kinematic, m²/s; 0 is allowed only
    when no segment uses a Reynolds-dependent C_d, see ``check_for_model``), ``gravity`` (3,)
    (m/s²), ``current`` (3,) (m/s), ``current_schedule`` an optional ``(times (k,) s,
    scale (k,))`` table: the current at time t is ``current * scale(t)``, piecewise-linear in
    t, held constant before the first and after the last time.

    Switches: ``added_mass``, ``buoyancy``, ``drag`` turn the effects on or off;
    ``munk_moment`` keeps the potential-flow (Munk) couple on oblique bodies, the v_r ×* M_A v_r
    part of the added-mass Coriolis term; ``munk_moment=False`` drops it (real separated flow
    shows much less of it).

    Free surface and flow field: ``surface_z`` the world z of the still-water
    surface (m; None = unbounded water everywhere), ``depth`` the water depth below it (m,
    > 0; None = deep; the bed is at z = surface_z − depth; needs ``surface_z``).
    ``current_profile`` a ``CurrentProfile`` (or its table: ``{"kind": "power", "exponent":
    1/7}``, ``{"kind": "table", "depth": [...], "factor": [...]}``, see hydro/profiles.py) that
    shapes ``current`` over depth; ``waves`` linear (Airy) components, ``Wave`` or tables
    ``{"height": H, "period": T, "direction_deg": β, "phase": φ}`` (at most 1000, needing
    ``surface_z``, gravity along −z and Σ H/2 < depth); ``wave_stretching`` "none",
    "extrapolate" or "wheeler": the kinematics above the still surface (hydro/waves.py).
    The current schedule scales the (profiled) current, not the waves.

    Arrays are stored as read-only float copies; equality compares values. Fields may be
    given by position or name; ``dataclasses.replace`` and ``with_`` validate again.
    """

    density: Density = 0.0
    viscosity: Viscosity = 0.0
    gravity: Vector3 = dataclasses.field(default_factory=lambda: _ro([0.0, 0.0, -9.81]))
    current: Vector3 = dataclasses.field(default_factory=lambda: _ro([0.0, 0.0, 0.0]))
    current_schedule: Schedule = None
    added_mass: Switch = True
    buoyancy: Switch = True
    drag: Switch = True
    munk_moment: Switch = True
    name: Name = ""
    surface_z: SurfaceZ = None
    depth: Depth = None
    current_profile: Profile = None
    waves: Waves = ()
    wave_stretching: Stretching = "none"

    def __post_init__(self) -> None:
        """The rules between fields (each field is valid by itself here)."""
        if self.depth is not None and self.surface_z is None:
            raise InputError(
                "Environment.depth needs surface_z (the world z of the still surface, m)"
            )
        prof = self.current_profile
        if prof is not None:
            if self.surface_z is None:
                raise InputError(
                    "Environment.current_profile needs surface_z (the world z of the still "
                    "surface, m)"
                )
            if prof.kind == "power" and self.depth is None:
                raise InputError(
                    "Environment.current_profile of kind 'power' needs depth (the water depth, "
                    "m): the power law is measured from the bed"
                )
            if prof.replaces_current and np.any(self.current != 0.0):
                raise InputError(
                    "Environment.current must be (0, 0, 0) with a current_profile velocity "
                    f"table (the table is the current), got {self.current.tolist()}"
                )
        if self.waves:
            if self.surface_z is None:
                raise InputError(
                    "Environment.waves need surface_z (the world z of the still surface, m)"
                )
            g = self.gravity
            if g[0] != 0.0 or g[1] != 0.0 or not g[2] < 0.0:
                raise InputError(
                    f"Environment.waves need gravity along -z, (0, 0, -g) with g > 0, got "
                    f"{g.tolist()}"
                )
            amp = sum(w.amplitude for w in self.waves)
            if self.depth is not None and amp >= self.depth:
                raise InputError(
                    f"Environment.waves: the sum of the amplitudes (H/2) is {amp:g} m, which "
                    f"must be less than depth={self.depth:g} m (troughs would reach the bed)"
                )

    # ---------------------------------------------------------------- presets
    @classmethod
    def vacuum(cls, **overrides) -> Environment:
        """No fluid: density 0, viscosity 0 (gravity still acts)."""
        return cls(**{**_preset("vacuum"), **overrides})

    @classmethod
    def air(cls, **overrides) -> Environment:
        """Dry air at 20 °C: ρ = 1.204 kg/m³, ν = 1.516e-5 m²/s."""
        return cls(**{**_preset("air"), **overrides})

    @classmethod
    def seawater(cls, temperature_c: float = 15.0, **overrides) -> Environment:
        """Standard seawater (S_A = 35.16504 g/kg) at ``temperature_c`` in [1, 30] °C, ITTC
        7.5-02-01-03 (2011) Table 3, linear between the tabulated degrees (15 °C: 1026.0 kg/m³,
        1.1892e-6 m²/s)."""
        return cls(**{**_preset("seawater", temperature_c), **overrides})

    @classmethod
    def freshwater(cls, temperature_c: float = 15.0, **overrides) -> Environment:
        """Fresh water at ``temperature_c`` in [0, 30] °C, ITTC 7.5-02-01-03 (2011) Table 1,
        linear between the tabulated degrees (15 °C: 999.1 kg/m³, 1.1386e-6 m²/s)."""
        return cls(**{**_preset("freshwater", temperature_c), **overrides})

    # ---------------------------------------------------------------- queries
    @property
    def has_fluid(self) -> bool:
        """True when there is a fluid (density > 0)."""
        return self.density > 0.0

    @property
    def is_vacuum(self) -> bool:
        """True when there is no fluid (density 0)."""
        return self.density == 0.0

    @property
    def has_current(self) -> bool:
        """True when the current is not zero somewhere at some time (a nonzero ``current``, or
        nonzero rows of a profile table, and, if there is a schedule, a nonzero scale
        somewhere). Waves are not a current (``has_waves``)."""
        prof = self.current_profile
        if prof is not None and prof.kind == "table":
            nonzero = bool(np.any(prof.velocity_table(self.current)[1] != 0.0))
        else:
            nonzero = bool(np.any(self.current != 0.0))
        if not nonzero:
            return False
        return self.current_schedule is None or bool(np.any(self.current_schedule[1] != 0.0))

    @property
    def has_surface(self) -> bool:
        """True when there is a free surface (``surface_z`` is set)."""
        return self.surface_z is not None

    @property
    def has_waves(self) -> bool:
        """True when some wave component has a nonzero height."""
        return any(w.height > 0.0 for w in self.waves)

    @property
    def has_profile(self) -> bool:
        """True when the current has a depth profile."""
        return self.current_profile is not None

    @property
    def has_flow_field(self) -> bool:
        """True when the flow varies in space (waves or a profile); otherwise the flow is the
        uniform ``current_velocity(t)`` everywhere."""
        return self.has_waves or self.has_profile

    @property
    def bed_z(self) -> float | None:
        """World z of the bed, surface_z − depth (m), or None (no surface, or deep water)."""
        if self.surface_z is None or self.depth is None:
            return None
        return self.surface_z - self.depth

    @property
    def wave_numbers(self) -> np.ndarray:
        """k (m,) (rad/m) of the wave components with a nonzero height, in order, from
        ω² = g k tanh(k d)."""
        return self._flow_views.waves[:, W_K].copy()

    # ---------------------------------------------------------------- flow field
    @cached_property
    def packed_flow(self) -> np.ndarray:
        """The flow field as one read-only float64 array for the compiled kernels (layout in
        hydro/packing.py, ``pack_flow``), built on first use and kept."""
        from hydroarm.hydro.packing import build_flow  # packing imports the model's code

        return build_flow(self)

    @cached_property
    def _flow_views(self) -> FlowViews:
        """``packed_flow`` split into its blocks (NumPy views)."""
        from hydroarm.hydro.packing import flow_views

        return flow_views(self.packed_flow)

    def flow(self, points, t=0.0) -> tuple[np.ndarray, np.ndarray]:
        """Fluid velocity (m/s) and local acceleration ∂u/∂t (m/s²), both (..., 3) world, at
        world ``points`` (..., 3) (m) and times ``t`` (s, a scalar or an array broadcastable
        with ``points[..., 0]``): the current (profile × schedule) plus the waves. Values are
        not masked above the surface: the formulas are evaluated wherever asked (see
        ``submerged``)."""
        from hydroarm.hydro.packing import F_DEPTH, F_EXP, F_PKIND

        P = _points(points, 3, "points")
        tt = _time_values(t)
        HDR, WAVES, PZ, PV, CUR, ST, SS = self._flow_views
        s, ds = _schedule_eval(ST, SS, tt.ravel())
        s, ds = s.reshape(tt.shape), ds.reshape(tt.shape)
        zr = P[..., 2] - self.surface_z if self.surface_z is not None else P[..., 2]
        vc = profile_current(int(HDR[F_PKIND]), HDR[F_EXP], HDR[F_DEPTH], PZ, PV, CUR, zr)
        u = vc * s[..., None]
        du = vc * ds[..., None]
        if WAVES.shape[0]:
            uw, duw = kinematics(
                WAVES, self.depth, self.wave_stretching, P[..., 0], P[..., 1], zr, tt
            )
            u = u + uw
            du = du + duw
        return u + 0.0, du + 0.0

    def flow_velocity(self, points, t=0.0) -> np.ndarray:
        """Fluid velocity (..., 3) (world, m/s) at world ``points`` (..., 3) (m) and time(s)
        ``t`` (s, broadcastable with ``points[..., 0]``): current (profile × schedule) + waves.
        Without a profile and waves, ``current_velocity(t)`` at every point."""
        return self.flow(points, t)[0]

    def flow_acceleration(self, points, t=0.0) -> np.ndarray:
        """Local fluid acceleration ∂u/∂t (..., 3) (world, m/s²) at world ``points`` (..., 3)
        (m) and time(s) ``t`` (s): the profiled current times the schedule's slope plus the
        waves' local acceleration (linear theory: convective terms neglected)."""
        return self.flow(points, t)[1]

    def surface_elevation(self, xy, t=0.0) -> np.ndarray:
        """Wave elevation η (...) (m, above ``surface_z``) at world ``xy`` (..., 2) (m; (..., 3)
        uses the first two) and time(s) ``t`` (s, broadcastable with ``xy[..., 0]``); 0 without
        waves. The surface is at world z = surface_z + η."""
        P = _points(xy, (2, 3), "xy")
        tt = _time_values(t)
        WAVES = self._flow_views.waves
        if WAVES.shape[0] == 0:
            return np.zeros(np.broadcast_shapes(P.shape[:-1], tt.shape))
        return elevation(WAVES, P[..., 0], P[..., 1], tt)

    def submerged(self, points, t=0.0) -> np.ndarray:
        """Bool (...): whether world ``points`` (..., 3) (m) are at or below the free surface
        z = surface_z + η(x, y, t) (all True without a surface)."""
        P = _points(points, 3, "points")
        tt = _time_values(t)
        if self.surface_z is None:
            return np.ones(np.broadcast_shapes(P.shape[:-1], tt.shape), dtype=bool)
        return P[..., 2] <= self.surface_z + self.surface_elevation(P[..., :2], tt)

    def current_velocity(self, t=0.0) -> np.ndarray:
        """Current velocity (3,) (world, m/s) at time ``t`` (s); for a 1-D array of times (T,),
        (T, 3) as ``current_velocities``."""
        if np.ndim(t) == 1:
            return self.current_velocities(t)
        s, _ = self._scale(np.array([_time(t)]))
        return self.current * s[0] + 0.0

    def current_acceleration(self, t=0.0) -> np.ndarray:
        """Current acceleration (3,) (world, m/s²) at time ``t`` (s): the slope of the
        piecewise-linear schedule, the right-hand one at a breakpoint, 0 beyond its ends. For a
        1-D array of times (T,), (T, 3) as ``current_accelerations``."""
        if np.ndim(t) == 1:
            return self.current_accelerations(t)
        _, ds = self._scale(np.array([_time(t)]))
        return self.current * ds[0] + 0.0

    def current_velocities(self, times) -> np.ndarray:
        """Current velocity (T, 3) (world, m/s) at each of the times (T,) (s)."""
        s, _ = self._scale(_times(times))
        return s[:, None] * self.current[None, :] + 0.0

    def current_accelerations(self, times) -> np.ndarray:
        """Current acceleration (T, 3) (world, m/s²) at each of the times (T,) (s)."""
        _, ds = self._scale(_times(times))
        return ds[:, None] * self.current[None, :] + 0.0

    def _scale(self, t: np.ndarray):
        times, scale = schedule_arrays(self)
        return _schedule_eval(times, scale, t)

    def check_for_model(self, model) -> None:
        """Raise InputError if this environment cannot evaluate ``model``'s drag: a fluid with
        viscosity 0 while drag is on and a segment uses a Reynolds-dependent C_d (white, cheng
        or table). The message names every such link and segment."""
        if not (self.has_fluid and self.drag and self.viscosity == 0.0):
            return
        bad = []
        bodies = list(model.links)
        payload = getattr(model, "payload", None)
        for b_index, body in enumerate(bodies + ([payload] if payload is not None else [])):
            what = "payload" if b_index >= len(bodies) else "link"
            for j, seg in enumerate(body.segments):
                if seg.drag.kind in _REYNOLDS_KINDS:
                    bad.append(f"{what} {body.name!r} segment {j} ({seg.drag.kind})")
        if bad:
            raise InputError(
                f"environment {self.name or 'custom'!r} has viscosity 0, but the Reynolds-"
                f"dependent drag of {', '.join(bad)} needs a kinematic viscosity > 0 (m²/s); "
                "set one, use a constant C_d, or switch drag off"
            )

    # ---------------------------------------------------------------- copies and files
    def with_(self, **changes) -> Environment:
        """A copy with the given fields changed (validated again), as ``dataclasses.replace``."""
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """Plain types (floats, lists, bools, str) for a scenario file; ``from_dict`` inverts it.
        ``current_schedule``, ``surface_z``, ``depth``, ``current_profile``, ``waves`` and
        ``wave_stretching`` are left out when unset (angles in rad)."""
        d: dict[str, Any] = {
            "name": self.name,
            "density": self.density,
            "viscosity": self.viscosity,
            "gravity": [float(x) for x in self.gravity],
            "current": [float(x) for x in self.current],
        }
        if self.current_schedule is not None:
            times, scale = self.current_schedule
            d["current_schedule"] = {
                "times": [float(x) for x in times],
                "scale": [float(x) for x in scale],
            }
        for key in _SWITCHES:
            d[key] = getattr(self, key)
        for key in ("surface_z", "depth"):
            if getattr(self, key) is not None:
                d[key] = getattr(self, key)
        if self.current_profile is not None:
            d["current_profile"] = self.current_profile.to_dict()
        if self.waves:
            d["waves"] = [w.to_dict() for w in self.waves]
        if self.wave_stretching != "none":
            d["wave_stretching"] = self.wave_stretching
        return d

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], source: str = "<dict>") -> Environment:
        """Build from plain types (e.g. a TOML table). Keys: the fields, or ``preset``
        ("vacuum", "air", "seawater", "freshwater") with ``temperature_c`` (water presets only)
        and any fields as overrides. Unknown keys and wrong types raise InputError naming the
        key and ``source``: every unknown key and every problem of the known ones, one a
        line."""
        if not isinstance(d, Mapping):
            raise InputError(f"{source}: an environment must be a table of keys, got {d!r}")
        allowed = [*_FIELDS, "preset", "temperature_c"]
        unknown = [
            f"{source}: unknown environment key {key!r}; allowed: {', '.join(allowed)}"
            for key in d
            if key not in allowed
        ]
        if not unknown:
            return cls._from_known(d, source)
        try:
            cls._from_known({k: v for k, v in d.items() if k in allowed}, source)
        except InputError as e:
            unknown += str(e).splitlines()
        raise InputError("\n".join(unknown))

    @classmethod
    def _from_known(cls, d: Mapping[str, Any], source: str) -> Environment:
        """``from_dict`` of a table without unknown keys."""
        preset = d.get("preset")
        if preset is not None and preset not in _PRESETS:
            raise InputError(
                f"{source}: environment key 'preset' must be one of {', '.join(_PRESETS)}, "
                f"got {preset!r}"
            )
        temperature = d.get("temperature_c")
        if temperature is not None:
            if preset not in ("seawater", "freshwater"):
                raise InputError(
                    f"{source}: environment key 'temperature_c' needs preset 'seawater' or "
                    f"'freshwater' (preset is {preset!r})"
                )
            if not _is_number(temperature):
                raise InputError(
                    f"{source}: environment key 'temperature_c' must be a number (°C), "
                    f"got {temperature!r}"
                )
        kwargs = {k: v for k, v in d.items() if k in _FIELDS}
        if kwargs.get("current_schedule") is not None:
            kwargs["current_schedule"] = _schedule_pair(kwargs["current_schedule"], source)
        if preset is not None:
            try:
                base = _preset(preset, 15.0 if temperature is None else temperature)
            except InputError as e:
                raise InputError(f"{source}: {e}") from None
            kwargs = {**base, **kwargs}
        out = object.__new__(cls)
        _validate(out, (), kwargs, source)
        return out

    # ---------------------------------------------------------------- value semantics
    def _key(self) -> tuple:
        return tuple(_hashable(getattr(self, name)) for name in _FIELDS)

    def __eq__(self, other) -> bool:
        if not isinstance(other, Environment):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self) -> int:
        return hash(self._key())

    def __reduce__(self):
        # pickled as its fields and built (validated) again: caches stay behind, arrays come
        # back read-only
        return (type(self), tuple(getattr(self, name) for name in _FIELDS))

    # ---------------------------------------------------------------- description
    def _conditions(self) -> list[str]:
        """What besides the fluid itself a description names: the current (its profile and
        schedule), the free surface, the waves and the effects switched off."""
        parts = []
        prof = self.current_profile
        if self.has_current:
            if prof is not None and prof.replaces_current:
                cur = f"current: a velocity table over {len(prof.depth)} depths"
            else:
                cur = f"current {_vector_text(self.current)} m/s"
                if prof is not None and prof.kind == "power":
                    cur += f" with a power profile (exponent {prof.exponent:.4g})"
                elif prof is not None:
                    cur += f" with a factor table over {len(prof.depth)} depths"
            if self.current_schedule is not None:
                cur += " scheduled in time"
            parts.append(cur)
        if self.surface_z is not None:
            depth = "deep water" if self.depth is None else f"depth {self.depth:g} m"
            parts.append(f"free surface at z = {self.surface_z:g} m, {depth}")
        waves = [w for w in self.waves if w.height > 0.0]
        if waves:
            what = "; ".join(
                f"H {w.height:g} m, T {w.period:g} s, heading {math.degrees(w.direction):g}°"
                for w in waves[:3]
            )
            more = f"; +{len(waves) - 3} more" if len(waves) > 3 else ""
            parts.append(f"{len(waves)} wave{'s' if len(waves) > 1 else ''} ({what}{more})")
        off = [k for k in _SWITCHES if not getattr(self, k)] if self.has_fluid else []
        if off:
            parts.append("off: " + ", ".join(off))
        return parts

    def describe(self) -> str:
        """The environment in one line for titles, legends, summaries and JSON: its name (or
        its density), then the current (vector, profile, schedule), the free surface, the
        waves and the effects switched off: ``"seawater 15 °C, current (0, 0.5, 0) m/s"``."""
        if self.name:
            head = self.name
        elif self.has_fluid:
            head = f"fluid ρ = {self.density:g} kg/m³"
        else:
            head = "vacuum"
        return ", ".join([head, *self._conditions()])

    def detail(self) -> dict[str, Any]:
        """The environment as plain data (SI) for JSON and saved summaries: ``description``
        (``describe()``), name, density (kg/m³), viscosity (m²/s), current (m/s), its schedule
        (times s, scale), the profile table, the free surface and depth (m), the waves (``Wave``
        tables, angles in rad) and the effects switched off."""
        return {
            "description": self.describe(),
            "name": self.name,
            "density_kg_m3": self.density,
            "viscosity_m2_s": self.viscosity,
            "current_m_s": [float(x) for x in self.current],
            "current_schedule": (
                None
                if self.current_schedule is None
                else {
                    k: [float(x) for x in a]
                    for k, a in zip(("times", "scale"), self.current_schedule, strict=True)
                }
            ),
            "current_profile": (
                None if self.current_profile is None else self.current_profile.to_dict()
            ),
            "surface_z_m": self.surface_z,
            "depth_m": self.depth,
            "waves": [w.to_dict() for w in self.waves],
            "wave_stretching": self.wave_stretching,
            "effects_off": [k for k in _SWITCHES if not getattr(self, k)],
        }

    def __repr__(self) -> str:
        parts = [repr(self.name)] if self.name else []
        if self.has_fluid:
            parts.append(f"rho={self.density:g} kg/m³, nu={self.viscosity:.5g} m²/s")
        else:
            parts.append("no fluid")
        if not np.array_equal(self.gravity, [0.0, 0.0, -9.81]):
            parts.append("gravity=" + _vector_text(self.gravity))
        parts += self._conditions()
        return f"Environment({', '.join(parts)})"


def environment_fields(env: Environment | None) -> dict[str, Any]:
    """The two keys every output that names a run's environment carries: ``environment``
    (``describe()``) and ``environment_detail`` (``detail()``); None is vacuum."""
    env = Environment.vacuum() if env is None else env
    return {"environment": env.describe(), "environment_detail": env.detail()}


def _vector_text(v: np.ndarray) -> str:
    """``(0, 0.5, 0)``: a 3-vector as the descriptions write it."""
    return "(" + ", ".join(f"{x:g}" for x in v) + ")"


_FIELDS = tuple(f.name for f in dataclasses.fields(Environment))


def _validate(obj: Environment, args: tuple, kwargs: dict[str, Any], source: str | None) -> None:
    """Validate ``args``/``kwargs`` into the new ``obj`` (pydantic); every problem becomes one
    line of the InputError: today's message for the field or rule at fault, and from a file
    (``source`` given) the key and the TOML type it must have."""
    try:
        obj.__pydantic_validator__.validate_python(ArgsKwargs(args, kwargs), self_instance=obj)
    except ValidationError as err:
        errors = err.errors(include_url=False)
        # a wrong call (an unknown field, too many positions) before the values it shifted
        errors.sort(key=lambda e: not e["type"].startswith("unexpected_"))
        if errors[0]["type"].startswith("unexpected_"):
            errors = errors[:1]  # the values after it are shifted: their errors are not theirs
        lines = dict.fromkeys(_message(e, source) for e in errors)  # in order, once each
        raise InputError("\n".join(lines)) from None


def _init(self: Environment, *args: Any, **kwargs: Any) -> None:
    """Build and validate an Environment (fields by position or name)."""
    _validate(self, args, kwargs, None)


# pydantic's own __init__ raises a ValidationError; this one raises the one-line InputError
_init.__qualname__ = "Environment.__init__"
Environment.__init__ = _init  # type: ignore[method-assign]


def _message(e: Any, source: str | None) -> str:
    """The text of one pydantic error ``e`` (ValidationError.errors() entry)."""
    kind, loc, ctx = e["type"], e["loc"], e.get("ctx") or {}
    if kind == "unexpected_keyword_argument":
        return f"Environment: unknown field {loc[0]!r}; fields: {', '.join(_FIELDS)}"
    if kind == "unexpected_positional_argument":
        return f"Environment takes at most {len(_FIELDS)} fields: {', '.join(_FIELDS)}"
    if isinstance(ctx.get("error"), InputError):  # a validator's or a rule's own message
        text, wrong_type = str(ctx["error"]), False
    elif kind == _WRONG_TYPE:
        text, wrong_type = ctx["message"], True
    else:  # pydantic's check of a plain field: the field's description says what it must be
        name = loc[0] if isinstance(loc[0], str) else _FIELDS[loc[0]]
        what = Environment.__pydantic_fields__[name].description
        text = f"Environment.{name} must be {what}, got {e['input']!r}"
        wrong_type = kind.endswith("_type") or kind == "literal_error"
    if source is None:
        return text
    if wrong_type:
        name = loc[0] if isinstance(loc[0], str) else _FIELDS[loc[0]]
        return f"{source}: environment key {name!r} must be {_TOML_TYPES[name]}, got {e['input']!r}"
    return f"{source}: {text}"


def _hashable(v: Any) -> Any:
    """A field's value with its arrays as tuples (for equality and hashing by value)."""
    if isinstance(v, np.ndarray):
        return tuple(v.tolist())
    if isinstance(v, tuple):
        return tuple(_hashable(x) for x in v)
    return v


def _schedule_pair(value: Any, source: str) -> tuple[list, list]:
    """A scenario file's ``current_schedule = {times = [...], scale = [...]}`` as the
    constructor's (times, scale) pair."""
    if not isinstance(value, Mapping):
        raise InputError(
            f"{source}: environment key 'current_schedule' must be "
            f"{_TOML_TYPES['current_schedule']}, got {value!r}"
        )
    for sub in value:
        if sub not in ("times", "scale"):
            raise InputError(
                f"{source}: unknown key {f'current_schedule.{sub}'!r}; allowed: times, scale"
            )
    pair = []
    for sub in ("times", "scale"):
        if sub not in value:
            raise InputError(f"{source}: environment key 'current_schedule.{sub}' is missing")
        a = value[sub]
        if not isinstance(a, list | tuple) or not a or not all(_is_number(x) for x in a):
            raise InputError(
                f"{source}: environment key 'current_schedule.{sub}' must be a non-empty "
                f"list of numbers, got {a!r}"
            )
        pair.append(list(a))
    return pair[0], pair[1]


def schedule_arrays(env: Environment) -> tuple[np.ndarray, np.ndarray]:
    """The current schedule as contiguous float arrays ``(times (k,), scale (k,))``, k >= 1,
    for the NumPy evaluation of the current; no schedule is ``([0.], [1.])`` (a constant
    current)."""
    if env.current_schedule is None:
        return _ro([0.0]), _ro([1.0])
    times, scale = env.current_schedule
    return times, scale


# -------------------------------------------------------------------- argument checks
def _points(p, dims, what: str) -> np.ndarray:
    try:
        arr = np.asarray(p, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be an array of numbers (m), got {p!r}") from None
    dims = (dims,) if isinstance(dims, int) else dims
    if arr.ndim < 1 or arr.shape[-1] not in dims:
        want = " or ".join(f"(..., {d})" for d in dims)
        raise InputError(f"{what} must have shape {want}, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what} must be finite (m)")
    return arr


def _time_values(t) -> np.ndarray:
    try:
        arr = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"time t must be numbers (s), got {t!r}") from None
    if not np.all(np.isfinite(arr)):
        raise InputError(f"time t must be finite (s), got {t!r}")
    return arr


def _time(t) -> float:
    if isinstance(t, np.ndarray) and t.ndim == 0:
        t = t[()]
    if not _is_number(t) or not math.isfinite(t):
        raise InputError(f"time t must be a finite number (s), got {t!r}")
    return float(t)


def _times(times) -> np.ndarray:
    try:
        arr = np.array(times, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"times must be an array of numbers (s), got {times!r}") from None
    if arr.ndim != 1:
        raise InputError(f"times must be 1-D (T,), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError("times must be finite")
    return arr
