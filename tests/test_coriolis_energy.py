"""Rigid-body Coriolis matrix and energies: Pinocchio oracles, Christoffel and skew-symmetry
properties, finite differences, energy conservation, batches and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import hydroarm
from hydroarm.dynamics.coriolis import coriolis_matrix_rigid
from hydroarm.dynamics.energy import kinetic_energy, momentum, potential_energy
from hydroarm.dynamics.jacobian_mass import center_of_mass, mass_matrix_jacobian
from hydroarm.kinematics import jacobian, link_poses
from hydroarm.model import build_model
from hydroarm.model.random import random_model, random_model_dict
from hydroarm.validation import InputError

pin = pytest.importorskip("pinocchio")

ARMS = [
    ("seed", None),
    ("dh", dict(n=5, seed=1, convention="dh", prismatic=0.0)),
    ("mdh", dict(n=6, seed=2, convention="mdh", prismatic=0.3)),
    ("origin", dict(n=4, seed=3, convention="origin", prismatic=0.3)),
    ("mixed+payload+armature", dict(n=7, seed=4, prismatic=0.3, payload=True, armature=True)),
    ("prismatic-dh", dict(n=3, seed=5, convention="dh", prismatic=1.0)),
]
SETTINGS = settings(
    max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
SEED_Q = np.array([0.3, -0.7, 0.5])
SEED_QD = np.array([0.5, -1.0, 1.5])


@pytest.fixture(scope="module", params=ARMS, ids=[a[0] for a in ARMS])
def arm(request, tmp_path_factory):
    """(model, Pinocchio model, Pinocchio data) of the exported URDF; Pinocchio's world is
    hydroarm's base frame. URDF has no armature element: set it on the Pinocchio model."""
    name, kw = request.param
    model = hydroarm.load_model("seed") if kw is None else random_model(**kw)
    path = tmp_path_factory.mktemp("urdf") / f"{model.name}.urdf"
    hydroarm.export_urdf(model, path)
    pm = pin.buildModelFromUrdf(str(path))
    pm.armature[:] = model.packed.armature
    return model, pm, pm.createData()


def _state(data, n: int):
    q = np.array(data.draw(st.lists(st.floats(-np.pi, np.pi), min_size=n, max_size=n)))
    qd = np.array(data.draw(st.lists(st.floats(-3.0, 3.0), min_size=n, max_size=n)))
    return q, qd


def _scale(*arrays) -> float:
    return max(1.0, *(float(np.abs(a).max()) for a in arrays))


def _mdot(model, q, v, h=1e-4):
    """dM/dt along q̇ = v by the 4-point central difference (error O(h⁴) + O(ε/h) ≈ 1e-12)."""

    def M(s):
        return mass_matrix_jacobian(model, q + s * v)

    return (8.0 * (M(h) - M(-h)) - (M(2 * h) - M(-2 * h))) / (12.0 * h)


# --- Pinocchio ---------------------------------------------------------------------------


@SETTINGS
@given(data=st.data())
def test_coriolis_matrix_equals_pinocchio(arm, data):
    """Pinocchio's computeCoriolisMatrix is the Christoffel factorisation, and so is ours:
    the matrices agree entry by entry, not only C q̇."""
    model, pm, pd = arm
    q, qd = _state(data, model.dof)
    C = coriolis_matrix_rigid(model, q, qd)
    C_pin = pin.computeCoriolisMatrix(pm, pd, q, qd).copy()
    np.testing.assert_allclose(C, C_pin, rtol=0, atol=1e-10 * _scale(C_pin))
    bias = pin.nonLinearEffects(pm, pd, q, qd) - pin.computeGeneralizedGravity(pm, pd, q)
    np.testing.assert_allclose(C @ qd, bias, rtol=0, atol=1e-10 * _scale(bias))


@SETTINGS
@given(data=st.data())
def test_coriolis_times_qd_is_pinocchio_rnea_velocity_part(arm, data):
    model, pm, _ = arm
    pm0 = pin.Model(pm)
    pm0.gravity.linear[:] = 0.0
    q, qd = _state(data, model.dof)
    tau = pin.rnea(pm0, pm0.createData(), q, qd, np.zeros(model.dof))
    np.testing.assert_allclose(
        coriolis_matrix_rigid(model, q, qd) @ qd, tau, rtol=0, atol=1e-10 * _scale(tau)
    )


# --- structure -----------------------------------------------------------------------------


@SETTINGS
@given(data=st.data())
def test_mdot_minus_2c_is_skew(arm, data):
    """Ṁ = C + Cᵀ (equivalently Ṁ − 2C skew), Ṁ by finite differences of the Jacobian M."""
    model, _, _ = arm
    q, qd = _state(data, model.dof)
    C = coriolis_matrix_rigid(model, q, qd)
    K = _mdot(model, q, qd) - 2.0 * C
    tol = 1e-10 * _scale(mass_matrix_jacobian(model, q), C)
    np.testing.assert_allclose(K + K.T, 0.0, rtol=0, atol=tol)
    w = np.random.default_rng(0).normal(size=model.dof)
    assert abs(w @ K @ w) <= tol * (w @ w)


@SETTINGS
@given(data=st.data())
def test_coriolis_is_christoffel(arm, data):
    """C_jk = Σ_l Γ_jkl q̇_l with Γ_jkl = ½(∂_l M_jk + ∂_k M_jl − ∂_j M_kl) (FD of M), C is
    linear in q̇, and C(q, x) y = C(q, y) x (exact)."""
    model, _, _ = arm
    n = model.dof
    q, qd = _state(data, n)
    dM = np.array([_mdot(model, q, e) for e in np.eye(n)])  # dM[l] = ∂M/∂q_l
    gamma = 0.5 * (
        np.einsum("ljk->jkl", dM) + np.einsum("kjl->jkl", dM) - np.einsum("jkl->jkl", dM)
    )
    C = coriolis_matrix_rigid(model, q, qd)
    tol = 1e-9 * _scale(mass_matrix_jacobian(model, q))
    np.testing.assert_allclose(C, gamma @ qd, rtol=0, atol=tol * _scale(qd))
    x, y = _state(data, n)
    Cx, Cy = coriolis_matrix_rigid(model, q, x), coriolis_matrix_rigid(model, q, y)
    np.testing.assert_allclose(Cx @ y, Cy @ x, rtol=0, atol=1e-12 * _scale(Cx, Cy))
    np.testing.assert_allclose(
        coriolis_matrix_rigid(model, q, 2.0 * x - 0.5 * y), 2.0 * Cx - 0.5 * Cy, atol=1e-12
    )


def test_armature_does_not_enter_coriolis_but_enters_kinetic_energy():
    raw = random_model_dict(4, seed=9, armature=True)
    with_motor = build_model(raw)
    for lk in raw["links"]:
        del lk["joint"]["motor"]
    without = build_model(raw)
    a = with_motor.packed.armature
    assert np.all(a > 0)
    rng = np.random.default_rng(1)
    q, qd = rng.uniform(-2, 2, (2, 4))
    np.testing.assert_array_equal(
        coriolis_matrix_rigid(with_motor, q, qd), coriolis_matrix_rigid(without, q, qd)
    )
    dT = kinetic_energy(with_motor, q, qd) - kinetic_energy(without, q, qd)
    assert dT == pytest.approx(0.5 * a @ qd**2, rel=1e-12)
    np.testing.assert_array_equal(momentum(with_motor, q, qd), momentum(without, q, qd))


def test_coriolis_vanishes_at_rest_and_is_quadratic_in_speed(arm):
    model, _, _ = arm
    rng = np.random.default_rng(2)
    q, qd = rng.uniform(-2, 2, (2, model.dof))
    assert np.array_equal(
        coriolis_matrix_rigid(model, q, np.zeros(model.dof)), np.zeros((model.dof,) * 2)
    )
    c1 = coriolis_matrix_rigid(model, q, qd) @ qd
    c3 = coriolis_matrix_rigid(model, q, 3.0 * qd) @ (3.0 * qd)
    np.testing.assert_allclose(c3, 9.0 * c1, rtol=1e-12, atol=1e-14)


# --- energy and momentum ----------------------------------------------------------------


@SETTINGS
@given(data=st.data())
def test_kinetic_energy_is_half_qd_M_qd_and_matches_pinocchio(arm, data):
    model, pm, pd = arm
    q, qd = _state(data, model.dof)
    T = kinetic_energy(model, q, qd)
    assert isinstance(T, float)
    ref = 0.5 * qd @ mass_matrix_jacobian(model, q) @ qd
    assert pytest.approx(ref, rel=1e-12, abs=1e-14) == T
    assert pytest.approx(pin.computeKineticEnergy(pm, pd, q, qd), rel=1e-12, abs=1e-14) == T


@SETTINGS
@given(data=st.data())
def test_potential_energy_matches_pinocchio_and_its_gradient_is_gravity_torque(arm, data):
    """Pinocchio's computePotentialEnergy is −Σ m gᵀ c, the same sign and zero as ours; and
    ∂V/∂q is the generalized gravity g(q) of the equation of motion."""
    model, pm, pd = arm
    q, _ = _state(data, model.dof)
    V = potential_energy(model, q)
    assert pytest.approx(pin.computePotentialEnergy(pm, pd, q), rel=1e-12, abs=1e-12) == V
    h = 1e-5
    grad = np.array(
        [
            (potential_energy(model, q + h * e) - potential_energy(model, q - h * e)) / (2 * h)
            for e in np.eye(model.dof)
        ]
    )
    g = pin.computeGeneralizedGravity(pm, pd, q)
    np.testing.assert_allclose(grad, g, rtol=0, atol=1e-7 * _scale(g))


def test_potential_energy_conventions():
    arm = hydroarm.load_model("seed")
    c = hydroarm.com_positions(arm, SEED_Q)
    m = arm.packed.mass
    assert potential_energy(arm, SEED_Q) == pytest.approx(9.81 * m @ c[:, 2], rel=1e-14)
    g = np.array([1.0, -2.0, 3.0])
    assert potential_energy(arm, SEED_Q, gravity=g) == pytest.approx(-m @ c @ g, rel=1e-14)
    assert potential_energy(arm, SEED_Q, gravity=(0, 0, 0)) == 0.0
    # hanging straight down, every CoM is below the base origin: V < 0
    assert potential_energy(arm, [0.0, -np.pi / 2, 0.0]) < 0.0


@SETTINGS
@given(data=st.data())
def test_momentum_linear_is_mass_times_com_velocity_angular_matches_pinocchio(arm, data):
    model, pm, pd = arm
    q, qd = _state(data, model.dof)
    h = momentum(model, q, qd)
    assert h.shape == (6,)
    s = 1e-4
    com_dot = (
        8.0 * (center_of_mass(model, q + s * qd) - center_of_mass(model, q - s * qd))
        - (center_of_mass(model, q + 2 * s * qd) - center_of_mass(model, q - 2 * s * qd))
    ) / (12.0 * s)
    np.testing.assert_allclose(h[3:], model.total_mass * com_dot, rtol=0, atol=1e-9)
    # Pinocchio: centroidal momentum (linear first, angular about the CoM), shifted to the origin
    hg = pin.computeCentroidalMomentum(pm, pd, q, qd)
    c = pd.com[0]
    np.testing.assert_allclose(h[3:], hg.linear, rtol=0, atol=1e-12 * _scale(h))
    np.testing.assert_allclose(
        h[:3], hg.angular + np.cross(c, hg.linear), rtol=0, atol=1e-12 * _scale(h)
    )


def test_momentum_is_sum_of_link_momenta():
    """Σ c_i × m_i ċ_i + R_i I_c,i R_iᵀ ω_i, from the point Jacobians of the CoMs."""
    model = random_model(6, seed=7, prismatic=0.3, payload=True)
    P = model.packed
    rng = np.random.default_rng(3)
    q, qd = rng.uniform(-2, 2, (2, model.dof))
    T = link_poses(model, q)
    ref = np.zeros(6)
    for i in range(model.dof):
        R = T[i, :3, :3]
        c = R @ P.com[i] + T[i, :3, 3]
        w, v = np.split(jacobian(model, q, i, P.com[i]) @ qd, 2)
        ref[:3] += np.cross(c, P.mass[i] * v) + R @ P.inertia_com[i] @ R.T @ w
        ref[3:] += P.mass[i] * v
    np.testing.assert_allclose(momentum(model, q, qd), ref, rtol=0, atol=1e-13)


# --- free motion conserves energy ----------------------------------------------------------


def _free_motion_energy_drift(model, x0, dt, t_end, c_scale=1.0):
    """Relative kinetic-energy change of RK4 free motion q̈ = M⁻¹(−C q̇) (batch of states)."""
    n = model.dof

    def f(x):
        q, qd = x[:, :n], x[:, n:]
        Cqd = c_scale * (coriolis_matrix_rigid(model, q, qd) @ qd[..., None])
        return np.concatenate(
            [qd, np.linalg.solve(mass_matrix_jacobian(model, q), -Cqd)[..., 0]], 1
        )

    x = np.array(x0, dtype=float)
    E0 = kinetic_energy(model, x[:, :n], x[:, n:])
    for _ in range(round(t_end / dt)):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return (kinetic_energy(model, x[:, :n], x[:, n:]) - E0) / E0, x


def test_free_motion_conserves_kinetic_energy():
    """Seed arm, no gravity or friction, 1 s of RK4. dt = 1 ms (not 0.1 ms: that takes ~20 s
    here) already conserves T to ~1e-12 relative; the check is 1e-8. A C with the wrong
    q̇ᵀ C q̇ (0.9·C) drifts by orders of magnitude more."""
    arm = hydroarm.load_model("seed")
    x0 = [[0.3, -0.7, 0.5, 1.0, -1.5, 2.0], [0.0, 0.2, -1.0, 2.0, 1.0, -2.0]]
    drift, x = _free_motion_energy_drift(arm, x0, 1e-3, 1.0)
    assert np.all(np.abs(drift) < 1e-8), drift
    assert np.all(np.linalg.norm(x[:, :3] - np.array(x0)[:, :3], axis=1) > 0.5)  # it moved
    bad, _ = _free_motion_energy_drift(arm, x0, 1e-3, 0.1, c_scale=0.9)
    assert np.all(np.abs(bad) > 1e-4), bad


# --- batches and bad input ------------------------------------------------------------------


def test_batch_equals_single(arm):
    model, _, _ = arm
    rng = np.random.default_rng(4)
    Q, QD = rng.uniform(-2, 2, (2, 5, model.dof))
    C = coriolis_matrix_rigid(model, Q, QD)
    T, V, H = kinetic_energy(model, Q, QD), potential_energy(model, Q), momentum(model, Q, QD)
    assert C.shape == (5, model.dof, model.dof)
    assert T.shape == V.shape == (5,) and H.shape == (5, 6)
    for k in range(5):
        np.testing.assert_allclose(C[k], coriolis_matrix_rigid(model, Q[k], QD[k]), atol=1e-15)
        assert T[k] == pytest.approx(kinetic_energy(model, Q[k], QD[k]), rel=1e-15)
        assert V[k] == pytest.approx(potential_energy(model, Q[k]), rel=1e-15, abs=1e-15)
        np.testing.assert_allclose(H[k], momentum(model, Q[k], QD[k]), atol=1e-15)


@pytest.mark.parametrize(
    "q, qd, match",
    [
        ([0.0, 0.0], [0.0, 0.0, 0.0], "shape"),
        ([0.0, 0.0, 0.0], [[0.0, 0.0, 0.0]], "same shape"),
        ([[0.0] * 3] * 2, [[0.0] * 3] * 3, "same shape"),
        ([0.0, np.nan, 0.0], [0.0, 0.0, 0.0], r"q\[1\] is nan"),
        ([0.0, 0.0, 0.0], [0.0, 0.0, np.inf], r"qd\[2\] is inf"),
        ("abc", [0.0, 0.0, 0.0], "numbers"),
    ],
)
def test_bad_input_raises(q, qd, match):
    arm = hydroarm.load_model("seed")
    for f in (coriolis_matrix_rigid, kinetic_energy, momentum):
        with pytest.raises(InputError, match=match):
            f(arm, q, qd)


def test_bad_gravity_and_configuration_raise():
    arm = hydroarm.load_model("seed")
    for g in [(0.0, -9.81), (0.0, 0.0, np.nan), "down"]:
        with pytest.raises(InputError, match="gravity"):
            potential_energy(arm, SEED_Q, gravity=g)
    with pytest.raises(InputError, match="shape"):
        potential_energy(arm, [0.0, 0.0])


# --- docs ----------------------------------------------------------------------------------


def test_docs_worked_example():
    """The numbers in docs/dynamics-coriolis-energy.md."""
    arm = hydroarm.load_model("seed")
    C = coriolis_matrix_rigid(arm, SEED_Q, SEED_QD)
    doc_C = [
        [-0.2127927, 0.1293790, 0.0153218],
        [-0.1293790, -0.0805435, -0.0268478],
        [-0.0153218, -0.0536957, 0.0],
    ]
    np.testing.assert_allclose(C, doc_C, rtol=0, atol=5e-8)
    np.testing.assert_allclose(C @ SEED_QD, [-0.2127927, -0.0244178, 0.0460348], atol=5e-8)
    assert abs(kinetic_energy(arm, SEED_Q, SEED_QD) - 0.1732355) < 5e-8
    assert abs(potential_energy(arm, SEED_Q) - (-2.2396984)) < 5e-8
    np.testing.assert_allclose(
        momentum(arm, SEED_Q, SEED_QD),
        [-0.0052458, 0.2892757, 0.2131145, -0.6841579, 0.3002651, -0.5664455],
        atol=5e-8,
    )
    # C_33 = Σ_l ½ ∂M_33/∂q_l q̇_l = 0: M_33 (link 3 about its own axis) is constant
    assert abs(C[2, 2]) < 1e-15
