"""Cartesian straight-line motion of the tool position, through inverse kinematics.

The tool point moves on the segment p(t) = p0 + s(t)·(p1 - p0), with s(t) a scalar quintic
(default), cubic or trapezoid from 0 to 1 (zero velocity at both ends). Joint values follow by
IK, on one branch for the whole line:

- arms with 3 joints (the Jacobian of the tool point is square): q(t) is exact IK at every
  sampled time, q̇ = J⁻¹ ṗ and q̈ = J⁻¹ (p̈ - J̇q̇), so the tool is exactly on the line;
- other arms: IK at ``samples`` points along the line, each seeded with the previous one, joined
  by a clamped cubic spline in joint space; ``path_error`` is the largest distance of the tool
  from the line between samples (checked on a finer grid).

The whole line is checked when it is built: a point out of reach, a branch that cannot be kept,
or a near-singular Jacobian raises TrajectoryError naming the time and the point.
"""

from __future__ import annotations

import numpy as np

from hydroarm.kinematics.fk import fk
from hydroarm.kinematics.jacobian import jacobian, jacobian_dot_qd
from hydroarm.model.model import Model
from hydroarm.trajectory.base import (
    PiecewisePolynomial,
    Sample,
    TrajectoryError,
    as_joint_vector,
    as_times,
    check_duration,
)

#: Smallest σ_min/σ_max of the tool-point Jacobian allowed along the line.
MIN_CONDITION = 1e-3
MAX_SAMPLES = 100_000


def _profile(kind: str, tf: float) -> PiecewisePolynomial:
    from hydroarm.trajectory.polynomial import cubic, quintic
    from hydroarm.trajectory.trapezoid import trapezoidal

    if kind == "quintic":
        return quintic([0.0], [1.0], tf)
    if kind == "cubic":
        return cubic([0.0], [1.0], tf)
    if kind == "trapezoidal":
        return trapezoidal([0.0], [1.0], tf)
    raise TrajectoryError(f"profile must be 'quintic', 'cubic' or 'trapezoidal', got {kind!r}")


class CartesianLine:
    """A straight tool-position line in joint space; ``sample(t)`` → (q, q̇, q̈).

    Attributes: ``p0``, ``p1`` (3,) m base frame; ``duration`` (s); ``branch`` (the IK branch
    label kept along the line, "numeric" for numeric IK); ``profile``; ``path_error`` (m, 0 for
    exact 3-joint lines); ``peak_joint_velocity`` (n,) over the check grid.
    """

    kind = "cartesian line"

    def __init__(self, model, p0, p1, tf, profile, q_start, branch, samples):
        self.model = model
        self.p0, self.p1 = p0, p1
        self.profile = profile
        self._s = _profile(profile, tf)
        self.duration = float(tf)
        self.n = model.dof
        self._tool = model.tool[:3, 3].copy()
        self.exact = model.dof == 3
        grid = np.linspace(0.0, tf, samples)
        self._grid = grid
        self._q_grid, self.branch = self._solve_grid(grid, q_start, branch)
        self._spline = None
        if not self.exact:
            from hydroarm.trajectory.spline import via_points

            self._spline = via_points(self._q_grid, grid, method="spline")
        self._check(np.linspace(0.0, tf, 4 * samples - 3))

    # -- path ----------------------------------------------------------------------------------
    def path(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Tool position, velocity and acceleration on the line: (T, 3) each (m, m/s, m/s²)."""
        s, sd, sdd = self._s.sample(np.atleast_1d(np.asarray(t, dtype=float)))
        d = self.p1 - self.p0
        return self.p0 + s * d, sd * d, sdd * d

    def _ik(self, p, q_seed, branch):
        from hydroarm.kinematics.ik import ik

        sols = ik(self.model, p, q0=q_seed)
        if branch is not None:
            same = [s for s in sols if s.branch == branch]
            if not same and branch != "numeric":
                labels = ", ".join(s.branch for s in sols)
                raise TrajectoryError(
                    f"the line cannot stay on IK branch {branch!r} at tool position "
                    f"{np.round(p, 6).tolist()} m (branches there: {labels})"
                )
            sols = same or sols
        best = sols[0]
        if not best.success:
            raise TrajectoryError(
                f"IK did not converge at tool position {np.round(p, 6).tolist()} m "
                f"(residual {best.residual:.3g} m)"
            )
        return best

    def _solve_grid(self, grid, q_start, branch):
        from hydroarm.kinematics.ik import UnreachableError

        P, _, _ = self.path(grid)
        Q = np.empty((grid.size, self.n))
        seed = q_start
        for k, (t, p) in enumerate(zip(grid, P, strict=True)):
            try:
                sol = self._ik(p, seed, branch)
            except UnreachableError as e:
                raise TrajectoryError(
                    f"the line leaves the workspace at t = {t:.6g} s, tool position "
                    f"{np.round(p, 6).tolist()} m: {e}"
                ) from None
            if k == 0:
                branch = sol.branch if branch is None else branch
            Q[k] = sol.q
            seed = sol.q
        return Q, branch

    def _check(self, ts):
        q, qd, _ = self.sample(ts)
        J = jacobian(self.model, q, -1, self._tool)[:, 3:]
        sv = np.linalg.svd(J, compute_uv=False)
        cond = sv[:, -1] / sv[:, 0]
        bad = np.flatnonzero(cond < MIN_CONDITION)
        if bad.size:
            k = int(bad[0])
            raise TrajectoryError(
                f"the line passes a singular configuration at t = {ts[k]:.6g} s "
                f"(q = {np.round(q[k], 6).tolist()}, σmin/σmax = {cond[k]:.2e})"
            )
        P, _, _ = self.path(ts)
        self.path_error = float(np.max(np.linalg.norm(fk(self.model, q)[:, :3, 3] - P, axis=1)))
        self.peak_joint_velocity = np.max(np.abs(qd), axis=0)

    # -- joint space --------------------------------------------------------------------------
    def sample(self, t) -> Sample:
        """q, q̇, q̈ at times ``t`` (s): (T, n) each, or (n,) for a scalar t."""
        ts, scalar = as_times(t)
        out = self._sample_exact(ts) if self._spline is None else self._spline.sample(ts)
        if scalar:
            return Sample(out.q[0], out.qd[0], out.qdd[0])
        return out

    def _sample_exact(self, ts: np.ndarray) -> Sample:
        P, Pd, Pdd = self.path(ts)
        idx = np.clip(
            np.searchsorted(self._grid, np.clip(ts, 0, self.duration)), 0, self._grid.size - 1
        )
        q = np.empty((ts.size, self.n))
        for k in range(ts.size):
            q[k] = self._ik(P[k], self._q_grid[idx[k]], self.branch).q
        J = jacobian(self.model, q, -1, self._tool)[:, 3:]
        qd = np.linalg.solve(J, Pd[..., None])[..., 0]
        bias = jacobian_dot_qd(self.model, q, qd, -1, self._tool)[:, 3:]
        qdd = np.linalg.solve(J, (Pdd - bias)[..., None])[..., 0]
        return Sample(q, qd, qdd)

    def __repr__(self) -> str:
        return (
            f"CartesianLine({np.round(self.p0, 4).tolist()} -> {np.round(self.p1, 4).tolist()} m, "
            f"{self.duration:g} s, {self.profile}, branch {self.branch!r})"
        )


def cartesian_line(
    model: Model,
    p0=None,
    p1=None,
    tf=None,
    *,
    q_start=None,
    profile: str = "quintic",
    branch: str | None = None,
    samples: int = 101,
) -> CartesianLine:
    """A straight line of the tool position from ``p0`` to ``p1`` (m, base frame) in ``tf`` s.

    ``q_start`` (n,) gives the start configuration (then ``p0`` defaults to its tool
    position) and picks the IK branch nearest to it; or name the ``branch`` label. With
    ``tf=None`` the shortest duration is chosen for which no joint exceeds the model's velocity
    limit (time scaling of the whole line; needs finite limits). ``samples``: points along the
    line at which IK is solved (and, for arms other than 3-joint ones, spline knots).
    """
    if not isinstance(model, Model):
        from hydroarm.model.loader import load_model

        model = load_model(model)
    if q_start is not None:
        q_start = as_joint_vector(q_start, "q_start", model.dof)
        if p0 is None:
            p0 = fk(model, q_start)[:3, 3]
    if p0 is None or p1 is None:
        raise TrajectoryError("give p0 (or q_start) and p1, the tool positions (m)")
    p0 = as_joint_vector(p0, "p0", 3)
    p1 = as_joint_vector(p1, "p1", 3)
    if not isinstance(samples, int | np.integer) or not 2 <= samples <= MAX_SAMPLES:
        raise TrajectoryError(
            f"samples must be an integer from 2 to {MAX_SAMPLES}, got {samples!r}"
        )
    if np.linalg.norm(p1 - p0) == 0.0:
        raise TrajectoryError("p0 and p1 are the same point: there is no line to follow")
    if tf is not None:
        return CartesianLine(model, p0, p1, check_duration(tf), profile, q_start, branch, samples)
    qd_max = model.packed.qd_max
    if not np.all(np.isfinite(qd_max)):
        raise TrajectoryError("tf=None needs a velocity limit on every joint of the model")
    trial = CartesianLine(model, p0, p1, 1.0, profile, q_start, branch, samples)
    k = float(np.max(trial.peak_joint_velocity / qd_max))
    return CartesianLine(model, p0, p1, k, profile, q_start, trial.branch, samples)
