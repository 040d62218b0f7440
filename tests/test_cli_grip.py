"""``hydroarm grip`` on the command line."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from hydroarm.cli import cli
from hydroarm.sensors import simulate_grip

FIGURES = ("grip_force", "grip_adc_counts", "fsr_curve")


def run(*args: str):
    return CliRunner().invoke(cli, list(args), env={"COLUMNS": "200"}, catch_exceptions=False)


def test_no_argument_runs_the_builtin_scenario_into_hydroarm_out_grip(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run("grip")
    assert r.exit_code == 0, r.output
    assert r.stderr == ""
    out = r.stdout
    m = simulate_grip("grip").metrics
    assert re.search(rf"settle time +{m.settle_time:.3f} s", out)
    assert re.search(rf"overshoot +{m.overshoot:.3f} N \({m.overshoot_percent:.1f} %\)", out)
    assert re.search(r"steady error +" + re.escape(f"{m.steady_error:+.3f} N"), out)
    assert re.search(rf"peak force +{m.peak_force:.3f} N +against the limit 15 N", out)
    assert "result        OK" in out
    assert "preload 2.056 N at 10 m" in out and "PDS-10004-C" in out
    assert "contact" in out and "lock" in out  # the events
    folder = tmp_path / "hydroarm-out" / "grip"
    for stem in FIGURES:
        png = folder / f"{stem}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"wrote {Path('hydroarm-out') / 'grip' / png.name}" in out
    assert sorted(p.name for p in folder.iterdir()) == sorted(f"{s}.png" for s in FIGURES)


def test_json_runs_svg_and_out(tmp_path):
    out_dir = tmp_path / "figs"
    r = run("grip", "--json", "--out", str(out_dir), "--runs", "3", "--svg", "--seed", "4")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    ref = simulate_grip("grip", seed=4)
    assert doc["seed"] == 4 and doc["scenario"] == "grip"
    assert doc["metrics"]["settle_time_s"] == pytest.approx(ref.metrics.settle_time)
    assert doc["metrics"]["peak_force_n"] == pytest.approx(ref.metrics.peak_force, rel=1e-12)
    assert doc["metrics"]["damage_force_n"] == 15.0 and doc["metrics"]["ok"] is True
    assert doc["sensor"]["preload_n"] == pytest.approx(2.0561, abs=1e-4)
    assert doc["sensor"]["datasheet"] == "PDS-10004-C"
    assert len(doc["calibration"]) == 3 and doc["calibration"][0]["law"] == "power"
    assert doc["runs"]["count"] == 3 and doc["runs"]["seeds"] == [4, 5, 6]
    assert doc["runs"]["ok"] == 3
    assert [e["kind"] for e in doc["events"]][:3] == ["contact"] * 3
    assert doc["warnings"] == []
    assert sorted(Path(p).name for p in doc["figures"]) == sorted(
        f"{s}.{ext}" for s in FIGURES for ext in ("png", "svg")
    )
    assert all(Path(p).is_file() for p in doc["figures"])
    assert not [p for p in out_dir.iterdir() if p.name.endswith(".tmp")]  # atomic writes


def test_a_scenario_file_and_its_warnings(tmp_path):
    f = tmp_path / "deep.toml"
    f.write_text('name = "deep"\n[environment]\ndepth = 50.0\n', encoding="utf-8")
    r = run("grip", str(f), "--json", "--out", str(tmp_path / "o"))
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["scenario"] == "deep" and doc["source"] == str(f)
    assert doc["sensor"]["preload_n"] == pytest.approx(10.28, abs=0.01)
    (line,) = r.stderr.splitlines()
    assert line.startswith("hydroarm: warning: one ADC count is")
    assert doc["warnings"] == [line.removeprefix("hydroarm: warning: ")]


def test_help():
    r = run("grip", "--help")
    assert r.exit_code == 0
    assert "Usage: hydroarm grip [OPTIONS] [SCENARIO]" in r.stdout
    for opt in ("--out", "--json", "--seed", "--runs", "--svg"):
        assert opt in r.stdout
    assert "hydroarm-out/grip" in r.stdout


@pytest.mark.parametrize(
    "text, expected",
    [
        ("[readout]\nbits = 0\n", "readout.bits: Input should be greater than or equal to 1"),
        ("[readout]\nr_m = 0.0\n", "readout.r_m: Input should be greater than 0"),
        ("[controller]\ntarget_force = 20.0\n", "controller.target_force: 20 N is not below"),
        ("[readout]\nbitz = 10\n", "readout.bitz: unknown key"),
        ("[calibration]\nloads = [3.0, 3.0]\nrepeats = 2\n", "2 different forces"),
        ("[readout\n", "TOML syntax error"),
    ],
)
def test_bad_scenario_is_one_line_naming_the_file_and_key(tmp_path, text, expected):
    f = tmp_path / "bad.toml"
    f.write_text(text, encoding="utf-8")
    r = run("grip", str(f))
    assert r.exit_code == 1
    assert r.stdout == ""
    (line,) = r.stderr.splitlines()
    assert line.startswith(f"hydroarm: error: {f}: ")
    assert expected in line
    assert not (tmp_path / "hydroarm-out").exists()


def test_missing_scenario_and_bad_options(tmp_path):
    r = run("grip", str(tmp_path / "nope.toml"))
    assert r.exit_code == 1
    assert r.stderr.splitlines() == [
        f"hydroarm: error: {tmp_path / 'nope.toml'}: no such file, and not a built-in scenario "
        "(built-in: grip)"
    ]
    r = run("grip", "--runs", "0")
    assert r.exit_code == 2 and "--runs" in r.stderr
    r = run("grip", "--seed", "-1")
    assert r.exit_code == 2 and "--seed" in r.stderr
