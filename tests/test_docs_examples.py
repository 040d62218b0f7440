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
