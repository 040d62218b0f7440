"""The one-buffer per-call entry points (plant/packed.py) against the public functions."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from hydroarm.base_motion import ConstantAcceleration
from hydroarm.errors import InputError
from hydroarm.hydro.fluid_arrays import pack_fluid, remax
from hydroarm.plant.api import base_array, fluid_arrays
from hydroarm.plant.packed import (
    aba_packed,
    pack_model,
    packed_fluid,
    packed_workspace,
    rnea_packed,
    unpack,
)

ENVS = {
    "vacuum": None,
    "seawater+current": hydroarm.Environment.seawater(current=(0.3, 0.1, 0.0)),
    "freshwater, no Munk": hydroarm.Environment.freshwater(munk_moment=False),
    "free surface": hydroarm.Environment.seawater(surface_z=0.3, current=(0.2, 0.0, 0.0)),
}


@pytest.mark.parametrize("name", list(ENVS))
@pytest.mark.parametrize("friction", [True, False])
def test_packed_equals_public_functions(name, friction):
    env = ENVS[name]
    arm = hydroarm.load_model("seed")
    MB = pack_model(arm, env, friction=friction)
    WS = packed_workspace(MB)
    rng = np.random.default_rng(7)
    base = ConstantAcceleration(linear_acceleration=(0.2, -0.1, 0.05), linear_velocity=(0.3, 0, 0))
    for k in range(5):
        q, qd, tau = rng.uniform(-1.5, 1.5, (3, arm.dof))
        t = 0.1 * k
        b = base_array(base, t, 1, env)[0]
        qdd = np.empty(arm.dof)
        aba_packed(MB, WS, q, qd, tau, b, qdd)
        want = hydroarm.forward_dynamics(
            arm, q, qd, tau, env=env, base=base, t=t, friction=friction
        )
        np.testing.assert_allclose(qdd, want, rtol=1e-12, atol=1e-12)
        tau2 = np.empty(arm.dof)
        rnea_packed(MB, WS, q, qd, qdd, b, tau2)
        want_tau = hydroarm.inverse_dynamics(
            arm, q, qd, qdd, env=env, base=base, t=t, friction=friction
        )
        np.testing.assert_allclose(tau2, want_tau, rtol=1e-12, atol=1e-9)
        np.testing.assert_allclose(tau2, tau, rtol=1e-9, atol=1e-9)


def test_buffer_layout_round_trips_and_records_reynolds():
    arm = hydroarm.load_model("seed")
    env = ENVS["seawater+current"]
    MB = pack_model(arm, env)
    AB, FB, friction = unpack(MB)
    assert friction
    np.testing.assert_array_equal(AB, fluid_arrays(arm, env)[0])
    np.testing.assert_array_equal(FB, pack_fluid(arm, env))
    np.testing.assert_array_equal(packed_fluid(MB), FB)
    assert np.all(remax(FB) == 0.0)
    q = np.zeros(arm.dof)
    qd = np.full(arm.dof, 2.0)
    b = base_array(hydroarm.FixedBase(), 0.0, 1, env)[0]
    aba_packed(MB, packed_workspace(MB), q, qd, np.zeros(arm.dof), b, np.empty(arm.dof))
    met = remax(packed_fluid(MB))
    assert met.shape == (arm.packed.seg_link.shape[0],)
    assert np.all(met[:3] > 1e3)  # every segment met the flow (links swing at 2 rad/s)


def test_workspace_rejects_what_is_not_a_packed_buffer():
    with pytest.raises(InputError, match="pack_model"):
        packed_workspace(np.zeros(20))
