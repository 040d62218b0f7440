"""Build a Model from a validated ModelSpec (the file schema) or a plain dict."""

from __future__ import annotations

from pathlib import Path
from types import MappingProxyType

import numpy as np
from pydantic import ValidationError

from hydroarm.errors import InputError, ModelError
from hydroarm.model.model import Body, DragModel, Joint, Model, Segment, _frozen
from hydroarm.model.schema import (
    MAX_TABLE_ROWS,
    BodySpec,
    DragSpec,
    JointSpec,
    ModelSpec,
    Placement,
    SegmentSpec,
    check_cd_table,
)
from hydroarm.spatial import (
    align_z_to,
    hrot_x,
    hrot_z,
    trans_x,
    trans_z,
    transform,
    transform_xyz_rpy,
)

_DATA = Path(__file__).resolve().parent.parent / "hydro" / "data"
MAX_TABLE_FILE_BYTES = 1 << 20


def format_validation_error(err: ValidationError, raw: dict | None) -> list[str]:
    """One line per pydantic error: the key path (with link names) and the message."""
    lines = []
    for e in err.errors():
        loc = _loc_text(e["loc"], raw)
        msg = e["msg"]
        if msg.startswith("Value error, "):
            msg = msg[len("Value error, ") :]
        if e["type"] == "extra_forbidden":
            msg = "unknown key (not part of the model format; see docs/model-format.md)"
        elif e["type"] == "missing":
            msg = "missing required key"
        if "input" in e and e["type"] not in ("missing", "extra_forbidden"):
            inp = e["input"]
            if not isinstance(inp, dict) and len(str(inp)) < 60:
                msg += f" (got {inp!r})"
        lines.append(f"{loc}: {msg}" if loc else msg)
    return lines


def _loc_text(loc: tuple, raw: dict | None) -> str:
    out = ""
    node = raw
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
            name = None
            if isinstance(node, list) and 0 <= part < len(node):
                node = node[part]
                if isinstance(node, dict) and isinstance(node.get("name"), str):
                    name = node["name"]
            else:
                node = None
            if name is not None:
                out += f" ({name!r})"
        else:
            # pydantic names union members ("DragSpec", "literal['white']"): not keys
            if part[:1].isupper() or part.startswith(("literal[", "function-")):
                continue
            out += f".{part}" if out else str(part)
            node = node.get(part) if isinstance(node, dict) else None
    return out


def parse_spec(raw: dict, source: str | None = None) -> ModelSpec:
    """Validate a raw dict (a parsed TOML file) against the schema; ModelError on failure."""
    if not isinstance(raw, dict):
        raise ModelError(["the model must be a table of keys"], source)
    try:
        return ModelSpec.model_validate(raw)
    except ValidationError as err:
        raise ModelError(format_validation_error(err, raw), source) from None


def build_model(spec: ModelSpec | dict, source: str = "", base_dir: Path | None = None) -> Model:
    """A frozen Model from a ModelSpec (or a raw dict, validated first).

    ``base_dir`` resolves relative drag-table files (the model file's folder).
    """
    if isinstance(spec, dict):
        spec = parse_spec(spec, source or None)
    problems: list[str] = []
    joints, links = [], []
    for i, lk in enumerate(spec.links):
        joints.append(_joint(lk.joint, i))
        links.append(_body(lk, lk.name, f"links[{i}] ({lk.name!r})", base_dir, problems))
    parents = _parents(spec, problems)
    index = {lk.name: i for i, lk in enumerate(spec.links)}
    tool_link = _link_key(spec.tool.link, index, "tool.link", problems)
    payload_link = (
        -1
        if spec.payload is None
        else _link_key(spec.payload.link, index, "payload.link", problems)
    )
    payload = None
    if spec.payload is not None:
        payload = _body(spec.payload, spec.payload.name, "payload", base_dir, problems)
    if problems:
        raise ModelError(problems, source or None)
    return Model(
        name=spec.name,
        description=spec.description,
        joints=tuple(joints),
        links=tuple(links),
        base=_frozen(_placement(spec.base)),
        tool=_frozen(_placement(spec.tool)),
        payload=payload,
        source=source,
        parents=() if parents == list(range(-1, len(links) - 1)) else tuple(parents),
        tool_link=tool_link,
        payload_link=payload_link,
    )


def _link_key(name: str | None, index: dict[str, int], key: str, problems: list[str]) -> int:
    """The index of the link ``name`` (None: −1, the last link), with a problem naming
    ``key`` if there is no such link."""
    if name is None:
        return -1
    if name not in index:
        problems.append(f"{key}: no link named {name!r}; links: {', '.join(index)}")
        return -1
    return index[name] if index[name] != len(index) - 1 else -1


def _parents(spec: ModelSpec, problems: list[str]) -> list[int]:
    """λ(i) of every link from its ``parent`` key (default: the link before it), with a
    problem for an unknown or later parent, and for a ``dh`` joint on a child of a link that
    has more than one child (its axis would be its parent's z axis, shared with a sibling)."""
    index = {lk.name: i for i, lk in enumerate(spec.links)}
    parents = []
    for i, lk in enumerate(spec.links):
        if lk.parent is None:
            parents.append(i - 1)
        elif lk.parent == "base":
            parents.append(-1)
        elif index.get(lk.parent, len(spec.links)) < i:
            parents.append(index[lk.parent])
        else:
            where = "a later link" if lk.parent in index else "no link of this model"
            problems.append(
                f"links[{i}] ({lk.name!r}).parent: {lk.parent!r} is {where}; a link's parent is "
                'an earlier link\'s name or "base"'
            )
            parents.append(i - 1)
    children = [parents.count(i) for i in range(-1, len(spec.links))]
    for i, lk in enumerate(spec.links):
        if children[parents[i] + 1] > 1 and lk.joint.dh is not None:
            parent = "the mounting frame" if parents[i] < 0 else repr(spec.links[parents[i]].name)
            problems.append(
                f"links[{i}] ({lk.name!r}).joint: a dh joint turns about its parent's z axis, "
                f"and {parent} has {children[parents[i] + 1]} children: place this link by "
                "origin or mdh"
            )
    return parents


def _placement(p: Placement) -> np.ndarray:
    return transform_xyz_rpy(p.xyz, p.rpy_rad())


def joint_transforms(js: JointSpec) -> tuple[str, dict, np.ndarray, np.ndarray]:
    """(convention, params, A, B) of a joint spec; see hydroarm.model.model."""
    prismatic = js.type == "prismatic"
    if js.dh is not None:
        d, a, al, th = js.dh.d, js.dh.a, js.dh.alpha_rad(), js.dh.theta_rad()
        params = {"d": d, "a": a, "alpha": al, "theta": th}
        # revolute: Rz(θ0+q) Tz(d) Tx(a) Rx(α); prismatic: Rz(θ) Tz(d0+q) Tx(a) Rx(α)
        if prismatic:
            A, B = hrot_z(th) @ trans_z(d), trans_x(a) @ hrot_x(al)
        else:
            A, B = hrot_z(th), trans_z(d) @ trans_x(a) @ hrot_x(al)
        return "dh", params, A, B
    if js.mdh is not None:
        d, a, al, th = js.mdh.d, js.mdh.a, js.mdh.alpha_rad(), js.mdh.theta_rad()
        params = {"d": d, "a": a, "alpha": al, "theta": th}
        A = hrot_x(al) @ trans_x(a) @ hrot_z(th) @ trans_z(d)
        return "mdh", params, A, np.eye(4)
    assert js.origin is not None
    axis = np.asarray(js.axis if js.axis is not None else (0.0, 0.0, 1.0), dtype=float)
    axis = axis / np.linalg.norm(axis)
    Ra = align_z_to(axis)
    params = {
        "xyz": tuple(float(x) for x in js.origin.xyz),
        "rpy": tuple(float(x) for x in js.origin.rpy_rad()),
        "axis": tuple(float(x) for x in axis),
    }
    A = _placement(js.origin) @ transform(Ra)
    B = transform(Ra.T)
    return "origin", params, A, B


def _joint(js: JointSpec, i: int) -> Joint:
    conv, params, A, B = joint_transforms(js)
    lim = js.limits
    lo = lim.lower if lim.lower is not None else None
    hi = lim.upper if lim.upper is not None else None
    if lim.lower_deg is not None:
        lo = float(np.deg2rad(lim.lower_deg))
    if lim.upper_deg is not None:
        hi = float(np.deg2rad(lim.upper_deg))
    return Joint(
        name=js.name or f"joint{i + 1}",
        type=js.type,
        convention=conv,
        params=MappingProxyType(params),
        A=_frozen(A),
        B=_frozen(B),
        lower=-np.inf if lo is None else float(lo),
        upper=np.inf if hi is None else float(hi),
        velocity_limit=np.inf if lim.velocity is None else float(lim.velocity),
        effort_limit=np.inf if lim.effort is None else float(lim.effort),
        viscous=js.friction.viscous,
        coulomb=js.friction.coulomb,
        epsilon=js.friction.epsilon,
        rotor_inertia=js.motor.rotor_inertia,
        gear_ratio=js.motor.gear_ratio,
    )


def _body(b: BodySpec, name: str, where: str, base_dir: Path | None, problems) -> Body:
    segs = []
    for k, s in enumerate(b.hydro.segments):
        try:
            segs.append(_segment(s, base_dir))
        except ValueError as e:
            problems.append(f"{where}.hydro.segments[{k}].drag: {e}")
    h = b.hydro
    return Body(
        name=name,
        mass=float(b.mass),
        com=_frozen(b.com),
        inertia=_frozen(b.inertia.matrix()),
        segments=tuple(segs),
        buoyancy_volume=None if h.buoyancy_volume is None else float(h.buoyancy_volume),
        buoyancy_center=None if h.buoyancy_center is None else _frozen(h.buoyancy_center),
    )


def _segment(s: SegmentSpec, base_dir: Path | None) -> Segment:
    return Segment(
        start=_frozen(s.start),
        end=_frozen(s.end),
        diameter=float(s.diameter),
        ca=float(s.ca),
        ca_axial=float(s.ca_axial),
        drag=drag_model(s.drag, base_dir),
        method=s.method,
        points=s.points,
        finite_length=s.finite_length,
        skin_friction=float(s.skin_friction),
    )


def drag_model(d: DragSpec, base_dir: Path | None = None) -> DragModel:
    """The DragModel of a drag spec; tables from files are read (bounded) here."""
    if d.model in ("white", "cheng"):
        return DragModel(kind=d.model)
    if d.model == "constant":
        return DragModel(kind="constant", cd=float(d.cd))  # type: ignore[arg-type]
    if d.model == "dnv":
        re, cd = read_cd_table(_DATA / "cylinder_cd_dnv.csv")
        return DragModel(kind="table", reynolds=_frozen(re), cd_table=_frozen(cd), source="dnv")
    if d.file is not None:
        path = Path(d.file)
        if not path.is_absolute() and base_dir is not None:
            path = base_dir / path
        re, cd = read_cd_table(path)
        return DragModel(kind="table", reynolds=_frozen(re), cd_table=_frozen(cd), source=d.file)
    return DragModel(
        kind="table", reynolds=_frozen(d.reynolds), cd_table=_frozen(d.cd), source="inline"
    )


def read_cd_table(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """Read a (reynolds, cd) CSV: '#' comments, an optional header row, two columns."""
    try:
        size = path.stat().st_size
    except OSError as e:
        raise InputError(f"cannot read drag table {str(path)!r}: {e.strerror}") from None
    if size > MAX_TABLE_FILE_BYTES:
        raise InputError(f"drag table {str(path)!r} is larger than {MAX_TABLE_FILE_BYTES} bytes")
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        why = getattr(e, "strerror", None) or "not UTF-8 text"
        raise InputError(f"cannot read drag table {str(path)!r}: {why}") from None
    re, cd = [], []
    for lineno, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip() for c in line.split(",")]
        try:
            r, c = float(cells[0]), float(cells[1])
        except (ValueError, IndexError):
            if not re and not any(ch.isdigit() for ch in line):
                continue  # header row
            raise InputError(
                f"drag table {str(path)!r} line {lineno}: expected 'reynolds,cd', got {line!r}"
            ) from None
        re.append(r)
        cd.append(c)
        if len(re) > MAX_TABLE_ROWS:
            raise InputError(f"drag table {str(path)!r} has more than {MAX_TABLE_ROWS} rows")
    try:
        check_cd_table(re, cd)
    except ValueError as e:
        raise InputError(f"drag table {str(path)!r}: {e}") from None
    return np.array(re), np.array(cd)
