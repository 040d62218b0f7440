"""URDF export.

Frames: URDF link i is the frame of joint i, ``T_{i-1}·A_i·J(q_i)`` (see hydroarm.model.model),
so every exported joint turns or slides about its own z-axis, ``<axis xyz="0 0 1"/>``, with the
model's zero and sign. The model's link frame (for standard DH: DH frame i) sits at ``B_i`` in
URDF link i; inertias, centres of mass and segments are mapped into URDF link frames with it.

Root link ``base_link`` is the arm's base frame; each link's joint hangs from its parent
link (a tree as a tree); the tool frame is a massless link ``tool`` fixed to the tool's link
(``tool.link``, by default the last), a payload a link ``payload`` fixed to its link.

Hydrodynamic data that URDF has no element for travels in a ``<hydroarm version="1">``
extension element under ``<robot>`` (other URDF readers ignore it); the segments are also
written as ``<collision>`` and ``<visual>`` cylinders. See docs/model-format.md#urdf.
"""

from __future__ import annotations

import os
from xml.etree.ElementTree import Element, SubElement, indent, tostring

import numpy as np

from hydroarm.fileio import write_atomic
from hydroarm.model.model import Body, Model, Segment
from hydroarm.spatial import align_z_to, matrix_to_rpy, transform

EXTENSION_VERSION = "1"
#: How an infinite effort or velocity limit is written (URDF requires a number); read back
#: as no limit.
UNLIMITED = 1e30


def _num(x: float) -> str:
    x = float(x)
    if abs(x) < 1e-15:  # round-off of exact zeros (cos 90°); no physical value is this small
        return "0"
    return repr(x)


def _vec(v) -> str:
    return " ".join(_num(x) for x in v)


def _origin(parent: Element, T: np.ndarray) -> None:
    SubElement(parent, "origin", xyz=_vec(T[:3, 3]), rpy=_vec(matrix_to_rpy(T[:3, :3])))


def _segment_pose(seg: Segment) -> np.ndarray:
    """Pose of a URDF cylinder (axis z, centred) that matches the segment."""
    return transform(align_z_to(seg.axis), seg.center)


def _add_body(robot: Element, name: str, body: Body | None, T_body: np.ndarray) -> Element:
    """A URDF <link> with inertial, visual and collision; ``T_body`` maps body to link frame."""
    link = SubElement(robot, "link", name=name)
    if body is None:
        return link
    R = T_body[:3, :3]
    com = R @ body.com + T_body[:3, 3]
    Ic = R @ body.inertia @ R.T
    inertial = SubElement(link, "inertial")
    SubElement(inertial, "origin", xyz=_vec(com), rpy="0 0 0")
    SubElement(inertial, "mass", value=_num(body.mass))
    SubElement(
        inertial,
        "inertia",
        ixx=_num(Ic[0, 0]),
        iyy=_num(Ic[1, 1]),
        izz=_num(Ic[2, 2]),
        ixy=_num(Ic[0, 1]),
        ixz=_num(Ic[0, 2]),
        iyz=_num(Ic[1, 2]),
    )
    for tag in ("visual", "collision"):
        for seg in body.segments:
            s = seg.transformed(T_body)
            el = SubElement(link, tag)
            _origin(el, _segment_pose(s))
            geom = SubElement(el, "geometry")
            SubElement(geom, "cylinder", radius=_num(s.radius), length=_num(s.length))
    return link


def _extension_body(ext: Element, name: str, body: Body, T_body: np.ndarray) -> None:
    attrs = {"name": name}
    if body.buoyancy_volume is not None:
        attrs["buoyancy_volume"] = _num(body.buoyancy_volume)
    if body.buoyancy_center is not None:
        c = T_body[:3, :3] @ body.buoyancy_center + T_body[:3, 3]
        attrs["buoyancy_center"] = _vec(c)
    el = SubElement(ext, "link", attrs)
    for seg in body.segments:
        s = seg.transformed(T_body)
        sa = {
            "start": _vec(s.start),
            "end": _vec(s.end),
            "diameter": _num(s.diameter),
            "ca": _num(s.ca),
            "ca_axial": _num(s.ca_axial),
            "method": s.method,
            "finite_length": "true" if s.finite_length else "false",
            "skin_friction": _num(s.skin_friction),
        }
        if s.points is not None:
            sa["points"] = str(s.points)
        se = SubElement(el, "segment", sa)
        d = s.drag
        da = {"model": d.kind}
        if d.kind == "constant":
            da["cd"] = _num(d.cd)
        elif d.kind == "table":
            if d.source == "dnv":
                da = {"model": "dnv"}
            else:
                da["reynolds"] = _vec(d.reynolds)
                da["cd"] = _vec(d.cd_table)
        SubElement(se, "drag", da)


def urdf_string(model: Model) -> str:
    """The URDF document of ``model`` as a string."""
    robot = Element("robot", name=model.name)
    P = model.packed
    SubElement(robot, "link", name="base_link")
    ext = Element("hydroarm", version=EXTENSION_VERSION)
    if model.description:
        ext.set("description", model.description)

    def parent_of(i: int) -> tuple[str, np.ndarray]:
        """(URDF parent link, parent URDF frame -> the frame link i's A_i starts from)."""
        lam = model.parent[i]
        return ("base_link", model.base) if lam < 0 else (model.links[lam].name, P.B[lam])

    for i, (jt, lk) in enumerate(zip(model.joints, model.links, strict=True)):
        parent, T_parent = parent_of(i)
        link_name = lk.name
        _add_body(robot, link_name, lk, P.B[i])
        joint = SubElement(robot, "joint", name=jt.name, type=jt.type)
        if jt.type == "revolute" and not (np.isfinite(jt.lower) or np.isfinite(jt.upper)):
            joint.set("type", "continuous")
        _origin(joint, T_parent @ P.A[i])
        SubElement(joint, "parent", link=parent)
        SubElement(joint, "child", link=link_name)
        SubElement(joint, "axis", xyz="0 0 1")
        lim = {
            "effort": _num(jt.effort_limit if np.isfinite(jt.effort_limit) else UNLIMITED),
            "velocity": _num(jt.velocity_limit if np.isfinite(jt.velocity_limit) else UNLIMITED),
        }
        if joint.get("type") != "continuous":
            lim["lower"] = _num(jt.lower if np.isfinite(jt.lower) else -UNLIMITED)
            lim["upper"] = _num(jt.upper if np.isfinite(jt.upper) else UNLIMITED)
        SubElement(joint, "limit", lim)
        SubElement(joint, "dynamics", damping=_num(jt.viscous), friction=_num(jt.coulomb))
        SubElement(
            ext,
            "joint",
            name=jt.name,
            coulomb_epsilon=_num(jt.epsilon),
            rotor_inertia=_num(jt.rotor_inertia),
            gear_ratio=_num(jt.gear_ratio),
        )
        _extension_body(ext, link_name, lk, P.B[i])
    if model.payload is not None:
        parent, T_parent = model.links[model.payload_index].name, P.B[model.payload_index]
        pl = model.payload
        name = _free_name(model, pl.name)
        _add_body(robot, name, pl, np.eye(4))
        fixed = SubElement(robot, "joint", name=f"{name}_joint", type="fixed")
        _origin(fixed, T_parent)
        SubElement(fixed, "parent", link=parent)
        SubElement(fixed, "child", link=name)
        _extension_body(ext, name, pl, np.eye(4))
        SubElement(ext, "payload", link=name)
    parent, T_parent = model.links[model.tool_index].name, P.B[model.tool_index]
    tool = _free_name(model, "tool")
    SubElement(robot, "link", name=tool)
    fixed = SubElement(robot, "joint", name=f"{tool}_joint", type="fixed")
    _origin(fixed, T_parent @ model.tool)
    SubElement(fixed, "parent", link=parent)
    SubElement(fixed, "child", link=tool)
    SubElement(ext, "tool", link=tool)
    robot.append(ext)
    indent(robot, space="  ")
    return '<?xml version="1.0"?>\n' + tostring(robot, encoding="unicode") + "\n"


def _free_name(model: Model, name: str) -> str:
    used = {lk.name for lk in model.links} | {"base_link"}
    out, k = name, 1
    while out in used:
        out = f"{name}_{k}"
        k += 1
    return out


def export_urdf(model: Model, path: str | os.PathLike) -> None:
    """Write ``model`` as URDF to ``path`` (atomically)."""
    write_atomic(path, urdf_string(model))


__all__ = ["export_urdf", "urdf_string"]
