"""PID control: the integral term removes the steady error that a current leaves under PD with
gravity compensation, anti-windup at the effort limits (back-calculation, conditional
integration) against PD and PID without it, the fluid feed-forward, Ki = 0 being PD exactly,
and the compiled loop and the adaptive path running the same law."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import hydroarm
from hydroarm.cli import cli
from hydroarm.errors import ScenarioError
from hydroarm.sim.simulate import back_calculation_gains, fluid_feedforward, simulate

THETA_F = [math.pi / 3, math.pi / 2, -math.pi / 6]
HOLD = [f"trajectory={{type='hold', q={THETA_F}}}"]
CURRENT = ["environment.current=[0, 0.5, 0]"]  # m/s, across the arm
PID = ["controller.type=pid_gravity", "controller.ki=[100, 300, 160]"]  # N·m/(rad·s)


def run(*overrides: list[str]):
    return simulate(hydroarm.load_scenario("seed", [o for group in overrides for o in group]))


def steady_error(r, after: float) -> np.ndarray:
    """max |q − q_r| per joint over t ≥ after."""
    return np.abs(r.q - r.q_ref)[r.t >= after].max(axis=0)


# --------------------------------------------------------------------------- steady state
def test_pid_removes_the_steady_base_yaw_error_of_a_current():
    """In a 0.5 m/s cross-current PD + gravity compensation holds θf 2.1 mrad off in base yaw;
    the integral term brings the error below 1e-4 rad within 3 s (Ti = Kp/Ki = 0.5 s)."""
    pd = run(HOLD, CURRENT, ["duration=4"])
    pid = run(HOLD, CURRENT, PID, ["duration=4"])
    assert steady_error(pd, 3.0)[0] == pytest.approx(2.113e-3, rel=1e-3)
    assert steady_error(pid, 3.0)[0] < 1e-4
    assert steady_error(pid, 3.0).max() < 1e-4


def test_pid_after_the_seed_trajectory_in_a_current():
    """The seed scenario (Table I's cubic, then holding θf) in the current: over [12, 14] s the
    base-yaw error is 2.1 mrad under pd_gravity and below 1e-4 rad under pid_gravity."""
    pd = run(CURRENT, ["duration=14"])
    pid = run(CURRENT, PID, ["duration=14"])
    assert steady_error(pd, 12.0)[0] > 2e-3
    assert steady_error(pid, 12.0)[0] < 1e-4


def test_fluid_feedforward_holds_the_pose_in_a_current():
    """With the model's hydrodynamic torque fed forward (the controller knows the plant and the
    current), PD + gravity compensation holds θf in the current without any steady error."""
    r = run(HOLD, CURRENT, ["duration=2", "controller.feedforward=['fluid']"])
    assert steady_error(r, 0.0).max() < 1e-9


def test_fluid_feedforward_is_the_hydrodynamic_torque():
    """fluid_feedforward (hydro_breakdown's added mass, its Coriolis and Munk terms, drag and
    flow acceleration) equals the compiled inverse dynamics' fluid part less the buoyancy:
    ID_water(q, q̇, q̈) − ID_vacuum(q, q̇, q̈) − (G_water(q) − G_vacuum(q))."""
    sc = hydroarm.load_scenario("seed", CURRENT + ["controller.feedforward=['fluid']"])
    seed, env = sc.model, sc.environment
    t = np.array([0.0, 0.5])
    q = np.array([[0.3, -0.7, 0.5], [1.0, 0.2, -0.4]])
    qd = np.array([[0.5, -0.4, 0.8], [-0.3, 0.6, 0.1]])
    qdd = np.array([[1.0, 2.0, -1.0], [0.0, -0.5, 0.3]])
    ff = fluid_feedforward(sc, t, q, qd, qdd)
    wet = hydroarm.inverse_dynamics(seed, q, qd, qdd, env=env, friction=False)
    dry = hydroarm.inverse_dynamics(seed, q, qd, qdd, friction=False)
    static = hydroarm.gravity_torque(seed, q, env=env) - hydroarm.gravity_torque(seed, q)
    np.testing.assert_allclose(ff, wet - dry - static, atol=1e-10)
    assert np.abs(ff).max() > 0.05
    # without the key, or with a controller that believes in a vacuum: nothing
    plain = hydroarm.load_scenario("seed", CURRENT)
    assert not fluid_feedforward(plain, t, q, qd, qdd).any()
    vac = hydroarm.load_scenario(
        "seed", CURRENT + ["controller.feedforward=['fluid']", "controller.environment=vacuum"]
    )
    assert not fluid_feedforward(vac, t, q, qd, qdd).any()


# --------------------------------------------------------------------------- anti-windup
@pytest.fixture(scope="module")
def weak_base(tmp_path_factory) -> Path:
    """The seed arm with a 1 N·m base joint (40 N·m in the built-in model)."""
    text = (Path(hydroarm.__file__).parent / "model" / "builtin" / "seed.toml").read_text()
    old = "velocity = 2.0, effort = 40.0 }"
    assert old in text
    path = tmp_path_factory.mktemp("pid") / "seed_weak_base.toml"
    path.write_text(text.replace(old, "velocity = 2.0, effort = 1.0 }", 1))
    return path


def step_overshoot(weak_base: Path, *extra: list[str]):
    """A 1 rad step of the base joint onto θf in the current, its torque saturated at 1 N·m
    for the first 0.2-0.4 s: (overshoot past θf1 (rad), seconds at the limit, final error)."""
    start = [THETA_F[0] - 1.0, THETA_F[1], THETA_F[2]]
    r = run(HOLD, CURRENT, [f"model={weak_base}", f"initial.q={start}", "duration=4"], *extra)
    e = r.q[:, 0] - r.q_ref[:, 0]
    at_limit = np.isclose(np.abs(r.tau[:, 0]), 1.0, rtol=0, atol=1e-12).sum() * 0.01
    assert "saturation" in [ev.kind for ev in r.events]
    return e.max(), at_limit, abs(e[-1])


def test_anti_windup_overshoot_after_saturation(weak_base):
    """Overshoot past the target after the saturated step: back-calculation 0.35 mrad, below
    PD's 2.11 mrad (PD ends past the target, pushed by the current), conditional
    integration's 39.5 mrad and the 307 mrad of PID without anti-windup."""
    pd, pd_sat, pd_end = step_overshoot(weak_base)
    none, none_sat, _ = step_overshoot(weak_base, PID, ["controller.anti_windup=none"])
    cond, _, cond_end = step_overshoot(weak_base, PID, ["controller.anti_windup=conditional"])
    back, back_sat, back_end = step_overshoot(weak_base, PID)  # the default
    assert min(pd_sat, none_sat, back_sat) >= 0.15  # each run was saturated for a while
    assert pd == pytest.approx(2.113e-3, rel=1e-2) and pd_end == pytest.approx(pd, rel=1e-3)
    assert none == pytest.approx(0.307, rel=1e-2)
    assert cond == pytest.approx(0.0395, rel=1e-2)
    assert back == pytest.approx(3.5e-4, rel=0.05)
    assert back < pd < cond < none
    assert back_end < 1e-4 and cond_end < 1e-4  # both still remove the steady error


def test_back_calculation_tracking_time():
    """T_t = √(Kd/Ki) (T_i = Kp/Ki without Kd), at least the control period; kb = 1/(Ki T_t)."""
    sc = hydroarm.load_scenario(
        "seed", PID + ["controller.ki=[100, 0, 1e7]", "controller.kd=[4, 0, 1]"]
    )
    kb = back_calculation_gains(sc.controller, 1e-3)
    assert kb[0] == pytest.approx(1.0 / (100.0 * math.sqrt(4.0 / 100.0)))
    assert kb[1] == 0.0  # no integral gain, nothing to unwind
    assert kb[2] == pytest.approx(1.0 / (1e7 * 1e-3))  # √(1e-7) s is below the 1 ms period
    sc = hydroarm.load_scenario("seed", PID + ["controller.kd=[0, 20, 10]"])
    assert back_calculation_gains(sc.controller, 1e-3)[0] == pytest.approx(1.0 / 50.0)
    cond = hydroarm.load_scenario("seed", PID + ["controller.anti_windup=conditional"])
    assert not back_calculation_gains(cond.controller, 1e-3).any()


# --------------------------------------------------------------------------- the same law
@pytest.mark.parametrize("kind", ["pd", "pd_gravity"])
def test_ki_zero_is_pd_exactly(kind):
    base = [HOLD[0], CURRENT[0], "duration=0.5", "initial.q=[1.0, 1.4, -0.4]"]
    pd = run(base, [f"controller.type={kind}"])
    pid = run(base, [f"controller.type={kind.replace('pd', 'pid')}", "controller.ki=[0, 0, 0]"])
    assert np.array_equal(pd.q, pid.q) and np.array_equal(pd.tau, pid.tau)
    assert np.abs(pd.tau).max() > 1.0


def test_gravity_feedforward_is_pd_gravity_exactly():
    base = [HOLD[0], "duration=0.3", "initial.q=[1.0, 1.4, -0.4]"]
    a = run(base, ["controller.type=pd_gravity"])
    b = run(base, ["controller.type=pd", "controller.feedforward=['gravity']"])
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)


@pytest.mark.parametrize("anti_windup", ["back_calculation", "conditional"])
def test_compiled_loop_and_adaptive_path_agree(weak_base, anti_windup):
    """The same PID law (integral, saturation, anti-windup, fluid feed-forward) in the compiled
    RK4 loop and in the adaptive path (Python controller, DOP853) gives the same run."""
    start = [THETA_F[0] - 1.0, THETA_F[1], THETA_F[2]]
    common = [
        f"model={weak_base}",
        f"initial.q={start}",
        "duration=0.6",
        "controller.feedforward=['fluid']",
        f"controller.anti_windup={anti_windup}",
    ]
    rk4 = run(HOLD, CURRENT, PID, common)
    ada = run(HOLD, CURRENT, PID, common, ["integrator=adaptive", "rtol=1e-10", "atol=1e-12"])
    assert np.isclose(np.abs(rk4.tau[:, 0]), 1.0).sum() >= 15  # saturated part of the time
    np.testing.assert_allclose(rk4.q, ada.q, atol=1e-5)
    np.testing.assert_allclose(rk4.tau, ada.tau, atol=1e-3)


# --------------------------------------------------------------------------- the keys
def test_scenario_keys_and_set_overrides():
    sc = hydroarm.load_scenario(
        "seed", PID + ["controller.feedforward=['fluid', 'fluid']", "controller.ki=[1, 2, 3]"]
    )
    c = sc.controller
    assert c.kind == "pid_gravity" and c.anti_windup == "back_calculation"
    assert c.ki.tolist() == [1.0, 2.0, 3.0] and c.feedforward == ("fluid",)
    assert c.gravity_compensation
    d = sc.to_dict()["controller"]
    assert d["ki"] == [1.0, 2.0, 3.0] and d["feedforward"] == ["fluid"]
    assert hydroarm.sim.scenario.build_scenario(sc.to_dict()).controller == c
    pd = hydroarm.load_scenario("seed").controller
    assert pd.ki.tolist() == [0.0, 0.0, 0.0] and pd.feedforward == ()


@pytest.mark.parametrize(
    "overrides, key, text",
    [
        (["controller.type=pid"], "controller.ki", "missing required key"),
        (["controller.ki=[1, 2, 3]"], "controller.ki", "use type = 'pid_gravity'"),
        (PID + ["controller.ki=[1, 2]"], "controller.ki", "expected 3 values"),
        (PID + ["controller.ki=[1, -2, 3]"], "controller.ki", "greater than or equal to 0"),
        (PID + ["controller.anti_windup=clamp"], "controller.anti_windup", "back_calculation"),
        (["controller.feedforward=['drag']"], "controller.feedforward", "'fluid'"),
        (
            ["controller.type=computed_torque", "controller.feedforward=['fluid']"],
            "controller.feedforward",
            "adds no feed-forward",
        ),
    ],
)
def test_bad_controller_keys(overrides, key, text):
    with pytest.raises(ScenarioError) as err:
        hydroarm.load_scenario("seed", overrides)
    msg = str(err.value)
    assert f"{key}" in msg and text in msg, msg
    if any(o.startswith(key + "=") for o in overrides):
        assert "(from --set " + key in msg


def test_pd_and_pid_runs_share_one_loop_signature():
    """The new arguments have the same types for every controller: one compiled loop (the
    signatures this worker's other tests compiled before, e.g. a field-mode run's, aside)."""
    from hydroarm.sim.loop_nb import step_chunk

    before = set(step_chunk.signatures)
    run(HOLD, ["duration=0.01"])
    used = set(step_chunk.signatures)
    run(HOLD, PID, ["duration=0.01", "controller.anti_windup=none"])
    run(HOLD, ["duration=0.01", "controller.type=none"])
    assert set(step_chunk.signatures) == used and len(used - before) <= 1


def test_cli_simulate_takes_the_pid_keys_by_set(tmp_path):
    args = ["simulate", "--out", str(tmp_path), "--no-plots", "--json"]
    for item in PID + CURRENT + ["duration=0.2", "controller.feedforward=['fluid']"]:
        args += ["--set", item]
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert doc["summary"]["complete"]
    assert (tmp_path / "summary.json").exists()
    bad = CliRunner().invoke(cli, ["simulate", "--set", "controller.ki=[1,2,3]", "--no-plots"])
    assert bad.exit_code != 0
    assert "controller.ki" in bad.output and "pid_gravity" in bad.output
