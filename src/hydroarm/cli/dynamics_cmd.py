"""``hydroarm dynamics``: τ, M, C q̇ and G at one state, in vacuum or in a fluid."""

from __future__ import annotations

import click
import numpy as np

from hydroarm.cli.core import cli, emit_json, joint_vector, json_option, load, parse_vector

_STATE_HELP = (
    "{what}, comma- or space-separated, one per joint: {units}; degrees with --deg for revolute "
    "joints. pi is understood. Default: zeros."
)
ENVIRONMENTS = ("vacuum", "air", "seawater", "freshwater")


def environment_from_options(name: str, temperature: float | None, current: str | None):
    """The Environment that --env, --temperature and --current describe (None for vacuum
    without options)."""
    from hydroarm.hydro.environment import Environment

    kwargs = {}
    if temperature is not None:
        if name not in ("seawater", "freshwater"):
            raise click.BadParameter("--temperature needs --env seawater or freshwater")
        kwargs["temperature_c"] = temperature
    if current is not None:
        u = parse_vector(current, "--current")
        if u.shape != (3,):
            raise click.BadParameter(f"--current needs 3 numbers (m/s, world), got {u.size}")
        kwargs["current"] = tuple(u)
    if name == "vacuum" and not kwargs:
        return None
    return getattr(Environment, name)(**kwargs)


def _matrix_lines(M: np.ndarray) -> list[str]:
    return ["  " + "  ".join(f"{x:+.6e}" for x in row) for row in M]


@cli.command("dynamics")
@click.argument("model", metavar="MODEL")
@click.option(
    "--q",
    "q_text",
    default=None,
    metavar="Q",
    help=_STATE_HELP.format(what="Joint positions", units="rad (m for prismatic joints)"),
)
@click.option(
    "--qd",
    "qd_text",
    default=None,
    metavar="QD",
    help=_STATE_HELP.format(what="Joint velocities", units="rad/s (m/s)"),
)
@click.option(
    "--qdd",
    "qdd_text",
    default=None,
    metavar="QDD",
    help=_STATE_HELP.format(what="Joint accelerations", units="rad/s² (m/s²)"),
)
@click.option("--deg", is_flag=True, help="Revolute joint values are in degrees (and °/s, °/s²).")
@click.option(
    "--env",
    "env_name",
    type=click.Choice(ENVIRONMENTS),
    default="vacuum",
    show_default=True,
    help="The fluid around the arm.",
)
@click.option("--temperature", type=float, default=None, help="Water temperature (°C).")
@click.option(
    "--current", default=None, metavar="U", help="Uniform current (m/s, world): 'ux,uy,uz'."
)
@click.option("--breakdown", is_flag=True, help="Also print τ split by physical effect.")
@click.option("--no-friction", is_flag=True, help="Leave the joint friction out of τ.")
@json_option
def dynamics_command(
    model: str,
    q_text: str | None,
    qd_text: str | None,
    qdd_text: str | None,
    deg: bool,
    env_name: str,
    temperature: float | None,
    current: str | None,
    breakdown: bool,
    no_friction: bool,
    as_json: bool,
) -> None:
    """Inverse dynamics at one state: joint torques τ, mass matrix M(q), velocity terms C q̇ and
    the gravity (and buoyancy) torques G(q); in a fluid, with --breakdown, τ by effect.

    τ = M q̈ + C q̇ + G + (drag, current and friction terms); in a fluid M includes the added
    mass and C its still-water velocity terms.
    """
    import hydroarm
    from hydroarm.hydro.environment import environment_fields

    m = load(model)
    zeros = "0," * m.dof
    q = joint_vector(q_text or zeros, "--q", m, deg)
    qd = joint_vector(qd_text or zeros, "--qd", m, deg)
    qdd = joint_vector(qdd_text or zeros, "--qdd", m, deg)
    env = environment_from_options(env_name, temperature, current)
    friction = not no_friction
    tau = hydroarm.inverse_dynamics(m, q, qd, qdd, env=env, friction=friction)
    M = hydroarm.mass_matrix(m, q, env=env)
    Cqd = hydroarm.coriolis_matrix(m, q, qd, env=env) @ qd
    G = hydroarm.gravity_torque(m, q, env=env)
    parts = None
    if breakdown:
        parts = hydroarm.hydro_breakdown(
            m,
            q,
            qd,
            qdd,
            env if env is not None else hydroarm.Environment.vacuum(),
            friction=friction,
        )
    units = ["N" if j.type == "prismatic" else "N·m" for j in m.joints]
    if as_json:
        doc = {
            "model": m.name,
            **environment_fields(env),
            "q": q,
            "qd": qd,
            "qdd": qdd,
            "friction": friction,
            "tau": tau,
            "M": M,
            "C_qd": Cqd,
            "G": G,
            "units": units,
        }
        if parts is not None:
            doc["breakdown"] = parts.as_dict()
        emit_json(doc)
        return
    from hydroarm.cli.tables import vec

    click.echo(f"{m.name} in {environment_fields(env)['environment']}")
    click.echo(f"q   = {vec(q)}")
    click.echo(f"qd  = {vec(qd)}")
    click.echo(f"qdd = {vec(qdd)}")
    click.echo(f"tau [{', '.join(units)}] = {vec(tau)}" + ("" if friction else " (no friction)"))
    click.echo(f"C(q, qd) qd = {vec(Cqd)}")
    click.echo(f"G(q)        = {vec(G)}")
    click.echo("M(q):")
    for line in _matrix_lines(M):
        click.echo(line)
    if parts is not None:
        from hydroarm.plant.breakdown import EFFECT_LABELS

        click.echo("tau by effect:")
        for name, value in parts.as_dict().items():
            if name != "total":
                label = EFFECT_LABELS[name]
                note = "" if label == name.replace("_", " ") else f"  ({label})"
                click.echo(f"  {name:<22} {vec(value)}{note}")
        click.echo(f"  {'total':<22} {vec(parts.total)}")
