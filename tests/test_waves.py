"""Linear (Airy) waves: the dispersion relation to machine precision, particle kinematics in
deep and finite depth (decay, orbits, phase, continuity, incompressibility), elevation,
superposition, the treatment above the still surface, and Wave validation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hydroarm.hydro.environment import Environment
from hydroarm.hydro.waves import (
    MAX_WAVES,
    Wave,
    depth_factors,
    fenton_start,
    wave_number,
)
from hydroarm.validation import InputError

G = 9.81


def sea(waves, depth=None, surface_z=0.0, **kw) -> Environment:
    return Environment.seawater(surface_z=surface_z, depth=depth, waves=waves, **kw)


def amplitude(f, env, point, T, t=0.3):
    """Amplitude (per component) of the sinusoidal f(env, point, t) with period T (exact for a
    single sinusoid: A² = f(t)² + f(t + T/4)²)."""
    a, b = f(env, point, t), f(env, point, t + 0.25 * T)
    return np.sqrt(a * a + b * b)


def vel(env, p, t):
    return env.flow_velocity(p, t)


def acc(env, p, t):
    return env.flow_acceleration(p, t)


# ------------------------------------------------------------------ dispersion
def test_dispersion_deep_water_limit():
    omega = 2 * np.pi / np.array([0.5, 2.0, 6.0, 15.0])
    assert np.array_equal(wave_number(omega, None, G), omega**2 / G)
    # finite but very deep water (kd > 30): tanh(kd) = 1 to machine precision
    k = wave_number(omega[:2], 1000.0, G)
    assert np.allclose(k, omega[:2] ** 2 / G, rtol=1e-15, atol=0)
    # kd = π (d = λ/2, the usual deep-water bound): within 0.4 %
    k_deep = 1.0
    d = math.pi / k_deep
    w = math.sqrt(G * k_deep)
    assert wave_number(w, d, G) == pytest.approx(k_deep / math.tanh(math.pi), rel=2e-3)


def test_dispersion_shallow_water_limit():
    # ω = k √(g d) (1 − (kd)²/6 + …) for kd → 0
    d = 0.5
    for T in (60.0, 600.0, 6000.0):
        w = 2 * math.pi / T
        k = wave_number(w, d, G)
        kd = k * d
        assert kd < 0.05
        ratio = w / (k * math.sqrt(G * d))
        assert abs(ratio - 1.0) < kd**2 / 5
        assert ratio == pytest.approx(1 - kd**2 / 6 + 19 * kd**4 / 360, abs=kd**6 + 1e-15)


def test_dispersion_residual_machine_precision_over_wide_range():
    depths = np.logspace(-2, 4, 61)  # 1 cm .. 10 km
    periods = np.logspace(math.log10(0.2), math.log10(100.0), 80)
    omega = 2 * np.pi / periods
    worst = 0.0
    for d in depths:
        k = wave_number(omega, d, G)
        res = np.abs(G * k * np.tanh(k * d) - omega**2) / omega**2
        worst = max(worst, float(res.max()))
    assert worst <= 1e-14
    # a scalar in, a float out; other gravities
    k = wave_number(1.3, 7.0, 9.80665)
    assert isinstance(k, float)
    assert 9.80665 * k * math.tanh(7.0 * k) == pytest.approx(1.69, rel=1e-14)


def test_fenton_start_is_close_and_newton_improves_it():
    y = np.logspace(-10, 6, 400)
    x0 = fenton_start(y)
    x = wave_number(np.sqrt(y * G), 1.0, G)  # d = 1: x = kd
    assert np.max(np.abs(x0 - x) / x) < 0.017  # Fenton & McKee: within 1.7 %
    assert np.max(np.abs(x * np.tanh(x) - y) / y) < 1e-15


def test_wave_properties():
    w = Wave(height=2.0, period=8.0, direction=0.3, phase=-1.0)
    assert w.amplitude == 1.0 and w.omega == pytest.approx(2 * math.pi / 8)
    assert w.wavelength() == pytest.approx(2 * math.pi * G / w.omega**2)  # deep: gT²/2π
    assert w.wavelength(None) == pytest.approx(G * 64 / (2 * math.pi))
    assert w.wavelength(5.0) < w.wavelength(None)
    env = sea([w, Wave(1.0, 3.0)], depth=20.0)
    assert np.allclose(env.wave_numbers, [w.wave_number(20.0), Wave(1.0, 3.0).wave_number(20.0)])


# ------------------------------------------------------------------ kinematics
def test_depth_factors_against_hyperbolic_functions():
    k, d = 0.3, 12.0
    invden = 1.0 / -math.expm1(-2 * k * d)
    z = np.linspace(-d, 0.5, 50)
    C, S = depth_factors(k, invden, z, d)
    assert np.allclose(C, np.cosh(k * (z + d)) / np.sinh(k * d), rtol=1e-13, atol=0)
    assert np.allclose(S, np.sinh(k * (z + d)) / np.sinh(k * d), rtol=1e-13, atol=1e-300)
    assert S[0] == 0.0  # no vertical motion at the bed
    # held at the bed below it; deep water: e^{kz}; no overflow for kd huge
    Cb, Sb = depth_factors(k, invden, np.array([-d - 3.0]), d)
    assert Cb[0] == pytest.approx(C[0], rel=1e-15) and Sb[0] == 0.0
    Cd, Sd = depth_factors(k, 1.0, z, None)
    assert np.array_equal(Cd, np.exp(k * z)) and np.array_equal(Sd, Cd)
    C2, S2 = depth_factors(5.0, 1.0, np.array([-1.0, 0.0]), 1e4)  # kd = 5e4
    assert np.allclose(C2, np.exp([-5.0, 0.0]), rtol=1e-15)
    assert np.allclose(S2, np.exp([-5.0, 0.0]), rtol=1e-15)


def test_deep_water_velocity_decays_exponentially():
    H, T = 1.2, 5.0
    env = sea([Wave(H, T)])
    k = env.wave_numbers[0]
    w = 2 * math.pi / T
    for z in (0.0, -0.5, -2.0, -5.0, -15.0):
        p = np.array([0.7, -0.2, z])
        uamp = amplitude(vel, env, p, T)
        aamp = amplitude(acc, env, p, T)
        expected = 0.5 * H * w * math.exp(k * z)
        assert uamp[0] == pytest.approx(expected, rel=1e-12)  # horizontal
        assert uamp[2] == pytest.approx(expected, rel=1e-12)  # vertical: circular orbits
        assert abs(uamp[1]) < 1e-15 * expected + 1e-300
        assert aamp[0] == pytest.approx(expected * w, rel=1e-12)
        assert aamp[2] == pytest.approx(expected * w, rel=1e-12)


def test_finite_depth_orbit_semi_axes():
    H, T, d = 0.8, 7.0, 10.0
    env = sea([Wave(H, T)], depth=d)
    k = env.wave_numbers[0]
    times = np.linspace(0.0, T, 4001)
    for z in (0.0, -2.0, -6.0, -d):
        p = np.array([0.0, 0.0, z])
        U = env.flow_velocity(np.broadcast_to(p, (times.size, 3)), times)
        # particle excursion: ∫u dt by the trapezoid rule (an independent check)
        X = np.concatenate(
            [np.zeros((1, 3)), np.cumsum(0.5 * (U[1:] + U[:-1]) * np.diff(times)[:, None], 0)]
        )
        semi = 0.5 * (X.max(0) - X.min(0))
        a_h = 0.5 * H * math.cosh(k * (z + d)) / math.sinh(k * d)
        a_v = 0.5 * H * math.sinh(k * (z + d)) / math.sinh(k * d)
        assert semi[0] == pytest.approx(a_h, rel=1e-5)
        assert semi[2] == pytest.approx(a_v, rel=1e-5, abs=1e-12)
        assert semi[1] < 1e-12
    # finite depth: ellipses flatten towards the bed, horizontal > vertical
    assert a_v == 0.0 and a_h > 0.0


def test_acceleration_is_the_time_derivative_and_90_degrees_ahead():
    T = 6.0
    env = sea([Wave(1.0, T, direction=0.4, phase=0.7), Wave(0.5, 4.0, phase=2.0)], depth=25.0)
    rng = np.random.default_rng(1)
    P = rng.uniform([-20, -20, -25], [20, 20, 0], (50, 3))
    t = rng.uniform(0, 30, 50)
    h = 1e-4
    fd = (env.flow_velocity(P, t + h) - env.flow_velocity(P, t - h)) / (2 * h)
    assert np.allclose(env.flow_acceleration(P, t), fd, rtol=0, atol=1e-7)
    # one component: du(t) = -ω u(t - T/4) (the acceleration leads by 90°), and u·du averages
    # to zero over a period
    one = sea([Wave(1.0, T, direction=0.4, phase=0.7)], depth=25.0)
    w = 2 * math.pi / T
    assert np.allclose(
        one.flow_acceleration(P, t), -w * one.flow_velocity(P, t - T / 4), atol=1e-14
    )
    ts = np.linspace(0, T, 64, endpoint=False)
    p = np.broadcast_to(P[0], (64, 3))
    dot = np.sum(one.flow_velocity(p, ts) * one.flow_acceleration(p, ts), axis=-1)
    assert abs(dot.mean()) < 1e-15


def test_elevation_amplitude_direction_and_kinematic_condition():
    H, T, beta, phi = 0.6, 5.0, math.radians(30), 0.4
    env = sea([Wave(H, T, direction=beta, phase=phi)], depth=40.0)
    k = env.wave_numbers[0]
    w = 2 * math.pi / T
    # η = a cos(k(x cos β + y sin β) − ωt + φ)
    xy = np.random.default_rng(2).uniform(-30, 30, (40, 2))
    t = 1.7
    th = k * (xy[:, 0] * math.cos(beta) + xy[:, 1] * math.sin(beta)) - w * t + phi
    assert np.allclose(env.surface_elevation(xy, t), 0.5 * H * np.cos(th), rtol=0, atol=1e-15)
    xs = np.linspace(0, 2 * math.pi / k, 2001)
    line = np.stack([xs * math.cos(beta), xs * math.sin(beta)], -1)
    assert env.surface_elevation(line, t).max() == pytest.approx(0.5 * H, rel=1e-6)
    assert env.surface_elevation(line, t).min() == pytest.approx(-0.5 * H, rel=1e-6)
    # the crest travels along β at c = ω/k
    c = w / k
    dt = 0.37
    moved = xy + c * dt * np.array([math.cos(beta), math.sin(beta)])
    assert np.allclose(env.surface_elevation(moved, t + dt), env.surface_elevation(xy, t))
    # linearised kinematic condition at z = 0: w = ∂η/∂t; horizontal velocity along β
    p = np.column_stack([xy, np.zeros(40)])
    hstep = 1e-5
    deta = (env.surface_elevation(xy, t + hstep) - env.surface_elevation(xy, t - hstep)) / (
        2 * hstep
    )
    U = env.flow_velocity(p, t)
    assert np.allclose(U[:, 2], deta, atol=1e-9)
    assert np.allclose(U[:, 0] * math.sin(beta), U[:, 1] * math.cos(beta), atol=1e-15)
    # under the crest the water moves forward: u_h = a ω coth(kd)
    x_crest = (w * t - phi) / k
    crest = np.array([[x_crest * math.cos(beta), x_crest * math.sin(beta), 0.0]])
    uh = env.flow_velocity(crest, t)[0, :2] @ [math.cos(beta), math.sin(beta)]
    assert uh == pytest.approx(0.5 * H * w / math.tanh(k * 40.0), rel=1e-12)


def test_flow_is_incompressible_and_irrotational():
    env = sea([Wave(1.0, 6.0, direction=0.5), Wave(0.4, 3.5, direction=-1.0, phase=1.0)], depth=15)
    rng = np.random.default_rng(3)
    h = 1e-4
    for p in rng.uniform([-10, -10, -14], [10, 10, -0.5], (10, 3)):
        J = np.empty((3, 3))  # J[i, j] = ∂u_i/∂x_j
        for j in range(3):
            e = np.zeros(3)
            e[j] = h
            J[:, j] = (env.flow_velocity(p + e, 2.0) - env.flow_velocity(p - e, 2.0)) / (2 * h)
        assert abs(np.trace(J)) < 1e-7
        assert np.allclose(J, J.T, atol=1e-7)  # curl u = 0


def test_superposition_and_zero_height_components():
    w1 = Wave(0.8, 6.0, direction=0.2, phase=0.5)
    w2 = Wave(0.3, 3.0, direction=2.0, phase=-1.0)
    both, one, two = (sea(ws, depth=30.0) for ws in ([w1, w2], [w1], [w2]))
    rng = np.random.default_rng(4)
    P = rng.uniform([-20, -20, -30], [20, 20, 0.5], (100, 3))
    t = rng.uniform(0, 50, 100)
    for f in ("flow_velocity", "flow_acceleration"):
        total = getattr(both, f)(P, t)
        parts = getattr(one, f)(P, t) + getattr(two, f)(P, t)
        assert np.allclose(total, parts, rtol=0, atol=1e-15)
    assert np.allclose(
        both.surface_elevation(P[:, :2], t),
        one.surface_elevation(P[:, :2], t) + two.surface_elevation(P[:, :2], t),
        atol=1e-15,
    )
    flat = sea([Wave(0.0, 5.0)], depth=30.0)
    assert not flat.has_waves and flat.wave_numbers.shape == (0,)
    assert np.array_equal(flat.flow_velocity(P, t), np.zeros((100, 3)))
    with_flat = sea([w1, Wave(0.0, 4.0)], depth=30.0)
    assert np.array_equal(with_flat.flow_velocity(P, t), one.flow_velocity(P, t))


# ------------------------------------------------------------------ above the still surface
def test_above_still_surface_choices():
    d, H, T = 20.0, 1.0, 6.0
    waves = [Wave(H, T)]
    plain, extra, wheel = (
        sea(waves, depth=d, wave_stretching=s) for s in ("none", "extrapolate", "wheeler")
    )
    k = plain.wave_numbers[0]
    w = 2 * math.pi / T
    t = 0.0  # crest at x = 0: η = a
    col = np.array([[0.0, 0.0, z] for z in (-d, -5.0, -1.0, 0.0)])
    assert np.array_equal(extra.flow_velocity(col, t), plain.flow_velocity(col, t))
    top = np.array([[0.0, 0.0, 0.5]])
    # none: the formula at the point, cosh(k(z+d))/sinh(kd)
    u = plain.flow_velocity(top, t)[0, 0]
    assert u == pytest.approx(0.5 * H * w * math.cosh(k * (0.5 + d)) / math.sinh(k * d))
    # extrapolate: linear in z above 0 with the slope at 0, continuous there
    zs = np.array([0.0, 0.1, 0.2, 0.3])
    ux = extra.flow_velocity(np.column_stack([0 * zs, 0 * zs, zs]), t)[:, 0]
    assert np.allclose(np.diff(ux, 2), 0.0, atol=1e-15)
    assert (ux[1] - ux[0]) / 0.1 == pytest.approx(0.5 * H * w * k, rel=1e-12)
    assert u > extra.flow_velocity(top, t)[0, 0]
    # wheeler: the value at the crest z = η equals the linear value at z = 0, at the bed the
    # bed value; a point at z maps to (z − η) d / (d + η)
    eta = plain.surface_elevation([[0.0, 0.0]], t)[0]
    assert eta == pytest.approx(0.5 * H)
    at_crest = wheel.flow_velocity([[0.0, 0.0, eta]], t)
    assert np.allclose(at_crest, plain.flow_velocity([[0.0, 0.0, 0.0]], t), rtol=1e-14)
    assert np.allclose(
        wheel.flow_velocity([[0.0, 0.0, -d]], t), plain.flow_velocity([[0.0, 0.0, -d]], t)
    )
    z = -4.0
    zs_ = (z - eta) * d / (d + eta)
    assert np.allclose(
        wheel.flow_velocity([[0.0, 0.0, z]], t), plain.flow_velocity([[0.0, 0.0, zs_]], t)
    )
    # deep-water Wheeler: z − η
    deep = sea(waves, wave_stretching="wheeler")
    assert np.allclose(
        deep.flow_velocity([[0.0, 0.0, z]], t),
        sea(waves).flow_velocity([[0.0, 0.0, z - eta]], t),
        rtol=1e-14,
    )


def test_surface_offset_and_bed():
    waves = [Wave(0.5, 4.0, phase=0.3)]
    a, b = sea(waves, depth=12.0), sea(waves, depth=12.0, surface_z=-3.0)
    P = np.random.default_rng(5).uniform([-5, -5, -12], [5, 5, 0], (20, 3))
    assert np.allclose(b.flow_velocity(P + [0, 0, -3.0], 1.0), a.flow_velocity(P, 1.0), atol=1e-15)
    assert b.bed_z == -15.0 and a.bed_z == -12.0 and sea(waves).bed_z is None
    # below the bed the kinematics are held at the bed value
    assert np.array_equal(
        a.flow_velocity([[1, 2, -20.0]], 1.0), a.flow_velocity([[1, 2, -12.0]], 1.0)
    )


# ------------------------------------------------------------------ validation
@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(height=-0.1, period=5), r"Wave\.height must be >= 0.*-0\.1"),
        (dict(height=1, period=0), r"Wave\.period must be > 0"),
        (dict(height=1, period=-2), r"Wave\.period"),
        (dict(height=1, period=5, direction=math.nan), r"Wave\.direction must be a finite"),
        (dict(height="1", period=5), r"Wave\.height must be a finite number"),
        (dict(height=1, period=5, phase=True), r"Wave\.phase"),
    ],
)
def test_wave_validation(kwargs, match):
    with pytest.raises(InputError, match=match):
        Wave(**kwargs)


@pytest.mark.parametrize(
    "d, match",
    [
        ({"height": -1, "period": 5}, r"waves\[0\]\.height must be >= 0"),
        ({"height": 1, "period": 0}, r"waves\[0\]\.period must be > 0"),
        ({"height": 1}, r"waves\[0\]\.period is missing"),
        ({"height": 1, "period": 5, "dir": 0}, r"waves\[0\]\.dir"),
        ({"height": 1, "period": 5, "direction": 0, "direction_deg": 0}, "not both"),
        ({"height": 1, "period": 5, "direction_deg": "north"}, r"direction_deg must be"),
    ],
)
def test_wave_validation_in_environment_names_index(d, match):
    with pytest.raises(InputError, match=match):
        sea([d])


def test_wave_degrees_and_environment_rules():
    env = sea([{"height": 1, "period": 5, "direction_deg": 90, "phase_deg": 180}])
    assert env.waves[0].direction == pytest.approx(math.pi / 2)
    assert env.waves[0].phase == pytest.approx(math.pi)
    u = env.flow_velocity([[0.0, 0.0, -1.0]], 0.3)
    assert abs(u[0, 0]) < 1e-15 * abs(u[0, 1])  # propagates along +y
    with pytest.raises(InputError, match="waves need surface_z"):
        Environment.seawater(waves=[Wave(1, 5)])
    with pytest.raises(InputError, match="gravity along -z"):
        sea([Wave(1, 5)], gravity=(1.0, 0.0, -9.81))
    with pytest.raises(InputError, match="sum of the amplitudes"):
        sea([Wave(3, 5), Wave(3.2, 7)], depth=3.0)
    with pytest.raises(InputError, match=f"at most {MAX_WAVES}"):
        sea([Wave(0.001, 5)] * (MAX_WAVES + 1))
    with pytest.raises(InputError, match="list of wave components"):
        sea(Wave(1, 5))
    with pytest.raises(InputError, match="wave_stretching must be one of"):
        sea([Wave(1, 5)], wave_stretching="stretch")
    assert len(sea([Wave(0.001, 5)] * MAX_WAVES).waves) == MAX_WAVES
