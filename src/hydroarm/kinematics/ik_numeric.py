"""Numerical inverse kinematics for any serial arm: Levenberg-Marquardt (adaptively damped
least squares) on the tool position or pose, joint limits by projection, seeded restarts.

Starts run together, as one batch through ``fk`` and ``jacobian``. Each start iterates

    Δq = (JᵀJ + λI)⁻¹ Jᵀ e      (or Jᵀ(JJᵀ + λI)⁻¹ e when J has fewer rows than columns)

with e the task error ([Δp] or [Δp; Δθ]), J the tool Jacobian, λ = μ‖J‖²_F/n, the step
projected onto the joint limits (joints at a limit whose gradient points outwards are frozen
for the step); a step that lowers ‖e‖ is taken and μ shrinks ten-fold, otherwise μ grows
ten-fold. A start stops when ‖e‖ ≤ tol, when μ exceeds 1e10 (a local minimum) or after
``max_iter`` iterations; once one start has converged the others get 20 more iterations.
Starts run in batches of 32 (``q0`` first, then random ones); the next batch runs only if no
start of the previous ones converged, until ``restarts`` random starts have been tried.
"""

from __future__ import annotations

import numpy as np

from hydroarm.errors import UnreachableError
from hydroarm.kinematics.ik_common import (
    IKSolution,
    frozen_q,
    is_singular,
    joint_bounds,
    order_solutions,
    task_error,
    task_jacobian,
    wrap_into_limits,
)
from hydroarm.model.model import PRISMATIC, Model

MU_START, MU_MIN, MU_MAX = 1e-3, 1e-12, 1e10
#: Iterations the other starts still get once one start has converged.
AFTER_FIRST = 20
#: Starts run together; further batches run only while none has converged.
BATCH = 32
#: Sampling range of a random start for a joint without limits (rad, m).
FREE_RANGE = {"revolute": 2.0 * np.pi, "prismatic": 1.0}


def reach_bound(model: Model, limits: bool = True) -> tuple[np.ndarray, float]:
    """(c, R): a point c (base frame) and a radius R (m) with |tool − c| ≤ R for every q
    within the limits (the sum of the link lengths; R = inf with an unbounded prismatic joint).

    c is the first joint's frame origin at q = 0. Along the joints that move the tool (on a
    tree, the tool link's ancestors), each segment between consecutive joint-frame origins
    (and the last to the tool point) has a fixed length, or for a prismatic joint a length
    that is largest at one end of its range.
    """
    P = model.packed
    lo, hi = joint_bounds(model, limits)
    path = model.ancestors(model.tool_index)  # the joints that move the tool, root first
    c = (P.T_base @ P.A[path[0]])[:3, 3]
    total = 0.0
    if P.joint_type[path[0]] == PRISMATIC:
        total += max(abs(lo[path[0]]), abs(hi[path[0]]))  # inf if unbounded
    for k, i in enumerate(path):
        # origin of the next joint's frame (or the tool) seen from joint i's frame, as it moves
        j = path[k + 1] if k + 1 < len(path) else None
        T = P.B[i] @ (P.T_tool if j is None else P.A[j])
        t = T[:3, 3]
        if j is not None and P.joint_type[j] == PRISMATIC:
            if not (np.isfinite(lo[j]) and np.isfinite(hi[j])):
                return c, float("inf")
            r = T[:3, 2]
            total += max(np.linalg.norm(t + lo[j] * r), np.linalg.norm(t + hi[j] * r))
        else:
            total += float(np.linalg.norm(t))
    return c, float(total)


def _random_starts(model: Model, rng: np.random.Generator, k: int, lo, hi) -> np.ndarray:
    """(k, n) configurations uniform within the limits (FREE_RANGE where unlimited)."""
    width = np.array([FREE_RANGE[jt.type] for jt in model.joints])
    a = np.where(np.isfinite(lo), lo, np.where(np.isfinite(hi), hi - width, -width / 2))
    b = np.where(np.isfinite(hi), hi, a + width)
    return a + (b - a) * rng.random((k, model.dof))


def _descend(model: Model, q: np.ndarray, p, R, tol: float, max_iter: int, lo, hi):
    """Levenberg-Marquardt from each row of q (N, n) at once: (q, error norm, iterations)."""
    pose = R is not None
    N, n = q.shape
    e = task_error(model, q, p, R)
    err = np.linalg.norm(e, axis=1)
    mu = np.full(N, MU_START)
    iters = np.zeros(N, dtype=int)
    active = err > tol
    deadline = max_iter
    for it in range(max_iter):
        idx = np.flatnonzero(active)
        if idx.size == 0 or it >= deadline:
            break
        qa, ea = q[idx], e[idx]
        J = task_jacobian(model, qa, pose)
        g = np.einsum("kmn,km->kn", J, ea)
        frozen = ((qa <= lo + 1e-12) & (g < 0)) | ((qa >= hi - 1e-12) & (g > 0))
        J = J * ~frozen[:, None, :]
        lam = mu[idx] * (np.einsum("kmn,kmn->k", J, J) / n + 1e-300)
        m = J.shape[1]
        if m < n:
            A = J @ np.swapaxes(J, 1, 2) + lam[:, None, None] * np.eye(m)
            dq = np.einsum("kmn,km->kn", J, np.linalg.solve(A, ea[..., None])[..., 0])
        else:
            A = np.swapaxes(J, 1, 2) @ J + lam[:, None, None] * np.eye(n)
            dq = np.linalg.solve(A, np.einsum("kmn,km->kn", J, ea)[..., None])[..., 0]
        q_new = np.clip(qa + dq, lo, hi)
        e_new = task_error(model, q_new, p, R)
        err_new = np.linalg.norm(e_new, axis=1)
        better = err_new < err[idx]
        take = idx[better]
        q[take], e[take], err[take] = q_new[better], e_new[better], err_new[better]
        mu[take] = np.maximum(mu[take] / 10.0, MU_MIN)
        mu[idx[~better]] *= 10.0
        iters[idx] += 1
        active = (err > tol) & (mu < MU_MAX)
        if deadline == max_iter and (err <= tol).any():
            deadline = it + 1 + AFTER_FIRST
    return q, err, iters


def solve(
    model: Model,
    p: np.ndarray,
    R: np.ndarray | None,
    *,
    q0: np.ndarray | None,
    tol: float,
    max_iter: int,
    restarts: int,
    seed: int | None,
    limits: bool,
) -> list[IKSolution]:
    """The distinct converged solutions for tool position ``p`` (3,) (and orientation ``R``),
    or the best attempt (``success=False``) if none converged; see ``ik.ik``."""
    c, reach = reach_bound(model, limits)
    dist = float(np.linalg.norm(p - c))
    if dist > reach + tol:
        raise UnreachableError(
            f"target is {dist - reach:.6g} m (at least) beyond the reach of {reach:.6g} m: it is "
            f"{dist:.6g} m from joint 1's origin at ({', '.join(f'{v:.6g}' for v in c)}) m, "
            f"and no configuration puts the tool farther than the sum of the link lengths",
            distance=dist - reach,
        )
    lo, hi = joint_bounds(model, limits)
    rng = np.random.default_rng(seed)
    left = restarts + (1 if q0 is None else 0)  # random starts still to run
    first = [np.clip(q0, lo, hi)] if q0 is not None else []
    qs, errs, its = [], [], []
    while True:
        k = min(BATCH - len(first), left)
        starts = np.array(first + list(_random_starts(model, rng, k, lo, hi)))
        first, left = [], left - k
        q, err, iters = _descend(model, starts, p, R, tol, max_iter, lo, hi)
        qs.append(q)
        errs.append(err)
        its.append(iters)
        if left <= 0 or (err <= tol).any():
            break
    q, err, iters = np.concatenate(qs), np.concatenate(errs), np.concatenate(its)
    ok = np.flatnonzero(err <= tol)
    pick = ok[np.argsort(err[ok], kind="stable")] if ok.size else np.array([np.argmin(err)])
    Q = np.array([wrap_into_limits(model, q[i], q0, limits)[0] for i in pick])
    res = np.linalg.norm(task_error(model, Q, p, R), axis=1)
    sing = is_singular(model, Q, R is not None)
    sols = [
        IKSolution(
            q=frozen_q(Q[k]),
            branch="numeric",
            residual=float(res[k]),
            iterations=int(iters[i]),
            success=bool(res[k] <= tol),
            singular=bool(sing[k]),
        )
        for k, i in enumerate(pick)
    ]
    return order_solutions(model, sols, q0)
