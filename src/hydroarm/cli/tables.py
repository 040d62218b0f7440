"""Text rendering (rich tables) for the command line.

The tables are drawn from the plain data of :func:`hydroarm.cli.model_summary`, so the text and
the ``--json`` output of ``hydroarm model show`` always carry the same information. Angles are
shown in degrees here (the JSON keeps radians).
"""

from __future__ import annotations

import math
import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # rich is imported where a table is drawn: the number helpers stay light
    from rich.console import Console
    from rich.table import Table

#: Width used when stdout is not a terminal (pipes, files, tests) and COLUMNS is unset, so
#: the wide tables are not squeezed to 80 columns.
PIPE_WIDTH = 160


def make_console() -> Console:
    """A console on the current stdout; wide when stdout is not a terminal."""
    from rich.console import Console

    # markup off: "[m]" in headers and brackets in names are text, not rich markup
    console = Console(highlight=False, soft_wrap=False, markup=False, emoji=False)
    if not console.is_terminal and not os.environ.get("COLUMNS"):
        console.width = PIPE_WIDTH
    return console


def num(x: float | None, digits: int = 6) -> str:
    """A number in ``digits`` significant figures; None (an absent limit) as "-"."""
    if x is None:
        return "-"
    x = float(x)
    if not math.isfinite(x):
        return "-"
    if x == 0.0 or abs(x) < 1e-12:
        return "0"
    return f"{x:.{digits}g}"


def deg(x: float | None) -> str:
    """An angle given in rad, shown in degrees."""
    return "-" if x is None else num(math.degrees(x))


def vec(v, digits: int = 6) -> str:
    """A vector as ``(x, y, z)``."""
    return "(" + ", ".join(num(x, digits) for x in v) + ")"


def vec_deg(v) -> str:
    """A vector of angles in rad as ``(a, b, c)`` in degrees."""
    return "(" + ", ".join(deg(x) for x in v) + ")"


def _table(title: str, *columns: str, text_columns: int = 1) -> Table:
    """A table whose first ``text_columns`` columns are left-aligned text, the rest numbers."""
    from rich.table import Table

    t = Table(title=title, title_justify="left", title_style="bold")
    for k, c in enumerate(columns):
        t.add_column(c, justify="left" if k < text_columns else "right", no_wrap=k == 0)
    return t


def _bodies(s: dict) -> list[tuple[str, dict]]:
    out = [(b["name"], b) for b in s["links"]]
    if s["payload"] is not None:
        out.append((f"{s['payload']['name']} [payload]", s["payload"]))
    return out


def drag_text(d: dict) -> str:
    """A segment's drag model in a few words."""
    if d["model"] == "constant":
        return f"constant cd={num(d['cd'], 4)}"
    if d["model"] == "table":
        return f"table ({d.get('source') or 'inline'}, {d['rows']} rows)"
    return d["model"]


def header_table(s: dict) -> Table:
    from rich.table import Table

    t = Table.grid(padding=(0, 2))
    t.add_column(style="bold")
    t.add_column()
    t.add_row("model", s["name"])
    if s["description"]:
        t.add_row("description", s["description"])
    t.add_row("dof", str(s["dof"]))
    t.add_row("total mass", f"{num(s['total_mass_kg'])} kg")
    t.add_row("total volume", f"{num(s['total_volume_m3'], 5)} m³")
    w = s["in_water"]
    t.add_row(
        "weight in water",
        f"{num(w['weight_in_water_N'], 5)} N in {w['environment']} (ρ = "
        f"{num(w['density_kg_m3'])} kg/m³, g = {num(w['gravity_m_s2'])} m/s²: weight "
        f"{num(w['weight_N'], 5)} N, buoyancy {num(w['buoyancy_N'], 5)} N)",
    )
    t.add_row("segments", str(s["n_segments"]))
    t.add_row("source", s["source"] or "-")
    return t


def kinematics_table(s: dict) -> Table:
    joints = s["joints"]
    has_dh = any(j["convention"] in ("dh", "mdh") for j in joints)
    has_origin = any(j["convention"] == "origin" for j in joints)
    cols = ["joint", "type", "convention"]
    if has_dh:
        cols += ["d [m]", "a [m]", "alpha [deg]", "theta offset [deg]"]
    if has_origin:
        cols += ["xyz [m]", "rpy [deg]", "axis"]
    t = _table("Kinematics", *cols, text_columns=3)
    for j in joints:
        row = [j["name"], j["type"], j["convention"]]
        dh = j["convention"] in ("dh", "mdh")
        if has_dh:
            row += (
                [num(j["d_m"]), num(j["a_m"]), deg(j["alpha_rad"]), deg(j["theta_rad"])]
                if dh
                else ["", "", "", ""]
            )
        if has_origin:
            row += (
                [vec(j["xyz_m"]), vec_deg(j["rpy_rad"]), vec(j["axis"], 4)]
                if not dh
                else ["", "", ""]
            )
        t.add_row(*row)
    return t


def inertials_table(s: dict) -> Table:
    t = _table(
        "Inertials (CoM in the link frame; inertia about the CoM, kg·m²)",
        "link",
        "mass [kg]",
        "CoM [m]",
        "Ixx",
        "Iyy",
        "Izz",
        "Ixy",
        "Ixz",
        "Iyz",
    )
    for name, b in _bodies(s):
        I = b["inertia_kg_m2"]
        t.add_row(
            name,
            num(b["mass_kg"]),
            vec(b["com_m"]),
            *(num(I[k]) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")),
        )
    return t


def hydro_table(s: dict) -> Table:
    t = _table(
        "Hydrodynamic segments (link frame)",
        "link",
        "start [m]",
        "end [m]",
        "length [m]",
        "diameter [m]",
        "ca",
        "ca_axial",
        "drag model",
        "method",
        "points",
    )
    for name, b in _bodies(s):
        for seg in b["segments"]:
            t.add_row(
                name,
                vec(seg["start_m"]),
                vec(seg["end_m"]),
                num(seg["length_m"]),
                num(seg["diameter_m"]),
                num(seg["ca"]),
                num(seg["ca_axial"]),
                drag_text(seg["drag"]),
                seg["method"],
                "default" if seg["points"] is None else str(seg["points"]),
            )
    return t


def buoyancy_table(s: dict) -> Table:
    t = _table("Buoyancy (link frame)", "link", "volume [m³]", "centre of buoyancy [m]", "from")
    for name, b in _bodies(s):
        t.add_row(
            name,
            num(b["buoyancy_volume_m3"], 5),
            vec(b["center_of_buoyancy_m"]),
            "override" if b["buoyancy_override"] else "segments",
        )
    return t


def limits_table(s: dict) -> Table:
    t = _table(
        "Limits, friction and drive (deg and rad/s or m and m/s; N·m or N)",
        "joint",
        "lower",
        "upper",
        "velocity",
        "effort",
        "viscous",
        "coulomb",
        "epsilon",
        "rotor inertia [kg·m²]",
        "gear ratio",
        "armature [kg·m² or kg]",
    )
    for j in s["joints"]:
        lim, fr, mo = j["limits"], j["friction"], j["motor"]
        pos = deg if j["type"] == "revolute" else num
        unit = " deg" if j["type"] == "revolute" else " m"
        t.add_row(
            j["name"],
            _with_unit(pos(lim["lower"]), unit),
            _with_unit(pos(lim["upper"]), unit),
            num(lim["velocity"]),
            num(lim["effort"]),
            num(fr["viscous"]),
            num(fr["coulomb"]),
            num(fr["epsilon"]),
            num(mo["rotor_inertia"]),
            num(mo["gear_ratio"]),
            num(mo["armature"]),
        )
    return t


def _with_unit(text: str, unit: str) -> str:
    return text if text == "-" else text + unit


def frames_table(s: dict) -> Table:
    t = _table("Base and tool transforms", "frame", "xyz [m]", "rpy [deg]")
    t.add_row(
        "base (DH frame 0 in the mounting frame)",
        vec(s["base"]["xyz_m"]),
        vec_deg(s["base"]["rpy_rad"]),
    )
    t.add_row(
        "tool (in the last link's frame)", vec(s["tool"]["xyz_m"]), vec_deg(s["tool"]["rpy_rad"])
    )
    return t


def payload_table(s: dict) -> Table | None:
    p = s["payload"]
    if p is None:
        return None
    from rich.table import Table

    t = Table.grid(padding=(0, 2))
    t.add_column(style="bold")
    t.add_column()
    last = s["links"][-1]["name"]
    t.add_row("payload", f"{p['name']} (fixed to the last link, {last!r})")
    t.add_row("mass", f"{num(p['mass_kg'])} kg")
    t.add_row("CoM", f"{vec(p['com_m'])} m")
    t.add_row("volume", f"{num(p['buoyancy_volume_m3'], 5)} m³")
    return t


def link_tree(s: dict):
    """The links as a tree (rich.tree.Tree): each under its parent, with its joint."""
    from rich.text import Text
    from rich.tree import Tree

    root = Tree(Text("base", style="bold"))
    nodes = {"base": root}
    for lk in s["links"]:  # parents come before their children
        label = Text(lk["name"]) + Text(f"  ({lk['joint']})", style="dim")
        nodes[lk["name"]] = nodes[lk["parent"]].add(label)
    return root


def print_model_summary(s: dict, console: Console | None = None) -> None:
    """Print the tables of a model summary."""
    console = console or make_console()
    console.print(header_table(s))
    if s.get("tree"):
        console.print()
        console.print(link_tree(s))
    for table in (
        kinematics_table(s),
        inertials_table(s),
        hydro_table(s),
        buoyancy_table(s),
        limits_table(s),
        frames_table(s),
        payload_table(s),
    ):
        if table is None:
            continue
        console.print()
        console.print(table)
