"""The stiffness check of fixed-step runs (hydroarm.sim.stiffness), force, the in-loop local
error events and the stiff-capable adaptive method (docs/simulation.md, "Stiffness")."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import hydroarm
from hydroarm.cli import cli
from hydroarm.errors import ScenarioError
from hydroarm.plant.api import mass_matrix
from hydroarm.sim.builtin import builtin_names
from hydroarm.sim.simulate import SimulationError, simulate
from hydroarm.sim.stiffness import (
    EULER_REAL_BOUND,
    RK4_REAL_BOUND,
    check_stiffness,
    joint_rates,
)

ROOT = Path(__file__).resolve().parents[1]
STIFF = ROOT / "examples" / "scenarios" / "stiff_wrist.toml"
ALPHA4 = ROOT / "examples" / "models" / "alpha4.toml"
DOC = ROOT / "docs" / "simulation.md"


def _stiff(overrides=()):
    return hydroarm.load_scenario(str(STIFF), overrides=list(overrides))


@pytest.fixture(scope="module")
def radau():
    """The stiff wrist's first 0.1 s by Radau (implicit) at the default tolerances."""
    return simulate(_stiff(["duration=0.1", "integrator=adaptive", 'adaptive_method="Radau"']))


def test_rk4_real_axis_bound_is_where_its_amplification_reaches_one():
    z = -RK4_REAL_BOUND
    assert abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24) == pytest.approx(1.0, abs=1e-12)
    assert abs(RK4_REAL_BOUND - 2.7853) < 1e-4
    assert EULER_REAL_BOUND == 2.0


# ---------------------------------------------------------------- the stiff wrist (issue 16)
def test_the_stiff_wrist_is_refused_naming_the_joint_the_term_and_the_fixes():
    sc = _stiff()
    with pytest.raises(ScenarioError) as info:
        simulate(sc)
    (problem,) = info.value.problems  # only the wrist
    assert problem.startswith("dt: joint 'wrist_roll' is too stiff for RK4 at dt = 0.001 s")
    assert "Coulomb friction F_c/ε = 2 N·m·s/rad" in problem
    assert "against RK4's real-axis bound 2.785" in problem
    for fix in ("dt = 4.762e-05 s (dt/21)", "friction epsilon = 0.21", "armature", "adaptive"):
        assert fix in problem
    assert "force = true (or --force)" in problem
    # dt·λ is F_c/ε over 1/(M⁻¹)_44 at the worst reference instant, independently computed
    r = joint_rates(sc)[3]
    q = sc.trajectory.sample(r.time).q
    w44 = np.linalg.inv(mass_matrix(sc.model, q, env=sc.environment))[3, 3]
    assert r.inertia == pytest.approx(1.0 / w44, rel=1e-9)
    assert r.inertia == pytest.approx(3.4e-5, rel=0.05)  # ½ m r² of the 0.17 kg Ø40 mm wrist
    dt_lambda = sc.dt * 0.02 / 0.01 * w44
    assert f"dt·λ = {dt_lambda:.3g}" in problem and dt_lambda > 20 * RK4_REAL_BOUND
    # the other joints pass: their inertia is 60 to 1700 times the wrist's
    assert [x.stable for x in joint_rates(sc)] == [True, True, True, False]


def _with_wrist(tmp_path: Path, friction: str) -> Path:
    text = ALPHA4.read_text().replace("friction = { coulomb = 0.02 }", friction)
    assert friction in text
    path = tmp_path / "alpha4.toml"
    path.write_text(text)
    return path


def test_each_suggested_fix_makes_the_wrist_stable_and_less_would_not(tmp_path):
    sc = _stiff()
    ok = dataclasses.replace(sc, dt=sc.dt / 21)
    short = dataclasses.replace(sc, dt=sc.dt / 20)
    assert all(r.stable for r in joint_rates(ok)) and not joint_rates(short)[3].stable
    eps = "friction = { coulomb = 0.02, epsilon = %s }"
    motor = "friction = { coulomb = 0.02 }\n  motor = { rotor_inertia = %s, gear_ratio = 1.0 }"
    for form, good, bad in ((eps, "0.21", "0.19"), (motor, "0.00069", "0.00060")):
        for text, stable in ((form % good, True), (form % bad, False)):
            model = _with_wrist(tmp_path, text)
            fixed = _stiff([f"model={json.dumps(str(model))}"])
            assert joint_rates(fixed)[3].stable is stable, text
    check_stiffness(ok)  # returns, does not raise


def test_forced_the_stiff_wrist_runs_and_its_bad_steps_are_events(radau):
    sc = _stiff(["duration=0.1", "force=true"])
    assert sc.force
    r = simulate(sc)
    flagged = [e for e in r.events if e.kind == "step_error"]
    assert 3 in {e.joint for e in flagged}
    first = next(e for e in flagged if e.joint == 3)
    assert "wrist_roll" in first.message and "step_tolerance" in first.message
    # and the run is wrong, as the check said: RK4's wrist speed against Radau's
    assert r.t[50] == pytest.approx(0.05)
    assert r.qd[50, 3] == pytest.approx(0.262, rel=1e-2)  # docs/simulation.md's numbers
    assert radau.qd[50, 3] == pytest.approx(0.00233, rel=1e-2)
    assert 0.30 < np.abs(r.qd[:, 3] - radau.qd[:, 3]).max() < 0.32
    assert not [e for e in radau.events if e.kind == "step_error"]


def test_the_stiff_capable_integrator_matches_the_tight_adaptive_solution(radau):
    """Radau at the default tolerances against DOP853 at rtol 1e-10: q̇ to 1e-4 rad/s."""
    tight = simulate(_stiff(["duration=0.1", "integrator=adaptive", "rtol=1e-10", "atol=1e-12"]))
    assert radau.qd.shape == tight.qd.shape == (101, 4)
    assert np.abs(radau.qd - tight.qd).max() < 1e-4  # the bar
    assert np.abs(radau.qd - tight.qd).max() < 1e-10  # what it does (docs/simulation.md)
    assert np.abs(tight.qd[:, 3]).max() > 1e-3  # the wrist moves: not a trivial agreement


def test_cli_refuses_without_force_and_runs_with_it(tmp_path):
    args = ["simulate", str(STIFF), "--no-plots", "--set", "duration=0.02", "--out"]
    r = CliRunner().invoke(cli, args + [str(tmp_path / "a")])
    assert r.exit_code != 0 and "Traceback" not in r.output
    assert "wrist_roll" in r.output and "Coulomb friction" in r.output and "--force" in r.output
    for extra in (["--force"], ["--set", "force=true"]):
        r = CliRunner().invoke(cli, args + [str(tmp_path / "b"), "--json"] + extra)
        assert r.exit_code == 0, r.output
        events = json.loads(r.output)["summary"]["events"]
        assert events["by_kind"]["step_error"] >= 1


# ---------------------------------------------------------------- what must still run
@pytest.mark.parametrize("name", builtin_names())
def test_builtin_scenarios_pass_the_check(name):
    sc = hydroarm.load_scenario(name)
    if sc.mode != "simulate" or sc.integrator == "adaptive":
        return  # prescribed: nothing is integrated
    rates = check_stiffness(sc)
    assert all(r.stable for r in rates)
    if name == "seed":
        # joint 1 hanging down: (b + F_c/ε) / (1/(M⁻¹)_11) = 10.05 / 0.00423 below the bound
        r = rates[0]
        assert r.damping["Coulomb friction F_c/ε"] == pytest.approx(10.0)
        assert sc.dt * r.rate == pytest.approx(2.3745, abs=1e-3)
        assert sc.dt * r.rate < RK4_REAL_BOUND < sc.dt * (r.rate + r.held_damping / r.inertia)
        assert r.growth == pytest.approx(0.996, abs=5e-4)


def test_the_seed_steps_stay_within_a_tenth_of_the_step_tolerance():
    r = simulate(hydroarm.load_scenario("seed", ["step_tolerance=1e-4"]))
    assert r.complete and not [e for e in r.events if e.kind == "step_error"]


def test_seed_semi_implicit_euler_is_refused_for_joint_1_at_rest():
    """At rest joint 1's friction slope gives dt·λ = 2.37, past Euler's bound 2."""
    with pytest.raises(ScenarioError, match=r"joint 'joint1' .* semi-implicit Euler"):
        check_stiffness(hydroarm.load_scenario("seed", ["integrator=euler"]))


# ---------------------------------------------------------------- closed form: λ = b / I
def _damped_wheel(tmp_path: Path, method: str, dt: float, steps: int):
    """One joint about the vertical (no gravity torque), inertia I = 1e-3 kg·m², viscous b =
    1 N·m·s/rad, no controller, in vacuum, from q̇ = 1 rad/s: λ = b / I = 1000 1/s."""
    (tmp_path / "wheel.toml").write_text(
        'name = "wheel"\n[[links]]\nname = "wheel"\nmass = 1.0\n'
        "inertia = { ixx = 5e-4, iyy = 5e-4, izz = 1e-3 }\n"
        "  [links.joint]\n  dh = { alpha = 0.0 }\n  friction = { viscous = 1.0 }\n"
    )
    (tmp_path / "wheel_run.toml").write_text(
        f'model = "wheel.toml"\nduration = {dt * steps!r}\ndt = {dt!r}\nintegrator = "{method}"\n'
        f'environment = "vacuum"\n[initial]\nqd = [1.0]\n'
        f'[controller]\ntype = "none"\nrate_hz = {1 / dt!r}\n'
        f"[output]\nrate_hz = {1 / dt!r}\nplots = false\n"
    )
    return hydroarm.load_scenario(str(tmp_path / "wheel_run.toml"))


@pytest.mark.parametrize(("method", "bound"), [("rk4", RK4_REAL_BOUND), ("euler", 2.0)])
def test_closed_form_rate_and_blow_up_just_above_the_bound(tmp_path, method, bound):
    lam = 1.0 / 1e-3
    for share, steps in ((0.98, 200), (1.02, 2000)):
        sc = _damped_wheel(tmp_path, method, share * bound / lam, steps)
        (r,) = joint_rates(sc)
        assert r.rate == pytest.approx(lam, rel=1e-12)
        assert r.stable is (share < 1)
        z = -sc.dt * lam
        R = 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24 if method == "rk4" else 1 + z
        # the velocity's amplification R(z); the position's eigenvalue is 1 (no spring)
        assert r.growth == pytest.approx(max(1.0, abs(R)), rel=1e-9)
        if share < 1:
            res = simulate(sc)
            # q̇_k = R^k q̇_0 exactly: decays
            np.testing.assert_allclose(res.qd[:, 0], R ** np.arange(steps + 1), rtol=1e-9)
            assert abs(res.qd[-1, 0]) < 0.1
            # stable is not accurate: R(z) against e^z = 0.067 per step; the estimate says so
            assert [e.kind for e in res.events] == ["step_error"]
        else:
            with pytest.raises(ScenarioError, match="joint 'joint1'.*viscous friction b = 1 "):
                simulate(sc)
            with pytest.raises(SimulationError, match="diverged") as info:  # forced: it does
                simulate(dataclasses.replace(sc, force=True))
            # and the loop's local error estimate flagged it on the way
            assert "step_error" in [e.kind for e in info.value.result.events]


# ---------------------------------------------------------------- the documented example
def test_docs_quote_the_stiff_wrist_refusal_as_it_is():
    text = DOC.read_text()
    section = text[text.index("## Stiffness") :]
    block = re.search(r"```text\n(.*?)```", section, flags=re.S)[1]
    with pytest.raises(ScenarioError) as info:
        check_stiffness(_stiff())
    quoted = " ".join(block.split())
    assert quoted == " ".join(info.value.problems[0].split())


@pytest.mark.parametrize(
    ("kind", "held_rate"),
    [("pd", 500.0 / 1e-3), ("computed_torque", 500.0 - 1.0 / 1e-3)],
)
def test_held_controller_slopes_in_closed_form(tmp_path, kind, held_rate):
    """PD's Kd over I; computed torque's outer Kd through M (M̂ = M: Kd itself) less the
    friction it compensates, b / I (a held positive feedback)."""
    base = _damped_wheel(tmp_path, "rk4", 1e-4, 10)
    sc = hydroarm.load_scenario(
        base.source, [f"controller.type={kind}", "controller.kp=[0]", "controller.kd=[500]"]
    )
    (r,) = joint_rates(sc)
    assert r.held_damping / r.inertia == pytest.approx(held_rate, rel=1e-9)
    assert r.rate == pytest.approx(1e3, rel=1e-12) and r.stable


def test_a_joint_that_moves_no_inertia_is_one_clear_error(tmp_path):
    (tmp_path / "m.toml").write_text(
        'name = "m"\n[[links]]\nname = "l"\nmass = 0.0\n  [links.joint]\n  dh = { alpha = 0.0 }\n'
    )
    (tmp_path / "s.toml").write_text('model = "m.toml"\nduration = 0.01\nenvironment = "vacuum"\n')
    with pytest.raises(ScenarioError, match=r"s\.toml: model: the mass matrix M\(q\) is singular"):
        simulate(hydroarm.load_scenario(str(tmp_path / "s.toml")))


def test_every_simulation_event_kind_is_drawn_on_the_figures():
    from hydroarm.sim.events import SIMULATION_EVENT_KINDS
    from hydroarm.viz.sim_plots import EVENT_STYLE

    assert set(EVENT_STYLE) == set(SIMULATION_EVENT_KINDS)
