"""``hydroarm dynamics``: τ, M, C q̇, G in vacuum and water, the breakdown, errors."""

from __future__ import annotations

import json

import numpy as np
from click.testing import CliRunner

import hydroarm
from hydroarm.cli import cli

SEED = hydroarm.load_model("seed")
ARGS = ["--q", "0.3,-0.7,0.5", "--qd", "0.5,-0.4,0.8", "--qdd", "0.2,0.1,-0.3"]
Q, QD, QDD = np.array([0.3, -0.7, 0.5]), np.array([0.5, -0.4, 0.8]), np.array([0.2, 0.1, -0.3])


def run(*args):
    return CliRunner().invoke(cli, list(args))


def test_json_in_vacuum_matches_the_python_api():
    r = run("dynamics", "seed", *ARGS, "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    np.testing.assert_allclose(doc["tau"], hydroarm.inverse_dynamics(SEED, Q, QD, QDD), rtol=1e-15)
    np.testing.assert_allclose(doc["M"], hydroarm.mass_matrix(SEED, Q), rtol=1e-15)
    np.testing.assert_allclose(
        doc["C_qd"], hydroarm.coriolis_matrix(SEED, Q, QD) @ QD, rtol=1e-13, atol=1e-15
    )
    np.testing.assert_allclose(doc["G"], hydroarm.gravity_torque(SEED, Q), rtol=1e-15, atol=1e-15)
    assert doc["units"] == ["N·m"] * 3


def test_seawater_breakdown_sums_and_matches_the_api():
    r = run(
        "dynamics",
        "seed",
        *ARGS,
        "--env",
        "seawater",
        "--current",
        "0.2,0,0",
        "--breakdown",
        "--json",
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    env = hydroarm.Environment.seawater(current=(0.2, 0.0, 0.0))
    tau = hydroarm.inverse_dynamics(SEED, Q, QD, QDD, env=env)
    np.testing.assert_allclose(doc["tau"], tau, rtol=1e-14)
    parts = doc["breakdown"]
    total = sum(np.array(v) for k, v in parts.items() if k != "total")
    np.testing.assert_allclose(total, tau, atol=1e-10)
    assert abs(np.array(parts["drag"])).max() > 1e-3
    np.testing.assert_allclose(doc["M"], hydroarm.mass_matrix(SEED, Q, env=env), rtol=1e-15)


def test_text_output_and_degrees():
    r = run("dynamics", "seed", "--q", "0,90,0", "--deg", "--env", "seawater", "--breakdown")
    assert r.exit_code == 0, r.output
    assert "M(q):" in r.output and "buoyancy" in r.output and "seawater" in r.output
    G = hydroarm.gravity_torque(SEED, [0, np.pi / 2, 0], env="seawater")
    from hydroarm.cli.tables import vec

    assert f"G(q)        = {vec(G)}" in r.output


def test_bad_input_is_one_line():
    for args in (
        ["dynamics", "seed", "--q", "0,0"],
        ["dynamics", "seed", "--q", "0,nan,0"],
        ["dynamics", "nosuch"],
        ["dynamics", "seed", "--temperature", "15"],
        ["dynamics", "seed", "--env", "seawater", "--current", "1,2"],
    ):
        r = run(*args)
        assert r.exit_code != 0, args
        assert "Traceback" not in r.output
        lines = [ln for ln in r.output.splitlines() if ln.strip()]
        assert len(lines) <= 3, r.output
