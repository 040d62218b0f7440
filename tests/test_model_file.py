"""The TOML model format: the built-in seed arm, validation errors, and the format's features.

The TOML texts are built by the small helpers below (``link``, ``model_text``, ...) from Python
values, so every test states only what it changes.
"""

from __future__ import annotations

import dataclasses
import json
import math
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hydroarm
from hydroarm.errors import ModelError
from hydroarm.model import build_model, load_model
from hydroarm.model import loader as loader_module
from hydroarm.model.model import DRAG_KINDS, PackedModel
from hydroarm.model.schema import MAX_JOINTS, MAX_QUADRATURE_POINTS, MAX_SEGMENTS

REPO_ROOT = Path(__file__).resolve().parents[1]
DNV_CSV = Path(hydroarm.__file__).resolve().parent / "hydro" / "data" / "cylinder_cd_dnv.csv"

# ---------------------------------------------------------------------------------------------
# helpers: TOML text from Python values
# ---------------------------------------------------------------------------------------------

OMIT = object()  # a key given this value is left out of the table


class Raw(str):
    """TOML text inserted as it is (e.g. a deliberately malformed value)."""


def tv(v) -> str:
    """A Python value as a TOML value (floats keep every digit; inf and nan are TOML's)."""
    if isinstance(v, Raw):
        return str(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int | np.integer):
        return str(int(v))
    if isinstance(v, float | np.floating):
        v = float(v)
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list | tuple | np.ndarray):
        return "[" + ", ".join(tv(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {tv(x)}" for k, x in v.items() if x is not OMIT) + " }"
    raise TypeError(f"no TOML form for {v!r}")


def keys(d: dict) -> str:
    return "".join(f"{k} = {tv(v)}\n" for k, v in d.items() if v is not OMIT)


def merged(default: dict, changes: dict) -> dict:
    out = dict(default)
    out.update(changes)
    return out


def segment(**changes) -> dict:
    """A cylinder segment along -x of the link frame, 0.2 m long, 50 mm diameter."""
    return merged({"start": [-0.2, 0.0, 0.0], "end": [0.0, 0.0, 0.0], "diameter": 0.05}, changes)


def joint(**changes) -> dict:
    """A revolute standard-DH joint (a = 0.2 m, alpha = 0)."""
    return merged({"dh": {"d": 0.0, "a": 0.2, "alpha": 0.0}}, changes)


def link(
    name: str = "arm",
    *,
    joint_keys: dict | None = None,
    segments=(),
    hydro: dict | None = None,
    table: str = "links",
    **changes,
) -> str:
    """One ``[[links]]`` block (or the ``[payload]`` table with ``table="payload"``)."""
    body = merged(
        {
            "name": name,
            "mass": 1.0,
            "com": [-0.1, 0.0, 0.0],
            "inertia": {"ixx": 0.001, "iyy": 0.004, "izz": 0.004},
        },
        changes,
    )
    text = (f"[[{table}]]\n" if table == "links" else f"[{table}]\n") + keys(body)
    if table == "links":
        text += f"[{table}.joint]\n" + keys(joint() if joint_keys is None else joint_keys)
    if hydro:
        text += f"[{table}.hydro]\n" + keys(hydro)
    for s in segments:
        text += f"[[{table}.hydro.segments]]\n" + keys(s)
    return text


def model_text(*links: str, header: dict | None = None, payload: str = "") -> str:
    """A whole model file: top-level keys, then the links, then the payload."""
    return keys(header or {"name": "test"}) + "".join(links) + payload


def write(tmp_path: Path, text: str | bytes, name: str = "arm.toml") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    return path


def load_text(tmp_path: Path, text: str, name: str = "arm.toml"):
    return load_model(write(tmp_path, text, name))


def model_error(source, check_source: bool = True) -> ModelError:
    """The ModelError that loading ``source`` raises, after the checks every error must pass."""
    with pytest.raises(ModelError) as info:
        load_model(source)
    err = info.value
    assert isinstance(err, ValueError)
    assert isinstance(err, hydroarm.HydroarmError)
    msg = str(err)
    for internal in ("pydantic", "ValidationError", "Traceback"):
        assert internal not in msg, msg
    # no chained exception that a traceback would show
    assert err.__cause__ is None
    assert err.__context__ is None or err.__suppress_context__
    assert err.problems, "a ModelError lists at least one problem"
    lines = msg.splitlines()
    assert len(lines) >= len(err.problems)
    if check_source:
        assert all(line.startswith(f"{source}: ") for line in lines), msg
    return err


def problem_with(err: ModelError, *fragments: str) -> str:
    """The one problem line that contains every fragment (fails if none does)."""
    hits = [p for p in err.problems if all(f in p for f in fragments)]
    assert hits, f"no problem mentions {fragments}: {err.problems}"
    return hits[0]


def skew3(c) -> np.ndarray:
    x, y, z = c
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def joint_T(j, q: float) -> np.ndarray:
    """^{i-1}T_i(q) = A · J(q) · B, with J about/along z."""
    Jq = np.eye(4)
    if j.type == "revolute":
        c, s = math.cos(q), math.sin(q)
        Jq[:2, :2] = [[c, -s], [s, c]]
    else:
        Jq[2, 3] = q
    return j.A @ Jq @ j.B


def Rx(a):
    T = np.eye(4)
    c, s = math.cos(a), math.sin(a)
    T[1:3, 1:3] = [[c, -s], [s, c]]
    return T


def Ry(a):
    T = np.eye(4)
    c, s = math.cos(a), math.sin(a)
    T[0, 0], T[0, 2], T[2, 0], T[2, 2] = c, s, -s, c
    return T


def Rz(a):
    T = np.eye(4)
    c, s = math.cos(a), math.sin(a)
    T[:2, :2] = [[c, -s], [s, c]]
    return T


def Tr(x=0.0, y=0.0, z=0.0):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def rot_about(axis, angle) -> np.ndarray:
    """4×4 rotation about a unit axis (Rodrigues), written out independently of hydroarm."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = skew3(k)
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
    return T


# ---------------------------------------------------------------------------------------------
# the built-in seed arm: docs/seed-arm.md
# ---------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def seed():
    return hydroarm.load_model("seed")


@pytest.fixture
def repo_root(monkeypatch) -> Path:
    monkeypatch.chdir(REPO_ROOT)
    return REPO_ROOT


SEED_DH = [  # d, a, alpha (rad), theta offset
    (0.10, 0.0, math.pi / 2, 0.0),
    (0.0, 0.40, 0.0, 0.0),
    (0.0, 0.35, 0.0, 0.0),
]
SEED_MASS = [2.0, 1.8, 1.4]
SEED_COM = [(0.0, -0.05, 0.0), (-0.20, 0.0, 0.0), (-0.15, 0.0, 0.0)]
SEED_INERTIA = [
    (0.00291667, 0.0025, 0.00291667),
    (0.0011025, 0.02455125, 0.02455125),
    (0.00063, 0.01460667, 0.01460667),
]
SEED_SEGMENTS = [  # start, end, diameter
    ((0.0, -0.10, 0.0), (0.0, 0.0, 0.0), 0.10),
    ((-0.40, 0.0, 0.0), (0.0, 0.0, 0.0), 0.07),
    ((-0.35, 0.0, 0.0), (0.0, 0.0, 0.0), 0.06),
]
SEED_LIMIT_DEG = [180.0, 135.0, 150.0]
SEED_EFFORT = [40.0, 40.0, 20.0]
SEED_VOLUME = [7.854e-4, 1.5394e-3, 9.896e-4]  # as docs/seed-arm.md rounds them
SEED_COB = [(0.0, -0.05, 0.0), (-0.20, 0.0, 0.0), (-0.175, 0.0, 0.0)]


def test_seed_structure(seed):
    assert seed.name == "seed"
    assert seed.dof == 3
    assert [lk.name for lk in seed.links] == ["turret", "upper_arm", "forearm"]
    assert [j.name for j in seed.joints] == ["joint1", "joint2", "joint3"]
    assert all(j.type == "revolute" and j.convention == "dh" for j in seed.joints)
    assert seed.payload is None
    assert seed.n_segments == 3
    assert seed.total_mass == pytest.approx(5.2)
    np.testing.assert_array_equal(seed.base, np.eye(4))
    np.testing.assert_allclose(seed.tool, Ry(math.pi / 2), atol=1e-15)


@pytest.mark.parametrize("i", range(3))
def test_seed_dh_parameters(seed, i):
    d, a, alpha, theta = SEED_DH[i]
    params = seed.joints[i].params
    assert set(params) == {"d", "a", "alpha", "theta"}
    assert params == pytest.approx({"d": d, "a": a, "alpha": alpha, "theta": theta}, abs=1e-15)
    # and the transforms are the standard-DH product Rz(θ+q) Tz(d) Tx(a) Rx(α)
    for q in (0.0, 0.8, -2.1):
        expected = Rz(theta + q) @ Tr(z=d) @ Tr(x=a) @ Rx(alpha)
        np.testing.assert_allclose(joint_T(seed.joints[i], q), expected, atol=1e-14)


def test_seed_forward_chain_at_zero(seed):
    T = np.eye(4)
    for j in seed.joints:
        T = T @ joint_T(j, 0.0)
    # frame 3 sits at L1 + L2 along x0, L0 up; its z-axis is -y0 (alpha1 = +90°)
    np.testing.assert_allclose(T[:3, 3], [0.75, 0.0, 0.10], atol=1e-14)
    np.testing.assert_allclose(T[:3, 2], [0.0, -1.0, 0.0], atol=1e-14)


@pytest.mark.parametrize("i", range(3))
def test_seed_rigid_body_data(seed, i):
    lk = seed.links[i]
    assert lk.mass == SEED_MASS[i]
    np.testing.assert_array_equal(lk.com, SEED_COM[i])
    np.testing.assert_array_equal(lk.inertia, np.diag(SEED_INERTIA[i]))
    # the documented values are a uniform solid cylinder, axis along the segment (to 8 digits)
    start, end, D = SEED_SEGMENTS[i]
    L, r = float(np.linalg.norm(np.subtract(end, start))), D / 2
    axial, transverse = 0.5 * lk.mass * r**2, lk.mass * (3 * r**2 + L**2) / 12
    axis = int(np.argmax(np.abs(np.subtract(end, start))))
    expected = np.full(3, transverse)
    expected[axis] = axial
    np.testing.assert_allclose(np.diag(lk.inertia), expected, rtol=2e-6)


@pytest.mark.parametrize("i", range(3))
def test_seed_hydro_data(seed, i):
    lk = seed.links[i]
    assert len(lk.segments) == 1
    s = lk.segments[0]
    start, end, D = SEED_SEGMENTS[i]
    np.testing.assert_array_equal(s.start, start)
    np.testing.assert_array_equal(s.end, end)
    assert s.diameter == D
    assert (s.ca, s.ca_axial) == (1.0, 0.0)
    assert s.drag.kind == "white"
    assert s.method == "strip"
    assert s.points is None
    assert not s.finite_length
    assert s.skin_friction == 0.0
    assert lk.buoyancy_volume is None and lk.buoyancy_center is None
    assert lk.volume == pytest.approx(SEED_VOLUME[i], abs=5e-8)
    assert seed.packed.volume[i] == pytest.approx(SEED_VOLUME[i], abs=5e-8)
    np.testing.assert_allclose(lk.center_of_buoyancy, SEED_COB[i], atol=1e-15)
    np.testing.assert_allclose(seed.packed.cob[i], SEED_COB[i], atol=1e-15)


def test_seed_forearm_is_not_neutrally_centred(seed):
    # link 3's centre of buoyancy is 25 mm beyond its CoM (docs/seed-arm.md)
    assert seed.packed.cob[2][0] == pytest.approx(-0.175, abs=1e-15)
    assert seed.packed.com[2][0] == pytest.approx(-0.15, abs=1e-15)


@pytest.mark.parametrize("i", range(3))
def test_seed_joint_limits_friction(seed, i):
    j = seed.joints[i]
    lim = math.radians(SEED_LIMIT_DEG[i])
    assert j.lower == pytest.approx(-lim, abs=1e-15)
    assert j.upper == pytest.approx(lim, abs=1e-15)
    assert j.velocity_limit == 2.0
    assert j.effort_limit == SEED_EFFORT[i]
    assert (j.viscous, j.coulomb, j.epsilon) == (0.05, 0.1, 0.01)
    assert j.rotor_inertia == 0.0 and j.armature == 0.0
    p = seed.packed
    assert (p.q_lower[i], p.q_upper[i]) == (j.lower, j.upper)
    assert (p.qd_max[i], p.tau_max[i]) == (2.0, SEED_EFFORT[i])
    assert (p.viscous[i], p.coulomb[i], p.epsilon[i], p.armature[i]) == (0.05, 0.1, 0.01, 0.0)


def test_example_file_equals_builtin(seed, repo_root):
    from_file = load_model("examples/models/seed.toml")
    assert from_file == seed
    assert from_file.source == "examples/models/seed.toml"
    assert seed.source == "seed"
    assert load_model(repo_root / "examples" / "models" / "seed.toml") == seed
    assert load_model(seed) is seed


def test_model_equality_sees_a_change(seed, tmp_path):
    text = (REPO_ROOT / "examples" / "models" / "seed.toml").read_text()
    changed = text.replace("mass = 1.4", "mass = 1.5")
    assert changed != text
    assert load_text(tmp_path, changed) != seed


def test_packed_shapes_and_dtypes(seed):
    p = seed.packed
    n, m = 3, 3
    assert p.n == n
    shapes = {
        "joint_type": (n,),
        "A": (n, 4, 4),
        "B": (n, 4, 4),
        "T_base": (4, 4),
        "T_tool": (4, 4),
        "parent": (n,),
        "q_lower": (n,),
        "q_upper": (n,),
        "qd_max": (n,),
        "tau_max": (n,),
        "viscous": (n,),
        "coulomb": (n,),
        "epsilon": (n,),
        "armature": (n,),
        "mass": (n,),
        "com": (n, 3),
        "inertia_com": (n, 3, 3),
        "I_spatial": (n, 6, 6),
        "volume": (n,),
        "cob": (n, 3),
        "seg_link": (m,),
        "seg_start": (m, 3),
        "seg_end": (m, 3),
        "seg_diameter": (m,),
        "seg_ca": (m,),
        "seg_ca_axial": (m,),
        "seg_skin": (m,),
        "seg_drag_kind": (m,),
        "seg_cd": (m,),
        "seg_lumped": (m,),
        "seg_points": (m,),
        "seg_finite": (m,),
        "seg_table": (m, 2),
        "table_re": (0,),
        "table_cd": (0,),
    }
    arrays = {f.name for f in dataclasses.fields(PackedModel)} - {"n"}
    assert set(shapes) == arrays
    for name, shape in shapes.items():
        assert getattr(p, name).shape == shape, name
    assert p.joint_type.dtype == np.int64 and list(p.joint_type) == [0, 0, 0]
    assert p.parent.dtype == np.int64 and list(p.parent) == [-1, 0, 1]  # a chain
    assert p.seg_link.dtype == np.int64 and list(p.seg_link) == [0, 1, 2]
    assert p.seg_lumped.dtype == np.bool_ and p.seg_finite.dtype == np.bool_
    assert list(p.seg_drag_kind) == [DRAG_KINDS.index("white")] * 3
    assert list(p.seg_points) == [0, 0, 0]
    np.testing.assert_array_equal(p.mass, SEED_MASS)
    np.testing.assert_array_equal(p.seg_diameter, [0.10, 0.07, 0.06])
    for i, j in enumerate(seed.joints):
        np.testing.assert_array_equal(p.A[i], j.A)
        np.testing.assert_array_equal(p.B[i], j.B)
    assert seed.packed is p  # built once


def test_packed_arrays_are_read_only(seed):
    p = seed.packed
    for f in dataclasses.fields(PackedModel):
        a = getattr(p, f.name)
        if f.name == "n":
            continue
        assert isinstance(a, np.ndarray), f.name
        assert not a.flags.writeable, f.name
        assert a.flags.c_contiguous, f.name
        with pytest.raises(ValueError):
            a.reshape(-1)[:1] = 0
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.mass = np.zeros(3)  # type: ignore[misc]


@pytest.mark.parametrize("i", range(3))
def test_spatial_inertia_blocks(seed, i):
    p = seed.packed
    I6 = p.I_spatial[i]
    m, c, Ic = p.mass[i], p.com[i], p.inertia_com[i]
    np.testing.assert_array_equal(I6, I6.T)
    eig = np.linalg.eigvalsh(I6)
    assert eig.min() > 0.0
    np.linalg.cholesky(I6)  # positive definite
    np.testing.assert_allclose(I6[3:, 3:], m * np.eye(3), atol=1e-15)
    np.testing.assert_allclose(I6[:3, 3:], m * skew3(c), atol=1e-15)
    np.testing.assert_allclose(I6[3:, :3], m * skew3(c).T, atol=1e-15)
    np.testing.assert_allclose(I6[:3, :3], Ic + m * skew3(c) @ skew3(c).T, atol=1e-15)
    # the rotational block is the inertia about the link origin (parallel-axis theorem)
    np.testing.assert_allclose(
        I6[:3, :3], Ic + m * (np.dot(c, c) * np.eye(3) - np.outer(c, c)), atol=1e-15
    )


# ---------------------------------------------------------------------------------------------
# bad input: one problem per case, naming file, link and key
# ---------------------------------------------------------------------------------------------

# (id, link keyword arguments, fragments the problem line must contain)
BAD_LINKS = [
    ("missing-mass", {"mass": OMIT}, ["mass", "missing"]),
    ("missing-joint", {"joint_keys": OMIT}, ["joint", "missing"]),
    ("mass-wrong-type", {"mass": "heavy"}, ["mass"]),
    ("com-wrong-type", {"com": [0.0, "x", 0.0]}, ["com"]),
    ("com-wrong-length", {"com": [0.0, 0.0]}, ["com"]),
    ("unknown-key-typo", {"mas": 1.0}, ["mas", "unknown key"]),
    ("negative-mass", {"mass": -1.0}, ["mass", "greater than or equal to 0"]),
    (
        "inertia-not-positive-definite",
        {"inertia": {"ixx": 1.0, "iyy": 1.0, "izz": 1.0, "ixy": 2.0}},
        ["inertia", "not positive definite"],
    ),
    (
        "inertia-negative-moment",
        {"inertia": {"ixx": -0.1, "iyy": 1.0, "izz": 1.0}},
        ["inertia", "not positive definite"],
    ),
    (
        "inertia-triangle-inequality",
        {"inertia": {"ixx": 1.0, "iyy": 1.0, "izz": 3.0}},
        ["inertia", "triangle inequality"],
    ),
    ("inertia-missing-izz", {"inertia": {"ixx": 1.0, "iyy": 1.0}}, ["inertia.izz", "missing"]),
    ("inertia-unknown-key", {"inertia": {"ixx": 1, "iyy": 1, "izz": 1, "ixw": 0}}, ["ixw"]),
    ("inf-mass", {"mass": math.inf}, ["mass", "finite"]),
    ("nan-mass", {"mass": math.nan}, ["mass", "finite"]),
    ("nan-com", {"com": [0.0, math.nan, 0.0]}, ["com", "finite"]),
    ("inf-inertia", {"inertia": {"ixx": math.inf, "iyy": 1.0, "izz": 1.0}}, ["ixx", "finite"]),
    (
        "zero-length-segment",
        {"segments": [segment(start=[0.1, 0.2, 0.3], end=[0.1, 0.2, 0.3])]},
        ["segments[0]", "zero length"],
    ),
    ("zero-diameter", {"segments": [segment(diameter=0.0)]}, ["diameter", "greater than 0"]),
    ("negative-diameter", {"segments": [segment(diameter=-0.05)]}, ["diameter"]),
    ("inf-diameter", {"segments": [segment(diameter=math.inf)]}, ["diameter", "finite"]),
    ("nan-segment-end", {"segments": [segment(end=[math.nan, 0.0, 0.0])]}, ["end", "finite"]),
    ("negative-ca", {"segments": [segment(ca=-1.0)]}, ["ca"]),
    (
        "too-many-quadrature-points",
        {"segments": [segment(points=MAX_QUADRATURE_POINTS + 1)]},
        ["points", str(MAX_QUADRATURE_POINTS)],
    ),
    ("zero-quadrature-points", {"segments": [segment(points=0)]}, ["points"]),
    ("unknown-segment-method", {"segments": [segment(method="panel")]}, ["method"]),
    (
        "too-many-segments-in-a-link",
        {"segments": [segment()] * (MAX_SEGMENTS + 1)},
        ["segments", str(MAX_SEGMENTS)],
    ),
    (
        "constant-drag-without-cd",
        {"segments": [segment(drag={"model": "constant"})]},
        ["drag", "cd"],
    ),
    (
        "constant-drag-negative-cd",
        {"segments": [segment(drag={"model": "constant", "cd": -1.0})]},
        ["drag", "cd"],
    ),
    (
        "drag-table-decreasing-reynolds",
        {"segments": [segment(drag={"model": "table", "reynolds": [1e5, 1e4], "cd": [1, 1]})]},
        ["drag", "increasing"],
    ),
    (
        "drag-table-length-mismatch",
        {"segments": [segment(drag={"model": "table", "reynolds": [1e3, 1e4], "cd": [1.0]})]},
        ["drag", "equal lengths"],
    ),
    ("unknown-drag-model", {"segments": [segment(drag="stokes")]}, ["drag"]),
    (
        "white-drag-with-cd",
        {"segments": [segment(drag={"model": "white", "cd": 1.0})]},
        ["drag", "takes no"],
    ),
    (
        "buoyancy-center-without-volume",
        {"hydro": {"buoyancy_center": [0.0, 0.0, 0.0]}},
        ["hydro", "buoyancy_volume"],
    ),
    ("hydro-unknown-key", {"hydro": {"volume": 1e-3}}, ["hydro.volume", "unknown key"]),
    (
        "alpha-and-alpha-deg",
        {"joint_keys": joint(dh={"a": 0.2, "alpha": 0.0, "alpha_deg": 0.0})},
        ["joint.dh", "alpha_deg", "not both"],
    ),
    ("dh-without-alpha", {"joint_keys": joint(dh={"a": 0.2})}, ["joint.dh", "alpha"]),
    (
        "theta-and-theta-deg",
        {"joint_keys": joint(dh={"alpha": 0.0, "theta": 0.1, "theta_deg": 5.0})},
        ["joint.dh", "theta_deg"],
    ),
    ("no-placement", {"joint_keys": {"type": "revolute"}}, ["joint", "exactly one placement"]),
    (
        "two-placements",
        {"joint_keys": joint(origin={"xyz": [0.0, 0.0, 0.1]})},
        ["joint", "exactly one placement"],
    ),
    (
        "axis-without-origin",
        {"joint_keys": joint(axis=[0.0, 1.0, 0.0])},
        ["joint", "axis", "origin"],
    ),
    (
        "zero-axis",
        {"joint_keys": {"origin": {"xyz": [0, 0, 0]}, "axis": [0.0, 0.0, 0.0]}},
        ["joint", "axis", "non-zero"],
    ),
    (
        "rpy-and-rpy-deg",
        {"joint_keys": {"origin": {"rpy": [0, 0, 0], "rpy_deg": [0, 0, 0]}}},
        ["joint.origin", "rpy_deg"],
    ),
    ("unknown-joint-type", {"joint_keys": joint(type="spherical")}, ["joint.type"]),
    ("joint-unknown-key", {"joint_keys": joint(damping=0.1)}, ["joint.damping", "unknown key"]),
    (
        "lower-equals-upper",
        {"joint_keys": joint(limits={"lower": 0.5, "upper": 0.5})},
        ["joint.limits", "below upper"],
    ),
    (
        "lower-above-upper-deg",
        {"joint_keys": joint(limits={"lower_deg": 10.0, "upper_deg": -10.0})},
        ["joint.limits", "below upper"],
    ),
    (
        "lower-and-lower-deg",
        {"joint_keys": joint(limits={"lower": -1.0, "lower_deg": -50.0})},
        ["joint.limits", "lower_deg"],
    ),
    (
        "prismatic-limits-in-degrees",
        {"joint_keys": joint(type="prismatic", limits={"lower_deg": -1.0})},
        ["joint", "prismatic", "in m"],
    ),
    (
        "inf-upper-limit",
        {"joint_keys": joint(limits={"upper": math.inf})},
        ["joint.limits.upper", "finite"],
    ),
    (
        "nan-alpha",
        {"joint_keys": joint(dh={"a": 0.2, "alpha": math.nan})},
        ["joint.dh.alpha", "finite"],
    ),
    (
        "zero-velocity-limit",
        {"joint_keys": joint(limits={"velocity": 0.0})},
        ["joint.limits.velocity"],
    ),
    (
        "negative-friction",
        {"joint_keys": joint(friction={"viscous": -0.1})},
        ["joint.friction.viscous"],
    ),
    ("zero-epsilon", {"joint_keys": joint(friction={"epsilon": 0.0})}, ["friction.epsilon"]),
    ("zero-gear-ratio", {"joint_keys": joint(motor={"gear_ratio": 0.0})}, ["motor.gear_ratio"]),
]


def _bad_link_text(kwargs: dict) -> str:
    kwargs = dict(kwargs)
    joint_keys = kwargs.pop("joint_keys", None)
    if joint_keys is OMIT:
        text = link("elbow", **kwargs)
        return model_text(link("shoulder"), text.split("[links.joint]")[0])
    return model_text(link("shoulder"), link("elbow", joint_keys=joint_keys, **kwargs))


@pytest.mark.parametrize(
    ("kwargs", "fragments"),
    [pytest.param(kw, fr, id=name) for name, kw, fr in BAD_LINKS],
)
def test_bad_link_is_reported_with_file_link_and_key(tmp_path, kwargs, fragments):
    path = write(tmp_path, _bad_link_text(kwargs))
    err = model_error(path)
    assert err.source == str(path)
    # the problem sits on the second link, which it names by index and by name
    line = problem_with(err, "links[1] ('elbow')", *fragments)
    assert f"{path}: {line}" in str(err)
    assert not any("shoulder" in p for p in err.problems)


def test_bad_link_messages_are_meaningful(tmp_path):
    err = model_error(write(tmp_path, _bad_link_text({"mass": -2.5})))
    assert err.problems == [
        "links[1] ('elbow').mass: Input should be greater than or equal to 0 (got -2.5)"
    ]
    err = model_error(write(tmp_path, _bad_link_text({"mas": 1.0}), "typo.toml"))
    assert err.problems == [
        "links[1] ('elbow').mas: unknown key (not part of the model format; see "
        "docs/model-format.md)"
    ]


@pytest.mark.parametrize(
    ("drag", "fragment"),
    [
        ({"model": "constant"}, "needs 'cd'"),
        ({"model": "constant", "cd": math.inf}, "finite"),
        ({"model": "table", "reynolds": [1e5, 1e4], "cd": [1.0, 1.0]}, "increasing"),
        ("whte", "white"),
    ],
    ids=["constant-without-cd", "constant-inf-cd", "decreasing-table", "unknown-name"],
)
def test_one_drag_problem_is_one_clear_line(tmp_path, drag, fragment):
    # The drag key is a union (a table of keys, or a name): a problem with it must read as
    # one problem with the drag key, not as one line per union member with pydantic's
    # member names ("float", "list[float]", "DragSpec") in the key path.
    path = write(tmp_path, _bad_link_text({"segments": [segment(drag=drag)]}))
    err = model_error(path)
    assert len(err.problems) == 1, err.problems
    line = err.problems[0]
    assert line.startswith("links[1] ('elbow').hydro.segments[0].drag")
    assert fragment in line
    for member_name in (".float", "list[float]", "DragSpec", "literal"):
        assert member_name not in line


@pytest.mark.parametrize(
    "value", [True, "2.0", Raw("2024-01-01")], ids=["boolean", "string", "date"]
)
def test_mass_of_the_wrong_toml_type_is_an_error(tmp_path, value):
    # TOML has typed values; a boolean or a string where a number belongs is a mistake that
    # must not be coerced silently (true would become 1 kg)
    path = write(tmp_path, _bad_link_text({"mass": value}))
    err = model_error(path)
    problem_with(err, "links[1] ('elbow').mass")


def test_integer_where_a_float_belongs_is_fine(tmp_path):
    m = load_text(tmp_path, model_text(link("a", mass=2, com=[0, 0, 0])))
    assert m.links[0].mass == 2.0 and isinstance(m.links[0].mass, float)


def test_duplicate_link_names(tmp_path):
    path = write(tmp_path, model_text(link("wrist"), link("elbow"), link("wrist")))
    err = model_error(path)
    line = problem_with(err, "links", "unique", "wrist")
    assert "elbow" not in line


def test_duplicate_joint_names(tmp_path):
    j = joint(name="j")
    path = write(tmp_path, model_text(link("a", joint_keys=j), link("b", joint_keys=j)))
    problem_with(model_error(path), "joint names must be unique", "j")


def test_no_links(tmp_path):
    problem_with(model_error(write(tmp_path, 'name = "empty"\n')), "links", "missing")
    problem_with(model_error(write(tmp_path, "links = []\n", "e2.toml")), "links")


def test_top_level_unknown_key(tmp_path):
    path = write(tmp_path, model_text(link("a"), header={"name": "x", "gravity": 9.81}))
    problem_with(model_error(path), "gravity", "unknown key")


def test_tool_rpy_nan(tmp_path):
    text = model_text(link("a")) + "[tool]\nrpy = [0.0, nan, 0.0]\n"
    problem_with(model_error(write(tmp_path, text)), "tool.rpy[1]", "finite")


def test_more_than_max_joints(tmp_path):
    links = [link(f"l{i}") for i in range(MAX_JOINTS + 1)]
    err = model_error(write(tmp_path, model_text(*links)))
    line = problem_with(err, "links", str(MAX_JOINTS))
    assert len(line) < 200  # names the limit, does not echo a thousand links
    assert len(err.problems) == 1


def test_max_joints_is_allowed(tmp_path):
    links = [link(f"l{i}") for i in range(MAX_JOINTS)]
    assert load_text(tmp_path, model_text(*links)).dof == MAX_JOINTS


def test_more_than_max_segments_in_total(tmp_path):
    half = MAX_SEGMENTS // 2 + 1
    text = model_text(
        link("a", segments=[segment()] * half), link("b", segments=[segment()] * half)
    )
    problem_with(model_error(write(tmp_path, text)), "segments", str(MAX_SEGMENTS))


def test_max_segments_in_total_counts_the_payload(tmp_path):
    # Model.n_segments counts the payload's segments, so the bound must count them too
    half = MAX_SEGMENTS // 2 + 1
    payload = link("load", table="payload", segments=[segment()] * half)
    text = model_text(link("a", segments=[segment()] * half), payload=payload)
    problem_with(model_error(write(tmp_path, text)), "segments", str(MAX_SEGMENTS))


def test_max_segments_is_allowed(tmp_path):
    half = MAX_SEGMENTS // 2
    text = model_text(
        link("a", segments=[segment()] * half), link("b", segments=[segment()] * half)
    )
    m = load_text(tmp_path, text)
    assert m.n_segments == MAX_SEGMENTS
    assert m.packed.seg_start.shape == (MAX_SEGMENTS, 3)


def test_missing_drag_table_file(tmp_path):
    path = write(tmp_path, model_text(link("a"), link("b", segments=[segment(drag=table_file())])))
    err = model_error(path)
    line = problem_with(err, "links[1] ('b').hydro.segments[0].drag", "cd.csv")
    assert str(tmp_path / "cd.csv") in line


def table_file(name: str = "cd.csv") -> dict:
    return {"model": "table", "file": name}


@pytest.mark.parametrize(
    ("csv", "fragment"),
    [
        ("reynolds,cd\n1e4,1.2\n1e3,1.1\n", "increasing"),
        ("reynolds,cd\n1e4,1.2\n", "at least 2 rows"),
        ("1e3,1.0\n2e3,abc\n", "line 2"),
        ("1e3,1.0\n2e3,-1.0\n", ">= 0"),
    ],
    ids=["decreasing", "one-row", "bad-cell", "negative-cd"],
)
def test_bad_drag_table_file(tmp_path, csv, fragment):
    (tmp_path / "cd.csv").write_text(csv)
    path = write(tmp_path, model_text(link("a", segments=[segment(drag=table_file())])))
    problem_with(model_error(path), "links[0] ('a').hydro.segments[0].drag", "cd.csv", fragment)


def test_several_problems_are_all_reported(tmp_path):
    text = model_text(
        link("base_link", mass=OMIT),
        link("upper", inertia={"ixx": 1.0, "iyy": 1.0, "izz": 3.0}),
        link("fore", segments=[segment(diameter=-1.0)], joint_keys=joint(axis=[0, 0, 1])),
        link("hand", mas=1.0),
        header={"name": "broken", "colour": "red"},
    )
    path = write(tmp_path, text)
    err = model_error(path)
    problem_with(err, "links[0] ('base_link').mass", "missing")
    problem_with(err, "links[1] ('upper').inertia", "triangle")
    problem_with(err, "links[2] ('fore').hydro.segments[0].diameter")
    problem_with(err, "links[2] ('fore').joint", "axis")
    problem_with(err, "links[3] ('hand').mas", "unknown key")
    problem_with(err, "colour", "unknown key")
    assert len(err.problems) == 6, err.problems
    assert len(str(err).splitlines()) == 6


def test_several_drag_file_problems_are_all_reported(tmp_path):
    text = model_text(
        link("a", segments=[segment(drag=table_file("one.csv"))]),
        link("b", segments=[segment(), segment(drag=table_file("two.csv"))]),
        payload=link("load", table="payload", segments=[segment(drag=table_file("three.csv"))]),
    )
    err = model_error(write(tmp_path, text))
    assert len(err.problems) == 3, err.problems
    problem_with(err, "links[0] ('a').hydro.segments[0].drag", "one.csv")
    problem_with(err, "links[1] ('b').hydro.segments[1].drag", "two.csv")
    problem_with(err, "payload.hydro.segments[0].drag", "three.csv")


# --- file-level problems ---------------------------------------------------------------------


def test_toml_syntax_error(tmp_path):
    path = write(tmp_path, model_text(link("a")) + "[[links]\nname = 'b'\n")
    line = problem_with(model_error(path), "TOML syntax error", "line")
    assert "Expected" in line


def test_not_utf8(tmp_path):
    path = write(tmp_path, model_text(link("a")).encode() + b'description = "\xff\xfe"\n')
    problem_with(model_error(path), "not UTF-8")


def test_file_over_size_limit(tmp_path, monkeypatch):
    path = write(tmp_path, model_text(link("a")))
    assert load_model(path).dof == 1
    monkeypatch.setattr(loader_module, "MAX_FILE_BYTES", 64)
    problem_with(model_error(path), "bytes", "limit is 64")


def test_missing_file(tmp_path):
    path = tmp_path / "nowhere" / "arm.toml"
    problem_with(model_error(path), "no such file")


def test_directory_is_not_a_model(tmp_path):
    d = tmp_path / "models.toml"
    d.mkdir()
    problem_with(model_error(d), "not a file")


def test_unknown_builtin_name():
    err = model_error("seeed")
    assert err.source == "seeed"
    problem_with(err, "not a built-in model", "seed")


def test_parse_error_from_a_dict_has_no_source():
    with pytest.raises(ModelError) as info:
        build_model({"links": [{"name": "a", "mass": -1.0, "joint": joint()}]})
    assert info.value.source is None
    assert str(info.value).startswith("links[0] ('a').mass")


# ---------------------------------------------------------------------------------------------
# features
# ---------------------------------------------------------------------------------------------


def test_modified_dh_joint(tmp_path):
    d, a, alpha, theta = 0.12, 0.3, 0.7, -0.4
    m = load_text(
        tmp_path,
        model_text(link("a", joint_keys={"mdh": {"d": d, "a": a, "alpha": alpha, "theta": theta}})),
    )
    j = m.joints[0]
    assert j.convention == "mdh"
    assert j.params == {"d": d, "a": a, "alpha": alpha, "theta": theta}
    np.testing.assert_array_equal(j.B, np.eye(4))
    for q in (0.0, 1.1, -2.5):
        craig = Rx(alpha) @ Tr(x=a) @ Rz(theta + q) @ Tr(z=d)
        np.testing.assert_allclose(joint_T(j, q), craig, atol=1e-14)


def test_modified_dh_prismatic_joint(tmp_path):
    d, a, alpha, theta = 0.05, 0.3, 0.7, 0.2
    jk = {"type": "prismatic", "mdh": {"d": d, "a": a, "alpha": alpha, "theta": theta}}
    j = load_text(tmp_path, model_text(link("a", joint_keys=jk))).joints[0]
    for q in (0.0, 0.25, -0.1):
        craig = Rx(alpha) @ Tr(x=a) @ Rz(theta) @ Tr(z=d + q)
        np.testing.assert_allclose(joint_T(j, q), craig, atol=1e-14)


def test_standard_dh_prismatic_joint(tmp_path):
    d, a, alpha, theta = 0.05, 0.3, -0.6, 0.9
    jk = {
        "type": "prismatic",
        "dh": {"d": d, "a": a, "alpha": alpha, "theta": theta},
        "limits": {"lower": 0.0, "upper": 0.5, "velocity": 0.2, "effort": 100.0},
    }
    m = load_text(tmp_path, model_text(link("slide", joint_keys=jk)))
    j = m.joints[0]
    assert j.type == "prismatic" and j.convention == "dh"
    assert (j.lower, j.upper, j.velocity_limit, j.effort_limit) == (0.0, 0.5, 0.2, 100.0)
    assert m.packed.joint_type[0] == 1
    for q in (0.0, 0.3, -0.2):
        expected = Rz(theta) @ Tr(z=d + q) @ Tr(x=a) @ Rx(alpha)
        np.testing.assert_allclose(joint_T(j, q), expected, atol=1e-14)


def test_origin_axis_revolute_joint(tmp_path):
    xyz, rpy, axis = [0.1, -0.2, 0.3], [0.3, -0.5, 1.2], [1.0, 2.0, -2.0]
    jk = {"origin": {"xyz": xyz, "rpy": rpy}, "axis": axis}
    j = load_text(tmp_path, model_text(link("a", joint_keys=jk))).joints[0]
    assert j.convention == "origin"
    assert j.params["xyz"] == tuple(xyz)
    assert j.params["rpy"] == tuple(rpy)
    np.testing.assert_allclose(j.params["axis"], np.array(axis) / 3.0, atol=1e-15)
    # URDF: child = origin · rotation about the axis; origin rpy is Rz(yaw) Ry(pitch) Rx(roll)
    origin = Tr(*xyz) @ Rz(rpy[2]) @ Ry(rpy[1]) @ Rx(rpy[0])
    for q in (0.0, 0.9, -2.0):
        np.testing.assert_allclose(joint_T(j, q), origin @ rot_about(axis, q), atol=1e-14)


@pytest.mark.parametrize("axis", [[0, 0, 1], [0, 0, -1], [1, 0, 0], [0, -1, 0]])
def test_origin_axis_along_coordinate_axes(tmp_path, axis):
    jk = {"origin": {"xyz": [0.0, 0.0, 0.2]}, "axis": axis}
    j = load_text(tmp_path, model_text(link("a", joint_keys=jk))).joints[0]
    for q in (0.0, 0.4, 3.0):
        np.testing.assert_allclose(joint_T(j, q), Tr(z=0.2) @ rot_about(axis, q), atol=1e-14)


def test_origin_default_axis_is_z(tmp_path):
    j = load_text(tmp_path, model_text(link("a", joint_keys={"origin": {}}))).joints[0]
    assert j.params == {"xyz": (0.0, 0.0, 0.0), "rpy": (0.0, 0.0, 0.0), "axis": (0.0, 0.0, 1.0)}
    np.testing.assert_allclose(joint_T(j, 0.5), Rz(0.5), atol=1e-15)


def test_origin_axis_prismatic_joint(tmp_path):
    xyz, rpy, axis = [0.0, 0.1, 0.0], [0.0, 0.0, math.pi / 2], [1.0, 0.0, 0.0]
    jk = {"type": "prismatic", "origin": {"xyz": xyz, "rpy": rpy}, "axis": axis}
    j = load_text(tmp_path, model_text(link("a", joint_keys=jk))).joints[0]
    origin = Tr(*xyz) @ Rz(rpy[2])
    for q in (0.0, 0.3):
        np.testing.assert_allclose(joint_T(j, q), origin @ Tr(x=q), atol=1e-14)
    # moving along the joint's x-axis, which the yaw turns onto the parent's y-axis
    np.testing.assert_allclose(joint_T(j, 0.3)[:3, 3], [0.0, 0.4, 0.0], atol=1e-14)


def test_joint_defaults(tmp_path):
    m = load_text(tmp_path, model_text(link("a"), link("b")))
    j = m.joints[1]
    assert j.name == "joint2"
    assert j.type == "revolute"
    assert (j.lower, j.upper) == (-math.inf, math.inf)
    assert (j.velocity_limit, j.effort_limit) == (math.inf, math.inf)
    assert (j.viscous, j.coulomb, j.epsilon) == (0.0, 0.0, 0.01)
    assert (j.rotor_inertia, j.gear_ratio, j.armature) == (0.0, 1.0, 0.0)
    assert m.links[0].segments == ()
    assert m.packed.seg_start.shape == (0, 3)
    np.testing.assert_array_equal(m.base, np.eye(4))
    np.testing.assert_array_equal(m.tool, np.eye(4))


def test_motor_armature(tmp_path):
    jk = joint(motor={"rotor_inertia": 2e-5, "gear_ratio": 100.0})
    m = load_text(tmp_path, model_text(link("a", joint_keys=jk)))
    assert m.joints[0].armature == pytest.approx(0.2)
    assert m.packed.armature[0] == pytest.approx(0.2)


def _angles_model(deg: bool) -> str:
    def ang(key, value):
        return {f"{key}_deg": value} if deg else {key: float(np.deg2rad(value))}

    def angs(key, values):
        return {f"{key}_deg": values} if deg else {key: [float(np.deg2rad(v)) for v in values]}

    j1 = {
        "dh": {"d": 0.1, "a": 0.0, **ang("alpha", 90.0), **ang("theta", -30.0)},
        "limits": {**ang("lower", -170.0), **ang("upper", 45.0)},
    }
    j2 = {"mdh": {"a": 0.4, **ang("alpha", -90.0), **ang("theta", 12.5)}}
    j3 = {"origin": {"xyz": [0.3, 0.0, 0.0], **angs("rpy", [10.0, -20.0, 33.0])}, "axis": [0, 1, 0]}
    text = model_text(link("a", joint_keys=j1), link("b", joint_keys=j2), link("c", joint_keys=j3))
    text += "[base]\nxyz = [0.0, 0.0, -1.0]\n" + keys(angs("rpy", [180.0, 0.0, 0.0]))
    text += "[tool]\n" + keys(angs("rpy", [0.0, 90.0, 0.0]))
    return text


def test_degrees_and_radians_give_the_same_model(tmp_path):
    m_deg = load_text(tmp_path, _angles_model(deg=True), "deg.toml")
    m_rad = load_text(tmp_path, _angles_model(deg=False), "rad.toml")
    assert m_deg == m_rad
    j = m_deg.joints[0]
    assert j.params["alpha"] == math.pi / 2
    assert j.params["theta"] == pytest.approx(-math.pi / 6, abs=1e-15)
    assert (j.lower, j.upper) == pytest.approx((math.radians(-170), math.radians(45)), abs=1e-15)
    # and the comparison is not vacuous
    other = load_text(tmp_path, _angles_model(deg=True).replace("33.0", "34.0"), "other.toml")
    assert other != m_deg


@settings(max_examples=40, deadline=None)
@given(st.floats(-720.0, 720.0, allow_nan=False))
def test_alpha_deg_equals_alpha_in_rad(angle_deg):
    def model(dh):
        return build_model(tomllib.loads(model_text(link("a", joint_keys={"dh": dh}))))

    m_deg = model({"a": 0.2, "alpha_deg": angle_deg})
    m_rad = model({"a": 0.2, "alpha": float(np.deg2rad(angle_deg))})
    assert m_deg == m_rad
    assert m_deg.joints[0].params["alpha"] == pytest.approx(math.radians(angle_deg), rel=1e-15)


def test_drag_table_file_relative_to_model_folder(tmp_path, monkeypatch):
    folder = tmp_path / "models"
    folder.mkdir()
    (folder / "cd.csv").write_text(
        "# measured on our own tube\nreynolds,cd\n1e3, 1.0\n1e4,1.2 # a comment\n\n1e5,1.15\n"
    )
    path = write(folder, model_text(link("a", segments=[segment(drag=table_file())])))
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the file is found beside the model, not in the cwd
    m = load_model(path)
    drag = m.links[0].segments[0].drag
    assert drag.kind == "table"
    assert drag.source == "cd.csv"
    np.testing.assert_array_equal(drag.reynolds, [1e3, 1e4, 1e5])
    np.testing.assert_array_equal(drag.cd_table, [1.0, 1.2, 1.15])
    p = m.packed
    assert p.seg_drag_kind[0] == DRAG_KINDS.index("table")
    assert list(p.seg_table[0]) == [0, 3]
    np.testing.assert_array_equal(p.table_re, [1e3, 1e4, 1e5])
    np.testing.assert_array_equal(p.table_cd, [1.0, 1.2, 1.15])


def test_drag_table_file_absolute_path(tmp_path):
    csv = tmp_path / "tables" / "cd.csv"
    csv.parent.mkdir()
    csv.write_text("1e3,1.0\n1e4,0.9\n")
    path = write(tmp_path, model_text(link("a", segments=[segment(drag=table_file(str(csv)))])))
    np.testing.assert_array_equal(load_model(path).links[0].segments[0].drag.cd_table, [1.0, 0.9])


def _csv_rows(path: Path) -> list[tuple[float, float]]:
    rows = []
    for line in path.read_text().splitlines():
        if line.startswith("#") or line.startswith("reynolds") or not line.strip():
            continue
        r, c = line.split(",")
        rows.append((float(r), float(c)))
    return rows


@pytest.mark.parametrize("drag", ["dnv", {"model": "dnv"}], ids=["name", "table"])
def test_dnv_drag_table(tmp_path, drag):
    m = load_text(tmp_path, model_text(link("a", segments=[segment(drag=drag)])))
    dm = m.links[0].segments[0].drag
    assert dm.kind == "table" and dm.source == "dnv"
    rows = _csv_rows(DNV_CSV)
    # the shipped DNV-RP-C205 digitisation (hydro/data/cylinder_cd_dnv.csv) has 22 rows
    assert len(rows) == 22
    assert dm.reynolds.shape == dm.cd_table.shape == (len(rows),)
    np.testing.assert_array_equal(dm.reynolds, [r for r, _ in rows])
    np.testing.assert_array_equal(dm.cd_table, [c for _, c in rows])
    assert np.all(np.diff(dm.reynolds) > 0)
    assert dm.reynolds[0] == pytest.approx(1.02e4) and dm.reynolds[-1] == pytest.approx(4.94e6)
    # the drag crisis: a minimum well below the subcritical plateau, near Re = 6.4e5
    k = int(np.argmin(dm.cd_table))
    assert dm.cd_table[k] < 0.3 and 5e5 < dm.reynolds[k] < 8e5
    assert not dm.reynolds.flags.writeable


def test_inline_constant_and_closed_form_drag_models(tmp_path):
    segs = [
        segment(drag={"model": "table", "reynolds": [1e2, 1e3, 1e4], "cd": [2.0, 1.1, 1.2]}),
        segment(drag={"model": "constant", "cd": 0.8}),
        segment(drag="cheng"),
        segment(drag={"model": "white"}),
        segment(),
    ]
    m = load_text(tmp_path, model_text(link("a", segments=segs)))
    kinds = [s.drag.kind for s in m.links[0].segments]
    assert kinds == ["table", "constant", "cheng", "white", "white"]
    p = m.packed
    assert list(p.seg_drag_kind) == [DRAG_KINDS.index(k) for k in kinds]
    assert p.seg_cd[1] == 0.8
    assert p.seg_table.tolist() == [[0, 3], [3, 3], [3, 3], [3, 3], [3, 3]]
    np.testing.assert_array_equal(p.table_cd, [2.0, 1.1, 1.2])


def test_segment_options(tmp_path):
    s = segment(
        ca=0.9, ca_axial=0.1, method="lumped", points=12, finite_length=True, skin_friction=0.004
    )
    m = load_text(tmp_path, model_text(link("a", segments=[s])))
    seg = m.links[0].segments[0]
    assert (seg.ca, seg.ca_axial, seg.method, seg.points) == (0.9, 0.1, "lumped", 12)
    assert seg.finite_length and seg.skin_friction == 0.004
    p = m.packed
    assert (p.seg_ca[0], p.seg_ca_axial[0], p.seg_points[0], p.seg_skin[0]) == (
        0.9,
        0.1,
        12,
        0.004,
    )
    assert p.seg_lumped[0] and p.seg_finite[0]


def test_buoyancy_override(tmp_path):
    hydro = {"buoyancy_volume": 2e-3, "buoyancy_center": [-0.05, 0.0, 0.01]}
    m = load_text(tmp_path, model_text(link("a", hydro=hydro, segments=[segment()])))
    assert m.links[0].volume == 2e-3
    np.testing.assert_array_equal(m.packed.cob[0], [-0.05, 0.0, 0.01])
    # a volume alone keeps the segments' centroid
    m = load_text(
        tmp_path, model_text(link("a", hydro={"buoyancy_volume": 1e-3}, segments=[segment()]))
    )
    assert m.packed.volume[0] == 1e-3
    np.testing.assert_allclose(m.packed.cob[0], [-0.1, 0.0, 0.0], atol=1e-15)


def test_payload_merges_into_last_link(tmp_path):
    m1, c1, I1 = 1.4, np.array([-0.15, 0.0, 0.0]), np.diag([0.0006, 0.0146, 0.0146])
    m2, c2 = 0.6, np.array([0.05, 0.02, -0.01])
    I2 = np.array([[0.001, 0.0002, 0.0], [0.0002, 0.002, -0.0001], [0.0, -0.0001, 0.0025]])
    inertia2 = {"ixx": 0.001, "iyy": 0.002, "izz": 0.0025, "ixy": 0.0002, "iyz": -0.0001}
    payload = link(
        "jar",
        table="payload",
        mass=m2,
        com=c2,
        inertia=inertia2,
        segments=[segment(start=[0.0, 0.0, 0.0], end=[0.1, 0.0, 0.0], diameter=0.08)],
    )
    text = model_text(
        link("first"),
        link(
            "last",
            mass=m1,
            com=c1,
            inertia={"ixx": 0.0006, "iyy": 0.0146, "izz": 0.0146},
            segments=[segment(start=[-0.3, 0, 0], end=[0, 0, 0], diameter=0.06)],
        ),
        payload=payload,
    )
    m = load_text(tmp_path, text)
    assert m.payload is not None and m.payload.name == "jar"
    np.testing.assert_array_equal(m.payload.inertia, I2)
    assert m.links[1].mass == m1  # the link itself is unchanged
    assert m.total_mass == pytest.approx(1.0 + m1 + m2)
    assert m.n_segments == 2

    # by hand: combined CoM, then each body's inertia shifted to it (parallel-axis theorem)
    M = m1 + m2
    c = (m1 * c1 + m2 * c2) / M
    np.testing.assert_allclose(c, [(1.4 * -0.15 + 0.6 * 0.05) / 2.0, 0.006, -0.003], atol=1e-15)

    def shifted(mass, I, r):
        x, y, z = r
        return I + mass * np.array(
            [
                [y * y + z * z, -x * y, -x * z],
                [-x * y, x * x + z * z, -y * z],
                [-x * z, -y * z, x * x + y * y],
            ]
        )

    I = shifted(m1, I1, c1 - c) + shifted(m2, I2, c2 - c)
    p = m.packed
    assert p.mass[1] == pytest.approx(M)
    assert p.mass[0] == 1.0
    np.testing.assert_allclose(p.com[1], c, atol=1e-15)
    np.testing.assert_allclose(p.inertia_com[1], I, atol=1e-15)
    # one entry worked out on paper: the CoM moves to (-0.09, 0.006, -0.003), so
    # Ixx = 0.0006 + 0.001 + 1.4·(0.006² + 0.003²) + 0.6·(0.014² + 0.007²)
    ixx = 0.0006 + 0.001 + 1.4 * (0.006**2 + 0.003**2) + 0.6 * (0.014**2 + 0.007**2)
    assert p.inertia_com[1][0, 0] == pytest.approx(ixx, rel=1e-12)
    np.testing.assert_allclose(p.I_spatial[1][3:, 3:], M * np.eye(3), atol=1e-15)
    np.testing.assert_allclose(p.I_spatial[1][:3, 3:], M * skew3(c), atol=1e-15)
    # buoyancy and geometry: the payload's cylinder belongs to the last link
    V1, V2 = math.pi * 0.03**2 * 0.3, math.pi * 0.04**2 * 0.1
    assert p.volume[1] == pytest.approx(V1 + V2)
    np.testing.assert_allclose(p.cob[1], [(V1 * -0.15 + V2 * 0.05) / (V1 + V2), 0, 0], atol=1e-15)
    assert list(p.seg_link) == [1, 1]
    assert m.effective_body(1)[0] == pytest.approx(M)


def test_model_is_immutable(seed):
    with pytest.raises(dataclasses.FrozenInstanceError):
        seed.name = "other"  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        seed.links[0].mass = 3.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        seed.joints[0].lower = 0.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        seed.links[0].segments[0].diameter = 1.0  # type: ignore[misc]
    with pytest.raises(AttributeError):
        seed.links.append(seed.links[0])  # type: ignore[attr-defined]
    arrays = [seed.base, seed.tool]
    arrays += [a for lk in seed.links for a in (lk.com, lk.inertia)]
    arrays += [a for j in seed.joints for a in (j.A, j.B)]
    arrays += [a for lk in seed.links for s in lk.segments for a in (s.start, s.end)]
    for a in arrays:
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[0] = 1.0
    assert seed.links[0].mass == 2.0
    assert seed == hydroarm.load_model("seed")


def test_joint_params_cannot_be_changed(seed):
    # params feed display and export and take part in ==: they must be as frozen as A and B
    with pytest.raises((TypeError, AttributeError)):
        seed.joints[0].params["d"] = 5.0
    assert seed.joints[0].params["d"] == 0.10


# ---------------------------------------------------------------------------------------------
# property tests: physical inertias
# ---------------------------------------------------------------------------------------------


def _rotation(quat) -> np.ndarray:
    w, x, y, z = np.asarray(quat) / np.linalg.norm(quat)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


quaternions = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1
)


def _inertia_keys(moments, quat) -> tuple[dict, np.ndarray]:
    R = _rotation(quat)
    I = R @ np.diag(moments) @ R.T
    I = 0.5 * (I + I.T)
    return (
        {
            "ixx": I[0, 0],
            "iyy": I[1, 1],
            "izz": I[2, 2],
            "ixy": I[0, 1],
            "ixz": I[0, 2],
            "iyz": I[1, 2],
        },
        I,
    )


def _load_inertia(inertia: dict):
    return build_model(tomllib.loads(model_text(link("body", inertia=inertia))), "prop.toml")


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(1e-3, 1.0), min_size=3, max_size=3), quaternions)
def test_physical_inertias_always_load(second_moments, quat):
    # principal moments of a real body: Ixx = Syy + Szz etc. with S the second moments >= 0;
    # this is exactly the set that satisfies the triangle inequality
    sx, sy, sz = second_moments
    moments = [sy + sz, sx + sz, sx + sy]
    inertia, I = _inertia_keys(moments, quat)
    m = _load_inertia(inertia)
    np.testing.assert_array_equal(m.links[0].inertia, I)
    np.testing.assert_allclose(np.linalg.eigvalsh(m.links[0].inertia), sorted(moments), rtol=1e-9)
    assert np.linalg.eigvalsh(m.packed.I_spatial[0]).min() > 0.0


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(1e-3, 1.0), min_size=2, max_size=2),
    st.floats(1e-3, 2.0),
    st.permutations([0, 1, 2]),
    quaternions,
)
def test_inertias_breaking_the_triangle_inequality_never_load(ab, excess, order, quat):
    a, b = ab
    moments = np.array([a, b, (a + b) * (1.0 + excess)])[list(order)]
    inertia, _ = _inertia_keys(moments, quat)
    with pytest.raises(ModelError) as info:
        _load_inertia(inertia)
    line = problem_with(info.value, "links[0] ('body').inertia", "triangle inequality")
    assert str(info.value).startswith("prop.toml: " + line)


@settings(max_examples=40, deadline=None)
@given(
    st.lists(st.floats(1e-3, 1.0), min_size=2, max_size=2),
    st.floats(1e-3, 1.0),
    quaternions,
)
def test_inertias_with_a_negative_principal_moment_never_load(ab, neg, quat):
    inertia, _ = _inertia_keys([ab[0], ab[1], -neg], quat)
    with pytest.raises(ModelError) as info:
        _load_inertia(inertia)
    problem_with(info.value, "links[0] ('body').inertia", "not positive definite")
