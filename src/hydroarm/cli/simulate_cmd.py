"""``hydroarm simulate``: run a scenario, write results and figures, print a summary."""

from __future__ import annotations

import contextlib
import time
from pathlib import Path

import click

from hydroarm.cli.core import cli, emit_json, json_option, note


class _ProgressBar:
    """A rich progress bar that appears only once a run has lasted more than ``after`` s."""

    def __init__(self, label: str, enabled: bool, after: float = 1.0):
        self.label, self.enabled, self.after = label, enabled, after
        self.t0 = time.perf_counter()
        self.bar = None
        self.task = None

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            if time.perf_counter() - self.t0 < self.after or fraction >= 1.0:
                return
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(
                TextColumn(self.label),
                BarColumn(),
                TextColumn("{task.percentage:>3.0f}%"),
                TimeRemainingColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=1.0)
        self.bar.update(self.task, completed=fraction)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def _load_scenario(scenario: str, overrides: tuple[str, ...]):
    """The Scenario ``scenario`` with the --set ``overrides`` (a figure worker's first job)."""
    from hydroarm.sim.scenario import load_scenario

    return load_scenario(scenario, overrides=list(overrides))


def _plot(result, out: Path, formats: tuple[str, ...], figures: tuple[str, ...]) -> list[Path]:
    """Draw ``result``'s figures ``figures`` (the scenario's simulation figures; a prescribed
    run draws its own set) into ``out`` in ``formats``; returns the paths (the figure
    process's last job)."""
    return result.plot(out, formats, figures=None if result.prescribed else figures)


def _limit_lines(result) -> list[str]:
    """One line per joint that reached its effort limit: a simulated run's time saturated,
    the intervals and the longest, and the final error when the run ends saturated; a
    prescribed run's time the required torque is beyond the limit and its peak."""
    if result.effort_limits is None:
        return []
    lines = []
    units = result.quantity_units("tau")
    for j, name in enumerate(result.joint_names):
        at = result.limit_summary(j)
        if not at["intervals"]:
            continue
        lim = float(result.effort_limits[j])
        hit = " and ".join(f"{x:g}" for x in at["limits_hit"])
        span = (
            f"{at['time_s']:.4g} s in {at['intervals']} interval"
            f"{'s' if at['intervals'] > 1 else ''} (longest {at['longest_s']:.4g} s)"
        )
        if result.prescribed:
            lines.append(
                f"effort limit exceeded: joint {name} needs up to {result.peak_tau[j]:.4g} "
                f"{units[j]} against its limit {lim:g} {units[j]}, beyond it for {span}"
            )
            continue
        text = f"saturated: joint {name} at {hit} {units[j]} for {span}"
        if at["at_end"]:
            unit = result.units[j]
            text += f", to the end: final error {at['final_error']:.4g} {unit}"
        lines.append(text)
    return lines


def _print_summary(result, out: Path, files: list[Path]) -> None:
    from hydroarm.cli.tables import vec
    from hydroarm.sim.result import run_label

    click.echo(
        f"{run_label(result.model_name, result.scenario_name)}: {result.duration:g} s, "
        f"{result.samples} samples -> {out}"
    )
    if "environment" in result.meta:
        click.echo(f"environment: {result.meta['environment']}")
    if result.meta.get("mode") == "prescribed":
        click.echo("prescribed motion: inverse dynamics along it (no tracking error)")
    else:
        click.echo(f"tracking error RMS [rad]   {vec(result.tracking_rms, 4)}")
        click.echo(f"tracking error max [rad]   {vec(result.tracking_max, 4)}")
    limits = result.effort_limits
    peak = result.peak_tau
    line = f"peak torque [N·m]          {vec(peak, 4)}"
    if limits is not None:
        line += f"  (limits {vec(limits, 4)})"
    click.echo(line)
    for text in _limit_lines(result):
        click.echo(text)
    if result.energy:
        e = result.energy
        click.echo(
            f"energy [J]: start {e['total'][0]:.4g}, end {e['total'][-1]:.4g}, "
            f"work in {e['work_in'][-1]:.4g}, dissipated {e['dissipated'][-1]:.4g}"
            + (f", flow work {e['flow_work'][-1]:.4g}" if "flow_work" in e else "")
            + (f", Munk couples' work {e['munk_work'][-1]:.4g}" if "munk_work" in e else "")
        )
    if result.events:
        click.echo(f"events: {len(result.events)} (first: {result.events[0].message})")
    click.echo(f"wrote {len(files)} files")


@cli.command("simulate")
@click.argument("scenario", required=False, default="seed", metavar="[SCENARIO]")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    default=None,
    help="Output folder (default: the scenario's output.directory, hydroarm-out/<name>).",
)
@click.option(
    "--set",
    "overrides",
    multiple=True,
    metavar="KEY=VALUE",
    help="Override a scenario field, e.g. --set controller.kp=[60,150,80] --set duration=2.",
)
@click.option(
    "--force",
    is_flag=True,
    help="Run a fixed-step scenario that the stiffness check refuses (as --set force=true); "
    "steps whose local error estimate exceeds step_tolerance are reported as events.",
)
@click.option("--no-plots", is_flag=True, help="Write the data files only.")
@click.option("--svg", is_flag=True, help="Also write the figures as SVG.")
@json_option
def simulate_command(
    scenario: str,
    out_dir: Path | None,
    overrides: tuple[str, ...],
    force: bool,
    no_plots: bool,
    svg: bool,
    as_json: bool,
) -> None:
    """Simulate SCENARIO (a built-in name or a .toml file; default: the built-in `seed`),
    write the results (CSV, NPZ, summary.json) and figures to --out, and print a summary:
    tracking error, peak torques, the time each joint spent at its effort limit (and the final
    error of a run that ends there), energy. The figures are the scenario's output.figures:
    all but the energy figure unless asked for, e.g.
    --set 'output.figures=["tracking_error","energy"]'.

    A diverging run stops with an error naming the time and the state; what was computed up to
    then is written all the same. A fixed-step run too stiff for its step (a joint's friction,
    damping or gains over its inertia beyond the integrator's stability bound) is refused with
    the joint, the term and the fixes, unless --force.

    The first run compiles the simulation kernels once (one line on stderr says so); later
    runs load them from Numba's cache.
    """
    from hydroarm.first_run import FirstRun
    from hydroarm.sim.simulate import SimulationError, simulate, warm_kernels
    from hydroarm.viz import sim_plots

    if force:
        overrides = (*overrides, "force=true")

    # One figure process (a one-worker pool), forked first: it reads and validates the
    # scenario file (pydantic) while this process loads the compiled kernels (Numba), then
    # imports matplotlib and makes the empty figures during the run; after it, it draws the
    # figures (Result.plot, with drawers forked from it: they inherit matplotlib and the
    # empty figures) while this process writes the data files. This process imports the
    # resolved Scenario's classes only (sim/scenario_types.py), not the file schemas.
    pool = None if no_plots else sim_plots.figure_pool(1, prepare=False)
    try:
        loading = None if pool is None else pool.submit(_load_scenario, scenario, overrides)
        if pool is not None:
            pool.submit(sim_plots.figure_modules)
        first = FirstRun(note)  # the marker missing or stale: stale caches deleted
        warm_kernels()
        sc = None
        with contextlib.suppress(Exception):  # an invalid file is read again here to report it
            sc = loading.result() if loading is not None else None
        if sc is None:
            sc = _load_scenario(scenario, overrides)
        out = out_dir if out_dir is not None else Path(sc.output.directory)
        plots = sc.output.plots and not no_plots
        formats = ("png", "svg") if svg or sc.output.svg else ("png",)
        figures = sc.output.figures
        preparing = []  # its empty figures, made during the run
        if plots and pool is not None:
            with contextlib.suppress(RuntimeError):  # a broken pool
                preparing = sim_plots.prepare_figures(pool, sc.model.dof, figures, sc.duration)
        first.compile(sc)  # a kind of run not compiled yet: one line, then compiled
        bar = _ProgressBar(f"simulating {sc.name}", enabled=not as_json)
        try:
            result = simulate(sc, progress=bar)
        except SimulationError as exc:
            bar.close()
            if exc.result is not None:
                exc.result.save(out)
            raise
        finally:
            bar.close()
        first.done(sc)
        for job in preparing:  # those not yet made: made as the figures are drawn
            job.cancel()
        drawing = None
        if plots and pool is not None:  # drawn there while the data is written here
            with contextlib.suppress(RuntimeError):  # a broken pool: drawn here
                drawing = pool.submit(_plot, result, out, formats, figures)
        files = result.save(out)
        if plots:
            paths = None
            with contextlib.suppress(Exception):  # a figure process that died: drawn here
                paths = drawing.result() if drawing is not None else None
            files += paths if paths is not None else _plot(result, out, formats, figures)
    finally:
        if pool is not None:
            pool.shutdown(cancel_futures=True)
    if as_json:
        emit_json(
            {
                "scenario": sc.name,
                "out": str(out),
                "summary": result.summary(),
                "files": [str(f) for f in files],
            }
        )
        return
    _print_summary(result, out, files)
