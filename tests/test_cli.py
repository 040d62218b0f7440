"""The command line: hydroarm model show/check/export, errors, help and version."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import click
import pytest
from click.testing import CliRunner

import hydroarm
from hydroarm.cli import cli, main, model_summary

ROOT = Path(__file__).resolve().parents[1]
SEED_TOML = ROOT / "examples" / "models" / "seed.toml"

BROKEN = """\
name = "broken"

[[links]]
name = "shoulder"
mass = -1.5
colour = "red"

  [links.joint]
  dh = { d = 0.1, a = 0.0, alpha_deg = 90.0 }

  [[links.hydro.segments]]
  start = [0.0, 0.0, 0.0]
  end = [0.0, 0.0, 0.0]
  diameter = 0.1

[[links]]
name = "elbow"
mass = 1.0

  [links.joint]
  dh = { a = 0.3, alpha = 0.0 }
"""


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def run(runner: CliRunner, *args: str):
    # wide "terminal" so no table cell is wrapped
    return runner.invoke(cli, list(args), env={"COLUMNS": "200"}, catch_exceptions=False)


def all_commands(group: click.Group = cli, path: tuple[str, ...] = ()):
    """(path, command) of every command and group under ``group``."""
    for name, cmd in sorted(group.commands.items()):
        yield path + (name,), cmd
        if isinstance(cmd, click.Group):
            yield from all_commands(cmd, path + (name,))


# ---- show -----------------------------------------------------------------------------------


def test_show_seed_tables(runner):
    r = run(runner, "model", "show", "seed")
    assert r.exit_code == 0, r.output
    out = r.stdout
    for name in ("turret", "upper_arm", "forearm", "joint1", "joint2", "joint3"):
        assert name in out
    assert "0.4" in out and "0.35" in out  # DH a of joints 2 and 3
    assert "90" in out  # alpha of joint 1 in degrees
    assert "5.2 kg" in out  # total mass
    assert "-135 deg" in out and "150 deg" in out  # limits in degrees
    assert "(-0.175, 0, 0)" in out  # forearm centre of buoyancy
    assert "0.0015394" in out  # upper-arm buoyancy volume
    assert "(0, 90, 0)" in out  # tool rpy in degrees
    assert "white" in out
    assert "d [m]" in out and "alpha [deg]" in out  # headers survive (no rich markup)
    assert r.stderr == ""


def test_show_json(runner):
    r = run(runner, "model", "show", "seed", "--json")
    assert r.exit_code == 0, r.output
    s = json.loads(r.stdout)  # stdout is one JSON document and nothing else
    assert s["name"] == "seed"
    assert s["dof"] == 3
    assert s["n_segments"] == 3
    assert [lk["mass_kg"] for lk in s["links"]] == [2.0, 1.8, 1.4]
    assert [lk["name"] for lk in s["links"]] == ["turret", "upper_arm", "forearm"]
    j1, j2, _ = s["joints"]
    assert j1["convention"] == "dh"
    assert j1["alpha_rad"] == pytest.approx(math.pi / 2)
    assert j1["d_m"] == pytest.approx(0.10)
    assert j2["a_m"] == pytest.approx(0.40)
    assert j2["limits"]["upper"] == pytest.approx(math.radians(135))
    assert j1["limits"]["effort"] == 40.0
    assert s["total_mass_kg"] == pytest.approx(5.2)
    assert s["links"][2]["center_of_buoyancy_m"] == pytest.approx([-0.175, 0.0, 0.0])
    assert s["links"][0]["buoyancy_volume_m3"] == pytest.approx(7.854e-4, rel=1e-4)
    assert s["tool"]["rpy_rad"] == pytest.approx([0.0, math.pi / 2, 0.0])
    assert s["payload"] is None
    assert s == json.loads(json.dumps(model_summary(hydroarm.load_model("seed"))))


def test_show_totals_weight_in_water_and_armature(runner, tmp_path):
    """model show: total volume (links and payload), weight in water in seawater at 15 °C,
    (m − ρV) g, and each joint's armature rotor_inertia · gear_ratio²."""
    s = json.loads(run(runner, "model", "show", "seed", "--json").stdout)
    volume = sum(math.pi * r**2 * L for r, L in ((0.05, 0.1), (0.035, 0.4), (0.03, 0.35)))
    assert s["total_volume_m3"] == pytest.approx(volume, rel=1e-12)
    w = s["in_water"]
    assert w["environment"] == "seawater 15 °C" and w["density_kg_m3"] == 1026.0
    assert w["gravity_m_s2"] == 9.81
    assert w["weight_in_water_N"] == pytest.approx((5.2 - 1026.0 * volume) * 9.81, rel=1e-12)
    assert w["weight_N"] - w["buoyancy_N"] == pytest.approx(w["weight_in_water_N"], rel=1e-12)
    out = run(runner, "model", "show", "seed").stdout
    assert "total volume     0.0033144 m³" in out
    assert "weight in water  17.653 N in seawater 15 °C" in out
    assert "armature [kg·m² or kg]" in out

    f = tmp_path / "geared.toml"
    f.write_text(
        """
name = "geared"
[[links]]
name = "arm"
mass = 2.0
  [links.joint]
  type = "revolute"
  origin = { xyz = [0.0, 0.0, 0.0] }
  axis = [0.0, 0.0, 1.0]
  motor = { rotor_inertia = 2.0e-6, gear_ratio = 100.0 }
  [[links.hydro.segments]]
  start = [0.0, 0.0, 0.0]
  end = [0.5, 0.0, 0.0]
  diameter = 0.1
[payload]
name = "float"
mass = 0.1
hydro = { buoyancy_volume = 0.002 }
""",
        encoding="utf-8",
    )
    s = json.loads(run(runner, "model", "show", str(f), "--json").stdout)
    assert s["joints"][0]["motor"]["armature"] == pytest.approx(0.02, rel=1e-12)
    volume = math.pi * 0.05**2 * 0.5 + 0.002
    assert s["total_volume_m3"] == pytest.approx(volume, rel=1e-12)
    net = (2.1 - 1026.0 * volume) * 9.81  # negative: the arm floats
    assert s["in_water"]["weight_in_water_N"] == pytest.approx(net, rel=1e-12) and net < 0
    out = run(runner, "model", "show", str(f)).stdout
    limits = out[out.index("Limits, friction") :].splitlines()
    row = next(x for x in limits if x.startswith("│ joint1"))
    assert row.rstrip(" │").endswith(" 0.02")  # the armature column, last
    assert f"weight in water  {net:.5g} N" in out


def test_show_json_general_model(runner, tmp_path):
    """Origin joints, prismatic limits, absent limits as null, payload, table drag."""
    f = tmp_path / "mixed.toml"
    f.write_text(
        """
name = "mixed"
[base]
xyz = [0.1, 0.0, 0.2]
rpy_deg = [10.0, 20.0, 30.0]
[[links]]
name = "slider"
mass = 1.0
  [links.joint]
  type = "prismatic"
  origin = { xyz = [0.0, 0.0, 0.1] }
  axis = [1.0, 0.0, 0.0]
  limits = { lower = -0.2, upper = 0.3 }
  [[links.hydro.segments]]
  start = [0.0, 0.0, 0.0]
  end = [0.0, 0.0, 0.2]
  diameter = 0.05
  drag = "dnv"
[payload]
name = "probe"
mass = 0.3
com = [0.25, 0.0, 0.0]
""",
        encoding="utf-8",
    )
    r = run(runner, "model", "show", str(f), "--json")
    assert r.exit_code == 0, r.output
    s = json.loads(r.stdout)
    j = s["joints"][0]
    assert j["convention"] == "origin" and j["type"] == "prismatic"
    assert j["axis"] == [1.0, 0.0, 0.0]
    assert j["units"]["position"] == "m"
    assert j["limits"] == {"lower": -0.2, "upper": 0.3, "velocity": None, "effort": None}
    assert s["base"]["rpy_rad"] == pytest.approx([math.radians(a) for a in (10, 20, 30)])
    assert s["payload"]["name"] == "probe" and s["payload"]["mass_kg"] == 0.3
    drag = s["links"][0]["segments"][0]["drag"]
    assert drag["model"] == "table" and drag["source"] == "dnv" and drag["rows"] > 2

    r = run(runner, "model", "show", str(f))
    assert r.exit_code == 0, r.output
    assert "probe [payload]" in r.stdout
    assert "-0.2 m" in r.stdout and "0.3 m" in r.stdout  # prismatic limits in metres
    assert "(10, 20, 30)" in r.stdout  # base rpy in degrees
    assert "table (dnv" in r.stdout


def test_show_missing_file(runner, tmp_path):
    missing = tmp_path / "nope.toml"
    r = run(runner, "model", "show", str(missing))
    assert r.exit_code == 1
    assert r.stdout == ""
    lines = r.stderr.splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("hydroarm: error: ")
    assert str(missing) in lines[0]
    assert "Traceback" not in r.output


def test_unknown_model_name(runner):
    r = run(runner, "model", "show", "no_such_arm")
    assert r.exit_code == 1
    assert r.stderr.splitlines() == [
        "hydroarm: error: no_such_arm: no such file, and not a built-in model (built-in: seed)"
    ]


def test_show_broken_file_prints_one_line_per_problem(runner, tmp_path):
    f = tmp_path / "broken.toml"
    f.write_text(BROKEN, encoding="utf-8")
    r = run(runner, "model", "show", str(f))
    assert r.exit_code == 1
    lines = r.stderr.splitlines()
    assert len(lines) == 1 + 3  # the file's header line, then one line per problem
    assert lines[0] == f"hydroarm: error: {f}:"
    assert all(line.startswith("  links[") for line in lines[1:])
    assert lines[1:] == [f"  {p}" for p in load_problems(f)]


def load_problems(f) -> list[str]:
    from hydroarm.errors import ModelError

    with pytest.raises(ModelError) as info:
        hydroarm.load_model(f)
    return info.value.problems


def test_bad_toml_syntax_is_one_line(runner, tmp_path):
    f = tmp_path / "syntax.toml"
    f.write_text('name = "x"\n[[links]\nmass = 1\n', encoding="utf-8")
    r = run(runner, "model", "show", str(f))
    assert r.exit_code == 1
    (line,) = r.stderr.splitlines()
    assert line.startswith(f"hydroarm: error: {f}: TOML syntax error")
    r = run(runner, "model", "check", str(f))
    assert r.exit_code == 1
    (line,) = r.stdout.splitlines()
    assert line.startswith(f"{f}: TOML syntax error")


# ---- check ----------------------------------------------------------------------------------


def test_check_seed_ok(runner):
    r = run(runner, "model", "check", str(SEED_TOML))
    assert r.exit_code == 0, r.output
    assert r.stdout == f"{SEED_TOML}: ok (3 joints, 3 segments, 5.2 kg)\n"
    r = run(runner, "model", "check", str(SEED_TOML), "--json")
    assert r.exit_code == 0
    d = json.loads(r.stdout)
    assert d["ok"] is True and d["problems"] == [] and d["file"] == str(SEED_TOML)
    assert d["dof"] == 3


def test_check_lists_every_problem(runner, tmp_path):
    f = tmp_path / "broken.toml"
    f.write_text(BROKEN, encoding="utf-8")
    r = run(runner, "model", "check", str(f))
    assert r.exit_code == 1
    lines = r.stdout.splitlines()
    assert len(lines) == 3, r.stdout
    assert all(line.startswith(f"{f}: ") for line in lines)
    text = r.stdout
    assert "links[0] ('shoulder').mass" in text and "greater than or equal to 0" in text
    assert "links[0] ('shoulder').colour: unknown key" in text
    assert "links[0] ('shoulder').hydro.segments[0]: segment has zero length" in text
    assert "Traceback" not in r.output

    r = run(runner, "model", "check", str(f), "--json")
    assert r.exit_code == 1
    d = json.loads(r.stdout)
    assert d["file"] == str(f) and d["ok"] is False
    assert len(d["problems"]) == 3
    assert any("unknown key" in p for p in d["problems"])


def test_check_missing_file_json(runner, tmp_path):
    r = run(runner, "model", "check", str(tmp_path / "gone.toml"), "--json")
    assert r.exit_code == 1
    d = json.loads(r.stdout)
    assert d["ok"] is False and "no such file" in d["problems"][0]


# ---- export ---------------------------------------------------------------------------------


def test_export_urdf(runner, tmp_path):
    out = tmp_path / "seed.urdf"
    r = run(runner, "model", "export", "seed", "--urdf", str(out))
    assert r.exit_code == 0, r.output
    assert r.stdout == f"wrote {out}\n"
    text = out.read_text(encoding="utf-8")
    assert "<robot" in text and "turret" in text

    out2 = tmp_path / "seed2.urdf"
    r = run(runner, "model", "export", "seed", "--urdf", str(out2), "--json")
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout) == {"urdf": str(out2), "model": "seed", "dof": 3}

    r = run(runner, "model", "check", str(out2))  # the URDF loads back
    assert r.exit_code == 0, r.output
    assert r.stdout == f"{out2}: ok (3 joints, 3 segments, 5.2 kg)\n"
    s = json.loads(run(runner, "model", "show", str(out2), "--json").stdout)
    assert [lk["mass_kg"] for lk in s["links"]] == pytest.approx([2.0, 1.8, 1.4])


def test_export_into_missing_directory(runner, tmp_path):
    target = tmp_path / "no" / "such" / "dir" / "x.urdf"
    r = run(runner, "model", "export", "seed", "--urdf", str(target))
    assert r.exit_code == 1
    (line,) = r.stderr.splitlines()
    assert line.startswith("hydroarm: error: ") and str(target) in line


def test_export_needs_urdf_option(runner):
    r = run(runner, "model", "export", "seed")
    assert r.exit_code == 2
    (line,) = r.stderr.splitlines()
    assert line.startswith("hydroarm: error: Missing option '--urdf'")


# ---- usage, help, version -------------------------------------------------------------------


@pytest.mark.parametrize(
    "args",
    [
        ["model", "show", "seed", "--bogus"],
        ["model", "shw", "seed"],
        ["model", "show"],
        ["--nope"],
    ],
)
def test_usage_errors_one_line_exit_2(runner, args):
    r = run(runner, *args)
    assert r.exit_code == 2
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("hydroarm: error: ")
    assert "(try 'hydroarm" in lines[0] and "--help')" in lines[0]
    assert r.stdout == ""


def test_help_of_every_command(runner):
    paths = [()] + [p for p, _ in all_commands()]
    assert ("model", "show") in paths and ("model", "check") in paths
    for path in paths:
        r = run(runner, *path, "--help")
        assert r.exit_code == 0, (path, r.output)
        assert "Usage: hydroarm" in r.stdout
        assert " ".join(("hydroarm", *path)) in r.stdout


def test_every_command_accepts_json():
    for path, cmd in all_commands():
        if isinstance(cmd, click.Group):
            continue
        opts = {o for p in cmd.params for o in getattr(p, "opts", [])}
        assert "--json" in opts, f"'hydroarm {' '.join(path)}' lacks --json"


def test_version(runner):
    r = run(runner, "--version")
    assert r.exit_code == 0
    assert r.stdout == f"hydroarm {hydroarm.__version__}\n"


def test_main_returns_through_system_exit(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["model", "show", "definitely-missing.toml"])
    assert exc.value.code == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("hydroarm: error: ")
    assert cli.main(["model", "check", str(SEED_TOML)], standalone_mode=False) == 0


def test_import_is_light():
    code = (
        "import sys, hydroarm.cli; "
        "heavy = {'matplotlib', 'sympy', 'rich'} & {m.split('.')[0] for m in sys.modules}; "
        "print(sorted(heavy))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.strip() == "[]"


# ---- the real process -----------------------------------------------------------------------


def _python_m(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "200"}
    return subprocess.run(
        [sys.executable, "-m", "hydroarm", *args],
        capture_output=True,
        text=True,
        encoding="utf-8",
        env=env,
        cwd=cwd,
        timeout=120,
    )


def test_python_m_check_and_show_json():
    p = _python_m("model", "check", str(SEED_TOML))
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == f"{SEED_TOML}: ok (3 joints, 3 segments, 5.2 kg)"
    p = _python_m("model", "show", "seed", "--json")
    assert p.returncode == 0, p.stderr
    assert json.loads(p.stdout)["dof"] == 3
    assert p.stderr == ""


def test_python_m_errors_without_traceback(tmp_path):
    p = _python_m("model", "show", str(tmp_path / "missing.toml"))
    assert p.returncode == 1
    assert "Traceback" not in p.stderr
    assert len(p.stderr.splitlines()) == 1 and p.stderr.startswith("hydroarm: error: ")
    p = _python_m("model", "show")
    assert p.returncode == 2
    assert p.stderr.startswith("hydroarm: error: Missing argument 'MODEL'")
    p = _python_m("--version")
    assert p.returncode == 0 and p.stdout.strip() == f"hydroarm {hydroarm.__version__}"


def test_number_helpers_do_not_import_rich():
    # the simulate summary formats numbers with cli.tables; rich is imported where a table is
    code = "import sys, hydroarm.cli.tables; print('rich' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
