"""Hydrodynamics inside the equations of motion: closed-form cases, invariances, energy,
quadrature convergence, the breakdown, and vacuum == rigid bit for bit."""

from __future__ import annotations

import copy
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hydroarm
from hydroarm import ConstantVelocity, Environment
from hydroarm.hydro.added_mass import added_mass_matrices
from hydroarm.hydro.packing import DEFAULT_POINTS
from hydroarm.model.build import build_model
from hydroarm.model.random import random_model_dict
from hydroarm.plant.breakdown import hydro_breakdown

SEED = hydroarm.load_model("seed")
SEA = Environment.seawater()
RHO = SEA.density


def rod_dict(L=0.5, D=0.05, mass=1.0, axis=(0.0, 0.0, 1.0), drag=None, **segment) -> dict:
    """One revolute joint about ``axis`` at the origin; a cylinder along the link's x axis."""
    seg = {"start": [0.0, 0.0, 0.0], "end": [L, 0.0, 0.0], "diameter": D}
    seg["drag"] = drag or {"model": "constant", "cd": 1.2}
    seg.update(segment)
    izz = mass * L**2 / 12
    return {
        "name": "rod",
        "links": [
            {
                "name": "rod",
                "mass": mass,
                "com": [L / 2, 0.0, 0.0],
                "inertia": {"ixx": 1e-5, "iyy": izz, "izz": izz},
                "joint": {
                    "name": "j",
                    "type": "revolute",
                    "origin": {"xyz": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0]},
                    "axis": list(axis),
                },
                "hydro": {"segments": [seg]},
            }
        ],
    }


def rod(**kw):
    return build_model(rod_dict(**kw), "test:rod")


def _rel(a, b):
    return np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300)


# --- closed-form cases ---------------------------------------------------------------------


def test_added_inertia_of_a_rotating_cylinder_is_rho_pi_r2_L3_over_3():
    L, D = 0.5, 0.05
    m = rod(L=L, D=D)
    dM = hydroarm.mass_matrix(m, [0.3], env=SEA) - hydroarm.mass_matrix(m, [0.3])
    assert dM[0, 0] == pytest.approx(RHO * math.pi * (D / 2) ** 2 * L**3 / 3, rel=1e-12)


@pytest.mark.parametrize("omega", [-2.0, 0.7, 3.0])
def test_drag_torque_of_a_rotating_cylinder_closed_form(omega):
    """τ_drag = -(1/8) ρ C_d D L⁴ ω|ω| on the link; the joint supplies its negative."""
    L, D, cd = 0.5, 0.05, 1.2
    m = rod(L=L, D=D)
    env = SEA.with_(buoyancy=False, added_mass=False)
    tau = hydroarm.inverse_dynamics(m, [0.0], [omega], [0.0], env=env)
    tau0 = hydroarm.inverse_dynamics(m, [0.0], [omega], [0.0])
    expect = RHO * cd * D * L**4 * omega * abs(omega) / 8
    assert tau[0] - tau0[0] == pytest.approx(expect, rel=1e-12)
    parts = hydro_breakdown(m, [0.0], [omega], [0.0], env)
    assert parts.drag[0] == pytest.approx(expect, rel=1e-12)


def test_morison_inertia_force_in_an_accelerating_current():
    """Link held still across a current u(t) = (0, a t, 0): per unit length ρA(1 + C_a) a,
    so about the joint τ_link = ρA(1 + C_a) a L²/2 and the joint supplies minus that."""
    L, D, a = 0.5, 0.05, 0.8
    m = rod(L=L, D=D)
    env = SEA.with_(
        buoyancy=False,
        drag=False,
        current=(0.0, 1.0, 0.0),
        current_schedule=((0.0, 10.0), (0.0, 10 * a)),
    )
    A = math.pi * (D / 2) ** 2
    tau = hydroarm.inverse_dynamics(m, [0.0], [0.0], [0.0], env=env, t=5.0)
    assert tau[0] == pytest.approx(-RHO * A * 2.0 * a * L**2 / 2, rel=1e-12)
    parts = hydro_breakdown(m, [0.0], [0.0], [0.0], env, t=5.0)
    assert parts.fluid_acceleration[0] == pytest.approx(tau[0], rel=1e-12)


@pytest.mark.parametrize("tilt", [0.2, -0.9, 2.5])
def test_buoyancy_righting_moment(tilt):
    """A rod on a horizontal axis (y), tilted by q: buoyancy ρgV at its middle pulls its free
    end up, so the joint must hold τ = -ρ g V (L/2) cos q (+ weight's m g (L/2) cos q)."""
    L, D, mass = 0.5, 0.05, 0.3
    m = rod(L=L, D=D, mass=mass, axis=(0.0, -1.0, 0.0))
    V = math.pi * (D / 2) ** 2 * L
    G = hydroarm.gravity_torque(m, [tilt], env=SEA)
    g = 9.81
    # axis -y: positive q lifts the tip (rotation about -y turns +x towards +z)
    expect = (mass - RHO * V) * g * (L / 2) * math.cos(tilt)
    assert G[0] == pytest.approx(expect, rel=1e-12)
    parts = hydro_breakdown(m, [tilt], [0.0], [0.0], SEA)
    assert parts.buoyancy[0] == pytest.approx(-RHO * V * g * (L / 2) * math.cos(tilt), rel=1e-12)


def neutral_model(n=4, seed=3) -> hydroarm.Model:
    """A random arm whose links have weight ρgV and their CoB at their CoM."""
    d = random_model_dict(n, seed=seed, prismatic=0.0)
    for lk in d["links"]:
        lk["hydro"] = dict(lk.get("hydro", {}))
        lk["hydro"]["buoyancy_volume"] = lk["mass"] / RHO
        lk["hydro"]["buoyancy_center"] = list(lk.get("com", [0.0, 0.0, 0.0]))
    d.pop("payload", None)
    return build_model(d, "test:neutral")


def test_neutrally_buoyant_arm_needs_no_torque_at_rest():
    m = neutral_model()
    rng = np.random.default_rng(1)
    for q in rng.uniform(-2, 2, (5, m.dof)):
        G = hydroarm.gravity_torque(m, q, env=SEA)
        assert np.max(np.abs(G)) < 1e-12
        assert np.max(np.abs(hydroarm.gravity_torque(m, q))) > 1e-2  # but not in vacuum


# --- invariances -----------------------------------------------------------------------------


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(-2, 2), min_size=3, max_size=3),
    st.lists(st.floats(-1.5, 1.5), min_size=3, max_size=3),
    st.lists(st.floats(-3, 3), min_size=3, max_size=3),
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3),
)
def test_galilean_moving_base_equals_current(q, qd, qdd, u):
    """Base at constant velocity -u through still water == fixed base in a current u."""
    u = np.array(u)
    moving = ConstantVelocity(linear_velocity=-u)
    tau_m = hydroarm.inverse_dynamics(SEED, q, qd, qdd, env=SEA, base=moving, t=0.7)
    tau_c = hydroarm.inverse_dynamics(SEED, q, qd, qdd, env=SEA.with_(current=tuple(u)))
    np.testing.assert_allclose(tau_m, tau_c, rtol=0, atol=1e-10 * max(1, np.abs(tau_c).max()))


@pytest.mark.parametrize(
    "direction", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.6, 0.0, 0.8), (0.3, -0.5, 0.81)]
)
def test_translating_cylinder_without_munk_feels_no_added_mass_force(direction):
    """Ideal fluid (no drag, no buoyancy), the arm frozen on a base translating steadily."""
    env = SEA.with_(drag=False, buoyancy=False, munk_moment=False)
    base = ConstantVelocity(linear_velocity=0.8 * np.array(direction) / np.linalg.norm(direction))
    q = np.array([0.3, -0.7, 1.1])
    z = np.zeros(3)
    d_fluid = hydroarm.inverse_dynamics_details(SEED, q, z, z, env=env, base=base, friction=False)
    d_vac = hydroarm.inverse_dynamics_details(SEED, q, z, z, base=base, friction=False)
    np.testing.assert_allclose(d_fluid.base_wrench, d_vac.base_wrench, atol=1e-12)
    np.testing.assert_allclose(d_fluid.tau, d_vac.tau, atol=1e-12)
    parts = hydro_breakdown(SEED, q, z, z, env, base=base, friction=False)
    np.testing.assert_allclose(parts.added_mass_coriolis, 0.0, atol=1e-12)


def test_munk_moment_on_an_oblique_cylinder_closed_form():
    """With the Munk moment on, a cylinder translating at angle θ to its axis feels the couple
    ρπr²L U² sinθ cosθ turning it broadside (C_a = 1, C_a,axial = 0)."""
    L, D, U, th = 0.5, 0.05, 0.7, 0.4
    m = rod(L=L, D=D, axis=(0.0, 0.0, 1.0))
    env = SEA.with_(drag=False, buoyancy=False)
    base = ConstantVelocity(linear_velocity=(U * math.cos(th), U * math.sin(th), 0.0))
    z = np.zeros(1)
    tau = hydroarm.inverse_dynamics(m, z, z, z, env=env, base=base, friction=False)
    k = RHO * math.pi * (D / 2) ** 2 * L
    # fluid couple about z: -(v × M v)_z = -k (v·e)(v × e)_z·(-1) ... evaluated directly:
    v = np.array([U * math.cos(th), U * math.sin(th), 0.0])
    e = np.array([1.0, 0.0, 0.0])
    Mv = k * (v - (v @ e) * e)
    couple = -np.cross(v, Mv)  # the fluid's moment on the body
    assert abs(couple[2]) == pytest.approx(k * U**2 * math.sin(th) * math.cos(th), rel=1e-12)
    assert tau[0] == pytest.approx(-couple[2], rel=1e-12)
    off = hydroarm.inverse_dynamics(m, z, z, z, env=env.with_(munk_moment=False), base=base)
    assert off[0] == pytest.approx(0.0, abs=1e-14)


# --- vacuum, inversion, breakdown ------------------------------------------------------------


def test_vacuum_and_none_are_bit_for_bit_rigid():
    rng = np.random.default_rng(0)
    Q, QD, QDD = rng.uniform(-1, 1, (3, 20, 3))
    for env in (Environment.vacuum(),):
        assert np.array_equal(
            hydroarm.inverse_dynamics(SEED, Q, QD, QDD, env=env),
            hydroarm.inverse_dynamics(SEED, Q, QD, QDD),
        )
        assert np.array_equal(hydroarm.mass_matrix(SEED, Q, env=env), hydroarm.mass_matrix(SEED, Q))
        assert np.array_equal(
            hydroarm.forward_dynamics(SEED, Q, QD, QDD, env=env),
            hydroarm.forward_dynamics(SEED, Q, QD, QDD),
        )
        assert np.array_equal(
            hydroarm.gravity_torque(SEED, Q, env=env), hydroarm.gravity_torque(SEED, Q)
        )
        assert np.array_equal(
            hydroarm.coriolis_matrix(SEED, Q, QD, env=env), hydroarm.coriolis_matrix(SEED, Q, QD)
        )


def test_forward_dynamics_inverts_inverse_dynamics_in_water():
    rng = np.random.default_rng(4)
    env = SEA.with_(current=(0.3, -0.2, 0.1), current_schedule=((0.0, 5.0), (0.5, 1.5)))
    base = hydroarm.ConstantAcceleration(
        linear_acceleration=(0.3, 0.05, 0.0), angular_velocity=(0, 0, 0.2)
    )
    for model in (SEED, build_model(random_model_dict(6, seed=2), "test:random6")):
        n = model.dof
        Q, QD, QDD = rng.uniform(-1, 1, (3, 10, n))
        ts = rng.uniform(0, 4, 10)
        tau = hydroarm.inverse_dynamics(model, Q, QD, QDD, env=env, base=base, t=ts)
        back = hydroarm.forward_dynamics(model, Q, QD, tau, env=env, base=base, t=ts)
        np.testing.assert_allclose(back, QDD, rtol=0, atol=1e-8)


def test_fluid_mass_matrix_is_rigid_plus_strip_added_mass():
    """M_water - M_vacuum = Σ J_iᵀ M_A,i J_i with the links' body Jacobians."""
    from hydroarm.dynamics.coriolis import rigid_terms

    q = np.array([[0.4, -0.3, 1.2]])
    MA = added_mass_matrices(SEED, RHO)
    S, _, I_A = rigid_terms(SEED, q, np.zeros_like(q), SEED.packed.I_spatial + MA)
    _, _, I_R = rigid_terms(SEED, q, np.zeros_like(q))
    n = SEED.dof
    expect = np.zeros((n, n))
    for i in range(n):
        J = np.zeros((6, n))
        J[:, : i + 1] = S[0, : i + 1].T
        expect += J.T @ (I_A[0, i] - I_R[0, i]) @ J
    dM = hydroarm.mass_matrix(SEED, q[0], env=SEA) - hydroarm.mass_matrix(SEED, q[0])
    np.testing.assert_allclose(dM, expect, atol=1e-14)


def test_breakdown_sums_to_the_kernel_torque_with_every_effect():
    """The breakdown (the stage's terms projected with NumPy, the rigid parts) sums to the
    recursion's τ (the fluid's terms against independent formulas: tests/test_fluid_stage.py)."""
    env = SEA.with_(current=(0.2, 0.1, -0.05), current_schedule=((0.0, 4.0), (1.0, 2.0)))
    base = hydroarm.ConstantAcceleration(
        linear_acceleration=(0.3, 0.05, 0.0),
        linear_velocity=(0.1, 0.0, 0.0),
        angular_velocity=(0.0, 0.0, 0.3),
    )
    rng = np.random.default_rng(7)
    for model in (SEED, build_model(random_model_dict(5, seed=11), "test:random5")):
        for munk in (True, False):
            e = env.with_(munk_moment=munk)
            Q, QD, QDD = rng.uniform(-1.5, 1.5, (3, 6, model.dof))
            ts = rng.uniform(0, 3, 6)
            parts = hydro_breakdown(model, Q, QD, QDD, e, base=base, t=ts)
            total = sum(v for k, v in parts.as_dict().items() if k != "total")
            scale = max(1.0, np.abs(parts.total).max())
            np.testing.assert_allclose(total, parts.total, rtol=0, atol=1e-10 * scale)
            for name in ("buoyancy", "added_mass", "added_mass_coriolis", "drag"):
                assert np.abs(getattr(parts, name)).max() > 1e-6, name
            assert np.abs(parts.fluid_acceleration).max() > 1e-8


def test_rigid_parts_of_the_breakdown_match_vacuum():
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.uniform(-1, 1, (3, 3))
    parts = hydro_breakdown(SEED, q, qd, qdd, Environment.vacuum())
    tau = hydroarm.inverse_dynamics(SEED, q, qd, qdd)
    np.testing.assert_allclose(parts.inertia, hydroarm.mass_matrix(SEED, q) @ qdd, atol=1e-12)
    np.testing.assert_allclose(
        parts.coriolis, hydroarm.coriolis_matrix(SEED, q, qd) @ qd, atol=1e-12
    )
    np.testing.assert_allclose(parts.gravity, hydroarm.gravity_torque(SEED, q), atol=1e-12)
    for name in ("buoyancy", "added_mass", "added_mass_coriolis", "drag", "fluid_acceleration"):
        assert np.all(getattr(parts, name) == 0.0)
    np.testing.assert_allclose(parts.total, tau, atol=1e-12)


# --- energy ------------------------------------------------------------------------------


def _total_energy(model, env, q, qd):
    """Rigid + fluid kinetic energy (½ q̇ᵀ M(q) q̇ with M including M_A) + potential of weight
    and buoyancy, world frame (fixed base at the origin)."""
    M = hydroarm.mass_matrix(model, q, env=env)
    T = 0.5 * qd @ M @ qd
    c = hydroarm.com_positions(model, q)
    P = model.packed
    g = np.array(env.gravity)
    Vg = -np.einsum("i,ia,a->", P.mass, c, g)
    if env.buoyancy:
        Tl = hydroarm.link_poses(model, q)
        cob = np.einsum("nij,nj->ni", Tl[:, :3, :3], P.cob) + Tl[:, :3, 3]
        Vg += np.einsum("i,ia,a->", env.density * P.volume, cob, g)
    return T + Vg


def _rk4(model, env, q, qd, dt, steps):
    def f(x):
        a = hydroarm.forward_dynamics(
            model, x[: model.dof], x[model.dof :], np.zeros(model.dof), env=env, friction=False
        )
        return np.concatenate([x[model.dof :], a])

    x = np.concatenate([q, qd])
    E = [_total_energy(model, env, x[: model.dof], x[model.dof :])]
    for _ in range(steps):
        k1 = f(x)
        k2 = f(x + 0.5 * dt * k1)
        k3 = f(x + 0.5 * dt * k2)
        k4 = f(x + dt * k3)
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        E.append(_total_energy(model, env, x[: model.dof], x[model.dof :]))
    return np.array(E)


def test_energy_conserved_in_ideal_fluid_and_dissipated_with_drag():
    q0, qd0 = np.array([0.3, -0.8, 1.0]), np.array([1.5, -1.0, 2.0])
    ideal = SEA.with_(drag=False)
    E = _rk4(SEED, ideal, q0, qd0, 1e-3, 600)
    assert np.ptp(E) < 1e-6 * max(1.0, abs(E[0]))
    Ed = _rk4(SEED, SEA, q0, qd0, 1e-3, 600)
    assert np.all(np.diff(Ed) <= 1e-9)
    assert Ed[-1] < Ed[0] - 1e-3


# --- quadrature, warnings, errors ------------------------------------------------------------


def _with_points(points: int) -> hydroarm.Model:
    d = copy.deepcopy(_seed_dict())
    for lk in d["links"]:
        for s in lk["hydro"]["segments"]:
            s["points"] = points
    return build_model(d, f"test:seed{points}")


def _seed_dict() -> dict:
    import tomllib

    from hydroarm.model.builtin import builtin_path

    with open(builtin_path("seed"), "rb") as fh:
        return tomllib.load(fh)


def test_default_quadrature_is_within_half_a_percent_of_200_points():
    """Checked on the drag part of τ, the only part the quadrature touches (added mass and
    buoyancy are exact): ‖Δτ‖/‖τ_200‖ of the whole τ is then smaller still."""
    rng = np.random.default_rng(12)
    fine = _with_points(200)
    default = _with_points(DEFAULT_POINTS)
    env = SEA.with_(current=(0.3, 0.1, 0.0))
    worst = 0.0
    for _ in range(200):
        q = rng.uniform(-np.pi, np.pi, 3)
        qd = rng.uniform(-2, 2, 3)
        qdd = np.zeros(3)
        a = hydro_breakdown(default, q, qd, qdd, env).drag
        b = hydro_breakdown(fine, q, qd, qdd, env).drag
        worst = max(worst, _rel(a, b))
    assert worst <= 5e-3
    tau_default = hydroarm.inverse_dynamics(SEED, [0.1, 0.2, 0.3], [1, -1, 2], [0, 0, 0], env=SEA)
    tau_points = hydroarm.inverse_dynamics(default, [0.1, 0.2, 0.3], [1, -1, 2], [0, 0, 0], env=SEA)
    assert np.array_equal(tau_default, tau_points)


def test_reynolds_above_the_correlation_range_warns_once_naming_the_link():
    from hydroarm.hydro.drag_coefficient import ReynoldsRangeWarning

    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        hydroarm.inverse_dynamics(
            SEED, [0, 0, 0], [0, 0, 0], [0, 0, 0], env=SEA.with_(current=(0.0, 5.0, 0.0))
        )
    msgs = [str(x.message) for x in w if issubclass(x.category, ReynoldsRangeWarning)]
    # one warning per segment over the range, naming its link and segment as the model file
    # does (5 m/s across every link), with the largest Re met: 5 m/s · 0.1 m / ν (turret)
    assert len(msgs) == 3
    for i, name in enumerate(("turret", "upper_arm", "forearm")):
        assert sum(f"links[{i}] ({name!r}).hydro.segments[0]: " in m for m in msgs) == 1
    re_turret = 5.0 * 0.10 / SEA.viscosity
    turret = f"links[0] ('turret').hydro.segments[0]: Reynolds number up to {re_turret:.3g} "
    assert turret in msgs[0]
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        hydroarm.inverse_dynamics(SEED, [0, 0, 0], [0.1, 0, 0], [0, 0, 0], env=SEA)
    assert not [x for x in w if issubclass(x.category, ReynoldsRangeWarning)]


def test_reynolds_warning_names_a_payload_segment(tmp_path):
    from importlib import resources

    from hydroarm.hydro.drag_coefficient import ReynoldsRangeWarning

    seed = (resources.files("hydroarm.model.builtin") / "seed.toml").read_text(encoding="utf-8")
    jar = (
        '\n[payload]\nname = "jar"\nmass = 0.6\n  [[payload.hydro.segments]]\n'
        "  start = [0.0, 0.0, 0.0]\n  end = [0.3, 0.0, 0.0]\n  diameter = 0.2\n"
    )
    (tmp_path / "jar.toml").write_text(seed + jar, encoding="utf-8")
    arm = hydroarm.load_model(tmp_path / "jar.toml")
    assert arm.packed.seg_link.tolist() == [0, 1, 2, 2]  # the payload's on the last link
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        hydroarm.inverse_dynamics(
            arm, [0, 0, 0], [0, 0, 0], [0, 0, 0], env=SEA.with_(current=(0.0, 5.0, 0.0))
        )
    where = [x.message.where for x in w if issubclass(x.category, ReynoldsRangeWarning)]
    assert "payload ('jar').hydro.segments[0]" in where
    assert "links[2] ('forearm').hydro.segments[0]" in where


def test_bad_environment_argument_is_a_clear_error():
    with pytest.raises(hydroarm.HydroarmError, match="env"):
        hydroarm.inverse_dynamics(SEED, [0, 0, 0], [0, 0, 0], [0, 0, 0], env=42)
    with pytest.raises(hydroarm.HydroarmError, match="env"):
        hydroarm.mass_matrix(SEED, [0, 0, 0], env="lava")
    with pytest.raises(hydroarm.HydroarmError, match="lagrange"):
        hydroarm.inverse_dynamics(SEED, [0, 0, 0], [0, 0, 0], [0, 0, 0], env=SEA, method="lagrange")


def test_preset_name_is_the_preset():
    args = ([0.1, 0.2, 0.3], [0.5, -0.2, 0.1], [0.0, 1.0, 0.0])
    assert np.array_equal(
        hydroarm.inverse_dynamics(SEED, *args, env="seawater"),
        hydroarm.inverse_dynamics(SEED, *args, env=SEA),
    )
