"""The scenario format: the built-in seed scenario, validation errors, --set overrides, degree
keys, relative model paths and the TOML round trip.

Scenario files are written into ``tmp_path`` from Python dicts (``write``), or as raw text where
a test needs what a dict cannot hold (NaN, a syntax error).
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
import tomli_w

import hydroarm
from hydroarm.base_motion import ConstantAcceleration, ConstantVelocity, FixedBase
from hydroarm.sim import (
    ControllerSpec,
    LimitSpec,
    OutputSpec,
    Scenario,
    apply_overrides,
    load_scenario,
)
from hydroarm.sim.builtin import BUILTIN_DIR, builtin_names
from hydroarm.sim.scenario import (
    Hold,
    ScenarioError,
    build_scenario,
    parse_override,
)
from hydroarm.sim.scenario_schema import MAX_SAMPLES, MAX_STEPS
from hydroarm.trajectory import Cubic, Quintic, ScaledTrajectory, Trapezoid, ViaPoints

REPO_ROOT = Path(__file__).resolve().parents[1]
PI = math.pi

#: A small valid scenario; tests change what they need.
MINIMAL = {"model": "seed", "duration": 1.0}

ONE_JOINT_MODEL = """
name = "one"
[[links]]
name = "arm"
mass = 1.0
com = [-0.1, 0.0, 0.0]
inertia = { ixx = 0.001, iyy = 0.004, izz = 0.004 }
[links.joint]
type = "%s"
dh = { d = 0.0, a = 0.2, alpha = 0.0 }
"""


def write(tmp_path: Path, data: dict | str, name: str = "scen.toml") -> Path:
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(data if isinstance(data, str) else tomli_w.dumps(data), encoding="utf-8")
    return path


def merged(base: dict, changes: dict) -> dict:
    """``base`` with ``changes`` merged in, one level deep into tables."""
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    for k, v in changes.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k].update(v)
        else:
            out[k] = v
    return out


def scenario_error(source, overrides=None) -> ScenarioError:
    """The ScenarioError of loading ``source``, after the checks every error must pass."""
    with pytest.raises(ScenarioError) as info:
        load_scenario(source, overrides)
    err = info.value
    assert isinstance(err, ValueError) and isinstance(err, hydroarm.HydroarmError)
    msg = str(err)
    for internal in ("pydantic", "ValidationError", "Traceback", "errors.pydantic.dev"):
        assert internal not in msg
    assert err.problems and len(msg.splitlines()) == len(err.problems)
    return err


# ---------------------------------------------------------------------------------------------
# the built-in seed scenario (docs/seed-arm.md)
# ---------------------------------------------------------------------------------------------


def test_seed_scenario_has_the_design_values():
    sc = load_scenario("seed")
    assert isinstance(sc, Scenario)
    assert sc.name == "seed" and sc.source == "builtin:seed"
    assert sc.model == hydroarm.load_model("seed")
    assert sc.duration == 12.0 and sc.dt == 0.001 and sc.integrator == "rk4"
    assert sc.steps == 12_000
    assert sc.environment.density == 1026.0
    assert sc.environment.viscosity == 1.1892e-6
    assert not sc.environment.has_current
    assert sc.environment == hydroarm.Environment.seawater(15)
    assert isinstance(sc.base, FixedBase) and not sc.base.moving
    np.testing.assert_array_equal(sc.base.pose, np.eye(4))
    assert isinstance(sc.trajectory, Cubic) and sc.trajectory.duration == 10.0
    end = sc.trajectory.sample(sc.trajectory.duration)
    np.testing.assert_allclose(end.q, [PI / 3, PI / 2, -PI / 6], rtol=0, atol=1e-15)
    np.testing.assert_allclose(end.qd, 0.0, atol=1e-15)
    np.testing.assert_allclose(sc.trajectory.sample(12.0).q, [PI / 3, PI / 2, -PI / 6], atol=1e-15)
    c = sc.controller
    assert isinstance(c, ControllerSpec) and c.kind == "pd_gravity"
    np.testing.assert_array_equal(c.kp, [50.0, 150.0, 80.0])
    np.testing.assert_array_equal(c.kd, [4.0, 20.0, 10.0])
    assert c.rate_hz == 1000.0 and sc.control_every == 1
    assert c.model is sc.model and c.environment is sc.environment
    assert c.saturate and c.encoder_counts_per_rev == 0
    assert c.noise_q == 0.0 and c.noise_qd == 0.0 and c.seed == 0
    np.testing.assert_array_equal(sc.tau_max, [40.0, 40.0, 20.0])
    np.testing.assert_allclose(sc.q0, [0.0, -PI / 2, 0.0], atol=1e-15)
    np.testing.assert_array_equal(sc.qd0, [0.0, 0.0, 0.0])
    assert sc.limits == LimitSpec(enforce=True, stiffness=1e4, damping=50.0)
    assert sc.output == OutputSpec(
        rate_hz=100.0, plots=True, svg=False, directory="hydroarm-out/seed"
    )
    from hydroarm.viz.sim_plots import DEFAULT_FIGURES, FIGURE_NAMES

    assert sc.output.figures == DEFAULT_FIGURES == FIGURE_NAMES[:-1]
    assert FIGURE_NAMES[-1] == "energy"  # the energy figure on request: output.figures
    assert sc.output_every == 10 and sc.samples == 1201


def test_seed_file_states_the_success_criterion():
    text = (BUILTIN_DIR / "seed.toml").read_text(encoding="utf-8")
    assert "max |q - θf| over t in [11, 12] s is at most 1e-3 rad" in text
    assert "Kd1 < 2 · 0.004 / 0.001 = 8" in text


def test_examples_seed_is_a_byte_identical_copy_of_the_builtin():
    example = REPO_ROOT / "examples" / "scenarios" / "seed.toml"
    assert example.read_bytes() == (BUILTIN_DIR / "seed.toml").read_bytes()
    sc = load_scenario(example)
    assert sc == load_scenario("seed")
    assert sc.source == str(example)


def test_builtin_lookup_is_generic_and_unknown_names_list_the_builtins():
    assert "seed" in builtin_names()
    assert all((BUILTIN_DIR / f"{n}.toml").is_file() for n in builtin_names())
    err = scenario_error("no-such-scenario")
    assert str(err).startswith("no-such-scenario: no such file, and not a built-in scenario")
    assert "seed" in str(err)


def test_scenario_objects_are_frozen():
    sc = load_scenario("seed")
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.dt = 0.01  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        sc.controller.kind = "pd"  # type: ignore[misc]
    for a in (sc.q0, sc.qd0, sc.controller.kp, sc.controller.kd):
        with pytest.raises(ValueError):
            a[0] = 1.0
    d = sc.to_dict()
    d["controller"]["kp"][0] = 1.0
    assert sc.data["controller"]["kp"][0] == 50.0


def test_importing_hydroarm_does_not_import_the_scenario_layer():
    code = "import sys, hydroarm; print('hydroarm.sim.scenario' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# ---------------------------------------------------------------------------------------------
# defaults and the sections
# ---------------------------------------------------------------------------------------------


def test_minimal_file_gets_the_documented_defaults(tmp_path):
    sc = load_scenario(write(tmp_path, MINIMAL, "my run.toml"))
    assert sc.name == "my_run" and sc.description == ""
    assert sc.dt == 1e-3 and sc.integrator == "rk4" and (sc.rtol, sc.atol) == (1e-8, 1e-10)
    assert sc.environment is None
    assert isinstance(sc.base, FixedBase)
    assert isinstance(sc.trajectory, Hold)
    np.testing.assert_array_equal(sc.trajectory.sample(0.7).q, [0.0, 0.0, 0.0])
    assert sc.controller.kind == "none" and sc.controller.model is sc.model
    assert sc.controller.environment is None and sc.controller.rate_hz == 1000.0
    np.testing.assert_array_equal(sc.controller.kp, 0.0)
    np.testing.assert_array_equal(sc.q0, 0.0)
    assert sc.limits == LimitSpec(True, 1e4, 50.0)
    assert sc.output == OutputSpec(100.0, True, False, "hydroarm-out/my_run")
    assert sc.data["environment"] == {"preset": "vacuum"}
    assert sc.data["trajectory"] == {
        "type": "hold",
        "q": [0.0, 0.0, 0.0],
        "scale_to_limits": False,
        "scale_to_effort": False,
    }


def test_default_output_rate_is_the_whole_step_count_nearest_100_hz(tmp_path):
    sc = load_scenario(write(tmp_path, merged(MINIMAL, {"dt": 0.003, "duration": 0.9})))
    assert sc.output_every == 3
    assert sc.output.rate_hz == pytest.approx(1 / 0.009)
    sc = load_scenario(write(tmp_path, merged(MINIMAL, {"dt": 0.02})))
    assert sc.output_every == 1 and sc.output.rate_hz == pytest.approx(50.0)


def test_vacuum_is_none_and_controller_beliefs_resolve(tmp_path):
    sc = load_scenario(write(tmp_path, merged(MINIMAL, {"environment": {"preset": "vacuum"}})))
    assert sc.environment is None
    data = merged(
        MINIMAL,
        {
            "environment": "freshwater",
            "controller": {"type": "pd", "kp": [1, 2, 3], "kd": [0, 0, 0]},
        },
    )
    sc = load_scenario(write(tmp_path, data))
    assert sc.environment.density == 999.1 and sc.controller.environment is sc.environment
    sc = load_scenario(write(tmp_path, merged(data, {"controller": {"environment": "vacuum"}})))
    assert sc.controller.environment is None and sc.environment is not None
    table = {"preset": "seawater", "temperature_c": 10}
    sc = load_scenario(write(tmp_path, merged(data, {"controller": {"environment": table}})))
    assert sc.controller.environment == hydroarm.Environment.seawater(10)
    assert sc.controller.model is sc.model


def test_base_types_map_onto_base_motions(tmp_path):
    base = {"type": "constant_velocity", "xyz": [1, 2, 3], "linear_velocity": [0.5, 0, 0]}
    sc = load_scenario(write(tmp_path, merged(MINIMAL, {"base": base})))
    assert isinstance(sc.base, ConstantVelocity)
    np.testing.assert_allclose(sc.base.state(2.0).pose[:3, 3], [2.0, 2.0, 3.0])
    base = {
        "type": "constant_acceleration",
        "rpy_deg": [0, 0, 90],
        "linear_acceleration": [0.3, 0.05, 0.0],
        "angular_velocity": [0, 0, 0.1],
        "angular_acceleration": [0, 0, 0.2],
    }
    sc = load_scenario(write(tmp_path, merged(MINIMAL, {"base": base})))
    assert isinstance(sc.base, ConstantAcceleration)
    s = sc.base.state(0.0)
    np.testing.assert_allclose(s.pose[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    np.testing.assert_allclose(sc.base.state(2.0).pose[:3, 3], [0.6, 0.1, 0.0])
    assert sc.data["base"]["rpy"] == [0.0, 0.0, math.pi / 2]


def test_every_trajectory_type_builds(tmp_path):
    q0, qf = [0.0, -0.5, 0.2], [0.4, 0.3, -0.2]
    cases = [
        ({"type": "paper", "variant": "table"}, Cubic, [PI / 3, PI / 2, PI / 6]),
        ({"type": "cubic", "q0": q0, "qf": qf, "tf": 2}, Cubic, qf),
        ({"type": "quintic", "q0": q0, "qf": qf, "tf": 2, "qdd0": [0, 0, 0]}, Quintic, qf),
        ({"type": "trapezoid", "q0": q0, "qf": qf, "tf": 2}, Trapezoid, qf),
        ({"type": "trapezoid", "q0": q0, "qf": qf, "qd_max": 1, "qdd_max": 2}, Trapezoid, qf),
        (
            {"type": "via_points", "points": [q0, [0.1, 0, 0], qf], "times": [0, 1, 2]},
            ViaPoints,
            qf,
        ),
        ({"type": "hold", "q": qf}, Hold, qf),
    ]
    for table, cls, end in cases:
        sc = load_scenario(write(tmp_path, merged(MINIMAL, {"duration": 12, "trajectory": table})))
        assert type(sc.trajectory) is cls, table
        np.testing.assert_allclose(sc.trajectory.sample(12.0).q, end, atol=1e-12)
        np.testing.assert_allclose(sc.q0, sc.trajectory.sample(0.0).q)


def test_scale_to_limits_stretches_a_too_fast_trajectory(tmp_path):
    table = {"type": "cubic", "q0": [0, 0, 0], "qf": [2, 0, 0], "tf": 1}
    sc = load_scenario(write(tmp_path, merged(MINIMAL, {"trajectory": table})))
    assert sc.trajectory.duration == 1.0
    table["scale_to_limits"] = True
    sc = load_scenario(write(tmp_path, merged(MINIMAL, {"trajectory": table})))
    assert isinstance(sc.trajectory, ScaledTrajectory)
    assert sc.trajectory.time_scale == pytest.approx(1.5)  # peak 3 rad/s against 2 rad/s


def test_hold_defaults_to_the_initial_state(tmp_path):
    data = merged(MINIMAL, {"initial": {"q": [0.1, 0.2, 0.3], "qd": [0, 0, 1]}})
    sc = load_scenario(write(tmp_path, data))
    np.testing.assert_array_equal(sc.trajectory.sample(0.5).q, [0.1, 0.2, 0.3])
    np.testing.assert_array_equal(sc.qd0, [0, 0, 1])


def test_rate_divides_the_step(tmp_path):
    data = merged(MINIMAL, {"controller": {"type": "none", "rate_hz": 250}})
    data["output"] = {"rate_hz": 20}
    sc = load_scenario(write(tmp_path, data))
    assert sc.control_every == 4 and sc.output_every == 50 and sc.samples == 21
    data["controller"]["rate_hz"] = 1000 / 3
    assert load_scenario(write(tmp_path, data)).control_every == 3


# ---------------------------------------------------------------------------------------------
# degree keys
# ---------------------------------------------------------------------------------------------


def test_deg_keys_convert_to_radians(tmp_path):
    rad = merged(
        MINIMAL,
        {
            "trajectory": {"type": "cubic", "q0": [0, -PI / 2, 0], "qf": [PI / 3, 0, 0], "tf": 1},
            "initial": {"q": [0.0, -PI / 2, PI / 36]},
            "base": {"rpy": [0.0, PI / 6, 0.0]},
        },
    )
    deg = merged(
        MINIMAL,
        {
            "trajectory": {"type": "cubic", "q0_deg": [0, -90, 0], "qf_deg": [60, 0, 0], "tf": 1},
            "initial": {"q_deg": [0.0, -90.0, 5.0]},
            "base": {"rpy_deg": [0.0, 30.0, 0.0]},
        },
    )
    a = load_scenario(write(tmp_path, rad, "rad.toml"))
    b = load_scenario(write(tmp_path, deg, "deg.toml"))
    np.testing.assert_allclose(b.trajectory.sample(1.0).q, [PI / 3, 0, 0], atol=1e-15)
    np.testing.assert_allclose(b.q0, a.q0, atol=1e-15)
    np.testing.assert_allclose(b.base.pose, a.base.pose, atol=1e-15)
    assert "q0_deg" not in b.data["trajectory"] and "q_deg" not in b.data["initial"]
    hold = load_scenario(write(tmp_path, merged(MINIMAL, {"trajectory": {"type": "hold"}})))
    assert hold.data["trajectory"]["q"] == [0.0, 0.0, 0.0]
    via = {"type": "via_points", "points_deg": [[0, 0, 0], [90, 45, -30]], "times": [0, 1]}
    sc = load_scenario(write(tmp_path, merged(MINIMAL, {"trajectory": via})))
    np.testing.assert_allclose(sc.trajectory.sample(1.0).q, [PI / 2, PI / 4, -PI / 6])


# ---------------------------------------------------------------------------------------------
# errors: every section, naming the file and the key
# ---------------------------------------------------------------------------------------------

ERROR_CASES = [
    # (changes to MINIMAL, dotted key, a fragment of the message)
    ({"durations": 2}, "durations", "unknown key"),
    ({"name": "../etc"}, "name", "letters, digits"),
    ({"description": 3}, "description", "valid string"),
    ({"duration": "12"}, "duration", "expected a number"),
    ({"duration": -1.0}, "duration", "greater than 0"),
    ({"dt": -0.001}, "dt", "greater than 0"),
    ({"dt": 1e-9, "duration": 100.0}, "dt", "at most 5e+07"),
    ({"duration": 1.0005}, "duration", "not a whole number of steps"),
    ({"integrator": "leapfrog"}, "integrator", "'rk4', 'euler' or 'adaptive'"),
    ({"rtol": 0.0}, "rtol", "greater than 0"),
    ({"atol": True}, "atol", "expected a number"),
    ({"model": "missing.toml"}, "model", "no such model file"),
    ({"model": "sead"}, "model", "not a built-in model (built-in: seed)"),
    ({"environment": {"densty": 1000}}, "environment", "unknown environment key 'densty'"),
    ({"environment": {"preset": "seawater", "temperature_c": 40}}, "environment", "ITTC"),
    ({"environment": 3}, "environment", "expected a table"),
    ({"base": {"type": "rocket"}}, "base.type", "'fixed', 'constant_velocity'"),
    ({"base": {"xyz": [0, 0]}}, "base.xyz", "2"),
    ({"base": {"rpy": [0, 0, 0], "rpy_deg": [0, 0, 0]}}, "base", "not both"),
    ({"base": {"linear_velocity": [1, 0, 0]}}, "base.linear_velocity", "does not use it"),
    (
        {
            "base": {
                "type": "constant_acceleration",
                "angular_velocity": [0, 0, 1],
                "angular_acceleration": [1, 0, 0],
            }
        },
        "base",
        "parallel",
    ),
    ({"trajectory": {"type": "spline"}}, "trajectory.type", "expected one of paper, cubic"),
    ({"trajectory": {"q": [0, 0, 0]}}, "trajectory.type", "missing required key"),
    ({"trajectory": {"type": "paper", "variant": "print"}}, "trajectory.variant", "'text'"),
    ({"trajectory": {"type": "hold", "qf": [0, 0, 0]}}, "trajectory.qf", "'hold' trajectory"),
    (
        {"trajectory": {"type": "cubic", "q0": [0, 0, 0], "qf": [1, 1, 1]}},
        "trajectory.tf",
        "missing",
    ),
    (
        {"trajectory": {"type": "cubic", "q0": [0, 0], "qf": [1, 1, 1], "tf": 1}},
        "trajectory.q0",
        "expected 3 values (one per joint of model 'seed'), got 2",
    ),
    (
        {
            "trajectory": {
                "type": "cubic",
                "q0": [0, 0, 0],
                "qf_deg": [1, 1, 1],
                "qf": [0, 0, 0],
                "tf": 1,
            }
        },
        "trajectory",
        "either 'qf' (rad) or 'qf_deg'",
    ),
    (
        {"trajectory": {"type": "via_points", "points": [[0, 0, 0], [1, 1, 1]], "times": [1, 2]}},
        "trajectory.times[0]",
        "start at t = 0",
    ),
    (
        {
            "trajectory": {
                "type": "trapezoid",
                "q0": [0, 0, 0],
                "qf": [1, 1, 1],
                "tf": 0.1,
                "qd_max": 0.5,
                "qdd_max": 1,
            }
        },
        "trajectory",
        "too short",
    ),
    ({"controller": {"kp": [1, 2, 3]}}, "controller.type", "missing required key"),
    ({"controller": {"type": "pd", "kd": [1, 1, 1]}}, "controller.kp", "missing required key"),
    (
        {"controller": {"type": "pd", "kp": [1, 2], "kd": [1, 1, 1]}},
        "controller.kp",
        "expected 3 values (one per joint of model 'seed'), got 2",
    ),
    (
        {"controller": {"type": "pd", "kp": [1, -2, 3], "kd": [1, 1, 1]}},
        "controller.kp[1]",
        "greater than or equal to 0",
    ),
    ({"controller": {"type": "none", "rate_hz": 300}}, "controller.rate_hz", "does not divide"),
    ({"controller": {"type": "none", "rate_hz": 2000}}, "controller.rate_hz", "faster than"),
    ({"controller": {"type": "none", "model": "nope.urdf"}}, "controller.model", "no such"),
    (
        {"controller": {"type": "none", "environment": {"preset": "lava"}}},
        "controller.environment",
        "'preset' must be one of",
    ),
    ({"controller": {"type": "none", "saturate": 1}}, "controller.saturate", "valid boolean"),
    ({"controller": {"type": "none", "encoder_counts_per_rev": 1.5}}, "controller.encoder", "int"),
    ({"controller": {"type": "none", "noise_q": -0.1}}, "controller.noise_q", "greater than"),
    ({"controller": {"type": "none", "seed": -1}}, "controller.seed", "greater than"),
    ({"initial": {"q": [0, 3, 0]}}, "initial.q[1]", "outside the limits"),
    ({"initial": {"qd": [0, 0, 0, 0]}}, "initial.qd", "expected 3 values"),
    ({"initial": {"q_deg": [0, 0, 0], "q": [0, 0, 0]}}, "initial", "not both"),
    ({"limits": {"stiffness": 0}}, "limits.stiffness", "greater than 0"),
    ({"limits": {"enforce": "yes"}}, "limits.enforce", "valid boolean"),
    ({"output": {"rate_hz": 30}}, "output.rate_hz", "does not divide"),
    ({"output": {"rate_hz": 0.1}}, "output.rate_hz", "no sample after t = 0"),
    ({"duration": 30000.0}, "output.rate_hz", f"at most {MAX_SAMPLES:.0e}"),
    ({"output": {"svg": "no"}}, "output.svg", "valid boolean"),
    ({"output": {"directory": ""}}, "output.directory", "at least 1 character"),
    ({"output": {"figures": ["joint_torques", "energies"]}}, "output.figures[1]", "'energy'"),
    ({"output": {"figures": []}}, "output.figures", "at least 1 item"),
    ({"output": {"figures": "energy"}}, "output.figures", "valid list"),
]


@pytest.mark.parametrize(("changes", "key", "fragment"), ERROR_CASES)
def test_bad_values_name_the_file_and_the_key(tmp_path, changes, key, fragment):
    path = write(tmp_path, merged(MINIMAL, changes))
    err = scenario_error(path)
    assert err.source == str(path)
    lines = str(err).splitlines()
    hits = [ln for ln in lines if ln.startswith(f"{path}: {key}")]
    assert hits, lines
    assert any(fragment in ln for ln in hits), lines


def test_there_are_many_error_cases():
    assert len(ERROR_CASES) >= 12
    assert MAX_STEPS == 50_000_000 and MAX_SAMPLES == 2_000_000


def test_raw_text_errors_name_the_file(tmp_path):
    path = write(tmp_path, 'model = "seed"\nduration = nan\n')
    assert (
        str(scenario_error(path)) == f"{path}: duration: Input should be a finite number (got nan)"
    )
    path = write(
        tmp_path, 'model = "seed"\nduration = 1\n[controller]\ntype = "none"\nnoise_qd = inf\n'
    )
    assert str(scenario_error(path)).startswith(f"{path}: controller.noise_qd: ")
    path = write(tmp_path, 'model = "seed"\nduration = [1\n')
    assert str(scenario_error(path)).startswith(f"{path}: TOML syntax error")
    path = tmp_path / "latin1.toml"
    path.write_bytes(b'name = "caf\xe9"\n')
    assert "not UTF-8" in str(scenario_error(path))
    assert str(scenario_error(tmp_path)).endswith("not a file")


def test_all_problems_are_reported_at_once(tmp_path):
    # first every problem a key has on its own, in every section ...
    data = merged(
        MINIMAL,
        {
            "durationn": 1,
            "dt": -1,
            "controller": {"type": "pd", "kp": [1, -2]},
            "trajectory": {"type": "nope"},
        },
    )
    err = scenario_error(write(tmp_path, data))
    keys = [p.split(":")[0] for p in err.problems]
    assert {"durationn", "dt", "controller.kp[1]", "trajectory.type"} <= set(keys)
    # ... then (when those are fixed) every problem that needs the model or several keys
    data = merged(
        MINIMAL,
        {
            "duration": 1.0005,
            "controller": {"type": "pd", "kp": [1, 2], "rate_hz": 300},
            "initial": {"q": [0, 3, 0]},
            "output": {"rate_hz": 30},
        },
    )
    err = scenario_error(write(tmp_path, data))
    keys = [p.split(":")[0] for p in err.problems]
    assert set(keys) == {
        "duration",
        "controller.kp",
        "controller.kd",
        "controller.rate_hz",
        "initial.q[1]",
        "output.rate_hz",
    }


def test_a_bad_model_file_is_reported_with_its_own_key(tmp_path):
    (tmp_path / "arm.toml").write_text('name = "arm"\n', encoding="utf-8")
    err = scenario_error(write(tmp_path, merged(MINIMAL, {"model": "arm.toml"})))
    assert str(err).startswith(f"{tmp_path / 'scen.toml'}: model: cannot load the model: ")
    assert "links" in str(err)


def test_controller_model_must_have_the_plants_joints(tmp_path):
    (tmp_path / "one.toml").write_text(ONE_JOINT_MODEL % "revolute", encoding="utf-8")
    data = merged(MINIMAL, {"controller": {"type": "none", "model": "one.toml"}})
    err = scenario_error(write(tmp_path, data))
    assert "controller.model: model 'one' has 1 joints but the plant 'seed' has 3" in str(err)


def test_deg_keys_are_refused_for_prismatic_joints(tmp_path):
    (tmp_path / "slide.toml").write_text(ONE_JOINT_MODEL % "prismatic", encoding="utf-8")
    data = {"model": "slide.toml", "duration": 1, "initial": {"q_deg": [10]}}
    err = scenario_error(write(tmp_path, data))
    assert "initial.q_deg: joint(s) joint1 of model 'one' are prismatic (m)" in str(err)
    data["initial"] = {"q": [0.05]}
    assert load_scenario(write(tmp_path, data)).q0.tolist() == [0.05]


def test_the_paper_trajectory_needs_three_joints(tmp_path):
    (tmp_path / "one.toml").write_text(ONE_JOINT_MODEL % "revolute", encoding="utf-8")
    data = {"model": "one.toml", "duration": 1, "trajectory": {"type": "paper"}}
    assert "trajectory.type: the paper's trajectory moves 3 joints" in str(
        scenario_error(write(tmp_path, data))
    )


def test_build_scenario_takes_a_dict():
    sc = build_scenario(MINIMAL)
    assert sc.source == "<dict>" and sc.name == "scenario"
    with pytest.raises(ScenarioError, match=r"^<dict>: controller.kp: expected 3 values"):
        build_scenario(merged(MINIMAL, {"controller": {"type": "pd", "kp": [1], "kd": [1] * 3}}))
    with pytest.raises(ScenarioError, match="a table of keys"):
        build_scenario([1, 2])  # type: ignore[arg-type]


# ---------------------------------------------------------------------------------------------
# --set overrides
# ---------------------------------------------------------------------------------------------


def test_parse_override_reads_toml_values_or_bare_strings():
    assert parse_override("controller.kp=[60,150,80]") == (["controller", "kp"], [60, 150, 80])
    assert parse_override("duration=2") == (["duration"], 2)
    assert parse_override("dt = 5e-4") == (["dt"], 5e-4)
    assert parse_override('environment.preset="freshwater"') == (
        ["environment", "preset"],
        "freshwater",
    )
    assert parse_override("integrator=euler") == (["integrator"], "euler")
    assert parse_override("output.plots=false") == (["output", "plots"], False)
    assert parse_override("model=../arms/a=b.toml") == (["model"], "../arms/a=b.toml")
    assert parse_override("x={ a = 1 }") == (["x"], {"a": 1})


def test_apply_overrides_sets_nested_keys_and_creates_tables():
    data = {
        "duration": 1.0,
        "controller": {"type": "pd", "kp": [1, 2, 3]},
        "initial": {"q_deg": [1]},
    }
    out = apply_overrides(
        data,
        ["controller.kp=[60,150,80]", "output.rate_hz=50", "a.b.c=1", "initial.q=[0.5]"],
    )
    assert out["controller"] == {"type": "pd", "kp": [60, 150, 80]}
    assert out["output"] == {"rate_hz": 50} and out["a"] == {"b": {"c": 1}}
    assert out["initial"] == {"q": [0.5]}  # the other form of the angle is dropped
    assert data["controller"]["kp"] == [1, 2, 3] and "output" not in data  # not mutated


@pytest.mark.parametrize(
    "item",
    [
        "controller.kp",
        "=3",
        "a..b=1",
        "controller kp=1",
        "controller.kp=[1,2",
        'name="x',
        "duration.x=1",
    ],
)
def test_bad_set_syntax_is_a_scenario_error(item):
    with pytest.raises(ScenarioError) as info:
        load_scenario("seed", [item])
    assert str(info.value).startswith(f"builtin:seed: --set {item}: ")
    with pytest.raises(ScenarioError):
        apply_overrides({"duration": 1.0}, [item])


def test_overrides_change_the_loaded_scenario():
    sc = load_scenario(
        "seed",
        [
            "controller.kp=[60,150,80]",
            "duration=2",
            'environment.preset="freshwater"',
            "integrator=euler",
            "initial.q_deg=[0, -80, 10]",
            "output.rate_hz=1000",
        ],
    )
    np.testing.assert_array_equal(sc.controller.kp, [60.0, 150.0, 80.0])
    assert sc.duration == 2.0 and sc.steps == 2000 and sc.integrator == "euler"
    assert sc.environment.density == 999.1 and sc.controller.environment is sc.environment
    np.testing.assert_allclose(sc.q0, np.deg2rad([0, -80, 10]))
    assert sc.output_every == 1 and sc.samples == 2001
    assert sc.data["initial"]["q"] == sc.q0.tolist()
    assert load_scenario("seed", ["environment=vacuum"]).environment is None


def test_override_errors_name_the_key_as_given():
    err = scenario_error("seed", ["controller.kp=[60,150]"])
    assert str(err) == (
        "builtin:seed: controller.kp: expected 3 values (one per joint of model 'seed'), got 2 "
        "(from --set controller.kp=[60,150])"
    )
    err = scenario_error("seed", ["controler.kp=[1,2,3]"])
    assert str(err).startswith("builtin:seed: controler: unknown key")
    assert str(err).endswith("(from --set controler.kp=[1,2,3])")
    err = scenario_error("seed", ["environment.densty=1000"])
    assert "environment.densty: unknown environment key 'densty'" in str(err)
    assert "(from --set environment.densty=1000)" in str(err)


# ---------------------------------------------------------------------------------------------
# model paths
# ---------------------------------------------------------------------------------------------


def test_relative_model_paths_resolve_against_the_scenario_folder(tmp_path, monkeypatch):
    models = tmp_path / "project" / "models"
    models.mkdir(parents=True)
    hydroarm.export_urdf("seed", models / "seed.urdf")
    (models / "one.toml").write_text(ONE_JOINT_MODEL % "revolute", encoding="utf-8")
    seed_toml = (Path(hydroarm.__file__).parent / "model" / "builtin" / "seed.toml").read_text(
        encoding="utf-8"
    )
    (models / "arm.toml").write_text(seed_toml, encoding="utf-8")
    data = merged(
        MINIMAL,
        {"model": "models/arm.toml", "controller": {"type": "none", "model": "models/seed.urdf"}},
    )
    path = write(tmp_path / "project", data)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    sc = load_scenario(path)
    assert sc.model.dof == 3 and sc.model == hydroarm.load_model("seed")
    assert sc.controller.model.dof == 3 and sc.controller.model is not sc.model
    assert sc.data["model"] == str((models / "arm.toml").resolve())
    assert sc.data["controller"]["model"] == str((models / "seed.urdf").resolve())
    # a path given by --set is relative to the working directory, where it was typed
    monkeypatch.chdir(models)
    sc = load_scenario(path, ["model=one.toml", "controller.model=plant"])
    assert sc.model.name == "one" and sc.model.dof == 1
    monkeypatch.chdir(elsewhere)
    err = scenario_error(path, ["model=one.toml"])
    assert f"model: no such model file: {elsewhere.resolve() / 'one.toml'}" in str(err)


# ---------------------------------------------------------------------------------------------
# round trip through TOML
# ---------------------------------------------------------------------------------------------


def test_seed_round_trips_through_toml(tmp_path):
    sc = load_scenario("seed")
    text = sc.to_toml()
    assert tomllib.loads(text) == sc.to_dict()
    back = load_scenario(write(tmp_path, text, "again.toml"))
    assert back == sc and back.source != sc.source
    assert back.to_dict() == sc.to_dict()
    assert json.loads(json.dumps(sc.to_dict())) == sc.to_dict()  # plain types only


def test_a_full_scenario_round_trips_through_toml(tmp_path):
    (tmp_path / "models").mkdir()
    hydroarm.export_urdf("seed", tmp_path / "models" / "seed.urdf")
    data = {
        "name": "full-1",
        "description": 'tab\there, "quoted", back\\slash, °',
        "model": "seed",
        "duration": 3,
        "dt": 0.0005,
        "integrator": "adaptive",
        "rtol": 1e-7,
        "environment": {"preset": "seawater", "temperature_c": 12.5, "current": [0.2, 0, 0]},
        "base": {
            "type": "constant_velocity",
            "xyz": [0, 0, -5],
            "rpy_deg": [0, 0, 10],
            "linear_velocity": [0.1, 0, 0],
        },
        "trajectory": {
            "type": "via_points",
            "points_deg": [[0, -90, 0], [10, -60, 5], [20, 0, 0]],
            "times": [0, 1, 2.5],
            "method": "quintic",
            "scale_to_limits": True,
        },
        "controller": {
            "type": "computed_torque",
            "kp": [100, 100, 100],
            "kd": [20, 20, 20],
            "rate_hz": 500,
            "model": "models/seed.urdf",
            "environment": {"preset": "freshwater"},
            "saturate": False,
            "encoder_counts_per_rev": 4096,
            "noise_q": 1e-4,
            "noise_qd": 1e-3,
            "seed": 7,
        },
        "initial": {"qd": [0.1, 0, 0]},
        "limits": {"enforce": False, "stiffness": 2e4, "damping": 10},
        "output": {"rate_hz": 250, "plots": False, "svg": True, "directory": "out/here"},
    }
    sc = load_scenario(write(tmp_path, data, "full.toml"))
    assert sc.controller.environment == hydroarm.Environment.freshwater(15)
    assert sc.controller.rate_hz == 500 and sc.control_every == 4 and sc.output_every == 8
    back = load_scenario(write(tmp_path / "other", sc.to_toml(), "back.toml"))
    assert back == sc
    assert back.description == data["description"]
    np.testing.assert_array_equal(back.trajectory.sample(1.3).q, sc.trajectory.sample(1.3).q)
    changed = load_scenario(
        write(tmp_path / "other", sc.to_toml(), "back.toml"), ["controller.seed=8"]
    )
    assert changed != sc


def test_to_toml_round_trips_awkward_strings_and_numbers(tmp_path):
    """The scenario text (tomli-w) keeps quotes, escapes, control characters and every digit."""
    desc = 'say "hi" \\ path\ttab\nline\u0001\u007f ° é'
    data = merged(MINIMAL, {"description": desc, "duration": 0.1 + 0.2})
    sc = load_scenario(write(tmp_path, data))
    text = sc.to_toml()
    assert tomllib.loads(text) == sc.to_dict()
    back = load_scenario(write(tmp_path, text, "back.toml"))
    assert back == sc and back.description == desc and back.duration == 0.1 + 0.2


def test_the_format_doc_shows_the_seed_scenario_in_full():
    doc = (REPO_ROOT / "docs" / "scenario-format.md").read_text(encoding="utf-8")
    seed = (BUILTIN_DIR / "seed.toml").read_text(encoding="utf-8")
    assert f"```toml\n{seed}```" in doc
    for key in ("encoder_counts_per_rev", "scale_to_limits", "points_deg", "rtol", "svg"):
        assert f"`{key}`" in doc
