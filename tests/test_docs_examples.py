"""The numbers quoted in docs/ are the numbers the code gives."""

from __future__ import annotations

import math

import numpy as np
import pytest

import hydroarm
from oracles import pinocchio_mass_com


def test_urdf_doc_seed_mass_matrix(tmp_path):
    path = tmp_path / "seed.urdf"
    hydroarm.export_urdf("seed", path)
    q = np.array([0.3, -0.7, 0.5])
    M, mass, _ = pinocchio_mass_com(path, q)
    doc = np.array([[0.426229, 0.0, 0.0], [0.0, 0.587736, 0.168896], [0.0, 0.168896, 0.070607]])
    np.testing.assert_allclose(M, doc, atol=5e-7)
    assert abs(mass - 5.2) < 1e-12
    assert abs(M[2, 2] - (0.01460667 + 1.4 * 0.2**2)) < 1e-12


def test_kinematics_doc_worked_example():
    arm = hydroarm.load_model("seed")
    q = np.array([0.3, -0.7, 0.5])
    np.testing.assert_allclose(
        hydroarm.fk(arm, q)[:3, 3], [0.619975, 0.191781, -0.227221], atol=5e-7
    )
    Jv = hydroarm.jacobian(arm, q)[3:]
    r = 0.4 * np.cos(q[1]) + 0.35 * np.cos(q[1] + q[2])
    assert abs(r - 0.648960) < 5e-7
    assert abs(np.linalg.det(Jv) - (-0.0435579)) < 5e-8
    assert abs(np.linalg.det(Jv) - (-0.4 * 0.35 * np.sin(q[2]) * r)) < 1e-15


def test_readme_30_second_example_runs_and_its_comments_hold(tmp_path, monkeypatch, capsys):
    import re
    from pathlib import Path

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    block = re.search(r"## 30 seconds\n\n```python\n(.*?)```", readme, re.S).group(1)
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)  # our own README, not user input
    out = capsys.readouterr().out
    assert out.startswith("3 5.2\n['turret', 'upper_arm', 'forearm']\n0.00098")
    assert "front/elbow-up [0.4636" in out.replace("[ ", "[")
    assert (tmp_path / "seed.urdf").exists()
    np.testing.assert_allclose(namespace["q"][2], [1.0472, 1.5708, -0.5236])


def test_dynamics_doc_worked_example():
    arm = hydroarm.load_model("seed")
    q, qd, qdd = np.array([0.3, -0.7, 0.5]), np.array([0.5, -0.4, 0.8]), np.array([0.2, 0.1, -0.3])
    tol = dict(rtol=0, atol=5e-7)
    np.testing.assert_allclose(
        hydroarm.inverse_dynamics(arm, q, qd, qdd), [0.131257, 9.418316, 2.828685], **tol
    )
    np.testing.assert_allclose(
        hydroarm.inverse_dynamics(arm, q, qd, qdd, friction=False),
        [0.006257, 9.538316, 2.688685],
        **tol,
    )
    np.testing.assert_allclose(
        hydroarm.mass_matrix(arm, q),
        [[0.426229, 0, 0], [0, 0.587736, 0.168896], [0, 0.168896, 0.070607]],
        **tol,
    )
    np.testing.assert_allclose(hydroarm.gravity_torque(arm, q), [0, 9.594901, 2.692047], **tol)
    np.testing.assert_allclose(
        hydroarm.coriolis_matrix(arm, q, qd) @ qd, [-0.078988, -0.064690, 0.000930], **tol
    )
    np.testing.assert_allclose(
        hydroarm.forward_dynamics(arm, q, qd, [1.0, 5.0, 2.0]),
        [2.238206, -13.159125, 19.680084],
        **tol,
    )


def test_dynamics_doc_prepared_handle_example():
    from hydroarm.errors import InputError

    dyn = hydroarm.Dynamics("seed", "seawater")
    q, qd, qdd = np.array([0.3, -0.7, 0.5]), np.array([0.5, -0.4, 0.8]), np.array([0.2, 0.1, -0.3])
    tol = dict(rtol=0, atol=5e-7)
    tau = dyn.inverse(q, qd, qdd)
    np.testing.assert_allclose(tau, [0.555680, 2.146598, 1.105009], **tol)
    np.testing.assert_allclose(dyn.forward(q, qd, tau), qdd, rtol=0, atol=1e-12)
    np.testing.assert_allclose(
        dyn.mass_matrix(q),
        [[0.716913, 0, 0], [0, 0.963289, 0.272728], [0, 0.272728, 0.112066]],
        **tol,
    )
    np.testing.assert_allclose(dyn.gravity(q), [0, 2.469236, 0.983722], **tol)
    arm = hydroarm.load_model("seed")
    np.testing.assert_array_equal(tau, hydroarm.inverse_dynamics(arm, q, qd, qdd, env="seawater"))
    with pytest.raises(InputError, match=r"qdd\[1\] is nan \(joint 2\): states must be finite"):
        dyn.inverse(q, qd, [0.2, np.nan, -0.3])


def test_hydrodynamics_doc_worked_example():
    import re
    from pathlib import Path

    arm = hydroarm.load_model("seed")
    q, qd, qdd = np.array([0.3, -0.7, 0.5]), np.array([0.5, -0.4, 0.8]), np.array([0.2, 0.1, -0.3])
    parts = hydroarm.hydro_breakdown(arm, q, qd, qdd, hydroarm.Environment.seawater()).as_dict()
    text = (Path(__file__).resolve().parent.parent / "docs" / "hydrodynamics.md").read_text()
    rows = dict(re.findall(r"^\| \**(\w+)\** \| (.+) \|$", text, re.M))
    checked = 0
    for name, value in parts.items():
        doc = [float(x.strip("* ").replace("−", "-")) for x in rows[name].split("|")]
        np.testing.assert_allclose(value, doc, rtol=0, atol=5e-7, err_msg=name)
        checked += 1
    assert checked == 10
    dM = hydroarm.mass_matrix(arm, q, env="seawater") - hydroarm.mass_matrix(arm, q)
    assert abs(dM[2, 2] - 0.041459) < 5e-7
    assert abs(dM[2, 2] - 1026.0 * np.pi * 0.03**2 * 0.35**3 / 3) < 1e-12


def test_simulation_doc_worked_example(tmp_path):
    import json
    import math
    import re
    from pathlib import Path

    from click.testing import CliRunner

    from hydroarm.cli import cli

    doc = (Path(__file__).resolve().parent.parent / "docs" / "simulation.md").read_text()
    printed = re.search(r"## Worked example.*?```text\n(.*?)```", doc, re.S).group(1)
    out = tmp_path / "seed"
    r = CliRunner().invoke(cli, ["simulate", "--out", str(out)])
    assert r.exit_code == 0, r.output
    assert r.output.replace(str(out), "hydroarm-out/seed") == printed
    result = hydroarm.sim.result.Result.load(out)
    theta_f = np.array([math.pi / 3, math.pi / 2, -math.pi / 6])
    settled = np.abs(result.q[result.t >= 11.0] - theta_f).max(axis=0)
    np.testing.assert_allclose(settled, [3.4e-5, 3.6e-7, 1.8e-5], rtol=0.02)
    energy = json.loads((out / "summary.json").read_text())["energy"]
    assert abs(energy["total_change"] - 5.757) < 5e-4
    assert abs(energy["balance_residual"] - (-2.1e-5)) < 0.05e-5


def test_seed_arm_doc_numbers():
    """docs/seed-arm.md's worked numbers, from the model."""
    arm = hydroarm.load_model("seed")
    sea = hydroarm.Environment.seawater()
    g = 9.81
    links = arm.links
    # uniform solid cylinders along the segments
    for lk in links:
        seg = lk.segments[0]
        m, r, L = lk.mass, seg.diameter / 2, seg.length
        axial, transverse = 0.5 * m * r**2, m * (3 * r**2 + L**2) / 12
        got = sorted(np.diag(lk.inertia))
        np.testing.assert_allclose(got, sorted([axial, transverse, transverse]), atol=5e-9)
    assert abs(0.5 * 1.8 * 0.035**2 - 0.0011025) < 1e-15
    assert abs(1.8 * (3 * 0.035**2 + 0.4**2) / 12 - 0.02455125) < 1e-15
    np.testing.assert_allclose([lk.mass * g for lk in links], [19.62, 17.658, 13.734], atol=1e-12)
    buoyancy = [sea.density * g * lk.volume for lk in links]
    np.testing.assert_allclose(buoyancy, [7.9051, 15.494, 9.9604], rtol=5e-5)
    ratio = sum(buoyancy) / (arm.total_mass * g)
    assert round(ratio, 3) == 0.654
    densities = [lk.mass / lk.volume for lk in links]
    np.testing.assert_allclose(densities, [2546, 1169, 1415], atol=0.5)
    assert round(arm.total_mass / sum(lk.volume for lk in links)) == 1569
    assert links[2].center_of_buoyancy[0] == -0.175 and links[2].com[0] == -0.15
    # joint 1 at the start pose of Table I: the Kd1 bound and the closed-loop poles
    q0 = np.array([0.0, -np.pi / 2, 0.0])
    m11 = hydroarm.mass_matrix(arm, q0)[0, 0]
    assert abs(m11 - 0.0042325) < 1e-12
    assert abs(hydroarm.mass_matrix(arm, q0, env=sea)[0, 0] - 0.0042325) < 1e-12
    assert abs(2 * m11 / 0.001 - 8.465) < 1e-9
    kp, kd = 50.0, 4.0
    poles = np.sort(np.roots([m11, kd, kp]).real)
    np.testing.assert_allclose(poles, [-932.4, -12.67], rtol=5e-4)
    assert abs(np.sqrt(kp / m11) - 108.7) < 0.05 and round(np.sqrt(kp / m11) / (2 * np.pi)) == 17
    assert abs(poles[0] * 0.001 + 0.93) < 0.005
    assert round(hydroarm.mass_matrix(arm, np.zeros(3))[1, 1], 2) == 0.62  # M22 at its largest
    # static loads of the stretched-out arm against the effort limits
    np.testing.assert_allclose(
        hydroarm.gravity_torque(arm, np.zeros(3)), [0, 11.772, 2.7468], atol=1e-12
    )
    np.testing.assert_allclose(
        hydroarm.gravity_torque(arm, np.zeros(3), env=sea), [0, 2.9460, 1.0037], atol=5e-5
    )
    assert round(40 / 11.772, 1) == 3.4 and round(20 / 2.7468) == 7
    # Table I's peak speeds against the 2 rad/s limit
    from hydroarm.trajectory.paper import paper_trajectory

    qd = paper_trajectory().sample(np.linspace(0.0, 10.0, 1001)).qd
    np.testing.assert_allclose(
        np.abs(qd).max(axis=0), [np.pi / 20, 3 * np.pi / 20, np.pi / 40], rtol=1e-12
    )
    np.testing.assert_allclose(
        [np.pi / 20, 3 * np.pi / 20, np.pi / 40], [0.15708, 0.47124, 0.07854], atol=5e-6
    )
    # the forearm tip's Reynolds number at the peak speed of joint 2
    re = 3 * np.pi / 20 * 0.75 * 0.06 / sea.viscosity
    assert 1.7e4 < re < 1.9e4
    # the forearm's added inertia about joint 3, rho pi r^2 L^3 / 3
    assert abs(sea.density * np.pi * 0.03**2 * 0.35**3 / 3 - 0.041459) < 5e-7


def test_architecture_doc_skin_friction_example():
    """docs/architecture.md, "How to add a fluid effect": a rod sliding along its axis through
    still seawater feels the axial skin friction ½ ρ π D C_f L q̇² alone (no cross-flow drag,
    no added mass along the axis, weight and buoyancy across the joint)."""
    from hydroarm.model.build import build_model
    from test_hydro_dynamics import rod_dict

    spec = rod_dict(L=0.5, D=0.05, skin_friction=0.005)
    spec["links"][0]["joint"] |= {"type": "prismatic", "axis": [1.0, 0.0, 0.0]}
    rod = build_model(spec, "test:sliding-rod")
    sea = hydroarm.Environment.seawater()
    assert sea.density == 1026.0
    tau = hydroarm.inverse_dynamics(rod, [0.0], [0.5], [0.0], env=sea, friction=False)
    expected = 0.5 * 1026.0 * math.pi * 0.05 * 0.005 * 0.5 * 0.5**2
    assert f"{expected:.6g}" == "0.0503637"  # the number the page gives
    assert tau[0] == pytest.approx(expected, rel=1e-12)
    parts = hydroarm.hydro_breakdown(rod, [0.0], [0.5], [0.0], env=sea)
    assert parts.drag[0] == pytest.approx(expected, rel=1e-12)
    # without the coefficient the joint pushes nothing
    spec["links"][0]["hydro"]["segments"][0]["skin_friction"] = 0.0
    plain = build_model(spec, "test:sliding-rod-smooth")
    assert abs(hydroarm.inverse_dynamics(plain, [0.0], [0.5], [0.0], env=sea)[0]) < 1e-12


def test_conventions_doc_free_joint_example():
    """docs/conventions.md, "Joint models": a quarter turn about z at 1 m/s along the body's x
    ends on the quarter circle of radius 2/π."""
    from hydroarm.joints import FREE, integrate

    q = integrate(FREE, [0, 0, 0, 1, 0, 0, 0], [0, 0, math.pi / 2, 1, 0, 0])
    r = math.sqrt(0.5)
    np.testing.assert_allclose(q, [2 / math.pi, 2 / math.pi, 0, r, 0, 0, r], rtol=0, atol=1e-15)
    assert [f"{x:.5f}" for x in q] == [
        "0.63662", "0.63662", "0.00000", "0.70711", "0.00000", "0.00000", "0.70711",
    ]  # fmt: skip
