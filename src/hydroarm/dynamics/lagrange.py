"""The paper's Lagrange/trace formulation of the rigid-arm dynamics (eq. 6-26), corrected.

Kept as an independent reference for the recursive algorithms (RNEA, CRBA, ABA): it must agree
with them to round-off. It is O(n⁴) and not the fast path. See docs/lagrange.md.

Notation (the paper's, with 1-based joints in the text and 0-based arrays in the code):

- ⁰T_i: pose of link i's frame in the arm's base frame (the frame ``model.packed.T_base`` is
  relative to; T_base is the first factor of every ⁰T_i).
- Joint i: ^{i-1}T_i(q_i) = A_i · J_i(q_i) · B_i (hydroarm.model.model), so
  ∂(^{i-1}T_i)/∂q_i = A_i · Q_i · J_i(q_i) · B_i, with Q_i of eq. (18) for a revolute joint
  (rotation about z) and, for a prismatic joint (translation along z), the Q with a single 1
  in row 3, column 4.
- U_ij = ∂⁰T_i/∂q_j = ⁰T_{j-1} · A_j Q_j J_j(q_j) B_j · ^jT_i for j ≤ i, 0 for j > i (eq. 19
  corrected: the derivative of ⁰T_i, not of ⁰T_n). For standard DH (A_j = I, or a constant
  rotation about z, which commutes with Q_j) this is the paper's A_1 ⋯ A_{j-1} Q_j A_j ⋯ A_i.
  It is evaluated as U_ij = Δ_j · ⁰T_i with Δ_j = F_j Q_j F_j⁻¹ and F_j = ⁰T_{j-1} A_j J_j the
  frame of joint j (J_j commutes with Q_j): the same matrix, one product per (i, j).
- U_ijk = ∂U_ij/∂q_k = Δ_a Δ_b · ⁰T_i with a = min(j, k), b = max(j, k), for j, k ≤ i (eq. 20).
- J_i: pseudo-inertia of link i about its frame's origin, J_i = ∫ r̄ r̄ᵀ dm (eq. 10).
- D_ij = Σ_{p ≥ max(i,j)} tr(U_pj J_p U_piᵀ)  (mass matrix, kg·m² / kg·m / kg)
- D_ijk = Σ_{p ≥ max(i,j,k)} tr(U_pjk J_p U_piᵀ)  (eq. 22 corrected: U_pjk, not U_pj)
- D_i = Σ_{p ≥ i} -m_p ḡ U_pi r̄_p, ḡ = (g_x, g_y, g_z, 0), r̄_p = (c_p, 1) the CoM of link p
- τ_i = Σ_j D_ij q̈_j + Σ_jk D_ijk q̇_j q̇_k + D_i  (eq. 21)

The sums over p ≥ max(…) are implicit: U_pj = 0 for j > p.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydroarm.kinematics.fk import chain_frames
from hydroarm.model.model import PRISMATIC, Model
from hydroarm.validation import InputError, as_configuration

#: Q of eq. (18): ∂R_z(θ)/∂θ = Q · R_z(θ), revolute joint about z.
Q_REVOLUTE = np.array(
    [[0.0, -1.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0]]
)
#: ∂T_z(d)/∂d = Q · T_z(d), prismatic joint along z: a single 1 in row 3, column 4.
Q_PRISMATIC = np.zeros((4, 4))
Q_PRISMATIC[2, 3] = 1.0
Q_REVOLUTE.setflags(write=False)
Q_PRISMATIC.setflags(write=False)
#: Floats of U_ijk per chunk of a batch in inverse_dynamics_lagrange (about 32 MB).
_CHUNK = 1 << 22


@dataclass(frozen=True)
class LagrangeTerms:
    """The terms of eq. (19)-(22) at one configuration (a batch adds a leading axis N).

    - ``U`` (n, n, 4, 4): U[i, j] = ∂⁰T_i/∂q_j (zero for j > i), base frame.
    - ``U2`` (n, n, n, 4, 4): U2[i, j, k] = ∂²⁰T_i/∂q_j∂q_k (symmetric in j, k).
    - ``J`` (n, 4, 4): pseudo-inertias about the link-frame origins (kg, kg·m, kg·m²).
    - ``D`` (n, n): D_ij, the joint-space mass matrix (no armature).
    - ``Dijk`` (n, n, n): D_ijk, τ_i ∋ Σ_jk D_ijk q̇_j q̇_k (symmetric in j, k).
    - ``Dg`` (n,): D_i, the gravity torques/forces (N·m or N).
    """

    U: np.ndarray
    U2: np.ndarray
    J: np.ndarray
    D: np.ndarray
    Dijk: np.ndarray
    Dg: np.ndarray


def pseudo_inertia(mass, com, inertia_com) -> np.ndarray:
    """The pseudo-inertia J = ∫ r̄ r̄ᵀ dm (eq. 10) about the link-frame origin, (4, 4).

    ``mass`` kg, ``com`` (3,) m and ``inertia_com`` (3, 3) kg·m² about the CoM in link-frame
    axes, ordinary tensor convention (products I_xy = -∫xy dm). The paper's entries are second
    moments about the origin, +∫xy dm: J[:3, :3] = ½ tr(I_c) 1 - I_c + m c cᵀ, J[:3, 3] = m c,
    J[3, 3] = m. Leading batch axes broadcast: (n,), (n, 3), (n, 3, 3) give (n, 4, 4).
    """
    m = np.asarray(mass, dtype=float)
    c = np.asarray(com, dtype=float)
    Ic = np.asarray(inertia_com, dtype=float)
    tr = np.trace(Ic, axis1=-2, axis2=-1)
    Sigma = 0.5 * tr[..., None, None] * np.eye(3) - Ic  # ∫ρρᵀdm about the CoM
    mc = m[..., None] * c
    shape = np.broadcast_shapes(m.shape, c.shape[:-1], Ic.shape[:-2])
    J = np.zeros((*shape, 4, 4))
    J[..., :3, :3] = Sigma + mc[..., :, None] * c[..., None, :]
    J[..., :3, 3] = mc
    J[..., 3, :3] = mc
    J[..., 3, 3] = m
    return J


def _gravity4(gravity) -> np.ndarray:
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InputError(f"gravity must be 3 finite numbers (m/s², base frame), got {gravity!r}")
    return np.append(g, 0.0)


def _twists(model: Model, F: np.ndarray) -> np.ndarray:
    """Δ_j = F_j Q_j F_j⁻¹ (N, n, 4, 4): ∂⁰T_i/∂q_j = Δ_j ⁰T_i for every i ≥ j."""
    P = model.packed
    Q = np.where((P.joint_type == PRISMATIC)[:, None, None], Q_PRISMATIC, Q_REVOLUTE)
    R, p = F[..., :3, :3], F[..., :3, 3]
    Finv = np.zeros_like(F)
    Finv[..., :3, :3] = np.swapaxes(R, -1, -2)
    Finv[..., :3, 3] = -np.einsum("...ba,...b->...a", R, p)
    Finv[..., 3, 3] = 1.0
    return F @ Q @ Finv


def _derivatives(model: Model, qb: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(U (N, n, n, 4, 4), U2 (N, n, n, n, 4, 4)) for a batch qb (N, n)."""
    n = model.dof
    F, T = chain_frames(model, qb)
    Dl = _twists(model, F)
    below = np.tri(n, dtype=bool)  # below[i, j]: j ≤ i
    # U[i, j] = Δ_j T_i
    U = np.einsum("njab,nibc->nijac", Dl, T) * below[:, :, None, None]
    # U2[i, j, k] = Δ_min(j,k) Δ_max(j,k) T_i = Δ_a U[i, b]
    a = np.minimum.outer(np.arange(n), np.arange(n))
    b = np.maximum.outer(np.arange(n), np.arange(n))
    U2 = Dl[:, None, a] @ U[:, :, b]
    return U, U2


def _terms(model: Model, qb: np.ndarray, g4: np.ndarray) -> LagrangeTerms:
    P = model.packed
    U, U2 = _derivatives(model, qb)
    J = pseudo_inertia(P.mass, P.com, P.inertia_com)
    N, n = qb.shape
    # tr(X J_p U_piᵀ) summed over p is one contraction over (p, a, c): do it as a matmul
    Ut = np.moveaxis(U, 2, 1).reshape(N, n, 16 * n)  # [n, i, (p, a, c)]
    UJ = np.moveaxis(U @ J[None, :, None], 2, 1).reshape(N, n, 16 * n)  # U_pj J_p
    D = UJ @ np.swapaxes(Ut, 1, 2)  # D[n, j, i]; symmetric
    U2J = np.moveaxis(U2 @ J[None, :, None, None], 1, 3).reshape(N, n * n, 16 * n)
    Dijk = np.moveaxis((U2J @ np.swapaxes(Ut, 1, 2)).reshape(N, n, n, n), 3, 1)
    rbar = np.concatenate([P.com, np.ones((P.n, 1))], axis=1)
    Dg = -np.einsum("a,npiab,pb,p->ni", g4, U, rbar, P.mass)
    return LagrangeTerms(U=U, U2=U2, J=J, D=D, Dijk=Dijk, Dg=Dg)


def lagrange_terms(model: Model, q, gravity=(0.0, 0.0, -9.81)) -> LagrangeTerms:
    """U_ij, U_ijk, J_i, D_ij, D_ijk and D_i (eq. 19-22) at q (n,) rad/m, or a batch (N, n).

    ``gravity`` (m/s²) is expressed in the arm's base frame. Shapes in LagrangeTerms; a batch
    adds a leading N to every array except ``J`` (U2 then holds N·n³·16 floats: for long
    batches of τ use inverse_dynamics_lagrange, which works in chunks).
    """
    model.require_chain("the Lagrange form (eq. 19-22)")
    qb, single = as_configuration(model, q)
    t = _terms(model, qb, _gravity4(gravity))
    if not single:
        return t
    return LagrangeTerms(U=t.U[0], U2=t.U2[0], J=t.J, D=t.D[0], Dijk=t.Dijk[0], Dg=t.Dg[0])


def inverse_dynamics_lagrange(model: Model, q, qd, qdd, gravity=(0.0, 0.0, -9.81)) -> np.ndarray:
    """Joint torques/forces τ (N·m or N) by eq. (21), rigid body only.

    τ_i = Σ_j D_ij q̈_j + Σ_jk D_ijk q̇_j q̇_k + D_i: no joint friction, no armature, no
    fluid, no external forces. ``q`` (rad/m), ``qd``, ``qdd``: (n,) or (N, n), all the same
    shape; ``gravity`` (m/s²) in the base frame. Returns (n,) or (N, n).
    """
    model.require_chain("the Lagrange form (eq. 21)")
    qb, single = as_configuration(model, q, "q")
    qdb, single_d = as_configuration(model, qd, "qd")
    qddb, single_dd = as_configuration(model, qdd, "qdd")
    if not (qb.shape == qdb.shape == qddb.shape and single == single_d == single_dd):
        raise InputError(
            f"q, qd and qdd must have the same shape, got {np.shape(q)}, {np.shape(qd)}, "
            f"{np.shape(qdd)}"
        )
    g4 = _gravity4(gravity)
    N, n = qb.shape
    tau = np.empty((N, n))
    step = max(1, _CHUNK // (16 * n**3))  # bounds the memory of U_ijk (N, n, n, n, 4, 4)
    for s in range(0, N, step):
        sl = slice(s, s + step)
        t = _terms(model, qb[sl], g4)
        tau[sl] = (
            np.einsum("nij,nj->ni", t.D, qddb[sl])
            + np.einsum("nijk,nj,nk->ni", t.Dijk, qdb[sl], qdb[sl])
            + t.Dg
        )
    return tau[0] if single else tau


def _coriolis_printed(model: Model, q, qd) -> np.ndarray:
    """Σ_jk D_ijk q̇_j q̇_k with D_ijk as printed in eq. (22), tr(U_pj J_p U_piᵀ) (erratum).

    For the errata test only: this is wrong (it is not a velocity-product term at all).
    """
    qb, _ = as_configuration(model, q)
    qdb, _ = as_configuration(model, qd, "qd")
    P = model.packed
    n = P.n
    U, _ = _derivatives(model, qb)
    J = pseudo_inertia(P.mass, P.com, P.inertia_com)
    tr = np.einsum("npjac,npiac->npij", U @ J[None, :, None], U)  # (N, p, i, j)
    idx = np.arange(n)
    # p ≥ max(i, j, k); the printed summand does not depend on k
    mask = idx[:, None, None, None] >= np.maximum.outer(np.maximum.outer(idx, idx), idx)[None]
    Dijk = np.einsum("npij,pijk->nijk", tr, mask.astype(float))
    return np.einsum("nijk,nj,nk->ni", Dijk, qdb, qdb)


def _mass_matrix_printed_u(model: Model, q) -> np.ndarray:
    """D_ij with U_pj = ∂⁰T_n/∂q_j for every p, as printed in eq. (19) (erratum; tests only)."""
    qb, _ = as_configuration(model, q)
    P = model.packed
    n = P.n
    U, _ = _derivatives(model, qb)
    Un = np.broadcast_to(U[:, -1:], U.shape)  # every link differentiated as ⁰T_n
    J = pseudo_inertia(P.mass, P.com, P.inertia_com)
    tr = np.einsum("npjac,npiac->npij", Un @ J[None, :, None], Un)
    idx = np.arange(n)
    mask = idx[:, None, None] >= np.maximum.outer(idx, idx)[None]
    return np.einsum("npij,pij->nij", tr, mask.astype(float))
