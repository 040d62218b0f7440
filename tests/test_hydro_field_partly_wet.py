"""A link cut by the free surface: where its added-mass velocity terms take the flow, and its
buoyancy with a `buoyancy_center` override (docs/hydrodynamics.md, "Free surface").

Both the compiled fluid stage (hydro/stage_nb.py, through inverse_dynamics) and the breakdown
(plant/breakdown.py, the stage's terms projected) are checked; the buoyancy against a
strip-theory reference written here with NumPy alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hydroarm
from hydroarm import Environment
from hydroarm.kinematics.fk import chain_frames
from hydroarm.plant.breakdown import hydro_breakdown
from test_hydro_field import rod

SEED = hydroarm.load_model("seed")
SEA = Environment.seawater()
#: a current that exists only at and above the still surface: zero from 1 mm depth down
AIR_ONLY = {"kind": "table", "depth": [0.0, 0.001], "factor": [1.0, 0.0]}

# the override rod: L, D, the override's volume factor and its offset from the segment's centroid
L, D = 0.6, 0.05
V_FACTOR = 1.5
OFFSET = np.array([0.04, 0.01, 0.03])


def override_rod() -> hydroarm.Model:
    """test_hydro_field's rod (default C_d) with its buoyancy overridden: V_FACTOR × the
    cylinder's volume at the cylinder's centroid + OFFSET (link frame)."""
    V = V_FACTOR * math.pi * D**2 / 4 * L
    c = np.array([L / 2, 0.0, 0.0]) + OFFSET
    return rod(L, D, cd=None, buoyancy_volume=V, buoyancy_center=c.tolist())


ROD = override_rod()


def _forearm_cut(q: np.ndarray, wet: float) -> tuple[float, np.ndarray]:
    """The still-surface height that leaves the fraction ``wet`` of the seed's forearm axis
    under water (its tip is the lowest point at the states used here), and the world centre of
    the whole forearm's segment."""
    _, T = chain_frames(SEED, q[None])
    R, p = T[0, 2, :3, :3], T[0, 2, :3, 3]
    a, b = R @ [-0.35, 0.0, 0.0] + p, p  # the forearm's axis, elbow to tip
    assert b[2] < a[2]
    return a[2] + (1.0 - wet) * (b[2] - a[2]), 0.5 * (a + b)


@pytest.mark.parametrize("qd", [(0.0, 0.0, 0.0), (0.5, -0.4, 0.8)])
@pytest.mark.parametrize("current", [(0.5, 0.0, 0.0), (0.3, 0.2, 0.0)])
def test_a_current_above_the_water_does_not_act_on_a_partly_wet_forearm(qd, current):
    """The surface leaves the forearm's lower quarter wet, so the centre of its whole segment
    is in the air, where the current blows; the water the arm is in is still, so every torque
    equals still water's, in the compiled kernel and in the breakdown, at rest and moving.
    (Before the fix, the added-mass velocity terms took the current at that centre: τ moved by
    e.g. (−0.0148, 0.0601, 0.0429) N·m at 0.5 m/s, moving.)"""
    q, qd, qdd = np.array([0.3, -0.7, 0.2]), np.array(qd), np.array([0.2, 0.1, -0.3])
    z, centre = _forearm_cut(q, wet=0.25)
    still = SEA.with_(surface_z=z, depth=20.0)
    air = still.with_(current=current, current_profile=AIR_ONLY)
    # the premise: the whole forearm's centre is above the water, in the current
    assert centre[2] > z
    np.testing.assert_allclose(air.flow_velocity(centre, 0.0), current, rtol=0, atol=1e-15)
    tau_still = hydroarm.inverse_dynamics(SEED, q, qd, qdd, env=still)
    # the water matters: the partly wet arm is not the arm in vacuum
    assert np.abs(tau_still - hydroarm.inverse_dynamics(SEED, q, qd, qdd)).max() > 0.1
    np.testing.assert_allclose(
        hydroarm.inverse_dynamics(SEED, q, qd, qdd, env=air), tau_still, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(
        hydroarm.forward_dynamics(SEED, q, qd, tau_still, env=air), qdd, rtol=0, atol=1e-11
    )
    a, b = hydro_breakdown(SEED, q, qd, qdd, air), hydro_breakdown(SEED, q, qd, qdd, still)
    for name, part in a.as_dict().items():
        np.testing.assert_allclose(part, getattr(b, name), rtol=0, atol=1e-12, err_msg=name)
    # the terms at stake: the same current in the water moves them, at rest too (Munk moment)
    c = hydro_breakdown(SEED, q, qd, qdd, still.with_(current=current))
    assert np.abs(c.added_mass_coriolis - b.added_mass_coriolis).max() > 1e-3


def _rod_buoyancy_reference(q: float, surface_z: float, strips: int = 200_000) -> float:
    """The joint torque (N·m) against the buoyancy of ROD at angle q under the still surface
    ``surface_z``, by strip theory with NumPy alone: the axis cut into strips, the wet ones
    (midpoint under the surface) give V_wet and their centroid; the override is scaled by
    V_wet / V_cylinder and placed at that centroid + (override − cylinder centroid)."""
    e = np.array([math.cos(q), 0.0, -math.sin(q)])  # the link's x axis in the world (R_y(q))
    ez = np.array([math.sin(q), 0.0, math.cos(q)])  # its z axis
    ey = np.array([0.0, 1.0, 0.0])
    s = (np.arange(strips) + 0.5) * (L / strips)
    wet = s * e[2] < surface_z
    if not wet.any():
        return 0.0
    A = math.pi * D**2 / 4
    v_wet = A * (L / strips) * wet.sum()
    centroid = s[wet].mean()  # along the axis
    vol = V_FACTOR * v_wet
    c_link = np.array([centroid, 0.0, 0.0]) + OFFSET
    c = c_link[0] * e + c_link[1] * ey + c_link[2] * ez  # world, about the joint
    Fz = SEA.density * 9.81 * vol
    # the buoyancy's moment about the joint axis y is (c × F)_y = −c_x F_z; the joint holds it
    return c[0] * Fz


def _buoyancy_torque(q: float, surface_z: float) -> float:
    """The joint torque against the fluid on ROD held still: τ(water) − τ(vacuum)."""
    env = SEA.with_(surface_z=surface_z)
    wet = hydroarm.inverse_dynamics(ROD, [q], [0.0], [0.0], env=env, friction=False)
    return float(wet[0] - hydroarm.inverse_dynamics(ROD, [q], [0.0], [0.0], friction=False)[0])


@pytest.mark.parametrize("frac", [0.1, 0.4, 0.75, 0.97])
def test_override_buoyancy_of_a_partly_wet_link_equals_a_strip_theory_reference(frac):
    """The rod inclined 40° down, the surface leaving ``frac`` of its axis wet: the compiled
    kernel's and the breakdown's buoyancy torque equal the strip-theory reference; fully wet,
    the reference gives the override itself."""
    q = math.radians(40.0)
    z_tip = -L * math.sin(q)
    z = z_tip * (1.0 - frac)
    ref = _rod_buoyancy_reference(q, z)
    assert _buoyancy_torque(q, z) == pytest.approx(ref, rel=1e-4)
    parts = hydro_breakdown(ROD, [q], [0.0], [0.0], SEA.with_(surface_z=z), friction=False)
    assert float(parts.buoyancy[0]) == pytest.approx(ref, rel=1e-4)
    # the reference fully wet is the override's volume at the override's centre
    c = np.array([L / 2, 0.0, 0.0]) + OFFSET
    full = _rod_buoyancy_reference(q, 1.0)
    V = V_FACTOR * math.pi * D**2 / 4 * L
    assert full == pytest.approx((c[0] * math.cos(q) + c[2] * math.sin(q)) * SEA.density * 9.81 * V)


def test_override_buoyancy_is_continuous_as_the_link_goes_under():
    """Sweeping the surface up past the rod's top end (the joint, z = 0): τ is continuous
    across the crossing (its step there is no larger than its steps nearby, which the sweep's
    step bounds) and, fully wet, equals the uniform path's (no surface), which uses the
    override. Before the fix it jumped by ρ g V_override × the override's horizontal offset,
    0.888 N·m here."""
    q, qd, qdd = math.radians(40.0), 0.8, 0.3
    h = 1e-4
    zs = np.arange(-200, 201) * h  # the crossing at z = 0 lies between two samples
    zs = zs + 0.5 * h
    tau = np.array(
        [
            hydroarm.inverse_dynamics(ROD, [q], [qd], [qdd], env=SEA.with_(surface_z=z))[0]
            for z in zs
        ]
    )
    steps = np.abs(np.diff(tau))
    k = int(np.searchsorted(zs, 0.0)) - 1  # steps[k] spans the crossing
    assert zs[k] < 0.0 < zs[k + 1]
    neighbours = np.concatenate([steps[k - 20 : k], steps[k + 1 : k + 21]])
    # below the surface τ moves with the wet length at a slope of order ρ g A L / sin 40° per m
    slope = SEA.density * 9.81 * V_FACTOR * math.pi * D**2 / 4 * L / math.sin(q)
    assert steps[k] <= 2.0 * neighbours.max() + 1e-12
    assert steps[k] < slope * h
    # the old jump would have been ρ g V (offset's horizontal lever), far above the bound
    lever = OFFSET[0] * math.cos(q) + OFFSET[2] * math.sin(q)
    assert SEA.density * 9.81 * V_FACTOR * math.pi * D**2 / 4 * L * lever > 100 * slope * h
    # fully wet: the uniform path's value, the override exactly
    deep = hydroarm.inverse_dynamics(ROD, [q], [qd], [qdd], env=SEA)[0]
    assert tau[-1] == pytest.approx(deep, rel=0, abs=1e-12)


def test_hydrodynamics_doc_override_worked_example():
    """docs/hydrodynamics.md, "Free surface": the override rod at 40°, its axis half wet."""
    q = math.radians(40.0)
    z = -0.5 * L * math.sin(q)
    tau = _buoyancy_torque(q, z)
    assert tau == pytest.approx(_rod_buoyancy_reference(q, z), rel=1e-4)
    # ρ g V/2 = 1026 · 9.81 · 0.8836e-3 m³ = 8.893215 N at (0.49, 0.01, 0.03) m in the link frame
    assert tau == pytest.approx(8.893215 * (0.49 * math.cos(q) + 0.03 * math.sin(q)), rel=1e-6)
    assert round(tau, 6) == 3.509666
    # before the fix: at the wetted centroid (0.45, 0, 0), 3.065669 N·m
    assert round(8.893215 * 0.45 * math.cos(q), 6) == pytest.approx(3.065669, abs=2e-6)
    assert round(_buoyancy_torque(q, 1.0), 6) == 4.975553


def test_override_rod_partly_wet_breakdown_sums_to_the_kernel_in_a_sheared_current_and_waves():
    """Moving, partly wet, in a current profile and a wave: the breakdown's parts (the stage's
    terms: the shifted centre for the buoyancy and the Kirchhoff flow) sum to the recursion's
    τ."""
    env = SEA.with_(
        surface_z=-0.2,
        depth=20.0,
        current=(0.4, 0.1, 0.0),
        current_profile={"kind": "power"},
        waves=[{"height": 0.1, "period": 3.0, "direction_deg": 20.0}],
    )
    rng = np.random.default_rng(7)
    q = rng.uniform(0.4, 1.2, (8, 1))
    qd, qdd, ts = rng.uniform(-1.5, 1.5, (8, 1)), rng.uniform(-1.5, 1.5, (8, 1)), np.arange(8.0)
    parts = hydro_breakdown(ROD, q, qd, qdd, env, t=ts)
    total = sum(v for k, v in parts.as_dict().items() if k != "total")
    np.testing.assert_allclose(total, parts.total, rtol=0, atol=1e-10)
    assert np.abs(parts.added_mass_coriolis).max() > 1e-3 and np.abs(parts.buoyancy).max() > 0.1
