"""Scenarios: what to simulate, read from a TOML file and resolved into objects.

A scenario names the arm (a model), the water (an Environment), the vehicle (a BaseMotion),
the reference motion (a trajectory), the controller, the integrator and its step, the initial
state, the joint stops and the outputs. Every key, unit and default is documented in
docs/scenario-format.md::

    sc = load_scenario("seed")                                   # built-in
    sc = load_scenario("run.toml", overrides=["controller.kp=[60,150,80]", "duration=2"])
    sc.model, sc.environment, sc.trajectory.sample(0.0), sc.steps, sc.control_every

Every problem of a file is reported at once in one ScenarioError, each line naming the file
and the dotted key (``seed.toml: controller.kp: expected 3 values (one per joint of model
'seed'), got 2``). ``Scenario.to_dict()`` is the validated file with every default filled in
and ``Scenario.to_toml()`` writes it back (with tomli-w); loading that text gives an equal
Scenario.
"""

from __future__ import annotations

import contextlib
import copy
import math
import re
import tomllib
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel, ValidationError

from hydroarm.base_motion import BaseMotion, ConstantAcceleration, ConstantVelocity, FixedBase
from hydroarm.errors import HydroarmError, InputError, ScenarioError
from hydroarm.fileio import read_text_bounded
from hydroarm.hydro.environment import Environment
from hydroarm.model.builtin import builtin_names as builtin_model_names
from hydroarm.model.loader import load_model
from hydroarm.model.model import Model
from hydroarm.sim.builtin import builtin_names, builtin_path
from hydroarm.sim.scenario_schema import (
    INTEGRAL_TYPES,
    MAX_SAMPLES,
    MAX_STEPS,
    TRAJECTORY_TYPES,
    BaseTable,
    ControllerTable,
    ScenarioFile,
)
from hydroarm.sim.scenario_types import (
    ConstantJointAcceleration,
    ControllerSpec,
    Hold,
    LimitSpec,
    OutputSpec,
    PrescribedSpec,
    Scenario,
)
from hydroarm.spatial import transform_xyz_rpy
from hydroarm.trajectory import (
    PiecewisePolynomial,
    TrajectoryError,
    cubic,
    quintic,
    scale_to_effort,
    scale_to_limits,
    trapezoidal,
    via_points,
)
from hydroarm.trajectory.paper import paper_trajectory

#: Largest scenario file read (bytes).
MAX_FILE_BYTES = 1 << 20
#: How far from a whole number a step count may be (round-off of duration/dt and 1/(f·dt)).
_WHOLE_TOL = 1e-6
#: The default output rate (Hz), moved to the nearest whole number of steps.
DEFAULT_OUTPUT_HZ = 100.0
_MODEL_SUFFIXES = (".toml", ".urdf")


# ---------------------------------------------------------------------------- problems
class _Problems:
    """Collects ``key: message`` lines; marks those that come from a ``--set`` override."""

    def __init__(self, source: str | None, overrides: Mapping[str, str] | None = None):
        self.source = source
        self.lines: list[str] = []
        self.keys: list[str] = []
        self.overrides = dict(overrides or {})
        #: top-level keys whose problems are already reported (later ones are not added)
        self.skip: set[str] = set()

    def add(self, key: str, message: str) -> None:
        if _top(key) in self.skip:
            return
        line = f"{key}: {message}" if key else message
        # the --set that set this value, else one that set a value inside it
        related = [(okey, item) for okey, item in self.overrides.items() if _related(key, okey)]
        related.sort(key=lambda o: not _related(key, o[0], inside=True))
        if related:
            line += f" (from --set {related[0][1]})"
        self.lines.append(line)
        self.keys.append(key)

    def has(self, top: str) -> bool:
        """Whether a problem was added under the top-level key ``top``."""
        return any(_top(k) == top for k in self.keys)

    def __bool__(self) -> bool:
        return bool(self.lines)

    def raise_if_any(self) -> None:
        if self.lines:
            raise ScenarioError(self.lines, self.source)


def _top(key: str) -> str:
    """The top-level key of a dotted key: ``controller`` of ``controller.kp[1]``."""
    return re.split(r"[.\[]", key, maxsplit=1)[0]


def _related(key: str, override_key: str, inside: bool = False) -> bool:
    """Whether a problem at ``key`` concerns the value that ``--set override_key`` set (with
    ``inside``: is in that value, not only around it)."""
    if not key:
        return False

    def under(a: str, b: str) -> bool:
        return a == b or a.startswith(b + ".") or a.startswith(b + "[")

    return under(key, override_key) or (not inside and under(override_key, key))


def _loc_text(loc: tuple, prefix: str = "") -> str:
    out = prefix
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part[:1].isupper() or part.startswith(("literal[", "function-", "tuple[")):
            continue  # pydantic's names of union members and validators, not keys
        else:
            out += f".{part}" if out else str(part)
    return out


def _add_validation_errors(
    err: ValidationError, P: _Problems, prefix: str = "", unknown: str | None = None
) -> None:
    """One problem per pydantic error, keyed by the dotted path of the value; ``unknown``
    replaces the message for an unknown key."""
    for e in err.errors():
        key = _loc_text(e["loc"], prefix)
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, ") :]
        if e["type"] == "extra_forbidden":
            msg = unknown or (
                "unknown key (not part of the scenario format; see docs/scenario-format.md)"
            )
        elif e["type"] == "missing":
            msg = "missing required key"
        if "input" in e and e["type"] not in ("missing", "extra_forbidden"):
            inp = e["input"]
            if not isinstance(inp, dict) and len(repr(inp)) < 60:
                msg += f" (got {inp!r})"
            msg += _list_hint(inp)
        P.add(key, msg)


_BARE_LIST = re.compile(r"^\s*[^\s,\[\]]+(\s*,\s*[^\s,\[\]]+)+\s*,?\s*$")


def _list_hint(value: Any) -> str:
    """For a list written bare (``--set controller.kp=40,60,40,4`` gives the text
    "40,60,40,4"): how to write it, "; write a list as [40,60,40,4]"; else ""."""
    if not isinstance(value, str) or not _BARE_LIST.match(value):
        return ""
    items = [x.strip() for x in value.strip().rstrip(",").split(",")]
    return f"; write a list as [{','.join(items)}]"


# ---------------------------------------------------------------------------- overrides
_KEY_PART = re.compile(r"^[A-Za-z0-9_-]+$")


def parse_override(item: str) -> tuple[list[str], Any]:
    """``"controller.kp=[60,150,80]"`` → (["controller", "kp"], [60, 150, 80]).

    The value is read as a TOML value (``tomllib.loads(f"v = {value}")``); if it is not one,
    it is taken as a bare string (``integrator=euler``), unless it starts like a TOML array,
    table or string (``[``, ``{``, ``"``, ``'``), which must then be valid. InputError with
    the reason on a malformed item.
    """
    if not isinstance(item, str):
        raise InputError(f"expected KEY=VALUE text, got {item!r}")
    if "=" not in item:
        raise InputError("expected KEY=VALUE (e.g. controller.kp=[60,150,80])")
    key, value = item.split("=", 1)
    key, value = key.strip(), value.strip()
    parts = key.split(".")
    if not key or not all(_KEY_PART.match(p) for p in parts):
        raise InputError(
            f"the key {key!r} is not a dotted key of letters, digits, '_' and '-' "
            "(e.g. controller.kp)"
        )
    if "\n" in value or "\r" in value:
        raise InputError("the value must be on one line")
    try:
        doc = tomllib.loads(f"v = {value}")
    except tomllib.TOMLDecodeError as e:
        if value[:1] in "[{\"'":
            raise InputError(f"{value!r} is not a valid TOML value ({e})") from None
        return parts, value
    return parts, doc["v"]


def apply_overrides(
    data: Mapping[str, Any], overrides: Iterable[str], source: str | None = None
) -> dict[str, Any]:
    """A copy of ``data`` with each ``KEY=VALUE`` of ``overrides`` set (``--set``).

    Keys are dotted (``controller.kp``, ``environment.preset``); missing tables are created.
    Setting ``k`` removes ``k_deg`` from the same table and vice versa (one angle, one form).
    The result is not validated here: ``build_scenario`` does that and names the key.
    ScenarioError (prefixed with ``source``) for malformed items.
    """
    out = copy.deepcopy(dict(data))
    problems: list[str] = []
    for item in overrides:
        try:
            parts, value = parse_override(item)
        except ValueError as e:
            problems.append(f"--set {item}: {e}")
            continue
        node: dict = out
        for i, part in enumerate(parts[:-1]):
            nxt = node.get(part)
            if nxt is None:
                nxt = node[part] = {}
            elif not isinstance(nxt, dict):
                where = ".".join(parts[: i + 1])
                problems.append(
                    f"--set {item}: {where} is a {_toml_type(nxt)}, not a table, so it has no "
                    f"key {parts[i + 1]!r}"
                )
                break
            node = nxt
        else:
            last = parts[-1]
            other = last[: -len("_deg")] if last.endswith("_deg") else last + "_deg"
            node.pop(other, None)
            node[last] = value
    if problems:
        raise ScenarioError(problems, source)
    return out


def _toml_type(v: Any) -> str:
    if isinstance(v, bool):
        return "boolean"
    if isinstance(v, int | float):
        return "number"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "list"
    return type(v).__name__


# ---------------------------------------------------------------------------- loading
def load_scenario(name_or_path: str | Path, overrides: Iterable[str] | None = None) -> Scenario:
    """A Scenario from a built-in name (``"seed"``) or a ``.toml`` file, with ``overrides``
    (``["controller.kp=[60,150,80]", "duration=2"]``, as ``--set``) applied before
    validation.

    Relative model paths resolve against the scenario file's folder (paths given by an
    override: against the working directory). Raises ScenarioError with one line per problem,
    each naming the file and the key.
    """
    overrides = list(overrides or [])
    if isinstance(name_or_path, str) and (p := builtin_path(name_or_path)) is not None:
        path, source, stem = p, f"builtin:{name_or_path}", name_or_path
    else:
        path = Path(name_or_path)
        source, stem = str(name_or_path), path.stem
        if not path.exists():
            raise ScenarioError(
                [
                    "no such file, and not a built-in scenario (built-in: "
                    f"{', '.join(builtin_names()) or 'none'})"
                ],
                source,
            )
    text = read_text_bounded(path, MAX_FILE_BYTES, ScenarioError, source)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ScenarioError([f"TOML syntax error: {e}"], source) from None
    raw = apply_overrides(raw, overrides, source)
    return build_scenario(
        raw, source=source, base_dir=path.parent, default_name=stem, overrides=overrides
    )


def build_scenario(
    data: Mapping[str, Any],
    source: str = "<dict>",
    base_dir: str | Path | None = None,
    default_name: str = "scenario",
    overrides: Iterable[str] = (),
) -> Scenario:
    """A Scenario from a plain dict (a parsed scenario file).

    ``base_dir`` resolves relative model paths (default: the working directory);
    ``default_name`` is the name when the dict has none (``load_scenario`` passes the file's
    stem); ``overrides`` are the ``--set`` items already applied, so that errors can say which
    values came from them (their paths resolve against the working directory).
    """
    set_keys: dict[str, str] = {}
    for item in overrides:
        with contextlib.suppress(ValueError):  # apply_overrides rejected a bad one already
            set_keys[".".join(parse_override(item)[0])] = item
    P = _Problems(None if source is None else str(source), set_keys)
    if not isinstance(data, Mapping):
        P.add("", "a scenario must be a table of keys")
        P.raise_if_any()
    raw = copy.deepcopy(dict(data))
    here = Path(base_dir) if base_dir is not None else None
    return _Builder(raw, P, here, _safe_name(default_name)).build()


def _safe_name(stem: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_.\-]", "_", stem).lstrip("_.-")[:100]
    return name or "scenario"


class _Builder:
    """Resolves a raw scenario dict; collects the problems of every section."""

    def __init__(self, raw: dict, P: _Problems, base_dir: Path | None, default_name: str):
        self.raw = raw
        self.P = P
        self.base_dir = base_dir
        self.default_name = default_name

    # -------------------------------------------------------------- top level
    def build(self) -> Scenario:
        raw, P = self.raw, self.P
        spec: ScenarioFile | None = None
        try:
            spec = ScenarioFile.model_validate(raw)
        except ValidationError as err:
            _add_validation_errors(err, P)
            spec = self._rest_of(err)
        traj_spec = self._trajectory_spec(raw.get("trajectory"))
        if spec is None:
            self._environment_alone()
            P.raise_if_any()
        assert spec is not None

        model, model_ref = self._model(spec.model, "model")
        if model is None:
            P.raise_if_any()
        assert model is not None
        self.model, self.n = model, model.dof

        env, env_data = self._environment(raw.get("environment"), "environment", model)
        base, base_data = self._base(spec.base)
        initial_q = self._vector(spec.initial, "q", "initial")
        initial_qd = self._vector(spec.initial, "qd", "initial", angles=False)
        traj, traj_data = (
            self._trajectory(traj_spec, spec.duration, initial_q, initial_qd, env, base)
            if traj_spec is not None
            else (None, {})
        )
        steps = self._steps(spec.duration, spec.dt)
        ctrl, ctrl_data = self._controller(spec.controller, spec.dt, model, env)
        name = spec.name if spec.name is not None else self.default_name
        out, out_data = self._output(spec, steps, f"hydroarm-out/{name}")
        limits = LimitSpec(
            bool(spec.limits.enforce), float(spec.limits.stiffness), float(spec.limits.damping)
        )
        # (a [limits] table that failed is not known to enforce them)
        if limits.enforce and "limits" not in P.skip and initial_q is not None:
            self._check_in_limits(np.asarray(initial_q), "initial.q")
        P.raise_if_any()
        assert traj is not None and ctrl is not None and out is not None

        q0 = np.array(initial_q if initial_q is not None else traj.sample(0.0).q, dtype=float)
        # at rest by default; in prescribed mode the motion's own start velocity
        rest = traj.sample(0.0).qd if spec.mode == "prescribed" else np.zeros(self.n)
        qd0 = np.array(initial_qd if initial_qd is not None else rest, dtype=float)
        if limits.enforce and initial_q is None:
            self._check_in_limits(q0, "initial.q (the trajectory at t = 0)")
        if spec.mode == "prescribed":
            self._check_prescribed_start(traj, initial_q, initial_qd)
        P.raise_if_any()
        for a in (q0, qd0):
            a.setflags(write=False)

        data: dict[str, Any] = {
            "name": name,
            "description": spec.description,
            "model": model_ref,
            "mode": spec.mode,
            "duration": spec.duration,
            "dt": spec.dt,
            "integrator": spec.integrator,
            "rtol": spec.rtol,
            "atol": spec.atol,
            "adaptive_method": spec.adaptive_method,
            "force": spec.force,
            "step_tolerance": spec.step_tolerance,
            "environment": env_data,
            "base": base_data,
            "trajectory": traj_data,
            "controller": ctrl_data,
            "initial": {"q": q0.tolist(), "qd": qd0.tolist()},
            "limits": {
                "enforce": limits.enforce,
                "stiffness": limits.stiffness,
                "damping": limits.damping,
            },
            "prescribed": {"friction": spec.prescribed.friction},
            "output": out_data,
        }
        return Scenario(
            name=name,
            description=spec.description,
            source=str(P.source),
            model=model,
            environment=env,
            base=base,
            trajectory=traj,
            controller=ctrl,
            duration=float(spec.duration),
            dt=float(spec.dt),
            integrator=spec.integrator,
            rtol=float(spec.rtol),
            atol=float(spec.atol),
            q0=q0,
            qd0=qd0,
            limits=limits,
            output=out,
            data=data,
            mode=spec.mode,
            prescribed=PrescribedSpec(friction=bool(spec.prescribed.friction)),
            force=bool(spec.force),
            step_tolerance=float(spec.step_tolerance),
            adaptive_method=spec.adaptive_method,
        )

    def _rest_of(self, err: ValidationError) -> ScenarioFile | None:
        """The file without its tables and keys that failed ``err`` (their defaults instead),
        so that the checks of the other tables, which need the model, still report their
        problems with these; later problems of the failed keys are not added. None when what
        failed is what every later check needs (the model, the mode, the duration or the
        step), or the rest still fails."""
        bad = {str(e["loc"][0]) for e in err.errors() if e["loc"]}
        if not bad or bad & {"model", "mode", "duration", "dt"}:
            return None
        try:
            spec = ScenarioFile.model_validate({k: v for k, v in self.raw.items() if k not in bad})
        except ValidationError:
            return None
        self.P.skip |= bad
        return spec

    def _environment_alone(self) -> None:
        """Check the environment table with the model, when the rest of the file cannot be:
        its problems are reported with the others."""
        ref = self.raw.get("model")
        if not isinstance(ref, str) or not ref or self.P.has("model"):
            return
        model, _ = self._model(ref, "model")
        if model is not None:
            self._environment(self.raw.get("environment"), "environment", model)

    def _check_prescribed_start(
        self,
        traj: PiecewisePolynomial,
        initial_q: list[float] | None,
        initial_qd: list[float] | None,
    ) -> None:
        """In prescribed mode the trajectory is the motion: an ``[initial]`` state must be its
        state at t = 0 (to 1e-12), else it is a mistake."""
        start = traj.sample(0.0)
        for key, given, value in (("q", initial_q, start.q), ("qd", initial_qd, start.qd)):
            if given is None:
                continue
            bad = np.flatnonzero(np.abs(np.asarray(given) - value) > 1e-12)
            if bad.size:
                i = int(bad[0])
                self.P.add(
                    f"initial.{key}[{i}]",
                    f"{given[i]:.6g} differs from the prescribed motion at t = 0 ({value[i]:.6g}); "
                    'with mode = "prescribed" the trajectory is the motion: leave [initial] out',
                )

    # -------------------------------------------------------------- model
    def _from_override(self, key: str) -> bool:
        return any(_related(key, k) for k in self.P.overrides)

    def _model(self, ref: str, key: str) -> tuple[Model | None, str]:
        """(Model, its reference for ``data``: a built-in name or an absolute path)."""
        names = builtin_model_names()
        if ref in names:
            return load_model(ref), ref
        path = Path(ref)
        if path.suffix.lower() not in _MODEL_SUFFIXES:
            self.P.add(
                key,
                f"{ref!r} is not a built-in model (built-in: {', '.join(names)}) nor a path "
                "to a .toml or .urdf model file",
            )
            return None, ref
        if not path.is_absolute():
            base = Path.cwd() if self._from_override(key) else (self.base_dir or Path.cwd())
            path = base / path
        path = Path(path).resolve()
        if not path.is_file():
            self.P.add(key, f"no such model file: {path}")
            return None, ref
        try:
            return load_model(path), str(path)
        except HydroarmError as e:
            for line in str(e).splitlines():
                self.P.add(key, f"cannot load the model: {line}")
            return None, ref

    # -------------------------------------------------------------- environment
    def _environment(self, value: Any, key: str, model: Model) -> tuple[Environment | None, Any]:
        """(Environment or None for vacuum, the table for ``data``)."""
        if value is None:
            value = {"preset": "vacuum"}
        elif isinstance(value, str):
            value = {"preset": value}
        if not isinstance(value, dict):
            self.P.add(key, f"expected a table (or a preset name), got {_toml_type(value)}")
            return None, value
        try:
            env = Environment.from_dict(value, source=key)
            env.check_for_model(model)
        except HydroarmError as e:
            for msg in str(e).splitlines():  # one problem a line
                msg = msg.removeprefix(key + ": ")
                m = re.match(r"(unknown )?(?:environment )?key '([^'.]+)", msg)
                if m and not m[1]:
                    msg += _list_hint(value.get(m[2]))
                self.P.add(f"{key}.{m[2]}" if m else key, msg)
            return None, value
        return (None if env == Environment.vacuum() else env), copy.deepcopy(value)

    # -------------------------------------------------------------- base
    def _base(self, b: BaseTable) -> tuple[BaseMotion | None, dict]:
        rpy = b.rpy_rad()
        data = {
            "type": b.type,
            "xyz": list(b.xyz),
            "rpy": rpy,
            "linear_velocity": list(b.linear_velocity),
            "angular_velocity": list(b.angular_velocity),
            "linear_acceleration": list(b.linear_acceleration),
            "angular_acceleration": list(b.angular_acceleration),
        }
        unused = {
            "fixed": (
                "linear_velocity",
                "angular_velocity",
                "linear_acceleration",
                "angular_acceleration",
            ),
            "constant_velocity": ("linear_acceleration", "angular_acceleration"),
            "constant_acceleration": (),
        }[b.type]
        ok = True
        for k in unused:
            if any(getattr(b, k)):
                need = "constant_acceleration" if "acceleration" in k else "constant_velocity"
                self.P.add(
                    f"base.{k}",
                    f"a {b.type!r} base does not use it; set base.type = {need!r} "
                    "(or leave the key out)",
                )
                ok = False
        if not ok:
            return None, data
        pose = transform_xyz_rpy(b.xyz, rpy)
        try:
            if b.type == "fixed":
                return FixedBase(pose), data
            if b.type == "constant_velocity":
                return ConstantVelocity(b.linear_velocity, b.angular_velocity, start=pose), data
            return (
                ConstantAcceleration(
                    b.linear_acceleration,
                    b.angular_acceleration,
                    b.linear_velocity,
                    b.angular_velocity,
                    start=pose,
                ),
                data,
            )
        except HydroarmError as e:
            self.P.add("base", str(e))
            return None, data

    # -------------------------------------------------------------- vectors
    def _vector(
        self,
        table: BaseModel,
        key: str,
        section: str,
        angles: bool = True,
        required: bool = False,
    ) -> list[float] | None:
        """``table.key`` (or ``key_deg`` converted) as n values; None if absent."""
        dotted = f"{section}.{key}"
        deg = angles and getattr(table, key + "_deg", None) is not None
        v = getattr(table, key + "_deg") if deg else getattr(table, key)
        if v is None:
            if required:
                self.P.add(
                    dotted,
                    f"missing required key (or {key}_deg)" if angles else "missing required key",
                )
            return None
        if deg:
            dotted += "_deg"
        if not self._length(v, dotted):
            return None
        if deg:
            prismatic = [j.name for j in self.model.joints if j.type == "prismatic"]
            if prismatic:
                self.P.add(
                    dotted,
                    f"joint(s) {', '.join(prismatic)} of model {self.model.name!r} are "
                    f"prismatic (m): give '{key}' in SI units instead",
                )
                return None
            return [float(x) for x in np.deg2rad(np.asarray(v, dtype=float))]
        return [float(x) for x in v]

    def _length(self, v: list, key: str) -> bool:
        if len(v) != self.n:
            self.P.add(
                key,
                f"expected {self.n} values (one per joint of model {self.model.name!r}), "
                f"got {len(v)}",
            )
            return False
        return True

    def _check_in_limits(self, q: np.ndarray, key: str) -> None:
        for i, j in enumerate(self.model.joints):
            if not j.lower <= q[i] <= j.upper:
                unit = "m" if j.type == "prismatic" else "rad"
                self.P.add(
                    f"{key}[{i}]" if "(" not in key else key,
                    f"{q[i]:.6g} {unit} is outside the limits [{j.lower:.6g}, {j.upper:.6g}] "
                    f"{unit} of joint {j.name!r} (or set limits.enforce = false)",
                )

    # -------------------------------------------------------------- trajectory
    def _trajectory_spec(self, value: Any) -> BaseModel | None:
        if value is None:
            value = {"type": "hold"}
        if not isinstance(value, dict):
            return None  # ScenarioFile reported it
        kind = value.get("type")
        if kind is None:
            self.P.add(
                "trajectory.type", f"missing required key (one of {', '.join(TRAJECTORY_TYPES)})"
            )
            return None
        cls = TRAJECTORY_TYPES.get(kind) if isinstance(kind, str) else None
        if cls is None:
            self.P.add(
                "trajectory.type",
                f"expected one of {', '.join(TRAJECTORY_TYPES)}, got {kind!r}",
            )
            return None
        try:
            return cls.model_validate(value)
        except ValidationError as err:
            keys = ", ".join(k for k in cls.model_fields if k != "type")
            unknown = f"unknown key for a {kind!r} trajectory (its keys: {keys})"
            _add_validation_errors(err, self.P, "trajectory", unknown)
            return None

    def _trajectory(
        self,
        t: Any,
        duration: float,
        initial_q: list[float] | None,
        initial_qd: list[float] | None = None,
        env: Environment | None = None,
        base: BaseMotion | None = None,
    ) -> tuple[PiecewisePolynomial | None, dict]:
        """(trajectory, its table for ``data``, every default filled in, angles in rad); with
        ``scale_to_effort`` stretched so that its required torque in ``env`` on ``base`` (the
        plant's) is within the model's effort limits."""
        data: dict[str, Any] = {"type": t.type}
        vec = self._vector
        n = self.n
        traj = None
        failed = len(self.P.lines)
        try:
            if t.type == "paper":
                data["variant"] = t.variant
                if n != 3:
                    self.P.add(
                        "trajectory.type",
                        f"the paper's trajectory moves 3 joints; model {self.model.name!r} has {n}",
                    )
                else:
                    traj = paper_trajectory(t.variant)
            elif t.type in ("cubic", "quintic"):
                q0 = vec(t, "q0", "trajectory", required=True)
                qf = vec(t, "qf", "trajectory", required=True)
                ends = {
                    k: vec(t, k, "trajectory", angles=False)
                    for k in ("qd0", "qdf") + (("qdd0", "qddf") if t.type == "quintic" else ())
                }
                if len(self.P.lines) == failed:
                    ends = {k: (v if v is not None else [0.0] * n) for k, v in ends.items()}
                    data.update(q0=q0, qf=qf, tf=t.tf, **ends)
                    make = cubic if t.type == "cubic" else quintic
                    traj = make(q0, qf, t.tf, **ends)
            elif t.type == "trapezoid":
                q0 = vec(t, "q0", "trajectory", required=True)
                qf = vec(t, "qf", "trajectory", required=True)
                for k in ("qd_max", "qdd_max"):
                    v = getattr(t, k)
                    if isinstance(v, list):
                        self._length(v, f"trajectory.{k}")
                if len(self.P.lines) == failed:
                    data.update(q0=q0, qf=qf)
                    for k in ("tf", "qd_max", "qdd_max"):
                        if getattr(t, k) is not None:
                            data[k] = getattr(t, k)
                    traj = trapezoidal(q0, qf, t.tf, t.qd_max, t.qdd_max)
            elif t.type == "via_points":
                traj = self._via_points(t, data)
            elif t.type == "constant_acceleration":
                q0 = vec(t, "q0", "trajectory")
                qd0 = vec(t, "qd0", "trajectory")
                qdd = vec(t, "qdd", "trajectory", required=True)
                if len(self.P.lines) == failed:
                    q0 = q0 if q0 is not None else (initial_q or [0.0] * n)
                    qd0 = qd0 if qd0 is not None else (initial_qd or [0.0] * n)
                    data.update(q0=list(q0), qd0=list(qd0), qdd=list(qdd))
                    traj = ConstantJointAcceleration(q0, qd0, qdd, duration)
            else:  # hold
                q = vec(t, "q", "trajectory")
                if q is None and len(self.P.lines) == failed:
                    q = initial_q if initial_q is not None else [0.0] * n
                if q is not None:
                    data["q"] = list(q)
                    traj = Hold(q, duration)
            if traj is not None and t.scale_to_limits:
                traj = scale_to_limits(traj, self.model)
            if traj is not None and t.scale_to_effort and base is not None:
                try:
                    traj = scale_to_effort(traj, self.model, env, base)
                except TrajectoryError as e:
                    self.P.add("trajectory.scale_to_effort", str(e))
                    traj = None
        except TrajectoryError as e:
            self.P.add("trajectory", str(e))
            traj = None
        data["scale_to_limits"] = t.scale_to_limits
        data["scale_to_effort"] = t.scale_to_effort
        return traj, data

    def _via_points(self, t: Any, data: dict) -> PiecewisePolynomial | None:
        deg = t.points_deg is not None
        key = "trajectory.points_deg" if deg else "trajectory.points"
        rows = t.points_deg if deg else t.points
        failed = len(self.P.lines)
        if rows is None:
            self.P.add("trajectory.points", "missing required key (or points_deg)")
            return None
        if len(rows) != len(t.times):
            self.P.add(
                key, f"{len(rows)} via points but trajectory.times has {len(t.times)} entries"
            )
        for i, row in enumerate(rows):
            self._length(row, f"{key}[{i}]")
        if t.times[0] != 0.0:
            self.P.add(
                "trajectory.times[0]",
                f"the via points must start at t = 0 s (the start of the run), got {t.times[0]:g}",
            )
        ends = {k: self._vector(t, k, "trajectory", angles=False) for k in ("qd0", "qdf")}
        if len(self.P.lines) != failed:
            return None
        points = np.asarray(rows, dtype=float)
        if deg:
            if any(j.type == "prismatic" for j in self.model.joints):
                self.P.add(key, "the model has prismatic joints (m): give 'points' in SI units")
                return None
            points = np.deg2rad(points)
        ends = {k: (v if v is not None else [0.0] * self.n) for k, v in ends.items()}
        data.update(points=points.tolist(), times=list(t.times), method=t.method, **ends)
        return via_points(points, t.times, t.method, **ends)

    # -------------------------------------------------------------- timing
    def _steps(self, duration: float, dt: float) -> int | None:
        ratio = duration / dt
        if not math.isfinite(ratio) or ratio > MAX_STEPS + 0.5:
            self.P.add(
                "dt",
                f"duration / dt = {ratio:.6g} steps; at most {MAX_STEPS:.0e} are allowed: use a "
                "larger dt or a shorter duration",
            )
            return None
        steps = round(ratio)
        if steps < 1:
            self.P.add("duration", f"{duration:g} s is shorter than one step dt = {dt:g} s")
            return None
        if abs(ratio - steps) > _WHOLE_TOL:
            self.P.add(
                "duration",
                f"{duration:g} s is not a whole number of steps dt = {dt:g} s "
                f"(duration / dt = {ratio:.9g}); e.g. duration = {steps * dt:.9g} s",
            )
            return None
        return int(steps)

    def _every(self, rate: float, dt: float, key: str, what: str) -> int | None:
        """Steps per period of ``rate`` (Hz): 1/(rate·dt) must be a whole number ≥ 1."""
        k = 1.0 / (rate * dt)
        hint = ", ".join(f"{1.0 / (i * dt):.6g}" for i in (1, 2, 3, 4, 5, 10))
        if not math.isfinite(k) or k < 1.0 - _WHOLE_TOL:
            self.P.add(
                key,
                f"{rate:g} Hz is faster than the step rate 1/dt = {1.0 / dt:.6g} Hz; {what} "
                f"happens at most once per step (rates 1/(k·dt) for a whole k: {hint}, … Hz)",
            )
            return None
        if abs(k - round(k)) > _WHOLE_TOL:
            self.P.add(
                key,
                f"{rate:g} Hz does not divide the step rate 1/dt = {1.0 / dt:.6g} Hz "
                f"(1/(rate_hz·dt) = {k:.6g} steps); it must be 1/(k·dt) for a whole number k, "
                f"e.g. {hint}, … Hz",
            )
            return None
        return int(round(k))

    # -------------------------------------------------------------- controller
    def _controller(
        self, c: ControllerTable | None, dt: float, model: Model, env: Environment | None
    ) -> tuple[ControllerSpec | None, dict]:
        if c is None:
            c = ControllerTable(type="none")
        failed = len(self.P.lines)
        gains = {}
        for k in ("kp", "kd"):
            v = getattr(c, k)
            if v is None:
                if c.type != "none":
                    self.P.add(
                        f"controller.{k}",
                        f"missing required key: a {c.type!r} controller needs {self.n} gains "
                        "(one per joint)",
                    )
                gains[k] = [0.0] * self.n
            else:
                self._length(v, f"controller.{k}")
                gains[k] = [float(x) for x in v]
        gains["ki"] = self._integral_gains(c)
        feedforward = list(dict.fromkeys(c.feedforward))
        if feedforward and c.type in ("computed_torque", "none"):
            self.P.add(
                "controller.feedforward",
                f"a {c.type!r} controller adds no feed-forward (it is for the pd and pid types; "
                "computed torque already uses its whole model)",
            )
        rate = c.rate_hz if c.rate_hz is not None else 1.0 / dt
        self._every(rate, dt, "controller.rate_hz", "control")

        cmodel, cmodel_ref = model, "plant"
        if c.model != "plant":
            cmodel, cmodel_ref = self._model(c.model, "controller.model")
            if cmodel is not None and cmodel.dof != model.dof:
                self.P.add(
                    "controller.model",
                    f"model {cmodel.name!r} has {cmodel.dof} joints but the plant "
                    f"{model.name!r} has {model.dof}",
                )
                cmodel = None
        cenv: Environment | None = env
        cenv_data = c.environment
        if c.environment == "vacuum":
            cenv = None
        elif c.environment != "plant" and cmodel is not None:
            cenv, cenv_data = self._environment(c.environment, "controller.environment", cmodel)
        data = {
            "type": c.type,
            "kp": gains["kp"],
            "kd": gains["kd"],
            **({"ki": gains["ki"]} if c.type in INTEGRAL_TYPES else {}),
            "anti_windup": c.anti_windup,
            "feedforward": feedforward,
            "rate_hz": rate,
            "model": cmodel_ref,
            "environment": cenv_data,
            "saturate": c.saturate,
            "encoder_counts_per_rev": c.encoder_counts_per_rev,
            "noise_q": c.noise_q,
            "noise_qd": c.noise_qd,
            "seed": c.seed,
        }
        if len(self.P.lines) != failed or cmodel is None:
            return None, data
        kp, kd, ki = (np.array(gains[k]) for k in ("kp", "kd", "ki"))
        for a in (kp, kd, ki):
            a.setflags(write=False)
        spec = ControllerSpec(
            kind=c.type,
            kp=kp,
            kd=kd,
            ki=ki,
            rate_hz=float(rate),
            model=cmodel,
            environment=cenv,
            saturate=bool(c.saturate),
            encoder_counts_per_rev=int(c.encoder_counts_per_rev),
            noise_q=float(c.noise_q),
            noise_qd=float(c.noise_qd),
            seed=int(c.seed),
            anti_windup=c.anti_windup,
            feedforward=tuple(feedforward),
        )
        return spec, data

    def _integral_gains(self, c: ControllerTable) -> list[float]:
        """``controller.ki``: required by the pid types (one gain per joint), an error for the
        others (a gain that would silently do nothing)."""
        if c.type not in INTEGRAL_TYPES:
            if c.ki is not None:
                self.P.add(
                    "controller.ki",
                    f"a {c.type!r} controller has no integral term; use type = "
                    f"{'pid_gravity' if c.type == 'pd_gravity' else 'pid'!r} for one",
                )
            return [0.0] * self.n
        if c.ki is None:
            self.P.add(
                "controller.ki",
                f"missing required key: a {c.type!r} controller needs {self.n} integral gains "
                "(one per joint, N·m/(rad·s))",
            )
            return [0.0] * self.n
        self._length(c.ki, "controller.ki")
        return [float(x) for x in c.ki]

    # -------------------------------------------------------------- output
    def _output(
        self, spec: ScenarioFile, steps: int | None, directory: str
    ) -> tuple[OutputSpec | None, dict]:
        o, dt = spec.output, spec.dt
        if o.rate_hz is None:
            every: int | None = max(1, round(1.0 / (DEFAULT_OUTPUT_HZ * dt)))
            rate = 1.0 / (every * dt)
            if abs(rate - DEFAULT_OUTPUT_HZ) <= 1e-9 * DEFAULT_OUTPUT_HZ:
                rate = DEFAULT_OUTPUT_HZ
        else:
            rate = o.rate_hz
            every = self._every(rate, dt, "output.rate_hz", "output")
        data = {
            "rate_hz": rate,
            "plots": o.plots,
            "figures": list(dict.fromkeys(o.figures)),
            "svg": o.svg,
            "directory": o.directory if o.directory is not None else directory,
        }
        if every is None or steps is None:
            return None, data
        if every > steps:
            self.P.add(
                "output.rate_hz",
                f"{rate:g} Hz gives no sample after t = 0 in a {spec.duration:g} s run; use at "
                f"least {1.0 / spec.duration:.6g} Hz",
            )
            return None, data
        samples = steps // every + 1
        if samples > MAX_SAMPLES:
            self.P.add(
                "output.rate_hz",
                f"{rate:g} Hz for {spec.duration:g} s is {samples} samples; at most "
                f"{MAX_SAMPLES:.0e} are allowed: lower output.rate_hz",
            )
            return None, data
        spec_ = OutputSpec(
            float(rate), bool(o.plots), bool(o.svg), data["directory"], tuple(data["figures"])
        )
        return spec_, data


__all__ = [
    "ConstantJointAcceleration",
    "ControllerSpec",
    "Hold",
    "LimitSpec",
    "OutputSpec",
    "PrescribedSpec",
    "Scenario",
    "ScenarioError",
    "apply_overrides",
    "build_scenario",
    "load_scenario",
    "parse_override",
]
