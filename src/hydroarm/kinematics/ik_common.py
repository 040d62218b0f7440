"""What the IK solvers share: the solution type, task errors and Jacobians, joint limits
and the ordering of solutions (ik.py dispatches to ik_closed_form.py and ik_numeric.py; both
use these, so they live here and not in ik.py)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydroarm.kinematics.fk import fk
from hydroarm.kinematics.jacobian import jacobian
from hydroarm.model.model import Model

#: A solution within this much (rad or m) of a joint limit is moved onto the limit.
LIMIT_SLACK = 1e-10
#: A solution is flagged singular when σ_min/σ_max of its task Jacobian is at most this.
SINGULAR_RATIO = 1e-6
#: Two solutions closer than this in every joint (rad, m; angles mod 2π) are the same.
SAME_SOLUTION = 1e-6


@dataclass(frozen=True, eq=False)
class IKSolution:
    """One inverse-kinematics solution.

    ``q`` (n,) joint values (rad, m), read-only; ``branch`` the closed-form branch label
    ("front/elbow-up", ...) or "numeric"; ``residual`` the error of ``fk(model, q)`` against
    the target: the position error (m) for a position target, and
    sqrt(‖Δp‖² + ‖Δθ‖²) (m and rad, 1 rad counting as 1 m) for a pose target, Δθ the rotation
    vector from the reached to the target orientation; ``iterations`` the solver iterations (0
    for the closed form); ``success`` whether residual ≤ tol; ``singular`` whether q is at a
    kinematic singularity (a collapsed closed-form branch, or a task Jacobian with
    σ_min/σ_max ≤ 1e-6).
    """

    q: np.ndarray
    branch: str
    residual: float
    iterations: int
    success: bool
    singular: bool

    def __repr__(self) -> str:
        q = ", ".join(f"{v:.6g}" for v in self.q)
        return (
            f"IKSolution(q=[{q}], branch={self.branch!r}, residual={self.residual:.3g}, "
            f"iterations={self.iterations}, success={self.success}, singular={self.singular})"
        )


def rotvec(R: np.ndarray) -> np.ndarray:
    """Rotation vectors (N, 3) (axis × angle, rad, angle in [0, π]) of rotations (N, 3, 3).

    Through the quaternion (Shepperd's choice of the largest component), so it is accurate
    at every angle, π included.
    """
    R = np.asarray(R, dtype=float)
    tr = R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2]
    cands = np.stack([tr, R[:, 0, 0], R[:, 1, 1], R[:, 2, 2]], axis=1)
    k = np.argmax(cands, axis=1)
    r = np.sqrt(np.maximum(1.0 + 2.0 * cands[np.arange(len(R)), k] - tr, 1e-300)) / 2.0
    f = 0.25 / r
    a = R[:, 2, 1] - R[:, 1, 2]
    b = R[:, 0, 2] - R[:, 2, 0]
    c = R[:, 1, 0] - R[:, 0, 1]
    xy = R[:, 0, 1] + R[:, 1, 0]
    xz = R[:, 0, 2] + R[:, 2, 0]
    yz = R[:, 1, 2] + R[:, 2, 1]
    quat = np.select(
        [k[:, None] == i for i in range(4)],
        [
            np.stack([r, a * f, b * f, c * f], axis=1),
            np.stack([a * f, r, xy * f, xz * f], axis=1),
            np.stack([b * f, xy * f, r, yz * f], axis=1),
            np.stack([c * f, xz * f, yz * f, r], axis=1),
        ],
    )
    quat *= np.where(quat[:, :1] < 0.0, -1.0, 1.0)
    w, v = quat[:, 0], quat[:, 1:]
    s = np.linalg.norm(v, axis=1)
    angle = 2.0 * np.arctan2(s, w)
    scale = np.where(s > 1e-12, angle / np.where(s > 1e-12, s, 1.0), 2.0 / np.maximum(w, 0.5))
    return v * scale[:, None]


def task_error(model: Model, q: np.ndarray, p: np.ndarray, R: np.ndarray | None) -> np.ndarray:
    """Task-space error of configurations q (N, n): (N, 3) p − p(q), or (N, 6) with the
    rotation vector of R · R(q)ᵀ (base frame, rad) appended."""
    T = fk(model, q)
    e = p - T[:, :3, 3]
    if R is None:
        return e
    Re = R[None] @ np.swapaxes(T[:, :3, :3], 1, 2)
    return np.concatenate([e, rotvec(Re)], axis=1)


def task_jacobian(model: Model, q: np.ndarray, pose: bool) -> np.ndarray:
    """Jacobian of the tool (N, 3, n) [v], or (N, 6, n) [v; ω], base frame, batch q (N, n)."""
    J = jacobian(model, q, link=model.tool_index, point=model.tool[:3, 3])
    return np.concatenate([J[:, 3:], J[:, :3]], axis=1) if pose else J[:, 3:]


def is_singular(model: Model, q: np.ndarray, pose: bool) -> np.ndarray:
    """Whether each configuration q (N, n) is singular for the task: σ_min/σ_max ≤ 1e-6."""
    sv = np.linalg.svd(task_jacobian(model, q, pose), compute_uv=False)
    return sv[:, -1] <= SINGULAR_RATIO * np.maximum(sv[:, 0], 1e-300)


def joint_bounds(model: Model, limits: bool) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper joint limits (n,) (rad, m); ±inf when ``limits`` is False."""
    P = model.packed
    if not limits:
        return np.full(model.dof, -np.inf), np.full(model.dof, np.inf)
    return np.array(P.q_lower), np.array(P.q_upper)


def wrap_into_limits(
    model: Model, q: np.ndarray, ref: np.ndarray | None, limits: bool
) -> tuple[np.ndarray, list[str]]:
    """``q`` (n,) with each revolute angle moved by a multiple of 2π into its limits (the
    representative nearest ``ref``, default 0), and a description of each joint it violates.

    Values within LIMIT_SLACK of a limit are moved onto it. With ``limits`` False nothing is
    violated and angles are only brought nearest to ``ref``.
    """
    lo, hi = joint_bounds(model, limits)
    out = np.array(q, dtype=float)
    r = np.zeros(model.dof) if ref is None else ref
    bad = []
    two_pi = 2.0 * np.pi
    for i, jt in enumerate(model.joints):
        x = out[i]
        if jt.type == "revolute":
            k = round((r[i] - x) / two_pi)
            k_min = math.ceil((lo[i] - LIMIT_SLACK - x) / two_pi) if np.isfinite(lo[i]) else None
            k_max = math.floor((hi[i] + LIMIT_SLACK - x) / two_pi) if np.isfinite(hi[i]) else None
            if k_min is not None and k_max is not None and k_min > k_max:
                w = (x + np.pi) % two_pi - np.pi
                bad.append(_violation(model, i, w, lo[i], hi[i]))
                out[i] = w
                continue
            if k_min is not None:
                k = max(k, k_min)
            if k_max is not None:
                k = min(k, k_max)
            x = x + two_pi * k
        elif x < lo[i] - LIMIT_SLACK or x > hi[i] + LIMIT_SLACK:
            bad.append(_violation(model, i, x, lo[i], hi[i]))
            continue
        out[i] = min(max(x, lo[i]), hi[i])
    return out, bad


def _violation(model: Model, i: int, x: float, lo: float, hi: float) -> str:
    if model.joints[i].type == "revolute":
        d = np.rad2deg
        return f"q{i + 1} = {d(x):.2f}° outside [{d(lo):.6g}°, {d(hi):.6g}°]"
    return f"q{i + 1} = {x:.6g} m outside [{lo:.6g} m, {hi:.6g} m]"


def joint_distance(model: Model, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-joint distance |a − b| (rad, m), revolute angles compared mod 2π; shapes broadcast."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    rev = np.array([jt.type == "revolute" for jt in model.joints])
    wrapped = np.abs((d + np.pi) % (2.0 * np.pi) - np.pi)
    return np.where(rev, wrapped, np.abs(d))


def order_solutions(
    model: Model, sols: list[IKSolution], q0: np.ndarray | None
) -> list[IKSolution]:
    """Drop duplicates (the first of each kept) and sort nearest ``q0`` first (if given)."""
    kept: list[IKSolution] = []
    for s in sols:
        if all(np.max(joint_distance(model, s.q, k.q)) > SAME_SOLUTION for k in kept):
            kept.append(s)
    if q0 is not None:
        kept.sort(key=lambda s: float(np.linalg.norm(joint_distance(model, s.q, q0))))
    return kept


def frozen_q(q: np.ndarray) -> np.ndarray:
    """A read-only float copy of q."""
    out = np.array(q, dtype=float)
    out.setflags(write=False)
    return out
