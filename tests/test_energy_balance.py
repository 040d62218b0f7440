"""The energy balance with the flow's work (docs/simulation.md, "The energy balance"): the
drag's power split into dissipation in the relative flow and the flow's share, the flow's power
through the added-mass velocity terms and the fluid acceleration, the Munk moment of a steady
current, and start + work_in − dissipated + flow_work = end along runs in still water, a 3 m/s
current and waves."""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest
from click.testing import CliRunner

import hydroarm
from hydroarm.cli import cli
from hydroarm.errors import ReynoldsRangeWarning
from hydroarm.plant.breakdown import EFFECT_LABELS, breakdown_and_power
from hydroarm.sim.simulate import simulate
from test_hydro_dynamics import RHO, SEA, SEED, rod

CURRENT = SEA.with_(current=(3.0, 0.5, -0.2))
WAVES = SEA.with_(
    surface_z=3.0,  # the whole arm stays under water (reach 0.85 m)
    depth=20.0,
    current=(0.3, 0.0, 0.0),
    current_profile={"kind": "power"},
    waves=[{"height": 0.6, "period": 4.0, "direction_deg": 30.0}],
)
ENVIRONMENTS = {
    "still": SEA,
    "still, no Munk": SEA.with_(munk_moment=False),
    "current": CURRENT,
    "current, no Munk": CURRENT.with_(munk_moment=False),
    "ramped current": SEA.with_(current=(0.3, 0, 0), current_schedule=((0, 5, 10), (0, 1, 1))),
    "waves": WAVES,
    "waves, no Munk": WAVES.with_(munk_moment=False),
}


def _states(count=25, seed=0):
    rng = np.random.default_rng(seed)
    return (rng.uniform(-1.5, 1.5, (count, 3)) for _ in range(3))


@pytest.mark.parametrize("name", list(ENVIRONMENTS))
def test_fluid_power_split_matches_the_breakdown_torques(name):
    """q̇·(τ_drag + τ_added_mass_coriolis + τ_fluid_acceleration) = dissipation − flow − munk at
    random states: the strip-by-strip split of the drag, and the closed form [0; u × ω]ᵀ M_A
    [0; u] of the added-mass velocity terms, against the torques of the breakdown."""
    env = ENVIRONMENTS[name]
    Q, QD, QDD = _states()
    t = np.linspace(0.0, 3.0, len(Q))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReynoldsRangeWarning)  # 3 m/s: Re > 2e5
        b, p = breakdown_and_power(SEED, Q, QD, QDD, env, t=t)
    fluid = np.einsum("ti,ti->t", QD, b.drag + b.added_mass_coriolis + b.fluid_acceleration)
    scale = np.abs(fluid).max()
    np.testing.assert_allclose(p.dissipation - p.flow - p.munk, fluid, rtol=0, atol=1e-12 * scale)
    assert np.all(p.dissipation > 0.0)
    if not env.has_current and not env.has_waves:
        assert np.all(p.flow == 0.0)  # still water does no work
    if env.munk_moment:
        assert np.all(p.munk == 0.0)
    else:
        assert np.abs(p.munk).max() > 1e-3 * scale  # the switch is not energy-neutral


def test_dissipation_and_flow_share_of_a_rotating_rod_in_a_current_closed_form():
    """A rod along x on a z joint at ω in the current u = (0, U, 0), U < 0 (every strip moves
    faster than the water): strip at s moves at ω s ŷ, relative w = ω s − U > 0, so with a
    constant C_d the dissipation is ∫ ½ρC_dD w³ ds = ½ρC_dD ((ωL − U)⁴ − U⁴)/(4ω) and the
    current's share ∫ F·u ds = −½ρC_dD U ((ωL − U)³ + U³)/(3ω) (Gauss points exact: cubics)."""
    L, D, cd, omega, U = 0.5, 0.05, 1.2, 2.0, -0.5
    m = rod(L=L, D=D)
    env = SEA.with_(current=(0.0, U, 0.0), buoyancy=False, added_mass=False)
    _, p = breakdown_and_power(m, [0.0], [omega], [0.0], env)
    k = 0.5 * RHO * cd * D
    assert p.dissipation == pytest.approx(k * ((omega * L - U) ** 4 - U**4) / (4 * omega), 1e-12)
    assert p.flow == pytest.approx(-k * U * ((omega * L - U) ** 3 + U**3) / (3 * omega), 1e-12)


@pytest.mark.parametrize("q", [0.4, 1.1, 2.5, -0.7])
def test_added_mass_coriolis_at_rest_in_a_steady_current_is_the_munk_moment(q):
    """A rod (ca = 1, ca_axial = 0.3) at angle q to a steady current U x̂, at rest: the joint
    must hold τ = (m_axial − m_n) U² sin q cos q, m = ρπr²L·c — the fluid's Munk moment
    (m_n − m_axial) U² sin q cos q turns the rod broadside — and it is all of τ with drag and
    buoyancy off; with munk_moment off the term is 0 (one segment: the whole couple)."""
    L, D, U = 0.5, 0.05, 0.8
    m = rod(L=L, D=D, ca=1.0, ca_axial=0.3)
    env = SEA.with_(current=(U, 0.0, 0.0), drag=False, buoyancy=False)
    z = np.zeros(1)
    parts = hydroarm.hydro_breakdown(m, [q], z, z, env)
    area = math.pi * (D / 2) ** 2
    m_n, m_axial = RHO * area * L * 1.0, RHO * area * L * 0.3
    munk = (m_axial - m_n) * U**2 * math.sin(q) * math.cos(q)
    assert parts.added_mass_coriolis[0] == pytest.approx(munk, rel=1e-12)
    assert hydroarm.inverse_dynamics(m, [q], z, z, env=env)[0] == pytest.approx(munk, rel=1e-12)
    off = hydroarm.hydro_breakdown(m, [q], z, z, env.with_(munk_moment=False))
    assert off.added_mass_coriolis[0] == pytest.approx(0.0, abs=1e-15)
    assert "Munk moment" in EFFECT_LABELS["added_mass_coriolis"]


# --- along runs ----------------------------------------------------------------------------

CURRENT_SET = ["environment.current=[3.0,0.0,0.0]"]
WAVES_SET = [
    "environment.surface_z=3.0",
    "environment.depth=20.0",
    "environment.waves=[{height=0.6,period=4.0,direction_deg=30.0}]",
    "environment.current=[0.3,0.0,0.0]",
    'environment.current_profile={kind="power"}',
]


def _run(extra, dt=0.0005, duration=0.5, adaptive=True):
    hz = 1.0 / dt
    sets = [f"duration={duration}", f"dt={dt}", f"controller.rate_hz={hz}", f"output.rate_hz={hz}"]
    if adaptive:
        sets += ['integrator="adaptive"', "rtol=1e-11", "atol=1e-12"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ReynoldsRangeWarning)
        return simulate(hydroarm.load_scenario("seed", overrides=sets + list(extra)))


def _residual(e):
    works = e["work_in"] - e["dissipated"] + e["flow_work"] + e.get("munk_work", 0.0)
    return (e["total"] - e["total"][0]) - works


def _scale(e):
    """The budget's energy scale: the largest magnitude any of its series reaches."""
    return max(np.abs(v).max() for v in e.values())


def _check_balance(r, flowing: bool) -> None:
    e = r.energy
    assert np.abs(_residual(e)).max() < 1e-6 * np.abs(e["total"]).max()
    assert np.all(np.diff(e["dissipated"]) >= 0.0) and e["dissipated"][-1] > 0.0
    if flowing:
        assert abs(e["flow_work"][-1]) > 1e-3 * _scale(e)
    else:
        assert np.all(e["flow_work"] == 0.0)  # still water does no work
    s = r.summary()["energy"]
    assert s["balance_residual"] == pytest.approx(_residual(e)[-1], abs=1e-12 * _scale(e))
    assert s["dissipated"] > 0.0 and s["flow_work"] == pytest.approx(e["flow_work"][-1])


@pytest.mark.parametrize("extra", [[], WAVES_SET], ids=["still", "waves"])
def test_energy_balance_closes_along_a_run(extra):
    """DOP853 at rtol 1e-11, every control instant sampled (1 kHz): the balance closes to 1e-6
    of the energy scale max |total|, dissipation never decreases, and only moving water does
    work."""
    _check_balance(_run(extra, dt=0.001), flowing=bool(extra))


def test_energy_balance_closes_in_a_3_m_per_s_current():
    """From rest in a 3 m/s current the drag damps the arm's start with a time constant of a
    few ms, so the trapezoidal quadrature between samples (O(h²): the next test) needs h =
    25 µs to close to 1e-6 of max |total|; RK4 at h = 25 µs is then far more accurate than
    that (h/τ ≈ 0.01), and DOP853 at that rate would take minutes. The first 0.1 s hold the
    start transient."""
    _check_balance(_run(CURRENT_SET, dt=2.5e-5, duration=0.1, adaptive=False), flowing=True)


def test_the_residual_in_a_strong_current_is_second_order_quadrature():
    """RK4 in a 3 m/s current: halving the step (and the sampling) quarters the residual, so
    what is left is the trapezoidal quadrature of the powers between samples (O(h²)), not a
    missing term. The old "dissipated", ∫ (τ_drag + τ_friction)·q̇ dt, is negative here: it
    held the current's work; the new one is positive."""
    runs = [_run(CURRENT_SET, dt=dt, adaptive=False) for dt in (0.001, 0.0005)]
    coarse, fine = (np.abs(_residual(r.energy)).max() for r in runs)
    assert 3.6 < coarse / fine < 4.4
    r = runs[1]
    p = np.einsum("ti,ti->t", r.tau_effects["drag"] + r.tau_effects["friction"], r.qd)
    old = np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(r.t))
    assert old < 0.0 < r.energy["dissipated"][-1]


def test_munk_work_is_booked_when_the_munk_moment_is_off():
    """Without the Munk moment the fluid is not conservative: the removed couples' work is its
    own term, and with it the balance closes (as the 3 m/s test, 25 µs steps)."""
    off = CURRENT_SET + ["environment.munk_moment=false"]
    r = _run(off, dt=2.5e-5, duration=0.1, adaptive=False)
    e = r.energy
    assert "munk_work" in e and abs(e["munk_work"][-1]) > 1e-4
    assert np.abs(_residual(e)).max() < 1e-6 * np.abs(e["total"]).max()
    s = r.summary()["energy"]
    assert s["balance_residual"] == pytest.approx(_residual(e)[-1], abs=1e-12 * _scale(e))
    assert "munk_work" not in _run(CURRENT_SET, duration=0.01, adaptive=False).energy


@pytest.mark.filterwarnings("ignore::hydroarm.errors.ReynoldsRangeWarning")
def test_terminal_and_json_show_the_flow_work(tmp_path):
    args = ["simulate", "--out", str(tmp_path), "--no-plots", "--set", "duration=0.3"]
    r = CliRunner().invoke(cli, args + ["--set", CURRENT_SET[0]])
    assert r.exit_code == 0, r.output
    line = next(x for x in r.output.splitlines() if x.startswith("energy [J]"))
    assert "flow work" in line
    dissipated = float(line.split("dissipated ")[1].split(",")[0])
    assert dissipated > 0.0
    s = json.loads((tmp_path / "summary.json").read_text())["energy"]
    assert s["dissipated"] > 0.0 and s["flow_work"] > s["dissipated"] * 0.5
    header = (tmp_path / "energy.csv").read_text().splitlines()[0]
    assert "flow_work [J]" in header


@pytest.mark.filterwarnings("ignore::hydroarm.errors.ReynoldsRangeWarning")
def test_simulation_doc_energy_example(tmp_path):
    """docs/simulation.md "The energy balance": the 0.5 m/s line the command prints, and the
    balance residuals of its table at 100 Hz and 1 kHz output."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parent.parent / "docs" / "simulation.md").read_text()
    section = doc[doc.index("## The energy balance") :]
    printed = next(x for x in section.splitlines() if x.startswith("energy [J]"))
    args = ["simulate", "--no-plots", "--set", "environment.current=[0.5,0,0]"]
    r = CliRunner().invoke(cli, args + ["--out", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    assert printed in r.output.splitlines()
    s = json.loads((tmp_path / "a" / "summary.json").read_text())["energy"]
    assert s["balance_residual"] == pytest.approx(-6.2e-4, abs=0.05e-4)
    r = CliRunner().invoke(
        cli, args + ["--out", str(tmp_path / "b"), "--set", "output.rate_hz=1000"]
    )
    assert r.exit_code == 0, r.output
    s = json.loads((tmp_path / "b" / "summary.json").read_text())["energy"]
    assert s["balance_residual"] == pytest.approx(1.2e-6, abs=0.05e-6)
    assert (s["work_in"], s["dissipated"], s["flow_work"]) == pytest.approx(
        (8.636, 41.95, 39.07), abs=6e-3
    )


def test_hydrodynamics_doc_munk_example():
    """docs/hydrodynamics.md "The Munk moment in a steady current": the rod at 45° to 0.8 m/s."""
    m = rod(L=0.5, D=0.05)
    env = SEA.with_(current=(0.8, 0.0, 0.0), buoyancy=False)
    z = np.zeros(1)
    b = hydroarm.hydro_breakdown(m, [math.pi / 4], z, z, env)
    assert b.drag[0] == pytest.approx(1.2312, abs=5e-5)
    assert b.added_mass_coriolis[0] == pytest.approx(-0.3223, abs=5e-5)
    assert b.total[0] == pytest.approx(0.9089, abs=5e-5)
    assert b.added_mass_coriolis[0] / b.drag[0] == pytest.approx(-0.26, abs=0.005)
    off = hydroarm.hydro_breakdown(m, [math.pi / 4], z, z, env.with_(munk_moment=False))
    assert off.total[0] == pytest.approx(1.2312, abs=5e-5) and off.added_mass_coriolis[0] == 0
