"""The paper's figures, reproduced from saved runs: Figs 4-6 (the Table I motion), Figs 7-19
(Section VII, the ADAMS case: CM position, velocity and acceleration of the parts in X and Y,
the joint-1 torque), plus the joint torques with and without water and the torque by effect.

Figures are drawn like hydroarm.viz.sim_plots (a Figure on the Agg canvas, no pyplot, fixed
margins) and rendered to PNG bytes, so that the report can embed exactly what is written to
disk. Each figure names the paper's figure it corresponds to in its title, "Fig. N (paper): …".

The paper's Section VII captions are garbled (docs/paper-errata.md); :data:`PAPER_COM_FIGURES` is
hydroarm's reading of Figs 7-18, one figure for each of part 2 / part 3 × position /
velocity / acceleration × X / Y, with the caption as printed beside it. "Part N" is read as
hydroarm's link N (2 = upper arm, 3 = forearm); if ADAMS' PART_1 is the ground, "Part 2" may
be the vehicle instead, whose curve is drawn in every world-frame panel for that reading.

matplotlib is imported inside the functions: importing this module stays light.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hydroarm.errors import HydroarmError
from hydroarm.fileio import write_atomic
from hydroarm.viz.plots import figure_bytes

if TYPE_CHECKING:
    from hydroarm.sim.result import Result

#: Figure resolution (dots per inch) of every figure here.
DPI = 120
#: Density (kg/m³) from which a run counts as "wet" (water), below as "dry" (vacuum, air).
WET_DENSITY = 100.0
_MM = 1e3
_QUANTITIES = {
    "position": ("com_position", "mm"),
    "velocity": ("com_velocity", "mm/s"),
    "acceleration": ("com_acceleration", "mm/s²"),
}
_AXES = "XYZ"
DRY_STYLE = {"color": "C0", "ls": "-", "lw": 1.8}
WET_STYLE = {"color": "C3", "ls": "--", "lw": 1.6}
VEHICLE_STYLE = {"color": "0.45", "ls": ":", "lw": 1.5}


@dataclass(frozen=True)
class PaperComFigure:
    """One of Figs 7-18 as hydroarm reads it: the paper's ``number``, its caption as
    ``printed``, the ``link`` (1-based), ``quantity`` ("position" | "velocity" |
    "acceleration") and ``axis`` (0 = X, 1 = Y) drawn, and how the reading differs from the
    print (``note``, empty when it does not)."""

    number: int
    printed: str
    link: int
    quantity: str
    axis: int
    note: str = ""

    @property
    def part(self) -> str:
        return f"Part {self.link}"


#: Figs 7-18: 2 parts × 3 quantities × 2 axes = 12 figures, each exactly once.
PAPER_COM_FIGURES: tuple[PaperComFigure, ...] = (
    PaperComFigure(7, "Part 2 CM Position X, Length (mm) versus Time (s)", 2, "position", 0),
    PaperComFigure(8, "Part 2 CM Position Y, Length (mm) versus Time (s)", 2, "position", 1),
    PaperComFigure(9, "Part 3 CM Velocity X, Velocity (mm/s) versus Time (s)", 3, "velocity", 0),
    PaperComFigure(10, "Part 3 CM Velocity Y, Velocity (mm/s) versus Time (s)", 3, "velocity", 1),
    PaperComFigure(11, "Part 2 CM Velocity X, Velocity (mm/s) versus Time (s)", 2, "velocity", 0),
    PaperComFigure(
        12,
        "Part 2 CM Velocity X, Velocity (mm/s) versus Time (s)",
        2,
        "velocity",
        1,
        "the caption repeats Fig. 11's; read as the Y component",
    ),
    PaperComFigure(
        13,
        "CM Velocity X, Velocity (mm/s) versus Time",
        3,
        "position",
        0,
        "no part named and velocity in the caption; read as Part 3's position X, the one "
        "position pair the captions lack",
    ),
    PaperComFigure(
        14,
        "Part 3 CM Velocity X, Velocity (mm/s) versus Time (s)",
        3,
        "position",
        1,
        "the caption repeats Fig. 9's; read as Part 3's position Y (with Fig. 13)",
    ),
    PaperComFigure(
        15,
        "Part 3 CM Velocity X, Velocity (mm/s²) versus Time (s)",
        2,
        "acceleration",
        1,
        "a velocity in mm/s²; read as an acceleration: Part 2's Y, the pair of Fig. 16",
    ),
    PaperComFigure(
        16, "Part 2 CM Acceleration X, Acc. (mm/s²) versus Time (s)", 2, "acceleration", 0
    ),
    PaperComFigure(
        17, "Part 3 CM Acceleration X, Acc. (mm/s²) versus Time (s)", 3, "acceleration", 0
    ),
    PaperComFigure(
        18,
        "Part 3 CM Acceleration X, Acc. (mm/s²) versus Time (s)",
        3,
        "acceleration",
        1,
        "the caption repeats Fig. 17's; read as the Y component",
    ),
)
#: Fig. 19 as printed, and hydroarm's reading.
FIG19_PRINTED = "Joint 1 Element Torque X, Newton (mm) versus Time (s)"
FIG19_NOTE = (
    "a torque in 'Newton (mm)': read as N·mm; the reaction torque [n_x, n_y, n_z] that the "
    "vehicle exerts on link 1 through joint 1, world axes, about the joint's origin"
)
#: Figs 4-6: number, quantity, caption as printed, unit.
PAPER_JOINT_FIGURES = (
    (4, "q", "Joint Displacement (radian)", "rad"),
    (5, "qd", "Joint Angular Velocity (radian/s)", "rad/s"),
    (6, "qdd", "Joint Angular Acceleration (radian/s²)", "rad/s²"),
)


# ------------------------------------------------------------------------------ runs
@dataclass(frozen=True, eq=False)
class Run:
    """One saved run: ``key`` (its folder's name) and its ``result``."""

    key: str
    result: Result
    #: the run's folder relative to the report's folder ("" when the report is of one run)
    folder: str = ""

    @cached_property
    def vehicle(self) -> Mapping[str, np.ndarray]:
        """The run's vehicle series (Result.vehicle; for a simulated run computed from its
        CM series and the saved scenario's base motion)."""
        if self.result.vehicle is not None:
            return self.result.vehicle
        from hydroarm.sim.prescribed import with_vehicle

        return with_vehicle(self.result).vehicle

    @property
    def scenario(self) -> dict[str, Any]:
        """The scenario the run was made from (meta["scenario"]; {} if not recorded)."""
        s = self.result.meta.get("scenario")
        return s if isinstance(s, dict) else {}

    @property
    def name(self) -> str:
        return self.result.scenario_name or self.scenario.get("name", "") or self.key

    @property
    def mode(self) -> str:
        return str(self.result.meta.get("mode") or self.scenario.get("mode", "simulate"))

    @property
    def environment(self) -> str:
        """The environment's description ("vacuum", "seawater 15 °C, current (0, 0.5, 0) m/s",
        …: hydro/environment.py ``Environment.describe``)."""
        return str(self.result.meta.get("environment", "vacuum"))

    @property
    def density(self) -> float:
        """The fluid density (kg/m³) of the run's environment."""
        from hydroarm.hydro.environment import Environment

        table = self.scenario.get("environment")
        try:
            if isinstance(table, str):
                table = {"preset": table}
            return float(Environment.from_dict(table or {"preset": "vacuum"}).density)
        except (HydroarmError, ValueError, TypeError):  # unreadable: judge by the name
            return 1000.0 if "water" in self.environment else 0.0

    @property
    def wet(self) -> bool:
        return self.density >= WET_DENSITY

    @property
    def trajectory(self) -> dict[str, Any]:
        t = self.scenario.get("trajectory")
        return t if isinstance(t, dict) else {}

    @property
    def variant(self) -> str | None:
        """The Table I variant ("text" | "table") of a paper trajectory, else None."""
        return self.trajectory.get("variant") if self.trajectory.get("type") == "paper" else None

    @property
    def role(self) -> str:
        """ "adams", "paper-trajectory", "simulation" or "prescribed"."""
        if self.mode != "prescribed":
            return "simulation"
        if self.name == "adams" and self.result.n >= 3:
            return "adams"
        if self.variant is not None:
            return "paper-trajectory"
        return "prescribed"


#: The order of the run groups in the figures and the report.
ROLE_ORDER = ("paper-trajectory", "adams", "simulation", "prescribed")


@dataclass
class RunGroup:
    """Runs of one scenario that differ only in the environment: ``dry`` (vacuum, air) and
    ``wet`` (water) runs, each list sorted by key."""

    name: str
    role: str
    variant: str | None
    dry: list[Run] = field(default_factory=list)
    wet: list[Run] = field(default_factory=list)

    @property
    def slug(self) -> str:
        return self.name + (f"-{self.variant}" if self.variant not in (None, "text") else "")

    @property
    def runs(self) -> list[Run]:
        return self.dry + self.wet

    @property
    def first(self) -> Run:
        return self.runs[0]

    @property
    def pair(self) -> tuple[Run | None, Run | None]:
        """(the dry run, the wet run), each the first of its kind or None."""
        return (self.dry[0] if self.dry else None, self.wet[0] if self.wet else None)


def group_runs(runs: Iterable[Run]) -> list[RunGroup]:
    """The runs grouped by scenario (name, mode, trajectory variant), in ROLE_ORDER and then
    in order of first appearance; within a group dry and wet runs, each sorted by key."""
    groups: dict[tuple, RunGroup] = {}
    for run in runs:
        k = (run.name, run.mode, run.variant)
        g = groups.setdefault(k, RunGroup(run.name, run.role, run.variant))
        (g.wet if run.wet else g.dry).append(run)
    for g in groups.values():
        g.dry.sort(key=lambda r: r.key)
        g.wet.sort(key=lambda r: r.key)
    return sorted(groups.values(), key=lambda g: ROLE_ORDER.index(g.role))


# ------------------------------------------------------------------------------ rendering
@dataclass(frozen=True)
class Rendered:
    """A figure rendered: file ``stem``, its ``title`` (the figure's own) and ``caption``
    (what the report prints under it), ``png`` bytes (and ``svg`` bytes or None)."""

    stem: str
    title: str
    caption: str
    png: bytes
    svg: bytes | None = None


def _finite(y: np.ndarray) -> np.ndarray:
    return np.where(np.isfinite(y), y, np.nan)


def _legend(fig, handles: list) -> None:
    """One legend below the axes (two columns when long), then the fixed layout."""
    from hydroarm.viz.sim_plots import legend_below

    legend_below(fig, handles, wrap_cols=2)


def _axes(rows: int, height: float | None = None):
    from hydroarm.viz.sim_plots import _figure

    fig, axes = _figure(rows)
    if height is not None:
        fig.set_figheight(height)
    for ax in axes:
        ax.grid(True, alpha=0.35)
        ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
    axes[-1].set_xlabel("t [s]")
    return fig, axes


def _line(label: str, **style):
    from matplotlib.lines import Line2D

    return Line2D([], [], label=label, **style)


def _dry_wet_handles(dry: Run | None, wet: Run | None) -> list:
    out = []
    if dry is not None:
        out.append(_line(dry.environment, **DRY_STYLE))
    if wet is not None:
        out.append(_line(wet.environment, **WET_STYLE))
    return out


def _time_limits(axes, runs: Sequence[Run]) -> None:
    t = [r.result.t for r in runs if r.result.samples > 1]
    if t:
        axes[-1].set_xlim(min(x[0] for x in t), max(x[-1] for x in t))


# ------------------------------------------------------------------------------ Figs 4-6
def joint_motion_figure(number: int, main: Run, other: Run | None):
    """Fig. 4, 5 or 6: the joints' displacement, velocity or acceleration along Table I, one
    line per joint; ``other`` (the other θ3f variant) dashed where it differs."""
    _, quantity, printed, unit = next(f for f in PAPER_JOINT_FIGURES if f[0] == number)
    fig, axes = _axes(1, height=4.6)
    ax = axes[0]
    r = main.result
    y = getattr(r, quantity)
    handles = []
    dashed = False
    for j in range(r.n):
        color = f"C{j}"
        ax.plot(r.t, _finite(y[:, j]), color=color, lw=1.9)
        handles.append(_line(r.joint_names[j], color=color, lw=1.9))
        if other is not None and other.result.samples == r.samples:
            y2 = getattr(other.result, quantity)[:, j]
            if not np.allclose(y2, y[:, j], rtol=0, atol=1e-12):
                ax.plot(other.result.t, _finite(y2), color=color, lw=1.5, ls="--")
                dashed = True
    handles.append(_line(f"θ3f {_theta3f(main)}", color="k", lw=1.9))
    if dashed:
        handles.append(
            _line(f"θ3f {_theta3f(other)} (Table I as printed)", color="k", lw=1.5, ls="--")
        )
    ax.set_ylabel(f"{_symbol(quantity)} [{unit}]")
    _time_limits(axes, [main])
    fig.suptitle(f"Fig. {number} (paper): {printed}\nTable I cubic, t_f = 10 s")
    _legend(fig, handles)
    return fig


def _theta3f(run: Run) -> str:
    return "= +π/6" if run.variant == "table" else "= −π/6 (the text)"


def _symbol(quantity: str) -> str:
    return {"q": "θ", "qd": "θ̇", "qdd": "θ̈"}[quantity]


# ------------------------------------------------------------------------------ Figs 7-19
def com_figure(spec: PaperComFigure, dry: Run | None, wet: Run | None):
    """One of Figs 7-18: link ``spec.link``'s CM ``spec.quantity`` along ``spec.axis`` (mm,
    mm/s, mm/s²) against time, in the world frame (with the vehicle reference point) and
    relative to the vehicle in the vehicle frame; dry solid, wet dashed."""
    runs = [r for r in (dry, wet) if r is not None]
    attr, unit = _QUANTITIES[spec.quantity]
    i, a = spec.link - 1, spec.axis
    fig, axes = _axes(2)
    name = runs[0].result.link_names[i]
    for run, style in ((dry, DRY_STYLE), (wet, WET_STYLE)):
        if run is None:
            continue
        r, v = run.result, run.vehicle
        axes[0].plot(r.t, _finite(getattr(r, attr)[:, i, a]) * _MM, **style)
        axes[1].plot(r.t, _finite(v[f"{attr}_vehicle"][:, i, a]) * _MM, **style)
    base = runs[0]
    key = "base_" + spec.quantity
    axes[0].plot(base.result.t, base.vehicle[key][:, a] * _MM, **VEHICLE_STYLE)
    axes[0].set_ylabel(f"world {_AXES[a]} [{unit}]")
    axes[1].set_ylabel(f"vehicle frame {_AXES[a]} [{unit}]")
    _time_limits(axes, runs)
    fig.suptitle(
        f"Fig. {spec.number} (paper): {spec.part} = link {spec.link} ({name}) CM "
        f"{spec.quantity} {_AXES[a]} [{unit}]\nprinted: “{spec.printed}”"
    )
    handles = _dry_wet_handles(dry, wet)
    handles.append(_line("vehicle reference point (world)", **VEHICLE_STYLE))
    _legend(fig, handles)
    return fig


def fig19_figure(dry: Run | None, wet: Run | None):
    """Fig. 19: the joint-1 reaction torque [n_x, n_y, n_z] (N·mm, world axes, about joint
    1's origin) against time; dry solid, wet dashed."""
    runs = [r for r in (dry, wet) if r is not None]
    fig, axes = _axes(3)
    for run, style in ((dry, DRY_STYLE), (wet, WET_STYLE)):
        if run is None:
            continue
        r = run.result
        for c, ax in enumerate(axes):
            ax.plot(r.t, _finite(r.joint_wrench[:, 0, c]) * _MM, **style)
    for c, ax in enumerate(axes):
        ax.set_ylabel(f"n_{'xyz'[c]} [N·mm]")
    _time_limits(axes, runs)
    fig.suptitle(
        "Fig. 19 (paper): joint 1 reaction torque X (Y, Z below) [N·mm]\n"
        f"printed: “{FIG19_PRINTED}”"
    )
    _legend(fig, _dry_wet_handles(dry, wet))
    return fig


def vehicle_figure(run: Run):
    """The vehicle reference point in the world: position, velocity and acceleration, X and
    Y (mm, mm/s, mm/s²)."""
    fig, axes = _axes(3)
    r, v = run.result, run.vehicle
    for ax, q in zip(axes, _QUANTITIES, strict=True):
        for a, style in ((0, {"color": "C0", "lw": 1.8}), (1, {"color": "C2", "lw": 1.8})):
            ax.plot(r.t, v[f"base_{q}"][:, a] * _MM, **style)
        ax.set_ylabel(f"{q} [{_QUANTITIES[q][1]}]")
    _time_limits(axes, [run])
    fig.suptitle(
        "Vehicle reference point, world frame (the paper's “Part 2” if ADAMS' PART_1 is the "
        "ground)\nposition, velocity and acceleration in X and Y"
    )
    _legend(fig, [_line("X", color="C0", lw=1.8), _line("Y", color="C2", lw=1.8)])
    return fig


# ------------------------------------------------------------------------------ torques
def torque_figure(dry: Run | None, wet: Run | None, what: str):
    """The joint torques (N·m / N) against time, one panel per joint, dry solid and wet
    dashed, peaks in the corner."""
    from hydroarm.viz.sim_plots import _peak

    runs = [r for r in (dry, wet) if r is not None]
    r0 = runs[0].result
    fig, axes = _axes(r0.n)
    units = r0.quantity_units("tau")
    for j, ax in enumerate(axes):
        peaks = []
        for run, style in ((dry, DRY_STYLE), (wet, WET_STYLE)):
            if run is None:
                continue
            ax.plot(run.result.t, _finite(run.result.tau[:, j]), **style)
            peaks.append(f"{run.environment} {_peak(run.result.tau[:, j]):.3g}")
        ax.set_ylabel(f"{r0.joint_names[j]} [{units[j]}]")
        ax.set_title(f"peak |τ|: {', '.join(peaks)} {units[j]}", loc="right", fontsize="x-small")
    _time_limits(axes, runs)
    fig.suptitle(f"{what}: joint torques" + (", with and without water" if dry and wet else ""))
    _legend(fig, _dry_wet_handles(dry, wet))
    return fig


def breakdown_figure(run: Run):
    """τ by effect of one run (sim_plots.torque_by_effect_figure), its environment named."""
    from hydroarm.viz.sim_plots import torque_by_effect_figure

    fig = torque_by_effect_figure(run.result)
    first, *rest = fig._suptitle.get_text().split("\n")
    first = first.replace(": Joint torque by effect", f" in {run.environment}: torque by effect")
    rest = [line for line in rest if line != run.environment]  # named on the first line
    fig.suptitle("\n".join([first, *rest]))
    return fig


# ------------------------------------------------------------------------------ the set
def _sides(dry: Run | None, wet: Run | None) -> str:
    """What a dry-solid, wet-dashed figure's lines are: "solid: vacuum; dashed: seawater 15 °C"
    for both, "in seawater 15 °C" for one."""
    if dry is not None and wet is not None:
        return f"solid: {dry.environment}; dashed: {wet.environment}"
    return f"in {(dry or wet).environment}"


@dataclass(frozen=True)
class FigureSpec:
    """A figure to draw: file ``stem``, report ``caption``, ``make()`` → Figure."""

    stem: str
    caption: str
    make: Callable[[], Any]


def _variant_pair(groups: list[RunGroup]) -> tuple[RunGroup | None, RunGroup | None]:
    text = next((g for g in groups if g.variant == "text"), None)
    table = next((g for g in groups if g.variant == "table"), None)
    return (text or table), (table if text is not None else None)


def figure_specs(runs: Sequence[Run]) -> list[FigureSpec]:
    """Every figure the runs have data for, in the report's order: Figs 4-6 (paper
    trajectory runs), the Table I torques; Figs 7-19 and the vehicle (the adams runs); the
    simulation's tracking and torques; generic figures for any other run."""
    from hydroarm.viz.sim_plots import joint_figure, tracking_error_figure

    groups = group_runs(runs)
    specs: list[FigureSpec] = []
    paper = [g for g in groups if g.role == "paper-trajectory"]
    main, other = _variant_pair(paper)
    if main is not None:
        m = main.first
        o = other.first if other is not None else None
        for number, _, printed, _ in PAPER_JOINT_FIGURES:
            stem = f"fig{number:02d}_{printed.split(' (')[0].lower().replace(' ', '_')}"
            cap = (
                f"Fig. {number} (paper): {printed}. Run {m.key}"
                + (f", dashed: run {o.key} (θ3f = +π/6, Table I's row 3 as printed)" if o else "")
                + "."
            )
            specs.append(
                FigureSpec(stem, cap, lambda n=number, m=m, o=o: joint_motion_figure(n, m, o))
            )
    for g in groups:
        dry, wet = g.pair
        keys = " and ".join(r.key for r in (dry, wet) if r is not None)
        label = g.name + (f" (variant {g.variant})" if g.role == "paper-trajectory" else "")
        if g.role == "adams":
            for spec in PAPER_COM_FIGURES:
                name = g.first.result.link_names[spec.link - 1]
                stem = (
                    f"fig{spec.number:02d}_link{spec.link}_cm_{spec.quantity}_"
                    f"{_AXES[spec.axis].lower()}"
                )
                cap = (
                    f"Fig. {spec.number} (paper): printed “{spec.printed}”; hydroarm: link "
                    f"{spec.link} ({name}) CM {spec.quantity} {_AXES[spec.axis]}, world frame "
                    f"(top, with the vehicle reference point) and vehicle frame (bottom). "
                    + (f"Reading: {spec.note}. " if spec.note else "")
                    + f"Runs {keys}: the prescribed motion, so dry and wet coincide."
                )
                specs.append(
                    FigureSpec(stem, cap, lambda s=spec, d=dry, w=wet: com_figure(s, d, w))
                )
            specs.append(
                FigureSpec(
                    "fig19_joint1_reaction_torque",
                    f"Fig. 19 (paper): printed “{FIG19_PRINTED}”; hydroarm: {FIG19_NOTE}. "
                    f"Runs {keys}.",
                    lambda d=dry, w=wet: fig19_figure(d, w),
                )
            )
            specs.append(
                FigureSpec(
                    f"{g.slug}_vehicle",
                    "The vehicle reference point (the vehicle frame's origin) in the world: "
                    f"position, velocity, acceleration in X and Y. Run {g.first.key}.",
                    lambda r=g.first: vehicle_figure(r),
                )
            )
        if g.role == "simulation":
            r = (wet or dry).result
            specs.append(
                FigureSpec(
                    f"{g.slug}_tracking",
                    f"{label}: joint positions, actual and reference. Run {(wet or dry).key}.",
                    lambda r=r: joint_figure(r, "q", "Joint displacement"),
                )
            )
            specs.append(
                FigureSpec(
                    f"{g.slug}_tracking_error",
                    f"{label}: tracking error q − q_ref. Run {(wet or dry).key}.",
                    lambda r=r: tracking_error_figure(r),
                )
            )
        if g.role == "prescribed":
            r = g.first.result
            specs.append(
                FigureSpec(
                    f"{g.slug}_joint_motion",
                    f"{label}: the prescribed joint positions. Run {g.first.key}.",
                    lambda r=r: joint_figure(r, "q", "Prescribed joint displacement"),
                )
            )
        what = {"adams": "Section VII (ADAMS) reconstructed", "paper-trajectory": "Table I"}
        title = what.get(g.role, label)
        if g.role == "paper-trajectory" and g.variant == "table":
            title = "Table I, θ3f = +π/6 (row 3 as printed)"
        torque_note = (
            "Fig. 19's joint torques as the drives supply them; "
            if g.role == "adams"
            else (
                "not in the paper (its eq. 21 in vacuum); " if g.role == "paper-trajectory" else ""
            )
        )
        specs.append(
            FigureSpec(
                f"{g.slug}_torques",
                f"{label}: joint torques, {torque_note}{_sides(dry, wet)}. "
                f"Run{'s' if dry and wet else ''} {keys}.",
                lambda d=dry, w=wet, t=title: torque_figure(d, w, t),
            )
        )
        run = wet or dry  # in water every effect shows; in vacuum only the rigid ones
        if run.result.tau_effects:
            specs.append(
                FigureSpec(
                    f"{g.slug}_torque_by_effect",
                    f"{label}: joint torque by effect in {run.environment} (the parts sum to "
                    f"τ). Run {run.key}.",
                    lambda run=run: breakdown_figure(run),
                )
            )
    seen: dict[str, int] = {}
    out = []
    for s in specs:  # unique stems
        k = seen.get(s.stem, 0)
        seen[s.stem] = k + 1
        out.append(s if k == 0 else FigureSpec(f"{s.stem}_{k + 1}", s.caption, s.make))
    return out


def render_figures(
    runs: Sequence[Run], svg: bool = False, progress: Callable[[float], None] | None = None
) -> list[Rendered]:
    """Every figure of ``figure_specs(runs)`` rendered (PNG, and SVG with ``svg``)."""
    specs = figure_specs(runs)
    out = []
    for k, spec in enumerate(specs):
        fig = spec.make()
        try:
            title = fig._suptitle.get_text() if fig._suptitle is not None else spec.stem
            png = figure_bytes(fig, "png", DPI)
            sv = figure_bytes(fig, "svg", DPI) if svg else None
        finally:
            fig.clear()
        out.append(Rendered(spec.stem, title, spec.caption, png, sv))
        if progress is not None:
            progress((k + 1) / len(specs))
    return out


def write_figures(rendered: Sequence[Rendered], directory: str | Path) -> list[Path]:
    """Write each rendered figure as ``<stem>.png`` (and ``.svg``) to ``directory``
    (created), atomically; returns the paths."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for r in rendered:
        write_atomic(out / f"{r.stem}.png", r.png)
        written.append(out / f"{r.stem}.png")
        if r.svg is not None:
            write_atomic(out / f"{r.stem}.svg", r.svg)
            written.append(out / f"{r.stem}.svg")
    return written


def plot_prescribed(
    result: Result,
    directory: str | Path,
    formats: Sequence[str] = ("png",),
    figures: Sequence[str] | None = None,
) -> list[Path]:
    """The figures of one prescribed run (Result.plot of a prescribed run): its figure set as
    a run of its own (for ``adams``: Figs 7-19 and the vehicle; always the torques and τ by
    effect), the stems ``figures`` of them (default all), in each of ``formats``, written to
    ``directory`` atomically; returns the paths, figure by figure."""
    from hydroarm.errors import InputError
    from hydroarm.viz.plots import figure_formats

    fmts = figure_formats(formats)
    key = result.scenario_name or "run"
    specs = figure_specs([Run(key, result)])
    if figures is not None:
        if isinstance(figures, str):
            raise InputError(f"figures must be a list of figure names, got {figures!r}")
        stems = [s.stem for s in specs]
        unknown = [f for f in figures if f not in stems]
        if unknown:
            raise InputError(f"unknown figure {unknown[0]!r}; this run draws {stems}")
        specs = [s for s in specs if s.stem in figures]
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for spec in specs:
        fig = spec.make()
        try:
            for fmt in fmts:
                write_atomic(out / f"{spec.stem}.{fmt}", figure_bytes(fig, fmt, DPI))
                written.append(out / f"{spec.stem}.{fmt}")
        finally:
            fig.clear()
    return written


__all__ = [
    "PAPER_COM_FIGURES",
    "PAPER_JOINT_FIGURES",
    "PaperComFigure",
    "Rendered",
    "Run",
    "RunGroup",
    "figure_specs",
    "group_runs",
    "plot_prescribed",
    "render_figures",
    "write_figures",
]
