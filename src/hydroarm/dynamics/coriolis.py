"""Rigid-body Coriolis matrix C(q, q̇): the Christoffel-consistent factorisation.

Everything is in base-frame coordinates, spatial vectors ``[ω; v]`` about the base origin
(Featherstone's "world" frame). Joint j's motion subspace S_j (6,) is fixed in links j-1 and
j, so Ṡ_j = V_j × S_j (crm). Link i's spatial Jacobian J_i has the columns S_j for j ≤ i
(zeros after), J̇_i the columns Ṡ_j, and I_i is its 6×6 spatial inertia in base coordinates,
whose rate is İ_i = V_i ×* I_i − I_i V_i×. Then (Echeandia & Wensing 2021; Garofalo 2013)::

    M = Σ_i J_iᵀ I_i J_i + diag(armature)
    C = Σ_i J_iᵀ (I_i J̇_i + B_i J_i),  B_i = ½ (V_i ×* I_i − I_i V_i× + (I_i V_i) ×̄*)

where ``f ×̄*`` is the 6×6 matrix with ``(f ×̄*) v = v ×* f``. Armature is constant and adds
nothing to C. Proof that Ṁ − 2C is skew (İ as above, and f ×̄* is skew)::

    Ṁ = Σ J̇ᵀ I J + Jᵀ İ J + Jᵀ I J̇
    Ṁ − 2C = Σ (J̇ᵀ I J − Jᵀ I J̇) + Jᵀ (İ − V×* I + I V× − (IV)×̄*) J
           = Σ (J̇ᵀ I J − (J̇ᵀ I J)ᵀ) − Jᵀ (IV)×̄* J,                 both skew.

It is also the Christoffel matrix C_jk = Σ_l Γ_jkl q̇_l, Γ_jkl = ½(∂_l M_jk + ∂_k M_jl − ∂_j M_kl):
B_i(x) y − B_i(y) x = −I_i (V_x × V_y) cancels I_i (J̇_i(x) y − J̇_i(y) x) = I_i (V_x × V_y), so
C(q, x) y = C(q, y) x; with Ṁ = C + Cᵀ that fixes C uniquely. It is the factorisation that
Pinocchio's ``computeCoriolisMatrix`` returns (tests/test_coriolis_energy.py). The common
CoM form Σ m J_vᵀ J̇_v + J_ωᵀ (I_w J̇_ω + (ω×) I_w J_ω) also makes Ṁ − 2C skew and gives the same
C q̇, but is not Christoffel (its angular B is ω× I_w instead of ½(ω× I_w − I_w ω× − (I_w ω)×)).

C is assembled with composite (subtree-summed) inertias: C_jk = S_jᵀ (Î_m Ṡ_k + B̂_m S_k)
with m the deeper of j and k when one is the other's ancestor (the links i whose J_i has both
columns are m's subtree; in a chain m = max(j, k)), Î_m = Σ_{i in subtree(m)} I_i, B̂_m
likewise, and C_jk = 0 for joints on different branches. On a tree J_i's columns are the
joints of i's ancestors (the rest zero), and V_i = V_λ(i) + S_i q̇_i.
"""

from __future__ import annotations

import numpy as np

from hydroarm.joints import motion_subspace
from hydroarm.kinematics.fk import chain_frames
from hydroarm.model.model import Model
from hydroarm.validation import InputError, as_configuration


def _skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrices (..., 3, 3) of vectors (..., 3)."""
    out = np.zeros(v.shape + (3,))
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    out[..., 0, 1], out[..., 0, 2] = -z, y
    out[..., 1, 0], out[..., 1, 2] = z, -x
    out[..., 2, 0], out[..., 2, 1] = -y, x
    return out


def _crm(V: np.ndarray) -> np.ndarray:
    """Motion cross-product matrices V× (..., 6, 6) of spatial velocities (..., 6), [ω; v]."""
    w, v = _skew(V[..., :3]), _skew(V[..., 3:])
    out = np.zeros(V.shape[:-1] + (6, 6))
    out[..., :3, :3] = w
    out[..., 3:, :3] = v
    out[..., 3:, 3:] = w
    return out


def _crf_bar(f: np.ndarray) -> np.ndarray:
    """(f ×̄*) (..., 6, 6) of spatial forces f = [n; f0] (..., 6): (f ×̄*) v = v ×* f."""
    n, f0 = _skew(f[..., :3]), _skew(f[..., 3:])
    out = np.zeros(f.shape[:-1] + (6, 6))
    out[..., :3, :3] = -n
    out[..., :3, 3:] = -f0
    out[..., 3:, :3] = -f0
    return out


def _state(model: Model, q, qd) -> tuple[np.ndarray, np.ndarray, bool]:
    """(q, q̇) as batches (N, n) and whether they were single; InputError if malformed."""
    qb, single = as_configuration(model, q)
    qdb, single_d = as_configuration(model, qd, "qd")
    if single != single_d or qb.shape != qdb.shape:
        raise InputError(f"q {np.shape(q)} and qd {np.shape(qd)} must have the same shape")
    return qb, qdb, single


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b for (..., 3) arrays (np.cross is slow on small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], -1)


def rigid_terms(
    model: Model, q: np.ndarray, qd: np.ndarray, I_spatial: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(S, V, I) for batches q, q̇ (N, n), all in base coordinates about the base origin:

    - S (N, n, 6): joint motion subspaces (hydroarm.joints' S of each joint frame,
      fk.joint_frames: [z; p × z] revolute, [0; z] prismatic, z and p the axis and a point on it);
    - V (N, n, 6): link spatial velocities V_i = V_λ(i) + S_i q̇_i (the roots': S_i q̇_i);
    - I (N, n, 6, 6): link spatial inertias I⁰ = Xᵀ I_link X, X = ⁱX₀ = [[Rᵀ, 0], [−Rᵀ p̃, Rᵀ]]
      the motion transform base → link (R, p: the link pose).

    ``I_spatial`` (n, 6, 6): link-frame inertias to use instead of the rigid ones (e.g. with
    added mass). No input checks (callers validate).
    """
    F, T = chain_frames(model, q)
    s = np.array([motion_subspace(int(t))[:, 0] for t in model.packed.joint_type])  # (n, 6)
    w = np.einsum("knij,nj->kni", F[..., :3, :3], s[:, :3])
    S = np.concatenate([w, np.einsum("knij,nj->kni", F[..., :3, :3], s[:, 3:])
                        + _cross(F[..., :3, 3], w)], -1)  # fmt: skip
    V = S * qd[..., None]
    for i, lam in enumerate(model.parent):
        if lam >= 0:  # parents come first
            V[:, i] += V[:, lam]
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    X = np.zeros(T.shape[:-2] + (6, 6))
    X[..., :3, :3] = Rt
    X[..., 3:, 3:] = Rt
    X[..., 3:, :3] = -Rt @ _skew(T[..., :3, 3])
    I_link = model.packed.I_spatial if I_spatial is None else I_spatial
    I = np.swapaxes(X, -1, -2) @ I_link @ X
    return S, V, I


def coriolis_matrix_rigid(model: Model, q, qd, I_spatial: np.ndarray | None = None) -> np.ndarray:
    """Rigid-body Coriolis/centrifugal matrix C(q, q̇) (n, n), or (N, n, n) for batches (N, n).

    C q̇ is the velocity-product torque (N·m or N per joint), Ṁ − 2C is skew-symmetric and C is
    the Christoffel factorisation (module docstring). Units: kg·m²/s (revolute rows/columns).
    ``I_spatial`` (n, 6, 6) replaces the rigid link inertias: with M_RB + M_A it is the
    Christoffel matrix of the added-mass-augmented M(q) (the still-water velocity terms).
    """
    qb, qdb, single = _state(model, q, qd)
    S, V, I = rigid_terms(model, qb, qdb, I_spatial)
    crm = _crm(V)
    Sd = (crm @ S[..., None])[..., 0]  # Ṡ_k = V_k × S_k
    IV = (I @ V[..., None])[..., 0]
    B = 0.5 * (-np.swapaxes(crm, -1, -2) @ I - I @ crm + _crf_bar(IV))
    Ic, Bc = model.subtree_sums(I), model.subtree_sums(B)  # composite inertias
    n = model.dof
    m = np.maximum.outer(np.arange(n), np.arange(n))  # the deeper (descendants come later)
    related = np.zeros((n, n), dtype=bool)
    for i in range(n):
        related[i, model.ancestors(i)] = True
    related |= related.T
    C = np.einsum("nja,njkab,nkb->njk", S, Ic[:, m], Sd) + np.einsum(
        "nja,njkab,nkb->njk", S, Bc[:, m], S
    )
    C *= related
    return C[0] if single else C
