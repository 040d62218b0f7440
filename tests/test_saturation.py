"""Saturation told plainly (issue 16): the seed arm with a 4 N·m base-joint limit in a 3 m/s
cross-current sits at −4 N·m from 0.64 s to the end of a 3 s run. The time at the limit, the
longest interval and the final error in the summary, the JSON, the terminal and the report equal
what the saved τ and q arrays give; ``within_effort_limit`` is false; the torque figure's marker
is at −4 N·m and no text sits over the data. A prescribed run flags the required torques beyond
the limits; the tracking-error figure has one angle unit; a warning is one line, once."""

from __future__ import annotations

import csv
import json
import math
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from hydroarm.cli import cli

LIMIT = 4.0  # N·m, joint1 (the seed arm's is 40 N·m)
SATURATED = [
    "environment.current=[0.0, 3.0, 0.0]",  # across the arm, which hangs down the yaw axis
    "duration=3",
]


DOC = Path(__file__).resolve().parent.parent / "docs" / "simulation.md"


def run(*args: str):
    return CliRunner().invoke(cli, list(args), env={"COLUMNS": "200"}, catch_exceptions=False)


def columns(path: Path) -> dict[str, np.ndarray]:
    with open(path, encoding="utf-8", newline="") as f:
        rows = list(csv.reader(f))
    data = np.array(rows[1:], dtype=float)
    return {name: data[:, k] for k, name in enumerate(rows[0])}


@pytest.fixture(scope="module")
def arm(tmp_path_factory) -> Path:
    """The seed arm with joint1's effort limit at 4 N·m."""
    text = (resources.files("hydroarm.model.builtin") / "seed.toml").read_text(encoding="utf-8")
    old = "velocity = 2.0, effort = 40.0 }"
    assert text.count(old) == 2  # joint1, joint2
    path = tmp_path_factory.mktemp("arm") / "arm4.toml"
    path.write_text(text.replace(old, f"velocity = 2.0, effort = {LIMIT} }}", 1), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def saturated(arm, tmp_path_factory):
    """The saturated run through `hydroarm simulate` (figures and files), its terminal text."""
    out = tmp_path_factory.mktemp("sat") / "out"
    sets = [a for s in [f"model={str(arm)!r}", *SATURATED] for a in ("--set", s)]
    r = run("simulate", "seed", *sets, "--out", str(out))
    assert r.exit_code == 0, r.output
    return out, r


@pytest.fixture(scope="module")
def expected(saturated):
    """Joint1's saturation from the saved arrays alone: the samples at −4 N·m run from the
    first one at the limit to the last sample, each holding τ until the next."""
    out, _ = saturated
    tau = columns(out / "torques.csv")
    joints = columns(out / "joints.csv")
    t, tau1 = tau["t [s]"], tau["tau joint1 [N·m]"]
    at = np.flatnonzero(tau1 == -LIMIT)
    assert at.size > 10 and not np.any(tau1 == LIMIT)
    first = int(at[0])
    assert np.array_equal(at, np.arange(first, t.size))  # saturated from `first` to the end
    assert 0.5 < t[first] < 1.0 and t[-1] == pytest.approx(3.0)
    final = joints["q joint1 [rad]"][-1] - joints["q_ref joint1 [rad]"][-1]
    assert abs(final) > 0.3  # far off target
    return {"first": float(t[first]), "time": float(t[-1] - t[first]), "final": float(final)}


def test_summary_and_json_report_the_saturation(arm, saturated, expected, tmp_path):
    out, _ = saturated
    saved = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    sets = [a for s in [f"model={str(arm)!r}", *SATURATED] for a in ("--set", s)]
    r = run("simulate", "seed", *sets, "--out", str(tmp_path / "j"), "--no-plots", "--json")
    assert r.exit_code == 0, r.output
    printed = json.loads(r.stdout)["summary"]
    for s in (saved, printed):
        j1 = s["joints"]["joint1"]
        assert j1["within_effort_limit"] is False
        assert j1["effort_limit"] == LIMIT and j1["peak_tau"] == LIMIT
        sat = j1["saturation"]
        assert sat["time_s"] == pytest.approx(expected["time"], abs=1e-12)
        assert sat["longest_s"] == pytest.approx(expected["time"], abs=1e-12)
        assert sat["intervals"] == 1 and sat["at_end"] is True
        assert sat["first_s"] == pytest.approx(expected["first"], abs=1e-12)
        assert sat["limits_hit"] == [-LIMIT]
        assert sat["final_error"] == pytest.approx(expected["final"], abs=1e-12)
        assert "joint1" in s["saturated_joints"]
        assert s["joints"]["joint3"]["within_effort_limit"] is True
        assert s["joints"]["joint3"]["saturation"]["time_s"] == 0.0
        assert "joint3" not in s["saturated_joints"]
    assert printed["joints"]["joint1"] == saved["joints"]["joint1"]


def test_one_saturation_event_per_interval(saturated, expected):
    out, _ = saturated
    with open(out / "events.csv", encoding="utf-8", newline="") as f:
        rows = [row for row in csv.DictReader(f) if row["joint"] == "joint1"]
    assert len(rows) == 1
    (ev,) = rows
    assert ev["kind"] == "saturation" and float(ev["time [s]"]) == pytest.approx(expected["first"])
    msg = ev["message"]
    assert "at -4 N·m" in msg and f"from t = {expected['first']:.4f} s to 3.0000 s" in msg
    assert f"({expected['time']:.4g} s, to the end of the run)" in msg


def test_terminal_gives_the_saturated_time_and_final_error(saturated, expected):
    _, r = saturated
    line = (
        f"saturated: joint joint1 at -4 N·m for {expected['time']:.4g} s in 1 interval "
        f"(longest {expected['time']:.4g} s), to the end: final error "
        f"{expected['final']:.4g} rad"
    )
    assert line in r.stdout.splitlines()
    # docs/simulation.md's worked example quotes these lines
    doc = DOC.read_text(encoding="utf-8").splitlines()
    quoted = [x for x in r.stdout.splitlines() if x.startswith(("saturated:", "peak torque"))]
    assert len(quoted) == 3 and all(x in doc for x in quoted)


def test_torque_figure_marks_the_limit_hit_and_keeps_text_off_the_data(saturated, expected):
    from hydroarm.sim.result import Result
    from hydroarm.viz.sim_plots import torque_figure

    out, _ = saturated
    r = Result.load(out)
    fig = torque_figure(r)
    ax = fig.axes[0]
    (marker,) = [ln for ln in ax.get_lines() if ln.get_gid() == "saturation"]
    assert marker.get_ydata().tolist() == [-LIMIT]  # at the limit hit, in data coordinates
    assert marker.get_xdata().tolist() == [pytest.approx(expected["first"])]
    assert marker.get_transform() == ax.transData
    # the peak / limit note is a title above the axes; the legend is below them
    assert "peak |τ| 4 N·m (100 % of the limit 4 N·m)" in ax.get_title(loc="right")
    assert f"at the limit {expected['time']:.3g} s" in ax.get_title(loc="right")
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for a in fig.axes:
        assert not a.texts  # no text box drawn inside the axes
        inside = a.get_window_extent(renderer)
        for text in (a.title, a._left_title, a._right_title):
            if text.get_text():
                assert text.get_window_extent(renderer).y0 >= inside.y1 - 0.5
        for legend in fig.legends:
            assert not legend.get_window_extent(renderer).overlaps(inside)


def test_report_has_the_saturation_numbers(saturated, expected, tmp_path):
    from test_reproduce_paper import Page, check_page

    out, _ = saturated
    r = run("report", str(out), "--out", str(tmp_path / "r.html"))
    assert r.exit_code == 0, r.output
    text = (tmp_path / "r.html").read_text(encoding="utf-8")
    check_page(out, text)  # every number equals its source (here summary.json)
    page = Page(text)
    assert "limits" in page.tables
    cells = {c["data-column"]: float(c["data-value"]) for c in page.cells}
    assert cells["joints.joint1.saturation.time_s"] == pytest.approx(expected["time"])
    assert cells["joints.joint1.saturation.longest_s"] == pytest.approx(expected["time"])
    assert cells["joints.joint1.saturation.final_error"] == pytest.approx(expected["final"])


def test_prescribed_run_flags_torques_beyond_the_limits(arm, tmp_path):
    sets = ["mode='prescribed'", f"model={str(arm)!r}", *SATURATED]
    args = [a for s in sets for a in ("--set", s)]
    r = run("simulate", "seed", *args, "--out", str(tmp_path / "p"), "--no-plots")
    assert r.exit_code == 0, r.output
    out = tmp_path / "p"
    tau = columns(out / "torques.csv")
    t, tau1 = tau["t [s]"], tau["tau joint1 [N·m]"]
    over = np.flatnonzero(np.abs(tau1) > LIMIT)
    first = int(over[0])
    assert np.array_equal(over, np.arange(first, t.size))  # beyond it from `first` to the end
    peak = float(np.abs(tau1).max())
    assert peak > 2 * LIMIT
    s = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    j1 = s["joints"]["joint1"]
    assert j1["within_effort_limit"] is False and s["joints_beyond_effort_limit"] == ["joint1"]
    assert j1["beyond_effort_limit"]["time_s"] == pytest.approx(t[-1] - t[first], abs=1e-12)
    assert j1["beyond_effort_limit"]["first_s"] == pytest.approx(t[first], abs=1e-12)
    assert "saturation" not in j1  # a prescribed run clips nothing
    line = (
        f"effort limit exceeded: joint joint1 needs up to {peak:.4g} N·m against its limit "
        f"4 N·m, beyond it for {t[-1] - t[first]:.4g} s in 1 interval "
        f"(longest {t[-1] - t[first]:.4g} s)"
    )
    assert line in r.stdout.splitlines()
    with open(out / "events.csv", encoding="utf-8", newline="") as f:
        events = [row for row in csv.DictReader(f) if row["kind"] == "effort_limit"]
    assert len(events) == 1 and events[0]["joint"] == "joint1"
    assert float(events[0]["time [s]"]) == pytest.approx(t[first])
    assert "beyond its effort limit 4 N·m" in events[0]["message"]
    doc = " ".join(DOC.read_text(encoding="utf-8").split())
    dur = t[-1] - t[first]
    assert f"needs up to {peak:.4g} N·m of joint1, beyond its limit for {dur:.3g} s" in doc


def test_within_effort_limit_is_false_for_a_saturation_between_samples():
    from test_result import make_result

    # the shoulder's samples peak at 8 of its 10 N·m, but the controller saw it saturate
    event = {"time": 0.5, "kind": "saturation", "joint": 0, "message": "between samples"}
    s = make_result().summary()
    assert s["joints"]["shoulder"]["within_effort_limit"] is True
    r = make_result(events=(event,))
    s = r.summary()
    assert s["joints"]["shoulder"]["peak_tau_fraction_of_limit"] == pytest.approx(0.8)
    assert s["joints"]["shoulder"]["saturation"]["time_s"] == 0.0
    assert s["joints"]["shoulder"]["within_effort_limit"] is False
    assert s["joints"]["slide"]["within_effort_limit"] is True
    assert s["saturated_joints"] == ["shoulder"]


def test_limit_intervals_hold_each_sample_until_the_next():
    from hydroarm.sim.result import interval_span, limit_mask, sample_intervals

    t = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    tau = np.array([[0.0], [2.0], [-2.0], [1.0], [2.0], [-2.0]])
    mask = limit_mask(tau, np.array([2.0]))
    assert mask[:, 0].tolist() == [False, True, True, False, True, True]
    runs = sample_intervals(mask[:, 0])
    assert runs == [(1, 2), (4, 5)]
    assert [interval_span(t, a, b) for a, b in runs] == [(0.1, 0.3), (0.4, 0.5)]
    # a prescribed run: beyond the limit only (2.0 itself is within)
    assert not limit_mask(tau, np.array([2.0]), beyond=True).any()
    assert not limit_mask(tau, np.array([math.inf])).any()


def test_tracking_error_figure_has_one_angle_unit():
    from hydroarm.viz.sim_plots import tracking_error_figure
    from test_result import make_result

    base = make_result()
    T = base.samples
    e = np.zeros((T, 3))
    e[:, 0] = 0.01 * np.sin(base.t)  # 10 mrad: alone it would be shown in mrad
    e[:, 1] = 0.2 * np.sin(base.t)  # 0.2 rad: in degrees
    e[:, 2] = 0.002 * np.sin(base.t)  # prismatic: 2 mm
    r = make_result(q=base.q_ref + e)
    labels = [ax.get_ylabel() for ax in tracking_error_figure(r).axes]
    assert labels == ["shoulder [deg]", "elbow [deg]", "slide [mm]"]
    small = make_result(q=base.q_ref + e * [1.0, 0.1, 1.0])  # 10 and 20 mrad: both in mrad
    labels = [ax.get_ylabel() for ax in tracking_error_figure(small).axes]
    assert labels == ["shoulder [mrad]", "elbow [mrad]", "slide [mm]"]
    assert "max |e| 20 mrad" in tracking_error_figure(small).axes[1].get_title(loc="right")


def test_a_warning_is_one_line_once():
    """`hydroarm dynamics` in a 5 m/s current: every link's segment above White's range (Re <
    2e5), each one `hydroarm: warning:` line, once, though τ and the breakdown both warn."""
    from hydroarm.hydro.environment import Environment

    r = run("dynamics", "seed", "--env", "seawater", "--current", "0,5,0", "--breakdown")
    assert r.exit_code == 0, r.output
    lines = r.stderr.splitlines()
    re_turret = 5.0 * 0.10 / Environment.seawater().viscosity  # the turret's Ø 0.1 m, across
    assert (
        "hydroarm: warning: links[0] ('turret').hydro.segments[0]: Reynolds number up to "
        f"{re_turret:.3g} exceeds the white C_d correlation's range (Re < 2e+05); C_d is "
        "extrapolated there"
    ) in lines
    assert len(lines) == 3 and len(set(lines)) == 3
    assert all(x.startswith("hydroarm: warning: links[") for x in lines)
    assert not any(".py" in x for x in lines)
    errors_doc = (DOC.parent / "errors.md").read_text(encoding="utf-8").splitlines()
    assert all(x in errors_doc for x in lines)  # docs/errors.md quotes them


def test_limit_events_one_per_interval_and_those_between_samples():
    from hydroarm.sim.result import limit_events

    t = np.array([0.0, 0.01, 0.02, 0.03, 0.04])
    tau = np.array([[0.0], [-2.0], [-2.0], [1.0], [0.5]])
    # the controller saw saturation enter at 0.005 s (covered: sample 1 is at the limit) and at
    # 0.035 s (between samples 3 and 4, neither at the limit)
    events = limit_events(t, tau, np.array([2.0]), ["j"], ["N·m"], entries=[(0.005, 0), (0.035, 0)])
    assert [(e.time, e.kind, e.joint) for e in events] == [
        (0.01, "saturation", 0),
        (0.035, "saturation", 0),
    ]
    assert events[0].message == (
        "joint j torque saturated at -2 N·m (its effort limit) from t = 0.0100 s to 0.0300 s "
        "(0.02 s)"
    )
    assert "between output samples" in events[1].message
    over = limit_events(t, 3.0 * tau, np.array([2.0]), ["j"], ["N·m"], prescribed=True)
    # 3 τ: samples 1-3 beyond the limit (|τ| = 6, 6, 3 > 2), held until sample 4
    assert [(e.time, e.kind) for e in over] == [(0.01, "effort_limit")]
    assert "from t = 0.0100 s to 0.0400 s (0.03 s; peak -6 N·m at t = 0.0100 s)" in over[0].message
