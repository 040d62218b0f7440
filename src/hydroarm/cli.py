"""The ``hydroarm`` command line (click).

Layout: the root group :data:`cli` holds command groups (``model``) and, later, commands
(``fk``, ``ik``, ``trajectory``, ``dynamics``, ``simulate``). A new command is a function
decorated with ``@cli.command()`` (or ``@model.command()``) and ``@json_option``; it loads
models with :func:`load`, prints JSON with :func:`emit_json` and raises HydroarmError (or a
click exception) for bad input. :class:`HydroarmGroup` turns every such error into one line on
stderr, ``hydroarm: error: <message>``, exit status 2 for usage errors and 1 for bad input.

Import stays light: rich (tables) loads only when a command renders them.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import Any, NoReturn

import click
import numpy as np

from hydroarm import __version__
from hydroarm.errors import HydroarmError, ModelError
from hydroarm.model.model import Body, Joint, Model, Segment
from hydroarm.spatial import matrix_to_rpy

PROG = "hydroarm"
#: Exit statuses.
EXIT_OK, EXIT_BAD_INPUT, EXIT_USAGE = 0, 1, 2

# --------------------------------------------------------------------------------------------
# Error handling


def _one_line(text: str) -> str:
    return "; ".join(line.strip() for line in str(text).splitlines() if line.strip())


def error_message(exc: BaseException) -> str:
    """The one-line message ``hydroarm: error: ...`` shows for an expected error."""
    if isinstance(exc, ModelError):
        prefix = f"{exc.source}: " if exc.source else ""
        if not exc.problems:
            return prefix + "invalid model"
        msg = prefix + _one_line(exc.problems[0])
        if len(exc.problems) > 1:
            where = exc.source or "FILE"
            msg += f" (+{len(exc.problems) - 1} more; run '{PROG} model check {where}')"
        return msg
    if isinstance(exc, click.exceptions.UsageError):
        msg = _one_line(exc.format_message())
        if exc.ctx is not None:
            msg += f" (try '{exc.ctx.command_path} --help')"
        return msg
    if isinstance(exc, click.ClickException):
        return _one_line(exc.format_message())
    if isinstance(exc, click.exceptions.Abort):
        return "aborted"
    if isinstance(exc, OSError):
        what = exc.strerror or str(exc) or type(exc).__name__
        name = exc.filename
        return _one_line(f"{name}: {what}" if name is not None else what)
    return _one_line(str(exc)) or type(exc).__name__


def _fail(exc: BaseException, code: int) -> int:
    click.echo(f"{PROG}: error: {error_message(exc)}", err=True)
    return code


_NoArgsIsHelpError = getattr(click.exceptions, "NoArgsIsHelpError", None)


class HydroarmGroup(click.Group):
    """The root group: runs click in non-standalone mode and reports errors in one line."""

    def main(  # type: ignore[override]
        self,
        args=None,
        prog_name: str | None = None,
        complete_var: str | None = None,
        standalone_mode: bool = True,
        **extra: Any,
    ) -> int:
        code = self._guarded_main(args, prog_name, complete_var, **extra)
        if standalone_mode:
            sys.exit(code)
        return code

    def _guarded_main(self, args, prog_name, complete_var, **extra) -> int:
        try:
            rv = super().main(args, prog_name or PROG, complete_var, standalone_mode=False, **extra)
        except click.exceptions.UsageError as e:
            if _NoArgsIsHelpError is not None and isinstance(e, _NoArgsIsHelpError):
                e.show()  # a group without its subcommand: the help text, as click does
                return EXIT_USAGE
            return _fail(e, EXIT_USAGE)
        except click.ClickException as e:
            return _fail(e, e.exit_code or EXIT_BAD_INPUT)
        except click.exceptions.Abort as e:
            return _fail(e, EXIT_BAD_INPUT)
        except HydroarmError as e:
            return _fail(e, EXIT_BAD_INPUT)
        except OSError as e:
            return _fail(e, EXIT_BAD_INPUT)
        # click returns ctx.exit(n)'s n, or the command's return value: commands return None
        return rv if isinstance(rv, int) and not isinstance(rv, bool) else EXIT_OK


# --------------------------------------------------------------------------------------------
# Helpers for commands

json_option = click.option(
    "--json",
    "as_json",
    is_flag=True,
    help="Print one JSON document to stdout (SI units, radians) instead of tables.",
)


def emit_json(obj: Any) -> None:
    """Print ``obj`` as one JSON document on stdout (numpy values and ±inf converted)."""
    click.echo(json.dumps(jsonable(obj), indent=2, allow_nan=False, ensure_ascii=False))


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy arrays/scalars made plain and non-finite floats made None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, bool | np.bool_):
        return bool(obj)
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(obj) else None
    return obj


def load(model: str) -> Model:
    """The model behind a MODEL argument (built-in name, .toml or .urdf path)."""
    from hydroarm import load_model

    return load_model(model)


# --------------------------------------------------------------------------------------------
# Model summary (the data ``model show`` prints, as tables or JSON)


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


def model_summary(model: Model) -> dict:
    """Everything ``hydroarm model show`` prints, as plain JSON-ready data.

    SI units and radians; keys carry their unit where it helps (``mass_kg``, ``alpha_rad``);
    joint limits, friction and motor values are in the units of the joint's ``units`` entry
    (rad or m); absent (infinite) limits are None.
    """
    links = []
    for j, b in zip(model.joints, model.links, strict=True):
        links.append({**_body_summary(b), "joint": j.name})
    return {
        "name": model.name,
        "description": model.description,
        "source": model.source,
        "dof": model.dof,
        "n_segments": model.n_segments,
        "total_mass_kg": model.total_mass,
        "joints": [_joint_summary(j) for j in model.joints],
        "links": links,
        "base": _pose(model.base),
        "tool": _pose(model.tool),
        "payload": None if model.payload is None else _body_summary(model.payload),
    }


# --------------------------------------------------------------------------------------------
# Commands


@click.group(PROG, cls=HydroarmGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(
    __version__, "-V", "--version", prog_name=PROG, message="%(prog)s %(version)s"
)
def cli() -> None:
    """hydroarm: models, kinematics and dynamics of underwater robot arms.

    MODEL arguments are a built-in name (seed) or a .toml or .urdf file.
    """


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
    from hydroarm.viz_text import print_model_summary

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
            click.echo(f"{prefix}: {_one_line(p)}")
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


def main(argv: list[str] | None = None) -> NoReturn:
    """Entry point of the ``hydroarm`` script and ``python -m hydroarm``: runs the command
    line on ``argv`` (default: sys.argv[1:]) and exits with its status."""
    cli.main(args=argv, prog_name=PROG)
    raise AssertionError("unreachable: click's standalone main exits")  # pragma: no cover


if __name__ == "__main__":  # pragma: no cover
    main()
