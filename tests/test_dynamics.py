"""Rigid-body dynamics: compiled RNEA, CRBA and ABA against Pinocchio, with a fixed and a moving
(free-flyer) base; joint and base reaction wrenches; property tests."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hydroarm
from hydroarm import (
    ConstantAcceleration,
    ConstantVelocity,
    FixedBase,
    forward_dynamics,
    gravity_torque,
    inverse_dynamics,
    inverse_dynamics_details,
    mass_matrix,
)
from hydroarm.dynamics.jacobian_mass import mass_matrix_jacobian
from hydroarm.model.random import random_model
from hydroarm.spatial import rot_axis, transform
from hydroarm.validation import InputError

SEED = hydroarm.load_model("seed")
ARMS = [SEED] + [
    random_model(5, 1, convention="dh", prismatic=0.0),
    random_model(6, 2, convention="mdh", prismatic=0.4),
    random_model(4, 3, convention="origin", prismatic=0.5, payload=True),
    random_model(7, 4, convention="mixed", prismatic=0.3, payload=True),
]
IDS = ["seed", "dh5", "mdh6-prismatic", "origin4-payload", "mixed7"]


@pytest.fixture(scope="module")
def pin_models(tmp_path_factory):
    import pinocchio as pin

    out = {}
    d = tmp_path_factory.mktemp("urdf")
    for arm in ARMS:
        path = d / f"{arm.name}.urdf"
        hydroarm.export_urdf(arm, path)
        fixed = pin.buildModelFromUrdf(str(path))
        free = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
        out[arm.name] = (fixed, fixed.createData(), free, free.createData())
    return out


def _state(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)


def _tol(ref):
    return 1e-9 * max(1.0, float(np.max(np.abs(ref))))


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_rnea_crba_aba_match_pinocchio(arm, pin_models):
    import pinocchio as pin

    pm, pd, _, _ = pin_models[arm.name]
    for k in range(4):
        q, qd, qdd = _state(arm.dof, k)
        tau_ref = pin.rnea(pm, pd, q, qd, qdd)
        tau = inverse_dynamics(arm, q, qd, qdd, friction=False)
        np.testing.assert_allclose(tau, tau_ref, rtol=0, atol=_tol(tau_ref))
        M_ref = pin.crba(pm, pd, q)
        M_ref = np.triu(M_ref) + np.triu(M_ref, 1).T
        np.testing.assert_allclose(mass_matrix(arm, q), M_ref, rtol=0, atol=_tol(M_ref))
        tau_in = np.random.default_rng(k + 10).uniform(-5, 5, arm.dof)
        a_ref = pin.aba(pm, pd, q, qd, tau_in)
        a = forward_dynamics(arm, q, qd, tau_in, friction=False)
        np.testing.assert_allclose(a, a_ref, rtol=0, atol=_tol(a_ref))
        G_ref = pin.computeGeneralizedGravity(pm, pd, q)
        np.testing.assert_allclose(gravity_torque(arm, q), G_ref, rtol=0, atol=_tol(G_ref))


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_joint_reaction_wrenches_match_pinocchio(arm, pin_models):
    """Pinocchio's data.f[i] is the wrench across joint i in the joint frame (linear first);
    hydroarm's is in the link frame, which sits at B_i in the joint frame."""
    import pinocchio as pin

    pm, pd, _, _ = pin_models[arm.name]
    q, qd, qdd = _state(arm.dof, 5)
    pin.rnea(pm, pd, q, qd, qdd)
    det = inverse_dynamics_details(arm, q, qd, qdd, friction=False)
    for i in range(arm.dof):
        B = arm.packed.B[i]
        R, p = B[:3, :3], B[:3, 3]
        f = R @ det.joint_wrench[i, 3:]
        n = R @ det.joint_wrench[i, :3] + np.cross(p, f)
        ref = pd.f[i + 1]
        np.testing.assert_allclose(f, ref.linear, rtol=0, atol=_tol(ref.linear))
        np.testing.assert_allclose(n, ref.angular, rtol=0, atol=_tol(ref.angular))


def _quat_xyzw(R):
    import pinocchio as pin

    return pin.Quaternion(R).coeffs()  # x, y, z, w


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_moving_base_matches_pinocchio_free_flyer(arm, pin_models):
    """A prescribed base motion (pose, spatial velocity and acceleration) against Pinocchio with
    a free-flyer root: the joint torques, and the free-flyer wrench = minus the base wrench."""
    import pinocchio as pin

    _, _, pm, pd = pin_models[arm.name]
    start = transform(rot_axis([0.3, -0.5, 0.8], 0.7), [0.4, -0.2, 1.0])
    motion = ConstantAcceleration(
        linear_acceleration=[0.3, 0.05, -0.2],
        angular_acceleration=[0.1, 0.2, -0.4],
        linear_velocity=[0.5, -0.1, 0.2],
        angular_velocity=[0.25, 0.5, -1.0],
        start=start,
    )
    for k, t in enumerate((0.0, 0.7, 2.3)):
        q, qd, qdd = _state(arm.dof, 20 + k)
        bs = motion.state(t)
        qf = np.concatenate([bs.pose[:3, 3], _quat_xyzw(bs.pose[:3, :3]), q])
        vf = np.concatenate([bs.velocity[3:], bs.velocity[:3], qd])
        af = np.concatenate([bs.acceleration[3:], bs.acceleration[:3], qdd])
        ref = pin.rnea(pm, pd, qf, vf, af)
        det = inverse_dynamics_details(arm, q, qd, qdd, base=motion, t=t, friction=False)
        np.testing.assert_allclose(det.tau, ref[6:], rtol=0, atol=_tol(ref))
        np.testing.assert_allclose(
            inverse_dynamics(arm, q, qd, qdd, base=motion, t=t, friction=False),
            ref[6:],
            rtol=0,
            atol=_tol(ref),
        )
        np.testing.assert_allclose(det.base_wrench[3:], -ref[:3], rtol=0, atol=_tol(ref))
        np.testing.assert_allclose(det.base_wrench[:3], -ref[3:6], rtol=0, atol=_tol(ref))
        tau_in = np.random.default_rng(k).uniform(-3, 3, arm.dof)
        # forward dynamics with the base motion prescribed: compare with Pinocchio's RNEA
        a = forward_dynamics(arm, q, qd, tau_in, base=motion, t=t, friction=False)
        back = inverse_dynamics(arm, q, qd, a, base=motion, t=t, friction=False)
        np.testing.assert_allclose(back, tau_in, rtol=0, atol=1e-9)


def test_constant_velocity_base_changes_only_the_coriolis_terms():
    """A base in uniform translation is an inertial frame: torques equal the fixed base's."""
    q, qd, qdd = _state(3, 3)
    fixed = inverse_dynamics(SEED, q, qd, qdd)
    moving = inverse_dynamics(SEED, q, qd, qdd, base=ConstantVelocity([1.0, -2.0, 0.5]), t=3.0)
    np.testing.assert_allclose(moving, fixed, rtol=0, atol=1e-12)
    # a tilted fixed base changes gravity's direction, not its size
    tilted = FixedBase(transform(rot_axis([1, 0, 0], np.pi)))
    assert np.abs(gravity_torque(SEED, q, base=tilted) + gravity_torque(SEED, q)).max() < 1e-12


@settings(max_examples=30, deadline=None)
@given(arm=st.sampled_from(ARMS), seed=st.integers(0, 10_000))
def test_properties(arm, seed):
    q, qd, qdd = _state(arm.dof, seed)
    M = mass_matrix(arm, q)
    np.testing.assert_allclose(M, M.T, atol=1e-14)
    assert np.linalg.eigvalsh(M).min() > 0
    np.testing.assert_allclose(M, mass_matrix_jacobian(arm, q), atol=1e-12 * np.abs(M).max())
    tau = inverse_dynamics(arm, q, qd, qdd)  # friction on
    np.testing.assert_allclose(forward_dynamics(arm, q, qd, tau), qdd, atol=1e-9)
    # M q̈ + h = τ with h = τ(q̈ = 0)
    h = inverse_dynamics(arm, q, qd, np.zeros(arm.dof))
    np.testing.assert_allclose(M @ qdd + h, tau, atol=1e-9 * max(1, np.abs(tau).max()))


def test_friction_and_armature_from_the_model():
    arm = random_model(4, 9, armature=True)
    q, qd, qdd = _state(4, 1)
    P = arm.packed
    diff = inverse_dynamics(arm, q, qd, qdd) - inverse_dynamics(arm, q, qd, qdd, friction=False)
    np.testing.assert_allclose(
        diff, P.viscous * qd + P.coulomb * np.tanh(qd / P.epsilon), atol=1e-12
    )
    M = mass_matrix(arm, q)
    np.testing.assert_allclose(M, mass_matrix_jacobian(arm, q), atol=1e-12)
    assert np.all(P.armature > 0)


def test_energy_is_conserved_in_free_motion():
    """Gravity on, friction off: T + V constant under RK4 with the compiled ABA."""
    from hydroarm.kinematics import com_positions

    arm = SEED
    q, qd = np.array([0.2, -1.0, 0.8]), np.array([1.0, 0.5, -1.5])

    def energy(q, qd):
        T = 0.5 * qd @ mass_matrix(arm, q) @ qd
        V = -np.sum(arm.packed.mass * (com_positions(arm, q) @ np.array([0, 0, -9.81])))
        return T + V

    def f(x):
        return np.concatenate(
            [x[3:], forward_dynamics(arm, x[:3], x[3:], np.zeros(3), friction=False)]
        )

    x = np.concatenate([q, qd])
    E0 = energy(q, qd)
    dt = 1e-3
    for _ in range(1000):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert abs(energy(x[:3], x[3:]) - E0) < 1e-8 * max(1.0, abs(E0))


@pytest.mark.parametrize("arm", ARMS[:3], ids=IDS[:3])
def test_base_reaction_balances_the_arms_momentum_change(arm):
    """Newton-Euler for the whole arm about the (instantaneous) vehicle origin, in the world."""
    motion = ConstantAcceleration([0.3, 0.05, 0.0], [0.0, 0.0, 0.2], [0.1, 0, 0], [0, 0, 0.4])
    q, qd, qdd = _state(arm.dof, 7)
    t = 1.3
    d = inverse_dynamics_details(arm, q, qd, qdd, base=motion, t=t, friction=False)
    pose = motion.state(t).pose
    g = np.array([0.0, 0.0, -9.81])
    m = arm.packed.mass
    force = np.sum(m[:, None] * (d.com_acceleration - g), axis=0)
    np.testing.assert_allclose(d.base_wrench_world[3:], -force, atol=1e-10)
    from hydroarm.kinematics import link_poses

    Rw = pose[:3, :3] @ link_poses(arm, q)[:, :3, :3]
    moment = np.zeros(3)
    for i in range(arm.dof):
        r = d.com_position[i] - pose[:3, 3]
        Iw = Rw[i] @ arm.packed.inertia_com[i] @ Rw[i].T
        w = Rw[i] @ d.link_velocity[i, :3]
        alpha = Rw[i] @ d.link_acceleration[i, :3]
        moment += np.cross(r, m[i] * (d.com_acceleration[i] - g)) + Iw @ alpha
        moment += np.cross(w, Iw @ w)
    np.testing.assert_allclose(d.base_wrench_world[:3], -moment, atol=1e-10)


def test_com_kinematics_against_finite_differences():
    motion = ConstantAcceleration([0.3, 0.05, 0.0], linear_velocity=[0.2, 0, 0])
    q0, qd0, qdd = _state(3, 8)

    def com_at(t):
        q = q0 + qd0 * t + 0.5 * qdd * t * t
        qd = qd0 + qdd * t
        return inverse_dynamics_details(SEED, q, qd, qdd, base=motion, t=t)

    h = 1e-4
    d0, dp, dm = com_at(0.5), com_at(0.5 + h), com_at(0.5 - h)
    np.testing.assert_allclose(
        d0.com_velocity, (dp.com_position - dm.com_position) / (2 * h), atol=1e-7
    )
    np.testing.assert_allclose(
        d0.com_acceleration, (dp.com_velocity - dm.com_velocity) / (2 * h), atol=1e-6
    )


def test_batch_equals_single_and_time_per_sample():
    motion = ConstantAcceleration([0.3, 0.05, 0.0])
    Q = np.random.default_rng(0).uniform(-1, 1, (6, 3, 3))
    q, qd, qdd = Q[:, 0], Q[:, 1], Q[:, 2]
    t = np.linspace(0, 2, 6)
    tau = inverse_dynamics(SEED, q, qd, qdd, base=motion, t=t)
    M = mass_matrix(SEED, q)
    a = forward_dynamics(SEED, q, qd, tau, base=motion, t=t)
    det = inverse_dynamics_details(SEED, q, qd, qdd, base=motion, t=t)
    for k in range(6):
        np.testing.assert_array_equal(
            tau[k], inverse_dynamics(SEED, q[k], qd[k], qdd[k], base=motion, t=t[k])
        )
        np.testing.assert_array_equal(M[k], mass_matrix(SEED, q[k]))
        np.testing.assert_allclose(a[k], qdd[k], atol=1e-10)
        np.testing.assert_allclose(det.tau[k], tau[k], atol=1e-14)
    assert det.com_position.shape == (6, 3, 3)


@pytest.mark.parametrize(
    "call, needle",
    [
        (lambda: inverse_dynamics(SEED, [0, 0], [0, 0, 0], [0, 0, 0]), "shape (3,) or (N, 3)"),
        (lambda: inverse_dynamics(SEED, [0, 0, 0], [0, np.nan, 0], [0, 0, 0]), "qd[1]"),
        (lambda: forward_dynamics(SEED, [0, 0, 0], [0, 0, 0], [np.inf, 0, 0]), "tau[0]"),
        (
            lambda: inverse_dynamics(SEED, np.zeros((4, 3)), np.zeros((5, 3)), np.zeros((4, 3))),
            "equal size",
        ),
        (
            lambda: inverse_dynamics(SEED, np.zeros((4, 3)), np.zeros((4, 3)), np.zeros(3)),
            "equal size",
        ),
        (lambda: inverse_dynamics(SEED, [0, 0, 0], [0, 0, 0], [0, 0, 0], method="kane"), "method"),
        (lambda: inverse_dynamics(SEED, [0, 0, 0], [0, 0, 0], [0, 0, 0], fext=np.ones(3)), "fext"),
        (
            lambda: inverse_dynamics(
                SEED, np.zeros((2, 3)), np.zeros((2, 3)), np.zeros((2, 3)), t=[0.0, 1.0, 2.0]
            ),
            "t must",
        ),
        (lambda: mass_matrix(SEED, "q"), "numbers"),
    ],
)
def test_bad_input(call, needle):
    with pytest.raises(InputError) as err:
        call()
    assert needle in str(err.value)


def test_external_wrench_on_the_last_link():
    """A force on the tool point needs τ = -Jᵀ f more (J of the tool point)."""
    q, qd, qdd = _state(3, 2)
    f_world = np.array([1.0, -2.0, 3.0])
    from hydroarm.kinematics import jacobian, link_poses

    R = link_poses(SEED, q)[2, :3, :3]
    fext = np.zeros((3, 6))
    fext[2, 3:] = R.T @ f_world  # at the link origin = the tool point
    d = inverse_dynamics(SEED, q, qd, qdd, fext=fext) - inverse_dynamics(SEED, q, qd, qdd)
    J = jacobian(SEED, q, 2, (0, 0, 0))
    np.testing.assert_allclose(d, -J[3:].T @ f_world, atol=1e-12)


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_lagrange_method_agrees_with_rnea(arm):
    for k in range(3):
        q, qd, qdd = _state(arm.dof, 40 + k)
        a = inverse_dynamics(arm, q, qd, qdd, method="lagrange")
        b = inverse_dynamics(arm, q, qd, qdd, method="rnea")
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-10 * max(1.0, np.abs(b).max()))
    with pytest.raises(InputError, match="fixed base"):
        inverse_dynamics(arm, q, qd, qdd, method="lagrange", base=ConstantVelocity([1, 0, 0]))


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_public_coriolis_matrix_reproduces_rnea_velocity_terms(arm):
    q, qd, _ = _state(arm.dof, 50)
    C = hydroarm.coriolis_matrix(arm, q, qd)
    h = inverse_dynamics(arm, q, qd, np.zeros(arm.dof), friction=False) - gravity_torque(arm, q)
    np.testing.assert_allclose(C @ qd, h, rtol=0, atol=1e-10 * max(1.0, np.abs(h).max()))
