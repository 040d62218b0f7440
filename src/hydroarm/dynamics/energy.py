"""Kinetic and potential energy and the total spatial momentum of the arm (rigid body only).

All in the arm's base frame, spatial vectors ``[ω; v]`` about the base-frame origin; link i's
spatial velocity V_i and inertia I_i are those of hydroarm.dynamics.coriolis::

    T = ½ Σ_i V_iᵀ I_i V_i + ½ Σ_j a_j q̇_j²     (= ½ q̇ᵀ M q̇, a = armature)
    V = −Σ_i m_i gᵀ c_i                          (zero at the base-frame origin; Pinocchio's sign)
    h = Σ_i I_i V_i = [Σ c_i × m_i ċ_i + I_w,i ω_i ; Σ m_i ċ_i]

The armature (reflected rotor inertia) stores kinetic energy but carries no momentum that
hydroarm models: it is left out of ``momentum``. Fluid (added-mass) energy is not included.
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.coriolis import _state, rigid_terms
from hydroarm.kinematics.fk import com_positions
from hydroarm.model.model import Model
from hydroarm.validation import InputError, as_configuration


def kinetic_energy(model: Model, q, qd) -> float | np.ndarray:
    """Kinetic energy (J) of the links, payload and armature: a float, or (N,) for batches."""
    qb, qdb, single = _state(model, q, qd)
    _, V, I = rigid_terms(model, qb, qdb)
    T = 0.5 * np.einsum("nia,niab,nib->n", V, I, V)
    T += 0.5 * (qdb**2) @ model.packed.armature
    return float(T[0]) if single else T


def potential_energy(model: Model, q, gravity=(0.0, 0.0, -9.81)) -> float | np.ndarray:
    """Gravitational potential energy V = −Σ m_i gᵀ c_i (J), c_i the link CoMs in the base frame.

    ``gravity`` (m/s², base frame). Zero when every CoM is at the base-frame origin; a float, or
    (N,) for a batch q (N, n). Buoyancy is not included.
    """
    qb, single = as_configuration(model, q)
    try:
        g = np.asarray(gravity, dtype=float)
    except (TypeError, ValueError):
        g = np.full(0, np.nan)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InputError(f"gravity must be 3 finite numbers (m/s², base frame), got {gravity!r}")
    c = com_positions(model, qb)  # (N, n, 3)
    Vg = -np.einsum("i,nia,a->n", model.packed.mass, c, g)
    return float(Vg[0]) if single else Vg


def momentum(model: Model, q, qd) -> np.ndarray:
    """Total spatial momentum (6,) of the links and payload, [angular (about the base-frame
    origin), kg·m²/s; linear, kg·m/s], base frame. Batches (N, n) give (N, 6)."""
    qb, qdb, single = _state(model, q, qd)
    _, V, I = rigid_terms(model, qb, qdb)
    h = np.einsum("niab,nib->na", I, V)
    return h[0] if single else h
