"""The scenario file schema (TOML), validated with pydantic.

Every key, its unit and its default are documented in docs/scenario-format.md. This module
checks what a key can be checked for on its own (types, signs, finiteness, unknown keys); the
checks that need the model (vector lengths, joint limits) or several keys at once (steps,
rates) are in :mod:`hydroarm.sim.scenario`, which also turns the tables into objects.

Angles are in radians, or in degrees through keys ending in ``_deg`` (``rpy_deg``, ``q0_deg``,
``points_deg``); giving both forms of one angle is an error. Velocities are rad/s (m/s), except
the ``constant_acceleration`` trajectory's ``qd0_deg`` (deg/s) and ``qdd_deg`` (deg/s²).
"""

from __future__ import annotations

import re
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    Field,
    StrictBool,
    StrictInt,
    StrictStr,
    model_validator,
)

from hydroarm.errors import InputError
from hydroarm.model.schema import (
    MAX_JOINTS,
    NonNegative,
    Positive,
    Real,
    StrictModel,
    Vec3,
    toml_number,
)
from hydroarm.viz.sim_plots import DEFAULT_FIGURES, FIGURE_NAMES

#: Bounds on what one scenario file may make the program allocate or run.
MAX_STEPS = 50_000_000  # duration / dt
MAX_SAMPLES = 2_000_000  # output samples per run
MAX_VIA_POINTS = 10_000
MAX_ENCODER_COUNTS = 1 << 32  # counts per revolution
MAX_SEED = (1 << 63) - 1
MAX_NAME_LENGTH = 100
#: A scenario name (it names the default output directory): letters, digits, ``_ . -``.
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.\-]*$"

INTEGRATORS = ("rk4", "euler", "adaptive")
#: solve_ivp methods of integrator "adaptive": DOP853 (explicit), Radau and BDF (implicit: stiff)
ADAPTIVE_METHODS = ("DOP853", "Radau", "BDF")
BASE_TYPES = ("fixed", "constant_velocity", "constant_acceleration")
CONTROLLER_TYPES = ("pd", "pd_gravity", "pid", "pid_gravity", "computed_torque", "none")
#: the controller types with an integral term (``ki``)
INTEGRAL_TYPES = ("pid", "pid_gravity")
#: anti-windup of the integral at the effort limits (docs/simulation.md#pid)
ANTI_WINDUP = ("back_calculation", "conditional", "none")
#: what the PD and PID laws may add of the controller's model: "gravity" (weight and buoyancy at
#: the measured position, as the ``_gravity`` types) and "fluid" (the hydrodynamic torque at the
#: reference motion)
FEEDFORWARD_TERMS = ("gravity", "fluid")
#: "simulate": integrate the arm under its controller; "prescribed": the joint and base motion
#: are given and inverse dynamics gives the torques (ADAMS' kinematic analysis).
MODES = ("simulate", "prescribed")


#: One value per joint (its length is checked against the model later).
Vector = Annotated[list[Real], Field(max_length=MAX_JOINTS)]
NonNegativeVector = Annotated[list[NonNegative], Field(max_length=MAX_JOINTS)]


def _name(v: Any) -> Any:
    """A scenario name: it names the default output directory, so no paths or spaces."""
    if isinstance(v, str) and not (len(v) <= MAX_NAME_LENGTH and re.match(NAME_PATTERN, v)):
        raise ValueError(
            f"a scenario name is 1 to {MAX_NAME_LENGTH} letters, digits, '_', '.' or '-', "
            "starting with a letter or digit (it names the output directory)"
        )
    return v


Name = Annotated[StrictStr, AfterValidator(_name)]


def angle_pair(obj: BaseModel, key: str) -> Any:
    """The value of ``key`` in rad from ``key`` or ``key_deg`` (converted), or None if neither
    is given; InputError if both are."""
    rad = getattr(obj, key)
    deg = getattr(obj, key + "_deg")
    if rad is not None and deg is not None:
        raise InputError(f"give either '{key}' (rad) or '{key}_deg' (degrees), not both")
    if deg is None:
        return rad
    return np.deg2rad(np.asarray(deg, dtype=float)).tolist()


def _one_form(obj: BaseModel, *keys: str) -> None:
    for key in keys:
        angle_pair(obj, key)


def _limit_value(v: Any) -> Any:
    """A scalar limit (every joint) or a list of them, each > 0 (inf is not allowed)."""
    if v is None:
        return None
    items = v if isinstance(v, list) else [v]
    if isinstance(v, list) and not 1 <= len(v) <= MAX_JOINTS:
        raise ValueError(f"expected a number or a list of 1 to {MAX_JOINTS} numbers")
    for x in items:
        x = toml_number(x)
        if not np.isfinite(x) or x <= 0.0:
            raise ValueError(f"limits must be finite numbers > 0, got {x!r}")
    return [float(x) for x in v] if isinstance(v, list) else float(v)


LimitValue = Annotated[Any, BeforeValidator(_limit_value)]


# ---------------------------------------------------------------------------- base
class BaseTable(StrictModel):
    """The vehicle: start pose (m, rad) and constant velocities / accelerations (world)."""

    type: Literal["fixed", "constant_velocity", "constant_acceleration"] = "fixed"
    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 | None = None
    rpy_deg: Vec3 | None = None
    linear_velocity: Vec3 = (0.0, 0.0, 0.0)
    angular_velocity: Vec3 = (0.0, 0.0, 0.0)
    linear_acceleration: Vec3 = (0.0, 0.0, 0.0)
    angular_acceleration: Vec3 = (0.0, 0.0, 0.0)

    @model_validator(mode="after")
    def _angles(self) -> BaseTable:
        _one_form(self, "rpy")
        return self

    def rpy_rad(self) -> list[float]:
        """Roll, pitch, yaw (rad)."""
        v = angle_pair(self, "rpy")
        return [0.0, 0.0, 0.0] if v is None else [float(x) for x in v]


# ---------------------------------------------------------------------------- trajectory
class _TrajectoryTable(StrictModel):
    scale_to_limits: StrictBool = False
    scale_to_effort: StrictBool = False


class PaperTrajectory(_TrajectoryTable):
    """The paper's Table I cubic (3 joints, 10 s); variant "text" (θ3f = -π/6) or "table"."""

    type: Literal["paper"]
    variant: Literal["text", "table"] = "text"


class CubicTrajectory(_TrajectoryTable):
    """A cubic from q0 to qf in tf seconds with end velocities qd0, qdf (rad/s)."""

    type: Literal["cubic"]
    q0: Vector | None = None
    q0_deg: Vector | None = None
    qf: Vector | None = None
    qf_deg: Vector | None = None
    tf: Positive
    qd0: Vector | None = None
    qdf: Vector | None = None

    @model_validator(mode="after")
    def _angles(self) -> CubicTrajectory:
        _one_form(self, "q0", "qf")
        return self


class QuinticTrajectory(CubicTrajectory):
    """A quintic: as the cubic, plus end accelerations qdd0, qddf (rad/s²)."""

    type: Literal["quintic"]  # type: ignore[assignment]
    qdd0: Vector | None = None
    qddf: Vector | None = None


class TrapezoidTrajectory(_TrajectoryTable):
    """A synchronised trapezoidal (LSPB) profile: tf, or limits qd_max and qdd_max, or both."""

    type: Literal["trapezoid"]
    q0: Vector | None = None
    q0_deg: Vector | None = None
    qf: Vector | None = None
    qf_deg: Vector | None = None
    tf: Positive | None = None
    qd_max: LimitValue = None
    qdd_max: LimitValue = None

    @model_validator(mode="after")
    def _angles(self) -> TrapezoidTrajectory:
        _one_form(self, "q0", "qf")
        if self.tf is None and (self.qd_max is None or self.qdd_max is None):
            raise ValueError("a trapezoid needs 'tf', or both 'qd_max' and 'qdd_max', or all")
        return self


class ViaPointsTrajectory(_TrajectoryTable):
    """Through ``points`` (one row of n joint values per via point) at ``times`` (s, from 0)."""

    type: Literal["via_points"]
    points: Annotated[list[Vector], Field(max_length=MAX_VIA_POINTS)] | None = None
    points_deg: Annotated[list[Vector], Field(max_length=MAX_VIA_POINTS)] | None = None
    times: Annotated[list[Real], Field(min_length=2, max_length=MAX_VIA_POINTS)]
    method: Literal["spline", "quintic"] = "spline"
    qd0: Vector | None = None
    qdf: Vector | None = None

    @model_validator(mode="after")
    def _angles(self) -> ViaPointsTrajectory:
        _one_form(self, "points")
        return self


class HoldTrajectory(_TrajectoryTable):
    """Hold the joints at ``q`` for the whole run."""

    type: Literal["hold"]
    q: Vector | None = None
    q_deg: Vector | None = None

    @model_validator(mode="after")
    def _angles(self) -> HoldTrajectory:
        _one_form(self, "q")
        return self


class ConstantAccelerationTrajectory(_TrajectoryTable):
    """From ``q0`` (rad) and ``qd0`` (rad/s) at t = 0, constant joint accelerations ``qdd``
    (rad/s²) for the whole run; ``_deg`` forms in deg, deg/s and deg/s²."""

    type: Literal["constant_acceleration"]
    q0: Vector | None = None
    q0_deg: Vector | None = None
    qd0: Vector | None = None
    qd0_deg: Vector | None = None
    qdd: Vector | None = None
    qdd_deg: Vector | None = None

    @model_validator(mode="after")
    def _angles(self) -> ConstantAccelerationTrajectory:
        _one_form(self, "q0", "qd0", "qdd")
        return self


#: The ``[trajectory]`` table's schema for each ``type``.
TRAJECTORY_TYPES: dict[str, type[_TrajectoryTable]] = {
    "paper": PaperTrajectory,
    "cubic": CubicTrajectory,
    "quintic": QuinticTrajectory,
    "trapezoid": TrapezoidTrajectory,
    "via_points": ViaPointsTrajectory,
    "hold": HoldTrajectory,
    "constant_acceleration": ConstantAccelerationTrajectory,
}


# ---------------------------------------------------------------------------- the rest
class ControllerTable(StrictModel):
    """The joint controller: law, gains, rate, what it believes, its sensors."""

    type: Literal["pd", "pd_gravity", "pid", "pid_gravity", "computed_torque", "none"]
    kp: NonNegativeVector | None = None
    kd: NonNegativeVector | None = None
    ki: NonNegativeVector | None = None
    anti_windup: Literal[ANTI_WINDUP] = "back_calculation"  # type: ignore[valid-type]
    feedforward: Annotated[list[Literal[FEEDFORWARD_TERMS]], Field(max_length=2)] = []  # type: ignore[valid-type]
    rate_hz: Positive | None = None
    model: Annotated[StrictStr, Field(min_length=1)] = "plant"
    environment: Any = "plant"  # "plant", "vacuum", a preset name or a table: checked later
    saturate: StrictBool = True
    encoder_counts_per_rev: Annotated[StrictInt, Field(ge=0, le=MAX_ENCODER_COUNTS)] = 0
    noise_q: NonNegative = 0.0
    noise_qd: NonNegative = 0.0
    seed: Annotated[StrictInt, Field(ge=0, le=MAX_SEED)] = 0


class InitialTable(StrictModel):
    """The state at t = 0: q (rad or m; or q_deg) and qd (rad/s or m/s)."""

    q: Vector | None = None
    q_deg: Vector | None = None
    qd: Vector | None = None

    @model_validator(mode="after")
    def _angles(self) -> InitialTable:
        _one_form(self, "q")
        return self


class LimitsTable(StrictModel):
    """The joint stops: a stiff spring-damper beyond the model's position limits."""

    enforce: StrictBool = True
    stiffness: Positive = 1.0e4
    damping: NonNegative = 50.0


class PrescribedTable(StrictModel):
    """Options of ``mode = "prescribed"``: include the joints' friction in the torques."""

    friction: StrictBool = True


FigureName = Literal[FIGURE_NAMES]  # type: ignore[valid-type]


class OutputTable(StrictModel):
    """What a run writes: sample rate (Hz), plots (which figures), SVG copies, the directory."""

    rate_hz: Positive | None = None
    plots: StrictBool = True
    figures: Annotated[list[FigureName], Field(min_length=1)] = list(DEFAULT_FIGURES)
    svg: StrictBool = False
    directory: Annotated[StrictStr, Field(min_length=1)] | None = None


class ScenarioFile(StrictModel):
    """A whole scenario file; ``environment`` and ``trajectory`` are checked on their own (by
    ``Environment.from_dict`` and ``TRAJECTORY_TYPES``)."""

    name: Name | None = None
    description: StrictStr = ""
    model: Annotated[StrictStr, Field(min_length=1)]
    mode: Literal["simulate", "prescribed"] = "simulate"
    duration: Positive
    dt: Positive = 1.0e-3
    integrator: Literal["rk4", "euler", "adaptive"] = "rk4"
    rtol: Annotated[Real, Field(gt=0.0, lt=1.0)] = 1.0e-8
    atol: Positive = 1.0e-10
    adaptive_method: Literal["DOP853", "Radau", "BDF"] = "DOP853"
    force: StrictBool = False
    step_tolerance: NonNegative = 1.0e-3
    environment: Any = None  # a preset name or a table for Environment.from_dict
    base: BaseTable = BaseTable()
    trajectory: dict[str, Any] | None = None
    controller: ControllerTable | None = None
    initial: InitialTable = InitialTable()
    limits: LimitsTable = LimitsTable()
    prescribed: PrescribedTable = PrescribedTable()
    output: OutputTable = OutputTable()
