"""The numbers quoted in docs/ are the numbers the code gives."""

from __future__ import annotations

import numpy as np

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
