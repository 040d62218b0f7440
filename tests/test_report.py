"""Issue 16 items 5 and 6: the environment (its current) in every output of a run, and
``hydroarm report`` of any run describing that run: its title, environment, the model with
every body, segment, payload and armature, controller, events and energy, and none of the
paper's errata or caption notes (those are reproduce-paper's)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from hydroarm.cli import cli
from test_reproduce_paper import check_page

MODEL = """
name = "twolink"
description = "a two-link test arm"

[[links]]
name = "upper"
mass = 1.5
com = [-0.15, 0.0, 0.0]
inertia = { ixx = 0.001, iyy = 0.012, izz = 0.012 }
  [links.joint]
  name = "shoulder"
  type = "revolute"
  dh = { d = 0.0, a = 0.3, alpha = 0.0 }
  limits = { effort = 20.0 }
  friction = { viscous = 0.05, coulomb = 0.0 }
  [[links.hydro.segments]]
  start = [-0.3, 0.0, 0.0]
  end = [-0.15, 0.0, 0.0]
  diameter = 0.06
  drag = { model = "constant", cd = 1.1 }
  [[links.hydro.segments]]
  start = [-0.15, 0.0, 0.0]
  end = [0.0, 0.0, 0.0]
  diameter = 0.04
  drag = { model = "constant", cd = 1.2 }

[[links]]
name = "fore"
mass = 0.8
com = [-0.1, 0.0, 0.0]
inertia = { ixx = 0.0005, iyy = 0.003, izz = 0.003 }
  [links.joint]
  name = "elbow"
  type = "revolute"
  dh = { d = 0.0, a = 0.2, alpha = 0.0 }
  limits = { effort = 10.0 }
  motor = { rotor_inertia = 1.0e-5, gear_ratio = 50.0 }
  [[links.hydro.segments]]
  start = [-0.2, 0.0, 0.0]
  end = [0.0, 0.0, 0.0]
  diameter = 0.04
  drag = { model = "constant", cd = 1.0 }

[payload]
name = "probe"
mass = 0.2
com = [0.03, 0.0, 0.0]
  [[payload.hydro.segments]]
  start = [0.0, 0.0, 0.0]
  end = [0.06, 0.0, 0.0]
  diameter = 0.03
  drag = { model = "constant", cd = 0.9 }
"""

SCENARIO = """
name = "current-check"
model = "arm2.toml"
duration = 0.05
dt = 0.001
[environment]
preset = "seawater"
current = [0.0, 0.5, 0.0]
[trajectory]
type = "hold"
q = [0.3, 0.5]
[controller]
type = "pd_gravity"
kp = [40.0, 20.0]
kd = [2.0, 1.0]
"""

CURRENT = "seawater 15 °C, current (0, 0.5, 0) m/s"
#: Text that only the paper's reproduction carries: its errata, its caption reading, the paper.
PAPER_ONLY = (
    "the paper reproduced",
    "errata",
    "U_pjk",
    "ρπr²L/4",
    "Section VII",
    "printed caption",
    "Anvar",
    "Fig. 19",
)


def run(*args: str):
    return CliRunner().invoke(cli, list(args), env={"COLUMNS": "200"}, catch_exceptions=False)


@pytest.fixture(scope="module")
def saved(tmp_path_factory) -> Path:
    """A non-paper run (2-segment link, payload, motor armature, a 0.5 m/s current) saved."""
    d = tmp_path_factory.mktemp("report")
    (d / "arm2.toml").write_text(MODEL, encoding="utf-8")
    (d / "run.toml").write_text(SCENARIO, encoding="utf-8")
    r = run("simulate", str(d / "run.toml"), "--out", str(d / "out"), "--no-plots")
    assert r.exit_code == 0, r.output
    (d / "terminal.txt").write_text(r.stdout, encoding="utf-8")
    return d


def test_the_current_is_in_the_summary_terminal_and_json(saved):
    summary = json.loads((saved / "out" / "summary.json").read_text(encoding="utf-8"))
    assert summary["environment"] == CURRENT
    detail = summary["environment_detail"]
    assert detail["current_m_s"] == [0.0, 0.5, 0.0] and detail["density_kg_m3"] == 1026.0
    assert detail["description"] == CURRENT and detail["waves"] == []
    assert f"environment: {CURRENT}\n" in (saved / "terminal.txt").read_text(encoding="utf-8")


def test_dynamics_json_and_text_name_the_current():
    r = run("dynamics", "seed", "--env", "seawater", "--current", "0,0.5,0", "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["environment"] == CURRENT
    assert doc["environment_detail"]["current_m_s"] == [0.0, 0.5, 0.0]
    assert doc["environment_detail"]["surface_z_m"] is None
    r = run("dynamics", "seed", "--env", "seawater", "--current", "0,0.5,0")
    assert r.stdout.splitlines()[0] == f"seed in {CURRENT}"
    doc = json.loads(run("dynamics", "seed", "--json").stdout)
    assert doc["environment"] == "vacuum" and doc["environment_detail"]["density_kg_m3"] == 0.0


def test_the_figure_legends_and_captions_name_the_current(saved):
    from hydroarm.viz.paper_figures import figure_specs
    from hydroarm.viz.report import collect_runs

    specs = {s.stem: s for s in figure_specs(collect_runs(saved / "out"))}
    torques = specs["current-check_torques"]
    assert torques.caption == (
        f"current-check: joint torques, in {CURRENT}. Run out."
    )  # one side, named: no "solid —"
    fig = torques.make()
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels == [CURRENT]
    fig = specs["current-check_torque_by_effect"].make()
    assert f"in {CURRENT}: torque by effect" in fig._suptitle.get_text()


def test_report_of_a_run_describes_that_run(saved, tmp_path):
    out = tmp_path / "page.html"
    r = run("report", str(saved / "out"), "--out", str(out))
    assert r.exit_code == 0, r.output
    text = out.read_text(encoding="utf-8")
    page = check_page(saved / "out", text)  # every number traced to the saved files
    title = f"hydroarm report: current-check (model twolink) in {CURRENT}"
    assert f"<title>{title}</title>" in text and f"<h1>{title}</h1>" in text
    for needle in PAPER_ONLY:
        assert needle not in text, needle
    for cls in ("runs", "environment", "model-joints", "model-links", "model-segments"):
        assert cls in page.tables, cls
    for cls in ("controller", "energy", "effects", "wrenches"):
        assert cls in page.tables, cls
    cells = {(c["data-source"].removeprefix("model:"), c["data-column"]): c for c in page.cells}
    model = str((saved / "arm2.toml").resolve())
    # every segment of every body, the payload's included
    segments = sorted(k for s, k in cells if s == model and k.endswith(".diameter_m"))
    assert segments == [
        "links.0.segments.0.diameter_m",
        "links.0.segments.1.diameter_m",
        "links.1.segments.0.diameter_m",
        "payload.segments.0.diameter_m",
    ]
    assert float(cells[(model, "links.0.segments.1.diameter_m")]["data-value"]) == 0.04
    assert float(cells[(model, "payload.mass_kg")]["data-value"]) == 0.2
    assert ">probe</td><td>payload</td>" in text
    # the armature rotor_inertia · gear_ratio² = 1e-5 · 50² = 0.025 kg·m²
    assert float(cells[(model, "joints.1.motor.armature")]["data-value"]) == pytest.approx(0.025)
    # the environment: the current's components from the saved meta
    current = [cells[("result.npz", f"meta.environment_detail.current_m_s.{c}")] for c in range(3)]
    assert [float(c["data-value"]) for c in current] == [0.0, 0.5, 0.0]
    assert f"<td>{CURRENT}</td>" in text
    # the controller's gains, per joint
    assert float(cells[("result.npz", "meta.scenario.controller.kp.1")]["data-value"]) == 20.0
    # the energy series: start, end, change
    assert {"first", "last", "change"} <= {
        c["data-stat"] for c in page.cells if c["data-source"] == "energy.csv"
    }
    assert "No events in any run." in text
    assert re.search(r"solid [—-]", text) is None


def test_report_lists_events(tmp_path):
    """A run that hits its joint stop: the event is in the report's events table, its time
    read from events.csv."""
    r = run(
        "simulate",
        "seed",
        "--set",
        "duration=0.05",
        "--set",
        "initial.q=[0.0,-2.3,0.0]",
        "--set",
        "initial.qd=[0.0,-5.0,0.0]",
        "--set",
        "controller.type=none",
        "--out",
        str(tmp_path / "stop"),
        "--no-plots",
    )
    assert r.exit_code == 0, r.output
    r = run("report", str(tmp_path / "stop"))
    assert r.exit_code == 0, r.output
    text = (tmp_path / "stop" / "report.html").read_text(encoding="utf-8")
    page = check_page(tmp_path / "stop", text)
    assert "events" in page.tables
    rows = [c for c in page.cells if c["data-stat"] == "row"]
    assert rows and all(c["data-source"] == "events.csv" for c in rows)
    assert "joint_limit" in text


def test_the_description_names_every_condition():
    """docs/hydrodynamics.md's examples, and the schedule, tables, waves and switches."""
    from hydroarm.hydro.environment import Environment

    assert Environment.seawater(current=(0, 0.5, 0)).describe() == CURRENT
    wavy = Environment.seawater(
        surface_z=0.0,
        depth=30.0,
        current=(0.5, 0, 0),
        current_profile={"kind": "power"},
        waves=[{"height": 1.0, "period": 6.0, "direction_deg": 30}],
    )
    assert wavy.describe() == (
        "seawater 15 °C, current (0.5, 0, 0) m/s with a power profile (exponent 0.1429), "
        "free surface at z = 0 m, depth 30 m, 1 wave (H 1 m, T 6 s, heading 30°)"
    )
    gust = Environment.seawater(current=(0.3, 0, 0), current_schedule=((0, 5), (0, 1)))
    assert gust.describe() == "seawater 15 °C, current (0.3, 0, 0) m/s scheduled in time"
    assert gust.detail()["current_schedule"] == {"times": [0.0, 5.0], "scale": [0.0, 1.0]}
    table = Environment.freshwater(
        10,
        surface_z=0.0,
        current_profile={"kind": "table", "depth": [0, 10], "velocity": [[1, 0, 0], [0, 0, 0]]},
        drag=False,
    )
    assert table.describe() == (
        "freshwater 10 °C, current: a velocity table over 2 depths, free surface at z = 0 m, "
        "deep water, off: drag"
    )
    assert Environment.vacuum().describe() == "vacuum"
    assert Environment(density=1000.0).describe() == "fluid ρ = 1000 kg/m³"
    still = Environment.seawater().detail()
    assert still["current_m_s"] == [0.0, 0.0, 0.0] and still["effects_off"] == []
    assert json.loads(json.dumps(wavy.detail()))["waves"][0]["height"] == 1.0


def test_the_simulation_figures_name_the_environment(saved):
    from hydroarm.sim.result import Result
    from hydroarm.viz.sim_plots import torque_by_effect_figure, torque_figure

    r = Result.load(saved / "out")
    for make in (torque_figure, torque_by_effect_figure):
        lines = make(r)._suptitle.get_text().split("\n")
        assert lines[0].startswith("current-check (model twolink): ")
        assert lines[1] == CURRENT
