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
