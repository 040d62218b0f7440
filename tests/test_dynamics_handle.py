"""The prepared dynamics handle hydroarm.Dynamics (plant/handle.py): bit for bit the numbers
the kernels give when called as the module functions called them before the handle existed,
Pinocchio's in vacuum, bad input named, batches, the cache of the module functions."""

from __future__ import annotations

import inspect
import warnings

import numpy as np
import pytest

import hydroarm
from hydroarm import ConstantAcceleration, Dynamics, Environment, FixedBase
from hydroarm.base_motion import as_base_motion
from hydroarm.dynamics.arrays import pack_arm
from hydroarm.dynamics.crba import crba, crba_batch
from hydroarm.errors import InputError, NumericalError
from hydroarm.hydro.drag_coefficient import ReynoldsRangeWarning
from hydroarm.hydro.packing import field_mode
from hydroarm.plant import handle
from hydroarm.plant.api import _wet_added_mass, base_array, fluid_arrays
from hydroarm.plant.compiled import aba_batch, rnea_batch
from hydroarm.spatial import rot_axis, transform

SEED = hydroarm.load_model("seed")
SEA = Environment.seawater()
ENVS = {
    "vacuum": None,
    "still water": SEA,
    "current": SEA.with_(current=(0.3, -0.1, 0.05)),
    "waves": SEA.with_(surface_z=0.6, waves=({"height": 0.1, "period": 2.0},)),
    "free surface": SEA.with_(surface_z=0.3, current=(0.2, 0.0, 0.0)),
    "ramped current": SEA.with_(current=(0.3, 0, 0), current_schedule=((0, 1, 2), (0, 1, 0.5))),
}
TILTED = transform(rot_axis([1.0, 0.0, 0.0], 0.3), [0.1, -0.2, 0.4])
BASES = {
    "fixed": None,
    "tilted": TILTED,
    "accelerating": ConstantAcceleration(
        linear_acceleration=(0.2, -0.1, 0.05), linear_velocity=(0.3, 0.0, 0.0), start=TILTED
    ),
}


def _states(n, N, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-1.5, 1.5, (3, N, n))


def _before(model, env, base, Q, QD, X, t, friction, kernel):
    """τ (kernel rnea_batch) or q̈ (aba_batch) for a batch, the way the module functions
    called the kernels before the handle: packed arrays, base rows and a fresh REMAX each
    call."""
    env = hydroarm.plant.api.as_environment(env)
    AB, hyd = fluid_arrays(model, env)
    B = base_array(as_base_motion(base), t, Q.shape[0], env)
    out = np.empty(Q.shape)
    F = np.zeros(Q.shape + (6,))
    kernel(AB, hyd, Q, QD, X, B, F, False, friction, out)
    return out


def _mass_before(model, env, base, Q, t):
    env = hydroarm.plant.api.as_environment(env)
    AB, hyd = fluid_arrays(model, env)
    N, n = Q.shape
    M = np.empty((N, n, n))
    if not field_mode(env):
        crba_batch(AB, Q, M)
        return M
    DM = _wet_added_mass(model, env, AB, hyd, Q, base, t)
    for k in range(N):
        crba(pack_arm(model, I_extra=DM[k]), Q[k], M[k])
    return M


@pytest.mark.parametrize("base", list(BASES))
@pytest.mark.parametrize("env", list(ENVS))
def test_bit_for_bit_the_numbers_of_before(env, base):
    env, base = ENVS[env], BASES[base]
    dyn = Dynamics(SEED, env, base)
    Q, QD, QDD = _states(SEED.dof, 6, 1)
    for friction in (True, False):
        for k in range(Q.shape[0]):
            t = 0.37 * k
            q, qd, qdd = Q[k], QD[k], QDD[k]
            tau_ref = _before(SEED, env, base, Q[k : k + 1], QD[k : k + 1], QDD[k : k + 1], t,
                              friction, rnea_batch)[0]  # fmt: skip
            tau = dyn.inverse(q, qd, qdd, t, friction=friction)
            np.testing.assert_array_equal(tau, tau_ref)
            np.testing.assert_array_equal(
                hydroarm.inverse_dynamics(SEED, q, qd, qdd, env, base, t, friction=friction),
                tau_ref,
            )
            qdd_ref = _before(SEED, env, base, Q[k : k + 1], QD[k : k + 1], tau_ref[None], t,
                              friction, aba_batch)[0]  # fmt: skip
            np.testing.assert_array_equal(dyn.forward(q, qd, tau, t, friction=friction), qdd_ref)
            np.testing.assert_array_equal(
                hydroarm.forward_dynamics(SEED, q, qd, tau, env, base, t, friction=friction),
                qdd_ref,
            )
            np.testing.assert_array_equal(
                dyn.mass_matrix(q, t), _mass_before(SEED, env, base, Q[k : k + 1], t)[0]
            )
    # a batch, with a time per sample
    ts = 0.37 * np.arange(Q.shape[0])
    tau_ref = _before(SEED, env, base, Q, QD, QDD, ts, True, rnea_batch)
    np.testing.assert_array_equal(dyn.inverse(Q, QD, QDD, ts), tau_ref)
    np.testing.assert_array_equal(
        dyn.forward(Q, QD, tau_ref, ts),
        _before(SEED, env, base, Q, QD, tau_ref, ts, True, aba_batch),
    )
    np.testing.assert_array_equal(dyn.mass_matrix(Q), _mass_before(SEED, env, base, Q, 0.0))


@pytest.mark.parametrize("env", list(ENVS))
def test_gravity_and_coriolis_as_the_module_functions(env):
    env = ENVS[env]
    dyn = Dynamics(SEED, env, TILTED)
    Q, QD, _ = _states(SEED.dof, 3, 2)
    for q, qd in zip(Q, QD, strict=True):
        G = dyn.gravity(q)
        z = np.zeros(SEED.dof)
        still = hydroarm.plant.api.static_environment(env)
        ref = _before(SEED, still, TILTED, q[None], z[None], z[None], 0.0, False, rnea_batch)[0]
        np.testing.assert_array_equal(G, ref)
        np.testing.assert_array_equal(hydroarm.gravity_torque(SEED, q, env, TILTED), ref)
        np.testing.assert_array_equal(
            dyn.coriolis(q, qd), hydroarm.coriolis_matrix(SEED, q, qd, env, TILTED)
        )
    assert dyn.gravity(Q).shape == (3, SEED.dof)


def test_vacuum_equals_pinocchio(tmp_path):
    pin = pytest.importorskip("pinocchio")
    path = tmp_path / "seed.urdf"
    hydroarm.export_urdf(SEED, path)
    pm = pin.buildModelFromUrdf(str(path))
    pd = pm.createData()
    dyn = Dynamics("seed")  # a built-in name
    Q, QD, QDD = _states(SEED.dof, 5, 3)
    for q, qd, qdd in zip(Q, QD, QDD, strict=True):
        tau_ref = pin.rnea(pm, pd, q, qd, qdd)
        tol = 1e-9 * max(1.0, np.abs(tau_ref).max())
        np.testing.assert_allclose(dyn.inverse(q, qd, qdd, friction=False), tau_ref, atol=tol)
        a_ref = pin.aba(pm, pd, q, qd, tau_ref)
        np.testing.assert_allclose(dyn.forward(q, qd, tau_ref, friction=False), qdd, atol=1e-9)
        np.testing.assert_allclose(a_ref, qdd, atol=1e-9)
        M_ref = pin.crba(pm, pd, q)
        M_ref = np.triu(M_ref) + np.triu(M_ref, 1).T + np.diag(SEED.packed.armature)
        np.testing.assert_allclose(dyn.mass_matrix(q), M_ref, atol=1e-9)
        G_ref = pin.computeGeneralizedGravity(pm, pd, q)
        np.testing.assert_allclose(dyn.gravity(q), G_ref, atol=1e-9)


def test_one_state_takes_the_compiled_fast_path(monkeypatch):
    """Plain float arrays of one state never reach the general path's validation; every other
    kind of input does, with the same numbers."""
    dyn = Dynamics(SEED, SEA)
    q, qd, qdd = _states(SEED.dof, 1, 4)[:, 0]
    tau = dyn.inverse(q, qd, qdd)
    qdd_back = dyn.forward(q, qd, tau)
    M = dyn.mass_matrix(q)
    calls = []

    def spy(model, names_values):
        calls.append([name for name, _ in names_values])
        return as_states(model, names_values)

    as_states = handle.as_states
    monkeypatch.setattr(handle, "as_states", spy)
    np.testing.assert_array_equal(dyn.inverse(q, qd, qdd), tau)
    np.testing.assert_array_equal(dyn.forward(q, qd, tau), qdd_back)
    np.testing.assert_array_equal(dyn.mass_matrix(q), M)
    np.testing.assert_array_equal(dyn.inverse(q, qd, qdd, np.float64(0.0)), tau)  # a NumPy time
    assert calls == []
    ro = q.copy()
    ro.setflags(write=False)
    others = [
        (list(q), qd, qdd),  # a list
        (ro, qd, qdd),  # read-only
        (q.astype(np.float32).astype(np.float64)[::1], qd, qdd),  # a plain copy: fast
        (np.repeat(q, 2)[::2], qd, qdd),  # strided
    ]
    for args in others:
        np.testing.assert_array_equal(dyn.inverse(*args), dyn.inverse(*map(np.array, args)))
    assert len(calls) == 3  # all but the plain copy
    np.testing.assert_array_equal(dyn.inverse(q, qd, qdd, 0), tau)  # an integer time
    assert len(calls) == 4


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (
            lambda d, z: d.inverse(z[:2], z, z),
            r"q must have shape \(3,\) or \(N, 3\).*got shape \(2,\)",
        ),
        (
            lambda d, z: d.inverse(z, z, np.array([0.0, np.nan, 0.0])),
            r"qdd\[1\] is nan \(joint 2\)",
        ),
        (lambda d, z: d.forward(z, np.array([0.0, 0.0, np.inf]), z), r"qd\[2\] is inf \(joint 3\)"),
        (lambda d, z: d.forward(z, z, [z, z]), r"tau has shape \(2, 3\) but q has shape \(3,\)"),
        (lambda d, z: d.inverse(z, z, z, float("nan")), "t must be finite"),
        (lambda d, z: d.mass_matrix(np.array([np.nan, 0, 0])), r"q\[0\] is nan"),
        (lambda d, z: d.gravity(np.zeros((2, 4))), r"q must have shape"),
        (lambda d, z: d.inverse(z, z, z, fext=np.zeros((3, 5))), r"fext must have shape \(3, 6\)"),
    ],
)
def test_bad_input_is_named(call, needle):
    with pytest.raises(InputError, match=needle):
        call(Dynamics(SEED, SEA), np.zeros(SEED.dof))


@pytest.mark.filterwarnings("ignore:overflow:RuntimeWarning")
def test_a_non_finite_result_is_a_numerical_error():
    dyn = Dynamics(SEED)
    z = np.zeros(SEED.dof)
    with pytest.raises(NumericalError, match="non-finite result"):
        dyn.inverse(z, z, np.full(SEED.dof, 1e308))
    with pytest.raises(NumericalError, match="non-finite result at sample 1"):
        dyn.forward(np.zeros((2, 3)), np.zeros((2, 3)), [z, [1e308, -1e308, 1e308]])


def test_batch_shapes():
    dyn = Dynamics(SEED, SEA)
    Q, QD, QDD = _states(SEED.dof, 4, 5)
    assert dyn.inverse(Q, QD, QDD).shape == (4, 3)
    assert dyn.forward(Q, QD, QDD).shape == (4, 3)
    assert dyn.mass_matrix(Q).shape == (4, 3, 3)
    assert dyn.gravity(Q).shape == (4, 3)
    assert dyn.coriolis(Q, QD).shape == (4, 3, 3)
    # a batch equals its states one at a time (fast path) to the bit
    tau = dyn.inverse(Q, QD, QDD)
    for k in range(4):
        np.testing.assert_array_equal(dyn.inverse(Q[k].copy(), QD[k].copy(), QDD[k].copy()), tau[k])
    # external wrenches take the general path; (n, 6) is broadcast over the batch
    f = np.zeros((3, 6))
    f[2, 5] = 4.0
    np.testing.assert_array_equal(
        dyn.inverse(Q, QD, QDD, fext=f)[1], dyn.inverse(Q[1], QD[1], QDD[1], fext=f)
    )
    assert not np.array_equal(dyn.inverse(Q, QD, QDD, fext=f), tau)


def _where(rec) -> set:
    assert rec and all(issubclass(w.category, ReynoldsRangeWarning) for w in rec)
    return {(w.filename, w.lineno) for w in rec}


def test_reynolds_warnings_point_at_the_callers_line():
    dyn = Dynamics(SEED, SEA)
    q, fast = np.zeros(3), np.full(3, 40.0)  # metres per second at the tip: beyond White's range
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        line = inspect.currentframe().f_lineno + 1
        dyn.inverse(q, fast, q)
    assert _where(rec) == {(__file__, line)}
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        line = inspect.currentframe().f_lineno + 1
        dyn.forward(q, fast, q)
    assert _where(rec) == {(__file__, line)}
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        line = inspect.currentframe().f_lineno + 1
        hydroarm.inverse_dynamics(SEED, q, fast, q, env=SEA)
    assert _where(rec) == {(__file__, line)}
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        line = inspect.currentframe().f_lineno + 1
        hydroarm.forward_dynamics(SEED, q, fast, q, env=SEA)
    assert _where(rec) == {(__file__, line)}
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        line = inspect.currentframe().f_lineno + 1
        hydroarm.inverse_dynamics_details(SEED, q, fast, q, env=SEA)
    assert _where(rec) == {(__file__, line)}  # stacklevel 3 (4 named the caller's caller)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dyn.inverse(q, np.full(3, 0.5), q)  # within the range: none


def test_module_functions_keep_one_handle_per_model_env_and_base():
    arm = hydroarm.load_model("seed")
    d1 = handle.prepared(arm, SEA)
    assert handle.prepared(arm, SEA) is d1
    assert handle.prepared(arm, SEA.with_()) is not d1  # equal but another object: made anew
    assert handle.prepared(arm, "seawater") is handle.prepared(arm, "seawater")
    pose = TILTED.copy()
    d2 = handle.prepared(arm, None, pose)
    assert handle.prepared(arm, None, TILTED.copy()) is d2  # a pose by its values
    pose[0, 3] += 1.0  # changed in place: another handle
    d3 = handle.prepared(arm, None, pose)
    assert d3 is not d2 and d3.base.pose[0, 3] == pose[0, 3]
    base = FixedBase(TILTED)
    assert handle.prepared(arm, SEA, base) is handle.prepared(arm, SEA, base)
    for k in range(2 * handle.CACHE_LEN):
        handle.prepared(arm, SEA.with_(current=(0.01 * k, 0.0, 0.0)))
    assert len(arm.derived("dynamics.handles", dict)) == handle.CACHE_LEN
    # a preset name gives the same numbers as the Environment
    q = np.array([0.3, -0.7, 0.5])
    np.testing.assert_array_equal(
        hydroarm.inverse_dynamics(arm, q, q, q, env="seawater"),
        hydroarm.inverse_dynamics(arm, q, q, q, env=SEA),
    )


def test_the_fast_path_kernels_compile_one_overload_only():
    """Numba's Dispatcher.disable_compile keeps other argument types out of the fast path: a
    float32 array makes the compiled call raise TypeError (instead of compiling another
    overload), and the handle converts it on the general path. Fails if Numba drops or changes
    disable_compile."""
    dyn = Dynamics(SEED, SEA)
    q = np.array([0.3, -0.7, 0.5])
    dyn.inverse(q, q, q), dyn.forward(q, q, q), dyn.mass_matrix(q)  # each sealed at first use
    for kernel in (handle.inverse_one, handle.forward_one):
        assert kernel in handle._SEALED
        assert len(kernel.overloads) == 1
    out = np.empty(3)
    with pytest.raises(TypeError):
        handle.inverse_one(
            dyn._MB, dyn._limits, q.astype(np.float32), q, q, dyn._row, 0.0, True, out
        )
    assert len(handle.inverse_one.overloads) == 1
    np.testing.assert_array_equal(
        dyn.inverse(q.astype(np.float32), q, q),
        dyn.inverse(q.astype(np.float32).astype(float), q, q),
    )
    # a wrong length is bad input for the kernel (nothing computed), named by the general path
    assert (
        handle.inverse_one(dyn._MB, dyn._limits, q[:2].copy(), q, q, dyn._row, 0.0, True, out)
        == handle.BAD_INPUT
    )


def test_one_handle_serves_several_threads():
    """The compiled calls release the GIL and allocate their scratch per call: threads sharing
    a handle get each state's own numbers."""
    from concurrent.futures import ThreadPoolExecutor

    dyn = Dynamics(SEED, ENVS["current"])
    Q, QD, QDD = _states(SEED.dof, 64, 6)
    want = dyn.inverse(Q, QD, QDD)

    def run(k):
        return [dyn.inverse(Q[j], QD[j], QDD[j]) for j in range(k % 2, 64, 2) for _ in range(5)]

    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(run, range(4)))
    for k, got in enumerate(results):
        rows = [want[j] for j in range(k % 2, 64, 2) for _ in range(5)]
        np.testing.assert_array_equal(np.array(got), np.array(rows))


@pytest.mark.parametrize("name", ["current", "waves"])
def test_the_handle_writes_none_of_its_shared_buffers(name):
    """The fluid buffer holds the stage's scratch and REMAX: the handle copies it per call
    (fast path, batches, the wet mass matrix), so its packed buffers stay as packed and
    threads may share a handle."""
    dyn = Dynamics(SEED, ENVS[name])
    MB, FB = dyn._MB.copy(), dyn._FB.copy()
    q, qd = np.array([0.3, -0.7, 0.5]), np.array([2.0, -1.5, 2.5])
    tau = dyn.inverse(q, qd, qd, 0.2)
    dyn.forward(q, qd, tau, 0.2)
    dyn.inverse(np.tile(q, (2, 1)), np.tile(qd, (2, 1)), np.tile(qd, (2, 1)), 0.2)
    dyn.mass_matrix(np.tile(q, (2, 1)), 0.2)
    np.testing.assert_array_equal(dyn._MB, MB)
    np.testing.assert_array_equal(dyn._FB, FB)
    assert np.abs(tau - hydroarm.inverse_dynamics(SEED, q, qd, qd, None)).max() > 1e-3
