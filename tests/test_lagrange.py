"""The paper's Lagrange/trace dynamics (eq. 6-26, corrected): hand values, Jacobian mass matrix,
Pinocchio's RNEA, energy identities, the errata, batches, bad input and the docs' numbers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import hydroarm
from hydroarm.dynamics.jacobian_mass import mass_matrix_jacobian
from hydroarm.dynamics.lagrange import (
    Q_PRISMATIC,
    Q_REVOLUTE,
    LagrangeTerms,
    _coriolis_printed,
    _mass_matrix_printed_u,
    inverse_dynamics_lagrange,
    lagrange_terms,
    pseudo_inertia,
)
from hydroarm.joints import joint_motions
from hydroarm.kinematics import com_positions, joint_frames, link_poses
from hydroarm.kinematics.jacobian import point_jacobians
from hydroarm.model.random import random_model
from hydroarm.model.urdf_export import urdf_string
from hydroarm.validation import InputError

ARMS = {
    "seed": None,
    "dh": dict(n=5, seed=1, convention="dh", prismatic=0.0),
    "mdh-prismatic": dict(n=6, seed=2, convention="mdh", prismatic=0.3),
    "origin-prismatic": dict(n=4, seed=3, convention="origin", prismatic=0.5),
    "mixed-payload": dict(n=7, seed=4, convention="mixed", prismatic=0.3, payload=True),
    "prismatic-dh": dict(n=3, seed=5, convention="dh", prismatic=1.0),
    "mdh-payload": dict(n=4, seed=6, convention="mdh", prismatic=0.4, payload=True),
}
_CACHE: dict = {}


def _arm(name: str):
    if name not in _CACHE:
        kw = ARMS[name]
        _CACHE[name] = hydroarm.load_model("seed") if kw is None else random_model(**kw)
    return _CACHE[name]


def _pin(name: str):
    """Pinocchio model and data of the exported URDF (world frame = hydroarm's base frame)."""
    import pinocchio as pin

    key = ("pin", name)
    if key not in _CACHE:
        pm = pin.buildModelFromXML(urdf_string(_arm(name)))
        _CACHE[key] = (pm, pm.createData())
    return _CACHE[key]


def _states(model, k=3, seed=0, scale=1.5):
    return np.random.default_rng(seed).uniform(-scale, scale, size=(k, model.dof))


def _fd(f, q, h):
    """Central differences of f at q: (n, *f.shape), row j = ∂f/∂q_j."""
    out = []
    for j in range(q.size):
        e = np.zeros_like(q)
        e[j] = h
        out.append((f(q + e) - f(q - e)) / (2 * h))
    return np.array(out)


# --- pseudo-inertia -------------------------------------------------------------------------


def test_pseudo_inertia_of_point_masses_by_hand():
    """Three point masses: J = Σ m r̄ r̄ᵀ, from their CoM and ordinary-convention inertia."""
    m = np.array([1.0, 2.0, 0.5])
    r = np.array([[0.1, 0.2, -0.3], [-0.2, 0.05, 0.1], [0.3, -0.1, 0.2]])
    M = m.sum()
    c = (m[:, None] * r).sum(0) / M
    rho = r - c
    Ic = sum(mi * (ri @ ri * np.eye(3) - np.outer(ri, ri)) for mi, ri in zip(m, rho, strict=True))
    assert Ic[0, 1] == pytest.approx(-np.sum(m * rho[:, 0] * rho[:, 1]))  # I_xy = -∫xy dm
    rbar = np.hstack([r, np.ones((3, 1))])
    J_hand = sum(mi * np.outer(ri, ri) for mi, ri in zip(m, rbar, strict=True))
    np.testing.assert_allclose(pseudo_inertia(M, c, Ic), J_hand, rtol=0, atol=1e-15)
    # the paper's eq. (10): from the moments about the origin, products +∫xy dm
    Io = sum(mi * (ri @ ri * np.eye(3) - np.outer(ri, ri)) for mi, ri in zip(m, r, strict=True))
    Ix, Iy, Iz = np.diag(Io)
    Pxy, Pxz, Pyz = -Io[0, 1], -Io[0, 2], -Io[1, 2]
    mx, my, mz = M * c
    H = np.array(
        [
            [(-Ix + Iy + Iz) / 2, Pxy, Pxz, mx],
            [Pxy, (Ix - Iy + Iz) / 2, Pyz, my],
            [Pxz, Pyz, (Ix + Iy - Iz) / 2, mz],
            [mx, my, mz, M],
        ]
    )
    np.testing.assert_allclose(pseudo_inertia(M, c, Ic), H, rtol=0, atol=1e-15)


def test_pseudo_inertia_of_a_box_and_batches():
    """Uniform box 2 kg, 0.3 × 0.2 × 0.1 m, centred at (0.5, 0, 0): ∫x² dm = m(a²/12 + 0.25)."""
    m, (a, b, c) = 2.0, (0.3, 0.2, 0.1)
    Ic = m / 12 * np.diag([b * b + c * c, a * a + c * c, a * a + b * b])
    J = pseudo_inertia(m, [0.5, 0.0, 0.0], Ic)
    expect = np.diag([m * (a * a / 12 + 0.25), m * b * b / 12, m * c * c / 12, m])
    expect[0, 3] = expect[3, 0] = m * 0.5
    np.testing.assert_allclose(J, expect, rtol=0, atol=1e-15)
    P = _arm("mixed-payload").packed
    Js = pseudo_inertia(P.mass, P.com, P.inertia_com)
    assert Js.shape == (P.n, 4, 4)
    for i in range(P.n):
        np.testing.assert_array_equal(Js[i], pseudo_inertia(P.mass[i], P.com[i], P.inertia_com[i]))
        assert np.all(np.linalg.eigvalsh(Js[i]) > 0)  # a physical body: positive definite


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 10_000),
    prismatic=st.booleans(),
    q=st.floats(-3, 3),
    qd=st.floats(-3, 3),
)
def test_trace_identity_single_link_kinetic_energy(seed, prismatic, q, qd):
    """½ tr(U J Uᵀ) q̇² = ½ m|v_c|² + ½ ωᵀIω for one link, ω and v_c computed by hand."""
    model = random_model(1, seed=seed, convention="origin", prismatic=float(prismatic))
    t = lagrange_terms(model, [q])
    T_kin = 0.5 * np.trace(t.U[0, 0] @ t.J[0] @ t.U[0, 0].T) * qd**2
    F = joint_frames(model, [q])[0]
    z, o = F[:3, 2], F[:3, 3]
    c = com_positions(model, [q])[0]
    R = link_poses(model, [q])[0, :3, :3]
    m, Ic = model.packed.mass[0], model.packed.inertia_com[0]
    if prismatic:
        w, v = np.zeros(3), qd * z
    else:
        w = qd * z
        v = np.cross(w, c - o)
    T_ref = 0.5 * m * v @ v + 0.5 * w @ (R @ Ic @ R.T) @ w
    assert T_kin == pytest.approx(T_ref, rel=1e-12, abs=1e-14)


@pytest.mark.parametrize("name", ["mixed-payload", "origin-prismatic"])
def test_trace_identity_every_link_of_an_arm(name):
    """Per link p: ½ Σ_jk tr(U_pj J_p U_pkᵀ) q̇_j q̇_k = ½ m v_cᵀv_c + ½ ωᵀ R I_c Rᵀ ω."""
    model = _arm(name)
    P = model.packed
    q, qd = _states(model, 2, seed=3)
    t = lagrange_terms(model, q)
    Tdot = np.einsum("pjab,j->pab", t.U, qd)
    c = com_positions(model, q)
    R = link_poses(model, q)[:, :3, :3]
    for p in range(P.n):
        Jac = point_jacobians(model, q[None], p, c[p][None])[0]
        w, v = Jac[:3] @ qd, Jac[3:] @ qd
        T_ref = 0.5 * P.mass[p] * v @ v + 0.5 * w @ R[p] @ P.inertia_com[p] @ R[p].T @ w
        T_kin = 0.5 * np.trace(Tdot[p] @ t.J[p] @ Tdot[p].T)
        assert T_kin == pytest.approx(T_ref, rel=1e-12), p


# --- U_ij, U_ijk -------------------------------------------------------------------------------


@pytest.mark.parametrize("name", list(ARMS))
def test_U_is_the_derivative_of_each_link_pose(name):
    """U_ij = ∂⁰T_i/∂q_j (0 for j > i) and U_ijk = ∂U_ij/∂q_k, by central differences."""
    model = _arm(name)
    n = model.dof
    q = _states(model, 1, seed=5)[0]
    t = lagrange_terms(model, q)
    dT = _fd(lambda x: link_poses(model, x), q, 1e-6)  # (j, i, 4, 4)
    np.testing.assert_allclose(t.U, np.swapaxes(dT, 0, 1), rtol=0, atol=1e-8)
    assert np.all(t.U[np.triu_indices(n, 1)] == 0.0)
    dU = _fd(lambda x: lagrange_terms(model, x).U, q, 1e-6)  # (k, i, j, 4, 4)
    np.testing.assert_allclose(t.U2, np.moveaxis(dU, 0, 2), rtol=0, atol=1e-8)
    np.testing.assert_array_equal(t.U2, np.swapaxes(t.U2, 1, 2))


@pytest.mark.parametrize("name", list(ARMS))
def test_U_equals_the_general_product_form(name):
    """U_ij = ⁰T_{j-1} · A_j Q_j J_j(q_j) B_j · ^jT_i, written out literally."""
    model = _arm(name)
    P = model.packed
    q = _states(model, 1, seed=8)[0]
    t = lagrange_terms(model, q)
    Jq = joint_motions(P.joint_type, q[None])[0]
    L = P.A @ Jq @ P.B  # ^{i-1}T_i
    for j in range(P.n):
        Q = Q_PRISMATIC if P.joint_type[j] == 1 else Q_REVOLUTE
        prod = P.T_base.copy()
        for k in range(j):
            prod = prod @ L[k]
        prod = prod @ P.A[j] @ Q @ Jq[j] @ P.B[j]
        for i in range(j, P.n):
            if i > j:
                prod = prod @ L[i]
            np.testing.assert_allclose(t.U[i, j], prod, rtol=0, atol=1e-14)


def test_U_reduces_to_the_papers_form_for_standard_dh():
    """Seed arm (standard DH): U_ij = A_1 ⋯ A_{j-1} Q_j A_j ⋯ A_i, A_i the whole link matrix."""
    model = _arm("seed")
    q = np.array([0.4, -1.1, 0.7])
    t = lagrange_terms(model, q)
    P = model.packed
    A = P.A @ joint_motions(P.joint_type, q[None])[0] @ P.B
    for i in range(3):
        for j in range(i + 1):
            mats = [A[k] for k in range(j)] + [Q_REVOLUTE] + [A[k] for k in range(j, i + 1)]
            np.testing.assert_allclose(t.U[i, j], np.linalg.multi_dot(mats), atol=1e-15)


# --- D_ij: the mass matrix ----------------------------------------------------------------------


@pytest.mark.parametrize("name", list(ARMS))
def test_D_equals_the_jacobian_mass_matrix(name):
    model = _arm(name)
    assert np.all(model.packed.armature == 0.0)
    for q in _states(model, 4, seed=1):
        D = lagrange_terms(model, q).D
        M = mass_matrix_jacobian(model, q)
        np.testing.assert_allclose(D, M, rtol=0, atol=1e-12 * max(np.abs(M).max(), 1.0))
        np.testing.assert_allclose(D, D.T, rtol=0, atol=1e-15 * max(np.abs(M).max(), 1.0))


# --- τ against Pinocchio ------------------------------------------------------------------------


def test_random_arms_have_a_rotated_base():
    """So that gravity (0, 0, -9.81) in the base frame is a real check of frames."""
    for name in ARMS:
        if name != "seed":
            R = _arm(name).packed.T_base[:3, :3]
            assert abs(R[2, 2]) < 0.999, name


@pytest.mark.parametrize("name", list(ARMS))
@settings(max_examples=15, deadline=None)
@given(data=st.data())
def test_tau_matches_pinocchio_rnea(name, data):
    import pinocchio as pin

    model = _arm(name)
    pm, pd = _pin(name)
    np.testing.assert_array_equal(pm.gravity.linear, [0.0, 0.0, -9.81])
    n = model.dof
    q, qd, qdd = data.draw(hnp.arrays(float, (3, n), elements=st.floats(-3, 3)))
    tau = inverse_dynamics_lagrange(model, q, qd, qdd)
    ref = pin.rnea(pm, pd, q, qd, qdd)
    scale = max(np.abs(ref).max(), 1.0)
    np.testing.assert_allclose(tau, ref, rtol=0, atol=1e-10 * scale)


@pytest.mark.parametrize("name", ["seed", "mixed-payload", "origin-prismatic"])
def test_tau_with_another_gravity_vector_matches_pinocchio(name):
    import pinocchio as pin

    model = _arm(name)
    pm = pin.buildModelFromXML(urdf_string(model))
    g = np.array([1.3, -2.0, 4.5])
    pm.gravity.linear = g
    pd = pm.createData()
    for q, qd, qdd in _states(model, 9, seed=4).reshape(3, 3, -1):
        ref = pin.rnea(pm, pd, q, qd, qdd)
        tau = inverse_dynamics_lagrange(model, q, qd, qdd, gravity=g)
        np.testing.assert_allclose(tau, ref, rtol=0, atol=1e-10 * max(np.abs(ref).max(), 1.0))
        assert np.abs(tau - inverse_dynamics_lagrange(model, q, qd, qdd)).max() > 1e-3


# --- D_ijk and D_i: energy identities ------------------------------------------------------------


@pytest.mark.parametrize("name", list(ARMS))
def test_Dijk_symmetric_and_equals_christoffel_form_by_finite_differences(name):
    """Σ_jk D_ijk q̇_j q̇_k = (Ṁq̇ - ½ ∂(q̇ᵀMq̇)/∂q)_i with M = D, Ṁ = Σ_k ∂M/∂q_k q̇_k."""
    model = _arm(name)
    q, qd = _states(model, 2, seed=2)
    t = lagrange_terms(model, q)
    np.testing.assert_allclose(t.Dijk, np.swapaxes(t.Dijk, 1, 2), rtol=0, atol=1e-14)
    dM = _fd(lambda x: lagrange_terms(model, x).D, q, 1e-5)  # (k, i, j)
    Mdot = np.einsum("kij,k->ij", dM, qd)
    ref = Mdot @ qd - 0.5 * np.einsum("kij,i,j->k", dM, qd, qd)
    c = np.einsum("ijk,j,k->i", t.Dijk, qd, qd)
    np.testing.assert_allclose(c, ref, rtol=0, atol=1e-7 * max(np.abs(ref).max(), 1.0))
    if np.all(model.packed.joint_type == 1):  # only sliding joints: M is constant, C = 0
        assert np.abs(t.Dijk).max() < 1e-14
    else:  # a generic state: the term is not trivially zero
        assert np.abs(c).max() > 1e-2


@pytest.mark.parametrize("name", list(ARMS))
def test_Di_is_the_gradient_of_the_potential(name):
    """D_i = ∂V/∂q_i, V = -Σ_p m_p ḡᵀ ⁰T_p r̄_p, for the default and a tilted gravity."""
    model = _arm(name)
    m = model.packed.mass
    q = _states(model, 1, seed=6)[0]
    for g in ([0.0, 0.0, -9.81], [2.0, -1.0, -9.0]):
        Dg = lagrange_terms(model, q, gravity=g).Dg

        def V(x, g=g):
            return -np.sum(m * (com_positions(model, x) @ np.asarray(g)))

        np.testing.assert_allclose(Dg, _fd(V, q, 1e-5), rtol=0, atol=1e-8)


# --- the errata ---------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["seed", "mdh-prismatic", "mixed-payload"])
def test_printed_eq22_Dijk_gives_a_wrong_coriolis_term(name):
    """Eq. (22) as printed (U_pj in D_ijk) disagrees with Pinocchio; U_pjk agrees."""
    import pinocchio as pin

    model = _arm(name)
    pm, pd = _pin(name)
    q, qd = _states(model, 2, seed=11)
    z = np.zeros(model.dof)
    ref = pin.rnea(pm, pd, q, qd, z) - pin.rnea(pm, pd, q, z, z)  # C(q, q̇) q̇
    scale = np.abs(ref).max()
    assert scale > 1e-2
    ours = inverse_dynamics_lagrange(model, q, qd, z, gravity=(0, 0, 0))
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-10 * scale)
    printed = _coriolis_printed(model, q, qd)[0]
    assert np.abs(printed - ref).max() > 0.1 * scale
    # nor does it carry the right power: q̇ᵀ(C q̇) must be ½ q̇ᵀ Ṁ q̇ (energy balance)
    assert abs(qd @ printed - qd @ ref) > 1e-3 * scale


@pytest.mark.parametrize("name", ["seed", "dh", "mixed-payload"])
def test_printed_eq19_U_gives_a_wrong_mass_matrix(name):
    """U_ij = ∂⁰T_n/∂q_j (eq. 19 as printed) for every link gives a wrong D_ij."""
    model = _arm(name)
    q = _states(model, 1, seed=12)[0]
    M = mass_matrix_jacobian(model, q)
    np.testing.assert_allclose(lagrange_terms(model, q).D, M, atol=1e-12 * np.abs(M).max())
    wrong = _mass_matrix_printed_u(model, q)[0]
    assert np.abs(wrong - M).max() > 0.05 * np.abs(M).max()


def test_printed_gravity_with_transposed_U_is_wrong():
    """D_i = Σ_p -m_p ḡ U_pi r̄_p; the printed ḡ U_piᵀ r̄_p is not ∂V/∂q_i."""
    model = _arm("seed")
    q = np.array([0.3, -0.7, 0.5])
    t = lagrange_terms(model, q)
    g4 = np.array([0.0, 0.0, -9.81, 0.0])
    rbar = np.hstack([model.packed.com, np.ones((3, 1))])
    printed = -np.einsum("a,piba,pb,p->i", g4, t.U, rbar, model.packed.mass)
    assert np.abs(printed - t.Dg).max() > 1.0


# --- batches and bad input ----------------------------------------------------------------------


def test_batch_equals_single(monkeypatch):
    model = _arm("mixed-payload")
    Q, Qd, Qdd = _states(model, 15, seed=9).reshape(3, 5, -1)
    tau = inverse_dynamics_lagrange(model, Q, Qd, Qdd)
    assert tau.shape == (5, model.dof)
    tb = lagrange_terms(model, Q)
    assert isinstance(tb, LagrangeTerms)
    n = model.dof
    assert tb.U.shape == (5, n, n, 4, 4) and tb.U2.shape == (5, n, n, n, 4, 4)
    assert tb.D.shape == (5, n, n) and tb.Dijk.shape == (5, n, n, n) and tb.Dg.shape == (5, n)
    for k in range(5):
        np.testing.assert_allclose(
            tau[k], inverse_dynamics_lagrange(model, Q[k], Qd[k], Qdd[k]), rtol=0, atol=1e-12
        )
        ts = lagrange_terms(model, Q[k])
        for key in ("U", "U2", "D", "Dijk", "Dg"):
            np.testing.assert_allclose(getattr(tb, key)[k], getattr(ts, key), atol=1e-13)
    assert ts.U.shape == (n, n, 4, 4) and ts.J.shape == (n, 4, 4)
    # a batch split into chunks (to bound the memory of U_ijk) gives the same numbers
    import hydroarm.dynamics.lagrange as lagrange

    monkeypatch.setattr(lagrange, "_CHUNK", 2 * 16 * n**3)  # two samples per chunk
    np.testing.assert_array_equal(inverse_dynamics_lagrange(model, Q, Qd, Qdd), tau)


@pytest.mark.parametrize(
    "q, qd, qdd, needle",
    [
        ([0.1, np.nan, 0.0], [0, 0, 0], [0, 0, 0], "q[1] is nan"),
        ([0.1, 0.2, 0.3], [0, np.inf, 0], [0, 0, 0], "qd[1]"),
        ([0.1, 0.2, 0.3], [0, 0, 0], [[0, 0, np.nan]], "qdd[0, 2]"),
        ([0.1, 0.2], [0, 0], [0, 0], "shape"),
        ([0.1, 0.2, 0.3], [0, 0, 0, 0], [0, 0, 0], "qd must have shape"),
        ([0.1, 0.2, 0.3], [[0, 0, 0]], [0, 0, 0], "same shape"),
        ([[0.1, 0.2, 0.3]] * 2, [[0, 0, 0]] * 3, [[0, 0, 0]] * 2, "same shape"),
        ("abc", [0, 0, 0], [0, 0, 0], "q must"),
    ],
)
def test_bad_input_raises_input_error(q, qd, qdd, needle):
    model = _arm("seed")
    with pytest.raises(InputError) as err:
        inverse_dynamics_lagrange(model, q, qd, qdd)
    assert needle in str(err.value)


def test_bad_gravity_and_bad_q_for_terms():
    model = _arm("seed")
    with pytest.raises(InputError, match="gravity"):
        lagrange_terms(model, [0, 0, 0], gravity=(0, -9.81))
    with pytest.raises(InputError, match="gravity"):
        inverse_dynamics_lagrange(model, [0] * 3, [0] * 3, [0] * 3, gravity=(0, 0, np.nan))
    with pytest.raises(InputError):
        lagrange_terms(model, [0, 0, np.nan])
    with pytest.raises(InputError):
        lagrange_terms(model, np.zeros((2, 2, 3)))


# --- docs/lagrange.md -----------------------------------------------------------------------------

DOC_D = np.array([[0.426229, 0.0, 0.0], [0.0, 0.587736, 0.168896], [0.0, 0.168896, 0.070607]])
DOC_DIJK = {  # 1-based (i, j, k): value; all others are zero (to round-off)
    (1, 1, 2): 0.258758,
    (1, 2, 1): 0.258758,
    (1, 1, 3): 0.030644,
    (1, 3, 1): 0.030644,
    (2, 1, 1): -0.258758,
    (2, 2, 3): -0.053696,
    (2, 3, 2): -0.053696,
    (2, 3, 3): -0.053696,
    (3, 1, 1): -0.030644,
    (3, 2, 2): 0.053696,
}
DOC_DG = np.array([0.0, 9.594901, 2.692047])
DOC_TAU = np.array([0.006257, 9.538316, 2.688685])


def test_docs_worked_example():
    """The numbers of docs/lagrange.md's worked example are the code's, and are in the doc."""
    model = _arm("seed")
    q = np.array([0.3, -0.7, 0.5])
    qd, qdd = np.array([0.5, -0.4, 0.8]), np.array([0.2, 0.1, -0.3])
    t = lagrange_terms(model, q)
    np.testing.assert_allclose(t.D, DOC_D, rtol=0, atol=5e-7)
    expect = np.zeros((3, 3, 3))
    for (i, j, k), v in DOC_DIJK.items():
        expect[i - 1, j - 1, k - 1] = v
    np.testing.assert_allclose(t.Dijk, expect, rtol=0, atol=5e-7)
    assert np.abs(t.Dijk[expect == 0]).max() < 1e-15
    np.testing.assert_allclose(t.Dg, DOC_DG, rtol=0, atol=5e-7)
    np.testing.assert_allclose(
        inverse_dynamics_lagrange(model, q, qd, qdd), DOC_TAU, rtol=0, atol=5e-7
    )
    # the closed forms the doc quotes: D_322 = m₃ L₁ ℓ₃ sin q₃, D_33 = I₃,zz + m₃ ℓ₃²
    assert t.Dijk[2, 1, 1] == pytest.approx(1.4 * 0.4 * 0.2 * np.sin(0.5), rel=1e-13)
    assert t.D[2, 2] == pytest.approx(0.01460667 + 1.4 * 0.2**2, rel=1e-13)
    D3 = 1.4 * 9.81 * 0.2 * np.cos(q[1] + q[2])
    assert t.Dg[2] == pytest.approx(D3, rel=1e-13)
    assert t.Dg[1] == pytest.approx((1.8 * 0.2 + 1.4 * 0.4) * 9.81 * np.cos(q[1]) + D3, rel=1e-13)
    text = (Path(__file__).resolve().parent.parent / "docs" / "lagrange.md").read_text(
        encoding="utf-8"
    )
    for v in [*DOC_D.ravel(), *DOC_DIJK.values(), *DOC_DG, *DOC_TAU]:
        if v != 0.0:
            assert f"{v:.6f}".replace("-", "−") in text or f"{v:.6f}" in text, v
    for i, j, k in DOC_DIJK:
        assert f"D{i}{j}{k}" in text.replace("_", ""), (i, j, k)
