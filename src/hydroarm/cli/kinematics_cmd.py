"""``hydroarm fk`` and ``hydroarm ik``: forward and inverse kinematics from the command line."""

from __future__ import annotations

import click
import numpy as np

from hydroarm.cli.core import cli, emit_json, joint_vector, json_option, load
from hydroarm.spatial import matrix_to_rpy

_Q_HELP = (
    "Joint values, comma- or space-separated: rad (m for prismatic joints), or degrees with "
    "--deg. pi is understood: --q '0,-pi/2,0'."
)


def _fmt(v, digits: int = 6) -> str:
    from hydroarm.cli.tables import vec

    return vec(v, digits)


def _table(title: str, columns: list[str], rows: list[list[str]]) -> None:
    from rich.table import Table

    from hydroarm.cli.tables import make_console

    t = Table(title=title, title_justify="left")
    for c in columns:
        t.add_column(c)
    for r in rows:
        t.add_row(*r)
    make_console().print(t)


@cli.command("fk")
@click.argument("model", metavar="MODEL")
@click.option("--q", "q_text", required=True, metavar="Q", help=_Q_HELP)
@click.option("--deg", is_flag=True, help="Revolute joint values are in degrees.")
@json_option
def fk_command(model: str, q_text: str, deg: bool, as_json: bool) -> None:
    """Forward kinematics: tool pose, link frames and centres of mass in the base frame."""
    from hydroarm.kinematics import com_positions, fk, link_poses

    m = load(model)
    q = joint_vector(q_text, "--q", m, deg)
    T = fk(m, q)
    Ts = link_poses(m, q)
    C = com_positions(m, q)
    rpy = matrix_to_rpy(T[:3, :3])
    if as_json:
        emit_json(
            {
                "model": m.name,
                "q": q,
                "tool": {"matrix": T, "position_m": T[:3, 3], "rpy_rad": rpy},
                "links": [
                    {
                        "name": lk.name,
                        "matrix": Ts[i],
                        "origin_m": Ts[i, :3, 3],
                        "com_m": C[i],
                    }
                    for i, lk in enumerate(m.links)
                ],
            }
        )
        return
    click.echo(f"{m.name}: q = {_fmt(q)}")
    click.echo(f"tool position [m]  {_fmt(T[:3, 3])}")
    click.echo(f"tool rpy [deg]     {_fmt(np.rad2deg(rpy))}")
    click.echo("tool pose (base frame):")
    for row in T:
        click.echo("  " + "  ".join(f"{x:+.6f}" for x in np.where(np.abs(row) < 1e-12, 0, row)))
    _table(
        "Link frames and centres of mass (base frame)",
        ["link", "origin [m]", "z-axis", "CoM [m]"],
        [
            [lk.name, _fmt(Ts[i, :3, 3]), _fmt(Ts[i, :3, 2], 4), _fmt(C[i])]
            for i, lk in enumerate(m.links)
        ],
    )


@cli.command("ik")
@click.argument("model", metavar="MODEL")
@click.option(
    "--target",
    nargs=3,
    required=True,
    metavar="X Y Z",
    help="Tool position in the base frame (m); numbers or pi expressions.",
)
@click.option(
    "--rpy",
    nargs=3,
    default=None,
    metavar="R P Y",
    help="Also the tool orientation, roll-pitch-yaw (rad, or degrees with --deg): a full pose.",
)
@click.option(
    "--method",
    type=click.Choice(["auto", "closed-form", "numeric"]),
    default="auto",
    show_default=True,
    help="auto: the closed form where the arm's structure has one, else numeric.",
)
@click.option("--q0", "q0_text", default=None, metavar="Q", help="Initial guess / preferred q.")
@click.option("--deg", is_flag=True, help="--rpy, --q0 and the printed angles in degrees.")
@click.option("--seed", default=0, show_default=True, help="Seed of the numeric restarts.")
@json_option
def ik_command(model, target, rpy, method, q0_text, deg, seed, as_json) -> None:
    """Inverse kinematics: every solution for a tool position (or pose), labelled."""
    from hydroarm.cli.core import parse_number
    from hydroarm.kinematics.ik import ik
    from hydroarm.spatial import rpy_to_matrix, transform

    m = load(model)
    p = np.array([parse_number(x, "--target") for x in target])
    goal = p
    if rpy is not None:
        angles = np.array([parse_number(x, "--rpy") for x in rpy])
        goal = transform(rpy_to_matrix(np.deg2rad(angles) if deg else angles), p)
    q0 = joint_vector(q0_text, "--q0", m, deg) if q0_text is not None else None
    sols = ik(m, goal, method=method, q0=q0, seed=seed)
    if as_json:
        emit_json(
            {
                "model": m.name,
                "target": goal,
                "solutions": [
                    {
                        "branch": s.branch,
                        "q": s.q,
                        "residual": s.residual,
                        "iterations": s.iterations,
                        "success": s.success,
                        "singular": s.singular,
                    }
                    for s in sols
                ],
            }
        )
        return
    unit = "deg" if deg else "rad"
    rev = m.packed.joint_type == 0
    rows = []
    for s in sols:
        q = np.where(rev, np.rad2deg(s.q), s.q) if deg else s.q
        rows.append(
            [
                s.branch,
                _fmt(q),
                f"{s.residual:.3g}",
                str(s.iterations),
                "yes" if s.success else "NO",
                "yes" if s.singular else "",
            ]
        )
    _table(
        f"{m.name}: {len(sols)} solution(s) for target {_fmt(p)} m",
        ["branch", f"q [{unit}]", "residual", "iterations", "success", "singular"],
        rows,
    )
