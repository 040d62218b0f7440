"""hydroarm.joints: the joint models, against Pinocchio's (free-flyer integration and
difference), against the compiled kernels' joint transform, and against their own definitions
(S is the derivative of J along integrate)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hydroarm import joints
from hydroarm.errors import InputError
from hydroarm.joints import FIXED, FREE, NQ, NV, PRISMATIC, REVOLUTE

finite = st.floats(-3.0, 3.0, allow_nan=False)


def _free_q(rng) -> np.ndarray:
    quat = rng.normal(size=4)
    return np.concatenate([rng.uniform(-2, 2, 3), quat / np.linalg.norm(quat)])


def _to_pin_q(q: np.ndarray) -> np.ndarray:
    """[x, y, z, qw, qx, qy, qz] → Pinocchio's [x, y, z, qx, qy, qz, qw]."""
    return np.concatenate([q[:3], q[4:7], q[3:4]])


def _from_pin_q(q: np.ndarray) -> np.ndarray:
    return np.concatenate([q[:3], q[6:7], q[3:6]])


def _free_flyer() -> pin.Model:
    model = pin.Model()
    model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root")
    return model


def test_sizes_and_subspaces():
    assert [(NQ[t], NV[t]) for t in (REVOLUTE, PRISMATIC, FIXED, FREE)] == [
        (1, 1), (1, 1), (0, 0), (7, 6),
    ]  # fmt: skip
    for t in (REVOLUTE, PRISMATIC, FIXED, FREE):
        assert joints.motion_subspace(t).shape == (6, NV[t])
    np.testing.assert_array_equal(joints.motion_subspace(REVOLUTE)[:, 0], [0, 0, 1, 0, 0, 0])
    np.testing.assert_array_equal(joints.motion_subspace(PRISMATIC)[:, 0], [0, 0, 0, 0, 0, 1])
    np.testing.assert_array_equal(joints.motion_subspace(FREE), np.eye(6))
    np.testing.assert_array_equal(joints.joint_motion(FIXED, []), np.eye(4))
    with pytest.raises(InputError, match="joint type code 7"):
        joints.motion_subspace(7)


def test_free_integrate_and_difference_match_pinocchio():
    """q ⊕ v and q1 ⊖ q0 of a free joint equal Pinocchio's free-flyer ones (its q is
    [x, y, z, qx, qy, qz, qw] and its v [v; ω]; ours [x, y, z, qw, qx, qy, qz] and [ω; v])."""
    model = _free_flyer()
    rng = np.random.default_rng(4)
    for _ in range(50):
        q, v = _free_q(rng), rng.uniform(-2, 2, 6)
        ours = joints.integrate(FREE, q, v)
        theirs = _from_pin_q(pin.integrate(model, _to_pin_q(q), np.concatenate([v[3:], v[:3]])))
        if ours[3:] @ theirs[3:] < 0:
            theirs[3:] *= -1.0  # the same rotation
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)
        q1 = _free_q(rng)
        d = pin.difference(model, _to_pin_q(q), _to_pin_q(q1))
        np.testing.assert_allclose(
            joints.difference(FREE, q, q1), np.concatenate([d[3:], d[:3]]), rtol=0, atol=1e-10
        )


@settings(max_examples=60, deadline=None)
@given(st.lists(finite, min_size=6, max_size=6), st.integers(0, 2**31 - 1))
def test_difference_inverts_integrate(v, seed):
    q = _free_q(np.random.default_rng(seed))
    v = np.asarray(v)
    q1 = joints.integrate(FREE, q, v)
    assert abs(np.linalg.norm(q1[3:]) - 1.0) < 1e-14  # the quaternion stays unit
    if np.linalg.norm(v[:3]) < np.pi - 1e-3:  # beyond π the shorter way is another twist
        np.testing.assert_allclose(joints.difference(FREE, q, q1), v, rtol=0, atol=1e-9)
    for t in (REVOLUTE, PRISMATIC):
        assert joints.difference(t, [0.3], joints.integrate(t, [0.3], [v[0]]))[0] == pytest.approx(
            v[0], abs=1e-15
        )


@pytest.mark.parametrize("jtype", [REVOLUTE, PRISMATIC, FREE])
def test_motion_subspace_is_the_derivative_of_the_joint_motion(jtype):
    """J(q ⊕ ε v) = J(q) (I + ε (S v)^ + O(ε²)): the child's twist in its own frame is S v."""
    rng = np.random.default_rng(jtype)
    q = _free_q(rng) if jtype == FREE else rng.uniform(-2, 2, 1)
    v = rng.uniform(-1, 1, NV[jtype])
    eps = 1e-6
    J0 = joints.joint_motion(jtype, q)
    dJ = (
        joints.joint_motion(jtype, joints.integrate(jtype, q, eps * v))
        - joints.joint_motion(jtype, joints.integrate(jtype, q, -eps * v))
    ) / (2 * eps)
    twist = np.linalg.solve(J0, dJ)  # the body-frame twist, as a 4×4 [ω^ v; 0 0]
    w = np.array([twist[2, 1], twist[0, 2], twist[1, 0]])
    np.testing.assert_allclose(
        np.concatenate([w, twist[:3, 3]]), joints.motion_subspace(jtype) @ v, atol=1e-8
    )


def test_one_dof_motions_equal_the_compiled_joint_transform():
    """The compiled twin (dynamics/kinematics_nb.py joint_transform, with RA = RB = I,
    pA = pB = 0) gives the same J(q)."""
    from hydroarm.dynamics.kinematics_nb import joint_transform

    eye, zero = np.eye(3), np.zeros(3)
    for jtype in (REVOLUTE, PRISMATIC):
        for qi in (-2.1, 0.0, 0.7):
            R, p = np.empty((3, 3)), np.empty(3)
            joint_transform(float(jtype), eye, zero, eye, zero, qi, R, p)
            J = joints.joint_motion(jtype, [qi])
            np.testing.assert_allclose(R, J[:3, :3], rtol=0, atol=1e-15)
            np.testing.assert_allclose(p, J[:3, 3], rtol=0, atol=1e-15)
