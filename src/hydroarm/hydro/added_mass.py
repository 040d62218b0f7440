"""Added mass of a link by strip theory: the 6×6 spatial matrix M_A in the link frame.

Per cylinder segment with unit axis e, radius r and per-unit-length added mass
m'_A = ρπr² (C_a (I - eeᵀ) + C_a,axial eeᵀ), and Φ(p) = [-[p]×, I₃] mapping the link twist
[ω; v] to the velocity of the axis point p (link coordinates):

    M_A = Σ_segments ∫₀ᴸ Φ(p(s))ᵀ m'_A Φ(p(s)) ds,      p(s) = p₀ + s e,

    Φᵀ m' Φ = [[-[p]× m' [p]×, [p]× m'], [-m' [p]×, m']].

The integrand is quadratic in s, so two Gauss-Legendre points integrate it exactly. The same
integral with m' = ρπr² (I - eeᵀ) (C_a = 1, C_a,axial = 0) is the Froude-Krylov inertia M_FK
of the strips: the force of the pressure gradient of an accelerating fluid on them.
"""

from __future__ import annotations

import numpy as np

from hydroarm.model.model import Model
from hydroarm.spatial import skew

_GAUSS2 = (0.5 - 0.5 / np.sqrt(3.0), 0.5 + 0.5 / np.sqrt(3.0))


def strip_mass_per_length(axis: np.ndarray, radius: float, rho: float, ca: float, ca_axial: float):
    """m'_A (3, 3) (kg/m) of a circular strip with unit ``axis`` (link coordinates)."""
    E = np.outer(axis, axis)
    return rho * np.pi * radius**2 * (ca * (np.eye(3) - E) + ca_axial * E)


def segment_spatial_inertia(start, end, m_per_length: np.ndarray) -> np.ndarray:
    """∫ Φᵀ m' Φ ds (6, 6) over the straight strip from ``start`` to ``end`` (m, link frame)."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    L = float(np.linalg.norm(end - start))
    out = np.zeros((6, 6))
    for s in _GAUSS2:
        P = skew(start + s * (end - start))
        out[:3, :3] -= P @ m_per_length @ P
        out[:3, 3:] += P @ m_per_length
        out[3:, :3] -= m_per_length @ P
        out[3:, 3:] += m_per_length
    out *= 0.5 * L
    return 0.5 * (out + out.T)


def _link_matrices(model: Model, rho: float, coefficients) -> np.ndarray:
    P = model.packed
    out = np.zeros((P.n, 6, 6))
    for k in range(P.seg_link.shape[0]):
        p0, p1 = P.seg_start[k], P.seg_end[k]
        L = float(np.linalg.norm(p1 - p0))
        if L == 0.0:
            continue
        ca, cax = coefficients(k)
        m = strip_mass_per_length((p1 - p0) / L, 0.5 * P.seg_diameter[k], rho, ca, cax)
        out[P.seg_link[k]] += segment_spatial_inertia(p0, p1, m)
    return out


def added_mass_matrices(model: Model, rho: float) -> np.ndarray:
    """M_A (n, 6, 6) of every link (kg, kg·m, kg·m²; [ω; v] about the link origin, link
    coordinates) in a fluid of density ``rho`` (kg/m³), from the segments' C_a."""
    P = model.packed
    return _link_matrices(model, rho, lambda k: (P.seg_ca[k], P.seg_ca_axial[k]))


def froude_krylov_matrices(model: Model, rho: float) -> np.ndarray:
    """M_FK (n, 6, 6): the strips' displaced-fluid inertia ρA (I - eeᵀ) integrated as M_A."""
    return _link_matrices(model, rho, lambda k: (1.0, 0.0))
