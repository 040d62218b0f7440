"""The root command group, error handling and helpers shared by every command.

A new command is a function decorated with ``@cli.command()`` and ``@json_option`` in a module
of this package, imported in ``hydroarm/cli/__init__.py``. It loads models with :func:`load`,
prints JSON with :func:`emit_json` and raises a class of hydroarm.errors (or a click exception
for a malformed option) for bad input; :class:`HydroarmGroup` turns every such error into
lines on stderr, ``hydroarm: error: <message>``: a ModelError, ScenarioError or
GripScenarioError with several problems as the file's header line and one indented line per
problem (each naming its key), any other error as its message, a line of it a line (see
error_lines); exit status 2 for usage errors and 1 for everything else (see docs/errors.md). A
warning is one line, ``hydroarm: warning: <message>``, once per command (warning_printer);
other information one line ``hydroarm: <text>`` (note).
"""

from __future__ import annotations

import json
import math
import re
import sys
import warnings
from collections.abc import Callable
from typing import Any

import click
import numpy as np

from hydroarm import __version__
from hydroarm.errors import HydroarmError, ModelError, ScenarioError
from hydroarm.model.model import Model

PROG = "hydroarm"
#: Exit statuses.
EXIT_OK, EXIT_BAD_INPUT, EXIT_USAGE = 0, 1, 2

# --------------------------------------------------------------------------------------------
# Error handling


def one_line(text: str) -> str:
    return "; ".join(line.strip() for line in str(text).splitlines() if line.strip())


def error_message(exc: BaseException) -> str:
    """An expected error in one line: a ModelError as its first problem and a count of the
    others, any other error as its message (see error_lines for what the command prints)."""
    if isinstance(exc, ModelError):
        prefix = f"{exc.source}: " if exc.source else ""
        if not exc.problems:
            return prefix + "invalid model"
        msg = prefix + one_line(exc.problems[0])
        if len(exc.problems) > 1:
            where = exc.source or "FILE"
            msg += f" (+{len(exc.problems) - 1} more; run '{PROG} model check {where}')"
        return msg
    if isinstance(exc, click.exceptions.UsageError):
        msg = one_line(exc.format_message())
        if exc.ctx is not None:
            msg += f" (try '{exc.ctx.command_path} --help')"
        return msg
    if isinstance(exc, click.ClickException):
        return one_line(exc.format_message())
    if isinstance(exc, click.exceptions.Abort):
        return "aborted"
    if isinstance(exc, OSError):
        what = exc.strerror or str(exc) or type(exc).__name__
        name = exc.filename
        return one_line(f"{name}: {what}" if name is not None else what)
    return one_line(str(exc)) or type(exc).__name__


#: At most this many problems of one error are printed (one line each); the rest are counted.
MAX_PROBLEM_LINES = 20


def error_lines(exc: BaseException) -> list[str]:
    """The lines the command prints for an expected error; the first is printed after
    ``hydroarm: error: ``, the others as they are (indented). A ModelError, ScenarioError or
    GripScenarioError with one problem is one line, the file and the problem; with several,
    the file as a header line and one indented line per problem (at most MAX_PROBLEM_LINES,
    then a count of the rest). Any other error is its message, a line of it a line."""
    if not isinstance(exc, ModelError | ScenarioError):
        first, *rest = _message_lines(exc)
        return [first, *(f"  {line}" for line in rest)]
    prefix = f"{exc.source}: " if exc.source else ""
    if not exc.problems:
        return [prefix + ("invalid model" if isinstance(exc, ModelError) else "invalid scenario")]
    if len(exc.problems) == 1:
        return [prefix + one_line(exc.problems[0])]
    what = "model" if isinstance(exc, ModelError) else "scenario"
    lines = [f"{exc.source}:" if exc.source else f"invalid {what}:"]
    lines += [f"  {one_line(p)}" for p in exc.problems[:MAX_PROBLEM_LINES]]
    rest = len(exc.problems) - MAX_PROBLEM_LINES
    if rest > 0:
        more = f"  {rest} more problem{'s' if rest > 1 else ''}"
        if isinstance(exc, ModelError):
            more += f"; run '{PROG} model check {exc.source or 'FILE'}' for all of them"
        lines.append(more)
    return lines


def _message_lines(exc: BaseException) -> list[str]:
    """The lines of an error's message: a HydroarmError's own lines (each a problem), any
    other error in one line (error_message)."""
    if isinstance(exc, HydroarmError):
        lines = [line.strip() for line in str(exc).splitlines() if line.strip()]
        if len(lines) > 1:
            return lines
    return [error_message(exc)]


def _fail(exc: BaseException, code: int) -> int:
    first, *rest = error_lines(exc)
    click.echo(f"{PROG}: error: {first}", err=True)
    for line in rest:
        click.echo(line, err=True)
    return code


def warning_printer() -> Callable[..., None]:
    """A ``warnings.showwarning`` for a command: each warning as one line on stderr,
    ``hydroarm: warning: <message>`` (no file, no source line), once per command; a
    ReynoldsRangeWarning once per correlation and segment (its ``kind`` and ``where``)."""
    seen: set[tuple[Any, ...]] = set()

    def show(message, category, filename, lineno, file=None, line=None) -> None:
        text = one_line(str(message))
        where = getattr(message, "where", None)
        key = (category, getattr(message, "kind", None), where) if where else (category, text)
        if key in seen:
            return
        seen.add(key)
        click.echo(f"{PROG}: warning: {text}", err=True)

    return show


def note(text: str) -> None:
    """One line of information on stderr, ``hydroarm: <text>`` (never on --json's stdout)."""
    click.echo(f"{PROG}: {one_line(text)}", err=True)


_NoArgsIsHelpError = getattr(click.exceptions, "NoArgsIsHelpError", None)


class HydroarmGroup(click.Group):
    """The root group: runs click in non-standalone mode and reports errors (error_lines)."""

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
        with warnings.catch_warnings():
            warnings.showwarning = warning_printer()
            return self._main(args, prog_name, complete_var, **extra)

    def _main(self, args, prog_name, complete_var, **extra) -> int:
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


_NUMBER = r"(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_TOKEN = re.compile(
    rf"^(?P<sign>[+-]?)(?:(?P<num>{_NUMBER})(?P<mul>\*?pi)?|(?P<pi>pi))(?:/(?P<den>{_NUMBER}))?$"
)


def parse_number(token: str, name: str = "value") -> float:
    """A number from the command line: ``1.5``, ``-2e-3``, ``pi``, ``-pi/2``, ``2pi/3``,
    ``2*pi/3``. No expression is evaluated: anything else is a click.BadParameter."""
    m = _TOKEN.match(token.strip().lower().replace("π", "pi"))
    if m is None:
        raise click.BadParameter(
            f"{token!r} is not a number (examples: 0.5, -1e-3, pi/2, -2pi/3)", param_hint=name
        )
    x = float(m["num"]) if m["num"] else 1.0
    if m["mul"] or m["pi"]:
        x *= math.pi
    if m["den"]:
        den = float(m["den"])
        if den == 0.0:
            raise click.BadParameter(f"{token!r} divides by zero", param_hint=name)
        x /= den
    return -x if m["sign"] == "-" else x


def parse_vector(text: str, name: str, n: int | None = None, degrees: bool = False) -> np.ndarray:
    """A vector from a comma- or space-separated list of numbers (see parse_number).

    ``n`` is the required length; ``degrees`` converts the values from degrees to radians.
    """
    tokens = [t for t in re.split(r"[,\s]+", text.strip()) if t]
    if not tokens:
        raise click.BadParameter("expected a list of numbers, got nothing", param_hint=name)
    v = np.array([parse_number(t, name) for t in tokens])
    if n is not None and v.size != n:
        raise click.BadParameter(f"expected {n} values, got {v.size} ({text!r})", param_hint=name)
    return np.deg2rad(v) if degrees else v


def joint_vector(text: str, name: str, model: Model, degrees: bool = False) -> np.ndarray:
    """Joint values for ``model`` from the command line; with ``degrees``, the revolute
    joints' values are converted from degrees (prismatic ones stay in m).

    A wrong count is bad input for this model (InputError, exit 1), naming the model.
    """
    from hydroarm.errors import InputError

    v = parse_vector(text, name)
    if v.size != model.dof:
        raise InputError(
            f"{name} has {v.size} values but model {model.name!r} has {model.dof} joints"
        )
    if degrees:
        v = np.where(model.packed.joint_type == 0, np.deg2rad(v), v)
    return v


@click.group(PROG, cls=HydroarmGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(
    __version__, "-V", "--version", prog_name=PROG, message="%(prog)s %(version)s"
)
def cli() -> None:
    """hydroarm: models, kinematics and dynamics of underwater robot arms.

    MODEL arguments are a built-in name (seed) or a .toml or .urdf file.
    """
