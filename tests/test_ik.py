"""Inverse kinematics: the closed form (every branch, labels, limits, reach, singular cases),
the numeric solver on random arms, their agreement, bad input, and the documented numbers."""

from __future__ import annotations

import dataclasses
import math
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import hydroarm
from hydroarm.errors import HydroarmError
from hydroarm.kinematics.fk import fk, link_poses
from hydroarm.kinematics.ik import IKSolution, UnreachableError, ik
from hydroarm.kinematics.ik_closed_form import ypp_geometry
from hydroarm.kinematics.ik_numeric import reach_bound
from hydroarm.kinematics.jacobian import jacobian
from hydroarm.model.build import build_model
from hydroarm.model.builtin import builtin_path
from hydroarm.model.random import random_model
from hydroarm.spatial import rot_x, rot_z
from hydroarm.validation import InputError

SEED = hydroarm.load_model("seed")
SEED_LIMITS = np.deg2rad([180.0, 135.0, 150.0])
DOC = Path(__file__).resolve().parent.parent / "docs" / "inverse-kinematics.md"
SHOULDER = np.array([0.0, 0.0, 0.1])
FOUR = {"front/elbow-up", "front/elbow-down", "back/elbow-up", "back/elbow-down"}


def pos(model, q) -> np.ndarray:
    return fk(model, q)[:3, 3]


def angle_gap(model, a, b) -> float:
    """Largest per-joint difference, revolute angles mod 2π."""
    d = np.asarray(a) - np.asarray(b)
    rev = np.array([j.type == "revolute" for j in model.joints])
    return float(np.max(np.where(rev, np.abs((d + np.pi) % (2 * np.pi) - np.pi), np.abs(d))))


def within_limits(model, q) -> bool:
    P = model.packed
    return bool(np.all(q >= P.q_lower) and np.all(q <= P.q_upper))


def conditioning(model, q) -> float:
    """σ_min/σ_max of the tool's position Jacobian."""
    sv = np.linalg.svd(jacobian(model, q, point=model.tool[:3, 3])[3:], compute_uv=False)
    return sv[-1] / sv[0]


def seed_raw() -> dict:
    return tomllib.loads(builtin_path("seed").read_text())


def ypp_raw(seed: int, conv: str = "dh", limits=None) -> dict:
    """A random yaw-pitch-pitch arm: α1 = ±90°, α2 ∈ {0, 180°}, every other DH number, the
    base and the tool random (shoulder offset a1, lateral offsets d2, d3, tool off-plane)."""
    rng = np.random.default_rng(seed)
    u = rng.uniform
    dh = [
        {"d": u(-0.3, 0.3), "a": u(-0.2, 0.2), "alpha": float(rng.choice([1, -1]) * np.pi / 2)},
        {"d": u(-0.2, 0.2), "a": u(0.15, 0.5), "alpha": float(rng.choice([0.0, np.pi]))},
        {"d": u(-0.2, 0.2), "a": u(0.15, 0.5), "alpha": u(-np.pi, np.pi)},
    ]
    links = []
    for i, p in enumerate(dh):
        p["theta"] = u(-np.pi, np.pi)
        joint = {"name": f"j{i + 1}", conv: {k: float(v) for k, v in p.items()}}
        if limits is not None:
            joint["limits"] = {"lower": limits[i][0], "upper": limits[i][1]}
        links.append({"name": f"l{i + 1}", "mass": 1.0, "joint": joint})
    return {
        "name": f"ypp{seed}",
        "links": links,
        "base": {"xyz": u(-0.3, 0.3, 3).tolist(), "rpy": u(-np.pi, np.pi, 3).tolist()},
        "tool": {"xyz": u(-0.1, 0.1, 3).tolist(), "rpy": u(-np.pi, np.pi, 3).tolist()},
    }


def seed_q():
    return st.tuples(*(st.floats(-lim, lim) for lim in SEED_LIMITS)).map(np.array)


# ---------------------------------------------------------------- closed form: round trips


@settings(max_examples=150, deadline=None)
@given(seed_q())
def test_closed_form_round_trip_on_the_seed_arm(q):
    p = pos(SEED, q)
    sols = ik(SEED, p)
    assert 1 <= len(sols) <= 4
    assert len({s.branch for s in sols}) == len(sols)
    for s in sols:
        err = np.linalg.norm(pos(SEED, s.q) - p)
        assert err <= 1e-9
        assert abs(s.residual - err) <= 1e-15
        assert s.success and s.iterations == 0
        assert within_limits(SEED, s.q)
    r = 0.4 * math.cos(q[1]) + 0.35 * math.cos(q[1] + q[2])  # distance from joint 1's axis
    near = min(angle_gap(SEED, s.q, q) for s in sols)
    if abs(q[2]) > 1e-5 and abs(r) > 1e-5:
        assert near <= 1e-7
    else:  # at (or within the collapse tolerance of) a singularity q itself may be lost
        assert near <= 1e-7 or any(s.singular for s in sols)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 10_000), st.lists(st.floats(-np.pi, np.pi), min_size=3, max_size=3))
def test_closed_form_round_trip_on_random_yaw_pitch_pitch_arms(seed, q):
    """Offsets, α2 = 180°, a base transform and an off-axis tool point: still closed form."""
    model = build_model(ypp_raw(seed))
    assert ypp_geometry(model)[0] is not None
    q = np.array(q)
    p = pos(model, q)
    sols = ik(model, p)
    assert all(s.iterations == 0 for s in sols)
    for s in sols:
        assert np.linalg.norm(pos(model, s.q) - p) <= 1e-9
    if conditioning(model, q) > 1e-4:
        assert min(angle_gap(model, s.q, q) for s in sols) <= 1e-6
    pose_sols = ik(model, fk(model, q))  # the full pose picks out q's own branch
    if conditioning(model, q) > 1e-4:
        assert len(pose_sols) == 1
        assert angle_gap(model, pose_sols[0].q, q) <= 1e-6
    assert all(s.residual <= 1e-9 for s in pose_sols)


def test_structure_detection():
    assert ypp_geometry(SEED)[0] is not None
    raw = seed_raw()
    raw["tool"] = {"xyz": [0.05, 0.02, 0.03]}  # any tool point
    raw["base"] = {"xyz": [1.0, -2.0, 0.5], "rpy_deg": [180.0, 10.0, 30.0]}
    assert ypp_geometry(build_model(raw))[0] is not None
    mdh = seed_raw()  # the seed arm in modified (Craig) DH: same geometry, same solutions
    mdh["tool"] = {"xyz": [0.35, 0.0, 0.0], "rpy_deg": [0.0, 90.0, 0.0]}
    for lk, (a, alpha, d) in zip(mdh["links"], [(0, 0, 0.1), (0, 90, 0), (0.4, 0, 0)], strict=True):
        lk["joint"].pop("dh")
        lk["joint"]["mdh"] = {"a": a, "alpha_deg": alpha, "d": d}
    mdh = build_model(mdh)
    assert np.allclose(fk(mdh, [0.3, 0.4, 0.5]), fk(SEED, [0.3, 0.4, 0.5]), atol=1e-15)
    assert ypp_geometry(mdh)[0] is not None
    for x, y in zip(ik(mdh, [0.1, 0.05, 0.75]), ik(SEED, [0.1, 0.05, 0.75]), strict=True):
        assert x.branch == y.branch and angle_gap(SEED, x.q, y.q) <= 1e-12
    generic, why = ypp_geometry(random_model(3, 5, prismatic=0.0))
    assert generic is None and "axis" in why
    six, why = ypp_geometry(random_model(6, 1, prismatic=0.0))
    assert six is None and "6 joints" in why
    raw = seed_raw()
    raw["links"][2]["joint"]["dh"]["alpha_deg"] = 0.0
    raw["links"][1]["joint"]["dh"]["alpha_deg"] = 20.0  # joint 3 no longer parallel to 2
    g, why = ypp_geometry(build_model(raw))
    assert g is None and "joint 3's axis is at 20° to joint 2's" in why
    with pytest.raises(InputError, match="no closed-form IK .* not perpendicular|not parallel"):
        ik(random_model(3, 5, prismatic=0.0), [0.1, 0.1, 0.1], method="closed-form")


def test_urdf_round_trip_keeps_the_closed_form(tmp_path):
    """The rule is geometric: the seed arm written as URDF origins is still yaw-pitch-pitch."""
    path = tmp_path / "seed.urdf"
    hydroarm.export_urdf("seed", path)
    urdf = hydroarm.load_model(path)
    assert {j.convention for j in urdf.joints} == {"origin"}
    p = [0.1, 0.05, 0.75]
    a, b = ik(SEED, p), ik(urdf, p)
    assert [s.branch for s in a] == [s.branch for s in b]
    for x, y in zip(a, b, strict=True):
        assert angle_gap(SEED, x.q, y.q) <= 1e-9


# ---------------------------------------------------------------- branches and labels


def test_all_four_branches_for_a_generic_target():
    p = np.array([0.1, 0.05, 0.75])
    sols = ik(SEED, p)
    assert [s.branch for s in sols] == [
        "front/elbow-up",
        "front/elbow-down",
        "back/elbow-up",
        "back/elbow-down",
    ]
    qs = np.array([s.q for s in sols])
    assert min(angle_gap(SEED, qs[i], qs[j]) for i in range(4) for j in range(i)) > 0.1
    for s in sols:
        assert np.linalg.norm(pos(SEED, s.q) - p) <= 1e-12
        assert not s.singular


@settings(max_examples=60, deadline=None)
@given(seed_q())
def test_branch_labels_mean_what_they_say(q):
    """front: q1 points at the target; elbow-up: the elbow above the shoulder-target line."""
    p = pos(SEED, q)
    h = np.hypot(p[0], p[1])
    assume(h > 1e-3 and abs(math.sin(q[2])) > 1e-3)
    for s in ik(SEED, p, limits=False):
        shoulder, elbow = s.branch.split("/")
        toward = (math.cos(s.q[0]) * p[0] + math.sin(s.q[0]) * p[1]) > 0
        assert toward == (shoulder == "front")
        E = link_poses(SEED, s.q)[1, :3, 3]  # frame 2's origin: the elbow (joint 3's axis)
        e = np.array([(E[0] * p[0] + E[1] * p[1]) / h, E[2]]) - [0.0, 0.1]
        t = np.array([h, p[2] - 0.1])  # target from the shoulder, horizontal axis towards it
        assert (t[0] * e[1] - t[1] * e[0] > 0) == (elbow == "elbow-up")


def test_q0_orders_the_solutions_and_picks_the_representative():
    p = [0.1, 0.05, 0.75]
    q0 = np.array([-2.6, 2.2, -1.0])
    sols = ik(SEED, p, q0=q0)
    assert sols[0].branch == "back/elbow-down"
    d = [np.linalg.norm(s.q - q0) for s in sols]
    assert d == sorted(d)
    raw = ypp_raw(0, limits=[(-4 * np.pi, 4 * np.pi)] * 3)
    model = build_model(raw)
    q = np.array([0.3, 0.2, 0.1])
    near = ik(model, pos(model, q), q0=q + 2 * np.pi)[0]
    assert np.allclose(near.q, q + 2 * np.pi, atol=1e-6)


# ---------------------------------------------------------------- joint limits


def test_joint_limit_filtering():
    p = [0.2, 0.1, 0.7]
    every = ik(SEED, p, limits=False)
    kept = ik(SEED, p)
    assert {s.branch for s in every} == FOUR
    assert {s.branch for s in kept} == FOUR - {"back/elbow-down"}
    dropped = next(s for s in every if s.branch == "back/elbow-down")
    assert dropped.q[1] > SEED_LIMITS[1]
    assert all(within_limits(SEED, s.q) for s in kept)


@settings(max_examples=60, deadline=None)
@given(seed_q())
def test_limits_keep_exactly_the_solutions_inside_them(q):
    p = pos(SEED, q)
    every = ik(SEED, p, limits=False)
    kept = {s.branch for s in ik(SEED, p)}
    inside = {s.branch for s in every if np.all(np.abs(s.q) <= SEED_LIMITS + 1e-10)}
    assert kept == inside


def test_every_solution_outside_the_limits_raises():
    with pytest.raises(UnreachableError, match="reachable, but every solution violates") as ei:
        ik(SEED, [0.1, 0.0, 0.1])  # 0.1 m from the shoulder: the elbow must fold past 150°
    assert "q3 = " in str(ei.value) and "outside [-150°, 150°]" in str(ei.value)
    assert ei.value.distance is None
    assert len(ik(SEED, [0.1, 0.0, 0.1], limits=False)) == 4


def test_angles_are_wrapped_into_the_limits():
    model = build_model(ypp_raw(11, limits=[(0.0, 2 * np.pi), (-np.pi, np.pi), (-np.pi, np.pi)]))
    for q in ([-2.0, 0.5, 0.5], [-0.1, -0.4, 1.0], [3.0, 1.0, -2.0]):
        for s in ik(model, pos(model, q), limits=True):
            assert 0.0 <= s.q[0] <= 2 * np.pi and np.all(np.abs(s.q[1:]) <= np.pi)


# ---------------------------------------------------------------- reach


@settings(max_examples=60, deadline=None)
@given(
    st.floats(0.75 + 1e-6, 3.0),
    st.floats(-np.pi, np.pi),
    st.floats(-np.pi / 2, np.pi / 2),
)
def test_too_far_raises_with_the_exact_distance(d, az, el):
    p = SHOULDER + d * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    with pytest.raises(UnreachableError, match="beyond the reach of 0.75 m") as ei:
        ik(SEED, p)
    assert ei.value.distance == pytest.approx(d - 0.75, abs=1e-12)
    assert f"{d - 0.75:.6g} m beyond" in str(ei.value)


@settings(max_examples=60, deadline=None)
@given(st.floats(0.0, 0.05 - 1e-6), st.floats(-np.pi, np.pi), st.floats(-np.pi / 2, np.pi / 2))
def test_inner_sphere_raises_with_the_exact_distance(d, az, el):
    p = SHOULDER + d * np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    with pytest.raises(UnreachableError, match="inside the unreachable inner sphere") as ei:
        ik(SEED, p)
    assert "of radius 0.05 m" in str(ei.value)
    # exact, up to the 1e-12 m within which a target counts as on joint 1's axis
    assert ei.value.distance == pytest.approx(0.05 - d, abs=2e-12)


def test_unreachable_error_type_and_messages():
    assert issubclass(UnreachableError, HydroarmError) and issubclass(UnreachableError, ValueError)
    with pytest.raises(ValueError, match=r"target is 0\.25 m beyond the reach of 0\.75 m"):
        ik(SEED, [1.0, 0.0, 0.1])
    # the numeric method proves only the link-length bound: 0.85 m from joint 1's origin
    assert reach_bound(SEED)[1] == pytest.approx(0.85)
    with pytest.raises(UnreachableError, match="beyond the reach of 0.85 m") as ei:
        ik(SEED, [1.2, 0.0, 0.0], method="numeric")
    assert ei.value.distance == pytest.approx(0.35)


def test_a_target_just_outside_within_tol_is_solved_on_the_boundary():
    p = SHOULDER + np.array([0.75 + 5e-10, 0.0, 0.0])
    sols = ik(SEED, p)
    assert [s.branch for s in sols] == ["front/elbow-straight"]
    assert sols[0].singular and sols[0].success and sols[0].residual <= 1e-9
    with pytest.raises(UnreachableError):
        ik(SEED, p, tol=1e-10)


def test_lateral_offset_cylinder_is_unreachable():
    raw = seed_raw()
    raw["links"][1]["joint"]["dh"]["d"] = 0.1  # the arm plane 0.1 m off joint 1's axis
    model = build_model(raw)
    g, _ = ypp_geometry(model)
    assert abs(abs(g.w) - 0.1) < 1e-12
    with pytest.raises(UnreachableError, match="from joint 1's axis") as ei:
        ik(model, [0.03, 0.04, 0.3])
    assert ei.value.distance == pytest.approx(0.05)
    sols = ik(model, [0.3, 0.2, 0.3])
    assert len(sols) >= 2 and all(s.residual < 1e-12 for s in sols)


# ---------------------------------------------------------------- singular cases


def test_target_on_the_joint_1_axis():
    sols = ik(SEED, [0.0, 0.0, 0.7])
    assert [s.branch for s in sols] == ["axis/elbow-up", "axis/elbow-down"]
    assert all(s.singular and s.q[0] == 0.0 for s in sols)
    for s in sols:
        assert np.linalg.norm(pos(SEED, s.q) - [0, 0, 0.7]) <= 1e-12
    sols = ik(SEED, [0.0, 0.0, 0.7], q0=[0.7, 1.0, 1.0])
    assert all(s.q[0] == 0.7 for s in sols)
    (up,) = ik(SEED, [0.0, 0.0, 0.85])  # straight up: one solution
    assert up.branch == "axis/elbow-straight" and up.singular
    assert np.allclose(up.q, [0.0, np.pi / 2, 0.0], atol=1e-12)


def test_on_axis_pose_target_takes_q1_from_the_orientation():
    q3 = 0.9  # q2 such that a2 cos q2 + a3 cos(q2 + q3) = 0: the tool on joint 1's axis
    q = np.array([0.7, math.atan2(0.4 + 0.35 * math.cos(q3), 0.35 * math.sin(q3)), q3])
    assert np.hypot(*pos(SEED, q)[:2]) < 1e-12
    sols = ik(SEED, fk(SEED, q))
    assert len(sols) == 1 and sols[0].singular
    assert angle_gap(SEED, sols[0].q, q) <= 1e-9


def test_stretched_elbow_collapses_to_one_solution_per_shoulder():
    p = pos(SEED, [0.4, 0.3, 0.0])
    sols = ik(SEED, p, limits=False)
    assert [s.branch for s in sols] == ["front/elbow-straight", "back/elbow-straight"]
    assert all(s.singular for s in sols)
    assert angle_gap(SEED, sols[0].q, [0.4, 0.3, 0.0]) <= 1e-7
    assert [s.branch for s in ik(SEED, p)] == ["front/elbow-straight"]  # back: q2 = 162.8°


# ---------------------------------------------------------------- full pose on the 3-DOF arm


@settings(max_examples=60, deadline=None)
@given(seed_q())
def test_pose_target_on_the_seed_arm(q):
    assume(conditioning(SEED, q) > 1e-4)
    T = fk(SEED, q)
    sols = ik(SEED, T)
    assert len(sols) == 1 and sols[0].residual <= 1e-9
    assert angle_gap(SEED, sols[0].q, q) <= 1e-7
    bad = T.copy()
    bad[:3, :3] = T[:3, :3] @ rot_x(0.2)
    with pytest.raises(UnreachableError, match="not the orientation"):
        ik(SEED, bad)


# ---------------------------------------------------------------- numeric


@pytest.mark.parametrize("seed", range(6))
def test_numeric_reaches_random_six_joint_targets(seed):
    model = random_model(6, seed, prismatic=0.0)
    rng = np.random.default_rng(1000 + seed)
    P = model.packed
    q = rng.uniform(P.q_lower, P.q_upper)
    T = fk(model, q)
    for target in (T[:3, 3], T):
        sols = ik(model, target)  # auto: not yaw-pitch-pitch, so numeric
        assert sols and all(s.branch == "numeric" and s.success for s in sols)
        for s in sols:
            assert within_limits(model, s.q)
            Tq = fk(model, s.q)
            assert np.linalg.norm(Tq[:3, 3] - T[:3, 3]) <= 1e-9
            if target.shape == (4, 4):
                assert np.max(np.abs(Tq[:3, :3] - T[:3, :3])) <= 1e-9
        qs = [s.q for s in sols]
        assert all(angle_gap(model, a, b) > 1e-6 for i, a in enumerate(qs) for b in qs[:i])


def test_numeric_from_a_good_q0_and_reproducibility():
    model = random_model(6, 2, prismatic=0.0)
    q = np.array([0.3, -0.5, 1.0, 0.2, -0.8, 0.4])
    p = pos(model, q)
    first = ik(model, p, q0=q)[0]
    assert first.iterations == 0 and np.allclose(first.q, q)
    start = q + 0.05
    a = ik(model, p, q0=start, seed=3, restarts=4)
    b = ik(model, p, q0=start, seed=3, restarts=4)
    assert [s.q.tolist() for s in a] == [s.q.tolist() for s in b]
    assert all(s.success for s in a)
    d = [np.linalg.norm((s.q - start + np.pi) % (2 * np.pi) - np.pi) for s in a]
    assert d == sorted(d)


def test_numeric_agrees_with_the_closed_form_on_the_seed_arm():
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = rng.uniform(-SEED_LIMITS, SEED_LIMITS)
        p = pos(SEED, q)
        closed = ik(SEED, p, method="closed-form")
        numeric = ik(SEED, p, method="numeric")
        assert numeric and all(s.success for s in numeric)
        for s in numeric:
            assert min(angle_gap(SEED, s.q, c.q) for c in closed) <= 1e-6
    p = [0.1, 0.05, 0.75]
    numeric = ik(SEED, p, method="numeric")
    assert len(numeric) == 4  # all four branches found from the restarts
    closed = ik(SEED, p)
    for c in closed:
        assert min(angle_gap(SEED, s.q, c.q) for s in numeric) <= 1e-6


def test_numeric_failure_is_reported_not_raised():
    T = fk(SEED, [0.3, 0.4, 0.5])
    T[:3, :3] = T[:3, :3] @ rot_z(0.3)  # an orientation the 3-joint arm cannot take there
    (best,) = ik(SEED, T, method="numeric", restarts=4)
    assert not best.success and best.residual > 1e-3
    assert np.all(np.isfinite(best.q)) and np.isfinite(best.residual)


def test_numeric_respects_limits_and_singular_flag():
    sols = ik(SEED, [0.0, 0.0, 0.85], method="numeric")
    assert all(s.success for s in sols)
    assert any(s.singular for s in sols)  # straight up on the axis
    tight = random_model(4, 9, prismatic=0.5)
    q = (tight.packed.q_lower + tight.packed.q_upper) / 2
    for s in ik(tight, pos(tight, q)):
        assert within_limits(tight, s.q)


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("target", "needle"),
    [
        ([1.0, 2.0], r"shape \(3,\) .* got shape \(2,\)"),
        (np.zeros((4, 3)), r"got shape \(4, 3\)"),
        ([np.nan, 0.0, 0.0], r"target\[0\] is nan"),
        ([0.0, np.inf, 0.0], r"target\[1\] is inf"),
        ("abc", "3-vector"),
        (np.diag([1.0, 1.0, 1.0, 2.0]), "last row"),
        (np.diag([2.0, 1.0, 1.0, 1.0]), "not a proper rotation"),
        (np.diag([-1.0, 1.0, 1.0, 1.0]), "not a proper rotation"),
    ],
)
def test_bad_targets_give_clear_errors(target, needle):
    with pytest.raises(InputError, match=needle):
        ik(SEED, target)


def test_nan_in_a_pose_target():
    T = np.eye(4)
    T[1, 3] = np.nan
    with pytest.raises(InputError, match=r"target\[1, 3\] is nan"):
        ik(SEED, T)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"method": "magic"}, "method must be one of"),
        ({"tol": 0.0}, "tol must be a positive"),
        ({"tol": float("nan")}, "tol must be a positive"),
        ({"max_iter": 0}, "max_iter must be an integer"),
        ({"restarts": -1}, "restarts must be an integer"),
        ({"seed": 1.5}, "seed must be an integer"),
        ({"q0": [0.0, 0.0]}, r"q0 must have shape \(3,\)"),
        ({"q0": [0.0, np.nan, 0.0]}, r"q0\[1\] is nan"),
        ({"q0": np.zeros((2, 3))}, "one configuration"),
    ],
)
def test_bad_options_give_clear_errors(kwargs, needle):
    with pytest.raises(InputError, match=needle):
        ik(SEED, [0.1, 0.05, 0.75], **kwargs)


def test_solution_is_frozen():
    s = ik(SEED, [0.1, 0.05, 0.75])[0]
    assert isinstance(s, IKSolution)
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.branch = "x"  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        s.q[0] = 1.0


def test_model_by_name():
    assert [s.branch for s in ik("seed", [0.1, 0.05, 0.75])][0] == "front/elbow-up"


# ---------------------------------------------------------------- the documented numbers


def test_docs_worked_example():
    text = DOC.read_text()
    section = text[text.index("## Worked example") :]
    p = [float(x) for x in re.search(r"p = \(([^)]*)\) m", section).group(1).split(",")]
    rows = re.findall(
        r"^\| ((?:front|back)/elbow-(?:up|down)) \| (\S+) \| (\S+) \| (\S+) \|", section, flags=re.M
    )
    assert len(rows) == 4
    sols = {s.branch: s for s in ik(SEED, p)}
    assert set(sols) == {r[0] for r in rows}
    for branch, *q in rows:
        assert np.allclose(sols[branch].q, [float(x) for x in q], atol=5e-7), branch
    # the limits example: back/elbow-down needs q2 = 2.435781 rad (139.560°)
    assert {s.branch for s in ik(SEED, [0.2, 0.1, 0.7])} == FOUR - {"back/elbow-down"}
    every = {s.branch: s for s in ik(SEED, [0.2, 0.1, 0.7], limits=False)}
    q2 = float(re.search(r"back/elbow-down needs q₂ = (\S+) rad", section).group(1))
    assert abs(every["back/elbow-down"].q[1] - q2) < 5e-7


def test_docs_error_messages_are_the_real_ones():
    text = DOC.read_text()
    for target in ([1.0, 0.0, 0.1], [0.0, 0.0, 0.15]):
        with pytest.raises(UnreachableError) as ei:
            ik(SEED, target)
        assert f"    {ei.value}\n" in text


def test_docs_usage_snippet_runs(capsys):
    text = DOC.read_text()
    code = re.search(r"```python\n(.*?)```", text, flags=re.S).group(1)
    exec(compile(code, str(DOC), "exec"), {})
    assert "0.25" in capsys.readouterr().out
