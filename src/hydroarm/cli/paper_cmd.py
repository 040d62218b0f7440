"""``hydroarm reproduce-paper`` and ``hydroarm report``: the paper's scenarios, figures and the
self-contained HTML report (docs/reproduce-paper.md)."""

from __future__ import annotations

import math
from pathlib import Path

import click

from hydroarm.cli.core import cli, emit_json, json_option
from hydroarm.errors import InputError

#: The runs of reproduce-paper: folder, built-in scenario, --set overrides.
PAPER_RUNS: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("trajectory-vacuum", "trajectory", ("environment=vacuum",)),
    ("trajectory-seawater", "trajectory", ("environment=seawater",)),
    ("trajectory-table-vacuum", "trajectory", ("environment=vacuum", "trajectory.variant=table")),
    ("adams-vacuum", "adams", ("environment=vacuum",)),
    ("adams-seawater", "adams", ("environment=seawater",)),
    ("seed", "seed", ()),
    ("seed-vacuum", "seed", ("environment=vacuum",)),
)
#: --short: this share of every scenario's duration.
SHORT_SCALE = 0.1


class _Progress:
    """A rich progress bar on stderr (transient), or nothing."""

    def __init__(self, enabled: bool, total: int):
        self.bar = None
        self.task = None
        if enabled:
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

            self.bar = Progress(
                TextColumn("{task.description}"),
                BarColumn(),
                TextColumn("{task.completed:.1f}/{task.total:.0f}"),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self.bar.start()
            self.task = self.bar.add_task("reproducing the paper", total=total)

    def step(self, what: str, done: float) -> None:
        if self.bar is not None:
            self.bar.update(self.task, description=what, completed=done)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def _scaled_overrides(name: str, overrides: tuple[str, ...], scale: float) -> list[str]:
    """``overrides`` plus a duration of ``scale`` × the scenario's (a whole number of steps,
    at least one output period)."""
    from hydroarm.sim.scenario import load_scenario

    items = list(overrides)
    if scale == 1.0:
        return items
    sc = load_scenario(name, overrides=items)
    period = sc.output_every * sc.dt
    steps = max(sc.output_every, round(scale * sc.duration / sc.dt))
    duration = max(period, steps * sc.dt)
    return items + [f"duration={duration!r}"]


def is_paper_reproduction(runs) -> bool:
    """Whether saved ``runs`` (viz.report.collect_runs) are a reproduce-paper folder: every
    run of PAPER_RUNS in its folder, made from its built-in scenario."""
    names = {r.folder: r.name for r in runs}
    return all(names.get(key) == name for key, name, _ in PAPER_RUNS)


def _run_summary(result, directory: Path) -> dict:
    """The JSON summary of one run saved in ``directory``."""
    return {
        "folder": str(directory),
        "scenario": result.scenario_name,
        "mode": result.meta.get("mode", "simulate"),
        "environment": result.meta.get("environment"),
        "environment_detail": result.meta.get("environment_detail"),
        "samples": result.samples,
        "duration_s": result.duration,
        "peak_tau": [float(x) for x in result.peak_tau],
        "events": len(result.events),
    }


@cli.command("reproduce-paper")
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False, path_type=Path),
    required=True,
    help="Output folder: one subfolder per run, figures/ and report.html.",
)
@click.option(
    "--duration-scale",
    type=float,
    default=None,
    metavar="X",
    help="Run every scenario for X times its duration (0 < X <= 10; e.g. 0.1 for a quick look).",
)
@click.option("--short", is_flag=True, help=f"A quick run: --duration-scale {SHORT_SCALE:g}.")
@click.option("--svg", is_flag=True, help="Also write the figures as SVG.")
@json_option
def reproduce_paper_command(
    out_dir: Path, duration_scale: float | None, short: bool, svg: bool, as_json: bool
) -> None:
    """Reproduce the paper: run the `trajectory` scenario (Table I, in vacuum and seawater, and
    its θ3f = +π/6 variant), `adams` (Section VII reconstructed, in vacuum and seawater) and
    `seed` (the main simulation, in seawater and in vacuum); write every run's data files,
    the figures (Figs 4-19 and the torques with and without water) to figures/, and
    report.html, one self-contained page.
    """
    from hydroarm.sim.scenario import load_scenario
    from hydroarm.sim.simulate import simulate
    from hydroarm.viz.paper_figures import write_figures
    from hydroarm.viz.report import REPORT_FILE, collect_runs, write_report

    if short and duration_scale is not None:
        raise click.UsageError("give either --short or --duration-scale, not both")
    scale = SHORT_SCALE if short else (1.0 if duration_scale is None else duration_scale)
    if not (math.isfinite(scale) and 0.0 < scale <= 10.0):
        raise click.BadParameter(f"{scale!r} is not in (0, 10]", param_hint="'--duration-scale'")
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"{out_dir}: exists and is not a folder")
    out_dir.mkdir(parents=True, exist_ok=True)
    bar = _Progress(not as_json, len(PAPER_RUNS) + 2)
    files: list[Path] = []
    runs: dict[str, dict] = {}
    try:
        for k, (key, name, overrides) in enumerate(PAPER_RUNS):
            bar.step(f"running {key}", k)
            sc = load_scenario(name, overrides=_scaled_overrides(name, overrides, scale))
            result = simulate(
                sc, progress=lambda f, k=k, key=key: bar.step(f"running {key}", k + f)
            )
            files += result.save(out_dir / key)
            runs[key] = _run_summary(result, out_dir / key)
        bar.step("drawing the figures", len(PAPER_RUNS))
        # the report is built from the saved files: `hydroarm report OUT` gives the same page
        saved = collect_runs(out_dir)
        saved = [r for r in saved if r.folder in runs]
        n = len(PAPER_RUNS)
        report, rendered = write_report(
            saved,
            out_dir / REPORT_FILE,
            progress=lambda f: bar.step("drawing the figures", n + f),
            svg=svg,
            paper=True,
        )
        figures = write_figures(rendered, out_dir / "figures")
    finally:
        bar.close()
    files += figures + [report]
    if as_json:
        emit_json(
            {
                "out": str(out_dir),
                "duration_scale": scale,
                "report": str(report),
                "runs": runs,
                "figures": [str(f) for f in figures],
                "files": [str(f) for f in files],
            }
        )
        return
    click.echo(f"reproduced the paper in {out_dir} (durations × {scale:g})")
    for key, s in runs.items():
        peak = ", ".join(f"{x:.4g}" for x in s["peak_tau"])
        click.echo(f"  {key:<24} {s['environment']:<14} peak |τ| [{peak}] N·m")
    click.echo(f"wrote {len(files)} files; the report: {report}")


@cli.command("report")
@click.argument("result_dir", metavar="RESULT_DIR", type=click.Path(path_type=Path))
@click.option(
    "--out",
    "out_file",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="The page to write (default: RESULT_DIR/report.html).",
)
@json_option
def report_command(result_dir: Path, out_file: Path | None, as_json: bool) -> None:
    """Build the self-contained HTML report of RESULT_DIR: a run saved by `hydroarm simulate`
    or a folder of runs (every subfolder holding a saved run). The page describes the runs:
    their environment, model (every body, segment, payload and armature), controller, events,
    energy, torques and figures; a `hydroarm reproduce-paper` folder gets that command's page,
    with the paper's errata and caption reading. Figures are drawn anew from the saved data and
    embedded in the page."""
    from hydroarm.viz.report import REPORT_FILE, collect_runs, write_report

    runs = collect_runs(result_dir)
    out = out_file if out_file is not None else result_dir / REPORT_FILE
    if out.parent and not out.parent.is_dir():
        raise InputError(f"{out}: its folder {out.parent} does not exist")
    path, rendered = write_report(runs, out, paper=is_paper_reproduction(runs))
    if as_json:
        emit_json(
            {
                "report": str(path),
                "runs": [r.folder or r.key for r in runs],
                "figures": [r.stem for r in rendered],
                "files": [str(path)],
            }
        )
        return
    click.echo(f"wrote {path}: {len(runs)} run(s), {len(rendered)} figures")
