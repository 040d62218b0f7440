"""The arm for the compiled kernels: a model tuple and a workspace tuple of named float64 views
(Pinocchio's Model/Data split). This module is the only place with offsets into their buffers.

:class:`ArmModel` — what does not change during a run; n links, link i's frame, SI units:

    field       shape            meaning
    parent      (n,)             λ(i), float-coded int; −1 = the mounting frame (a chain: i − 1)
    jtype       (n,)             0 revolute, 1 prismatic (float-coded)
    RA, pA      (n,3,3), (n,3)   ^{λ(i)}T_i(q) = (RA, pA) · J(q) · (RB, pB), J a rotation about
    RB, pB      (n,3,3), (n,3)   z (rad) or a translation along z (m); p in m; model.base is
                                 folded into every root's A (the kernels work in the mounting
                                 frame)
    S           (n,6)            motion subspace, link coords, [ω; v]
    I           (n,6,6)          spatial inertia about the link origin, link axes, [ω; v]
                                 (kg, kg·m, kg·m²): the rigid body's, plus a constant added mass
                                 when packed with ``I_extra``
    mass, com   (n,), (n,3)      the rigid body's own mass (kg) and CoM (m, link coords): the
                                 weight acts on these only
    armature    (n,)             reflected motor inertia (kg·m², or kg for a prismatic joint)
    viscous,    (n,)             joint friction b q̇ + F_c tanh(q̇/ε): b (N·m·s/rad), F_c (N·m),
    coulomb,                     ε (rad/s) (N·s/m, N, m/s for a prismatic joint)
    epsilon

:class:`ArmData` — the workspace, one per thread; every field its own buffer; link
coordinates, about the link origin, [ω; v]; "pass" is kinematics_nb.kinematics_pass:

    field       shape            written by       meaning
    R, p        (n,3,3), (n,3)   pass, crba_core  ^{λ(i)}T_i(q): R child → parent axes, p the
                                                  child origin in parent coords (m)
    v           (n,6)            pass             link twist (rad/s, m/s)
    a           (n,6)            pass (accel),    link spatial acceleration (rad/s², m/s²)
                                 aba_passes
    c           (n,6)            pass             v_i ×m S_i q̇_i (velocity-product acceleration)
    g           (n,3)            pass             gravity (m/s²)
    f           (n,6)            rnea_forces      wrench λ(i) exerts on i through joint i (N·m, N)
    fext        (n,6)            caller + fluid   external wrench ON link i, the user's + the
                                 stage            fluid's (N·m, N)
    Iadd        (n,6,6)          fluid stage      inertia added to I (the wetted added mass)
    IC          (n,6,6)          crba_core        composite inertia of the subtree at i
    IA, pA      (n,6,6), (n,6)   aba_passes       articulated inertia and bias force
    U, D, u     (n,6), (n,),     aba_passes       U = IA S, D = Sᵀ U + armature,
                (n,)                              u = τ − Sᵀ pA − friction
    x6, y6      (6,)             the kernels      scratch vectors
    X66, Y66,   (6,6)            the kernels      scratch matrices
    Z66

The one-buffer entry points take AB and WS and build both tuples once, inside a ``kernel``
(there the views cost nothing; through a ``jit`` function each view is a reference-count pair,
≈ 1.5 µs for the two tuples): see dynamics/rnea.py, ``rnea_rigid`` and ``rnea_buffers``.

The model buffer AB is ``[n | parent | jtype | RA | pA | RB | pB | S | I | mass | com | armature |
viscous | coulomb | epsilon]``, each block C-ordered; :func:`pack_arm` builds it (read-only),
:func:`arm_model` views it. The workspace buffer WS (:func:`arm_data_size` floats) is carved by
:func:`arm_data` in the ArmData field order.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from hydroarm import joints
from hydroarm.errors import InputError
from hydroarm.jit import kernel, views
from hydroarm.model.model import Model
from hydroarm.spatial_nb import carve

#: AB[A_N] = n, the number of links
A_N = 0
#: the blocks of AB after the header, in ArmModel's field order: (field, shape per link);
#: arm_model (compiled) carves the same (tests/test_dynamics_arrays.py checks it)
ARM_BLOCKS = (
    ("parent", ()),
    ("jtype", ()),
    ("RA", (3, 3)),
    ("pA", (3,)),
    ("RB", (3, 3)),
    ("pB", (3,)),
    ("S", (6,)),
    ("I", (6, 6)),
    ("mass", ()),
    ("com", (3,)),
    ("armature", ()),
    ("viscous", ()),
    ("coulomb", ()),
    ("epsilon", ()),
)
#: floats per link in AB (after the header)
A_PER_LINK = sum(math.prod(shape) for _, shape in ARM_BLOCKS)
#: floats per link, and shared, in WS
D_PER_LINK = 9 + 3 + 6 + 6 + 6 + 3 + 6 + 6 + 36 + 36 + 36 + 6 + 6 + 1 + 1
D_SHARED = 6 + 6 + 36 + 36 + 36


class ArmModel(NamedTuple):
    """The arm's constant arrays (module docstring: fields, frames, shapes, units)."""

    parent: np.ndarray
    jtype: np.ndarray
    RA: np.ndarray
    pA: np.ndarray  # noqa: N815 (RBDA's name)
    RB: np.ndarray
    pB: np.ndarray  # noqa: N815
    S: np.ndarray
    I: np.ndarray  # noqa: E741 (the spatial inertia's usual name)
    mass: np.ndarray
    com: np.ndarray
    armature: np.ndarray
    viscous: np.ndarray
    coulomb: np.ndarray
    epsilon: np.ndarray


class ArmData(NamedTuple):
    """The kernels' workspace (module docstring: fields, who writes them, frames, shapes)."""

    R: np.ndarray
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    c: np.ndarray
    g: np.ndarray
    f: np.ndarray
    fext: np.ndarray
    Iadd: np.ndarray
    IC: np.ndarray
    IA: np.ndarray
    pA: np.ndarray  # noqa: N815 (RBDA's name)
    U: np.ndarray
    D: np.ndarray
    u: np.ndarray
    x6: np.ndarray
    y6: np.ndarray
    X66: np.ndarray
    Y66: np.ndarray
    Z66: np.ndarray


@kernel
def arm_links(AB):
    """n, the number of links of the model buffer AB."""
    return int(AB[A_N])


@kernel
def arm_model_size(n):
    """Length of the model buffer AB of an n-link arm (float64 elements)."""
    return 1 + A_PER_LINK * n


@views
def arm_model(AB):
    """The ArmModel of views into the flat model buffer AB (see pack_arm). Inlined into its
    caller (hydroarm.jit.views); called in a ``kernel`` its views cost no reference counts.
    The blocks of ARM_BLOCKS, in order."""
    n = int(AB[A_N])
    o = 1
    parent = carve(AB, o, (n,))
    o += n
    jtype = carve(AB, o, (n,))
    o += n
    RA = carve(AB, o, (n, 3, 3))
    o += 9 * n
    pA = carve(AB, o, (n, 3))
    o += 3 * n
    RB = carve(AB, o, (n, 3, 3))
    o += 9 * n
    pB = carve(AB, o, (n, 3))
    o += 3 * n
    S = carve(AB, o, (n, 6))
    o += 6 * n
    I = carve(AB, o, (n, 6, 6))  # noqa: E741
    o += 36 * n
    mass = carve(AB, o, (n,))
    o += n
    com = carve(AB, o, (n, 3))
    o += 3 * n
    armature = carve(AB, o, (n,))
    o += n
    viscous = carve(AB, o, (n,))
    o += n
    coulomb = carve(AB, o, (n,))
    o += n
    epsilon = carve(AB, o, (n,))
    return ArmModel(
        parent, jtype, RA, pA, RB, pB, S, I, mass, com, armature, viscous, coulomb, epsilon
    )


@kernel
def arm_data_size(n):
    """Length of the workspace buffer WS of an n-link arm (float64 elements)."""
    return D_PER_LINK * n + D_SHARED


@views
def arm_data(WS, n):
    """The ArmData of views into the flat workspace WS (at least arm_data_size(n) floats).
    Inlined into its caller, like arm_model."""
    o = 0
    R = carve(WS, o, (n, 3, 3))
    o += 9 * n
    p = carve(WS, o, (n, 3))
    o += 3 * n
    v = carve(WS, o, (n, 6))
    o += 6 * n
    a = carve(WS, o, (n, 6))
    o += 6 * n
    c = carve(WS, o, (n, 6))
    o += 6 * n
    g = carve(WS, o, (n, 3))
    o += 3 * n
    f = carve(WS, o, (n, 6))
    o += 6 * n
    fext = carve(WS, o, (n, 6))
    o += 6 * n
    Iadd = carve(WS, o, (n, 6, 6))
    o += 36 * n
    IC = carve(WS, o, (n, 6, 6))
    o += 36 * n
    IA = carve(WS, o, (n, 6, 6))
    o += 36 * n
    pA = carve(WS, o, (n, 6))
    o += 6 * n
    U = carve(WS, o, (n, 6))
    o += 6 * n
    D = carve(WS, o, (n,))
    o += n
    u = carve(WS, o, (n,))
    o += n
    x6 = carve(WS, o, (6,))
    o += 6
    y6 = carve(WS, o, (6,))
    o += 6
    X66 = carve(WS, o, (6, 6))
    o += 36
    Y66 = carve(WS, o, (6, 6))
    o += 36
    Z66 = carve(WS, o, (6, 6))
    return ArmData(R, p, v, a, c, g, f, fext, Iadd, IC, IA, pA, U, D, u, x6, y6, X66, Y66, Z66)


def link_motion_subspace(joint_type: int, B: np.ndarray) -> np.ndarray:
    """S (6,) of a 1-DOF joint in its link's coordinates: the joint's own S (hydroarm.joints,
    [ω; v] in the joint frame J) carried into the link frame L, which B = ^J T_L places:
    a = R_Bᵀ s_ω, and the linear part at L's origin R_Bᵀ s_v + c × a with c = −R_Bᵀ p_B the
    joint frame's origin in L."""
    R, p = B[:3, :3], B[:3, 3]
    s = joints.motion_subspace(joint_type)[:, 0]
    a = R.T @ s[:3]
    return np.concatenate([a, R.T @ s[3:] + np.cross(-R.T @ p, a)])


def arm_model_numpy(AB: np.ndarray) -> ArmModel:
    """arm_model in Python: NumPy views of AB's blocks (ARM_BLOCKS), compiling nothing."""
    n = int(AB[A_N])
    o = 1
    blocks = []
    for _, shape in ARM_BLOCKS:
        size = n * math.prod(shape)
        blocks.append(AB[o : o + size].reshape((n, *shape)))
        o += size
    return ArmModel(*blocks)


def _pack_arm(model: Model, I_extra: np.ndarray | None) -> np.ndarray:
    P = model.packed
    n = P.n
    AB = np.zeros(1 + A_PER_LINK * n)
    AB[A_N] = n
    m = arm_model_numpy(AB)
    for i in range(n):
        lam = int(P.parent[i])  # λ(i); −1: the mounting frame
        root = lam < 0
        m.parent[i] = float(lam)
        A = P.T_base @ P.A[i] if root else P.A[i]
        B = P.B[i]
        m.jtype[i] = float(P.joint_type[i])
        m.RA[i] = A[:3, :3]
        m.pA[i] = A[:3, 3]
        m.RB[i] = B[:3, :3]
        m.pB[i] = B[:3, 3]
        m.S[i] = link_motion_subspace(int(P.joint_type[i]), B)
    m.I[:] = P.I_spatial if I_extra is None else P.I_spatial + I_extra
    m.mass[:] = P.mass
    m.com[:] = P.com
    m.armature[:] = P.armature
    m.viscous[:] = P.viscous
    m.coulomb[:] = P.coulomb
    m.epsilon[:] = P.epsilon
    AB.setflags(write=False)
    return AB


def pack_arm(model: Model, I_extra: np.ndarray | None = None) -> np.ndarray:
    """The flat read-only model buffer AB of ``model`` (module docstring); ``I_extra``
    (n, 6, 6) is added to every link's rigid spatial inertia (a constant added mass). Without
    it the buffer is built once per model and kept (``model.derived``)."""
    if I_extra is None:
        return model.derived("dynamics.arm", lambda mdl: _pack_arm(mdl, None))
    I_extra = np.asarray(I_extra, dtype=float)
    if I_extra.shape != (model.dof, 6, 6):
        raise InputError(
            f"pack_arm: I_extra has shape {I_extra.shape} for model {model.name!r}; it needs "
            f"({model.dof}, 6, 6), one 6x6 inertia per link"
        )
    return _pack_arm(model, I_extra)


__all__ = [
    "ARM_BLOCKS",
    "A_N",
    "ArmData",
    "ArmModel",
    "arm_data",
    "arm_data_size",
    "arm_links",
    "arm_model",
    "arm_model_numpy",
    "arm_model_size",
    "link_motion_subspace",
    "pack_arm",
]
