"""The recursions on the Model/Data split (dynamics/arrays.py, kinematics_nb.py, rnea.py,
crba.py, aba.py) against Pinocchio, built here joint by joint from the packed model (so a tree
is as easy as a chain): RNEA, CRBA, ABA with external wrenches and inertia additions, the
workspace's per-link velocities, accelerations and joint wrenches, and parent indices."""

from __future__ import annotations

import numpy as np
import pytest

import hydroarm
from hydroarm.base_row import B_A0, B_G, BASE_LEN
from hydroarm.dynamics.aba import aba_batch_rigid, aba_passes, aba_rigid
from hydroarm.dynamics.arrays import (
    A_N,
    ARM_BLOCKS,
    ArmData,
    ArmModel,
    arm_data,
    arm_data_size,
    arm_model,
    arm_model_numpy,
    arm_model_size,
    pack_arm,
)
from hydroarm.dynamics.crba import crba, crba_batch, crba_core
from hydroarm.dynamics.kinematics_nb import kinematics_pass
from hydroarm.dynamics.rnea import rnea_batch_rigid, rnea_forces, rnea_rigid
from hydroarm.errors import InputError
from hydroarm.jit import jit
from hydroarm.model.random import random_model

pin = pytest.importorskip("pinocchio")

SEED = hydroarm.load_model("seed")
ARMS = [
    SEED,
    random_model(5, 1, convention="dh", prismatic=0.0),
    random_model(6, 2, convention="mdh", prismatic=0.4, armature=True),
    random_model(7, 4, convention="mixed", prismatic=0.3, payload=True),
]
IDS = ["seed", "dh5", "mdh6-prismatic-armature", "mixed7-payload"]
#: a tree on the 7-link arm, numbered depth first (as Pinocchio needs): link 0 carries the
#: branches 1 → {2, 3} and 4 → {5, 6}
TREE = np.array([-1.0, 0.0, 1.0, 1.0, 0.0, 4.0, 4.0])


@jit
def _rnea_ws(AB, WS, q, qd, qdd, base, use_fext, use_iadd, friction, tau):
    """The forward pass and rnea_forces into the caller's workspace WS (Iadd, fext set there)."""
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    kinematics_pass(m, d, q, qd, qdd, base, True)
    rnea_forces(m, d, qd, qdd, use_fext, use_iadd, friction, tau)


@jit
def _crba_ws(AB, WS, q, use_iadd, M):
    m = arm_model(AB)
    crba_core(m, arm_data(WS, m.parent.shape[0]), q, use_iadd, M)


@jit
def _aba_ws(AB, WS, q, qd, tau, base, use_fext, use_iadd, friction, qdd):
    m = arm_model(AB)
    d = arm_data(WS, m.parent.shape[0])
    kinematics_pass(m, d, q, qd, qd, base, False)
    aba_passes(m, d, qd, tau, base, use_fext, use_iadd, friction, qdd)


def _with_parents(AB: np.ndarray, parent: np.ndarray) -> np.ndarray:
    """A copy of the model buffer AB with other parent indices (a tree), read-only."""
    out = AB.copy()
    arm_model(out).parent[:] = parent
    out.setflags(write=False)
    return out


def _pin_model(model, parent, I_extra=None):
    """Pinocchio's model of the packed ``model`` with parents ``parent``: joint i is placed at
    B_λ(i) A_i in its parent joint's frame (the first ones at T_base A_i), moves about/along z,
    and carries link i's body, whose frame sits at B_i in the joint frame. ``I_extra`` (n, 6, 6),
    link coords [ω; v], is added to the bodies' inertias (the angular-first hydroarm layout is
    turned linear-first for Pinocchio)."""
    P = model.packed
    pm = pin.Model()
    for i in range(P.n):
        lam = int(parent[i])
        A = P.T_base @ P.A[i] if lam < 0 else P.B[lam] @ P.A[i]
        joint = pin.JointModelPZ() if P.joint_type[i] else pin.JointModelRZ()
        jid = pm.addJoint(lam + 1, joint, pin.SE3(A[:3, :3], A[:3, 3]), f"j{i}")
        B = pin.SE3(P.B[i][:3, :3], P.B[i][:3, 3])
        body = pin.Inertia(P.mass[i], P.com[i], P.inertia_com[i])
        if I_extra is not None:
            body = pin.Inertia.FromDynamicParameters(
                body.toDynamicParameters() + _dynamic_parameters(I_extra[i])
            )
        pm.appendBodyToJoint(jid, B.act(body), pin.SE3.Identity())
    pm.armature = np.array(P.armature, dtype=float)
    return pm, pm.createData()


def _dynamic_parameters(I6: np.ndarray) -> np.ndarray:
    """Pinocchio's 10 dynamic parameters (m, m c, the inertia about the origin) of a rigid
    spatial inertia [[I_o, m c̃], [m c̃ᵀ, m 1]] (angular first, docs/conventions.md)."""
    mass = I6[3, 3]
    mc = np.array([I6[2, 4], I6[0, 5], I6[1, 3]])
    Io = I6[:3, :3]
    return np.array(
        [mass, *mc, Io[0, 0], Io[0, 1], Io[1, 1], Io[0, 2], Io[1, 2], Io[2, 2]], dtype=float
    )


def _rigid_extra(n: int, seed: int) -> np.ndarray:
    """n random physical 6×6 rigid inertias [[I_o, m c̃], [-m c̃ ... ]] (angular first), so
    Pinocchio can carry them as bodies: stands in for a constant added mass."""
    rng = np.random.default_rng(seed)
    out = np.empty((n, 6, 6))
    for i in range(n):
        mass = rng.uniform(0.1, 2.0)
        c = rng.uniform(-0.2, 0.2, 3)
        Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        Ic = Q @ np.diag(rng.uniform(0.01, 0.1, 3)) @ Q.T
        C = np.array([[0, -c[2], c[1]], [c[2], 0, -c[0]], [-c[1], c[0], 0]])
        out[i] = np.block([[Ic + mass * C @ C.T, mass * C], [mass * C.T, mass * np.eye(3)]])
    return out


def _to_link(P, i, angular, linear):
    """A motion vector given in joint i's frame (Pinocchio's local frame) in link coords."""
    R, p = P.B[i][:3, :3], P.B[i][:3, 3]
    return np.concatenate([R.T @ angular, R.T @ (linear + np.cross(angular, p))])


def _force_to_joint(P, i, f):
    """A wrench in link coords about the link origin, in joint i's frame (linear, angular)."""
    R, p = P.B[i][:3, :3], P.B[i][:3, 3]
    lin = R @ f[3:]
    return lin, R @ f[:3] + np.cross(p, lin)


def _state(n, seed):
    rng = np.random.default_rng(seed)
    return rng.uniform(-2, 2, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n)


def _tol(ref):
    return 1e-9 * max(1.0, float(np.max(np.abs(ref))))


def _base(gravity=(0.0, 0.0, -9.81)):
    base = np.zeros(BASE_LEN)
    base[B_G : B_G + 3] = gravity
    return base


def _workspace(n):
    WS = np.zeros(arm_data_size(n))
    return WS, arm_data(WS, n)


def test_pack_arm_views_the_packed_model():
    model = ARMS[3]
    P = model.packed
    AB = pack_arm(model)
    assert pack_arm(model) is AB and not AB.flags.writeable
    m = arm_model(AB)
    assert isinstance(m, ArmModel) and AB[A_N] == P.n
    np.testing.assert_array_equal(m.parent, np.arange(P.n) - 1.0)
    np.testing.assert_array_equal(m.jtype, P.joint_type)
    np.testing.assert_array_equal(m.I, P.I_spatial)
    np.testing.assert_array_equal(m.RA[0], (P.T_base @ P.A[0])[:3, :3])
    np.testing.assert_array_equal(m.pA[1], P.A[1][:3, 3])
    np.testing.assert_array_equal(m.RB, P.B[:, :3, :3])
    np.testing.assert_array_equal(m.pB, P.B[:, :3, 3])
    for name in ("mass", "com", "armature", "viscous", "coulomb", "epsilon"):
        np.testing.assert_array_equal(getattr(m, name), getattr(P, name), err_msg=name)
    # S: the joint axis (z of the joint frame) in link coords, through the joint origin
    for i in range(P.n):
        a = P.B[i][:3, :3].T @ [0, 0, 1]
        expected = (
            np.r_[0, 0, 0, a]
            if P.joint_type[i]
            else np.r_[a, np.cross(-P.B[i][:3, :3].T @ P.B[i][:3, 3], a)]
        )
        np.testing.assert_allclose(m.S[i], expected, rtol=0, atol=1e-15)
    extra = _rigid_extra(P.n, 1)
    np.testing.assert_array_equal(arm_model(pack_arm(model, I_extra=extra)).I, P.I_spatial + extra)
    with pytest.raises(InputError, match=r"I_extra has shape \(3, 6, 6\).*\(7, 6, 6\)"):
        pack_arm(model, I_extra=np.zeros((3, 6, 6)))


def test_compiled_and_numpy_views_of_the_model_buffer_agree():
    """arm_model (compiled, what the kernels see) and arm_model_numpy (what pack_arm fills)
    carve the same blocks (ARM_BLOCKS) of AB, which they cover exactly."""
    n = 5
    AB = np.arange(arm_model_size(n), dtype=float)
    AB[A_N] = n
    compiled, numpy_ = arm_model(AB), arm_model_numpy(AB)
    assert ArmModel._fields == tuple(name for name, _ in ARM_BLOCKS)
    for name, a, b in zip(ArmModel._fields, compiled, numpy_, strict=True):
        assert a.shape == b.shape, name
        np.testing.assert_array_equal(a, b, err_msg=name)
    assert numpy_.epsilon[-1] == AB[-1] and sum(f.size for f in numpy_) == AB.size - 1


def test_arm_data_fields_are_separate_buffers():
    n = 4
    WS = np.zeros(arm_data_size(n) + 1)
    d = arm_data(WS, n)
    assert isinstance(d, ArmData)
    for k, field in enumerate(d):
        field[...] = k + 1
    for k, (name, field) in enumerate(zip(ArmData._fields, d, strict=True)):
        assert np.all(field == k + 1), name
    assert sum(f.size for f in d) == arm_data_size(n)
    assert WS[-1] == 0.0  # nothing beyond arm_data_size(n)
    assert d.R.shape == (n, 3, 3) and d.Iadd.shape == (n, 6, 6) and d.D.shape == (n,)


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_rigid_entry_points_match_pinocchio(arm):
    n = arm.dof
    AB = pack_arm(arm)
    pm, pd = _pin_model(arm, np.arange(n) - 1.0)
    base = _base()
    fext0 = np.zeros((n, 6))
    for k in range(3):
        q, qd, qdd = _state(n, k)
        tau = np.empty(n)
        rnea_rigid(AB, q, qd, qdd, base, fext0, False, False, tau)
        ref = pin.rnea(pm, pd, q, qd, qdd)
        np.testing.assert_allclose(tau, ref, rtol=0, atol=_tol(ref))
        M = np.empty((n, n))
        crba(AB, q, M)
        M_ref = pin.crba(pm, pd, q)
        M_ref = np.triu(M_ref) + np.triu(M_ref, 1).T
        np.testing.assert_allclose(M, M_ref, rtol=0, atol=_tol(M_ref))
        tau_in = np.random.default_rng(k + 10).uniform(-5, 5, n)
        qdd_out = np.empty(n)
        aba_rigid(AB, q, qd, tau_in, base, fext0, False, False, qdd_out)
        ref = pin.aba(pm, pd, q, qd, tau_in)
        np.testing.assert_allclose(qdd_out, ref, rtol=0, atol=_tol(ref))


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_external_wrenches_match_pinocchio(arm):
    """fext (link coords, about the link origin, ON the link) against Pinocchio's fext (joint
    frames, linear first), in RNEA and ABA; and the batches equal the single calls."""
    n = arm.dof
    P = arm.packed
    AB = pack_arm(arm)
    pm, pd = _pin_model(arm, np.arange(n) - 1.0)
    base = _base()
    rng = np.random.default_rng(7)
    fext = rng.uniform(-3, 3, (n, 6))
    pin_f = [pin.Force.Zero()] + [pin.Force(*_force_to_joint(P, i, fext[i])) for i in range(n)]
    q, qd, qdd = _state(n, 3)
    tau = np.empty(n)
    rnea_rigid(AB, q, qd, qdd, base, fext, True, False, tau)
    ref = pin.rnea(pm, pd, q, qd, qdd, pin_f)
    np.testing.assert_allclose(tau, ref, rtol=0, atol=_tol(ref))
    qdd_out = np.empty(n)
    aba_rigid(AB, q, qd, tau, base, fext, True, False, qdd_out)
    ref = pin.aba(pm, pd, q, qd, tau, pin_f)
    np.testing.assert_allclose(qdd_out, ref, rtol=0, atol=_tol(ref))
    np.testing.assert_allclose(qdd_out, qdd, rtol=0, atol=1e-9)
    # batches of states, one per row, with friction on: equal to the single calls
    N = 3
    Q, QD, QDD = (np.array(x) for x in zip(*(_state(n, 30 + k) for k in range(N)), strict=True))
    BASE = np.tile(base, (N, 1))
    FEXT = rng.uniform(-3, 3, (N, n, 6))
    TAU = np.empty((N, n))
    rnea_batch_rigid(AB, Q, QD, QDD, BASE, FEXT, True, True, TAU)
    QDD_out = np.empty((N, n))
    aba_batch_rigid(AB, Q, QD, TAU, BASE, FEXT, True, True, QDD_out)
    MM = np.empty((N, n, n))
    crba_batch(AB, Q, MM)
    for k in range(N):
        t1, a1, M1 = np.empty(n), np.empty(n), np.empty((n, n))
        rnea_rigid(AB, Q[k], QD[k], QDD[k], base, FEXT[k], True, True, t1)
        aba_rigid(AB, Q[k], QD[k], TAU[k], base, FEXT[k], True, True, a1)
        crba(AB, Q[k], M1)
        np.testing.assert_array_equal(TAU[k], t1)
        np.testing.assert_array_equal(QDD_out[k], a1)
        np.testing.assert_array_equal(MM[k], M1)
        np.testing.assert_allclose(a1, QDD[k], rtol=0, atol=1e-9)


@pytest.mark.parametrize("arm", ARMS, ids=IDS)
def test_inertia_addition_equals_packing_it_and_matches_pinocchio(arm):
    """Iadd in the workspace (use_iadd) gives the same τ, M and q̈ as the same inertia packed
    into I (pack_arm I_extra), to the bit; with a rigid-body Iadd, Pinocchio (the added
    inertia as extra mass, but not weighed: gravity off) agrees."""
    n = arm.dof
    extra = _rigid_extra(n, 5)
    AB, AB_extra = pack_arm(arm), pack_arm(arm, I_extra=extra)
    WS, d = _workspace(n)
    d.Iadd[:] = extra
    base = _base()
    q, qd, qdd = _state(n, 4)
    t_add, t_packed = np.empty(n), np.empty(n)
    _rnea_ws(AB, WS, q, qd, qdd, base, False, True, True, t_add)
    rnea_rigid(AB_extra, q, qd, qdd, base, np.zeros((n, 6)), False, True, t_packed)
    np.testing.assert_array_equal(t_add, t_packed)
    M_add, M_packed = np.empty((n, n)), np.empty((n, n))
    _crba_ws(AB, WS, q, True, M_add)
    crba(AB_extra, q, M_packed)
    np.testing.assert_array_equal(M_add, M_packed)
    a_add, a_packed = np.empty(n), np.empty(n)
    _aba_ws(AB, WS, q, qd, t_add, base, False, True, True, a_add)
    aba_rigid(AB_extra, q, qd, t_add, base, np.zeros((n, 6)), False, True, a_packed)
    np.testing.assert_array_equal(a_add, a_packed)
    np.testing.assert_allclose(a_add, qdd, rtol=0, atol=1e-9)
    # the addition is inertia only: against Pinocchio with it as extra bodies, in zero gravity
    pm, pd = _pin_model(arm, np.arange(n) - 1.0, I_extra=extra)
    zero_g = _base((0.0, 0.0, 0.0))
    _rnea_ws(AB, WS, q, qd, qdd, zero_g, False, True, False, t_add)
    pm.gravity.linear[:] = 0.0
    ref = pin.rnea(pm, pd, q, qd, qdd)
    np.testing.assert_allclose(t_add, ref, rtol=0, atol=_tol(ref))
    _crba_ws(AB, WS, q, True, M_add)
    M_ref = pin.crba(pm, pd, q)
    np.testing.assert_allclose(
        M_add, np.triu(M_ref) + np.triu(M_ref, 1).T, rtol=0, atol=_tol(M_ref)
    )
    _aba_ws(AB, WS, q, qd, t_add, zero_g, False, True, False, a_add)
    np.testing.assert_allclose(a_add, qdd, rtol=0, atol=1e-9)


def test_workspace_keeps_every_links_motion_and_wrench():
    """After one RNEA, the workspace holds every link's twist and spatial acceleration
    (Pinocchio's data.v, data.a) and joint wrench (data.f), not only the last link's."""
    n = SEED.dof
    P = SEED.packed
    AB = pack_arm(SEED)
    pm, pd = _pin_model(SEED, np.arange(n) - 1.0)
    WS, d = _workspace(n)
    q, qd, qdd = _state(n, 8)
    tau = np.empty(n)
    _rnea_ws(AB, WS, q, qd, qdd, _base(), False, False, False, tau)
    pin.rnea(pm, pd, q, qd, qdd)
    f_ref = [pd.f[i + 1].copy() for i in range(n)]
    pin.forwardKinematics(pm, pd, q, qd, qdd)
    for i in range(n):
        v_ref = _to_link(P, i, pd.v[i + 1].angular, pd.v[i + 1].linear)
        a_ref = _to_link(P, i, pd.a[i + 1].angular, pd.a[i + 1].linear)
        np.testing.assert_allclose(d.v[i], v_ref, rtol=0, atol=1e-12)
        np.testing.assert_allclose(d.a[i], a_ref, rtol=0, atol=1e-11)
        lin, ang = _force_to_joint(P, i, d.f[i])
        np.testing.assert_allclose(lin, f_ref[i].linear, rtol=0, atol=_tol(f_ref[i].linear))
        np.testing.assert_allclose(ang, f_ref[i].angular, rtol=0, atol=_tol(f_ref[i].angular))
        # the velocity-product term v ×m S q̇, angular part ω × S_ω q̇
        S_w = arm_model(AB).S[i][:3]
        np.testing.assert_allclose(d.c[i][:3], np.cross(d.v[i][:3], S_w) * qd[i], atol=1e-12)
    # ABA's pass 3 leaves the same link accelerations in the workspace
    a_rnea = d.a.copy()
    d.a[:] = np.nan
    qdd_out = np.empty(n)
    _aba_ws(AB, WS, q, qd, tau, _base(), False, False, False, qdd_out)
    np.testing.assert_allclose(d.a, a_rnea, rtol=0, atol=1e-9)
    R0 = np.eye(3)
    for i in range(n):
        R0 = R0 @ d.R[i]
        np.testing.assert_allclose(d.g[i], R0.T @ [0, 0, -9.81], rtol=0, atol=1e-12)


def test_base_acceleration_is_the_root_input():
    """Weight is an explicit wrench on the rigid mass: a base accelerating upwards at 9.81 m/s²
    in zero gravity gives the torques of gravity on a still base (RNEA and ABA)."""
    for arm in ARMS[:2]:
        n = arm.dof
        AB = pack_arm(arm)
        lifted = _base((0.0, 0.0, 0.0))
        lifted[B_A0 + 5] = 9.81
        q, qd, qdd = _state(n, 9)
        t1, t2 = np.empty(n), np.empty(n)
        fz = np.zeros((n, 6))
        rnea_rigid(AB, q, qd, qdd, _base(), fz, False, True, t1)
        rnea_rigid(AB, q, qd, qdd, lifted, fz, False, True, t2)
        np.testing.assert_allclose(t2, t1, rtol=0, atol=1e-12)
        a = np.empty(n)
        aba_rigid(AB, q, qd, t1, lifted, fz, False, True, a)
        np.testing.assert_allclose(a, qdd, rtol=0, atol=1e-9)


def test_parent_indices_are_honoured():
    """A branched tree (TREE) made from the 7-link arm's buffer: RNEA, CRBA (zero coupling
    between links on different branches), ABA with fext and Iadd, against Pinocchio's tree."""
    arm = ARMS[3]
    n = arm.dof
    P = arm.packed
    AB = _with_parents(pack_arm(arm), TREE)
    pm, pd = _pin_model(arm, TREE)
    base = _base()
    rng = np.random.default_rng(11)
    fext = rng.uniform(-2, 2, (n, 6))
    pin_f = [pin.Force.Zero()] + [pin.Force(*_force_to_joint(P, i, fext[i])) for i in range(n)]
    q, qd, qdd = _state(n, 12)
    tau = np.empty(n)
    rnea_rigid(AB, q, qd, qdd, base, fext, True, False, tau)
    ref = pin.rnea(pm, pd, q, qd, qdd, pin_f)
    np.testing.assert_allclose(tau, ref, rtol=0, atol=_tol(ref))
    M = np.empty((n, n))
    crba(AB, q, M)
    M_ref = pin.crba(pm, pd, q)
    M_ref = np.triu(M_ref) + np.triu(M_ref, 1).T
    np.testing.assert_allclose(M, M_ref, rtol=0, atol=_tol(M_ref))
    assert M[2, 3] == 0.0 and M[1, 4] == 0.0 and M[3, 5] == 0.0 and M[5, 6] == 0.0
    assert min(abs(M[3, 1]), abs(M[6, 4]), abs(M[5, 0])) > 1e-6  # on one path: coupled
    qdd_out = np.empty(n)
    aba_rigid(AB, q, qd, tau, base, fext, True, False, qdd_out)
    np.testing.assert_allclose(qdd_out, qdd, rtol=0, atol=1e-9)
    ref = pin.aba(pm, pd, q, qd, tau, pin_f)
    np.testing.assert_allclose(qdd_out, ref, rtol=0, atol=_tol(ref))
    # with an inertia addition: the tree's workspace path equals the packed inertia
    extra = _rigid_extra(n, 13)
    AB_extra = _with_parents(pack_arm(arm, I_extra=extra), TREE)
    WS, d = _workspace(n)
    d.Iadd[:] = extra
    d.fext[:] = fext
    t_add, t_packed = np.empty(n), np.empty(n)
    _rnea_ws(AB, WS, q, qd, qdd, base, True, True, True, t_add)
    rnea_rigid(AB_extra, q, qd, qdd, base, fext, True, True, t_packed)
    np.testing.assert_array_equal(t_add, t_packed)
    a_add = np.empty(n)
    _aba_ws(AB, WS, q, qd, t_add, base, True, True, True, a_add)
    np.testing.assert_allclose(a_add, qdd, rtol=0, atol=1e-9)


def _rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * 4096


@pytest.mark.skipif(not __import__("os").path.exists("/proc/self/statm"), reason="needs /proc")
def test_entry_points_free_their_workspace():
    """The views of the one-buffer entry points are built without reference counts (in a
    kernel): the workspace each call allocates must still be freed (a leak would keep
    2000 × 40 kB here)."""
    arm = random_model(30, seed=30, convention="dh", prismatic=0.0)
    AB = pack_arm(arm)
    q, qd, qdd = _state(30, 0)
    tau, M, base, fext = np.empty(30), np.empty((30, 30)), _base(), np.zeros((30, 6))
    rnea_rigid(AB, q, qd, qdd, base, fext, False, False, tau)
    aba_rigid(AB, q, qd, tau, base, fext, False, False, qdd)
    crba(AB, q, M)
    before = _rss_bytes()
    for _ in range(2000):
        rnea_rigid(AB, q, qd, qdd, base, fext, False, False, tau)
        aba_rigid(AB, q, qd, tau, base, fext, False, False, qdd)
        crba(AB, q, M)
    assert _rss_bytes() - before < 20e6


def test_docs_worked_example():
    """docs/dynamics.md, "The kernels": the rigid entry points on the seed arm."""
    AB = pack_arm(SEED)
    base = _base()
    q, qd, qdd = np.array([0.3, -0.7, 0.5]), np.array([0.5, -0.4, 0.8]), np.array([0.2, 0.1, -0.3])
    tau, M, a, fext = np.empty(3), np.empty((3, 3)), np.empty(3), np.zeros((3, 6))
    rnea_rigid(AB, q, qd, qdd, base, fext, False, True, tau)
    np.testing.assert_allclose(tau, [0.131257, 9.418316, 2.828685], rtol=0, atol=5e-7)
    crba(AB, q, M)
    M_doc = [[0.426229, 0, 0], [0, 0.587736, 0.168896], [0, 0.168896, 0.070607]]
    np.testing.assert_allclose(M, M_doc, rtol=0, atol=5e-7)
    aba_rigid(AB, q, qd, np.array([1.0, 5.0, 2.0]), base, fext, False, True, a)
    np.testing.assert_allclose(a, [2.238206, -13.159125, 19.680084], rtol=0, atol=5e-6)
