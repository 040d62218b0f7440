"""URDF import (parsed with defusedxml: no entity expansion, no external references).

Any tree: moving joints (revolute, continuous, prismatic) become the model's joints, depth
first from the root link (parents before children; a link's branches in document order, the
one holding the tool last), with their URDF frames (``origin`` + ``axis``), so the model's q is
the URDF's q; each hangs from the moving link above it (the model's ``parent``). Links joined
by fixed joints are merged: into the moving link above them (inertia and segments
transformed), or, above the first moving joint of a branch, into that joint's placement (their
mass belongs to the vehicle). The tool frame is the link named by the
``<hydroarm><tool link=.../>`` extension, or else a massless leaf named ``tool``, ``tool0``,
``ee_link`` or ``end_effector``, or else the last link's frame; the model's ``tool.link`` (and
``payload.link``) is the moving link it hangs from.

Hydrodynamic data come from the ``<hydroarm>`` extension element (see urdf_export); without
it, every ``<collision>`` cylinder becomes a segment with C_a = 1, C_a,axial = 0, White drag.
"""

from __future__ import annotations

from pathlib import Path
from xml.etree.ElementTree import Element

import numpy as np
from defusedxml import ElementTree as SafeET
from defusedxml.common import DefusedXmlException

from hydroarm.errors import InputError, ModelError
from hydroarm.fileio import read_text_bounded
from hydroarm.model.build import build_model, parse_spec
from hydroarm.model.model import Model
from hydroarm.model.schema import MAX_FILE_BYTES, MAX_JOINTS, MAX_SEGMENTS, inertia_dict
from hydroarm.model.urdf_export import UNLIMITED
from hydroarm.spatial import combine_inertias, matrix_to_rpy, transform_xyz_rpy

MOVING = ("revolute", "continuous", "prismatic")
TOOL_NAMES = ("tool", "tool0", "ee_link", "end_effector")
MAX_ELEMENTS = 200_000


def _floats(text: str | None, n: int, what: str, default=None) -> np.ndarray:
    if text is None:
        if default is None:
            raise InputError(f"{what}: missing")
        return np.asarray(default, dtype=float)
    try:
        vals = np.array([float(x) for x in text.split()])
    except ValueError:
        raise InputError(f"{what}: expected {n} numbers, got {text!r}") from None
    if vals.shape != (n,) or not np.all(np.isfinite(vals)):
        raise InputError(f"{what}: expected {n} finite numbers, got {text!r}")
    return vals


def _float(el: Element, key: str, what: str, default: float | None = None) -> float:
    fallback = None if default is None else [default]
    return float(_floats(el.get(key), 1, f"{what} '{key}'", fallback)[0])


def _origin(el: Element | None, what: str) -> np.ndarray:
    o = el.find("origin") if el is not None else None
    if o is None:
        return np.eye(4)
    xyz = _floats(o.get("xyz"), 3, f"{what} <origin xyz>", (0, 0, 0))
    rpy = _floats(o.get("rpy"), 3, f"{what} <origin rpy>", (0, 0, 0))
    return transform_xyz_rpy(xyz, rpy)


def _inertial(link: Element) -> tuple[float, np.ndarray, np.ndarray]:
    name = link.get("name")
    inert = link.find("inertial")
    if inert is None:
        return 0.0, np.zeros(3), np.zeros((3, 3))
    what = f"link {name!r} <inertial>"
    T = _origin(inert, what)
    m_el = inert.find("mass")
    mass = _float(m_el, "value", what + " <mass>") if m_el is not None else 0.0
    i_el = inert.find("inertia")
    I = np.zeros((3, 3))
    if i_el is not None:
        g = {
            k: _float(i_el, k, what + " <inertia>", 0.0)
            for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
        }
        I = np.array(
            [
                [g["ixx"], g["ixy"], g["ixz"]],
                [g["ixy"], g["iyy"], g["iyz"]],
                [g["ixz"], g["iyz"], g["izz"]],
            ]
        )
    R = T[:3, :3]
    return mass, T[:3, 3].copy(), R @ I @ R.T


def _collision_segments(link: Element) -> list[dict]:
    segs = []
    for col in link.findall("collision"):
        cyl = col.find("geometry/cylinder")
        if cyl is None:
            continue
        what = f"link {link.get('name')!r} <collision> <cylinder>"
        T = _origin(col, f"link {link.get('name')!r} <collision>")
        r = _float(cyl, "radius", what)
        L = _float(cyl, "length", what)
        half = T[:3, :3] @ np.array([0.0, 0.0, 0.5 * L])
        segs.append(
            {"start": list(T[:3, 3] - half), "end": list(T[:3, 3] + half), "diameter": 2.0 * r}
        )
    return segs


def _ext_segments(el: Element, what: str) -> list[dict]:
    segs = []
    for k, s in enumerate(el.findall("segment")):
        w = f"{what} <segment> {k}"
        seg = {
            "start": list(_floats(s.get("start"), 3, w + " 'start'")),
            "end": list(_floats(s.get("end"), 3, w + " 'end'")),
            "diameter": _float(s, "diameter", w),
            "ca": _float(s, "ca", w, 1.0),
            "ca_axial": _float(s, "ca_axial", w, 0.0),
            "method": s.get("method", "strip"),
            "finite_length": s.get("finite_length", "false").lower() == "true",
            "skin_friction": _float(s, "skin_friction", w, 0.0),
        }
        if s.get("points") is not None:
            try:
                seg["points"] = int(s.get("points"))
            except ValueError:
                raise InputError(f"{w} 'points': expected an integer") from None
        d = s.find("drag")
        if d is not None:
            model = d.get("model", "white")
            drag: dict = {"model": model}
            if model == "constant":
                drag["cd"] = _float(d, "cd", w + " <drag>")
            elif model == "table":
                re = d.get("reynolds", "").split()
                cd = d.get("cd", "").split()
                try:
                    drag["reynolds"] = [float(x) for x in re]
                    drag["cd"] = [float(x) for x in cd]
                except ValueError:
                    raise InputError(f"{w} <drag>: reynolds and cd must be numbers") from None
            seg["drag"] = drag
        segs.append(seg)
    return segs


def _merge(acc: dict, body: dict, T: np.ndarray) -> None:
    """Merge ``body`` (dict with mass, com, I, segments) given in a frame at ``T`` into acc."""
    R, p = T[:3, :3], T[:3, 3]
    m, c, I = combine_inertias(
        [
            (acc["mass"], acc["com"], acc["I"]),
            (body["mass"], R @ body["com"] + p, R @ body["I"] @ R.T),
        ]
    )
    acc["mass"], acc["com"], acc["I"] = m, c, I
    for s in body["segments"]:
        s = dict(s)
        s["start"] = list(R @ np.asarray(s["start"]) + p)
        s["end"] = list(R @ np.asarray(s["end"]) + p)
        acc["segments"].append(s)
    if body.get("buoyancy_volume") is not None:
        acc["fixed_buoyancy"].append((body["buoyancy_volume"], body.get("buoyancy_center"), T))


def _parse(text: str, source: str) -> Model:
    try:
        root = SafeET.fromstring(text, forbid_dtd=True)
    except DefusedXmlException as e:
        raise ModelError([f"refused unsafe XML: {type(e).__name__}"], source) from None
    except Exception as e:  # ParseError
        raise ModelError([f"XML syntax error: {e}"], source) from None
    if root.tag != "robot":
        raise ModelError([f"the root element is <{root.tag}>, not <robot>"], source)
    if sum(1 for _ in root.iter()) > MAX_ELEMENTS:
        raise ModelError([f"more than {MAX_ELEMENTS} XML elements"], source)
    try:
        return _build(root, source)
    except ModelError:
        raise
    except InputError as p:  # a problem of one element, named in the message
        raise ModelError([str(p)], source) from None


def _build(root: Element, source: str) -> Model:
    links = {}
    for lk in root.findall("link"):
        name = lk.get("name")
        if not name:
            raise InputError("a <link> has no name")
        if name in links:
            raise InputError(f"link {name!r} is defined twice")
        links[name] = lk
    joints = root.findall("joint")
    children: dict[str, list[Element]] = {n: [] for n in links}
    child_of: dict[str, Element] = {}
    for j in joints:
        jn = j.get("name")
        p_el, c_el = j.find("parent"), j.find("child")
        if p_el is None or c_el is None:
            raise InputError(f"joint {jn!r} needs <parent> and <child>")
        p, c = p_el.get("link"), c_el.get("link")
        for ln in (p, c):
            if ln not in links:
                raise InputError(f"joint {jn!r} names link {ln!r}, which is not defined")
        if c in child_of:
            raise InputError(f"link {c!r} is the child of two joints")
        child_of[c] = j
        children[p].append(j)
        jtype = j.get("type")
        if jtype not in (*MOVING, "fixed"):
            raise InputError(
                f"joint {jn!r} has type {jtype!r}; hydroarm supports revolute, continuous, "
                "prismatic and fixed joints"
            )
        if j.find("mimic") is not None:
            raise InputError(f"joint {jn!r} is a <mimic> joint; hydroarm has no coupled joints")
    roots = [n for n in links if n not in child_of]
    if len(roots) != 1:
        raise InputError(f"expected one root link, found {len(roots)}: {roots[:5]}")
    n_moving = sum(1 for j in joints if j.get("type") in MOVING)
    if n_moving == 0:
        raise InputError("no moving joint (revolute, continuous or prismatic)")
    if n_moving > MAX_JOINTS:
        raise InputError(f"{n_moving} moving joints; at most {MAX_JOINTS}")

    ext = root.find("hydroarm")
    ext_links = {e.get("name"): e for e in ext.findall("link")} if ext is not None else {}
    ext_joints = {e.get("name"): e for e in ext.findall("joint")} if ext is not None else {}
    tool_name = None
    payload_name = None
    if ext is not None:
        t = ext.find("tool")
        tool_name = t.get("link") if t is not None else None
        pl = ext.find("payload")
        payload_name = pl.get("link") if pl is not None else None

    def moving_below(name: str) -> bool:
        stack = [name]
        while stack:
            for j in children[stack.pop()]:
                if j.get("type") in MOVING:
                    return True
                stack.append(j.find("child").get("link"))
        return False

    def body_of(name: str) -> dict:
        lk = links[name]
        m, c, I = _inertial(lk)
        e = ext_links.get(name)
        if e is not None:
            segs = _ext_segments(e, f"<hydroarm> link {name!r}")
            bv = e.get("buoyancy_volume")
            bc = e.get("buoyancy_center")
        else:
            segs, bv, bc = _collision_segments(lk), None, None
        return {
            "mass": m,
            "com": c,
            "I": I,
            "segments": segs,
            "buoyancy_volume": None if bv is None else _float(e, "buoyancy_volume", "<hydroarm>"),
            "buoyancy_center": None if bc is None else list(_floats(bc, 3, "buoyancy_center")),
        }

    tool_target = tool_name or next((n for n in TOOL_NAMES if n in links), None)

    def holds(name: str, target: str | None) -> bool:
        """Whether the link ``target`` is ``name`` or below it."""
        stack = [name]
        while stack:
            here = stack.pop()
            if here == target:
                return True
            stack += [j.find("child").get("link") for j in children[here]]
        return False

    # Walk the tree depth first, parents before children: each moving joint is a link of the
    # model, hanging from the moving link above it (or the base); fixed links merge upwards.
    spec_links: list[dict] = []
    parents: list[int] = []
    accs: list[dict] = []
    payload: dict | None = None
    tool_T, tool_on, payload_on = None, -1, -1
    n_seg = 0
    # (the joint into the link, from the moving link's frame (or the root) to its parent
    # link's frame, the moving link's index or -1)
    stack: list[tuple[Element | None, np.ndarray, int]] = [(None, np.eye(4), -1)]
    while stack:
        j, T_parent, k = stack.pop()
        if j is None:
            current, T_pending = roots[0], T_parent
        else:
            current = j.find("child").get("link")
            T_j = T_parent @ _origin(j, f"joint {j.get('name')!r}")
            if j.get("type") == "fixed":
                T_pending = T_j
                if k >= 0:
                    _merge(accs[k], body_of(current), T_pending)
            else:
                spec_links.append(_joint_spec(j, T_j, ext_joints))
                parents.append(k)
                body = body_of(current)
                accs.append(
                    {
                        "name": current,
                        "mass": body["mass"],
                        "com": body["com"],
                        "I": body["I"],
                        "segments": list(body["segments"]),
                        "fixed_buoyancy": [],
                        "buoyancy_volume": body["buoyancy_volume"],
                        "buoyancy_center": body["buoyancy_center"],
                    }
                )
                spec_links[-1]["_acc"] = accs[-1]
                T_pending, k = np.eye(4), len(accs) - 1
        kids = children[current]
        moving_kids = [
            c for c in kids if c.get("type") in MOVING or moving_below(c.find("child").get("link"))
        ]
        # fixed leaves hanging here: merge them, or take them as tool/payload
        for c in kids:
            if c in moving_kids:
                continue
            state: dict = {}
            _absorb_fixed(
                c, T_pending, accs[k] if k >= 0 else None, links, children, body_of, tool_name,
                payload_name, state,
            )  # fmt: skip
            if state.get("tool") is not None:
                tool_T, tool_on = state["tool"], k
            if state.get("payload") is not None:
                payload, payload_on = state["payload"], k
        # the branch that holds the tool last, so that the tool is on the model's last link
        moving_kids.sort(key=lambda c: holds(c.find("child").get("link"), tool_target))
        stack += [(c, T_pending, k) for c in reversed(moving_kids)]
    last = len(spec_links) - 1
    if tool_T is None:
        tool_T = np.eye(4)

    out_links = []
    for i, sl in enumerate(spec_links):
        a = sl.pop("_acc")
        n_seg += len(a["segments"])
        if n_seg > MAX_SEGMENTS:
            raise InputError(f"more than {MAX_SEGMENTS} segments")
        hydro: dict = {"segments": a["segments"]}
        if a["buoyancy_volume"] is not None or a["fixed_buoyancy"]:
            hydro.update(_buoyancy_override(a))
        out_links.append(
            {
                "name": a["name"],
                "mass": a["mass"],
                "com": list(a["com"]),
                "inertia": inertia_dict(a["I"]),
                "hydro": hydro,
                "joint": sl,
                "parent": "base" if parents[i] < 0 else accs[parents[i]]["name"],
            }
        )
    tool: dict = {"xyz": list(tool_T[:3, 3]), "rpy": list(matrix_to_rpy(tool_T[:3, :3]))}
    if tool_on not in (-1, last):
        tool["link"] = accs[tool_on]["name"]
    raw: dict = {"name": root.get("name") or Path(source).stem, "links": out_links, "tool": tool}
    if ext is not None and ext.get("description"):
        raw["description"] = ext.get("description")
    if payload is not None:
        on = {} if payload_on == last else {"link": accs[payload_on]["name"]}
        raw["payload"] = {**payload, **on}
    spec = parse_spec(raw, source)
    return build_model(spec, source=source)


def _absorb_fixed(j, T_pending, acc, links, children, body_of, tool_name, payload_name, state):
    """Merge a fixed subtree (no moving joints) hanging at the current link."""
    stack = [(j, T_pending)]
    while stack:
        jj, T_parent = stack.pop()
        child = jj.find("child").get("link")
        T = T_parent @ _origin(jj, f"joint {jj.get('name')!r}")
        body = body_of(child)
        is_tool = child == tool_name or (
            tool_name is None
            and child in TOOL_NAMES
            and body["mass"] == 0.0
            and not children[child]
        )
        if is_tool and acc is not None:
            state["tool"] = T
        elif child == payload_name and acc is not None:
            R, p = T[:3, :3], T[:3, 3]
            segs = []
            for s in body["segments"]:
                s = dict(s)
                s["start"] = list(R @ np.asarray(s["start"]) + p)
                s["end"] = list(R @ np.asarray(s["end"]) + p)
                segs.append(s)
            hydro = {"segments": segs}
            if body["buoyancy_volume"] is not None:
                hydro["buoyancy_volume"] = body["buoyancy_volume"]
                if body["buoyancy_center"] is not None:
                    hydro["buoyancy_center"] = list(R @ np.asarray(body["buoyancy_center"]) + p)
            state["payload"] = {
                "name": child,
                "mass": body["mass"],
                "com": list(R @ body["com"] + p),
                "inertia": inertia_dict(R @ body["I"] @ R.T),
                "hydro": hydro,
            }
        elif acc is not None:
            _merge(acc, body, T)
        for k in children[child]:
            stack.append((k, T))


def _buoyancy_override(a: dict) -> dict:
    """Combine a link's own buoyancy override with those of fixed links merged into it."""
    vol = 0.0
    moment = np.zeros(3)
    own_v = a["buoyancy_volume"]
    if own_v is not None:
        vol += own_v
        c = a["buoyancy_center"]
        moment += own_v * (np.asarray(c) if c is not None else a["com"])
    for v, c, T in a["fixed_buoyancy"]:
        cc = T[:3, :3] @ np.asarray(c) + T[:3, 3] if c is not None else T[:3, 3]
        vol += v
        moment += v * cc
    out = {"buoyancy_volume": vol}
    if vol > 0:
        out["buoyancy_center"] = list(moment / vol)
    return out


def _joint_spec(j: Element, T: np.ndarray, ext_joints: dict) -> dict:
    name = j.get("name")
    what = f"joint {name!r}"
    jtype = j.get("type")
    axis = _floats(
        j.find("axis").get("xyz") if j.find("axis") is not None else None,
        3,
        what + " <axis xyz>",
        (1.0, 0.0, 0.0),
    )
    spec: dict = {
        "name": name,
        "type": "prismatic" if jtype == "prismatic" else "revolute",
        "origin": {"xyz": list(T[:3, 3]), "rpy": list(matrix_to_rpy(T[:3, :3]))},
        "axis": list(axis),
    }
    lim_el = j.find("limit")
    limits: dict = {}
    if lim_el is not None:
        if jtype != "continuous":
            for key in ("lower", "upper"):
                if lim_el.get(key) is not None:
                    v = _float(lim_el, key, what + " <limit>")
                    if abs(v) < UNLIMITED:
                        limits[key] = v
        for key in ("velocity", "effort"):
            if lim_el.get(key) is not None:
                v = _float(lim_el, key, what + " <limit>")
                if 0.0 < v < UNLIMITED:
                    limits[key] = v
        if limits.get("lower") == 0.0 and limits.get("upper") == 0.0:
            limits.pop("lower")
            limits.pop("upper")
    spec["limits"] = limits
    dyn = j.find("dynamics")
    fr: dict = {}
    if dyn is not None:
        fr["viscous"] = _float(dyn, "damping", what + " <dynamics>", 0.0)
        fr["coulomb"] = _float(dyn, "friction", what + " <dynamics>", 0.0)
    e = ext_joints.get(name)
    if e is not None:
        fr["epsilon"] = _float(e, "coulomb_epsilon", "<hydroarm> " + what, 0.01)
        spec["motor"] = {
            "rotor_inertia": _float(e, "rotor_inertia", "<hydroarm> " + what, 0.0),
            "gear_ratio": _float(e, "gear_ratio", "<hydroarm> " + what, 1.0),
        }
    spec["friction"] = fr
    return spec


def load_urdf(path: str | Path) -> Model:
    """A Model from a URDF file (ModelError naming the file and element on any problem)."""
    path = Path(path)
    return _parse(read_text_bounded(path, MAX_FILE_BYTES, ModelError), str(path))


def loads_urdf(text: str, source: str = "<string>") -> Model:
    """A Model from URDF text."""
    return _parse(text, source)


__all__ = ["load_urdf", "loads_urdf"]
