"""Cartesian straight lines of the tool position through IK."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from hydroarm.model.random import random_model
from hydroarm.trajectory import TrajectoryError, cartesian_line

SEED = hydroarm.load_model("seed")
P0, P1 = np.array([0.5, 0.1, 0.2]), np.array([0.3, -0.3, 0.0])


@pytest.fixture(scope="module")
def line():
    return cartesian_line(SEED, P0, P1, 2.0)


def test_tool_stays_exactly_on_the_line(line):
    t = np.linspace(0.0, 2.0, 23)
    q, _, _ = line.sample(t)
    p = hydroarm.fk(SEED, q)[:, :3, 3]
    s = (p - P0) @ (P1 - P0) / np.dot(P1 - P0, P1 - P0)
    np.testing.assert_allclose(p, P0 + s[:, None] * (P1 - P0), atol=1e-12)
    assert np.all(np.diff(s) >= -1e-15) and s[0] == pytest.approx(0, abs=1e-12)
    assert s[-1] == pytest.approx(1.0, abs=1e-12)
    assert line.path_error < 1e-12
    assert line.branch == "front/elbow-up"


def test_velocity_and_acceleration_are_the_derivatives(line):
    t = np.linspace(0.1, 1.9, 9)
    h = 1e-5
    q, qd, qdd = line.sample(t)
    fd_qd = (line.sample(t + h).q - line.sample(t - h).q) / (2 * h)
    fd_qdd = (line.sample(t + h).qd - line.sample(t - h).qd) / (2 * h)
    np.testing.assert_allclose(qd, fd_qd, atol=1e-8)
    np.testing.assert_allclose(qdd, fd_qdd, atol=1e-7)
    # the tool velocity is along the line
    J = hydroarm.jacobian(SEED, q)[:, 3:]
    v = np.einsum("kij,kj->ki", J, qd)
    _, pd, _ = line.path(t)
    np.testing.assert_allclose(v, pd, atol=1e-12)


def test_ends_at_rest_and_holds(line):
    q, qd, qdd = line.sample(np.array([-1.0, 0.0, 2.0, 3.0]))
    np.testing.assert_allclose(qd, 0.0, atol=1e-12)
    np.testing.assert_allclose(q[0], q[1], atol=1e-12)
    np.testing.assert_allclose(hydroarm.fk(SEED, q[3])[:3, 3], P1, atol=1e-12)
    assert line.sample(1.0).q.shape == (3,)


def test_q_start_picks_the_branch_and_start_point():
    q_start = hydroarm.ik(SEED, P0)[2].q  # back/elbow-up (back/elbow-down is beyond limits)
    L = cartesian_line(SEED, p1=[0.45, 0.2, 0.3], tf=1.0, q_start=q_start)
    assert L.branch == "back/elbow-up"
    np.testing.assert_allclose(L.sample(0.0).q, q_start, atol=1e-12)


def test_tf_none_meets_the_velocity_limit_exactly():
    L = cartesian_line(SEED, P0, P1)
    _, qd, _ = L.sample(np.linspace(0.0, L.duration, 801))
    peak = np.abs(qd).max(axis=0)
    qd_max = SEED.packed.qd_max
    assert np.all(peak <= qd_max * (1 + 1e-3))
    assert peak.max() == pytest.approx(2.0, rel=1e-3)  # the binding joint touches its limit


def test_redundant_arm_uses_a_joint_spline_close_to_the_line():
    arm = random_model(6, 1, prismatic=0.0, convention="dh")
    q0 = np.full(6, 0.3)
    p0 = hydroarm.fk(arm, q0)[:3, 3]
    L = cartesian_line(arm, p1=p0 + [0.05, -0.05, 0.05], q_start=q0, tf=1.0)
    assert L.branch == "numeric"
    assert L.path_error < 1e-6
    q, qd, _ = L.sample(np.array([0.0, 1.0]))
    np.testing.assert_allclose(hydroarm.fk(arm, q[1])[:3, 3], p0 + [0.05, -0.05, 0.05], atol=1e-9)


@pytest.mark.parametrize(
    "kwargs, needle",
    [
        (dict(p0=[0.5, 0, 0.2], p1=[1.5, 0, 0.2], tf=1.0), "leaves the workspace at t ="),
        (dict(p0=[0.3, 0, 0.3], p1=[-0.3, 0, 0.3], tf=1.0), "cannot stay on IK branch"),
        (dict(p0=P0, p1=P0, tf=1.0), "same point"),
        (dict(p0=P0, p1=P1, tf=0.0), "tf must be > 0"),
        (dict(p0=P0, p1=P1, tf=1.0, profile="sine"), "profile"),
        (dict(p0=P0, p1=[0.1, np.nan, 0.0], tf=1.0), "p1 must be finite"),
        (dict(p1=P1, tf=1.0), "give p0"),
        (dict(p0=P0, p1=P1, tf=1.0, samples=1), "samples"),
    ],
)
def test_bad_lines_give_clear_errors(kwargs, needle):
    with pytest.raises(TrajectoryError) as err:
        cartesian_line(SEED, **kwargs)
    assert needle in str(err.value)


def test_docs_worked_example_numbers(line):
    np.testing.assert_allclose(line.peak_joint_velocity, [1.0089, 0.4382, 0.5986], atol=5e-5)
    L = cartesian_line(SEED, P0, P1)
    assert L.duration == pytest.approx(1.0089, abs=5e-5)
    assert int(np.argmax(L.peak_joint_velocity / SEED.packed.qd_max)) == 0
