"""The plant's composition (plant/compiled.py): the caller's external wrenches and the fluid
stage's add up in d.fext, so a link wrench changes τ as it does in vacuum (RNEA is linear in
f_ext and the fluid's wrench does not depend on it), in uniform flow and with a free surface;
and the details come from the same one pass as τ."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from hydroarm.dynamics.arrays import link_motion_subspace
from hydroarm.plant.api import base_array, fluid_arrays
from hydroarm.plant.compiled import rnea_batch, rnea_details_batch, wet_added_mass_batch

SEED = hydroarm.load_model("seed")
SEA = hydroarm.Environment.seawater()
ENVS = {
    "current": SEA.with_(current=(0.3, -0.1, 0.05)),
    "free surface": SEA.with_(surface_z=0.3, current=(0.2, 0.0, 0.0)),
}


@pytest.mark.parametrize("name", list(ENVS))
def test_external_wrench_adds_to_the_fluids(name):
    env = ENVS[name]
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.uniform(-1.5, 1.5, (3, SEED.dof))
    F = rng.uniform(-2.0, 2.0, (SEED.dof, 6))
    wet = hydroarm.inverse_dynamics(SEED, q, qd, qdd, env, fext=F)
    wet0 = hydroarm.inverse_dynamics(SEED, q, qd, qdd, env)
    dry = hydroarm.inverse_dynamics(SEED, q, qd, qdd, fext=F)
    dry0 = hydroarm.inverse_dynamics(SEED, q, qd, qdd)
    assert np.abs(dry - dry0).max() > 0.1  # the wrench matters
    np.testing.assert_allclose(wet - wet0, dry - dry0, rtol=0, atol=1e-12 * np.abs(wet).max())


@pytest.mark.parametrize("name", list(ENVS))
def test_details_are_the_pass_of_tau(name):
    env = ENVS[name]
    AB, hyd = fluid_arrays(SEED, env)
    N, n = 4, SEED.dof
    Q, QD, QDD = np.random.default_rng(5).uniform(-1.5, 1.5, (3, N, n))
    B = base_array(hydroarm.FixedBase(), 0.0, N, env)
    FX = np.zeros((N, n, 6))
    tau = np.empty((N, n))
    rnea_batch(AB, hyd, Q, QD, QDD, B, FX, False, True, tau)
    out = [np.empty((N, n)), np.empty((N, n, 6)), np.empty((N, n, 3, 3)), np.empty((N, n, 3))]
    V, A = np.empty((N, n, 6)), np.empty((N, n, 6))
    rnea_details_batch(AB, hyd, Q, QD, QDD, B, FX, False, True, *out, V, A)
    np.testing.assert_array_equal(out[0], tau)
    # on a fixed base the root link's twist is S_0 q̇_0 and its acceleration S_0 q̈_0 + 0
    P = SEED.packed
    S0 = link_motion_subspace(int(P.joint_type[0]), P.B[0])
    np.testing.assert_allclose(V[:, 0], QD[:, :1] * S0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(A[:, 0], QDD[:, :1] * S0, rtol=0, atol=1e-15)


def test_wet_added_mass_only_where_it_varies():
    N, n = 3, SEED.dof
    Q = np.random.default_rng(1).uniform(-1.5, 1.5, (N, n))
    for name, env in ENVS.items():
        AB, hyd = fluid_arrays(SEED, env)
        DM = np.full((N, n, 6, 6), np.nan)
        wet_added_mass_batch(AB, hyd, Q, base_array(hydroarm.FixedBase(), 0.0, N, env), DM)
        if name == "current":
            assert np.all(DM == 0.0)  # constant: in the arm's inertias instead
        else:
            assert np.isfinite(DM).all() and np.abs(DM).max() > 0.0
            np.testing.assert_allclose(DM, np.swapaxes(DM, -1, -2), atol=1e-14)
