"""Issue 16 item 7: a scenario file's problems in every table at once, one a line (in the
exception and on the command line), and a hint for a list written bare in ``--set``."""

from __future__ import annotations

import pytest
from click.testing import CliRunner

from hydroarm.errors import InputError, ScenarioError
from hydroarm.hydro.environment import Environment
from hydroarm.sim.builtin import builtin_path
from hydroarm.sim.scenario import load_scenario

KD = "controller.kD: unknown key (not part of the scenario format; see docs/scenario-format.md)"
CURENT = "environment.curent: unknown environment key 'curent'; allowed: density, viscosity"


def typo_file(tmp_path, extra: str = ""):
    """The built-in seed scenario with two typos in two tables: ``kD`` in [controller] and
    ``curent`` in [environment]."""
    text = builtin_path("seed").read_text(encoding="utf-8")
    assert "\nkd = " in text and "\ncurrent = " in text
    text = text.replace("\nkd = ", "\nkD = ").replace("\ncurrent = ", "\ncurent = ") + extra
    path = tmp_path / "typos.toml"
    path.write_text(text, encoding="utf-8")
    return path


def problems(path, overrides=()) -> list[str]:
    with pytest.raises(ScenarioError) as info:
        load_scenario(path, list(overrides))
    err = info.value
    assert str(err).splitlines() == [f"{err.source}: {p}" for p in err.problems]
    return err.problems


def test_two_typos_in_two_tables_are_both_reported(tmp_path):
    path = typo_file(tmp_path)
    got = problems(path)
    assert len(got) == 2
    assert got[0] == KD
    assert got[1].startswith(CURENT)


def test_the_cli_prints_every_problem_under_one_header(tmp_path):
    from hydroarm.cli import cli

    path = typo_file(tmp_path)
    r = CliRunner().invoke(cli, ["simulate", str(path), "--out", str(tmp_path / "o")])
    assert r.exit_code == 1
    lines = r.stderr.splitlines()
    assert lines[0] == f"hydroarm: error: {path}:"
    assert lines[1] == f"  {KD}"
    assert lines[2].startswith(f"  {CURENT}")
    assert len(lines) == 3


def test_problems_that_need_the_model_are_reported_with_the_schema_ones(tmp_path):
    """A typo in [controller] does not hide a wrong vector length in [initial] (checked
    against the model) nor a bad type in [environment]."""
    path = typo_file(tmp_path, "\n[initial]\nq = [0.0, 1.0]\n")
    got = problems(path, ["environment.drag=3"])
    assert got[0] == KD
    assert got[1].startswith(CURENT)
    assert got[2] == (
        "environment.drag: environment key 'drag' must be true or false, got 3 "
        "(from --set environment.drag=3)"
    )
    assert got[3] == "initial.q: expected 3 values (one per joint of model 'seed'), got 2"
    assert len(got) == 4


def test_a_table_that_failed_is_not_checked_again_with_its_defaults():
    # the controller table has an unknown key: its gains are not checked against the model
    # (that would be a second, confusing report for the same table), the other tables are
    got = problems("seed", ["controller.kdd=1", "controller.kp=[1]", "initial.q=[1]"])
    assert got == [
        "controller.kdd: unknown key (not part of the scenario format; see "
        "docs/scenario-format.md) (from --set controller.kdd=1)",
        "initial.q: expected 3 values (one per joint of model 'seed'), got 1 "
        "(from --set initial.q=[1])",
    ]


def test_a_bad_duration_still_reports_the_environment():
    got = problems("seed", ["duration=-1", "environment.curent=[0,1,0]"])
    assert got[0] == "duration: Input should be greater than 0 (got -1) (from --set duration=-1)"
    assert got[1].startswith(CURENT) and got[1].endswith("(from --set environment.curent=[0,1,0])")
    assert len(got) == 2


def test_a_bare_list_in_set_gets_a_hint():
    got = problems("seed", ["controller.kp=40,60,40,4"])
    assert got == [
        "controller.kp: Input should be a valid list (got '40,60,40,4'); write a list as "
        "[40,60,40,4] (from --set controller.kp=40,60,40,4)"
    ]
    got = problems("seed", ["environment.current=0, 0.5, 0"])
    assert got == [
        "environment.current: environment key 'current' must be a list of 3 numbers, got "
        "'0, 0.5, 0'; write a list as [0,0.5,0] (from --set environment.current=0, 0.5, 0)"
    ]
    # a string that is not a bare list gets no hint
    got = problems("seed", ["controller.kp=forty"])
    assert "write a list" not in got[0]


def test_the_environment_reports_every_problem_one_a_line():
    with pytest.raises(InputError) as info:
        Environment.from_dict({"curent": [0, 1, 0], "densty": 1.0, "drag": 3}, "e.toml")
    lines = str(info.value).splitlines()
    assert [line.split(";")[0] for line in lines[:2]] == [
        "e.toml: unknown environment key 'curent'",
        "e.toml: unknown environment key 'densty'",
    ]
    assert lines[2] == "e.toml: environment key 'drag' must be true or false, got 3"
    assert len(lines) == 3
    with pytest.raises(InputError) as info:
        Environment(density=-1.0, viscosity=-2.0)
    assert str(info.value).splitlines() == [
        "Environment.density must be a finite number >= 0 (kg/m³), got -1.0",
        "Environment.viscosity must be a finite number >= 0 (m²/s), got -2.0",
    ]


def test_a_failed_limits_table_does_not_enforce_its_default():
    # enforce = false with a typo beside it: the start outside the limits is not reported
    # (the default enforce = true is not the file's), the typo is
    got = problems("seed", ["limits.enforce=false", "limits.stifness=1", "initial.q=[0,3,0]"])
    assert got == [
        "limits.stifness: unknown key (not part of the scenario format; see "
        "docs/scenario-format.md) (from --set limits.stifness=1)"
    ]
    # nor when the failed [limits] would enforce them: its problem is reported, not a guess
    got = problems("seed", ["limits.stifness=1", "initial.q=[0,3,0]", "controller.kdd=1"])
    assert got[0].startswith("controller.kdd: unknown key")
    assert got[1].startswith("limits.stifness: unknown key")
    assert len(got) == 2
    # with a valid [limits] the start is checked against the limits beside another table's typo
    got = problems("seed", ["initial.q=[0,3,0]", "controller.kdd=1"])
    assert got[0].startswith("controller.kdd: unknown key")
    assert got[1].startswith("initial.q[1]: 3 rad is outside the limits")
    assert len(got) == 2
