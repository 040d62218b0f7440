"""The report: one self-contained HTML page of saved runs (``hydroarm report``,
``hydroarm reproduce-paper``).

The page describes the runs it is made from: its title names them; it holds the runs, each
run's environment (the current, its profile, the free surface, the waves), the model (every
joint with its friction and motor armature, every body with the payload, every hydrodynamic
segment of every body), the controller, the events, the energy, the torque by effect, the
reaction wrenches, the figures (hydroarm.viz.paper_figures) embedded as
``data:image/png;base64`` URIs and every run's scenario as TOML. Runs of one scenario with and
without water add a table of their peak torques side by side. Only the paper's reproduction
(``paper=True``, hydroarm reproduce-paper) adds the paper's errata with what hydroarm does
instead and hydroarm's reading of the Section VII captions. It is written by hand (no
template engine); every text that comes from a file is escaped with ``html.escape``; the page
is written atomically and carries no date, so the same saved runs give the same page byte for
byte.

Every number in a table is a cell ``<td class="num" data-value="…">`` whose other attributes
say where the number comes from, so that anyone (and the tests) can check it against the saved
files: ``data-source`` (a file relative to the report's folder, or ``model:<ref>``),
``data-column`` (the CSV column; the model summary's, summary.json's or, for result.npz, the
saved meta's dotted key ``meta.…``), ``data-stat`` (``max_abs``, ``first``, ``last``,
``change`` (last − first), ``count``, ``row`` (the row ``data-row`` of the column) or
``value`` (of a dotted key); ``difference`` and ``ratio`` of two sources ``a|b``: stat(b) −
stat(a), stat(b) / stat(a)) and ``data-scale`` (display = value · scale).
"""

from __future__ import annotations

import base64
import html
import os
import zipfile
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hydroarm.errors import HydroarmError, InputError
from hydroarm.fileio import write_atomic
from hydroarm.viz.paper_figures import (
    FIG19_NOTE,
    FIG19_PRINTED,
    PAPER_COM_FIGURES,
    Rendered,
    Run,
    RunGroup,
    group_runs,
    render_figures,
)

REPORT_FILE = "report.html"
_DEG = 180.0 / np.pi

#: The paper's errata beyond Table I (docs/paper-errata.md): where, printed, correct, what
#: hydroarm does.
PAPER_ERRATA: tuple[tuple[str, str, str, str], ...] = (
    (
        "Eq. (19)",
        "U_ij = ∂⁰T_n/∂q_i = A_1 A_2 … Q_j A_j … A_n",
        "U_ij = ∂⁰T_i/∂q_j: the derivative of the link's own transform ⁰T_i, not of ⁰T_n",
        "hydroarm.dynamics.lagrange builds U_ij = ∂⁰T_i/∂q_j (and U_ijk) for each link",
    ),
    (
        "Eq. (18)",
        "Q for a revolute joint about z only",
        "a prismatic joint along z uses Q with a single 1 in row 3, column 4",
        "the Lagrange module takes both joint types (and any joint placement)",
    ),
    (
        "Eq. (22), D_ijk",
        "D_ijk = Σ_p Trace(U_pj J_p U_piᵀ)",
        "D_ijk = Σ_{p ≥ max(i,j,k)} Trace(U_pjk J_p U_piᵀ), the second derivative U_pjk",
        "uses U_pjk; D_i = Σ_p −m_p g U_pi r̄_p with g = (0, 0, −9.81, 0); both agree with RNEA "
        "to round-off",
    ),
    (
        "Section VI-A, added mass",
        "Y_V = Z_W = ρπr²L/4, M_Q = N_R = ρπr²L³/12",
        "transverse ρπr²L for a radius r (/4 only if r is the diameter); rotational ρπr²L³/12 "
        "about the centre, ρπr²L³/3 about an end; X_U = K_P = 0 is the strip-theory "
        "idealisation",
        "strip theory per cylinder segment, M_A = ∫ Φᵀ m'_A Φ ds with C_a = 1 transverse, 0 "
        "axial (docs/hydrodynamics.md), in the equations of motion",
    ),
    (
        "Eq. (28), drag",
        "C_d(l_i θ̇ / D)",
        "C_d is a function of each strip's Reynolds number Re = |v_n| D / ν; one link rotating "
        "at ω with constant C_d feels −(1/8) ρ C_d D L⁴ ω|ω|",
        "strip-theory cross-flow drag with C_d(Re) (White 1991 by default) at Gauss points",
    ),
    (
        "Section VII, Figs 7-19",
        "captions: Fig. 12 repeats Fig. 11, Fig. 14 repeats Fig. 9 and Fig. 18 repeats Fig. 17; "
        "Fig. 13 names no part; Fig. 15 is a velocity in mm/s²; Fig. 19 a torque in "
        "'Newton (mm)'; ADAMS numbers the ground PART_1, so 'Part 2' may be the vehicle",
        "not recoverable from the paper: the start pose, which joints move, the duration and "
        "the axes are not given either",
        "the adams scenario is a stated reconstruction (docs/seed-arm.md); the table below gives "
        "hydroarm's reading of each figure",
    ),
    (
        "Eq. (29)",
        "the hydrodynamic effects listed, 'their incorporation into the equation of motion' "
        "left as further work",
        "—",
        "every effect is in the equations of motion: added mass and its Coriolis terms, "
        "buoyancy, drag, currents and waves (the torque by effect above)",
    ),
)

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;max-width:1100px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}h3{margin-top:1.4em}
table{border-collapse:collapse;margin:0.8em 0;font-size:0.92em}
th,td{border:1px solid #ccc;padding:0.25em 0.55em;vertical-align:top}
th{background:#f2f2f2;text-align:left}td.num{text-align:right;font-variant-numeric:tabular-nums}
figure{margin:1.5em 0}figure img{max-width:100%;height:auto;border:1px solid #ddd}
figcaption{font-size:0.9em;color:#444}pre{background:#f7f7f7;padding:0.7em;overflow-x:auto;
font-size:0.85em}nav li{margin:0.1em 0}.note{color:#555;font-size:0.92em}
"""


def _e(x: Any) -> str:
    """Text for the page, escaped."""
    return html.escape(str(x), quote=True)


#: A number in a table is shown as 0 when its magnitude is at most this fraction of the largest
#: magnitude in its column (round-off, e.g. 2.96e-31 N·m beside torques of a few N·m) ...
ZERO_RTOL = 1e-12
#: ... or below this absolute floor (SI units: 1e-15 N·m, N, m or kg is far below anything an arm
#: shows), so that a column of round-off alone reads 0 too.
ZERO_ATOL = 1e-15


def format_number(x: float, column_max: float = 0.0, digits: int = 5) -> str:
    """``x`` as a table shows it: "—" if not finite; "0" if it is a numerical zero,
    |x| <= ZERO_RTOL · ``column_max`` (the largest magnitude in its column, same unit) or
    |x| < ZERO_ATOL; otherwise ``digits`` significant digits."""
    x = float(x)
    if not np.isfinite(x):
        return "—"
    if abs(x) <= ZERO_RTOL * abs(float(column_max)) or abs(x) < ZERO_ATOL:
        return "0"
    return f"{x:.{digits}g}"


@dataclass(frozen=True)
class _Num:
    """A numeric cell before its column is known: the number shown (value · scale) and the
    cell's data attributes."""

    shown: float
    attrs: str
    digits: int = 5

    def html(self, column_max: float) -> str:
        shown = format_number(self.shown, column_max, self.digits)
        return f'<td class="num" {self.attrs}>{shown}</td>'


def _num(
    value: float,
    source: str,
    column: str,
    stat: str,
    scale: float = 1.0,
    digits: int = 5,
    row: int | None = None,
) -> _Num:
    """A numeric cell: the value shown with ``digits`` significant digits (times ``scale``; a
    numerical zero of its column as 0, see format_number), its exact value and provenance in
    data attributes (module docstring; ``row`` for the stat ``row``)."""
    value = float(value)
    attrs = (
        f'data-value="{value!r}" data-source="{_e(source)}" data-column="{_e(column)}" '
        f'data-stat="{stat}"'
    )
    if row is not None:
        attrs += f' data-row="{row}"'
    if scale != 1.0:
        attrs += f' data-scale="{scale!r}"'
    return _Num(value * scale, attrs, digits)


def _table(header: Sequence[str], rows: Sequence[Sequence[str | _Num]], cls: str = "") -> str:
    """A table; ``rows`` hold numeric cells (``_num``) or plain text (escaped). A number is
    shown against the largest finite magnitude of its column (format_number)."""
    column_max: dict[int, float] = {}
    for row in rows:
        for k, c in enumerate(row):
            if isinstance(c, _Num) and np.isfinite(c.shown):
                column_max[k] = max(column_max.get(k, 0.0), abs(c.shown))
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = "".join(
            c.html(column_max.get(k, 0.0)) if isinstance(c, _Num) else f"<td>{_e(c)}</td>"
            for k, c in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    klass = f' class="{cls}"' if cls else ""
    return f"<table{klass}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _src(run: Run, file: str) -> str:
    return f"{run.folder}/{file}" if run.folder else file


def _tau_column(run: Run, j: int) -> str:
    r = run.result
    return f"tau {r.joint_names[j]} [{r.quantity_units('tau')[j]}]"


# ------------------------------------------------------------------------------ loading
def collect_runs(directory: str | os.PathLike) -> list[Run]:
    """The saved runs of ``directory``: the run saved in it (``result.npz``), or else every
    immediate subfolder holding one, sorted by name. InputError (one line) if there is
    none or one cannot be read."""
    from hydroarm.sim.result import NPZ_FILE, Result

    d = Path(directory)
    if not d.is_dir():
        raise InputError(f"{d}: no such folder (expected the folder of a saved result)")
    if (d / NPZ_FILE).is_file():
        folders = [(d, "")]
    else:
        folders = [(p, p.name) for p in sorted(d.iterdir()) if (p / NPZ_FILE).is_file()]
    if not folders:
        raise InputError(
            f"{d}: no saved result ({NPZ_FILE}) in it or in its subfolders; write one with "
            "'hydroarm simulate' or 'hydroarm reproduce-paper'"
        )
    runs = []
    for path, rel in folders:
        try:
            result = Result.load(path)
        except HydroarmError as e:
            raise InputError(f"{path}: {e}") from None
        except (OSError, ValueError, KeyError, zipfile.BadZipFile) as e:
            raise InputError(f"{path}: cannot read the saved result: {e}") from None
        runs.append(Run(rel or path.resolve().name, result, rel))
    return runs


# ------------------------------------------------------------------------------ sections
def _runs_table(runs: Sequence[Run]) -> str:
    rows = []
    for run in runs:
        r = run.result
        src = _src(run, "joints.csv")
        friction = run.result.meta.get("friction", run.mode == "simulate")
        rows.append(
            [
                run.key,
                run.name,
                run.mode,
                run.environment,
                "yes (the model's)" if friction else "no (ideal joints)",
                _num(r.samples, src, "t [s]", "count"),
                _num(r.t[-1], src, "t [s]", "last"),
                str(len(r.events)),
            ]
        )
    header = [
        "run (folder)",
        "scenario",
        "mode",
        "environment",
        "joint friction",
        "samples",
        "t_end [s]",
        "events",
    ]
    return _table(header, rows, "runs")


def _peak_table(groups: Sequence[RunGroup]) -> str:
    """Per scenario and joint: peak |τ| dry and wet, their difference and ratio."""
    rows = []
    for g in groups:
        dry, wet = g.pair
        ref = dry or wet
        for j, name in enumerate(ref.result.joint_names):
            col = _tau_column(ref, j)
            unit = ref.result.quantity_units("tau")[j]
            row = [g.slug, f"{name} [{unit}]"]
            for run in (dry, wet):
                if run is None:
                    row += ["—", "—"]
                else:
                    peak = float(np.abs(run.result.tau[:, j]).max())
                    row += [run.environment, _num(peak, _src(run, "torques.csv"), col, "max_abs")]
            if dry is not None and wet is not None:
                pd = float(np.abs(dry.result.tau[:, j]).max())
                pw = float(np.abs(wet.result.tau[:, j]).max())
                both = f"{_src(dry, 'torques.csv')}|{_src(wet, 'torques.csv')}"
                row.append(_num(pw - pd, both, col, "difference"))
                row.append(_num(pw / pd, both, col, "ratio") if pd > 0 else "—")
            else:
                row += ["—", "—"]
            rows.append(row)
    header = [
        "scenario",
        "joint",
        "without water",
        "peak |τ|",
        "with water",
        "peak |τ|",
        "with − without",
        "with / without",
    ]
    return _table(header, rows, "peaks")


def _limits_table(runs: Sequence[Run]) -> str:
    """Per run and joint with an effort limit: the limit, peak |τ|, the time at the limit (a
    simulated run's saturation, a prescribed run's required τ beyond it), the longest
    interval, and the final error of a run that ends saturated (summary.json's numbers)."""
    rows = []
    for run in runs:
        r = run.result
        limits = r.effort_limits
        if limits is None:
            continue
        key = "beyond_effort_limit" if r.prescribed else "saturation"
        summary = _src(run, "summary.json")
        for j, name in enumerate(r.joint_names):
            if not np.isfinite(limits[j]):
                continue
            at = r.limit_summary(j)
            where = f"joints.{name}.{key}"
            unit = r.quantity_units("tau")[j]
            final = at.get("final_error")
            rows.append(
                [
                    run.key,
                    f"{name} [{unit}]",
                    _num(limits[j], summary, f"joints.{name}.effort_limit", "value"),
                    _num(r.peak_tau[j], _src(run, "torques.csv"), _tau_column(run, j), "max_abs"),
                    _num(at["time_s"], summary, f"{where}.time_s", "value"),
                    _num(at["longest_s"], summary, f"{where}.longest_s", "value"),
                    "yes" if at["at_end"] else "no",
                    "—" if final is None else _num(final, summary, f"{where}.final_error", "value"),
                ]
            )
    header = [
        "run",
        "joint",
        "effort limit",
        "peak |τ|",
        "time at the limit [s]",
        "longest [s]",
        "ends there",
        "final error [rad / m]",
    ]
    return _table(header, rows, "limits") if rows else "<p>No effort limits.</p>"


def _effects_table(run: Run) -> str:
    """Peak |τ| of each effect (rows) per joint (columns) of one run."""
    r = run.result
    src = _src(run, "torque_effects.csv")
    rows = []
    for k, v in r.tau_effects.items():
        row = [k.replace("_", " ")]
        for j, name in enumerate(r.joint_names):
            col = f"{k} {name} [{r.quantity_units('tau')[j]}]"
            row.append(_num(float(np.abs(v[:, j]).max()), src, col, "max_abs"))
        rows.append(row)
    row = ["total τ"]
    for j in range(r.n):
        row.append(
            _num(
                float(np.abs(r.tau[:, j]).max()),
                _src(run, "torques.csv"),
                _tau_column(run, j),
                "max_abs",
            )
        )
    rows.append(row)
    header = ["effect"] + [
        f"{n} [{u}]" for n, u in zip(r.joint_names, r.quantity_units("tau"), strict=True)
    ]
    return _table(header, rows, "effects")


def _wrench_table(runs: Sequence[Run]) -> str:
    """Peak |component| of the base reaction wrench and of the joint-1 reaction wrench."""
    rows = []
    for run in runs:
        r = run.result
        src = _src(run, "wrenches.csv")
        j1 = r.joint_names[0]
        for who, name, arr in (
            ("base (on the vehicle, about its origin)", "base", r.base_wrench),
            (f"joint 1 ({j1}, on link 1, about the joint)", j1, r.joint_wrench[:, 0]),
        ):
            row = [run.key, who]
            for c, (part, unit) in enumerate(
                zip(
                    ("n_x", "n_y", "n_z", "f_x", "f_y", "f_z"), ["N·m"] * 3 + ["N"] * 3, strict=True
                )
            ):
                row.append(
                    _num(float(np.abs(arr[:, c]).max()), src, f"{part} {name} [{unit}]", "max_abs")
                )
            rows.append(row)
    header = [
        "run",
        "wrench",
        "n_x [N·m]",
        "n_y [N·m]",
        "n_z [N·m]",
        "f_x [N]",
        "f_y [N]",
        "f_z [N]",
    ]
    return _table(header, rows, "wrenches")


def _model_tables(ref: str) -> str:
    """The model's joints (with friction and motor armature), its bodies (every link and the
    payload) and every hydrodynamic segment of every body, every number from hydroarm model
    show's summary."""
    from hydroarm.cli.model_cmd import model_summary
    from hydroarm.model.loader import load_model

    try:
        m = model_summary(load_model(ref))
    except (HydroarmError, OSError) as e:
        return f"<p class='note'>model {_e(ref)} cannot be loaded here: {_e(e)}</p>"
    src = f"model:{ref}"
    out = [f"<h3>{_e(m['name'])}</h3><p>{_e(m['description'])}; total mass "]
    out.append(f"{m['total_mass_kg']:.6g} kg.</p>")
    rows = []
    for i, j in enumerate(m["joints"]):
        cells = [j["name"], j["type"], j["convention"]]
        for key, scale in (("d_m", 1.0), ("a_m", 1.0), ("alpha_rad", _DEG), ("theta_rad", _DEG)):
            cells.append(
                _num(j[key], src, f"joints.{i}.{key}", "value", scale) if key in j else "—"
            )
        for key, scale in (("lower", _DEG), ("upper", _DEG), ("velocity", 1.0), ("effort", 1.0)):
            v = j["limits"][key]
            cells.append(
                "—" if v is None else _num(v, src, f"joints.{i}.limits.{key}", "value", scale)
            )
        for key in ("viscous", "coulomb", "epsilon"):
            cells.append(_num(j["friction"][key], src, f"joints.{i}.friction.{key}", "value"))
        for key in ("rotor_inertia", "gear_ratio", "armature"):
            cells.append(_num(j["motor"][key], src, f"joints.{i}.motor.{key}", "value"))
        rows.append(cells)
    out.append(
        _table(
            [
                "joint",
                "type",
                "convention",
                "d [m]",
                "a [m]",
                "α [deg]",
                "θ offset [deg]",
                "lower [deg]",
                "upper [deg]",
                "velocity [rad/s]",
                "effort [N·m]",
                "viscous [N·m·s/rad]",
                "Coulomb [N·m]",
                "ε [rad/s]",
                "rotor inertia [kg·m²]",
                "gear ratio",
                "armature [kg·m²]",
            ],
            rows,
            "model-joints",
        )
    )
    bodies = [(f"links.{i}", "link", b) for i, b in enumerate(m["links"])]
    if m["payload"] is not None:
        bodies.append(("payload", "payload", m["payload"]))
    rows = []
    for key, what, b in bodies:
        cells = [b["name"], what, _num(b["mass_kg"], src, f"{key}.mass_kg", "value")]
        cells += [_num(b["com_m"][c], src, f"{key}.com_m.{c}", "value") for c in range(3)]
        cells += [
            _num(b["inertia_kg_m2"][k], src, f"{key}.inertia_kg_m2.{k}", "value")
            for k in ("ixx", "iyy", "izz")
        ]
        cells.append(_num(b["buoyancy_volume_m3"], src, f"{key}.buoyancy_volume_m3", "value"))
        cells += [
            _num(b["center_of_buoyancy_m"][c], src, f"{key}.center_of_buoyancy_m.{c}", "value")
            for c in range(3)
        ]
        cells.append(str(len(b["segments"])))
        rows.append(cells)
    out.append(
        _table(
            [
                "body",
                "kind",
                "mass [kg]",
                "CoM x [m]",
                "CoM y [m]",
                "CoM z [m]",
                "Ixx [kg·m²]",
                "Iyy [kg·m²]",
                "Izz [kg·m²]",
                "volume [m³]",
                "CoB x [m]",
                "CoB y [m]",
                "CoB z [m]",
                "segments",
            ],
            rows,
            "model-links",
        )
    )
    rows = []
    for key, what, b in bodies:
        for k, seg in enumerate(b["segments"]):
            sk = f"{key}.segments.{k}"
            cells: list[str | _Num] = [f"{what} {b['name']}", str(k)]
            cells += [_num(seg["start_m"][c], src, f"{sk}.start_m.{c}", "value") for c in range(3)]
            cells += [_num(seg["end_m"][c], src, f"{sk}.end_m.{c}", "value") for c in range(3)]
            for name in ("diameter_m", "length_m", "volume_m3", "ca", "ca_axial"):
                cells.append(_num(seg[name], src, f"{sk}.{name}", "value"))
            drag = seg["drag"]
            cd = drag.get("cd")
            cells.append(drag["model"])
            cells.append(_num(cd, src, f"{sk}.drag.cd", "value") if isinstance(cd, float) else "—")
            rows.append(cells)
    if rows:
        out.append(
            _table(
                [
                    "body",
                    "segment",
                    "start x [m]",
                    "start y [m]",
                    "start z [m]",
                    "end x [m]",
                    "end y [m]",
                    "end z [m]",
                    "D [m]",
                    "L [m]",
                    "volume [m³]",
                    "C_a",
                    "C_a axial",
                    "drag model",
                    "C_d",
                ],
                rows,
                "model-segments",
            )
        )
    out.append(
        "<p class='note'>Link frames are DH frames (standard DH: at the distal joint) or the "
        "joints' own placements; the inertia is about the centre of mass in body-frame axes; a "
        "payload is merged into the last link; the segments are the bodies' hydrodynamic "
        "cylinders (strip theory), in body-frame coordinates; armature = rotor inertia × gear "
        "ratio², added to the joint's mass-matrix diagonal.</p>"
    )
    return "".join(out)


def _meta_num(run: Run, key: str, scale: float = 1.0) -> _Num | str:
    """A number of the run's saved meta (result.npz) at the dotted ``key``, or "—" when it is
    not recorded or not a number."""
    node: Any = run.result.meta
    for part in key.split("."):
        if isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        elif isinstance(node, dict) and part in node:
            node = node[part]
        else:
            return "—"
    if isinstance(node, bool) or not isinstance(node, int | float):
        return "—"
    return _num(node, _src(run, "result.npz"), f"meta.{key}", "value", scale)


def _environment_table(runs: Sequence[Run]) -> str:
    """Each run's environment: its description, the fluid, the current, the free surface and
    the waves (the saved meta's environment_detail)."""
    rows = []
    for run in runs:
        d = run.result.meta.get("environment_detail")
        d = d if isinstance(d, dict) else {}
        key = "environment_detail"
        prof = d.get("current_profile")
        waves = d.get("waves") or []
        rows.append(
            [
                run.key,
                run.environment,
                _meta_num(run, f"{key}.density_kg_m3"),
                _meta_num(run, f"{key}.viscosity_m2_s"),
                *(_meta_num(run, f"{key}.current_m_s.{c}") for c in range(3)),
                "yes" if d.get("current_schedule") else "no",
                "—" if not isinstance(prof, dict) else str(prof.get("kind", "—")),
                _meta_num(run, f"{key}.surface_z_m"),
                _meta_num(run, f"{key}.depth_m"),
                str(len(waves)),
                ", ".join(d.get("effects_off") or []) or "—",
            ]
        )
    header = [
        "run",
        "environment",
        "ρ [kg/m³]",
        "ν [m²/s]",
        "current x [m/s]",
        "current y [m/s]",
        "current z [m/s]",
        "scheduled",
        "profile",
        "surface z [m]",
        "depth [m]",
        "waves",
        "effects off",
    ]
    return _table(header, rows, "environment")


def _controller_tables(runs: Sequence[Run]) -> str:
    """Each run's controller as its scenario gives it: one row per key, its value, or a value
    per joint for the per-joint keys (gains)."""
    out = []
    for run in runs:
        ctrl = run.scenario.get("controller")
        if run.mode == "prescribed" or not isinstance(ctrl, dict):
            prescribed = run.mode == "prescribed"
            what = "the motion is prescribed (no controller)" if prescribed else "not recorded"
            out.append(f"<h3>{_e(run.key)}</h3><p>{_e(what)}.</p>")
            continue
        names = run.result.joint_names
        rows = []
        for k, v in ctrl.items():
            key = f"scenario.controller.{k}"
            if isinstance(v, list) and len(v) == run.result.n:
                rows.append([k, "", *(_meta_num(run, f"{key}.{j}") for j in range(len(v)))])
                continue
            if isinstance(v, int | float) and not isinstance(v, bool):
                value: str | _Num = _meta_num(run, key)
            else:
                value = str(v).lower() if isinstance(v, bool) else str(v)
            rows.append([k, value, *([""] * len(names))])
        out.append(f"<h3>{_e(run.key)}</h3>")
        out.append(_table(["key", "value", *names], rows, "controller"))
    return "".join(out)


#: At most this many events of one run are listed (events.csv has all of them).
MAX_EVENT_ROWS = 50


def _events_table(runs: Sequence[Run]) -> str:
    """The events of every run (joint limits, saturation, divergence), in time order."""
    rows = []
    notes = []
    for run in runs:
        r = run.result
        for k, ev in enumerate(r.events[:MAX_EVENT_ROWS]):
            joint = "" if ev.joint is None else r.joint_names[ev.joint]
            t = _num(ev.time, _src(run, "events.csv"), "time [s]", "row", row=k)
            rows.append([run.key, t, ev.kind, joint, ev.message])
        if len(r.events) > MAX_EVENT_ROWS:
            more = len(r.events) - MAX_EVENT_ROWS
            notes.append(f"run {run.key}: {more} more in {_src(run, 'events.csv')}")
    if not rows:
        return "<p>No events in any run.</p>"
    note = f"<p class='note'>{_e('; '.join(notes))}.</p>" if notes else ""
    return _table(["run", "t [s]", "kind", "joint", "message"], rows, "events") + note


def _energy_table(runs: Sequence[Run]) -> str:
    """Each recorded energy series (J) of every run: start, end and change."""
    rows = []
    for run in runs:
        src = _src(run, "energy.csv")
        for k, v in run.result.energy.items():
            col = f"{k} [J]"
            if not v.size or not (np.isfinite(v[0]) and np.isfinite(v[-1])):
                continue
            a, b = float(v[0]), float(v[-1])
            rows.append(
                [
                    run.key,
                    k.replace("_", " "),
                    _num(a, src, col, "first"),
                    _num(b, src, col, "last"),
                    _num(b - a, src, col, "change"),
                ]
            )
    if not rows:
        return "<p>No energy recorded.</p>"
    return _table(["run", "series", "start [J]", "end [J]", "change [J]"], rows, "energy")


def _errata_table() -> str:
    from hydroarm.trajectory.paper import errata

    rows = [[e.where, e.printed, e.correct, e.hydroarm] for e in errata()]
    rows += [list(x) for x in PAPER_ERRATA]
    return _table(["where", "printed", "correct", "what hydroarm does"], rows, "errata")


def _reading_table() -> str:
    rows = [
        [
            f"Fig. {f.number}",
            f.printed,
            f"{f.part} = link {f.link}: CM {f.quantity} {'XY'[f.axis]}",
            f.note or "as printed",
        ]
        for f in PAPER_COM_FIGURES
    ]
    rows.append(["Fig. 19", FIG19_PRINTED, "joint 1 reaction torque", FIG19_NOTE])
    return _table(["paper", "printed caption", "hydroarm's figure", "reading"], rows, "reading")


def _figure_html(r: Rendered) -> str:
    data = base64.b64encode(r.png).decode("ascii")
    return (
        f'<figure id="{_e(r.stem)}"><img src="data:image/png;base64,{data}" '
        f'alt="{_e(r.title)}"><figcaption><b>{_e(r.stem)}</b>: {_e(r.caption)}</figcaption>'
        "</figure>"
    )


# ------------------------------------------------------------------------------ the page
def report_title(runs: Sequence[Run]) -> str:
    """The page's title: the run it describes (its label and environment), or the runs."""
    from hydroarm.sim.result import run_label

    labels = [run_label(r.result.model_name, r.result.scenario_name) or r.key for r in runs]
    if len(runs) == 1:
        return f"hydroarm report: {labels[0]} in {runs[0].environment}"
    names = ", ".join(labels[:4]) + (", …" if len(labels) > 4 else "")
    return f"hydroarm report: {len(runs)} runs ({names})"


#: The title of the paper's reproduction (hydroarm reproduce-paper).
PAPER_TITLE = "hydroarm: the paper reproduced"


def report_html(
    runs: Sequence[Run], rendered: Sequence[Rendered], title: str, paper: bool = False
) -> str:
    """The page (module docstring) of ``runs`` with the figures ``rendered``; ``paper`` adds
    the paper's reference, errata and caption reading (hydroarm reproduce-paper)."""
    import tomli_w

    from hydroarm import __version__

    groups = group_runs(runs)
    runs = [r for g in groups for r in g.runs]  # the paper's order: Table I, ADAMS, the rest
    sections: list[tuple[str, str, str]] = []
    sections.append(("runs", "Runs", _runs_table(runs)))
    sections.append(("environment", "Environment", _environment_table(runs)))
    models = sorted({str(run.scenario.get("model", run.result.model_name)) for run in runs})
    sections.append(("model", "Model parameters", "".join(_model_tables(m) for m in models)))
    sections.append(("controller", "Controller", _controller_tables(runs)))
    sections.append(("events", "Events", _events_table(runs)))
    sections.append(("energy", "Energy", _energy_table(runs)))
    if any(g.dry and g.wet for g in groups):
        peaks = (
            "<p>Peak |τ| over each run (N·m), without water (vacuum or air) and with water, for "
            "the same prescribed or commanded motion. 'with − without' is the water's share.</p>"
            + _peak_table(groups)
        )
        sections.append(("peaks", "Peak joint torques with and without water", peaks))
    limits = (
        "<p>Time at the effort limit: saturated (simulated runs) or needed beyond it "
        "(prescribed runs), on the output samples.</p>" + _limits_table(runs)
    )
    sections.append(("limits", "Effort limits", limits))
    eff = []
    for g in groups:
        run = g.wet[0] if g.wet else g.dry[0]
        if run.result.tau_effects:
            eff.append(f"<h3>{_e(g.slug)}: run {_e(run.key)} ({_e(run.environment)})</h3>")
            eff.append(_effects_table(run))
    if eff:
        sections.append(("effects", "Peak torque by effect", "".join(eff)))
    sections.append(("wrenches", "Peak reaction wrenches", _wrench_table(runs)))
    figs = "".join(_figure_html(r) for r in rendered) or "<p>No figures.</p>"
    sections.append(("figures", "Figures", figs))
    scen = []
    for run in runs:
        try:
            text = tomli_w.dumps(run.scenario) if run.scenario else "(not recorded)"
        except (TypeError, ValueError):
            text = "(not writable as TOML)"
        desc = run.scenario.get("description", "")
        scen.append(f"<h3>{_e(run.key)}</h3><p>{_e(desc)}</p><pre>{_e(text)}</pre>")
    sections.append(("scenarios", "Scenario definitions", "".join(scen)))
    if paper:
        sections.append(
            ("errata", "The paper's errata, and what hydroarm does instead", _errata_table())
        )
        sections.append(
            (
                "reading",
                "Section VII (Figs 7-19): hydroarm's reading of the captions",
                "<p>The adams scenario reconstructs Section VII (docs/seed-arm.md). Figs 7-18 are "
                "read as the complete set part 2 / part 3 × position / velocity / acceleration × "
                "X / Y; 'Part N' as link N.</p>" + _reading_table(),
            )
        )
    nav = "".join(f'<li><a href="#{k}">{_e(h)}</a></li>' for k, h, _ in sections)
    body = "".join(f'<section id="{k}"><h2>{_e(h)}</h2>{c}</section>' for k, h, c in sections)
    intro = f"<p>Made by hydroarm {_e(__version__)} from {len(runs)} saved run(s)."
    if paper:
        intro += (
            " The paper: R. Li, A. P. Anvar, A. M. Anvar, T.-F. Lu, “Dynamic Modeling of "
            "Underwater Manipulator and its Simulation”."
        )
    intro += "</p>"
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{_e(title)}</title><style>{_CSS}</style></head><body>"
        f"<h1>{_e(title)}</h1>{intro}<nav><ul>{nav}</ul></nav>{body}</body></html>\n"
    )


def write_report(
    runs: Sequence[Run],
    path: str | os.PathLike,
    rendered: Sequence[Rendered] | None = None,
    title: str | None = None,
    progress: Callable[[float], None] | None = None,
    svg: bool = False,
    paper: bool = False,
) -> tuple[Path, list[Rendered]]:
    """Render the figures of ``runs`` (unless ``rendered`` is given; with ``svg`` also as SVG)
    and write the page to ``path`` atomically; returns (path, the rendered figures). The
    title is ``title``, else PAPER_TITLE with ``paper`` (the paper's errata and captions
    included), else ``report_title(runs)``."""
    figs = list(rendered or ()) or render_figures(runs, svg=svg, progress=progress)
    if title is None:
        title = PAPER_TITLE if paper else report_title(runs)
    out = Path(path)
    write_atomic(out, report_html(runs, figs, title, paper))
    return out, figs


__all__ = [
    "PAPER_ERRATA",
    "PAPER_TITLE",
    "REPORT_FILE",
    "ZERO_ATOL",
    "ZERO_RTOL",
    "collect_runs",
    "format_number",
    "report_html",
    "report_title",
    "write_report",
]
