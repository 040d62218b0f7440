"""``hydroarm derive``: the closed-form M(q), C(q, q̇), G(q) and τ of a model, with SymPy.

SymPy loads only when the command runs (hydroarm.dynamics.symbolic).
"""

from __future__ import annotations

import json
from typing import Any

import click

from hydroarm.cli.core import cli, emit_json, json_option, jsonable, load


def _document(sd: Any) -> dict:
    """The --json document: every expression as an exact SymPy string (``sympy.sympify``
    reads it back)."""
    import sympy as sp

    n = sd.dof
    return {
        "model": sd.model_name,
        "dof": n,
        "joint_types": list(sd.joint_types),
        "q": [str(s) for s in sd.q],
        "qd": [str(s) for s in sd.qd],
        "qdd": [str(s) for s in sd.qdd],
        "gravity": list(sd.gravity),
        "friction": sd.friction,
        "simplified": sd.simplified,
        "parameters": {str(k): v for k, v in sd.parameters.items()},
        "M": [[sp.sstr(sd.M[j, k]) for k in range(n)] for j in range(n)],
        "C": [[sp.sstr(sd.C[j, k]) for k in range(n)] for j in range(n)],
        "G": [sp.sstr(sd.G[j]) for j in range(n)],
        "tau": [sp.sstr(sd.tau[j]) for j in range(n)],
        "seconds": sd.seconds,
    }


@cli.command("derive")
@click.argument("model", metavar="[MODEL]", default="seed")
@click.option("--latex", "as_latex", is_flag=True, help="Print LaTeX (align* environments).")
@click.option(
    "--out",
    "out_path",
    type=click.Path(dir_okay=False, writable=True),
    default=None,
    metavar="FILE",
    help="Write the output (text, LaTeX or JSON) to FILE, atomically, instead of stdout.",
)
@click.option(
    "--simplify/--no-simplify",
    default=True,
    show_default=True,
    help="Trigonometric simplification of every entry (off: faster, longer expressions).",
)
@click.option(
    "--digits",
    type=click.IntRange(0, 30),
    default=6,
    show_default=True,
    help="Significant digits of the printed numbers; 0 prints exact rationals. "
    "(JSON is always exact.)",
)
@click.option(
    "--symbolic-parameters",
    "symbolic",
    is_flag=True,
    help="Keep masses m_i, CoM c_xi…, inertias I_xxi…, DH lengths d_i, a_i and g as symbols.",
)
@click.option("--friction", is_flag=True, help="Add the joint friction b qd + Fc tanh(qd/eps).")
@json_option
def derive_command(
    model: str,
    as_latex: bool,
    out_path: str | None,
    simplify: bool,
    digits: int,
    symbolic: bool,
    friction: bool,
    as_json: bool,
) -> None:
    """Derive the closed-form dynamics of MODEL (default: seed) with SymPy, as the paper
    does in MATLAB: mass matrix M(q), Coriolis matrix C(q, qd) (Christoffel), gravity
    torques G(q) and tau = M qdd + C qd + G.

    Gravity is (0, 0, -9.81) m/s² in the arm's mounting frame. Joint symbols: q1..qn,
    qd1..qdn, qdd1..qddn (rad or m); in LaTeX θ_i, θ̇_i, θ̈_i for revolute joints.
    """
    if as_json and as_latex:
        raise click.UsageError("--json and --latex exclude each other")
    from hydroarm.dynamics.symbolic import derive_dynamics

    m = load(model)
    sd = derive_dynamics(m, simplify=simplify, friction=friction, symbolic_parameters=symbolic)
    if as_json:
        if out_path is None:
            emit_json(_document(sd))
            return
        doc = jsonable(_document(sd))
        text = json.dumps(doc, indent=2, allow_nan=False, ensure_ascii=False) + "\n"
    elif as_latex:
        text = sd.latex(digits or None)
    else:
        text = sd.text(digits or None)
    if out_path is None:
        click.echo(text, nl=False)
        return
    from hydroarm.fileio import write_atomic

    write_atomic(out_path, text)
    click.echo(f"wrote {out_path} ({m.name}, {m.dof} DOF, derived in {sd.seconds:.2f} s)", err=True)
