"""Trajectories: cubic, quintic, trapezoidal (LSPB), via points, time scaling."""

from __future__ import annotations

import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import hydroarm
from hydroarm.trajectory import (
    PiecewisePolynomial,
    ScaledTrajectory,
    TrajectoryError,
    Trapezoid,
    ViaPoints,
    cubic,
    peak_acceleration,
    peak_velocity,
    quintic,
    scale_to_limits,
    time_scale_factor,
    trapezoidal,
    via_points,
)

ROOT = Path(__file__).resolve().parent.parent
PI = math.pi
Q0 = np.array([0.0, -PI / 2, 0.0])
QF = np.array([PI / 3, PI / 2, -PI / 6])

angle = st.floats(-3.0, 3.0, allow_nan=False, allow_subnormal=False)
rate = st.floats(-2.0, 2.0, allow_nan=False, allow_subnormal=False)
duration = st.floats(0.2, 20.0, allow_nan=False)
limit = st.floats(0.1, 5.0, allow_nan=False)


def joints(elements, n=3):
    return st.lists(elements, min_size=n, max_size=n).map(np.array)


def interior_times(traj, per_piece=7, margin=1e-3):
    """Times strictly inside every piece, away from the breaks by margin·(piece length)."""
    b = traj.breaks
    f = np.linspace(margin, 1.0 - margin, per_piece)
    return np.concatenate([b[j] + f * (b[j + 1] - b[j]) for j in range(b.size - 1)])


def assert_derivatives_consistent(traj, rtol=1e-6):
    """q̇ is the central difference of q, q̈ that of q̇, inside every piece."""
    t = interior_times(traj)
    h = 1e-6 * max(traj.duration, 1.0)
    s = traj.sample(t)
    sp, sm = traj.sample(t + h), traj.sample(t - h)
    fd_qd = (sp.q - sm.q) / (2 * h)
    fd_qdd = (sp.qd - sm.qd) / (2 * h)
    scale_v = 1.0 + np.abs(s.qd).max()
    scale_a = 1.0 + np.abs(s.qdd).max()
    np.testing.assert_allclose(fd_qd, s.qd, atol=rtol * scale_v * 10, rtol=0)
    np.testing.assert_allclose(fd_qdd, s.qdd, atol=rtol * scale_a * 10, rtol=0)


def assert_continuous(traj, order, eps=1e-10):
    """q (and q̇, q̈ up to ``order``) equal just left and right of every interior break."""
    t = traj.breaks[1:-1]
    e = eps * max(traj.duration, 1.0)
    left, right = traj.sample(t - e), traj.sample(t + e)
    peaks = [0.0, peak_velocity(traj).max(), peak_acceleration(traj).max()]
    for d in range(order + 1):
        # the size of the quantity over the whole trajectory: a jump would be of that order
        scale = 1.0 + peaks[d] + np.abs(left[d]).max(initial=0.0)
        np.testing.assert_allclose(left[d], right[d], atol=1e-6 * scale, rtol=0)


# --------------------------------------------------------------------------- cubic, quintic


def test_cubic_is_the_papers_eq5():
    traj = cubic(Q0, QF, 10.0)
    c = traj.coefficients
    dq = QF - Q0
    assert c.shape == (3, 4)
    np.testing.assert_allclose(c[:, 0], Q0, atol=1e-15)
    np.testing.assert_allclose(c[:, 1], 0.0, atol=1e-15)
    np.testing.assert_allclose(c[:, 2], 3 * dq / 100, rtol=1e-14)
    np.testing.assert_allclose(c[:, 3], -2 * dq / 1000, rtol=1e-14)
    assert math.isclose(c[0, 2], PI / 100, rel_tol=1e-14)
    assert math.isclose(c[0, 3], -PI / 1500, rel_tol=1e-14)
    assert math.isclose(c[1, 2], 3 * PI / 100, rel_tol=1e-14)
    assert math.isclose(c[2, 3], PI / 3000, rel_tol=1e-14)


@given(joints(angle), joints(angle), duration, joints(rate), joints(rate))
def test_cubic_boundary_conditions(q0, qf, tf, qd0, qdf):
    traj = cubic(q0, qf, tf, qd0, qdf)
    s0, s1 = traj.sample(0.0), traj.sample(tf)
    np.testing.assert_allclose(s0.q, q0, atol=1e-12)
    np.testing.assert_allclose(s1.q, qf, atol=1e-9)
    np.testing.assert_allclose(s0.qd, qd0, atol=1e-12)
    np.testing.assert_allclose(s1.qd, qdf, atol=1e-9)
    assert traj.duration == tf


@given(joints(angle), joints(angle), duration, *[joints(rate)] * 4)
def test_quintic_boundary_conditions(q0, qf, tf, qd0, qdf, qdd0, qddf):
    traj = quintic(q0, qf, tf, qd0, qdf, qdd0, qddf)
    s0, s1 = traj.sample(0.0), traj.sample(tf)
    assert traj.coefficients.shape == (3, 6)
    np.testing.assert_allclose(s0.q, q0, atol=1e-12)
    np.testing.assert_allclose(s0.qd, qd0, atol=1e-12)
    np.testing.assert_allclose(s0.qdd, qdd0, atol=1e-12)
    np.testing.assert_allclose(s1.q, qf, atol=1e-8)
    np.testing.assert_allclose(s1.qd, qdf, atol=1e-8)
    np.testing.assert_allclose(s1.qdd, qddf, atol=1e-7)


@given(joints(angle), joints(angle), duration, *[joints(rate)] * 4)
def test_polynomial_derivatives_are_consistent(q0, qf, tf, qd0, qdf, qdd0, qddf):
    assert_derivatives_consistent(cubic(q0, qf, tf, qd0, qdf))
    assert_derivatives_consistent(quintic(q0, qf, tf, qd0, qdf, qdd0, qddf))


def test_rest_to_rest_quintic_has_the_textbook_peaks():
    dq = QF - Q0
    traj = quintic(Q0, QF, 2.0)
    np.testing.assert_allclose(peak_velocity(traj), 15 / 8 * np.abs(dq) / 2.0, rtol=1e-12)
    # peak of |30 s² - 60 s³ + 30 s⁴|'' = 10√3/3 · |Δq|/tf² at s = 1/2 ∓ √3/6
    np.testing.assert_allclose(
        peak_acceleration(traj), 10 * math.sqrt(3) / 3 * np.abs(dq) / 4.0, rtol=1e-12
    )


def test_scalar_boundary_values_broadcast():
    traj = quintic(Q0, QF, 3.0, qd0=0.1, qdd0=-0.2)
    s0 = traj.sample(0.0)
    np.testing.assert_allclose(s0.qd, 0.1)
    np.testing.assert_allclose(s0.qdd, -0.2)


# --------------------------------------------------------------------------- sampling contract


def all_kinds():
    return [
        cubic(Q0, QF, 10.0),
        quintic(Q0, QF, 4.0, qd0=0.2),
        trapezoidal(Q0, QF, qd_max=2.0, qdd_max=4.0),
        trapezoidal(Q0, QF, qd_max=2.0, qdd_max=1.0),
        via_points([Q0, 0.5 * (Q0 + QF) + 0.3, QF], [0.0, 1.5, 4.0]),
        via_points([Q0, 0.5 * (Q0 + QF) + 0.3, QF], [0.0, 1.5, 4.0], method="quintic"),
        scale_to_limits(cubic(Q0, QF, 1.0), 1.0, 1.0),
    ]


@pytest.mark.parametrize("traj", all_kinds(), ids=lambda t: t.kind)
def test_sample_shapes(traj):
    n = traj.n
    s = traj.sample(0.3)
    assert all(x.shape == (n,) for x in s)
    s = traj.sample(np.float64(0.3))
    assert all(x.shape == (n,) for x in s)
    s = traj.sample(np.linspace(0.0, traj.duration, 11))
    assert all(x.shape == (11, n) for x in s)
    s = traj.sample([0.1])
    assert all(x.shape == (1, n) for x in s)
    np.testing.assert_array_equal(traj(0.3).q, traj.sample(0.3).q)


@pytest.mark.parametrize("traj", all_kinds(), ids=lambda t: t.kind)
def test_holds_end_points_outside_the_duration(traj):
    tf = traj.duration
    before = traj.sample(np.array([-5.0, -1e-9]))
    after = traj.sample(np.array([tf + 1e-9, tf + 100.0]))
    for s, t_end in ((before, 0.0), (after, tf)):
        np.testing.assert_allclose(s.q, np.tile(traj.sample(t_end).q, (2, 1)), atol=1e-12)
        np.testing.assert_array_equal(s.qd, 0.0)
        np.testing.assert_array_equal(s.qdd, 0.0)


@pytest.mark.parametrize("traj", all_kinds(), ids=lambda t: t.kind)
def test_derivatives_consistent_for_every_kind(traj):
    assert_derivatives_consistent(traj)


@pytest.mark.parametrize("traj", all_kinds(), ids=lambda t: t.kind)
def test_exact_peaks_bound_dense_samples(traj):
    t = np.linspace(0.0, traj.duration, 20001)
    s = traj.sample(t)
    pv, pa = peak_velocity(traj), peak_acceleration(traj)
    assert pv.shape == pa.shape == (traj.n,)
    assert np.all(np.abs(s.qd).max(axis=0) <= pv * (1 + 1e-12) + 1e-15)
    assert np.all(np.abs(s.qdd).max(axis=0) <= pa * (1 + 1e-12) + 1e-15)
    # dense sampling gets close to the exact peak
    np.testing.assert_allclose(np.abs(s.qd).max(axis=0), pv, rtol=1e-5)
    np.testing.assert_allclose(np.abs(s.qdd).max(axis=0), pa, rtol=2e-3)


def test_import_of_trajectory_does_not_load_scipy():
    code = "import sys, hydroarm.trajectory; print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------- trapezoid


def min_time_single(D, V, A):
    """Textbook minimum time of one joint: trapezoid if D > V²/A, else triangle."""
    return D / V + V / A if D > V * V / A else 2 * math.sqrt(D / A)


@given(joints(angle), joints(angle), joints(limit), joints(limit))
def test_trapezoid_min_time_within_limits_and_tight(q0, qf, V, A):
    D = np.abs(qf - q0)
    assume(D.max() > 1e-3)
    traj = trapezoidal(q0, qf, qd_max=V, qdd_max=A)
    assert isinstance(traj, Trapezoid)
    pv, pa = peak_velocity(traj), peak_acceleration(traj)
    assert np.all(pv <= V * (1 + 1e-9))
    assert np.all(pa <= A * (1 + 1e-9))
    # the binding joint reaches its acceleration limit, and its velocity limit unless triangular
    ia = int(np.argmax(D / A))
    assert math.isclose(pa[ia], A[ia], rel_tol=1e-9)
    if not traj.triangular:
        iv = int(np.argmax(D / V))
        assert math.isclose(pv[iv], V[iv], rel_tol=1e-9)
    # never faster than any joint alone could move; minimal among common-blend profiles
    t_single = max(min_time_single(d, v, a) for d, v, a in zip(D, V, A, strict=True))
    assert traj.duration >= t_single * (1 - 1e-9)
    with pytest.raises(TrajectoryError, match="too short"):
        trapezoidal(q0, qf, tf=traj.duration * (1 - 1e-6), qd_max=V, qdd_max=A)
    ok = trapezoidal(q0, qf, tf=traj.duration, qd_max=V, qdd_max=A)
    assert np.all(peak_velocity(ok) <= V * (1 + 1e-8))
    assert np.all(peak_acceleration(ok) <= A * (1 + 1e-8))


@given(angle, angle, limit, limit)
def test_trapezoid_single_joint_minimum_time_is_the_textbook_one(q0, qf, V, A):
    D = abs(qf - q0)
    assume(D > 1e-3)
    traj = trapezoidal([q0], [qf], qd_max=V, qdd_max=A)
    assert math.isclose(traj.duration, min_time_single(D, V, A), rel_tol=1e-12)
    if abs(D - V * V / A) > 1e-9 * D:  # at D = V²/A both shapes are the same profile
        assert traj.triangular == (D < V * V / A)


@given(joints(angle), joints(angle), joints(limit), joints(limit), st.floats(1.0, 3.0))
def test_trapezoid_given_tf_and_limits(q0, qf, V, A, stretch):
    D = np.abs(qf - q0)
    assume(D.max() > 1e-3)
    tf = trapezoidal(q0, qf, qd_max=V, qdd_max=A).duration * stretch
    traj = trapezoidal(q0, qf, tf, qd_max=V, qdd_max=A)
    assert math.isclose(traj.duration, tf, rel_tol=1e-15)
    assert np.all(peak_velocity(traj) <= V * (1 + 1e-8))
    assert np.all(peak_acceleration(traj) <= A * (1 + 1e-8))
    check_lspb(traj, q0, qf)


def check_lspb(traj, q0, qf):
    """End points, rest at both ends, C1 at every break, quadratic pieces, synchronised."""
    tf, tb = traj.duration, traj.blend_time
    assert traj.piece_coefficients.shape[2] == 3
    assert traj.piece_coefficients.shape[0] == (2 if traj.triangular else 3)
    np.testing.assert_allclose(traj.breaks[[0, 1, -2, -1]], [0.0, tb, tf - tb, tf], rtol=1e-14)
    s0, s1 = traj.sample(0.0), traj.sample(tf)
    np.testing.assert_allclose(s0.q, q0, atol=1e-12)
    np.testing.assert_allclose(s1.q, qf, atol=1e-9)
    np.testing.assert_allclose(s0.qd, 0.0, atol=1e-12)
    np.testing.assert_allclose(s1.qd, 0.0, atol=1e-9)
    assert_continuous(traj, 1)
    dq = qf - q0
    np.testing.assert_allclose(traj.velocity, dq / (tf - tb), rtol=1e-12)
    np.testing.assert_allclose(traj.acceleration, dq / ((tf - tb) * tb), rtol=1e-12)
    # every moving joint's velocity is the same shape scaled by Δq: the joints are synchronised
    t = np.linspace(0.0, tf, 101)
    qd = traj.sample(t).qd
    moving = np.abs(dq) > 1e-9
    if moving.any():
        shape = qd[:, moving] / dq[moving]
        np.testing.assert_allclose(shape, np.tile(shape[:, :1], (1, shape.shape[1])), atol=1e-9)


@given(joints(angle), joints(angle), duration)
def test_trapezoid_default_blend_from_tf(q0, qf, tf):
    traj = trapezoidal(q0, qf, tf)
    assert math.isclose(traj.blend_time, tf / 3, rel_tol=1e-15)
    np.testing.assert_allclose(traj.velocity, 1.5 * (qf - q0) / tf, rtol=1e-12, atol=1e-15)
    D = np.abs(qf - q0)
    np.testing.assert_allclose(peak_velocity(traj), 1.5 * D / tf, rtol=1e-12, atol=1e-300)
    np.testing.assert_allclose(peak_acceleration(traj), 4.5 * D / tf**2, rtol=1e-12, atol=1e-300)
    check_lspb(traj, q0, qf)


def test_trapezoid_pieces_are_the_lspb_formulas():
    traj = trapezoidal(Q0, QF, 3.0)
    tb, v = 1.0, (QF - Q0) / 2.0
    a = v / tb
    s = traj.sample(np.array([0.5, 1.5, 2.5]))
    np.testing.assert_allclose(s.q[0], Q0 + 0.5 * a * 0.25, rtol=1e-14)
    np.testing.assert_allclose(s.q[1], Q0 + a * tb**2 / 2 + v * 0.5, rtol=1e-14)
    np.testing.assert_allclose(s.q[2], QF - 0.5 * a * 0.25, rtol=1e-14)
    np.testing.assert_allclose(s.qd, [v / 2, v, v / 2], rtol=1e-14)
    np.testing.assert_allclose(s.qdd, [a, 0 * a, -a], rtol=1e-14)


def test_trapezoid_loose_limits_keep_the_default_blend():
    free = trapezoidal(Q0, QF, 10.0)
    limited = trapezoidal(Q0, QF, 10.0, qd_max=2.0, qdd_max=1.0)
    np.testing.assert_array_equal(limited.piece_coefficients, free.piece_coefficients)
    np.testing.assert_array_equal(limited.breaks, free.breaks)


def test_trapezoid_tight_acceleration_moves_the_blend():
    # default tb = 4/3 s needs 4.5π/16 ≈ 0.88 rad/s² for joint 1; allow 0.8
    traj = trapezoidal(Q0, QF, 4.0, qdd_max=0.8)
    assert traj.blend_time > 4.0 / 3.0
    assert math.isclose(peak_acceleration(traj)[1], 0.8, rel_tol=1e-12)
    # tight velocity limit shortens the blend instead: default needs 1.5π/4 ≈ 1.18 rad/s
    traj = trapezoidal(Q0, QF, 4.0, qd_max=1.0)
    assert traj.blend_time < 4.0 / 3.0
    assert math.isclose(peak_velocity(traj)[1], 1.0, rel_tol=1e-12)


def test_trapezoid_stationary_joints():
    q0 = np.array([0.2, -0.4, 1.0])
    qf = np.array([0.2, 0.6, 1.0])
    traj = trapezoidal(q0, qf, qd_max=1.0, qdd_max=1.0)
    s = traj.sample(np.linspace(-1, traj.duration + 1, 57))
    np.testing.assert_array_equal(s.q[:, [0, 2]], np.tile(q0[[0, 2]], (57, 1)))
    np.testing.assert_array_equal(s.qd[:, [0, 2]], 0.0)
    np.testing.assert_array_equal(s.qdd[:, [0, 2]], 0.0)
    assert math.isclose(traj.duration, 2.0, rel_tol=1e-12)  # triangle: 2√(1/1)
    still = trapezoidal(q0, q0, 2.0, qd_max=1.0, qdd_max=1.0)
    np.testing.assert_array_equal(still.sample(np.linspace(0, 2, 9)).q, np.tile(q0, (9, 1)))
    np.testing.assert_array_equal(peak_velocity(still), 0.0)
    with pytest.raises(TrajectoryError, match="q0 == qf.*give tf"):
        trapezoidal(q0, q0, qd_max=1.0, qdd_max=1.0)


def test_trapezoid_unlimited_joints_and_model_limits():
    model = hydroarm.load_model("seed")
    a = trapezoidal(Q0, QF, qd_max=model, qdd_max=1.0)
    b = trapezoidal(Q0, QF, qd_max=[2.0, 2.0, 2.0], qdd_max=1.0)
    np.testing.assert_array_equal(a.piece_coefficients, b.piece_coefficients)
    c = trapezoidal(Q0, QF, qd_max=[np.inf, 0.5, np.inf], qdd_max=[np.inf, 1.0, np.inf])
    assert math.isclose(peak_velocity(c)[1], 0.5, rel_tol=1e-12)
    assert math.isclose(c.duration, PI / 0.5 + 0.5 / 1.0, rel_tol=1e-12)


def test_trapezoid_velocity_limit_error_names_joint_need_and_limit():
    with pytest.raises(TrajectoryError) as err:
        trapezoidal(Q0, QF, 1.0, qd_max=[5.0, 3.0, 5.0], qdd_max=100.0)
    msg = str(err.value)
    assert "joint index 1" in msg and "qd_max[1] = 3" in msg and "3.14159" in msg


def test_trapezoid_acceleration_limit_error_names_joint_need_and_limit():
    with pytest.raises(TrajectoryError) as err:
        trapezoidal(Q0, QF, 2.0, qd_max=10.0, qdd_max=[10.0, 1.0, 10.0])
    msg = str(err.value)
    assert "joint index 1" in msg and "qdd_max[1] = 1" in msg and f"{PI:.6g}" in msg
    assert "shortest tf" in msg and f"{2 * math.sqrt(PI):.6g}" in msg


def test_trapezoid_combined_limit_error():
    # joint 1 binds the velocity (π/2 s cruise), joint 0 the acceleration
    V, A = [10.0, 2.0, 10.0], [1.0, 100.0, 100.0]
    tf_min = trapezoidal(Q0, QF, qd_max=V, qdd_max=A).duration
    with pytest.raises(TrajectoryError) as err:
        trapezoidal(Q0, QF, 0.99 * tf_min, qd_max=V, qdd_max=A)
    msg = str(err.value)
    assert "joint index 1's qd_max" in msg and "qdd_max[0] = 1" in msg


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        ({"tf": 0.0}, "tf must be > 0"),
        ({"tf": -1.0}, "tf must be > 0"),
        ({"tf": float("nan")}, "tf must be > 0"),
        ({"tf": "soon"}, "tf must be a number"),
        ({"q0": [0.0, float("nan"), 0.0], "tf": 1.0}, "q0 must be finite"),
        ({"qf": [0.0, 1.0], "tf": 1.0}, "q0 has 3 joints but qf has 2"),
        ({"qd_max": 0.0, "qdd_max": 1.0}, r"qd_max\[0\] must be > 0"),
        ({"qd_max": [1.0, -1.0, 1.0], "qdd_max": 1.0}, r"qd_max\[1\] must be > 0"),
        ({"qd_max": 1.0, "qdd_max": float("nan")}, r"qdd_max\[0\] must be > 0"),
        ({"qd_max": [1.0, 1.0], "qdd_max": 1.0}, "qd_max has 2 entries, expected 3"),
        ({}, "needs tf, or qd_max and qdd_max"),
        ({"qd_max": 1.0}, "needs a finite qdd_max"),
        ({"qd_max": 1.0, "qdd_max": np.inf}, "needs a finite qdd_max"),
    ],
)
def test_trapezoid_bad_input(kwargs, pattern):
    args = {"q0": Q0, "qf": QF} | kwargs
    with pytest.raises(TrajectoryError, match=pattern):
        trapezoidal(**args)


# --------------------------------------------------------------------------- via points

via_sets = st.integers(2, 6).flatmap(
    lambda m1: st.tuples(
        st.lists(joints(angle, 2), min_size=m1, max_size=m1).map(np.array),
        st.lists(st.floats(0.2, 3.0), min_size=m1 - 1, max_size=m1 - 1),
        st.floats(-5.0, 5.0),
    )
)


@given(via_sets, joints(rate, 2), joints(rate, 2), st.sampled_from(["spline", "quintic"]))
@settings(max_examples=60, deadline=None)
def test_via_points_pass_through_points_with_end_velocities(data, qd0, qdf, method):
    points, gaps, t0 = data
    times = t0 + np.concatenate([[0.0], np.cumsum(gaps)])
    traj = via_points(points, times, method=method, qd0=qd0, qdf=qdf)
    assert isinstance(traj, ViaPoints) and traj.t0 == times[0]
    np.testing.assert_allclose(traj.breaks, times - times[0], atol=1e-12)
    k = 4 if method == "spline" else 6
    assert traj.piece_coefficients.shape == (len(points) - 1, 2, k)
    s = traj.sample(times - traj.t0)
    np.testing.assert_allclose(s.q, points, atol=1e-9)
    np.testing.assert_allclose(s.qd[0], qd0, atol=1e-9)
    np.testing.assert_allclose(s.qd[-1], qdf, atol=1e-8)
    # C2 at every interior via point (C2 for both methods)
    assert_continuous(traj, 2)
    assert_derivatives_consistent(traj)


def test_spline_matches_scipy():
    from scipy.interpolate import CubicSpline

    points = np.array([[0.0, 1.0], [0.5, -1.0], [2.0, 0.0], [1.0, 1.0]])
    times = np.array([1.0, 2.0, 2.5, 4.0])
    traj = via_points(points, times, qd0=[0.1, 0.0], qdf=[0.0, -0.3])
    ref = CubicSpline(times, points, axis=0, bc_type=((1, [0.1, 0.0]), (1, [0.0, -0.3])))
    t = np.linspace(1.0, 4.0, 97)
    s = traj.sample(t - 1.0)
    np.testing.assert_allclose(s.q, ref(t), atol=1e-13)
    np.testing.assert_allclose(s.qd, ref(t, 1), atol=1e-12)
    np.testing.assert_allclose(s.qdd, ref(t, 2), atol=1e-11)


def test_quintic_via_point_velocity_heuristic_and_zero_accelerations():
    points = np.array([0.0, 1.0, 3.0, 2.0, 2.0, 4.0])
    times = np.array([0.0, 1.0, 2.0, 4.0, 5.0, 6.0])
    traj = via_points(points, times, method="quintic", qd0=0.5, qdf=-0.5)
    assert traj.n == 1
    s = traj.sample(times)
    # slopes 1, 2, -0.5, 0, 2: mean where the sign is kept, 0 at a turn or a flat segment
    np.testing.assert_allclose(s.qd[:, 0], [0.5, 1.5, 0.0, 0.0, 0.0, -0.5], atol=1e-12)
    np.testing.assert_allclose(s.qdd[:, 0], 0.0, atol=1e-10)
    np.testing.assert_allclose(s.q[:, 0], points, atol=1e-12)
    # zero velocity at the turning point: no overshoot beyond the via point's value
    seg = traj.sample(np.linspace(1.0, 4.0, 3001)).q[:, 0]
    assert seg.max() <= 3.0 + 1e-12


def test_two_point_spline_is_the_cubic():
    traj = via_points([Q0, QF], [0.0, 10.0])
    np.testing.assert_allclose(traj.piece_coefficients[0], cubic(Q0, QF, 10.0).coefficients)
    traj = via_points([Q0, QF], [0.0, 10.0], method="quintic")
    np.testing.assert_allclose(
        traj.piece_coefficients[0], quintic(Q0, QF, 10.0).coefficients, atol=1e-16
    )


@pytest.mark.parametrize(
    ("args", "kwargs", "pattern"),
    [
        (([Q0], [0.0]), {}, "at least 2 via points, got 1"),
        (([0.5], [0.0]), {}, "at least 2 via points, got 1"),
        (([Q0, QF, Q0], [0.0, 2.0, 1.0]), {}, r"times\[2\] = 1 s follows times\[1\] = 2 s"),
        (([Q0, QF], [1.0, 1.0]), {}, "times must increase strictly"),
        (([Q0, QF], [0.0, 1.0, 2.0]), {}, "times has 3 entries but points has 2 rows"),
        (([Q0, [0.0, np.nan, 0.0]], [0.0, 1.0]), {}, "points must be finite"),
        (([Q0, QF], [0.0, np.inf]), {}, "times must be finite"),
        (([Q0, QF], [0.0, 1.0]), {"method": "bezier"}, "method must be one of spline, quintic"),
        (([Q0, QF], [0.0, 1.0]), {"qd0": [0.0, 1.0]}, "qd0 has 2 entries, expected 3"),
        (([Q0, QF], [0.0, 1.0]), {"qdf": np.nan}, "qdf must be finite"),
        (([[[0.0]], [[1.0]]], [0.0, 1.0]), {}, r"points must be \(m\+1, n\)"),
    ],
)
@pytest.mark.parametrize("method", ["spline", "quintic"])
def test_via_points_bad_input(args, kwargs, pattern, method):
    kwargs = {"method": method} | kwargs
    with pytest.raises(TrajectoryError, match=pattern):
        via_points(*args, **kwargs)


# --------------------------------------------------------------------------- time scaling


@given(joints(angle), joints(angle), st.floats(0.1, 2.0), joints(limit), joints(limit))
def test_scale_to_limits_within_limits_and_tight(q0, qf, tf, V, A):
    traj = quintic(q0, qf, tf)
    pv0, pa0 = peak_velocity(traj), peak_acceleration(traj)
    assume(pv0.max() > 1e-6)
    out = scale_to_limits(traj, V, A)
    pv, pa = peak_velocity(out), peak_acceleration(out)
    assert np.all(pv <= V * (1 + 1e-9)) and np.all(pa <= A * (1 + 1e-9))
    k = max(1.0, (pv0 / V).max(), math.sqrt((pa0 / A).max()))
    assert math.isclose(out.time_scale, k, rel_tol=1e-12)
    if k > 1.0:
        assert isinstance(out, ScaledTrajectory) and out.source is traj
        # tight: the binding joint sits on its limit
        assert math.isclose(max((pv / V).max(), (pa / A).max()), 1.0, rel_tol=1e-9)
        # the same path, k times slower
        t = np.linspace(0.0, tf, 13)
        np.testing.assert_allclose(out.sample(k * t).q, traj.sample(t).q, atol=1e-12)
        np.testing.assert_allclose(out.sample(k * t).qd, traj.sample(t).qd / k, atol=1e-12)
        np.testing.assert_allclose(out.sample(k * t).qdd, traj.sample(t).qdd / k**2, atol=1e-11)
        assert math.isclose(out.duration, k * tf, rel_tol=1e-14)
    else:
        assert out is traj


def test_scale_to_limits_velocity_binding_cubic():
    traj = cubic(Q0, QF, 1.0)  # peak velocity 1.5π rad/s on joint 1
    out = scale_to_limits(traj, 2.0)
    assert math.isclose(out.time_scale, 1.5 * PI / 2.0, rel_tol=1e-12)
    assert math.isclose(peak_velocity(out)[1], 2.0, rel_tol=1e-12)
    np.testing.assert_allclose(out.sample(out.duration).q, QF, atol=1e-12)
    assert "time-scaled" in out.kind


def test_scale_to_limits_acceleration_binding_and_model():
    model = hydroarm.load_model("seed")
    traj = cubic(Q0, QF, 10.0)  # peak velocity 0.15π < 2; peak acceleration 0.06π
    assert scale_to_limits(traj, model) is traj
    assert scale_to_limits(traj, model).time_scale == 1.0
    out = scale_to_limits(traj, model, qdd_max=0.01)
    k = math.sqrt(6 * PI / 100 / 0.01)
    assert math.isclose(out.time_scale, k, rel_tol=1e-12)
    assert math.isclose(peak_acceleration(out)[1], 0.01, rel_tol=1e-12)
    assert math.isclose(time_scale_factor(traj, model, 0.01), k, rel_tol=1e-12)


def test_scale_to_limits_of_a_trapezoid_and_twice():
    traj = trapezoidal(Q0, QF, 1.0)
    out = scale_to_limits(traj, 1.0, 1.0)
    assert np.all(peak_velocity(out) <= 1.0 + 1e-12)
    assert np.all(peak_acceleration(out) <= 1.0 + 1e-12)
    again = scale_to_limits(out, 0.5)
    assert math.isclose(again.time_scale, 2.0 * out.time_scale, rel_tol=1e-12)
    assert math.isclose(again.factor, 2.0, rel_tol=1e-12)
    assert scale_to_limits(again, 0.5) is again


def test_scale_to_limits_stationary_trajectory_is_unchanged():
    traj = cubic(Q0, Q0, 1.0)
    assert scale_to_limits(traj, 0.1, 0.1) is traj
    np.testing.assert_array_equal(peak_velocity(traj), 0.0)


def test_peaks_use_interior_extrema_not_only_ends():
    cases = [
        ((0.0, -0.5, 0.0, 0.0), 0.75),  # q̇ = -3t + 3t²: -0.75 at t = 0.5
        ((0.0, 1.0, 0.1, 0.1), 1.45),  # q̇ = 0.1 + 5.4t - 5.4t²: 1.45 at t = 0.5
        ((0.0, 1.0, -2.0, -2.0), 2.5),  # q̇ = -2 + 18t - 18t²: 2.5 at t = 0.5
    ]
    for (q0, qf, v0, vf), peak in cases:
        traj = cubic([q0], [qf], 1.0, qd0=v0, qdf=vf)
        np.testing.assert_allclose(peak_velocity(traj), [peak], rtol=1e-14)
        assert peak > max(abs(v0), abs(vf))


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        ((0.0,), r"qd_max\[0\] must be > 0"),
        (([1.0, -1.0, 1.0],), r"qd_max\[1\] must be > 0"),
        ((float("nan"),), r"qd_max\[0\] must be > 0"),
        ((1.0, 0.0), r"qdd_max\[0\] must be > 0"),
        (([1.0, 1.0],), "qd_max has 2 entries, expected 3"),
    ],
)
def test_scale_to_limits_bad_limits(args, pattern):
    with pytest.raises(TrajectoryError, match=pattern):
        scale_to_limits(cubic(Q0, QF, 1.0), *args)


def test_scale_to_limits_needs_a_trajectory():
    with pytest.raises(TrajectoryError, match="traj must be a PiecewisePolynomial"):
        scale_to_limits(np.zeros((3, 4)), 1.0)
    with pytest.raises(TrajectoryError, match="traj must be a PiecewisePolynomial"):
        peak_velocity([1, 2, 3])
    assert isinstance(scale_to_limits(cubic(Q0, QF, 0.1), 1.0), PiecewisePolynomial)


# --------------------------------------------------------------------------- docs


def doc_numbers(section: str) -> list[float]:
    text = (ROOT / "docs" / "trajectories.md").read_text()
    start = text.index(section)
    end = text.find("\n## ", start + 1)
    block = text[start : end if end > 0 else None]
    return [float(x) for x in re.findall(r"(?<![\d.])(\d+\.\d+)(?!\d)", block)]


def test_docs_worked_example_trapezoid():
    """docs/trajectories.md, "Worked example": the seed arm's minimum-time trapezoids."""
    model = hydroarm.load_model("seed")
    tri = trapezoidal(Q0, QF, qd_max=model, qdd_max=1.0)
    assert tri.triangular
    assert math.isclose(tri.duration, 2 * math.sqrt(PI), rel_tol=1e-14)  # 3.545 s
    assert math.isclose(tri.blend_time, math.sqrt(PI), rel_tol=1e-14)  # 1.772 s
    np.testing.assert_allclose(peak_velocity(tri), np.abs(QF - Q0) / math.sqrt(PI), rtol=1e-12)
    np.testing.assert_allclose(peak_acceleration(tri), np.abs(QF - Q0) / PI, rtol=1e-12)
    trap = trapezoidal(Q0, QF, qd_max=2.0, qdd_max=4.0)
    assert not trap.triangular
    assert math.isclose(trap.blend_time, 0.5, rel_tol=1e-14)
    assert math.isclose(trap.duration, PI / 2 + 0.5, rel_tol=1e-14)  # 2.071 s
    np.testing.assert_allclose(trap.velocity, [2 / 3, 2.0, -1 / 3], rtol=1e-14)
    np.testing.assert_allclose(trap.acceleration, [4 / 3, 4.0, -2 / 3], rtol=1e-14)
    scaled = scale_to_limits(cubic(Q0, QF, 1.0), model, qdd_max=4.0)
    k = max(1.5 * PI / 2.0, math.sqrt(6 * PI / 4.0))

    numbers = doc_numbers("## Worked example")
    quoted = [
        tri.duration,
        tri.blend_time,
        peak_velocity(tri)[1],
        trap.duration,
        trap.blend_time,
        trap.velocity[0],
        trap.acceleration[0],
        k,
        scaled.duration,
    ]
    assert math.isclose(scaled.time_scale, k, rel_tol=1e-12)
    for x in quoted:
        assert any(math.isclose(x, y, abs_tol=6e-4) for y in numbers), f"{x:.4f} not in docs"


def test_peaks_give_the_time_of_the_peak():
    from hydroarm.trajectory import cubic, peaks

    c = cubic([0.0, 1.0], [1.0, -2.0], 4.0)
    v, tv = peaks(c, 1)
    a, ta = peaks(c, 2)
    # a cubic with zero end velocities peaks in velocity at mid-time, 1.5 Δq / tf
    np.testing.assert_allclose(v, [1.5 / 4.0, 1.5 * 3.0 / 4.0], rtol=1e-14)
    np.testing.assert_allclose(tv, [2.0, 2.0], rtol=1e-14)
    # and in acceleration at the start (the first candidate of equal ones), 6 Δq / tf²
    np.testing.assert_allclose(a, [6.0 / 16.0, 18.0 / 16.0], rtol=1e-14)
    assert np.all((ta == 0.0) | (ta == 4.0))
