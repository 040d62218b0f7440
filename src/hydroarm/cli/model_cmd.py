"""``hydroarm model``: show, check and export models."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import click
import numpy as np

from hydroarm.cli.core import (
    EXIT_BAD_INPUT,
    cli,
    emit_json,
    error_message,
    json_option,
    load,
    one_line,
)
from hydroarm.errors import HydroarmError, ModelError
from hydroarm.model.model import Body, Joint, Model, Segment
from hydroarm.spatial import matrix_to_rpy


def _f(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def _v(a) -> list[float]:
    return [float(x) for x in np.asarray(a, dtype=float).ravel()]


def _pose(T: np.ndarray) -> dict:
    T = np.asarray(T, dtype=float)
    return {
        "xyz_m": _v(T[:3, 3]),
        "rpy_rad": _v(matrix_to_rpy(T[:3, :3])),
        "matrix": [_v(row) for row in T],
    }


def _joint_summary(j: Joint) -> dict:
    rev = j.type == "revolute"
    out: dict[str, Any] = {"name": j.name, "type": j.type, "convention": j.convention}
    p = j.params
    if j.convention in ("dh", "mdh"):
        out.update(
            d_m=float(p["d"]),
            a_m=float(p["a"]),
            alpha_rad=float(p["alpha"]),
            theta_rad=float(p["theta"]),
        )
    else:
        out.update(xyz_m=_v(p["xyz"]), rpy_rad=_v(p["rpy"]), axis=_v(p["axis"]))
    out["units"] = {
        "position": "rad" if rev else "m",
        "velocity": "rad/s" if rev else "m/s",
        "effort": "N·m" if rev else "N",
        "viscous": "N·m·s/rad" if rev else "N·s/m",
        "coulomb": "N·m" if rev else "N",
        "epsilon": "rad/s" if rev else "m/s",
        "rotor_inertia": "kg·m²",
        "armature": "kg·m²" if rev else "kg",
    }
    out["limits"] = {
        "lower": _f(j.lower),
        "upper": _f(j.upper),
        "velocity": _f(j.velocity_limit),
        "effort": _f(j.effort_limit),
    }
    out["friction"] = {
        "viscous": float(j.viscous),
        "coulomb": float(j.coulomb),
        "epsilon": float(j.epsilon),
    }
    out["motor"] = {
        "rotor_inertia": float(j.rotor_inertia),
        "gear_ratio": float(j.gear_ratio),
        "armature": float(j.armature),
    }
    return out


def _segment_summary(s: Segment) -> dict:
    drag: dict[str, Any] = {"model": s.drag.kind}
    if s.drag.kind == "constant":
        drag["cd"] = float(s.drag.cd)
    elif s.drag.kind == "table":
        drag.update(
            source=s.drag.source,
            rows=len(s.drag.reynolds),
            reynolds=_v(s.drag.reynolds),
            cd=_v(s.drag.cd_table),
        )
    return {
        "start_m": _v(s.start),
        "end_m": _v(s.end),
        "length_m": s.length,
        "diameter_m": float(s.diameter),
        "volume_m3": float(s.volume),
        "ca": float(s.ca),
        "ca_axial": float(s.ca_axial),
        "drag": drag,
        "method": s.method,
        "points": s.points,
        "finite_length": bool(s.finite_length),
        "skin_friction": float(s.skin_friction),
    }


def _body_summary(b: Body) -> dict:
    I = np.asarray(b.inertia, dtype=float)
    return {
        "name": b.name,
        "mass_kg": float(b.mass),
        "com_m": _v(b.com),
        "inertia_kg_m2": {
            "ixx": float(I[0, 0]),
            "iyy": float(I[1, 1]),
            "izz": float(I[2, 2]),
            "ixy": float(I[0, 1]),
            "ixz": float(I[0, 2]),
            "iyz": float(I[1, 2]),
        },
        "buoyancy_volume_m3": float(b.volume),
        "center_of_buoyancy_m": _v(b.center_of_buoyancy),
        "buoyancy_override": b.buoyancy_volume is not None,
        "segments": [_segment_summary(s) for s in b.segments],
    }


def _in_water(model: Model) -> dict:
    """The whole arm's weight and buoyancy in seawater at 15 °C (the Environment.seawater()
    default; a model file has no environment): weight m g, buoyancy ρ V g and the weight in
    water (m − ρ V) g (N; positive sinks), every link and the payload, any pose."""
    from hydroarm.hydro.environment import Environment

    env = Environment.seawater()
    g = float(np.linalg.norm(env.gravity))
    volume = math.fsum(b.volume for b in model.bodies)
    return {
        "environment": env.name,
        "density_kg_m3": float(env.density),
        "gravity_m_s2": g,
        "weight_N": model.total_mass * g,
        "buoyancy_N": env.density * volume * g,
        "weight_in_water_N": (model.total_mass - env.density * volume) * g,
    }


def model_summary(model: Model) -> dict:
    """Everything ``hydroarm model show`` prints, as plain JSON-ready data.

    SI units and radians; keys carry their unit where it helps (``mass_kg``, ``alpha_rad``);
    joint limits, friction and motor values are in the units of the joint's ``units`` entry
    (rad or m); absent (infinite) limits are None. ``total_volume_m3`` is the buoyancy volume
    of every link and the payload; ``in_water`` their weight in seawater (_in_water); each
    link's ``parent`` is its parent link's name or "base"; ``tree`` whether the links branch.
    """
    links = []
    for j, b, lam in zip(model.joints, model.links, model.parent, strict=True):
        parent = "base" if lam < 0 else model.links[lam].name
        links.append({**_body_summary(b), "joint": j.name, "parent": parent})
    return {
        "name": model.name,
        "description": model.description,
        "source": model.source,
        "dof": model.dof,
        "tree": not model.is_chain,
        "n_segments": model.n_segments,
        "total_mass_kg": model.total_mass,
        "total_volume_m3": math.fsum(b.volume for b in model.bodies),
        "in_water": _in_water(model),
        "joints": [_joint_summary(j) for j in model.joints],
        "links": links,
        "base": _pose(model.base),
        "tool": _pose(model.tool),
        "tool_link": model.links[model.tool_index].name,
        "payload_link": None if model.payload is None else model.links[model.payload_index].name,
        "payload": None if model.payload is None else _body_summary(model.payload),
    }


# --------------------------------------------------------------------------------------------
# Commands


@cli.group("model")
def model_group() -> None:
    """Inspect, check and convert model files."""


@model_group.command("show")
@click.argument("model", metavar="MODEL")
@json_option
def model_show(model: str, as_json: bool) -> None:
    """Print a model: kinematics, inertials, hydrodynamics, limits, base and tool."""
    summary = model_summary(load(model))
    if as_json:
        emit_json(summary)
        return
    from hydroarm.cli.tables import print_model_summary

    print_model_summary(summary)


@model_group.command("check")
@click.argument("file", metavar="FILE")
@json_option
@click.pass_context
def model_check(ctx: click.Context, file: str, as_json: bool) -> None:
    """Validate a model file and list every problem found (exit status 1 if any)."""
    result: dict[str, Any] = {"file": file, "ok": True, "problems": []}
    prefix = file
    try:
        m = load(file)
    except ModelError as e:
        if e.source and Path(e.source) != Path(file):
            prefix = e.source
        result.update(ok=False, problems=list(e.problems) or ["invalid model"])
    except (HydroarmError, OSError) as e:
        result.update(ok=False, problems=[error_message(e)])
    else:
        result.update(name=m.name, dof=m.dof, n_segments=m.n_segments, total_mass_kg=m.total_mass)
    if as_json:
        emit_json(result)
    elif result["ok"]:
        click.echo(
            f"{file}: ok ({_plural(m.dof, 'joint')}, {_plural(m.n_segments, 'segment')}, "
            f"{m.total_mass:.4g} kg)"
        )
    else:
        for p in result["problems"]:
            click.echo(f"{prefix}: {one_line(p)}")
    if not result["ok"]:
        ctx.exit(EXIT_BAD_INPUT)


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


@model_group.command("export")
@click.argument("model", metavar="MODEL")
@click.option(
    "--urdf",
    "urdf_path",
    required=True,
    type=click.Path(dir_okay=False, writable=False),
    metavar="FILE",
    help="Write the model as URDF (hydrodynamic data in a <hydroarm> extension).",
)
@json_option
def model_export(model: str, urdf_path: str, as_json: bool) -> None:
    """Convert a model to another format (URDF)."""
    from hydroarm import export_urdf

    m = load(model)
    try:
        export_urdf(m, urdf_path)
    except OSError as e:  # name the target, not the temporary file of an atomic write
        raise click.FileError(urdf_path, hint=e.strerror or str(e)) from None
    if as_json:
        emit_json({"urdf": urdf_path, "model": m.name, "dof": m.dof})
    else:
        click.echo(f"wrote {urdf_path}")
