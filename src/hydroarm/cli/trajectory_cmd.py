"""``hydroarm trajectory``: the paper's Table I (``--paper``) or a point-to-point trajectory."""

from __future__ import annotations

import math
import unicodedata
from pathlib import Path

import click
import numpy as np

from hydroarm.cli.core import PROG, cli, emit_json, joint_vector, json_option, load

DEFAULT_OUT = "hydroarm-out"


def _out_dir(out: str | None) -> Path:
    return Path(out if out is not None else DEFAULT_OUT)


def _width(s: str) -> int:
    """Visible width: combining marks (the dots of θ̇, θ̈) take no column."""
    return sum(1 for ch in s if not unicodedata.combining(ch))


def _echo_table(header: list[str], rows: list[list[str]], indent: str = "  ") -> None:
    table = [header, *rows]
    widths = [max(_width(r[i]) for r in table) for i in range(len(header))]
    for r in table:
        cells = [c + " " * (w - _width(c)) for c, w in zip(r, widths, strict=True)]
        click.echo((indent + "  ".join(cells)).rstrip())


def _warn(msg: str) -> None:
    click.echo(f"{PROG}: warning: {msg}", err=True)


# --------------------------------------------------------------------------------------------
# --paper


def _paper(out: Path, svg: bool, samples: int, as_json: bool) -> None:
    from hydroarm.trajectory.paper import (
        QUANTITIES,
        errata,
        format_pi,
        paper_table,
        paper_trajectory,
    )
    from hydroarm.viz.plots import plot_joint_trajectories

    tables = {v: paper_table(v) for v in ("text", "table")}
    errs = errata()
    t = np.linspace(0.0, float(tables["text"].tf), samples)
    main, ref = paper_trajectory("text").sample(t), paper_trajectory("table").sample(t)
    paths = plot_joint_trajectories(
        t,
        *main,
        out,
        formats=("png", "svg") if svg else ("png",),
        reference=tuple(ref),
        label=r"text, $\theta_{3f} = -\pi/6$",
        reference_label=r"Table I, $\theta_{3f} = +\pi/6$",
    )
    figures = [str(p) for p in paths]
    if as_json:
        emit_json(
            {
                "scenario": "trajectory",
                "source": "Table I, Section III (eq. 2-5): cubic, zero end velocities",
                "tf_s": int(tables["text"].tf),
                "variants": {v: tab.to_dict() for v, tab in tables.items()},
                "errata": [e.to_dict() for e in errs],
                "figures": figures,
            }
        )
        return
    text = tables["text"]
    click.echo("Table I: the cubic θ(t) = a0 + a1·t + a2·t² + a3·t³ of eq. (5), θ̇(0) = θ̇(tf) = 0")
    click.echo(f"θ0 = ({', '.join(format_pi(x) for x in text.theta0)}), tf = {text.tf} s")
    headers = ["joint"] + [f"{sym} ({unit})" for _, sym, unit in QUANTITIES]
    titles = {
        "text": "as the text says (hydroarm's default)",
        "table": "as Table I's row 3 is computed",
    }
    for v, tab in tables.items():
        ends = ", ".join(
            ("+" if v == "table" and i == 2 else "") + format_pi(x)
            for i, x in enumerate(tab.thetaf)
        )
        click.echo("")
        click.echo(f"θf = ({ends}): {titles[v]}")
        rows = [[str(r.joint), *cells] for r, cells in zip(tab.rows, tab.pretty(), strict=True)]
        _echo_table(headers, rows)
        if tab.differences:
            click.echo("  differs from the printed table:")
            for d in tab.differences:
                click.echo(f"    {d.describe()}")
        else:
            click.echo("  matches the printed table")
    click.echo("")
    click.echo("Errata:")
    for i, e in enumerate(errs, start=1):
        click.echo(f"  {i}. {e.where}: printed {e.printed}; correct {e.correct}.")
        click.echo(f"     hydroarm {e.hydroarm}.")
    click.echo("")
    for p in figures:
        click.echo(f"wrote {p}")


# --------------------------------------------------------------------------------------------
# MODEL --q0 --qf --tf


def _general(
    model: str,
    q0s: str | None,
    qfs: str | None,
    tf: float | None,
    kind: str,
    samples: int,
    deg: bool,
    out: Path,
    svg: bool,
    csv: bool,
    as_json: bool,
) -> None:
    from hydroarm.fileio import write_atomic
    from hydroarm.trajectory.base import TrajectoryError, check_duration
    from hydroarm.trajectory.polynomial import cubic, quintic
    from hydroarm.trajectory.scaling import peaks
    from hydroarm.viz.plots import plot_joint_trajectories

    missing = [n for n, v in (("--q0", q0s), ("--qf", qfs), ("--tf", tf)) if v is None]
    if missing:
        raise click.UsageError(f"MODEL needs {', '.join(missing)} (or use --paper alone)")
    tf = check_duration(tf, "--tf")
    m = load(model)
    revolute = m.packed.joint_type == 0
    ends = {name: joint_vector(text, name, m, deg) for name, text in (("--q0", q0s), ("--qf", qfs))}
    for name, v in ends.items():
        for j, x in zip(m.joints, v, strict=True):
            if not (j.lower <= x <= j.upper):
                lo, hi, u = j.lower, j.upper, "rad" if j.type == "revolute" else "m"
                if deg and j.type == "revolute":
                    x, lo, hi, u = (*np.rad2deg([x, lo, hi]), "deg")
                raise TrajectoryError(
                    f"{name}: {j.name} = {x:.6g} {u} is outside its limits [{lo:.6g}, {hi:.6g}] {u}"
                )
    make = cubic if kind == "cubic" else quintic
    traj = make(ends["--q0"], ends["--qf"], tf)
    coeffs = traj.coefficients
    vpeak, vt = peaks(traj, 1)
    apeak, at = peaks(traj, 2)
    vlim = np.array([j.velocity_limit for j in m.joints])
    warnings = [
        f"{j.name} peaks at {vpeak[i]:.6g} {'rad/s' if revolute[i] else 'm/s'}, above its "
        f"velocity limit {vlim[i]:.6g}"
        for i, j in enumerate(m.joints)
        if vpeak[i] > vlim[i]
    ]
    unit = "rad" if revolute.all() else ("m" if not revolute.any() else "rad or m")
    t = np.linspace(0.0, traj.duration, samples)
    q, qd, qdd = traj.sample(t)
    names = [j.name for j in m.joints]
    paths = plot_joint_trajectories(
        t,
        q,
        qd,
        qdd,
        out,
        names=names,
        title_prefix=f"{m.name}, {kind}, $t_f$ = {traj.duration:g} s: ",
        formats=("png", "svg") if svg else ("png",),
        fig_numbers=None,
        unit=unit,
        velocity_limits=vlim,
    )
    figures = [str(p) for p in paths]
    csv_path = None
    if csv:
        cols = (
            ["t_s"]
            + [f"q_{n}" for n in names]
            + [f"qd_{n}" for n in names]
            + [f"qdd_{n}" for n in names]
        )
        table = np.column_stack([t, q, qd, qdd])
        lines = [",".join(cols)] + [",".join(f"{x:.17g}" for x in row) for row in table]
        csv_path = str(out / "trajectory.csv")
        write_atomic(csv_path, "\n".join(lines) + "\n")
    for w in warnings:
        _warn(w)
    peaks = [
        {
            "joint": names[i],
            "velocity_max": vpeak[i],
            "t_velocity_max_s": vt[i],
            "velocity_limit": vlim[i],
            "within_velocity_limit": bool(vpeak[i] <= vlim[i]),
            "acceleration_max": apeak[i],
            "t_acceleration_max_s": at[i],
        }
        for i in range(m.dof)
    ]
    if as_json:
        emit_json(
            {
                "model": m.name,
                "kind": kind,
                "tf_s": traj.duration,
                "q0": ends["--q0"],
                "qf": ends["--qf"],
                "coefficients": coeffs,
                "peaks": peaks,
                "samples": samples,
                "figures": figures,
                "csv": csv_path,
                "warnings": warnings,
            }
        )
        return
    n, k = coeffs.shape
    click.echo(
        f"{m.name}: {kind} from q0 to qf in {traj.duration:g} s, zero end velocities"
        + (" and accelerations" if kind == "quintic" else "")
    )
    click.echo(f"coefficients ({n}, {k}), lowest order first: q(t) = c0 + c1·t + c2·t² + …")
    _echo_table(
        ["joint", "q0", "qf", *[f"c{i}" for i in range(k)]],
        [
            [names[i], f"{ends['--q0'][i]:.6g}", f"{ends['--qf'][i]:.6g}"]
            + [f"{c:.6g}" for c in coeffs[i]]
            for i in range(n)
        ],
    )
    click.echo("peaks (SI: rad, rad/s, rad/s²; m for prismatic joints)")
    _echo_table(
        ["joint", "|q̇|max", "at t (s)", "limit", "", "|q̈|max", "at t (s)"],
        [
            [
                names[i],
                f"{vpeak[i]:.6g}",
                f"{vt[i]:.4g}",
                f"{vlim[i]:.6g}" if math.isfinite(vlim[i]) else "none",
                "ok" if vpeak[i] <= vlim[i] else "OVER",
                f"{apeak[i]:.6g}",
                f"{at[i]:.4g}",
            ]
            for i in range(n)
        ],
    )
    for p in [*figures, *([csv_path] if csv_path else [])]:
        click.echo(f"wrote {p}")


# --------------------------------------------------------------------------------------------


@cli.command("trajectory")
@click.argument("model", metavar="[MODEL]", required=False)
@click.option("--paper", is_flag=True, help="The paper's Table I and Figs 4-6 (no MODEL).")
@click.option("--q0", "q0s", metavar="NUMS", help='Start position, e.g. "0,-pi/2,0".')
@click.option("--qf", "qfs", metavar="NUMS", help='End position, e.g. "pi/3 pi/2 -0.5236".')
@click.option("--tf", type=float, metavar="SECONDS", help="Duration (s).")
@click.option(
    "--kind",
    type=click.Choice(["cubic", "quintic"]),
    default="cubic",
    show_default=True,
    help="Cubic (zero end velocities, the paper's eq. 5) or quintic (zero end velocities "
    "and accelerations).",
)
@click.option(
    "--samples",
    type=click.IntRange(min=2),
    default=501,
    show_default=True,
    help="Samples over [0, tf] for the figures and the CSV.",
)
@click.option("--deg", is_flag=True, help="--q0/--qf of revolute joints are in degrees.")
@click.option(
    "--out",
    type=click.Path(file_okay=False),
    metavar="DIR",
    help=f"Directory for the figures (and CSV); created if needed. Default ./{DEFAULT_OUT}/.",
)
@click.option("--svg", is_flag=True, help="Write SVG figures too (PNG always).")
@click.option("--csv", is_flag=True, help="Also write DIR/trajectory.csv (t, q, q̇, q̈; SI).")
@json_option
def trajectory(
    model: str | None,
    paper: bool,
    q0s: str | None,
    qfs: str | None,
    tf: float | None,
    kind: str,
    samples: int,
    deg: bool,
    out: str | None,
    svg: bool,
    csv: bool,
    as_json: bool,
) -> None:
    """Joint trajectories and their figures (position, velocity, acceleration).

    \b
    hydroarm trajectory --paper [--out DIR] [--svg] [--json]
        The paper's Table I exactly, as multiples of pi, for the text's
        theta3f = -pi/6 and the table's +pi/6, with the errata; writes Figs 4-6.
    hydroarm trajectory MODEL --q0 NUMS --qf NUMS --tf SECONDS [--kind quintic]
        A point-to-point trajectory for MODEL: coefficients, peak velocity and
        acceleration per joint against the velocity limit; writes the figures.

    NUMS are numbers separated by commas or spaces, one per joint, in rad (m for
    prismatic joints) or in degrees with --deg: "0,-1.5708,0" or "0 -pi/2 0"
    (pi and fractions of it are understood; nothing is evaluated).
    A q0 or qf outside the model's joint limits is an error; a peak velocity above
    the limit is a warning.
    """
    if paper:
        given = [
            n
            for n, v in (
                ("MODEL", model),
                ("--q0", q0s),
                ("--qf", qfs),
                ("--tf", tf),
                ("--csv", csv or None),
                ("--deg", deg or None),
            )
            if v is not None
        ]
        if given:
            raise click.UsageError(f"--paper takes no {', '.join(given)}")
        _paper(_out_dir(out), svg, samples, as_json)
        return
    if model is None:
        raise click.UsageError("give MODEL with --q0, --qf and --tf, or --paper")
    _general(model, q0s, qfs, tf, kind, samples, deg, _out_dir(out), svg, csv, as_json)


__all__ = ["trajectory"]
