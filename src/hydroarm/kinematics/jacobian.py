"""Geometric Jacobian of a point fixed on a link, in the base frame."""

from __future__ import annotations

import numpy as np

from hydroarm.kinematics.fk import _chain
from hydroarm.model.model import PRISMATIC, Model
from hydroarm.validation import InputError, as_configuration


def point_jacobians(model: Model, q: np.ndarray, link: int, points: np.ndarray) -> np.ndarray:
    """Jacobians (N, 6, n), rows [ω; v], of points (N, 3) in base coordinates on ``link``.

    ``q`` is a batch (N, n); joints after ``link`` have zero columns.
    """
    F, _ = _chain(model, q)
    N, n = q.shape
    Jac = np.zeros((N, 6, n))
    for j in range(link + 1):
        z = F[:, j, :3, 2]
        if model.packed.joint_type[j] == PRISMATIC:
            Jac[:, 3:, j] = z
        else:
            Jac[:, :3, j] = z
            Jac[:, 3:, j] = np.cross(z, points - F[:, j, :3, 3])
    return Jac


def jacobian(model: Model, q, link: int | str = -1, point=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Geometric Jacobian (6, n), rows [ω; v], of a point fixed on a link, in the base frame.

    ``point`` is in the link's frame (m). Batch q (N, n) gives (N, 6, n). ``link`` is an index
    (default the last link) or a name.
    """
    qb, single = as_configuration(model, q)
    try:
        i = model.link_index(link)
    except KeyError as e:
        raise InputError(str(e.args[0])) from None
    p = np.asarray(point, dtype=float)
    if p.shape != (3,) or not np.all(np.isfinite(p)):
        raise InputError(f"point must be 3 finite numbers (m, link frame), got {point!r}")
    _, T = _chain(model, qb)
    pw = T[:, i, :3, :3] @ p + T[:, i, :3, 3]
    Jac = point_jacobians(model, qb, i, pw)
    return Jac[0] if single else Jac
