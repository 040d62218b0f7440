"""Figures of a simulation Result (hydroarm.sim.result), drawn like viz/plots.py: a Figure on
the Agg canvas (no pyplot), fixed margins, grids, legends outside the axes, written
atomically (PNG, and SVG on request).

One subplot per joint with a shared time axis t [s]; revolute joints in degrees, prismatic
ones in metres. matplotlib is imported inside the functions: importing this module stays
light.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from hydroarm.sim.result import ENERGY_WORKS, run_label
from hydroarm.viz.plots import DPI, figure_bytes, save_figure

if TYPE_CHECKING:
    from concurrent.futures import Future, ProcessPoolExecutor

    from hydroarm.sim.result import Result

#: makes an empty figure: (rows, width [in]) -> (figure, axes (rows,)); _figure or a Blanks
BlankMaker = Callable[..., tuple[Any, list]]
#: an effect whose peak stays below this share of the joint's largest one is left out
NEGLIGIBLE = 0.01
#: effort-limit lines are drawn when the peak torque reaches this share of the limit
LIMIT_LINES_FROM = 0.2
WIDTH = 8.0
#: widths of the torque-by-effect and energy figures, with their legends on the right [in]
EFFECT_WIDTH = WIDTH + 2.2
ENERGY_WIDTH = WIDTH + 1.5
#: event kind: colour, marker (None: a vertical line), legend text
EVENT_STYLE = {
    "joint_limit": ("C1", "v", "joint limit reached"),
    "saturation": ("C4", "v", "torque saturated"),
    "effort_limit": ("C4", "^", "required τ beyond the effort limit"),
    "diverged": ("C3", None, "diverged"),
    "step_error": ("C5", "x", "step error above step_tolerance"),
}
#: events drawn at the effort limit they hit on the torque figure (at the top elsewhere)
LIMIT_EVENTS = ("saturation", "effort_limit")
_DEG = 180.0 / math.pi
_DISPLAY = {
    "revolute": {"q": (_DEG, "deg"), "qd": (_DEG, "deg/s"), "qdd": (_DEG, "deg/s²")},
    "prismatic": {"q": (1.0, "m"), "qd": (1.0, "m/s"), "qdd": (1.0, "m/s²")},
}
JOINT_FIGURES = (
    ("joint_displacement", "q", "Joint displacement"),
    ("joint_velocity", "qd", "Joint velocity"),
    ("joint_acceleration", "qdd", "Joint acceleration"),
)
#: every figure of a Result, in drawing order (file stems)
FIGURE_NAMES = (
    *(stem for stem, _, _ in JOINT_FIGURES),
    "tracking_error",
    "joint_torques",
    "torque_by_effect",
    "energy",
)
#: the figures drawn unless others are asked for: all but the energy figure, which is one
#: figure in seven of `hydroarm simulate`'s time and is drawn on request (output.figures)
DEFAULT_FIGURES = FIGURE_NAMES[:-1]


def _finite(y: np.ndarray) -> np.ndarray:
    """``y`` with non-finite entries as NaN (gaps in the curve, not a broken axis)."""
    return np.where(np.isfinite(y), y, np.nan)


def _peak(y: np.ndarray) -> float:
    """max |y| over the finite entries (0 if none)."""
    y = np.abs(y[np.isfinite(y)])
    return float(y.max()) if y.size else 0.0


def _figure(rows: int, width: float = WIDTH):
    """(figure, axes (rows,)) stacked subplots sharing the time axis."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    height = max(3.4, 1.5 + 1.75 * rows)
    fig = Figure(figsize=(width, height), dpi=DPI)
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, list(axes)


def _layout(fig, right_in: float = 0.0, bottom_in: float = 0.0) -> None:
    """Fixed margins in inches (rather than constrained layout: benchmarks/README.md): room
    for the y labels on the left, the title on top, and a legend to the right
    (``right_in``) or below (``bottom_in``)."""
    w, h = fig.get_size_inches()
    title = fig._suptitle.get_text() if fig._suptitle is not None else ""
    top_in = 0.35 + 0.22 * (title.count("\n") + 1)
    fig.subplots_adjust(
        left=0.95 / w,
        right=1.0 - (0.2 + right_in) / w,
        top=1.0 - top_in / h,
        bottom=(0.5 + bottom_in) / h,
        hspace=0.28,
    )


def _title(r: Result, what: str) -> str:
    """The figure's title: the run and what is drawn, then the run's environment (its
    description, when the run records it), then a partial run's end."""
    label = run_label(r.model_name, r.scenario_name)
    title = f"{label}: {what}" if label else what
    if r.meta.get("environment"):
        title += f"\n{r.meta['environment']}"
    if not r.complete:
        end = f"at t = {r.t[-1]:.4g} s" if r.samples else "before the first sample"
        title += f"\npartial run: stopped {end}"
    return title


def _time_range(r: Result) -> tuple[float, float] | None:
    """The time axis' range: the samples, and a divergence reported after the last one."""
    if not r.samples:
        return None
    late = [e.time for e in r.events if e.kind == "diverged"]
    lo, hi = float(r.t[0]), max([float(r.t[-1]), *late])
    return (lo, hi) if hi > lo else None


def _set_time_axis(axes: list, r: Result) -> None:
    axes[-1].set_xlabel("t [s]")
    span = _time_range(r)
    if span is not None:
        axes[-1].set_xlim(*span)


def limit_hit(r: Result, joint: int, time: float) -> float:
    """The signed effort limit of ``joint`` that τ reached at ``time`` (s): ±limit with the
    sign of τ at the sample nearest that time."""
    k = int(np.clip(np.searchsorted(r.t, time), 0, r.samples - 1))
    if k > 0 and abs(r.t[k - 1] - time) < abs(r.t[k] - time):
        k -= 1
    return math.copysign(float(r.effort_limits[joint]), float(r.tau[k, joint]))


def _mark_events(ax, r: Result, joint: int | None, at_limit: bool = False) -> set[str]:
    """Events of ``joint`` (and those of no joint; all for None) within the time axis as
    markers along the top of ``ax`` (a vertical line for a divergence); with ``at_limit``
    (the torque figure), a saturation (LIMIT_EVENTS) at the limit it hit (limit_hit), in
    data coordinates. Returns the kinds drawn."""
    span = _time_range(r)
    lo, hi = span if span is not None else (-math.inf, math.inf)
    limits = r.effort_limits
    drawn = set()
    for kind, (color, marker, _) in EVENT_STYLE.items():
        times = [
            e.time
            for e in r.events
            if e.kind == kind and (joint is None or e.joint in (None, joint)) and lo <= e.time <= hi
        ]
        if not times:
            continue
        drawn.add(kind)
        style = {"ls": "none", "marker": marker, "ms": 5, "color": color, "alpha": 0.8}
        if marker is None:
            for time in times[:10]:
                ax.axvline(time, color=color, ls="-.", lw=1.3)
        elif (
            at_limit
            and kind in LIMIT_EVENTS
            and joint is not None
            and limits is not None
            and math.isfinite(limits[joint])
            and r.samples
        ):
            ax.plot(times, [limit_hit(r, joint, x) for x in times], gid=kind, **style)
        else:
            y = np.full(len(times), 0.96)
            ax.plot(times, y, transform=ax.get_xaxis_transform(), gid=kind, **style)
    return drawn


def _finish(fig, axes: list, r: Result, title: str, handles: list, events: set[str]) -> None:
    """Grids, the shared time axis, the title and one legend below the axes."""
    from matplotlib.lines import Line2D

    for ax in axes:
        ax.grid(True, alpha=0.35)
    _set_time_axis(axes, r)
    fig.suptitle(title)
    for kind, (color, marker, text) in EVENT_STYLE.items():
        if kind in events:
            ls = "none" if marker else "-."
            handles.append(Line2D([], [], color=color, marker=marker, ls=ls, label=text))
    legend_below(fig, handles, wrap_cols=3)


def legend_below(fig, handles: list, wrap_cols: int, width: int = 90) -> None:
    """One legend centred below the axes, on one row if its labels fit in about ``width``
    characters, else in ``wrap_cols`` columns; then the fixed layout with room for it."""
    if not handles:
        _layout(fig)
        return
    chars = sum(len(h.get_label()) + 6 for h in handles)
    ncols = len(handles) if chars <= width else wrap_cols
    rows = math.ceil(len(handles) / ncols)
    fig.legend(
        handles=handles,
        loc="lower center",
        bbox_to_anchor=(0.5, 0.0),
        ncols=ncols,
        fontsize="small",
        frameon=False,
    )
    _layout(fig, bottom_in=0.12 + 0.22 * rows)


def _info(ax, text: str) -> None:
    """``text`` above the top right corner of ``ax``: outside the axes, over no data."""
    ax.set_title(text, loc="right", fontsize="x-small", pad=2.0)


def _style(r: Result) -> dict[str, Any]:
    """Line keywords: dots as well for very short (partial) runs."""
    return {"marker": "."} if r.samples < 3 else {}


def joint_figure(r: Result, quantity: str, what: str, blank: BlankMaker | None = None):
    """Reference (dashed) and actual (solid) ``quantity`` ("q", "qd", "qdd") per joint.
    ``blank`` makes the empty figure (default _figure; this and the other figure functions)."""
    from matplotlib.lines import Line2D

    fig, axes = (blank or _figure)(r.n, WIDTH)
    events: set[str] = set()
    actual, ref = getattr(r, quantity), getattr(r, f"{quantity}_ref")
    for j, ax in enumerate(axes):
        scale, unit = _DISPLAY[r.joint_types[j]][quantity]
        ax.plot(r.t, _finite(actual[:, j]) * scale, color="C0", lw=1.9, **_style(r))
        ax.plot(r.t, _finite(ref[:, j]) * scale, color="k", ls="--", lw=1.1, **_style(r))
        ax.set_ylabel(f"{r.joint_names[j]} [{unit}]")
        events |= _mark_events(ax, r, j)
    handles = [
        Line2D([], [], color="C0", lw=1.9, label="actual"),
        Line2D([], [], color="k", ls="--", lw=1.1, label="reference"),
    ]
    _finish(fig, axes, r, _title(r, what), handles, events)
    return fig


def _error_scale(joint_type: str, peak: float) -> tuple[float, str]:
    """(factor, unit) that shows a tracking error of size ``peak`` (rad / m) readably."""
    if joint_type == "revolute":
        return (1e3, "mrad") if peak < 0.05 else (_DEG, "deg")
    return (1e3, "mm") if peak < 0.05 else (1.0, "m")


def error_scales(r: Result) -> list[tuple[float, str]]:
    """(factor, unit) per joint of the tracking-error figure: one unit for every revolute
    joint (mrad, or deg when the largest revolute error reaches 0.05 rad) and one for every
    prismatic joint (mm, or m from 0.05 m)."""
    e = r.tracking_error
    peak = {
        kind: max((_peak(e[:, j]) for j in range(r.n) if r.joint_types[j] == kind), default=0.0)
        for kind in set(r.joint_types)
    }
    return [_error_scale(kind, peak[kind]) for kind in r.joint_types]


def tracking_error_figure(r: Result, blank: BlankMaker | None = None):
    """q − q_ref per joint, in one angle unit for every revolute joint (mrad or deg, by the
    largest error) and one length unit for every prismatic one (mm or m), with its rms and
    max."""
    fig, axes = (blank or _figure)(r.n, WIDTH)
    events: set[str] = set()
    e = r.tracking_error
    rms, mx = r.tracking_rms, r.tracking_max
    scales = error_scales(r)
    for j, ax in enumerate(axes):
        scale, unit = scales[j]
        ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
        ax.plot(r.t, _finite(e[:, j]) * scale, color="C3", lw=1.5, **_style(r))
        ax.set_ylabel(f"{r.joint_names[j]} [{unit}]")
        _info(ax, f"rms {rms[j] * scale:.3g} {unit}, max |e| {mx[j] * scale:.3g} {unit}")
        events |= _mark_events(ax, r, j)
    _finish(fig, axes, r, _title(r, "Tracking error q − q_ref"), [], events)
    return fig


def torque_figure(r: Result, blank: BlankMaker | None = None):
    """Applied τ per joint, ±effort limit dotted (meta["effort_limits"]) when it is in reach."""
    from matplotlib.lines import Line2D

    fig, axes = (blank or _figure)(r.n, WIDTH)
    events: set[str] = set()
    limits = r.effort_limits
    units = r.quantity_units("tau")
    lines = False
    for j, ax in enumerate(axes):
        ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
        ax.plot(r.t, _finite(r.tau[:, j]), color="C0", lw=1.6, **_style(r))
        ax.set_ylabel(f"{r.joint_names[j]} [{units[j]}]")
        peak = _peak(r.tau[:, j])
        text = f"peak |τ| {peak:.3g} {units[j]}"
        if limits is not None and math.isfinite(limits[j]):
            lim = float(limits[j])
            text += f" ({100 * peak / lim:.0f} % of the limit {lim:.3g} {units[j]})"
            at = r.limit_summary(j)
            if at["intervals"]:
                text += f"; at the limit {at['time_s']:.3g} s"
            if peak >= LIMIT_LINES_FROM * lim:
                lines = True
                for s in (1.0, -1.0):
                    ax.axhline(s * lim, color="0.3", ls=":", lw=1.3)
        _info(ax, text)
        events |= _mark_events(ax, r, j, at_limit=True)
    handles = [Line2D([], [], color="C0", lw=1.6, label="applied τ")]
    if lines:
        handles.append(Line2D([], [], color="0.3", ls=":", lw=1.3, label="± effort limit"))
    _finish(fig, axes, r, _title(r, "Joint torques / forces"), handles, events)
    return fig


def significant_effects(r: Result, share: float = NEGLIGIBLE) -> list[str]:
    """The effects whose peak reaches ``share`` of the largest effect (or of τ) on some joint."""
    if not r.tau_effects:
        return []
    peaks = {k: np.array([_peak(v[:, j]) for j in range(r.n)]) for k, v in r.tau_effects.items()}
    scale = np.max([*peaks.values(), [_peak(r.tau[:, j]) for j in range(r.n)]], axis=0)
    return [k for k, p in peaks.items() if np.any((p > 0) & (p >= share * scale))]


def _legend_label(effect: str) -> str:
    """An effect's label (EFFECT_LABELS) for a legend at the right: a comma's clause on its
    own line."""
    from hydroarm.plant.breakdown import EFFECT_LABELS

    return EFFECT_LABELS[effect].replace(", ", ",\n")


def torque_by_effect_figure(r: Result, blank: BlankMaker | None = None):
    """τ by physical effect, one line per non-negligible effect, applied τ in black."""
    from matplotlib.lines import Line2D

    from hydroarm.plant.breakdown import EFFECTS

    keep = significant_effects(r)
    left_out = [k for k in r.tau_effects if k not in keep]
    fig, axes = (blank or _figure)(r.n, EFFECT_WIDTH)
    units = r.quantity_units("tau")
    for j, ax in enumerate(axes):
        ax.axhline(0.0, color="0.6", lw=0.8, zorder=0)
        ax.plot(r.t, _finite(r.tau[:, j]), color="k", lw=1.0, alpha=0.8, **_style(r))
        for k in keep:
            color = f"C{EFFECTS.index(k) % 10}"
            ax.plot(r.t, _finite(r.tau_effects[k][:, j]), color=color, lw=1.5, **_style(r))
        ax.set_ylabel(f"{r.joint_names[j]} [{units[j]}]")
        ax.grid(True, alpha=0.35)
    _set_time_axis(axes, r)
    title = _title(r, "Joint torque by effect")
    if left_out:
        title += f"\nleft out (below {100 * NEGLIGIBLE:g} % of the largest): {', '.join(left_out)}"
    fig.suptitle(title)
    handles = [Line2D([], [], color="k", lw=1.0, label="applied τ")]
    handles += [
        Line2D([], [], color=f"C{EFFECTS.index(k) % 10}", lw=1.5, label=_legend_label(k))
        for k in keep
    ]
    fig.legend(handles=handles, loc="upper right", bbox_to_anchor=(1.0, 0.9), fontsize="small")
    _layout(fig, right_in=1.9)
    return fig


def energy_figure(r: Result, blank: BlankMaker | None = None):
    """The energy series (J); below, the balance residual ΔE_total − ΔW_in + ΔD − ΔW_flow
    (− ΔW_Munk) when the total, work_in and dissipated series are all recorded (W_flow, W_Munk:
    flow_work and munk_work, when they are)."""
    e = r.energy
    balance = all(k in e for k in ("total", "work_in", "dissipated"))
    fig, axes = (blank or _figure)(2 if balance else 1, ENERGY_WIDTH)
    if not balance:
        fig.set_figheight(4.2)
    ax = axes[0]
    for k, v in e.items():
        lw = 2.2 if k == "total" else 1.5
        ls = "--" if k in ("dissipated", *ENERGY_WORKS) else "-"  # cumulative, not stored
        ax.plot(r.t, _finite(v), lw=lw, ls=ls, label=k.replace("_", " "), **_style(r))
    ax.set_ylabel("E [J]")
    ax.grid(True, alpha=0.35)
    fig.legend(loc="upper right", bbox_to_anchor=(1.0, 0.9), fontsize="small")
    _layout(fig, right_in=1.9)
    if balance:

        def change(x: np.ndarray) -> np.ndarray:
            ok = np.flatnonzero(np.isfinite(x))
            return x - x[ok[0]] if ok.size else x

        res = change(e["total"]) - change(e["work_in"]) + change(e["dissipated"])
        what = "energy balance residual ΔE_total − ΔW_in + ΔD"
        for k, symbol in (("flow_work", "W_flow"), ("munk_work", "W_Munk")):
            if k in e:
                res = res - change(e[k])
                what += f" − Δ{symbol}"
        ax2 = axes[1]
        ax2.axhline(0.0, color="0.6", lw=0.8, zorder=0)
        ax2.plot(r.t, _finite(res), color="k", lw=1.4, **_style(r))
        ax2.set_ylabel("residual [J]")
        ax2.set_title(what, fontsize="small")
        ax2.grid(True, alpha=0.35)
    _set_time_axis(axes, r)
    fig.suptitle(_title(r, "Energy"))
    return fig


def figure_names(names: Sequence[str] | None) -> tuple[str, ...]:
    """``names`` (default DEFAULT_FIGURES) checked against FIGURE_NAMES, in drawing order."""
    if names is None:
        return DEFAULT_FIGURES
    from hydroarm.validation import InputError

    if isinstance(names, str):
        raise InputError(f"figures must be a list of figure names, got {names!r}")
    unknown = [x for x in names if x not in FIGURE_NAMES]
    if unknown:
        raise InputError(f"unknown figure {unknown[0]!r}; the figures are {FIGURE_NAMES}")
    return tuple(x for x in FIGURE_NAMES if x in names)


def figures(
    r: Result, blank: BlankMaker | None = None, names: Sequence[str] | None = None
) -> list[tuple[str, Callable[[], Any]]]:
    """(file stem, figure maker) of the figures ``names`` (default DEFAULT_FIGURES) that ``r``
    has data for, in FIGURE_NAMES order; the makers take their empty figures from ``blank``
    (default: new ones, _figure)."""
    makers: dict[str, Callable[[], Any]] = {
        stem: (lambda q=q, what=what: joint_figure(r, q, what, blank))
        for stem, q, what in JOINT_FIGURES
    }
    makers["tracking_error"] = lambda: tracking_error_figure(r, blank)
    makers["joint_torques"] = lambda: torque_figure(r, blank)
    if r.tau_effects:
        makers["torque_by_effect"] = lambda: torque_by_effect_figure(r, blank)
    if r.energy:
        makers["energy"] = lambda: energy_figure(r, blank)
    return [(stem, makers[stem]) for stem in figure_names(names) if stem in makers]


def blank_shapes(n: int, names: Sequence[str] | None = None) -> list[tuple[int, float]]:
    """(rows, width [in]) of the empty figures that figures(r, names=names) asks for, in its
    order, for a run of ``n`` joints that records τ by effect and the energy balance."""
    shape = {"torque_by_effect": (n, EFFECT_WIDTH), "energy": (2, ENERGY_WIDTH)}
    return [shape.get(stem, (n, WIDTH)) for stem in figure_names(names)]


#: at most this many tick intervals on an axis (matplotlib's AutoLocator, nbins "auto")
AUTO_BINS = 9


def _most_ticks(axis) -> int:
    """The most ticks the auto locator gives ``axis``: its intervals, plus one, plus one beyond
    each end."""
    return min(max(axis.get_tick_space(), 1), AUTO_BINS) + 3


def _make_ticks(axes: list, span: tuple[float, float] | None) -> None:
    """Create the tick objects that drawing ``axes`` will use (a fifth of a figure's drawing
    time is their creation; the ones not used are not drawn): on the time axis those of
    ``span`` (None: as many as it can take), on the value axes as many as fit."""
    for ax in axes:
        x = ax.xaxis
        x.get_major_ticks(
            len(x.get_major_locator().tick_values(*span)) if span is not None else _most_ticks(x)
        )
        ax.yaxis.get_major_ticks(_most_ticks(ax.yaxis))


class Blanks:
    """Empty figures made ahead of use: the simulate command's figure process makes them while
    the simulation runs (prepare_figures), which takes the making of the axes and of their
    ticks (together two fifths of a figure's cost) off the time after the run. A Blanks is a
    BlankMaker:
    ``blanks(rows, width)`` hands out a prepared figure of that shape, or a new one when none
    is left; the pixels are those of a new figure (tests/test_result.py). (A first draw
    ahead of use would save little more: the real drawing redoes the tick positions and the
    text.) ``span`` is the time axis' range if known, (0, duration)."""

    def __init__(self, span: tuple[float, float] | None = None) -> None:
        self._ready: dict[tuple[int, float], list[tuple[Any, list]]] = {}
        self.span = span

    def prepare(self, rows: int, width: float = WIDTH) -> None:
        """Make one empty figure of ``rows`` axes, ``width`` inches wide, with its ticks."""
        fig, axes = _figure(rows, width)
        _make_ticks(axes, self.span)
        self._ready.setdefault((rows, float(width)), []).append((fig, axes))

    def __len__(self) -> int:
        return sum(len(v) for v in self._ready.values())

    def __call__(self, rows: int, width: float = WIDTH) -> tuple[Any, list]:
        ready = self._ready.get((rows, float(width)))
        return ready.pop() if ready else _figure(rows, width)


def render_jobs(
    jobs: list[tuple[str, Callable[[], Any]]], out: Path, formats: Sequence[str]
) -> None:
    """Draw and write (atomically) each (stem, maker) of ``jobs`` in every format. (No
    fig.clear() afterwards: it costs 40 ms a figure, and the garbage collector frees the
    figure, which no pyplot registry holds.)"""
    for stem, make in jobs:
        fig = make()
        for fmt in formats:
            save_figure(fig, out / f"{stem}.{fmt}", fmt)


def figure_modules() -> None:
    """Import what drawing and writing a figure needs (matplotlib's Figure and Agg canvas,
    the PNG writer), ahead of use: an empty one-inch figure is rendered to PNG bytes."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(1.0, 1.0), dpi=DPI)
    FigureCanvasAgg(fig)
    figure_bytes(fig, "png")


def can_fork() -> bool:
    """Whether this platform starts processes by fork (the figure workers need it)."""
    import multiprocessing

    return "fork" in multiprocessing.get_all_start_methods()


def plot_workers(n_figures: int) -> int:
    """How many processes plot_result uses: one per available core, at most one per figure;
    1 where processes cannot be forked (then everything is drawn in this process)."""
    import os

    if not can_fork():
        return 1
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return max(1, min(cores or 1, n_figures))


#: the figures that take longest to draw (most lines and axes), handed out first so that the
#: workers finish together
SLOW_FIGURES = ("torque_by_effect", "energy")


def figure_pool(workers: int, prepare: bool = True) -> ProcessPoolExecutor | None:
    """A pool of ``workers`` figure processes, forked now. With ``prepare`` each imports
    matplotlib as it starts (figure_modules); without, the caller may give them other jobs
    first (the simulate command: reading the scenario file). None where processes cannot be
    forked: then the figures are drawn in this process. Shut it down (``shutdown()`` or a
    ``with`` block) when done."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    if workers < 1 or not can_fork():
        return None
    ctx = multiprocessing.get_context("fork")
    init = figure_modules if prepare else None
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=init)
    pool.submit(int)  # a fork pool starts all its processes at its first job
    return pool


#: the empty figures prepared in this process (prepare_figures), used by draw_figure
PREPARED = None


def prepare_figure(rows: int, width: float, span: tuple[float, float]) -> None:
    """Make one empty figure of ``rows`` axes, ``width`` inches wide, with its ticks for the
    time span ``span`` (s), in this process's PREPARED (made on first use)."""
    global PREPARED
    if PREPARED is None:
        PREPARED = Blanks(span)
    PREPARED.prepare(rows, width)


def prepare_figures(
    pool: ProcessPoolExecutor, joints: int, names: Sequence[str] | None, duration: float
) -> list[Future]:
    """Have ``pool``'s process (a one-worker pool: the simulate command's figure process) make
    the empty figures ``names`` (default DEFAULT_FIGURES) of a run of ``joints`` joints
    lasting ``duration`` s, one job each, SLOW_FIGURES first; the drawers later forked from
    it inherit them. Cancel the jobs not yet started when the figures are wanted."""
    stems = figure_names(names)
    shapes = dict(zip(stems, blank_shapes(joints, stems), strict=True))
    order = sorted(stems, key=lambda x: x not in SLOW_FIGURES)
    span = (0.0, float(duration))
    return [pool.submit(prepare_figure, *shapes[stem], span) for stem in order]


def draw_figure(r: Result, stem: str, out: Path, formats: Sequence[str]) -> None:
    """Draw the figure ``stem`` of ``r`` and write it (atomically) to ``out``/stem.<format>
    for each of ``formats`` (on a prepared empty figure if there is one): one job of a figure
    pool."""
    render_jobs(figures(r, PREPARED, names=[stem]), out, formats)


def start_figures(
    r: Result,
    directory: str | Path,
    svg: bool = False,
    names: Sequence[str] | None = None,
    pool: ProcessPoolExecutor | None = None,
    formats: Sequence[str] | None = None,
) -> Callable[[], list[Path]]:
    """Start drawing the figures ``names`` of ``r`` (as plot_result) into ``directory``
    (created if needed), in ``formats`` (default PNG, and with ``svg`` also SVG), in ``pool``
    (figure_pool; None: none), SLOW_FIGURES first. Returns
    ``finish()``: it waits for them, draws here each figure that a worker did not write (a
    worker that died, or a pool that cannot take jobs; a figure that fails raises here) and
    returns the written paths, figure by figure."""
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    if formats is None:
        formats = ("png", "svg") if svg else ("png",)
    stems = [stem for stem, _ in figures(r, names=names)]
    jobs: dict[str, Future] = {}
    for stem in sorted(stems, key=lambda x: x not in SLOW_FIGURES) if pool else ():
        try:
            jobs[stem] = pool.submit(draw_figure, r, stem, out, formats)
        except RuntimeError:  # a broken or shut-down pool
            break

    def finish() -> list[Path]:
        for stem in stems:
            job = jobs.get(stem)
            if job is None or job.exception() is not None:
                draw_figure(r, stem, out, formats)
        return [out / f"{stem}.{fmt}" for stem in stems for fmt in formats]

    return finish


def plot_result(
    r: Result,
    directory: str | Path,
    svg: bool = False,
    workers: int | None = None,
    names: Sequence[str] | None = None,
    formats: Sequence[str] | None = None,
) -> list[Path]:
    """Write the figures ``names`` of ``r`` (FIGURE_NAMES; default DEFAULT_FIGURES:
    joint_displacement, joint_velocity, joint_acceleration, tracking_error, joint_torques and
    torque_by_effect if τ by effect is recorded; energy, if recorded, on request) to
    ``directory`` (created if needed), in ``formats`` (default PNG, and with ``svg`` also
    SVG), each atomically.
    Returns the written paths, figure by figure.

    matplotlib draws in one thread, so the figures are drawn by a pool of ``workers`` forked
    processes (default plot_workers: one per core; figure_pool, start_figures); 1: in this
    process. A figure that a worker did not write is drawn here."""
    n = len(figures(r, names=names))
    k = plot_workers(n) if workers is None else max(1, min(int(workers), n))
    pool = figure_pool(k) if k > 1 else None
    try:
        return start_figures(r, directory, svg, names, pool, formats)()
    finally:
        if pool is not None:
            pool.shutdown()
