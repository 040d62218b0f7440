"""Field mode in the dynamics: free surface, waves and current profiles inside the recursions.

The compiled fluid stage's field mode (hydro/stage_nb.py) through the recursions: the breakdown
by effect summing to τ (the stage's terms projected with NumPy against the recursion's
composition; the terms themselves are checked against the independent NumPy reference in
tests/test_fluid_stage.py), the uniform-current path, vacuum above the surface, buoyancy
against submerged length, continuity across the surface, and a vertical cylinder in a wave by
hand (Morison)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hydroarm
from hydroarm import ConstantAcceleration, Environment
from hydroarm.model.build import build_model
from hydroarm.plant.breakdown import hydro_breakdown
from test_hydro_dynamics import rod_dict

SEED = hydroarm.load_model("seed")
SEA = Environment.seawater()
WAVE = {"height": 0.3, "period": 4.0, "direction_deg": 30.0, "phase": 0.2}


def rod(L=0.6, D=0.05, mass=1.0, cd=1.2, **hydro):
    """test_hydro_dynamics' rod turning about y (q = π/2 points it straight down), with a
    constant C_d ``cd`` (None: the default correlation) and the link's further ``hydro`` keys
    (e.g. a buoyancy override)."""
    spec = rod_dict(L=L, D=D, mass=mass, axis=(0.0, 1.0, 0.0), drag={"model": "constant", "cd": cd})
    link_hydro = spec["links"][0]["hydro"]
    if cd is None:
        del link_hydro["segments"][0]["drag"]
    link_hydro.update(hydro)
    return build_model(spec, "test:rod")


def _states(n, N=6, seed=0):
    rng = np.random.default_rng(seed)
    return (*rng.uniform(-1.5, 1.5, (3, N, n)), rng.uniform(0.0, 3.0, N))


def test_submerged_field_mode_equals_the_uniform_path():
    """A surface far above and a uniform current: field mode == hydro 1/2 to round-off."""
    env = SEA.with_(current=(0.3, -0.1, 0.05))
    deep = env.with_(surface_z=50.0, depth=200.0)
    Q, QD, QDD, ts = _states(3)
    for f in (hydroarm.inverse_dynamics, hydroarm.forward_dynamics):
        a = f(SEED, Q, QD, QDD, env=env, t=ts)
        b = f(SEED, Q, QD, QDD, env=deep, t=ts)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        hydroarm.mass_matrix(SEED, Q, env=deep), hydroarm.mass_matrix(SEED, Q, env=env), atol=1e-14
    )
    np.testing.assert_allclose(
        hydroarm.coriolis_matrix(SEED, Q, QD, env=deep),
        hydroarm.coriolis_matrix(SEED, Q, QD, env=env),
        atol=1e-13,
    )
    np.testing.assert_allclose(
        hydroarm.gravity_torque(SEED, Q, env=deep),
        hydroarm.gravity_torque(SEED, Q, env=env),
        atol=1e-13,
    )


def test_constant_profile_table_equals_the_uniform_current():
    env = SEA.with_(current=(0.4, 0.1, 0.0))
    table = env.with_(
        surface_z=10.0,
        depth=30.0,
        current_profile={"kind": "table", "depth": [0.0, 30.0], "factor": [1.0, 1.0]},
    )
    Q, QD, QDD, ts = _states(3, seed=2)
    np.testing.assert_allclose(
        hydroarm.inverse_dynamics(SEED, Q, QD, QDD, env=table, t=ts),
        hydroarm.inverse_dynamics(SEED, Q, QD, QDD, env=env, t=ts),
        rtol=0,
        atol=1e-12,
    )


@pytest.mark.parametrize("munk", [True, False])
def test_breakdown_sums_to_the_field_kernel_with_waves_surface_and_profile(munk):
    """The field breakdown (the stage's terms, projected with NumPy) sums to the recursion's
    τ; links cross the (wavy) surface; a moving vehicle."""
    env = SEA.with_(
        surface_z=0.05,
        depth=20.0,
        current=(0.2, 0.1, 0.0),
        current_profile={"kind": "power", "exponent": 1 / 7},
        waves=[WAVE, {"height": 0.1, "period": 2.5, "direction_deg": -60.0, "phase": 1.0}],
        munk_moment=munk,
    )
    base = ConstantAcceleration(linear_acceleration=(0.2, 0.0, 0.05), linear_velocity=(0.1, 0, 0))
    Q, QD, QDD, ts = _states(3, N=12, seed=5)
    parts = hydro_breakdown(SEED, Q, QD, QDD, env, base=base, t=ts)
    total = sum(v for k, v in parts.as_dict().items() if k != "total")
    np.testing.assert_allclose(total, parts.total, rtol=0, atol=1e-10)
    for name in ("buoyancy", "added_mass", "added_mass_coriolis", "drag", "fluid_acceleration"):
        assert np.abs(getattr(parts, name)).max() > 1e-4, name
    back = hydroarm.forward_dynamics(SEED, Q, QD, parts.total, env=env, base=base, t=ts)
    np.testing.assert_allclose(back, QDD, rtol=0, atol=1e-9)


def test_above_the_surface_is_vacuum():
    env = SEA.with_(surface_z=-5.0, current=(1.0, 0.0, 0.0), waves=[WAVE])
    Q, QD, QDD, ts = _states(3, seed=1)
    np.testing.assert_array_equal(
        hydroarm.inverse_dynamics(SEED, Q, QD, QDD, env=env, t=ts),
        hydroarm.inverse_dynamics(SEED, Q, QD, QDD, t=ts),
    )
    np.testing.assert_array_equal(
        hydroarm.mass_matrix(SEED, Q, env=env, t=0.0), hydroarm.mass_matrix(SEED, Q)
    )


def _vertical_force(model, q, env) -> float:
    d = hydroarm.inverse_dynamics_details(model, [q], [0.0], [0.0], env=env, friction=False)
    return float(d.base_wrench_world[2 + 3])


def test_buoyancy_of_a_vertical_link_is_linear_in_its_submerged_length():
    L, D, mass = 0.6, 0.05, 1.0
    m = rod(L=L, D=D, mass=mass)
    rho, g = SEA.density, 9.81
    A = math.pi * D**2 / 4
    # q = π/2 points the rod straight down from the origin: it spans z ∈ [-L, 0]
    for sub in (0.0, 0.1, 0.25, 0.6):
        env = SEA.with_(surface_z=-L + sub, drag=False)
        fz = _vertical_force(m, math.pi / 2, env)
        # the arm pushes the vehicle down by its weight less its buoyancy
        assert fz == pytest.approx(-(mass - rho * A * sub) * g, rel=1e-12, abs=1e-12)


def test_continuous_as_an_inclined_link_crosses_the_surface():
    m = rod()
    q = math.radians(40.0)  # inclined down: z from 0 to -0.6 sin 40°
    zs = np.linspace(-0.45, 0.05, 501)
    tau = np.array(
        [hydroarm.inverse_dynamics(m, [q], [0.8], [0.3], env=SEA.with_(surface_z=z))[0] for z in zs]
    )
    jumps = np.abs(np.diff(tau))
    assert jumps.max() < 20 * np.median(jumps[jumps > 0]) + 1e-12
    assert abs(tau[-1] - tau[0]) > 0.05  # the water matters


def test_vertical_cylinder_in_a_wave_morison_by_hand():
    """A rod held still, straight down from the still surface, in one deep-water wave: the
    horizontal force is ∫ [ρA(1 + C_a) u̇ + ½ ρ C_d D |u| u] dz over the wetted length (the
    still-water length to first order; the test uses a tiny wave so the wetted length is
    the still one), integrated here with a fine independent rule."""
    L, D, cd = 0.6, 0.05, 1.2
    m = rod(L=L, D=D, cd=cd)
    H, T = 0.004, 3.0
    env = SEA.with_(
        surface_z=0.0, buoyancy=False, waves=[{"height": H, "period": T, "direction_deg": 0.0}]
    )
    rho, A = SEA.density, math.pi * D**2 / 4
    z = np.linspace(-L, 0.0, 20001)
    pts = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=-1)
    for t in (0.0, 0.4, 1.1, 2.2):
        u = env.flow_velocity(pts, t)[:, 0]
        du = env.flow_acceleration(pts, t)[:, 0]
        # the fluid's force on the rod (+x); wetted length moves with η: use the kernel's
        eta = float(env.surface_elevation([0.0, 0.0], t))
        wet = z <= eta
        f = rho * A * 2.0 * du + 0.5 * rho * cd * D * np.abs(u) * u
        Fx = np.trapezoid(np.where(wet, f, 0.0), z)
        d = hydroarm.inverse_dynamics_details(
            m, [math.pi / 2], [0.0], [0.0], env=env, t=t, friction=False
        )
        # the vehicle feels the arm's reaction: fluid force on the rod minus nothing else
        fx_vehicle = float(d.base_wrench_world[3])
        assert fx_vehicle == pytest.approx(Fx, rel=2e-3, abs=1e-7)


def test_simulation_in_waves_feels_them():
    """The seed scenario near a wavy surface: the run completes and the held torque carries
    the wave period (3 s) that still water does not."""
    waves = [
        "duration=6",
        "environment.surface_z=0.3",
        "environment.depth=30",
        "environment.waves=[{height=0.6, period=3.0}]",
    ]
    r = hydroarm.simulate(hydroarm.load_scenario("seed", overrides=waves))
    still = hydroarm.simulate(hydroarm.load_scenario("seed", overrides=["duration=6"]))
    assert r.complete
    d = r.tau - still.tau
    assert np.abs(d).max() > 1e-3
    # the difference oscillates with the wave: its spectrum peaks near 1/3 Hz on joint 1
    x = d[:, 0] - d[:, 0].mean()
    f = np.fft.rfftfreq(x.size, d=r.t[1] - r.t[0])
    peak = f[1:][np.argmax(np.abs(np.fft.rfft(x))[1:])]
    assert abs(peak - 1 / 3.0) < 0.1


def test_buoyancy_overrides_and_links_without_segments_under_a_surface():
    """Submerged, field mode keeps the model's buoyancy overrides exactly (as the uniform
    path); a link with a buoyancy volume but no segments is buoyant under the surface only."""
    from hydroarm.model.random import random_model_dict

    d = random_model_dict(3, seed=4, prismatic=0.0)
    d["links"][1]["hydro"] = {"buoyancy_volume": 2e-3, "buoyancy_center": [0.05, 0.01, 0.0]}
    d["links"][2].setdefault("hydro", {})
    d["links"][2]["hydro"]["buoyancy_volume"] = 1.5e-3
    d["links"][2]["hydro"]["buoyancy_center"] = [0.02, 0.0, 0.03]
    d.pop("payload", None)
    m = build_model(d, "test:overrides")
    Q = np.random.default_rng(3).uniform(-1, 1, (4, 3))
    deep = SEA.with_(surface_z=20.0)
    np.testing.assert_allclose(
        hydroarm.gravity_torque(m, Q, env=deep), hydroarm.gravity_torque(m, Q, env=SEA), atol=1e-12
    )
    dry = SEA.with_(surface_z=-20.0)
    np.testing.assert_allclose(
        hydroarm.gravity_torque(m, Q, env=dry), hydroarm.gravity_torque(m, Q), atol=1e-12
    )
    wavy = SEA.with_(surface_z=0.1, waves=[WAVE], depth=15.0)
    parts = hydro_breakdown(m, Q, np.zeros_like(Q), np.zeros_like(Q), wavy, t=0.7)
    total = sum(v for k, v in parts.as_dict().items() if k != "total")
    np.testing.assert_allclose(total, parts.total, atol=1e-10)


@pytest.mark.parametrize("angle_deg", [25.0, 60.0])
def test_buoyancy_of_an_inclined_link_follows_its_wetted_axis(angle_deg):
    """A rod pointing down at an angle θ below the horizontal, crossing the surface: the
    vehicle feels −(m − ρ A L_wet) g with L_wet = (surface − z_tip)/sin θ."""
    L, D, mass = 0.6, 0.05, 1.0
    m = rod(L=L, D=D, mass=mass)
    th = math.radians(angle_deg)
    rho, g, A = SEA.density, 9.81, math.pi * D**2 / 4
    z_tip = -L * math.sin(th)
    for frac in (0.2, 0.5, 0.9):
        zs = z_tip + frac * (0.0 - z_tip)
        env = SEA.with_(surface_z=zs, drag=False)
        L_wet = (zs - z_tip) / math.sin(th)
        fz = _vertical_force(m, th, env)
        assert fz == pytest.approx(-(mass - rho * A * L_wet) * g, rel=1e-12)


def test_scenario_format_doc_wavy_environment_example_loads():
    import re
    import tomllib
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "scenario-format.md").read_text()
    block = re.search(
        r"```toml\n(\[environment\]\npreset = \"seawater\"\nsurface_z.*?)```", doc, re.S
    ).group(1)
    env = Environment.from_dict(tomllib.loads(block)["environment"], source="doc")
    assert env.surface_z == 0.3 and env.depth == 30.0 and len(env.waves) == 1
    sc = hydroarm.load_scenario(
        "seed",
        overrides=[
            "environment.surface_z=0.3",
            "environment.depth=30",
            "environment.waves=[{height=0.6, period=3.0}]",
        ],
    )
    assert sc.environment == env.with_(name=sc.environment.name)
