"""Time scaling against the effort limits: the smallest uniform stretch whose required torque
(inverse dynamics with the environment, fluid and friction included) is within the model's
effort limits, its minimality, its invariance, the unreachable case, and the scenario key."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import hydroarm
from hydroarm.errors import ReynoldsRangeWarning, ScenarioError, TrajectoryError
from hydroarm.trajectory import (
    ScaledTrajectory,
    cubic,
    effort_scale_factor,
    required_torque,
    scale_to_effort,
)

Q0 = [0.0, -math.pi / 2, 0.0]
QF = [math.pi / 3, math.pi / 2, -math.pi / 6]
LIMITS = np.array([40.0, 40.0, 20.0])  # N·m, the seed arm's effort limits


@pytest.fixture(scope="module")
def seed():
    return hydroarm.load_model("seed")


@pytest.fixture(scope="module")
def current():
    return hydroarm.Environment.seawater().with_(current=(0.0, 0.5, 0.0))


def test_scaled_torque_is_within_the_limits_and_the_stretch_is_minimal(seed, current):
    """The paper's cubic squeezed into 0.5 s needs 223 N·m at the shoulder; stretched by s it
    needs at most 40 N·m (on the samples, and within 0.1 % between them), and at 0.99 s the
    shoulder is beyond its limit again."""
    traj = cubic(Q0, QF, 0.5)
    with pytest.warns(ReynoldsRangeWarning):
        _, fast = required_torque(traj, seed, 1.0, current)
    np.testing.assert_allclose(np.abs(fast).max(axis=0), [70.80, 222.80, 61.45], atol=0.005)
    s = effort_scale_factor(traj, seed, current)
    assert s == pytest.approx(2.36389, rel=1e-5)
    out = scale_to_effort(traj, seed, current)
    assert isinstance(out, ScaledTrajectory) and out.factor == s
    assert out.duration == pytest.approx(0.5 * s)
    # the scaled trajectory's own torque, computed from it alone, at the samples s·u ...
    t, _ = required_torque(traj, seed, s, current)
    smp = out.sample(t)
    tau = hydroarm.inverse_dynamics(seed, smp.q, smp.qd, smp.qdd, env=current)
    peak = np.abs(tau).max(axis=0)
    assert np.all(peak <= LIMITS * (1 + 1e-9))
    assert peak[1] == pytest.approx(40.0, rel=1e-6)  # the shoulder is the binding joint
    np.testing.assert_allclose(peak, [7.973, 40.000, 10.657], atol=5e-4)
    # ... and between them
    dense = out.sample(np.linspace(0.0, out.duration, 4001))
    tau = hydroarm.inverse_dynamics(seed, dense.q, dense.qd, dense.qdd, env=current)
    assert np.all(np.abs(tau).max(axis=0) <= LIMITS * 1.001)
    # minimal: 1 % less stretch is beyond the shoulder's limit
    _, slower = required_torque(traj, seed, 0.99 * s, current)
    assert np.abs(slower).max(axis=0)[1] == pytest.approx(40.78, abs=0.005)
    # the bound is the motion's, not the static torque's (at most 2.95 N·m)
    zero = np.zeros_like(smp.q)
    static = hydroarm.inverse_dynamics(seed, smp.q, zero, zero, env=current)
    assert np.abs(static).max() == pytest.approx(2.954, abs=5e-4)


def test_the_stretch_of_a_cubic_scales_with_its_duration(seed, current):
    """A cubic of duration tf stretched by s is the cubic of duration s·tf: in a steady
    environment the needed stretch times tf is the same for every tf."""
    durations = (0.3, 0.5, 1.0)
    products = [tf * effort_scale_factor(cubic(Q0, QF, tf), seed, current) for tf in durations]
    np.testing.assert_allclose(products, products[0], rtol=1e-8)
    assert products[0] == pytest.approx(1.18195, rel=1e-5)


def test_a_motion_within_the_limits_is_unchanged(seed, current):
    traj = cubic(Q0, QF, 10.0)
    assert effort_scale_factor(traj, seed, current) == 1.0
    assert scale_to_effort(traj, seed, current) is traj


@pytest.fixture(scope="module")
def weak_shoulder(tmp_path_factory) -> Path:
    """The seed arm with a 2 N·m shoulder (joint2; 40 N·m in the built-in model)."""
    text = (Path(hydroarm.__file__).parent / "model" / "builtin" / "seed.toml").read_text()
    old = "upper_deg = 135.0, velocity = 2.0, effort = 40.0 }"
    assert old in text
    path = tmp_path_factory.mktemp("effort") / "seed_weak_shoulder.toml"
    path.write_text(text.replace(old, "upper_deg = 135.0, velocity = 2.0, effort = 2.0 }"))
    return path


def test_no_stretch_exists_when_the_static_torque_is_beyond_a_limit(weak_shoulder):
    """Holding the upper arm against its weight (less its buoyancy) takes more than 2 N·m at
    the shoulder: no time scaling helps, and the error names the joint."""
    model = hydroarm.load_model(weak_shoulder)
    water = hydroarm.Environment.seawater()
    static = hydroarm.gravity_torque(model, cubic(Q0, QF, 10.0).sample(5.0).q, env=water)
    assert abs(static[1]) > 2.0
    with pytest.raises(TrajectoryError, match="joint 'joint2': its static torque alone") as e:
        effort_scale_factor(cubic(Q0, QF, 10.0), model, water)
    assert "effort limit 2 N·m" in str(e.value)


def test_scenario_key_scales_the_motion(tmp_path):
    """``scale_to_effort = true`` under [trajectory]: a prescribed run of the stretched cubic
    needs at most the effort limits (its torques are the inverse dynamics of the plant in its
    water, friction included)."""
    fast = [f"trajectory={{type='cubic', q0={Q0}, qf={QF}, tf=0.5}}", "mode=prescribed"]
    over = fast + ["duration=1.5", "environment.current=[0, 0.5, 0]"]
    plain = hydroarm.load_scenario("seed", over)
    assert plain.trajectory.duration == 0.5
    sc = hydroarm.load_scenario("seed", over + ["trajectory.scale_to_effort=true"])
    assert sc.trajectory.duration == pytest.approx(0.5 * 2.36389, rel=1e-5)
    assert sc.to_dict()["trajectory"]["scale_to_effort"] is True
    r = hydroarm.simulate(sc)
    assert np.all(np.abs(r.tau).max(axis=0) <= LIMITS * 1.001)
    assert np.abs(r.tau).max() > 39.0


def test_scenario_key_unreachable_names_the_key_and_joint(weak_shoulder):
    with pytest.raises(ScenarioError) as e:
        hydroarm.load_scenario(
            "seed", [f"model={weak_shoulder}", "trajectory.scale_to_effort=true"]
        )
    assert "trajectory.scale_to_effort: joint 'joint2': its static torque alone" in str(e.value)
