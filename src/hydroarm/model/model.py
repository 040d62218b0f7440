"""The constant Model: joints, links, hydrodynamic geometry, and the packed arrays.

A Model is frozen after it is built: every array in it is read-only, algorithms never change
it, and scratch space lives elsewhere (a workspace, as Pinocchio's Model/Data).

Joint i moves link i relative to link i-1 (link 0 is the base, DH frame 0)::

    ^{i-1}T_i(q_i) = A_i · J(q_i) · B_i

with J a rotation about z (revolute) or a translation along z (prismatic) and A_i, B_i
constant. Link i's body frame is the frame after B_i (for standard DH: DH frame i, at the
distal joint of link i).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal

import numpy as np

from hydroarm.errors import InputError
from hydroarm.joints import PRISMATIC, REVOLUTE
from hydroarm.pickling import PickleByFields
from hydroarm.spatial import combine_inertias, spatial_inertia

JointType = Literal["revolute", "prismatic"]
DRAG_KINDS = ("white", "cheng", "constant", "table")


def _frozen(a, shape=None) -> np.ndarray:
    out = np.array(a, dtype=float)
    if shape is not None:
        out = out.reshape(shape)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class DragModel(PickleByFields):
    """Drag-coefficient model of a segment.

    ``kind`` is one of white (1991), cheng (2013), constant (``cd``) or table (``reynolds``,
    ``cd_table``; log-linear interpolation, held constant beyond the ends). ``source`` names
    where a table came from ("dnv" for the built-in DNV-RP-C205 curve, or a file path).
    """

    kind: str = "white"
    cd: float = 0.0
    reynolds: np.ndarray = field(default_factory=lambda: _frozen([]))
    cd_table: np.ndarray = field(default_factory=lambda: _frozen([]))
    source: str = ""

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, DragModel)
            and self.kind == other.kind
            and self.cd == other.cd
            and np.array_equal(self.reynolds, other.reynolds)
            and np.array_equal(self.cd_table, other.cd_table)
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True, eq=False)
class Segment(PickleByFields):
    """A cylinder of the hydrodynamic geometry, in its link's frame (m).

    ``ca``/``ca_axial``: added-mass coefficients transverse/axial; ``method``: strip or lumped
    drag; ``points``: Gauss-Legendre points (None: the library default); ``finite_length``:
    apply the DNV κ(L/D) factor; ``skin_friction``: axial skin-friction coefficient.
    """

    start: np.ndarray
    end: np.ndarray
    diameter: float
    ca: float = 1.0
    ca_axial: float = 0.0
    drag: DragModel = field(default_factory=DragModel)
    method: str = "strip"
    points: int | None = None
    finite_length: bool = False
    skin_friction: float = 0.0

    @property
    def length(self) -> float:
        """Length (m)."""
        return float(np.linalg.norm(self.end - self.start))

    @property
    def radius(self) -> float:
        """Radius (m)."""
        return 0.5 * self.diameter

    @property
    def volume(self) -> float:
        """Displaced volume of the cylinder (m³)."""
        return np.pi * self.radius**2 * self.length

    @property
    def center(self) -> np.ndarray:
        """Centre of volume (m, link frame)."""
        return 0.5 * (self.start + self.end)

    @property
    def axis(self) -> np.ndarray:
        """Unit vector from start to end (link frame)."""
        return (self.end - self.start) / self.length

    def transformed(self, T: np.ndarray) -> Segment:
        """The same segment with its end points mapped by the 4×4 transform ``T``."""
        R, p = T[:3, :3], T[:3, 3]
        return _replace(self, start=_frozen(R @ self.start + p), end=_frozen(R @ self.end + p))

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, Segment)
            and np.array_equal(self.start, other.start)
            and np.array_equal(self.end, other.end)
            and (self.diameter, self.ca, self.ca_axial, self.method, self.points)
            == (other.diameter, other.ca, other.ca_axial, other.method, other.points)
            and (self.finite_length, self.skin_friction)
            == (other.finite_length, other.skin_friction)
            and self.drag == other.drag
        )

    __hash__ = None  # type: ignore[assignment]


def _replace(obj, **changes):
    from dataclasses import replace

    return replace(obj, **changes)


@dataclass(frozen=True, eq=False)
class Body(PickleByFields):
    """Rigid and hydrodynamic data of a link or payload, in the link frame (SI).

    ``inertia`` is about the centre of mass ``com``, in link-frame axes, ordinary tensor
    convention. ``buoyancy_volume``/``buoyancy_center`` override the values the segments give.
    """

    name: str
    mass: float
    com: np.ndarray
    inertia: np.ndarray
    segments: tuple[Segment, ...] = ()
    buoyancy_volume: float | None = None
    buoyancy_center: np.ndarray | None = None

    @property
    def volume(self) -> float:
        """Buoyancy volume (m³): the override, or the sum of the segment cylinders."""
        if self.buoyancy_volume is not None:
            return self.buoyancy_volume
        return float(sum(s.volume for s in self.segments))

    @property
    def center_of_buoyancy(self) -> np.ndarray:
        """Centre of buoyancy (m, link frame): the override, or the segments' volume centroid."""
        if self.buoyancy_center is not None:
            return self.buoyancy_center
        V = sum(s.volume for s in self.segments)
        if V == 0.0:
            return self.com
        return sum(s.volume * s.center for s in self.segments) / V

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, Body)
            and self.name == other.name
            and self.mass == other.mass
            and np.array_equal(self.com, other.com)
            and np.array_equal(self.inertia, other.inertia)
            and self.segments == other.segments
            and self.buoyancy_volume == other.buoyancy_volume
            and _opt_equal(self.buoyancy_center, other.buoyancy_center)
        )

    __hash__ = None  # type: ignore[assignment]


def _opt_equal(a, b) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return bool(np.array_equal(a, b))


Link = Body
Payload = Body


@dataclass(frozen=True, eq=False)
class Joint(PickleByFields):
    """A joint: its type, placement (``A``, ``B`` of the module docstring), limits, friction
    and drive.

    ``convention`` is "dh", "mdh" or "origin"; ``params`` keeps the values as given (SI, rad)
    for display and export. Limits are in rad (m), rad/s (m/s), N·m (N); ±inf when absent.
    """

    name: str
    type: JointType
    convention: str
    params: Mapping[str, Any]
    A: np.ndarray
    B: np.ndarray
    lower: float = -np.inf
    upper: float = np.inf
    velocity_limit: float = np.inf
    effort_limit: float = np.inf
    viscous: float = 0.0
    coulomb: float = 0.0
    epsilon: float = 0.01
    rotor_inertia: float = 0.0
    gear_ratio: float = 1.0

    @property
    def armature(self) -> float:
        """Reflected motor inertia rotor_inertia·gear_ratio² (kg·m² or kg), joint side."""
        return self.rotor_inertia * self.gear_ratio**2

    def __eq__(self, other) -> bool:
        scalars = [
            "name",
            "type",
            "convention",
            "lower",
            "upper",
            "velocity_limit",
            "effort_limit",
            "viscous",
            "coulomb",
            "epsilon",
            "rotor_inertia",
            "gear_ratio",
        ]
        return (
            isinstance(other, Joint)
            and all(getattr(self, k) == getattr(other, k) for k in scalars)
            and np.array_equal(self.A, other.A)
            and np.array_equal(self.B, other.B)
            and self.params == other.params
        )

    __hash__ = None  # type: ignore[assignment]


@dataclass(frozen=True)
class PackedModel:
    """Contiguous read-only arrays for the compiled kernels (n joints, m segments).

    Per joint: ``joint_type`` (hydroarm.joints codes), ``parent`` (λ(i), −1 the mounting
    frame), ``A``/``B`` (n, 4, 4), limits,
    friction and ``armature`` (n,). Per link, with the payload merged into the last link:
    ``mass`` (n,), ``com`` (n, 3), ``inertia_com`` (n, 3, 3), ``I_spatial`` (n, 6, 6) about
    the link origin in [ω; v] order, ``volume`` (n,), ``cob`` (n, 3). Per segment:
    ``seg_link`` (m,), ``seg_start``/``seg_end`` (m, 3), ``seg_diameter``, ``seg_ca``,
    ``seg_ca_axial``, ``seg_skin`` (m,), ``seg_drag_kind`` (m,) index into DRAG_KINDS,
    ``seg_cd`` (m,), ``seg_lumped`` (m,) bool, ``seg_points`` (m,) (0 = default),
    ``seg_finite`` (m,) bool, ``seg_table`` (m, 2) [start, stop) rows into ``table_re`` and
    ``table_cd``.
    """

    n: int
    joint_type: np.ndarray
    parent: np.ndarray
    A: np.ndarray
    B: np.ndarray
    T_base: np.ndarray
    T_tool: np.ndarray
    q_lower: np.ndarray
    q_upper: np.ndarray
    qd_max: np.ndarray
    tau_max: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray
    epsilon: np.ndarray
    armature: np.ndarray
    mass: np.ndarray
    com: np.ndarray
    inertia_com: np.ndarray
    I_spatial: np.ndarray
    volume: np.ndarray
    cob: np.ndarray
    seg_link: np.ndarray
    seg_start: np.ndarray
    seg_end: np.ndarray
    seg_diameter: np.ndarray
    seg_ca: np.ndarray
    seg_ca_axial: np.ndarray
    seg_skin: np.ndarray
    seg_drag_kind: np.ndarray
    seg_cd: np.ndarray
    seg_lumped: np.ndarray
    seg_points: np.ndarray
    seg_finite: np.ndarray
    seg_table: np.ndarray
    table_re: np.ndarray
    table_cd: np.ndarray


@dataclass(frozen=True, eq=False)
class Model(PickleByFields):
    """A serial manipulator: n joints and n links, base and tool transforms, optional payload.

    ``base`` places DH frame 0 in the arm's mounting frame (the vehicle or world); ``tool``
    places the tool frame in the last link's frame. Build one with ``hydroarm.load_model`` or
    ``hydroarm.model.build_model``.
    """

    name: str
    joints: tuple[Joint, ...]
    links: tuple[Body, ...]
    base: np.ndarray
    tool: np.ndarray
    payload: Body | None = None
    description: str = ""
    source: str = ""
    #: λ(i), the parent link of each link (−1: the mounting frame); empty: a chain (i − 1)
    parents: tuple[int, ...] = ()
    #: the links the tool frame and the payload are fixed to (−1: the last link)
    tool_link: int = -1
    payload_link: int = -1
    _derived: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self):
        for key in ("tool_link", "payload_link"):
            if not -1 <= getattr(self, key) < len(self.links):
                raise InputError(
                    f"model {self.name!r}: {key} {getattr(self, key)} is not a link index "
                    f"(−1: the last link; {len(self.links)} links)"
                )
        if self.parents:
            n = len(self.links)
            if len(self.parents) != n or any(
                not -1 <= int(p) < i for i, p in enumerate(self.parents)
            ):
                raise InputError(
                    f"model {self.name!r}: parents must give each of the {n} links a parent "
                    f"index before it (−1: the mounting frame), got {list(self.parents)}"
                )

    @cached_property
    def parent(self) -> tuple[int, ...]:
        """λ(i) for every link i: its parent link's index, −1 for the mounting frame (a chain:
        i − 1)."""
        return (
            tuple(int(p) for p in self.parents)
            if self.parents
            else tuple(range(-1, len(self.links) - 1))
        )

    @property
    def tool_index(self) -> int:
        """The index of the link the tool frame is fixed to."""
        return self.tool_link % len(self.links)

    @property
    def payload_index(self) -> int:
        """The index of the link the payload (if any) is fixed to and merged into."""
        return self.payload_link % len(self.links)

    def ancestors(self, link: int) -> list[int]:
        """The links from the root down to ``link`` (an index), itself included: the joints
        that move it."""
        path, i = [], int(link)
        parent = self.parent
        while i >= 0:
            path.append(i)
            i = parent[i]
        return path[::-1]

    def subtree_sums(self, X: np.ndarray) -> np.ndarray:
        """A copy of X (N, n, …) whose entry i (axis 1) is the sum of the entries of link i's
        subtree (i and every link below it): the composites of RNEA's backward pass."""
        out = np.array(X, dtype=float)
        for i in range(len(self.links) - 1, -1, -1):  # children (after their parents) first
            lam = self.parent[i]
            if lam >= 0:
                out[:, lam] += out[:, i]
        return out

    @property
    def is_chain(self) -> bool:
        """Whether every link hangs from the one before it (a serial chain)."""
        return self.parent == tuple(range(-1, len(self.links) - 1))

    def require_chain(self, what: str) -> None:
        """InputError naming ``what`` unless the model is a serial chain."""
        if not self.is_chain:
            raise InputError(
                f"{what} works on serial chains only; model {self.name!r} is a tree "
                f"(parents {list(self.parent)})"
            )

    def derived(self, key: str, build):
        """Data derived from this (constant) model, built once by ``build(model)`` and kept:
        e.g. the closed-form IK geometry. Never model data itself."""
        if key not in self._derived:
            self._derived[key] = build(self)
        return self._derived[key]

    @property
    def dof(self) -> int:
        """Number of joints (degrees of freedom)."""
        return len(self.joints)

    @property
    def n_segments(self) -> int:
        """Number of cylinder segments, payload included."""
        return sum(len(b.segments) for b in self.bodies)

    @property
    def bodies(self) -> tuple[Body, ...]:
        """The links and then, if any, the payload."""
        return self.links + ((self.payload,) if self.payload is not None else ())

    @property
    def total_mass(self) -> float:
        """Mass of the moving links and payload (kg)."""
        return math.fsum(b.mass for b in self.bodies)

    def link_index(self, link: int | str) -> int:
        """Index (0-based) of a link given by index or name; InputError if there is none."""
        if isinstance(link, int | np.integer):
            if not -self.dof <= int(link) < self.dof:
                raise InputError(f"link index {link} out of range for {self.dof} links")
            return int(link) % self.dof
        for i, lk in enumerate(self.links):
            if lk.name == link:
                return i
        names = ", ".join(lk.name for lk in self.links)
        raise InputError(f"no link named {link!r}; links: {names}")

    def effective_body(self, i: int) -> tuple[float, np.ndarray, np.ndarray]:
        """(mass, com, inertia about com) of link i, with the payload merged into its link."""
        lk = self.links[i]
        if i == self.payload_index and self.payload is not None:
            p = self.payload
            return combine_inertias([(lk.mass, lk.com, lk.inertia), (p.mass, p.com, p.inertia)])
        return lk.mass, lk.com, lk.inertia

    @cached_property
    def packed(self) -> PackedModel:
        """The arrays the compiled kernels use (built once, read-only)."""
        return _pack(self)

    def __eq__(self, other) -> bool:
        return (
            isinstance(other, Model)
            and self.name == other.name
            and self.joints == other.joints
            and self.links == other.links
            and np.array_equal(self.base, other.base)
            and np.array_equal(self.tool, other.tool)
            and self.payload == other.payload
            and self.parent == other.parent
            and (self.tool_index, self.payload_index) == (other.tool_index, other.payload_index)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"Model(name={self.name!r}, dof={self.dof}, links={[lk.name for lk in self.links]}, "
            f"segments={self.n_segments}, mass={self.total_mass:.4g} kg)"
        )


def _pack(model: Model) -> PackedModel:
    n = model.dof
    J = model.joints
    masses, coms, inertias, Is, vols, cobs = [], [], [], [], [], []
    for i in range(n):
        m, c, Ic = model.effective_body(i)
        masses.append(m)
        coms.append(c)
        inertias.append(Ic)
        Is.append(spatial_inertia(m, c, Ic))
        bodies = [model.links[i]]
        if i == model.payload_index and model.payload is not None:
            bodies.append(model.payload)
        V = sum(b.volume for b in bodies)
        vols.append(V)
        cobs.append(
            sum(b.volume * b.center_of_buoyancy for b in bodies) / V if V > 0 else np.array(c)
        )
    seg_rows = []
    table_re: list[float] = []
    table_cd: list[float] = []
    for i in range(n):
        bodies = [model.links[i]]
        if i == model.payload_index and model.payload is not None:
            bodies.append(model.payload)
        for b in bodies:
            for s in b.segments:
                t0 = len(table_re)
                table_re.extend(s.drag.reynolds.tolist())
                table_cd.extend(s.drag.cd_table.tolist())
                seg_rows.append((i, s, (t0, len(table_re))))
    m_seg = len(seg_rows)

    def col(f, dtype=float, shape=(m_seg,)):
        out = np.array([f(r) for r in seg_rows], dtype=dtype).reshape(shape)
        out.setflags(write=False)
        return out

    def ro(a, dtype=float):
        out = np.ascontiguousarray(a, dtype=dtype)
        out.setflags(write=False)
        return out

    return PackedModel(
        n=n,
        joint_type=ro([REVOLUTE if j.type == "revolute" else PRISMATIC for j in J], np.int64),
        parent=ro(model.parent, np.int64),
        A=ro([j.A for j in J]).reshape(n, 4, 4),
        B=ro([j.B for j in J]).reshape(n, 4, 4),
        T_base=ro(model.base),
        T_tool=ro(model.tool),
        q_lower=ro([j.lower for j in J]),
        q_upper=ro([j.upper for j in J]),
        qd_max=ro([j.velocity_limit for j in J]),
        tau_max=ro([j.effort_limit for j in J]),
        viscous=ro([j.viscous for j in J]),
        coulomb=ro([j.coulomb for j in J]),
        epsilon=ro([j.epsilon for j in J]),
        armature=ro([j.armature for j in J]),
        mass=ro(masses),
        com=ro(coms).reshape(n, 3),
        inertia_com=ro(inertias).reshape(n, 3, 3),
        I_spatial=ro(Is).reshape(n, 6, 6),
        volume=ro(vols),
        cob=ro(cobs).reshape(n, 3),
        seg_link=col(lambda r: r[0], np.int64),
        seg_start=col(lambda r: r[1].start, float, (m_seg, 3)),
        seg_end=col(lambda r: r[1].end, float, (m_seg, 3)),
        seg_diameter=col(lambda r: r[1].diameter),
        seg_ca=col(lambda r: r[1].ca),
        seg_ca_axial=col(lambda r: r[1].ca_axial),
        seg_skin=col(lambda r: r[1].skin_friction),
        seg_drag_kind=col(lambda r: DRAG_KINDS.index(r[1].drag.kind), np.int64),
        seg_cd=col(lambda r: r[1].drag.cd),
        seg_lumped=col(lambda r: r[1].method == "lumped", np.bool_),
        seg_points=col(lambda r: r[1].points or 0, np.int64),
        seg_finite=col(lambda r: r[1].finite_length, np.bool_),
        seg_table=col(lambda r: r[2], np.int64, (m_seg, 2)),
        table_re=ro(table_re),
        table_cd=ro(table_cd),
    )
