"""``Result``: the time series of one simulation run, its summary, saving and figures.

Time runs along the first axis (T samples), joints along the second (n). Units: s, rad
(rad/s, rad/s²) for revolute and m (m/s, m/s²) for prismatic joints, N·m / N for joint
torques and forces, m, m/s, m/s² for centres of mass (world frame), [n; f] in N·m and N for
wrenches (world axes), J for energies.

A prescribed run (hydroarm.sim.prescribed) is a Result too: it also holds the vehicle series
(``vehicle``), None for a simulated run.

``save`` writes CSV tables (one per group, units in the header), ``result.npz`` (every array,
read back by ``Result.load``) and ``summary.json``, and for a prescribed run ``vehicle.csv``
and ``vehicle.npz``; ``plot`` writes the figures (hydroarm.viz.sim_plots; for a prescribed
run hydroarm.viz.paper_figures.plot_prescribed). Every file is written atomically: temporary
file, then rename. matplotlib loads only when ``plot`` runs.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import re
import types
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from hydroarm.errors import InputError
from hydroarm.fileio import write_atomic, write_atomic_with
from hydroarm.pickling import PickleByFields
from hydroarm.plant.breakdown import EFFECTS
from hydroarm.sim.events import SIMULATION_EVENT_KINDS, Event

JOINT_TYPES = ("revolute", "prismatic")
#: event kinds of a simulation run (hydroarm.sim.events)
EVENT_KINDS = SIMULATION_EVENT_KINDS
#: ``status`` as scipy.integrate.solve_ivp gives it: the run's end, and its default message
STATUS_MESSAGES = {
    0: "The run reached its end time.",
    1: "A termination event stopped the run.",
    -1: "The run failed (diverged).",
}
#: per joint type: units of q, q̇, q̈ and of the joint torque / force
UNITS = {
    "revolute": {"q": "rad", "qd": "rad/s", "qdd": "rad/s²", "tau": "N·m"},
    "prismatic": {"q": "m", "qd": "m/s", "qdd": "m/s²", "tau": "N"},
}
#: files ``save`` writes, in this order (summary.json last: a complete set ends with it)
CSV_FILES = (
    "joints.csv",
    "torques.csv",
    "torque_effects.csv",
    "com.csv",
    "wrenches.csv",
    "energy.csv",
    "events.csv",
)
#: the cumulative energy series of the work done on the arm (J): total − total[0] = their sum
#: − dissipated (docs/simulation.md, "The energy balance"); munk_work only with the Munk
#: moment off
ENERGY_WORKS = ("work_in", "flow_work", "munk_work")

NPZ_FILE = "result.npz"
SUMMARY_FILE = "summary.json"
NPZ_FORMAT = "hydroarm.sim.Result/1"
VEHICLE_CSV = "vehicle.csv"
VEHICLE_NPZ = "vehicle.npz"
VEHICLE_FORMAT = "hydroarm.sim.PrescribedResult/1"
#: A prescribed run's vehicle series: name → (shape after the time axis, "n": one per link;
#: unit). The vehicle reference point (the vehicle frame's origin) in the world frame, and
#: every link's CM relative to the vehicle, in the vehicle frame (hydroarm.sim.prescribed).
VEHICLE_SERIES: dict[str, tuple[tuple[Any, ...], str]] = {
    "base_position": ((3,), "m"),
    "base_velocity": ((3,), "m/s"),
    "base_acceleration": ((3,), "m/s²"),
    "base_rotation": ((3, 3), "1"),
    "base_angular_velocity": ((3,), "rad/s"),
    "base_angular_acceleration": ((3,), "rad/s²"),
    "com_position_vehicle": (("n", 3), "m"),
    "com_velocity_vehicle": (("n", 3), "m/s"),
    "com_acceleration_vehicle": (("n", 3), "m/s²"),
}

_JOINT_SERIES = ("q", "qd", "qdd", "q_ref", "qd_ref", "qdd_ref", "tau")
_COM_SERIES = ("com_position", "com_velocity", "com_acceleration")
_ARRAYS = ("t", *_JOINT_SERIES, *_COM_SERIES, "joint_wrench", "base_wrench")
_NAME_RE = re.compile(r"^[^,\"\r\n]+$")
_KEY_RE = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def _to_jsonable(x: Any) -> Any:
    """json.dumps ``default``: NumPy arrays and scalars as plain lists and numbers."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    raise TypeError(f"object of type {type(x).__name__} is not JSON data")


def _plain(value: Any, name: str) -> Any:
    """``value`` as plain JSON data (a deep copy, tuples as lists); InputError if it is not."""
    try:
        return json.loads(json.dumps(value, default=_to_jsonable))
    except (TypeError, ValueError) as e:
        raise InputError(f"{name} must be plain JSON data: {e}") from None


def _strict_json(value: Any) -> Any:
    """``value`` with NumPy types as plain ones and non-finite floats as None (strict JSON)."""
    if isinstance(value, Mapping):
        return {str(k): _strict_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_strict_json(v) for v in value]
    if isinstance(value, np.ndarray):
        return _strict_json(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def run_label(model_name: str, scenario_name: str) -> str:
    """What a title or summary line says about the run, once: the scenario's name, with the
    model's in parentheses when it differs ("adams (model seed)"); one name when they are the
    same or only one is known ("seed"); "" when neither is."""
    if model_name and scenario_name and model_name != scenario_name:
        return f"{scenario_name} (model {model_name})"
    return scenario_name or model_name


def csv_table(header: list[str], columns: list[np.ndarray]) -> str:
    """CSV text: the header row, then one row per sample; floats in their shortest exact
    form (they parse back to the same numbers)."""
    table = np.column_stack(columns)
    lines = [",".join(header)]
    lines.extend(",".join(map(repr, row)) for row in table.tolist())
    return "\n".join(lines) + "\n"


def _finite_stats(e: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per column of ``e`` (k, n): rms, max |e| and the row of that max, over the finite
    entries (NaN, and row -1, for a column with none)."""
    ok = np.isfinite(e)
    count = ok.sum(axis=0)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        sq = np.where(ok, e * e, 0.0).sum(axis=0)
        rms = np.sqrt(sq / count)
    a = np.where(ok, np.abs(e), -np.inf)
    if not e.shape[0]:
        nan = np.full(e.shape[1], np.nan)
        return nan, nan.copy(), np.full(e.shape[1], -1)
    row = np.argmax(a, axis=0)
    mx = a[row, np.arange(e.shape[1])]
    none = count == 0
    rms[none], mx[none] = np.nan, np.nan
    row = np.where(none, -1, row)
    return rms, mx, row


#: A simulated run's sample is at its effort limit when |τ| >= (1 − AT_LIMIT_RTOL) · limit (the
#: controller clips τ to exactly ±limit); a prescribed run's required τ is beyond the limit when
#: |τ| > (1 + AT_LIMIT_RTOL) · limit.
AT_LIMIT_RTOL = 1e-9


def limit_mask(tau: np.ndarray, limits: np.ndarray, beyond: bool = False) -> np.ndarray:
    """(T, n) whether each sample of ``tau`` (T, n) is at its joint's effort limit (``beyond``:
    past it), ``limits`` (n,) N·m / N, inf: none (AT_LIMIT_RTOL)."""
    lim = np.asarray(limits, dtype=float)
    with np.errstate(invalid="ignore"):
        if beyond:
            return np.abs(tau) > lim * (1.0 + AT_LIMIT_RTOL)
        return np.isfinite(lim) & (np.abs(tau) >= lim * (1.0 - AT_LIMIT_RTOL))


def sample_intervals(mask: np.ndarray) -> list[tuple[int, int]]:
    """The runs of consecutive True samples of ``mask`` (T,) as (first, last) indices."""
    m = np.concatenate(([False], np.asarray(mask, dtype=bool), [False]))
    d = np.diff(m.astype(np.int8))
    starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
    return [(int(a), int(b)) for a, b in zip(starts, ends, strict=True)]


def interval_span(t: np.ndarray, first: int, last: int) -> tuple[float, float]:
    """(start, end) s of the samples first…last, each holding until the next sample (zero-order
    hold, as the controller holds τ); the run's last sample ends the run: it adds no time."""
    return float(t[first]), float(t[min(last + 1, t.size - 1)])


def limit_events(
    t: np.ndarray,
    tau: np.ndarray,
    limits: np.ndarray,
    joint_names: Sequence[str],
    tau_units: Sequence[str],
    prescribed: bool = False,
    entries: Sequence[tuple[float, int]] = (),
) -> list[Event]:
    """One event per interval of samples at a joint's effort limit: "saturation" for a
    simulated run (with the torque the controller clipped to), "effort_limit" for a prescribed
    run (the required torque beyond the limit), each naming the limit hit (its sign), the
    interval's start and end and its duration. ``entries``: (time s, joint) of the controller's
    own saturation entries (every control instant); one that no sample interval covers (a
    saturation shorter than the output sampling) is an event of its own. Sorted by time."""
    mask = limit_mask(tau, limits, beyond=prescribed)
    T = t.size
    events: list[Event] = []
    covered: list[list[tuple[float, float]]] = [[] for _ in joint_names]
    for j, name in enumerate(joint_names):
        lim, unit = float(limits[j]), tau_units[j]
        for a, b in sample_intervals(mask[:, j]):
            t0, t1 = interval_span(t, a, b)
            covered[j].append((float(t[max(a - 1, 0)]), t1))
            end = ", to the end of the run" if b == T - 1 else ""
            if prescribed:
                peak = int(a + np.argmax(np.abs(tau[a : b + 1, j])))
                msg = (
                    f"the prescribed motion needs joint {name} τ beyond its effort limit "
                    f"{lim:g} {unit} from t = {t0:.4f} s to {t1:.4f} s ({t1 - t0:.4g} s{end}; "
                    f"peak {tau[peak, j]:.4g} {unit} at t = {t[peak]:.4f} s)"
                )
                events.append(Event(time=t0, kind="effort_limit", joint=j, message=msg))
            else:
                side = math.copysign(lim, float(tau[a, j]))
                msg = (
                    f"joint {name} torque saturated at {side:g} {unit} (its effort limit) from "
                    f"t = {t0:.4f} s to {t1:.4f} s ({t1 - t0:.4g} s{end})"
                )
                events.append(Event(time=t0, kind="saturation", joint=j, message=msg))
    for time_, j in entries:
        if not any(lo <= time_ <= hi for lo, hi in covered[j]):
            msg = (
                f"joint {joint_names[j]} torque saturated at t = {time_:.4f} s, between output "
                "samples (shorter than the output sampling)"
            )
            events.append(Event(time=time_, kind="saturation", joint=j, message=msg))
    return sorted(events, key=lambda e: (e.time, -1 if e.joint is None else e.joint))


@dataclass(frozen=True, kw_only=True, eq=False, repr=False)
class Result(PickleByFields):
    """One simulation run; time along the first axis (T samples), n joints. Keyword-only.

    Arrays (stored as read-only float copies):

    - ``t`` (T,) s, strictly increasing;
    - ``q``, ``qd``, ``qdd`` (T, n): joint position, velocity, acceleration (rad, rad/s,
      rad/s² for revolute joints; m, m/s, m/s² for prismatic ones); ``q_ref``, ``qd_ref``,
      ``qdd_ref`` (T, n): the reference trajectory, same units;
    - ``tau`` (T, n): the applied joint torque / force (N·m / N);
    - ``tau_effects``: effect name (hydroarm.plant.breakdown.EFFECTS) → (T, n), may be empty;
    - ``com_position``, ``com_velocity``, ``com_acceleration`` (T, n, 3): each link's centre of
      mass in the world frame (m, m/s, m/s²);
    - ``joint_wrench`` (T, n, 6): [n; f] (N·m, N) link i-1 exerts on link i through joint i,
      world axes; ``base_wrench`` (T, 6): what the arm exerts on the vehicle, world axes;
    - ``energy``: name → (T,) J (e.g. kinetic, fluid_kinetic, potential, total, and the
      cumulative work_in and dissipated), may be empty;
    - ``vehicle``: a prescribed run's vehicle series (VEHICLE_SERIES name → array, time
      first), None for a simulated run.

    ``events``: hydroarm.sim.events.Event (kind one of EVENT_KINDS, ``joint`` a 0-based index
    or None); dicts as Event.to_dict gives are accepted. ``joint_types``: "revolute" /
    "prismatic" per joint; ``link_names`` default link1 … linkn. ``meta``: plain JSON data
    (stored as a copy; NumPy values become lists and numbers); ``meta["effort_limits"]``, if
    given, is n limits (N·m / N; None or inf: none).

    ``status`` and ``message`` as scipy.integrate.solve_ivp gives them: 0 the run reached its
    end, 1 a termination event stopped it, -1 it failed (diverged); ``message`` a sentence
    (default STATUS_MESSAGES[status]). ``complete`` (status 0) is False for a run stopped
    early: then the arrays may hold non-finite samples, which the statistics skip, and T may
    be 0. The constructor checks what a caller can get wrong (shapes, lengths, names), not the
    values: a complete run's arrays are expected finite.
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    q_ref: np.ndarray
    qd_ref: np.ndarray
    qdd_ref: np.ndarray
    tau: np.ndarray
    com_position: np.ndarray
    com_velocity: np.ndarray
    com_acceleration: np.ndarray
    joint_wrench: np.ndarray
    base_wrench: np.ndarray
    joint_names: tuple[str, ...]
    joint_types: tuple[str, ...]
    tau_effects: Mapping[str, np.ndarray] = field(default_factory=dict)
    energy: Mapping[str, np.ndarray] = field(default_factory=dict)
    events: tuple[Event, ...] = ()
    model_name: str = ""
    scenario_name: str = ""
    link_names: tuple[str, ...] = ()
    meta: dict[str, Any] = field(default_factory=dict)
    status: int = 0
    message: str = ""
    vehicle: Mapping[str, np.ndarray] | None = None

    # -- validation: what a caller building one by hand can get wrong -----------------------

    def __post_init__(self) -> None:
        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        if isinstance(self.status, bool) or self.status not in STATUS_MESSAGES:
            raise InputError(f"status must be 0, 1 or -1 (as solve_ivp's), got {self.status!r}")
        put("status", int(self.status))
        if not isinstance(self.message, str):
            raise InputError(f"message must be a string, got {self.message!r}")
        put("message", self.message or STATUS_MESSAGES[self.status])
        t = self._array("t", self.t, None)
        if t.ndim != 1 or t.size < int(self.complete):
            raise InputError(
                f"t must have shape (T,) with T >= 1 samples (T = 0 only for a partial run), "
                f"got shape {t.shape}"
            )
        if t.size > 1 and not np.all(np.diff(t) > 0):
            k = int(np.argmax(~(np.diff(t) > 0)))
            raise InputError(
                f"t must be strictly increasing, but t[{k + 1}] = {t[k + 1]!r} s follows "
                f"t[{k}] = {t[k]!r} s"
            )
        put("t", t)
        T = t.size
        if isinstance(self.joint_names, str):
            raise InputError(f"joint_names must be a tuple of names, got {self.joint_names!r}")
        put("joint_names", self._names("joint_names", self.joint_names, None, "joint"))
        n = len(self.joint_names)
        if n < 1:
            raise InputError("joint_names must name at least one joint")
        put("link_names", self._names("link_names", self.link_names, n, "link"))
        types_ = tuple(self.joint_types)
        if len(types_) != n or any(j not in JOINT_TYPES for j in types_):
            raise InputError(
                f"joint_types must be {n} of {JOINT_TYPES} (one per joint), "
                f"got {self.joint_types!r}"
            )
        put("joint_types", types_)

        shapes = {name: (T, n) for name in _JOINT_SERIES}
        shapes.update({name: (T, n, 3) for name in _COM_SERIES})
        shapes.update(joint_wrench=(T, n, 6), base_wrench=(T, 6))
        for name, shape in shapes.items():
            put(name, self._array(name, getattr(self, name), shape))

        if not isinstance(self.tau_effects, Mapping):
            raise InputError(f"tau_effects must be a dict, got {type(self.tau_effects).__name__}")
        unknown = [k for k in self.tau_effects if k not in EFFECTS]
        if unknown:
            raise InputError(
                f"tau_effects has unknown effect {unknown[0]!r} (tau is the total); "
                f"effects are {EFFECTS}"
            )
        effects = {
            k: self._array(f'tau_effects["{k}"]', self.tau_effects[k], (T, n))
            for k in EFFECTS
            if k in self.tau_effects
        }
        put("tau_effects", types.MappingProxyType(effects))

        if not isinstance(self.energy, Mapping):
            raise InputError(f"energy must be a dict, got {type(self.energy).__name__}")
        energy = {}
        for k, v in self.energy.items():
            if not isinstance(k, str) or not _KEY_RE.match(k):
                raise InputError(f"energy name {k!r} must be an identifier (letters, digits, _)")
            energy[k] = self._array(f'energy["{k}"]', v, (T,))
        put("energy", types.MappingProxyType(energy))

        if self.vehicle is not None:
            put("vehicle", types.MappingProxyType(self._vehicle(self.vehicle, T, n)))

        events = tuple(Event.from_dict(e) for e in self.events)
        for k, e in enumerate(events):
            if e.kind not in EVENT_KINDS:
                raise InputError(f"events[{k}] kind must be one of {EVENT_KINDS}, got {e.kind!r}")
            if e.joint is not None and e.joint >= n:
                raise InputError(
                    f"events[{k}] joint must be None or a joint index 0…{n - 1}, got {e.joint!r}"
                )
        put("events", events)
        for name in ("model_name", "scenario_name"):
            if not isinstance(getattr(self, name), str):
                raise InputError(f"{name} must be a string, got {getattr(self, name)!r}")
        if not isinstance(self.meta, Mapping):
            raise InputError(f"meta must be a dict, got {type(self.meta).__name__}")
        meta = _plain(dict(self.meta), "meta")
        put("meta", meta)
        lim = meta.get("effort_limits")
        if lim is not None and (not isinstance(lim, list) or len(lim) != n):
            raise InputError(
                f'meta["effort_limits"] must be {n} limits (N·m / N; None or inf: none), '
                f"got {lim!r}"
            )

    def _array(self, name: str, value: Any, shape: tuple[int, ...] | None) -> np.ndarray:
        """``value`` as a read-only float copy of shape ``shape``."""
        try:
            arr = np.array(value, dtype=float)
        except (TypeError, ValueError):
            raise InputError(
                f"{name} must be an array of numbers, got {type(value).__name__}"
            ) from None
        if shape is not None and arr.shape != shape:
            raise InputError(
                f"{name} must have shape {shape} (time first; T = {self.t.size} samples of t, "
                f"n = {len(self.joint_names)} joints of joint_names), got shape {arr.shape}"
            )
        arr.setflags(write=False)
        return arr

    def _vehicle(self, value: Any, T: int, n: int) -> dict[str, np.ndarray]:
        """The vehicle series as read-only float copies, every one of VEHICLE_SERIES."""
        if not isinstance(value, Mapping):
            raise InputError(f"vehicle must be a dict or None, got {type(value).__name__}")
        missing = [k for k in VEHICLE_SERIES if k not in value]
        extra = sorted(set(value) - set(VEHICLE_SERIES))
        if missing or extra:
            raise InputError(
                f"vehicle must hold exactly the series {list(VEHICLE_SERIES)}; "
                f"missing {missing}, unknown {extra}"
            )
        return {
            k: self._array(f'vehicle["{k}"]', value[k], (T, *(n if s == "n" else s for s in sh)))
            for k, (sh, _) in VEHICLE_SERIES.items()
        }

    @staticmethod
    def _names(name: str, value: Any, n: int | None, stem: str) -> tuple[str, ...]:
        names = tuple(value) if value else ()
        if not names and stem == "link":
            names = tuple(f"link{i + 1}" for i in range(n))
        if n is not None and len(names) != n:
            raise InputError(f"{name} must have {n} entries (one per joint), got {len(names)}")
        for x in names:
            if not isinstance(x, str) or not _NAME_RE.match(x) or x != x.strip():
                raise InputError(
                    f"{name} entry {x!r} must be a non-empty string without commas, quotes, "
                    "line breaks or surrounding spaces (it names CSV columns)"
                )
        if len(set(names)) != len(names):
            raise InputError(f"{name} must be unique, got {names!r}")
        return names

    # -- basic protocol --------------------------------------------------------------------

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Result):
            return NotImplemented
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if isinstance(a, np.ndarray):
                if not np.array_equal(a, b, equal_nan=True):
                    return False
            elif f.name in ("tau_effects", "energy", "vehicle"):
                if (a is None) != (b is None):
                    return False
                if a is not None and (
                    list(a) != list(b)
                    or not all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
                ):
                    return False
            elif a != b:
                return False
        return True

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        label = run_label(self.model_name, self.scenario_name) or "run"
        state = {0: "complete", 1: "stopped by an event", -1: "partial"}[self.status]
        kind = "prescribed, " if self.prescribed else ""
        return (
            f"<Result {label}: {kind}{self.n} joints, {self.samples} samples, "
            f"{self._span()}, {state}, {len(self.events)} events>"
        )

    @property
    def complete(self) -> bool:
        """Whether the run reached its end (status 0)."""
        return self.status == 0

    @property
    def prescribed(self) -> bool:
        """Whether this is a prescribed-motion run (it holds the vehicle series)."""
        return self.vehicle is not None

    # -- sizes and units -------------------------------------------------------------------

    @property
    def samples(self) -> int:
        """T, the number of samples."""
        return int(self.t.size)

    @property
    def n(self) -> int:
        """The number of joints."""
        return int(self.q.shape[1])

    @property
    def duration(self) -> float:
        """t[-1] − t[0] (s; 0 without samples)."""
        return float(self.t[-1] - self.t[0]) if self.samples else 0.0

    def _span(self) -> str:
        return f"t = {self.t[0]:g}…{self.t[-1]:g} s" if self.samples else "no samples"

    @property
    def units(self) -> tuple[str, ...]:
        """Position unit per joint: "rad" (revolute) or "m" (prismatic)."""
        return self.quantity_units("q")

    def quantity_units(self, quantity: str) -> tuple[str, ...]:
        """Unit per joint of ``quantity``: "q", "qd", "qdd" (also the *_ref ones) or "tau"."""
        key = quantity.removesuffix("_ref")
        if key not in ("q", "qd", "qdd", "tau"):
            raise InputError(f"quantity must be q, qd, qdd (or *_ref) or tau, got {quantity!r}")
        return tuple(UNITS[j][key] for j in self.joint_types)

    @property
    def effort_limits(self) -> np.ndarray | None:
        """(n,) meta["effort_limits"] (N·m / N; inf: none), or None if not given."""
        lim = self.meta.get("effort_limits")
        if lim is None:
            return None
        return np.array([np.inf if x is None else float(x) for x in lim])

    # -- derived quantities ----------------------------------------------------------------

    @cached_property
    def tracking_error(self) -> np.ndarray:
        """(T, n) q − q_ref (rad / m)."""
        e = self.q - self.q_ref
        e.setflags(write=False)
        return e

    @cached_property
    def _tracking(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return _finite_stats(self.tracking_error)

    @property
    def tracking_rms(self) -> np.ndarray:
        """(n,) root mean square of the tracking error over all (finite) samples (rad / m)."""
        return self._tracking[0].copy()

    @property
    def tracking_max(self) -> np.ndarray:
        """(n,) largest |tracking error| over all (finite) samples (rad / m)."""
        return self._tracking[1].copy()

    def tracking_stats(self, t_from: float | None = None, t_to: float | None = None) -> dict:
        """Tracking error over the samples with t_from <= t <= t_to (s; None: the ends):
        {"t_from", "t_to", "samples", "rms" (n,), "max" (n,)} (rad / m)."""
        if not self.samples:
            raise InputError("no tracking statistics: the run has no samples")
        lo = float(self.t[0]) if t_from is None else float(t_from)
        hi = float(self.t[-1]) if t_to is None else float(t_to)
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
            raise InputError(f"tracking window [{t_from}, {t_to}] s must be finite and ordered")
        mask = (self.t >= lo) & (self.t <= hi)
        if not mask.any():
            raise InputError(
                f"no sample in the tracking window [{lo:g}, {hi:g}] s "
                f"(samples run {self.t[0]:g}…{self.t[-1]:g} s)"
            )
        rms, mx, _ = _finite_stats(self.tracking_error[mask])
        return {"t_from": lo, "t_to": hi, "samples": int(mask.sum()), "rms": rms, "max": mx}

    @cached_property
    def _peak(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return _finite_stats(self.tau)

    @property
    def peak_tau(self) -> np.ndarray:
        """(n,) largest |τ| applied over all (finite) samples (N·m / N)."""
        return self._peak[1].copy()

    @cached_property
    def _at_limit(self) -> tuple[tuple[tuple[int, int], ...], ...]:
        limits = self.effort_limits
        if limits is None or not self.samples:
            return tuple(() for _ in range(self.n))
        mask = limit_mask(self.tau, limits, beyond=self.prescribed)
        return tuple(tuple(sample_intervals(mask[:, j])) for j in range(self.n))

    def limit_intervals(self, joint: int) -> list[tuple[float, float]]:
        """(start, end) s of each interval of samples in which ``joint`` (0-based) is at its
        effort limit: a simulated run's saturation, a prescribed run's required τ beyond the
        limit (limit_mask). Each sample holds until the next (interval_span)."""
        return [interval_span(self.t, a, b) for a, b in self._at_limit[joint]]

    def limit_summary(self, joint: int) -> dict[str, Any]:
        """``joint``'s time at its effort limit (limit_intervals): "time_s" in all, the
        "longest_s" interval, the number of "intervals", the "first_s" start (None if never),
        "limits_hit" (the signed limits reached: [-4.0] when τ sat at −4 N·m), "at_end"
        (whether the run ends there) and, for a simulated run that ends saturated, its
        "final_error" (rad / m; None otherwise)."""
        runs = self._at_limit[joint]
        spans = self.limit_intervals(joint)
        durations = [b - a for a, b in spans]
        lim = float(self.effort_limits[joint]) if runs else math.nan
        at_end = bool(runs) and runs[-1][1] == self.samples - 1
        out: dict[str, Any] = {
            "time_s": float(sum(durations)),
            "longest_s": max(durations, default=0.0),
            "intervals": len(runs),
            "first_s": spans[0][0] if spans else None,
            "limits_hit": sorted({math.copysign(lim, float(self.tau[a, joint])) for a, _ in runs}),
            "at_end": at_end,
        }
        if not self.prescribed:
            out["final_error"] = float(self.tracking_error[-1, joint]) if at_end else None
        return out

    def summary(self) -> dict[str, Any]:
        """The run in numbers, as plain strict-JSON data (non-finite numbers as None): per
        joint tracking rms/max and final error (rad / m), peak |τ| and its share of the
        effort limit (if meta has them) with the time at the limit (limit_summary: under
        "saturation" for a simulated run, "beyond_effort_limit" for a prescribed one;
        ``within_effort_limit`` is false once the limit was reached), energy numbers (J) when
        recorded, event counts; the environment (its description and detail,
        hydro/environment.py ``environment_fields``) when meta records it."""
        trms, tmax, trow = self._tracking
        _, pmax, prow = self._peak
        limits = self.effort_limits
        final = self.tracking_error[-1] if self.samples else np.full(self.n, np.nan)
        joints: dict[str, Any] = {}
        saturated = {e.joint for e in self.events if e.kind == "saturation"}
        reached: list[str] = []
        for j, name in enumerate(self.joint_names):
            u = UNITS[self.joint_types[j]]
            entry: dict[str, Any] = {
                "type": self.joint_types[j],
                "unit": u["q"],
                "tracking_rms": float(trms[j]),
                "tracking_max": float(tmax[j]),
                "tracking_max_time_s": float(self.t[trow[j]]) if trow[j] >= 0 else None,
                "final_error": float(final[j]),
                "torque_unit": u["tau"],
                "peak_tau": float(pmax[j]),
                "peak_tau_time_s": float(self.t[prow[j]]) if prow[j] >= 0 else None,
            }
            if limits is not None:
                lim = float(limits[j])
                entry["effort_limit"] = lim
                entry["peak_tau_fraction_of_limit"] = (
                    float(pmax[j] / lim) if math.isfinite(lim) else None
                )
                at = self.limit_summary(j)
                if self.prescribed:
                    hit = at["intervals"] > 0
                    entry["beyond_effort_limit"] = at
                else:
                    hit = at["intervals"] > 0 or j in saturated
                    entry["saturation"] = at
                entry["within_effort_limit"] = not hit
                if hit:
                    reached.append(name)
            joints[name] = entry
        kinds = [e.kind for e in self.events]
        out: dict[str, Any] = {
            "model": self.model_name,
            "scenario": self.scenario_name,
            "complete": self.complete,
            "status": self.status,
            "message": self.message,
            "samples": self.samples,
            "t_start_s": float(self.t[0]) if self.samples else None,
            "t_end_s": float(self.t[-1]) if self.samples else None,
            "duration_s": self.duration,
            **{k: self.meta[k] for k in ("environment", "environment_detail") if k in self.meta},
            "joints": joints,
            "events": {
                "count": len(self.events),
                "by_kind": {k: kinds.count(k) for k in EVENT_KINDS if k in kinds},
            },
        }
        if limits is not None:
            out["joints_beyond_effort_limit" if self.prescribed else "saturated_joints"] = reached
        if self.energy:
            out["energy"] = self._energy_summary()
        return _strict_json(out)

    def _energy_summary(self) -> dict[str, Any]:
        """Energy numbers (J): start/end/change of each series, the totals, and the balance
        residual ΔE_total − Δwork_in + Δdissipated − Δflow_work − Δmunk_work when total,
        work_in and dissipated are recorded (flow_work and munk_work counted when they are)."""

        def ends(x: np.ndarray) -> tuple[float, float]:
            ok = np.flatnonzero(np.isfinite(x))
            return (float(x[ok[0]]), float(x[ok[-1]])) if ok.size else (math.nan, math.nan)

        e = self.energy
        out: dict[str, Any] = {"unit": "J"}
        if "total" in e:
            a, b = ends(e["total"])
            out.update(total_start=a, total_end=b, total_change=b - a)
        for k in ("work_in", "dissipated", "flow_work", "munk_work"):
            if k in e:
                a, b = ends(e[k])
                out[k] = b - a
        if all(k in e for k in ("total", "work_in", "dissipated")):
            works = math.fsum(out[k] for k in ENERGY_WORKS if k in out)
            out["balance_residual"] = out["total_change"] - works + out["dissipated"]
        out["series"] = {k: dict(zip(("start", "end"), ends(v), strict=True)) for k, v in e.items()}
        return out

    # -- saving and loading ----------------------------------------------------------------

    def csv_tables(self) -> dict[str, str]:
        """{file name: CSV text} of the CSV files ``save`` writes (units in the headers)."""
        names, links = self.joint_names, self.link_names
        t_col = ["t [s]"]
        tables: dict[str, str] = {}

        header, cols = list(t_col), [self.t]
        for s in _JOINT_SERIES[:-1]:
            header += [f"{s} {j} [{u}]" for j, u in zip(names, self.quantity_units(s), strict=True)]
            cols.append(getattr(self, s))
        tables["joints.csv"] = csv_table(header, cols)

        tau_units = self.quantity_units("tau")
        header = t_col + [f"tau {j} [{u}]" for j, u in zip(names, tau_units, strict=True)]
        tables["torques.csv"] = csv_table(header, [self.t, self.tau])

        header, cols = list(t_col), [self.t]
        for k, v in self.tau_effects.items():
            header += [f"{k} {j} [{u}]" for j, u in zip(names, tau_units, strict=True)]
            cols.append(v)
        tables["torque_effects.csv"] = csv_table(header, cols)

        header, cols = list(t_col), [self.t]
        for s, u in zip(_COM_SERIES, ("m", "m/s", "m/s²"), strict=True):
            q = s.removeprefix("com_")
            header += [f"com_{q}_{c} {link} [{u}]" for link in links for c in "xyz"]
            cols.append(getattr(self, s).reshape(self.samples, 3 * self.n))
        tables["com.csv"] = csv_table(header, cols)

        parts = [f"n_{c}" for c in "xyz"] + [f"f_{c}" for c in "xyz"]
        wunits = ["N·m"] * 3 + ["N"] * 3
        header = list(t_col)
        for j in names:
            header += [f"{p} {j} [{u}]" for p, u in zip(parts, wunits, strict=True)]
        header += [f"{p} base [{u}]" for p, u in zip(parts, wunits, strict=True)]
        cols = [self.t, self.joint_wrench.reshape(self.samples, 6 * self.n), self.base_wrench]
        tables["wrenches.csv"] = csv_table(header, cols)

        header = t_col + [f"{k} [J]" for k in self.energy]
        tables["energy.csv"] = csv_table(header, [self.t, *self.energy.values()])

        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["time [s]", "kind", "joint_index", "joint", "message"])
        for e in self.events:
            j = e.joint
            jname = "" if j is None else names[j]
            w.writerow([repr(e.time), e.kind, "" if j is None else j, jname, e.message])
        tables["events.csv"] = buf.getvalue()
        return tables

    def vehicle_csv(self) -> str | None:
        """``vehicle.csv`` of a prescribed run (None for a simulated one): t, the vehicle
        reference point (world: position, velocity, acceleration, roll-pitch-yaw, angular
        velocity and acceleration) and each link's CM relative to the vehicle, in the vehicle
        frame; units in the header."""
        if self.vehicle is None:
            return None
        from hydroarm.spatial import matrix_to_rpy

        v = self.vehicle
        header, cols = ["t [s]"], [self.t]
        for name, unit in (
            ("base_position", "m"),
            ("base_velocity", "m/s"),
            ("base_acceleration", "m/s²"),
        ):
            q = name.removeprefix("base_")
            header += [f"vehicle_{q}_{c} [{unit}]" for c in "xyz"]
            cols.append(v[name])
        header += [f"vehicle_{a} [rad]" for a in ("roll", "pitch", "yaw")]
        rpy = np.array([matrix_to_rpy(R) for R in v["base_rotation"]]).reshape(self.samples, 3)
        cols.append(rpy)
        for name, unit in (
            ("base_angular_velocity", "rad/s"),
            ("base_angular_acceleration", "rad/s²"),
        ):
            q = name.removeprefix("base_")
            header += [f"vehicle_{q}_{c} [{unit}]" for c in "xyz"]
            cols.append(v[name])
        for name in ("com_position_vehicle", "com_velocity_vehicle", "com_acceleration_vehicle"):
            unit = VEHICLE_SERIES[name][1]
            q = name.removesuffix("_vehicle")
            header += [
                f"{q}_{c} {link} [{unit}] (vehicle frame)"
                for link in self.link_names
                for c in "xyz"
            ]
            cols.append(v[name].reshape(self.samples, 3 * self.n))
        return csv_table(header, cols)

    def _npz_arrays(self) -> dict[str, np.ndarray]:
        arrays: dict[str, np.ndarray] = {"format": np.array(NPZ_FORMAT)}
        arrays.update({name: getattr(self, name) for name in _ARRAYS})
        arrays["tau_effect_names"] = np.array(list(self.tau_effects), dtype=str)
        arrays.update({f"tau_effects.{k}": v for k, v in self.tau_effects.items()})
        arrays["energy_names"] = np.array(list(self.energy), dtype=str)
        arrays.update({f"energy.{k}": v for k, v in self.energy.items()})
        for name in ("joint_names", "joint_types", "link_names"):
            arrays[name] = np.array(getattr(self, name), dtype=str)
        arrays["model_name"] = np.array(self.model_name)
        arrays["scenario_name"] = np.array(self.scenario_name)
        arrays["complete"] = np.array(self.complete)
        arrays["status"] = np.array(self.status)
        arrays["prescribed"] = np.array(self.prescribed)  # its vehicle series in vehicle.npz
        arrays["message"] = np.array(self.message)
        arrays["events_json"] = np.array(json.dumps([e.to_dict() for e in self.events]))
        arrays["meta_json"] = np.array(json.dumps(self.meta))
        return arrays

    def save(self, directory: str | os.PathLike) -> list[Path]:
        """Write the run to ``directory`` (created if needed): for a prescribed run
        ``vehicle.csv`` and ``vehicle.npz`` first, then the CSV tables (CSV_FILES; an empty
        group has the t column only), ``result.npz`` and ``summary.json`` (last). Every file
        is written atomically. Returns the written paths."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        written: list[Path] = []
        if self.vehicle is not None:
            write_atomic(out / VEHICLE_CSV, self.vehicle_csv())
            vehicle = {"format": np.array(VEHICLE_FORMAT), **self.vehicle}
            write_atomic_with(out / VEHICLE_NPZ, lambda f: np.savez(f, **vehicle))
            written += [out / VEHICLE_CSV, out / VEHICLE_NPZ]
        for name, text in self.csv_tables().items():
            write_atomic(out / name, text)
            written.append(out / name)
        arrays = self._npz_arrays()
        write_atomic_with(out / NPZ_FILE, lambda f: np.savez(f, **arrays))
        written.append(out / NPZ_FILE)
        text = json.dumps(self.summary(), indent=2, ensure_ascii=False, allow_nan=False)
        write_atomic(out / SUMMARY_FILE, text + "\n")
        written.append(out / SUMMARY_FILE)
        return written

    @classmethod
    def load(cls, directory: str | os.PathLike) -> Result:
        """The Result saved in ``directory`` (or the .npz file itself), from result.npz, with
        the vehicle series of a prescribed run from vehicle.npz beside it (recomputed from
        the saved scenario's base motion if that file is missing)."""
        path = Path(directory)
        if path.is_dir():
            path = path / NPZ_FILE
        with np.load(path, allow_pickle=False) as d:
            if "format" not in d.files or str(d["format"]) != NPZ_FORMAT:
                raise InputError(f"{str(path)!r} is not a saved hydroarm Result ({NPZ_FORMAT})")
            kw: dict[str, Any] = {name: d[name] for name in _ARRAYS}
            kw["tau_effects"] = {k: d[f"tau_effects.{k}"] for k in d["tau_effect_names"].tolist()}
            kw["energy"] = {k: d[f"energy.{k}"] for k in d["energy_names"].tolist()}
            for name in ("joint_names", "joint_types", "link_names"):
                kw[name] = tuple(d[name].tolist())
            kw["model_name"] = str(d["model_name"])
            kw["scenario_name"] = str(d["scenario_name"])
            if "status" in d.files:
                kw["status"] = int(d["status"])
                kw["message"] = str(d["message"])
            else:  # saved before status: complete or diverged
                kw["status"] = 0 if bool(d["complete"]) else -1
            kw["events"] = tuple(json.loads(str(d["events_json"])))
            kw["meta"] = json.loads(str(d["meta_json"]))
            if "prescribed" in d.files:
                prescribed = bool(d["prescribed"])
            else:  # saved before one result type: by the mode
                prescribed = kw["meta"].get("mode") == "prescribed"
        npz = path.parent / VEHICLE_NPZ
        if prescribed and npz.is_file():  # (a simulated run's folder may hold an older one)
            with np.load(npz, allow_pickle=False) as d:
                if "format" not in d.files or str(d["format"]) != VEHICLE_FORMAT:
                    raise InputError(
                        f"{str(npz)!r} is not a saved vehicle series ({VEHICLE_FORMAT})"
                    )
                kw["vehicle"] = {k: d[k] for k in VEHICLE_SERIES}
        result = cls(**kw)
        if prescribed and result.vehicle is None:
            from hydroarm.sim.prescribed import with_vehicle

            result = with_vehicle(result)
        return result

    # -- figures ---------------------------------------------------------------------------

    def plot(
        self,
        directory: str | os.PathLike,
        formats: Sequence[str] = ("png",),
        figures: Sequence[str] | None = None,
        *,
        svg: bool | None = None,
    ) -> list[Path]:
        """Write the figures to ``directory`` in each of ``formats`` ("png", "svg", "pdf");
        returns the paths, figure by figure. ``figures``: file stems to draw (default: all of
        the run's usual ones). A simulated run draws hydroarm.viz.sim_plots' figures (stems
        FIGURE_NAMES, default DEFAULT_FIGURES: all but "energy"; see plot_result), a
        prescribed run its figure set (hydroarm.viz.paper_figures.plot_prescribed).
        ``svg=True`` is a deprecated alias of adding "svg" to ``formats``."""
        from hydroarm.viz.plots import figure_formats

        fmts = figure_formats(formats, svg)
        if self.vehicle is not None:
            from hydroarm.viz.paper_figures import plot_prescribed

            return plot_prescribed(self, directory, formats=fmts, figures=figures)
        from hydroarm.viz.sim_plots import plot_result

        return plot_result(self, directory, names=figures, formats=fmts)
