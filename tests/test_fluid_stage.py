"""The fluid stage (hydro/stage_nb.py) against the independent NumPy reference
(tests/fluid_reference.py), term by term, to round-off; the link kinematics it reads are
computed here with NumPy (kinematics.fk and a small recursion). (The kernels it replaced,
hydro/wrench_nb.py and hydro/field_nb.py, are gone, and so is the comparison against them: it
held to 1e-13 of the wrench scale until they were deleted.)"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import hydroarm
from fluid_reference import TERMS, fluid_terms
from hydroarm import Environment
from hydroarm.base_motion import ConstantAcceleration, as_base_motion
from hydroarm.base_row import B_G, B_PV, B_RV, B_V0, BASE_LEN
from hydroarm.dynamics.arrays import link_motion_subspace
from hydroarm.hydro.added_mass import added_mass_matrices
from hydroarm.hydro.fluid_arrays import (
    NO_FLUID,
    NPOWER,
    NTERMS,
    constant_added_mass,
    field_switch,
    fluid_model,
    pack_fluid,
)
from hydroarm.hydro.stage_nb import T_BUOYANCY, fluid_inertia, fluid_stage
from hydroarm.kinematics.fk import chain_frames
from hydroarm.model.build import build_model
from hydroarm.model.random import random_model
from hydroarm.plant.api import base_array
from hydroarm.plant.breakdown import breakdown_and_power, project
from test_hydro_field import rod
from test_trees import branched_spec

SEED = hydroarm.load_model("seed")
SEA = Environment.seawater()
WAVE = {"height": 0.3, "period": 4.0, "direction_deg": 30.0, "phase": 0.2}
ENVS = {
    "still water": SEA,
    "current": SEA.with_(current=(0.4, 0.2, -0.1)),
    "ramped current": SEA.with_(current=(0.3, 0.0, 0.1), current_schedule=((0, 1, 2), (0, 1, 0.5))),
    "current, no Munk moment": SEA.with_(current=(0.4, -0.1, 0.0), munk_moment=False),
    "profile": SEA.with_(
        surface_z=5.0, depth=20.0, current=(0.4, 0.1, 0.0),
        current_profile={"kind": "power", "exponent": 1 / 7},
    ),
    "waves": SEA.with_(surface_z=0.6, depth=15.0, waves=[WAVE]),
    "surface cutting links": SEA.with_(surface_z=-0.12, depth=20.0, current=(0.3, 0.1, 0.0)),
    "surface, added mass and drag off": SEA.with_(
        surface_z=-0.12, depth=20.0, current=(0.3, 0.1, 0.0), added_mass=False, drag=False
    ),
    "surface, waves, profile, no Munk": SEA.with_(
        surface_z=-0.05, depth=20.0, current=(0.2, 0.1, 0.0), munk_moment=False,
        current_profile={"kind": "power", "exponent": 1 / 7},
        waves=[WAVE, {"height": 0.1, "period": 2.5, "direction_deg": -60.0, "phase": 1.0}],
    ),
}  # fmt: skip
MODELS = {
    "seed": SEED,
    "random 4": random_model(4, seed=3),
    "random 6, payload": random_model(6, seed=7, payload=True),
    "tree": build_model(branched_spec(), "test:branched"),  # two arms and a tail on a body
}
MOVING = ConstantAcceleration(
    linear_acceleration=(0.2, 0.0, 0.05), angular_velocity=(0, 0, 0.3), linear_velocity=(0.1, 0, 0)
)


def kinematics(model, q, qd, B):
    """NumPy: link poses T (n, 4, 4) in the mounting frame, the joint transforms R, p, the
    link twists v and gravity g (link coordinates) for the base row B."""
    P = model.packed
    n = P.n
    _, T = chain_frames(model, q[None])
    T = T[0]
    R, p, v, g = np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((n, 6)), np.empty((n, 3))
    for i in range(n):
        lam = model.parent[i]
        vp, Tp = (B[B_V0 : B_V0 + 6], np.eye(4)) if lam < 0 else (v[lam], T[lam])
        Tr = np.linalg.solve(Tp, T[i])
        R[i], p[i] = Tr[:3, :3], Tr[:3, 3]
        w, u = vp[:3], vp[3:] + np.cross(vp[:3], p[i])
        S = link_motion_subspace(int(P.joint_type[i]), P.B[i])
        v[i] = np.concatenate([R[i].T @ w, R[i].T @ u]) + S * qd[i]
        g[i] = T[i][:3, :3].T @ B[B_G : B_G + 3]
    return T, R, p, v, g


def run_stage(model, env, q, qd, base=None, t=0.4, terms=True):
    """Everything the stage gives at one state, and its inputs."""
    n = model.dof
    B = base_array(as_base_motion(base), t, 1, env)[0]
    T, R, p, v, g = kinematics(model, np.asarray(q, float), np.asarray(qd, float), B)
    FB = pack_fluid(model, env)
    fl = fluid_model(FB)  # views into FB: REMAX read after the stage wrote it
    fext, Iadd = np.zeros((n, 6)), np.full((n, 6, 6), np.nan)
    FT, FP = np.zeros((n, NTERMS, 6)), np.zeros((n, NPOWER))
    parent = np.asarray(model.parent, dtype=float)
    varying = fluid_stage(FB, parent, B, R, p, v, g, fext, Iadd, terms, FT, FP, field_switch(FB))
    Tw = np.empty_like(T)
    Pv = np.eye(4)
    Pv[:3, :3], Pv[:3, 3] = B[B_RV : B_RV + 9].reshape(3, 3), B[B_PV : B_PV + 3]
    Tw[:] = Pv @ T
    return dict(
        B=B, T=T, Tw=Tw, R=R, p=p, v=v, g=g, fext=fext, Iadd=Iadd, FT=FT, FP=FP,
        varying=varying, remax=fl.REMAX.copy(), parent=parent,
    )  # fmt: skip


def _states(n, k, seed):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n)) for _ in range(k)]


@pytest.mark.parametrize("base", [None, MOVING], ids=["fixed", "moving"])
@pytest.mark.parametrize("env_name", list(ENVS))
@pytest.mark.parametrize("model_name", list(MODELS))
def test_stage_equals_the_reference_term_by_term(model_name, env_name, base):
    """Every term, the powers, the wetted added mass and REMAX equal the NumPy reference to
    1e-12 of the wrench scale; the terms sum to the wrench the stage adds."""
    model, env = MODELS[model_name], ENVS[env_name]
    largest = 0.0
    for q, qd in _states(model.dof, 3, seed=11):
        s = run_stage(model, env, q, qd, base)
        ref = fluid_terms(model, env, s["Tw"], s["v"], 0.4)
        scale = np.abs(ref["terms"]).max()
        largest = max(largest, scale)
        np.testing.assert_allclose(s["FT"], ref["terms"], rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(s["FT"].sum(axis=1), s["fext"], rtol=0, atol=1e-12 * scale)
        pscale = scale * max(np.abs(s["v"]).max(), 1.0)
        np.testing.assert_allclose(s["FP"], ref["powers"], rtol=0, atol=1e-12 * pscale)
        np.testing.assert_allclose(s["remax"], ref["remax"], rtol=1e-12, atol=0)
        assert s["varying"] == (ref["Iadd"] is not None)
        if s["varying"]:
            np.testing.assert_allclose(s["Iadd"], ref["Iadd"], rtol=0, atol=1e-12)
        else:
            assert np.isnan(s["Iadd"]).all()  # untouched
    assert largest > 0.5  # N or N·m: some link is in the water


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(-3.0, 3.0), min_size=6, max_size=6),
    st.floats(-0.4, 0.3),
    st.floats(0.0, 3.0),
)
def test_stage_equals_the_reference_at_random_field_states(x, surface_z, t):
    """Random seed-arm states, surface heights (cutting any link or none) and times."""
    env = ENVS["surface, waves, profile, no Munk"].with_(surface_z=surface_z)
    s = run_stage(SEED, env, np.array(x[:3]), np.array(x[3:]), MOVING, t=t)
    ref = fluid_terms(SEED, env, s["Tw"], s["v"], t)
    scale = max(np.abs(ref["terms"]).max(), 1.0)
    np.testing.assert_allclose(s["FT"], ref["terms"], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(s["FT"].sum(axis=1), s["fext"], rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(s["Iadd"], ref["Iadd"], rtol=0, atol=1e-12)


def test_fluid_inertia_is_the_stages_wetted_added_mass():
    env = ENVS["surface cutting links"]
    for q, qd in _states(3, 4, seed=2):
        s = run_stage(SEED, env, q, qd)
        FB = pack_fluid(SEED, env)
        Iadd = np.zeros((3, 6, 6))
        assert fluid_inertia(FB, s["parent"], s["B"], s["R"], s["p"], Iadd, field_switch(FB))
        np.testing.assert_array_equal(Iadd, s["Iadd"])
    FB = pack_fluid(SEED, SEA)
    assert field_switch(FB) is None
    assert not fluid_inertia(FB, s["parent"], s["B"], s["R"], s["p"], Iadd, None)


def test_constant_added_mass_is_folded_only_outside_field_mode():
    MA = constant_added_mass(SEED, SEA)
    assert MA.shape == (3, 6, 6) and MA[2, 4, 4] > 0.1  # kg: the forearm's transverse added mass
    np.testing.assert_array_equal(MA, np.swapaxes(MA, 1, 2))
    assert constant_added_mass(SEED, ENVS["waves"]) is None
    assert constant_added_mass(SEED, SEA.with_(added_mass=False)) is None
    assert constant_added_mass(SEED, None) is None


def test_vacuum_and_no_fluid_do_nothing():
    s = run_stage(SEED, ENVS["current"], [0.3, -0.7, 0.2], [0.5, 0.4, -0.3])
    for FB in (NO_FLUID, pack_fluid(SEED, None), pack_fluid(SEED, SEA.with_(density=0.0))):
        fext, Iadd = np.ones((3, 6)), np.ones((3, 6, 6))
        FT, FP = np.ones((3, NTERMS, 6)), np.ones((3, NPOWER))
        args = (s["parent"], s["B"], s["R"], s["p"], s["v"], s["g"], fext, Iadd, True, FT, FP)
        assert field_switch(FB) is None
        assert not fluid_stage(FB, *args, None)
        assert (fext == 1).all() and (Iadd == 1).all() and (FT == 1).all() and (FP == 1).all()


def test_pack_fluid_is_fresh_per_call_and_cached_per_model():
    a, b = pack_fluid(SEED, SEA), pack_fluid(SEED, SEA)
    assert a is not b and a.flags.writeable
    np.testing.assert_array_equal(a, b)
    fl = fluid_model(a)
    fl.REMAX[:] = 7.0
    assert (fluid_model(pack_fluid(SEED, SEA)).REMAX == 0.0).all()
    P = SEED.packed
    np.testing.assert_allclose(fl.rhoV, SEA.density * P.volume, rtol=1e-15)
    np.testing.assert_array_equal(fl.cob, P.cob)
    assert fl.seg1[-1] == P.seg_link.shape[0]


# ------------------------------------------------- item 6: a link cut by the free surface
#: a current that exists only at and above the still surface: zero from 1 mm depth down
AIR_ONLY = {"kind": "table", "depth": [0.0, 0.001], "factor": [1.0, 0.0]}


@pytest.mark.parametrize("qd", [(0.0, 0.0, 0.0), (0.5, -0.4, 0.8)])
@pytest.mark.parametrize("current", [(0.5, 0.0, 0.0), (0.3, 0.2, 0.0)])
def test_a_current_above_the_water_does_not_act_on_a_partly_wet_forearm(qd, current):
    """The surface leaves the seed forearm's lower quarter wet, so its whole segment's centre
    is in the air, where the current blows; the water is still, so the stage's wrench is still
    water's (the velocity terms take the flow at the wetted part's centre)."""
    q = np.array([0.3, -0.7, 0.2])
    T = chain_frames(SEED, q[None])[1][0, 2]
    a, b = T[:3, :3] @ [-0.35, 0.0, 0.0] + T[:3, 3], T[:3, 3]  # the forearm's axis
    z = a[2] + 0.75 * (b[2] - a[2])
    still = SEA.with_(surface_z=z, depth=20.0)
    air = still.with_(current=current, current_profile=AIR_ONLY)
    centre = 0.5 * (a + b)
    assert centre[2] > z
    np.testing.assert_allclose(air.flow_velocity(centre, 0.0), current, rtol=0, atol=1e-15)
    s_still, s_air = run_stage(SEED, still, q, qd), run_stage(SEED, air, q, qd)
    assert np.abs(s_still["FT"][2]).max() > 0.1  # the forearm is in the water
    np.testing.assert_allclose(s_air["fext"], s_still["fext"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(s_air["FT"], s_still["FT"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(s_air["Iadd"], s_still["Iadd"], rtol=0, atol=1e-15)


# the override rod: L, D, the override's volume factor and its offset from the segment centroid
L, D = 0.6, 0.05
V_FACTOR = 1.5
OFFSET = np.array([0.04, 0.01, 0.03])
ROD = rod(
    L, D, cd=None,
    buoyancy_volume=V_FACTOR * math.pi * D**2 / 4 * L,
    buoyancy_center=(np.array([L / 2, 0.0, 0.0]) + OFFSET).tolist(),
)  # fmt: skip
S_ROD = link_motion_subspace(int(ROD.packed.joint_type[0]), ROD.packed.B[0])


def _rod_buoyancy_reference(q: float, surface_z: float, strips: int = 200_000) -> float:
    """The joint torque (N·m) against the override rod's buoyancy at angle q under the still
    surface, strip theory with NumPy: V_wet and the centroid of the wet strips; the override
    scaled by V_wet / V_cylinder at that centroid + (override − cylinder centroid)."""
    e = np.array([math.cos(q), 0.0, -math.sin(q)])  # the link's x axis in the world (R_y(q))
    ez = np.array([math.sin(q), 0.0, math.cos(q)])
    ey = np.array([0.0, 1.0, 0.0])
    s = (np.arange(strips) + 0.5) * (L / strips)
    wet = s * e[2] < surface_z
    if not wet.any():
        return 0.0
    v_wet = math.pi * D**2 / 4 * (L / strips) * wet.sum()
    c_link = np.array([s[wet].mean(), 0.0, 0.0]) + OFFSET
    c = c_link[0] * e + c_link[1] * ey + c_link[2] * ez
    return c[0] * SEA.density * 9.81 * V_FACTOR * v_wet


def _rod_fluid_torque(q: float, qd: float, env, term: int | None = T_BUOYANCY) -> float:
    """−Sᵀ of the stage's wrench on the rod (a term, or all with term None): what the joint
    holds against it."""
    s = run_stage(ROD, env, [q], [qd])
    f = s["fext"][0] if term is None else s["FT"][0, term]
    return float(-S_ROD @ f)


@pytest.mark.parametrize("frac", [0.1, 0.4, 0.75, 0.97])
def test_override_buoyancy_of_a_partly_wet_link_equals_a_strip_theory_reference(frac):
    q = math.radians(40.0)
    z = -L * math.sin(q) * (1.0 - frac)
    ref = _rod_buoyancy_reference(q, z)
    assert _rod_fluid_torque(q, 0.0, SEA.with_(surface_z=z)) == pytest.approx(ref, rel=1e-4)


def test_override_buoyancy_is_continuous_as_the_link_goes_under():
    """The surface swept up past the rod's top end (the joint, z = 0): the stage's torque
    steps there no more than nearby, and fully wet it is the uniform path's (the override)."""
    q, qd, h = math.radians(40.0), 0.8, 1e-4
    zs = np.arange(-200, 201) * h + 0.5 * h
    tau = np.array([_rod_fluid_torque(q, qd, SEA.with_(surface_z=z), None) for z in zs])
    steps = np.abs(np.diff(tau))
    k = int(np.searchsorted(zs, 0.0)) - 1
    assert zs[k] < 0.0 < zs[k + 1]
    neighbours = np.concatenate([steps[k - 20 : k], steps[k + 1 : k + 21]])
    slope = SEA.density * 9.81 * V_FACTOR * math.pi * D**2 / 4 * L / math.sin(q)
    assert steps[k] <= 2.0 * neighbours.max() + 1e-12
    assert steps[k] < slope * h
    lever = OFFSET[0] * math.cos(q) + OFFSET[2] * math.sin(q)
    assert SEA.density * 9.81 * V_FACTOR * math.pi * D**2 / 4 * L * lever > 100 * slope * h
    assert tau[-1] == pytest.approx(_rod_fluid_torque(q, qd, SEA, None), rel=0, abs=1e-12)


@pytest.mark.parametrize("munk", [True, False])
def test_hydrodynamics_doc_stage_worked_example(munk):
    """docs/hydrodynamics.md, "The fluid stage": a rod at rest, axis horizontal, in a current
    at 30° to it: T_ADDED_MASS_CORIOLIS is the Munk couple ρπr²L U² sin θ cos θ = 0.130849
    N·m, normal to the axis and the current; zero with the Munk moment off."""
    from hydroarm.hydro.stage_nb import T_ADDED_MASS_CORIOLIS

    th = math.radians(30.0)
    s = run_stage(rod(L, D, cd=None), SEA, [0.0], [0.0])
    R = s["Tw"][0, :3, :3]
    e = R @ [1.0, 0.0, 0.0]  # the axis, world
    assert abs(e[2]) < 1e-15
    u_w = 0.5 * (math.cos(th) * e + math.sin(th) * np.cross([0.0, 0.0, 1.0], e))
    env = SEA.with_(current=tuple(u_w), munk_moment=munk)
    f = run_stage(rod(L, D, cd=None), env, [0.0], [0.0])["FT"][0, T_ADDED_MASS_CORIOLIS]
    np.testing.assert_allclose(f[3:], 0.0, atol=1e-15)
    if not munk:
        np.testing.assert_allclose(f, 0.0, atol=1e-15)
        return
    couple = R @ f[:3]
    assert np.linalg.norm(couple) == pytest.approx(
        SEA.density * math.pi * (D / 2) ** 2 * L * 0.25 * math.sin(th) * math.cos(th), rel=1e-12
    )
    assert round(float(np.linalg.norm(couple)), 6) == 0.130849
    assert abs(couple @ e) < 1e-14 and abs(couple @ u_w) < 1e-14


@pytest.mark.parametrize("world", [True, False])
def test_link_poses_follow_the_parent_indices_of_a_tree(world):
    """link_poses composes ^{λ(i)}T_i along parent indices (a branched tree here, not i − 1),
    from the vehicle's pose in the base row (world) or the mounting frame."""
    from hydroarm.hydro.stage_nb import link_poses
    from hydroarm.spatial import rpy_to_matrix

    rng = np.random.default_rng(4)
    parent = np.array([-1.0, 0.0, 0.0, 1.0, -1.0, 2.0, 3.0])
    n = parent.shape[0]
    R = np.array([rpy_to_matrix(rng.uniform(-np.pi, np.pi, 3)) for _ in range(n)])
    p = rng.normal(size=(n, 3))
    base = np.zeros(BASE_LEN)
    Rv = rpy_to_matrix((0.3, -0.2, 1.1))
    base[B_RV : B_RV + 9], base[B_PV : B_PV + 3] = Rv.ravel(), (1.0, -2.0, 0.5)
    Rw, pw = np.zeros((n, 3, 3)), np.zeros((n, 3))
    link_poses(parent, R, p, base, world, Rw, pw)
    T = {-1: np.eye(4)}
    if world:
        T[-1][:3, :3], T[-1][:3, 3] = Rv, base[B_PV : B_PV + 3]
    for i in range(n):
        Ti = np.eye(4)
        Ti[:3, :3], Ti[:3, 3] = R[i], p[i]
        T[i] = T[int(parent[i])] @ Ti
        np.testing.assert_allclose(Rw[i], T[i][:3, :3], rtol=0, atol=1e-14)
        np.testing.assert_allclose(pw[i], T[i][:3, 3], rtol=0, atol=1e-14)


# ------------------------------------- the breakdown (plant/breakdown.py) against the reference
BREAKDOWN_ENVS = (
    "current",
    "ramped current",
    "current, no Munk moment",
    "surface cutting links",
    "surface, waves, profile, no Munk",
)


@pytest.mark.parametrize("env_name", BREAKDOWN_ENVS)
@pytest.mark.parametrize("model_name", ["seed", "random 4"])
def test_breakdown_fluid_parts_and_powers_equal_the_reference(model_name, env_name):
    """hydro_breakdown's fluid parts are the reference's terms projected onto the joints
    (−buoyancy, −added-mass Coriolis, −fluid acceleration, −drag; added mass M a with the
    constant or the wetted M_A of the reference) and breakdown_and_power's powers its powers
    summed over the links, on a moving base: the breakdown reads the stage's terms, so this
    is what keeps it tied to formulas independent of the stage."""
    model, env = MODELS[model_name], ENVS[env_name]
    n = model.dof
    rng = np.random.default_rng(17)
    Q, QD, QDD = rng.uniform(-1.5, 1.5, (3, 4, n))
    ts = np.array([0.1, 0.7, 1.3, 2.2])
    parts, power = breakdown_and_power(model, Q, QD, QDD, env, base=MOVING, t=ts)
    A = hydroarm.inverse_dynamics_details(model, Q, QD, QDD, env, MOVING, ts).link_acceleration
    MA = added_mass_matrices(model, env.density) if env.added_mass else np.zeros((n, 6, 6))
    fw = {name: np.zeros((4, n, 6)) for name in (*TERMS, "added_mass")}
    powers = np.zeros((4, 3))
    for k in range(4):
        s = run_stage(model, env, Q[k], QD[k], MOVING, t=ts[k])
        ref = fluid_terms(model, env, s["Tw"], s["v"], ts[k])
        for j, name in enumerate(TERMS):
            fw[name][k] = ref["terms"][:, j]
        M = MA if ref["Iadd"] is None else ref["Iadd"]
        fw["added_mass"][k] = np.einsum("nij,nj->ni", M, A[k])
        powers[k] = ref["powers"].sum(axis=0)
    Fj, Tall = chain_frames(model, Q)
    want = {
        "buoyancy": project(model, Fj, Tall, -fw["buoyancy"]),
        "added_mass": project(model, Fj, Tall, fw["added_mass"]),
        "added_mass_coriolis": project(model, Fj, Tall, -fw["added_mass_coriolis"]),
        "fluid_acceleration": project(model, Fj, Tall, -fw["fluid_acceleration"]),
        "drag": project(model, Fj, Tall, -fw["drag"]),
    }
    scale = max(np.abs(w).max() for w in want.values())
    assert scale > 0.1  # N·m: the fluid acts
    for name, w in want.items():
        got = getattr(parts, name)
        np.testing.assert_allclose(got, w, rtol=0, atol=1e-11 * scale, err_msg=name)
    got = np.column_stack([power.dissipation, power.flow, power.munk])
    pscale = max(np.abs(powers).max(), 1e-3)
    np.testing.assert_allclose(got, powers, rtol=0, atol=1e-11 * pscale)


def test_field_switch_compiles_the_field_path_only_for_field_mode():
    """field_switch(FB) is np.True_ exactly for a fluid in field mode, and a stage compiled
    without the field path (field None) refuses a field-mode FB with NaN instead of computing
    the uniform-flow answer (the public API's finiteness checks then raise)."""
    assert field_switch(pack_fluid(SEED, ENVS["waves"])) is np.True_
    assert field_switch(pack_fluid(SEED, ENVS["surface cutting links"])) is np.True_
    for env in (None, SEA, ENVS["current"], SEA.with_(density=0.0)):
        assert field_switch(pack_fluid(SEED, env)) is None
    s = run_stage(SEED, ENVS["waves"], [0.3, -0.7, 0.2], [0.5, 0.4, -0.3])
    FB = pack_fluid(SEED, ENVS["waves"])
    fext, Iadd = np.zeros((3, 6)), np.zeros((3, 6, 6))
    FT, FP = np.zeros((3, NTERMS, 6)), np.zeros((3, NPOWER))
    args = (s["parent"], s["B"], s["R"], s["p"], s["v"], s["g"], fext, Iadd, False, FT, FP)
    assert fluid_stage(FB, *args, None)
    assert np.isnan(fext[0, 0])
    assert fluid_inertia(FB, s["parent"], s["B"], s["R"], s["p"], Iadd, None)
    assert np.isnan(Iadd[0, 0, 0])
