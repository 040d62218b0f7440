"""Simulation: the seed scenario's success criterion, RK4 against the adaptive integrator,
computed torque with and without the water, energy balance, divergence, joint stops,
saturation, noise, and the `hydroarm simulate` command."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import hydroarm
from hydroarm.cli import cli
from hydroarm.sim.simulate import SimulationError, simulate

THETA_F = np.array([math.pi / 3, math.pi / 2, -math.pi / 6])


@pytest.fixture(scope="module")
def seed_result():
    return simulate(hydroarm.load_scenario("seed"))


def test_seed_scenario_meets_its_success_criterion(seed_result):
    r = seed_result
    assert r.complete and r.t[-1] == pytest.approx(12.0)
    assert r.status == 0 and r.message == "The run reached its end time."
    hold = r.t >= 11.0
    assert np.abs(r.q[hold] - THETA_F).max() <= 1e-3
    # the reference is Table I's cubic, and the arm tracks it within a few mrad throughout
    np.testing.assert_allclose(r.q_ref[-1], THETA_F, atol=1e-12)
    assert r.tracking_max.max() < 0.02
    assert np.all(np.abs(r.tau) <= np.array([40.0, 40.0, 20.0]) + 1e-12)


def test_result_series_are_consistent(seed_result):
    r = seed_result
    T, n = r.q.shape
    assert r.com_position.shape == (T, n, 3) and r.joint_wrench.shape == (T, n, 6)
    # τ by effect sums to the applied torque
    total = sum(r.tau_effects.values())
    np.testing.assert_allclose(total, r.tau, atol=1e-9)
    # CoM positions are the forward kinematics of q
    np.testing.assert_allclose(
        r.com_position,
        hydroarm.com_positions(r.model_name, r.q)
        if isinstance(r.model_name, hydroarm.Model)
        else hydroarm.com_positions(hydroarm.load_model("seed"), r.q),
        atol=1e-12,
    )
    # q̈ is the plant's acceleration under the applied (held) torque at each sample
    env = hydroarm.Environment.seawater()
    seed = hydroarm.load_model("seed")
    np.testing.assert_allclose(
        r.qdd, hydroarm.forward_dynamics(seed, r.q, r.qd, r.tau, env=env), atol=1e-9
    )
    # and the base reaction is what inverse dynamics gives for that motion
    d = hydroarm.inverse_dynamics_details(seed, r.q[::50], r.qd[::50], r.qdd[::50], env=env)
    np.testing.assert_allclose(r.base_wrench[::50], d.base_wrench_world, atol=1e-9)


def test_energy_balance_along_a_run():
    """work of τ = change of energy (rigid + fluid kinetic + potential with buoyancy) +
    dissipation (drag and friction), with 1 kHz output for the quadrature."""
    r = simulate(hydroarm.load_scenario("seed", overrides=["output.rate_hz=1000", "duration=6"]))
    e = r.energy
    residual = (e["total"] - e["total"][0]) - (e["work_in"] - e["dissipated"])
    scale = max(np.abs(e["work_in"]).max(), 1.0)
    assert np.abs(residual).max() < 1e-4 * scale
    assert np.all(np.diff(e["dissipated"]) >= -1e-12)
    assert e["dissipated"][-1] > 0.05


def test_rk4_agrees_with_the_adaptive_integrator():
    """RK4 at 1 ms is within 2e-6 rad of DOP853 at rtol 1e-11, and converges to it at 4th order
    (the smooth Coulomb friction, F_c/ε over M11, makes joint 1 stiff near rest)."""
    common = ["duration=0.5", "output.rate_hz=100"]
    ada = simulate(
        hydroarm.load_scenario(
            "seed", overrides=common + ["integrator=adaptive", "rtol=1e-11", "atol=1e-13"]
        )
    )
    errs = []
    for dt in (1e-3, 5e-4):
        rk4 = simulate(hydroarm.load_scenario("seed", overrides=common + [f"dt={dt}"]))
        assert rk4.q.shape == ada.q.shape
        errs.append(np.abs(rk4.q - ada.q).max())
    assert errs[0] <= 2e-6
    assert errs[1] <= errs[0] / 8


def test_semi_implicit_euler_tracks_too():
    # at rest joint 1's friction slope is past Euler's bound (dt·λ = 2.37 > 2): refused unless
    # forced (tests/test_stiffness.py); away from rest it tracks all the same
    r = simulate(hydroarm.load_scenario("seed", overrides=["integrator=euler", "force=true"]))
    assert np.abs(r.q[r.t >= 11.0] - THETA_F).max() <= 2e-3


def test_computed_torque_with_the_water_beats_the_rigid_model_fivefold():
    ct = [
        "controller.type=computed_torque",
        "controller.kp=[100,100,100]",
        "controller.kd=[20,20,20]",
    ]
    full = simulate(hydroarm.load_scenario("seed", overrides=ct))
    rigid = simulate(
        hydroarm.load_scenario("seed", overrides=ct + ['controller.environment="vacuum"'])
    )
    rms_full = np.sqrt(np.mean(full.tracking_error**2))
    rms_rigid = np.sqrt(np.mean(rigid.tracking_error**2))
    assert rms_full <= rms_rigid / 5
    assert rms_full < 1e-4


def test_a_diverging_run_stops_with_a_clear_error_and_keeps_its_samples(tmp_path):
    bad = [
        "dt=0.02",
        "controller.rate_hz=50",
        "output.rate_hz=50",
        "controller.kd=[400,400,400]",
        "controller.saturate=false",
        "force=true",  # past the stiffness check (which refuses it), to see it diverge
    ]
    with pytest.raises(SimulationError) as info:
        simulate(hydroarm.load_scenario("seed", overrides=bad))
    msg = str(info.value)
    assert "diverged at t =" in msg and "q = [" in msg
    part = info.value.result
    assert part is not None and not part.complete and part.samples > 1
    assert part.status == -1 and part.message == msg  # as solve_ivp: -1, failed
    assert np.all(np.isfinite(part.q))
    r = CliRunner().invoke(
        cli, ["simulate", "--out", str(tmp_path)] + sum((["--set", b] for b in bad), [])
    )
    assert r.exit_code == 1
    assert "diverged" in r.output and "Traceback" not in r.output
    saved = hydroarm.sim.result.Result.load(tmp_path)
    assert not saved.complete and saved.samples == part.samples
    assert (saved.status, saved.message) == (-1, msg)


def test_joint_stop_holds_a_joint_driven_past_its_limit():
    """PD towards q2 = 170° (limit 135°): the stop catches the joint, an event says so."""
    over = [
        "trajectory={type='hold', q_deg=[0, 170, 0]}",
        "initial.q_deg=[0, 120, 0]",
        "duration=2",
        "controller.type=pd",
    ]
    r = simulate(hydroarm.load_scenario("seed", overrides=over))
    kinds = [e.kind for e in r.events]
    assert "joint_limit" in kinds
    ev = next(e for e in r.events if e.kind == "joint_limit")
    assert ev.joint == 1 and 0.0 < ev.time < 1.0
    lim = math.radians(135)
    assert r.q[:, 1].max() < lim + 0.02  # a stiff stop: small penetration
    assert abs(r.q[-1, 1] - lim) < 0.02


def test_saturation_clips_the_torque_and_is_reported():
    over = [
        "trajectory={type='hold', q_deg=[0, -45, 60]}",
        "initial.q_deg=[0, -90, 0]",
        "duration=1",
        "controller.kp=[2000,2000,2000]",
        "controller.kd=[5,60,30]",
    ]
    r = simulate(hydroarm.load_scenario("seed", overrides=over))
    limits = np.array([40.0, 40.0, 20.0])
    assert np.all(np.abs(r.tau) <= limits + 1e-12)
    assert np.isclose(np.abs(r.tau).max(axis=0), limits).any()
    assert "saturation" in [e.kind for e in r.events]


def test_measurement_noise_is_seeded_and_reproducible():
    noisy = [
        "duration=1",
        "controller.noise_q=1e-4",
        "controller.noise_qd=1e-3",
        "controller.encoder_counts_per_rev=65536",
    ]
    a = simulate(hydroarm.load_scenario("seed", overrides=noisy + ["controller.seed=3"]))
    b = simulate(hydroarm.load_scenario("seed", overrides=noisy + ["controller.seed=3"]))
    c = simulate(hydroarm.load_scenario("seed", overrides=noisy + ["controller.seed=4"]))
    clean = simulate(hydroarm.load_scenario("seed", overrides=["duration=1"]))
    assert np.array_equal(a.q, b.q)
    assert not np.array_equal(a.q, c.q)
    assert 0 < np.abs(a.q - clean.q).max() < 0.01


def test_moving_base_and_current_run():
    over = [
        "duration=1",
        'base.type="constant_velocity"',
        "base.linear_velocity=[0.2,0,0]",
        "environment.current=[0.1,0.1,0]",
    ]
    r = simulate(hydroarm.load_scenario("seed", overrides=over))
    assert r.complete and np.all(np.isfinite(r.q))
    still = simulate(hydroarm.load_scenario("seed", overrides=["duration=1"]))
    assert np.abs(r.tau - still.tau).max() > 1e-3  # the flow is felt


def test_cli_simulate_writes_results_and_prints_a_summary(tmp_path):
    r = CliRunner().invoke(
        cli, ["simulate", "--out", str(tmp_path), "--set", "duration=1", "--json"]
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    assert doc["scenario"] == "seed" and doc["summary"]["complete"]
    for name in (
        "joints.csv",
        "torques.csv",
        "torque_effects.csv",
        "result.npz",
        "summary.json",
        "joint_displacement.png",
        "torque_by_effect.png",
    ):
        assert (tmp_path / name).exists(), name
    import os

    umask = os.umask(0)
    os.umask(umask)
    assert (tmp_path / "joints.csv").stat().st_mode & 0o777 == 0o666 & ~umask
    r = CliRunner().invoke(
        cli, ["simulate", "--out", str(tmp_path / "b"), "--set", "duration=1", "--no-plots"]
    )
    assert r.exit_code == 0, r.output
    assert "tracking error RMS" in r.output and "peak torque" in r.output
    assert not (tmp_path / "b" / "joint_displacement.png").exists()
    assert not (tmp_path / "energy.png").exists()  # the energy figure is drawn on request
    pick = 'output.figures=["energy","joint_torques"]'
    r = CliRunner().invoke(
        cli, ["simulate", "--out", str(tmp_path / "c"), "--set", "duration=1", "--set", pick]
    )
    assert r.exit_code == 0, r.output
    assert sorted(p.name for p in (tmp_path / "c").glob("*.png")) == [
        "energy.png",
        "joint_torques.png",
    ]


def test_cli_simulate_bad_input_is_one_line(tmp_path):
    for args in (
        ["simulate", "nosuch"],
        ["simulate", "--set", "dt=-1"],
        ["simulate", "--set", "controller.kp=[1,2]"],
    ):
        r = CliRunner().invoke(cli, args)
        assert r.exit_code != 0, args
        assert "Traceback" not in r.output
        assert len([ln for ln in r.output.splitlines() if ln.strip()]) <= 2, r.output
