"""The model file schema (TOML), validated with pydantic.

Every key is documented in docs/model-format.md. Angles are in radians, or in degrees through
keys ending in ``_deg`` (``alpha_deg``, ``lower_deg``, ``rpy_deg``); giving both forms of one
angle is an error. Unknown keys are errors, so a typo never passes silently.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    StrictBool,
    StrictInt,
    field_validator,
    model_validator,
)

from hydroarm.errors import InputError

#: Bounds on what one file may make the program allocate.
MAX_JOINTS = 1000
#: Largest model file read (bytes), TOML or URDF: a bound on what a file can make the program
#: allocate.
MAX_FILE_BYTES = 16 << 20
MAX_SEGMENTS = 1000
MAX_QUADRATURE_POINTS = 200
MAX_TABLE_ROWS = 10_000


def toml_number(v: Any) -> float:
    """A TOML number (integer or float); booleans and strings are not numbers."""
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise InputError(f"expected a number, got {type(v).__name__} {v!r}")
    return float(v)


Real = Annotated[float, BeforeValidator(toml_number)]
Vec3 = tuple[Real, Real, Real]
Positive = Annotated[Real, Field(gt=0.0)]
NonNegative = Annotated[Real, Field(ge=0.0)]


class StrictModel(BaseModel):
    """Base of every file schema (models, scenarios, grip scenarios): unknown keys, NaN and
    infinities are errors; validated objects are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _one_angle(obj: BaseModel, key: str, required: bool, default: float = 0.0) -> float:
    """The angle ``key`` in rad from ``key`` or ``key_deg``; both given is an error."""
    rad = getattr(obj, key)
    deg = getattr(obj, key + "_deg")
    if rad is not None and deg is not None:
        raise InputError(f"give either '{key}' (rad) or '{key}_deg' (degrees), not both")
    if rad is None and deg is None:
        if required:
            raise InputError(f"missing '{key}' (rad) or '{key}_deg' (degrees)")
        return default
    return float(rad) if rad is not None else float(np.deg2rad(deg))


class Placement(StrictModel):
    """A pose given as translation and roll-pitch-yaw (URDF convention)."""

    xyz: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 | None = None
    rpy_deg: Vec3 | None = None

    @model_validator(mode="after")
    def _angles(self) -> Placement:
        if self.rpy is not None and self.rpy_deg is not None:
            raise ValueError("give either 'rpy' (rad) or 'rpy_deg' (degrees), not both")
        return self

    def rpy_rad(self) -> tuple[float, float, float]:
        if self.rpy_deg is not None:
            return tuple(float(a) for a in np.deg2rad(self.rpy_deg))  # type: ignore[return-value]
        return self.rpy if self.rpy is not None else (0.0, 0.0, 0.0)


class ToolSpec(Placement):
    """The tool frame: a placement in the frame of the link ``link`` (default: the last)."""

    link: str | None = None


class DH(StrictModel):
    """Denavit-Hartenberg parameters (standard, or modified/Craig: same keys).

    For a revolute joint ``theta`` is the constant offset added to q; for a prismatic joint
    ``d`` is the constant offset added to q.
    """

    d: Real = 0.0
    a: Real = 0.0
    alpha: Real | None = None
    alpha_deg: Real | None = None
    theta: Real | None = None
    theta_deg: Real | None = None

    @model_validator(mode="after")
    def _angles(self) -> DH:
        _one_angle(self, "alpha", required=True)
        _one_angle(self, "theta", required=False)
        return self

    def alpha_rad(self) -> float:
        return _one_angle(self, "alpha", required=True)

    def theta_rad(self) -> float:
        return _one_angle(self, "theta", required=False)


class Limits(StrictModel):
    """Joint limits: position (rad or m), speed (rad/s or m/s), effort (N·m or N)."""

    lower: Real | None = None
    upper: Real | None = None
    lower_deg: Real | None = None
    upper_deg: Real | None = None
    velocity: Positive | None = None
    effort: Positive | None = None

    @model_validator(mode="after")
    def _range(self) -> Limits:
        lo = _one_angle(self, "lower", required=False, default=-np.inf)
        hi = _one_angle(self, "upper", required=False, default=np.inf)
        if lo >= hi:
            raise ValueError(f"lower limit {lo:g} must be below upper limit {hi:g}")
        return self


class Friction(StrictModel):
    """Joint friction f = viscous·q̇ + coulomb·tanh(q̇/epsilon)."""

    viscous: NonNegative = 0.0
    coulomb: NonNegative = 0.0
    epsilon: Positive = 0.01


class Motor(StrictModel):
    """Drive: rotor inertia (kg·m², motor side) and gear ratio; reflected = rotor·ratio²."""

    rotor_inertia: NonNegative = 0.0
    gear_ratio: Positive = 1.0


class JointSpec(StrictModel):
    """One joint: its type and exactly one of ``dh``, ``mdh`` or ``origin`` (+ ``axis``)."""

    name: str | None = None
    type: Literal["revolute", "prismatic"] = "revolute"
    dh: DH | None = None
    mdh: DH | None = None
    origin: Placement | None = None
    axis: Vec3 | None = None
    limits: Limits = Limits()
    friction: Friction = Friction()
    motor: Motor = Motor()

    @model_validator(mode="after")
    def _placement(self) -> JointSpec:
        given = [k for k in ("dh", "mdh", "origin") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one placement: 'dh' (standard), 'mdh' (modified/Craig) or "
                f"'origin' (+ 'axis'); found {given or 'none'}"
            )
        if self.axis is not None:
            if self.origin is None:
                raise ValueError("'axis' goes with 'origin'; DH joints move along their z-axis")
            if float(np.linalg.norm(self.axis)) < 1e-9:
                raise ValueError("'axis' must be a non-zero vector")
        if self.type == "prismatic" and (
            self.limits.lower_deg is not None or self.limits.upper_deg is not None
        ):
            raise ValueError("a prismatic joint's limits are in m: use 'lower'/'upper'")
        return self


class InertiaSpec(StrictModel):
    """Inertia tensor about the centre of mass, link-frame axes, products Ixy = -∫xy dm."""

    ixx: Real
    iyy: Real
    izz: Real
    ixy: Real = 0.0
    ixz: Real = 0.0
    iyz: Real = 0.0

    def matrix(self) -> np.ndarray:
        return np.array(
            [
                [self.ixx, self.ixy, self.ixz],
                [self.ixy, self.iyy, self.iyz],
                [self.ixz, self.iyz, self.izz],
            ]
        )

    @model_validator(mode="after")
    def _physical(self) -> InertiaSpec:
        problem = inertia_problem(self.matrix())
        if problem:
            raise ValueError(problem)
        return self


def inertia_dict(I: np.ndarray) -> dict[str, float]:
    """The ``inertia`` table of a model file from a 3×3 tensor (symmetrised)."""
    I = 0.5 * (np.asarray(I, dtype=float) + np.asarray(I, dtype=float).T)
    return {
        "ixx": float(I[0, 0]),
        "iyy": float(I[1, 1]),
        "izz": float(I[2, 2]),
        "ixy": float(I[0, 1]),
        "ixz": float(I[0, 2]),
        "iyz": float(I[1, 2]),
    }


def inertia_problem(I: np.ndarray) -> str | None:
    """Why the 3×3 inertia tensor about a CoM is not physical, or None.

    It must be symmetric positive semi-definite and its principal moments must satisfy the
    triangle inequality (each at most the sum of the other two).
    """
    eig = np.linalg.eigvalsh(0.5 * (I + I.T))
    scale = max(float(np.max(np.abs(eig))), 1e-300)
    tol = 1e-9 * scale
    if eig[0] < -tol:
        return f"inertia is not positive definite (principal moments {_fmt(eig)} kg·m²)"
    a, b, c = eig
    if c > a + b + tol:
        return (
            f"inertia breaks the triangle inequality: principal moments {_fmt(eig)} kg·m², "
            f"largest {c:.6g} > sum of the others {a + b:.6g}"
        )
    return None


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:.6g}" for x in v) + ")"


class DragSpec(StrictModel):
    """Drag-coefficient model: White 1991, Cheng 2013, constant, a table, or the DNV table."""

    model: Literal["white", "cheng", "constant", "table", "dnv"] = "white"
    cd: Any = None  # a number (constant) or a list (table): checked below, one message each
    reynolds: Any = None
    file: str | None = None

    @model_validator(mode="after")
    def _consistent(self) -> DragSpec:
        if self.model == "constant":
            cd = self.cd
            if (
                isinstance(cd, bool)
                or not isinstance(cd, int | float)
                or not np.isfinite(cd)
                or cd < 0
            ):
                raise ValueError(
                    f"a constant drag model needs 'cd', a finite number >= 0 (got {cd!r})"
                )
            if self.reynolds is not None or self.file is not None:
                raise ValueError("a constant drag model takes only 'cd'")
        elif self.model == "table":
            if self.file is not None:
                if self.reynolds is not None or self.cd is not None:
                    raise ValueError("a drag table is either 'file' or 'reynolds' + 'cd'")
            else:
                check_cd_table(self.reynolds, self.cd)
        elif self.cd is not None or self.reynolds is not None or self.file is not None:
            raise ValueError(f"the '{self.model}' drag model takes no 'cd', 'reynolds' or 'file'")
        return self


def check_cd_table(reynolds, cd) -> None:
    """Raise InputError unless (reynolds, cd) is a usable drag table."""
    if not isinstance(reynolds, list) or not isinstance(cd, list):
        raise InputError("a drag table needs 'reynolds' and 'cd' lists of the same length")
    if any(isinstance(x, bool) or not isinstance(x, int | float) for x in reynolds + cd):
        raise InputError("a drag table's 'reynolds' and 'cd' must hold numbers")
    if len(reynolds) != len(cd) or len(reynolds) < 2:
        raise InputError(
            f"a drag table needs at least 2 rows and equal lengths (reynolds {len(reynolds)}, "
            f"cd {len(cd)})"
        )
    if len(reynolds) > MAX_TABLE_ROWS:
        raise InputError(f"a drag table has at most {MAX_TABLE_ROWS} rows, got {len(reynolds)}")
    re = np.asarray(reynolds, dtype=float)
    c = np.asarray(cd, dtype=float)
    if not (np.all(np.isfinite(re)) and np.all(np.isfinite(c))):
        raise InputError("a drag table must hold finite numbers")
    if np.any(re <= 0) or np.any(np.diff(re) <= 0):
        raise InputError("a drag table's Reynolds numbers must be positive and increasing")
    if np.any(c < 0):
        raise InputError("a drag table's cd values must be >= 0")


class SegmentSpec(StrictModel):
    """A cylinder segment of the hydrodynamic geometry, end points in the link frame (m)."""

    start: Vec3
    end: Vec3
    diameter: Positive
    ca: NonNegative = 1.0
    ca_axial: NonNegative = 0.0
    drag: DragSpec = DragSpec()
    method: Literal["strip", "lumped"] = "strip"
    points: Annotated[StrictInt, Field(ge=1, le=MAX_QUADRATURE_POINTS)] | None = None
    finite_length: StrictBool = False
    skin_friction: NonNegative = 0.0

    @field_validator("drag", mode="before")
    @classmethod
    def _drag_name(cls, v):
        """``drag = "cheng"`` is short for ``drag = { model = "cheng" }``."""
        return {"model": v} if isinstance(v, str) else v

    @model_validator(mode="after")
    def _length(self) -> SegmentSpec:
        L = float(np.linalg.norm(np.subtract(self.end, self.start)))
        if L < 1e-9:
            raise ValueError(f"segment has zero length (start = end = {list(self.start)})")
        return self


class HydroSpec(StrictModel):
    """A link's hydrodynamic data: cylinder segments, optional buoyancy override."""

    segments: Annotated[list[SegmentSpec], Field(max_length=MAX_SEGMENTS)] = []
    buoyancy_volume: NonNegative | None = None
    buoyancy_center: Vec3 | None = None

    @model_validator(mode="after")
    def _override(self) -> HydroSpec:
        if self.buoyancy_center is not None and self.buoyancy_volume is None:
            raise ValueError("'buoyancy_center' needs 'buoyancy_volume'")
        return self


class BodySpec(StrictModel):
    """Rigid-body data shared by links and the payload (link frame, SI units)."""

    mass: NonNegative
    com: Vec3 = (0.0, 0.0, 0.0)
    inertia: InertiaSpec = InertiaSpec(ixx=0.0, iyy=0.0, izz=0.0)
    hydro: HydroSpec = HydroSpec()


class LinkSpec(BodySpec):
    """One link with the joint that moves it (the joint between it and its parent)."""

    name: str
    joint: JointSpec
    #: the link this one hangs from (an earlier link's name; "base": the mounting frame);
    #: default the link before it (the first: the mounting frame)
    parent: str | None = None


class PayloadSpec(BodySpec):
    """A payload rigidly fixed to the link ``link`` (default: the last), in that link's frame."""

    name: str = "payload"
    link: str | None = None


class ModelSpec(StrictModel):
    """A whole model file."""

    name: str = "model"
    description: str = ""
    base: Placement = Placement()
    tool: ToolSpec = ToolSpec()
    links: Annotated[list[LinkSpec], Field(min_length=1, max_length=MAX_JOINTS)]
    payload: PayloadSpec | None = None

    @field_validator("links")
    @classmethod
    def _unique(cls, links: list[LinkSpec]) -> list[LinkSpec]:
        names = [lk.name for lk in links]
        dup = sorted({n for n in names if names.count(n) > 1})
        if dup:
            raise ValueError(f"link names must be unique; repeated: {', '.join(dup)}")
        jnames = [lk.joint.name for lk in links if lk.joint.name is not None]
        jdup = sorted({n for n in jnames if jnames.count(n) > 1})
        if jdup:
            raise ValueError(f"joint names must be unique; repeated: {', '.join(jdup)}")
        return links

    @model_validator(mode="after")
    def _segment_count(self) -> ModelSpec:
        n_seg = sum(len(lk.hydro.segments) for lk in self.links)
        if self.payload is not None:
            n_seg += len(self.payload.hydro.segments)
        if n_seg > MAX_SEGMENTS:
            raise ValueError(
                f"at most {MAX_SEGMENTS} segments in a model (payload included), got {n_seg}"
            )
        return self
