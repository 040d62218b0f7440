"""Forward kinematics and Jacobians: the paper's eq. (1), batches, finite differences,
Pinocchio as an oracle."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import hydroarm
from hydroarm.kinematics import com_positions, fk, joint_frames, link_poses
from hydroarm.kinematics.jacobian import jacobian, jacobian_dot_qd
from hydroarm.kinematics.symbolic import link_transforms_symbolic
from hydroarm.model.random import random_model
from hydroarm.validation import InputError

SEED = hydroarm.load_model("seed")


def paper_eq1(q1, q2, q3, L0, L1, L2):
    """The paper's eq. (1), entries a11..a34 as printed (its joint index starts at 0)."""
    c0, s0 = sp.cos(q1), sp.sin(q1)
    c1, s1 = sp.cos(q2), sp.sin(q2)
    c2, s2 = sp.cos(q3), sp.sin(q3)
    return sp.Matrix(
        [
            [
                -s0,
                -c0 * c1 * s2 - c0 * s1 * c2,
                c0 * c1 * c2 - c0 * s1 * s2,
                c0 * c1 * c2 * L2 - c0 * s1 * s2 * L2 + c0 * c1 * L1,
            ],
            [
                c0,
                -s0 * s2 * c1 - s0 * s1 * c2,
                s0 * c1 * c2 - s0 * s1 * s2,
                s0 * c1 * c2 * L2 - s0 * s1 * s2 * L2 + s0 * c1 * L1,
            ],
            [0, -s1 * s2 + c1 * c2, s1 * c2 + c1 * s2, s1 * c2 * L2 + c1 * s2 * L2 + s1 * L1 + L0],
            [0, 0, 0, 1],
        ]
    )


def test_seed_arm_reproduces_eq1_symbolically():
    """Every entry a11..a34: the seed model's joints with symbolic lengths, and its tool."""
    L0, L1, L2 = sp.symbols("L0 L1 L2", positive=True)
    q, _, T_tool = link_transforms_symbolic(SEED, params=[{"d": L0}, {"a": L1}, {"a": L2}])
    ref = paper_eq1(*q, L0, L1, L2)
    for r in range(3):
        for c in range(4):
            assert sp.simplify(T_tool[r, c] - ref[r, c]) == 0, f"a{r + 1}{c + 1}"


def test_seed_arm_numbers_are_the_papers_L0_L1_L2():
    """With the model's own numbers, exactly L0 = 0.10, L1 = 0.40, L2 = 0.35."""
    q, _, T_tool = link_transforms_symbolic(SEED)
    ref = paper_eq1(*q, sp.Rational(1, 10), sp.Rational(2, 5), sp.Rational(7, 20))
    assert sp.simplify(T_tool - ref) == sp.zeros(4, 4)


def test_numeric_fk_matches_eq1():
    L = (0.10, 0.40, 0.35)
    q1, q2, q3 = sp.symbols("q1:4")
    f = sp.lambdify((q1, q2, q3), paper_eq1(q1, q2, q3, *L), "numpy")
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, (20, 3)):
        np.testing.assert_allclose(fk(SEED, q), np.array(f(*q), dtype=float), atol=2e-16)


def test_seed_zero_pose_by_hand():
    # q = 0: the arm stretches along x at height L0, the tool z-axis along the last link
    T = fk(SEED, [0.0, 0.0, 0.0])
    np.testing.assert_allclose(T[:3, 3], [0.75, 0.0, 0.10], atol=1e-15)
    np.testing.assert_allclose(T[:3, 2], [1.0, 0.0, 0.0], atol=1e-15)
    # the start pose of the paper's trajectory hangs the arm straight down
    T = fk(SEED, [0.0, -np.pi / 2, 0.0])
    np.testing.assert_allclose(T[:3, 3], [0.0, 0.0, 0.10 - 0.75], atol=1e-15)


ARMS = [SEED] + [random_model(n, seed, prismatic=0.3) for n, seed in ((2, 0), (5, 1), (7, 2))]


@pytest.mark.parametrize("model", ARMS, ids=lambda m: m.name)
def test_batch_equals_single(model):
    rng = np.random.default_rng(0)
    Q = rng.uniform(-2, 2, (5, model.dof))
    for fn in (fk, link_poses, joint_frames, com_positions):
        batch = fn(model, Q)
        assert batch.shape[0] == 5
        for k in range(5):
            np.testing.assert_array_equal(batch[k], fn(model, Q[k]))
    assert link_poses(model, Q).shape == (5, model.dof, 4, 4)
    assert com_positions(model, Q[0]).shape == (model.dof, 3)


@pytest.mark.parametrize("model", ARMS, ids=lambda m: m.name)
def test_tool_and_com_follow_link_frames(model):
    q = np.random.default_rng(1).uniform(-2, 2, model.dof)
    T = link_poses(model, q)
    np.testing.assert_allclose(fk(model, q), T[-1] @ model.tool, atol=1e-15)
    for i in range(model.dof):
        c = T[i, :3, :3] @ model.packed.com[i] + T[i, :3, 3]
        np.testing.assert_allclose(com_positions(model, q)[i], c, atol=1e-15)
        # the joint frame and the link frame differ by the constant B_i
        np.testing.assert_allclose(joint_frames(model, q)[i] @ model.packed.B[i], T[i], atol=1e-15)


def _angular_velocity(R0, R1, h):
    W = (R1 - R0) @ R0.T / h
    return 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])


@settings(max_examples=40, deadline=None)
@given(
    arm=st.sampled_from(ARMS),
    data=st.data(),
)
def test_jacobian_matches_finite_differences(arm, data):
    n = arm.dof
    q = np.array(data.draw(st.lists(st.floats(-3, 3), min_size=n, max_size=n)))
    qd = np.array(data.draw(st.lists(st.floats(-1, 1), min_size=n, max_size=n)))
    link = data.draw(st.integers(0, n - 1))
    point = np.array(data.draw(st.lists(st.floats(-0.5, 0.5), min_size=3, max_size=3)))
    h = 1e-6

    def pose(qq):
        return link_poses(arm, qq)[link]

    T1, Tm = pose(q + h * qd), pose(q - h * qd)
    v_fd = (T1[:3, :3] @ point + T1[:3, 3] - (Tm[:3, :3] @ point + Tm[:3, 3])) / (2 * h)
    w_fd = _angular_velocity(Tm[:3, :3], T1[:3, :3], 2 * h)
    J = jacobian(arm, q, link, point)
    assert J.shape == (6, n)
    np.testing.assert_allclose(J[3:] @ qd, v_fd, atol=1e-8)
    np.testing.assert_allclose(J[:3] @ qd, w_fd, atol=1e-8)
    assert np.all(J[:, link + 1 :] == 0.0)


@pytest.mark.parametrize("model", ARMS, ids=lambda m: m.name)
def test_jacobian_dot_qd_matches_finite_differences(model):
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd = rng.uniform(-2, 2, model.dof), rng.uniform(-1, 1, model.dof)
        link = int(rng.integers(model.dof))
        point = rng.uniform(-0.3, 0.3, 3)
        h = 1e-6
        fd = jacobian(model, q + h * qd, link, point) - jacobian(model, q - h * qd, link, point)
        fd = fd / (2 * h) @ qd
        np.testing.assert_allclose(jacobian_dot_qd(model, q, qd, link, point), fd, atol=1e-8)


def test_jacobian_and_acceleration_against_pinocchio(tmp_path):
    import pinocchio as pin

    model = random_model(6, seed=4, prismatic=0.3)
    path = tmp_path / "arm.urdf"
    hydroarm.export_urdf(model, path)
    pm = pin.buildModelFromUrdf(str(path))
    pd = pm.createData()
    fid = pm.getFrameId("tool")
    rng = np.random.default_rng(2)
    ref = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for _ in range(4):
        q, qd = rng.uniform(-2, 2, 6), rng.uniform(-1, 1, 6)
        pin.forwardKinematics(pm, pd, q, qd, np.zeros(6))
        pin.updateFramePlacements(pm, pd)
        J_pin = pin.computeFrameJacobian(pm, pd, q, fid, ref)  # rows [v; ω]
        T_tool = model.tool
        J = jacobian(model, q, -1, T_tool[:3, 3])
        np.testing.assert_allclose(J[:3], J_pin[3:], atol=1e-12)
        np.testing.assert_allclose(J[3:], J_pin[:3], atol=1e-12)
        a = pin.getFrameClassicalAcceleration(pm, pd, fid, ref)
        bias = jacobian_dot_qd(model, q, qd, -1, T_tool[:3, 3])
        np.testing.assert_allclose(bias[:3], a.angular, atol=1e-12)
        np.testing.assert_allclose(bias[3:], a.linear, atol=1e-12)


def test_jacobian_by_link_name_and_batch():
    q = np.array([[0.1, 0.2, 0.3], [0.4, -0.5, 0.6]])
    Jb = jacobian(SEED, q, "forearm", (0.1, 0, 0))
    assert Jb.shape == (2, 6, 3)
    np.testing.assert_array_equal(Jb[1], jacobian(SEED, q[1], 2, (0.1, 0, 0)))


@pytest.mark.parametrize(
    "call, needle",
    [
        (lambda: fk(SEED, [0.0, 0.0]), "shape (3,) or (N, 3)"),
        (lambda: fk(SEED, [0.0, np.nan, 0.0]), "q[1]"),
        (lambda: link_poses(SEED, [[0, 0, 0], [0, np.inf, 0]]), "q[1, 1]"),
        (lambda: fk(SEED, "abc"), "numbers"),
        (lambda: jacobian(SEED, [0, 0, 0], "elbow"), "no link named 'elbow'"),
        (lambda: jacobian(SEED, [0, 0, 0], 5), "out of range"),
        (lambda: jacobian(SEED, [0, 0, 0], 0, (1, 2)), "point"),
        (lambda: jacobian_dot_qd(SEED, [0, 0, 0], [0, 0]), "qd"),
    ],
)
def test_bad_input_gives_clear_error(call, needle):
    with pytest.raises(InputError) as err:
        call()
    assert needle in str(err.value)
