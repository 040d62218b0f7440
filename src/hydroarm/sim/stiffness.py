"""The stiffness check of a fixed-step run: ``joint_rates(sc)`` and ``check_stiffness(sc)``.

Each joint is linearised on its own, about states of the reference path (the start state and
SAMPLES instants of the reference): its velocity q̇_i obeys

    q̈_i = −w_i (c_i q̇_i + k_i q_i) + w_i u_i,        w_i = (M⁻¹(q))_ii,

with M(q) the mass matrix with the fluid's added mass (1/w_i is the inertia the joint's own
torque meets when the other joints are free: at most M_ii, armature included). The damping
c_i sums the terms the integrator evaluates at every stage: viscous friction b, Coulomb
friction's smoothed slope F_c/ε (its largest, at q̇ = 0), the fluid drag's slope ∂τ_drag/∂q̇_i
at the path's relative flow (the current included), and the joint stop's damper where the
path reaches a stop (k_i its spring). The controller's torque u_i is held over each control
period T_c (zero-order hold), its slopes Kp, Kd (for computed torque, Kp (M⁻¹M_c)_ii and
Kd (M⁻¹M_c)_ii less the controller model's own friction slope, which it compensates).

The integrator's map of this 2-state system over one control period (RK4: the polynomial
R(dt A) of degree 4 per step; semi-implicit Euler: its own matrix) is compared with the exact
one (the matrix exponential): the run is refused when the integrator's spectral radius exceeds
1 and the exact one's, i.e. where the integrator, not the physics, makes the joint's motion
grow. Alone, a damping rate λ = w c is stable when dt·λ stays within the real-axis bound
(RK4 ≈ 2.785, Euler 2) and a held damping when T_c·w Kd < 2. docs/simulation.md, "Stiffness".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hydroarm.errors import ScenarioError

#: classic RK4's real-axis stability bound: the root of 1 + z/2 + z²/6 + z³/24 = 0, z ≈ −2.785
RK4_REAL_BOUND = float(
    -min(r.real for r in np.roots([1 / 24, 1 / 6, 1 / 2, 1]) if abs(r.imag) < 1e-12)
)
#: explicit (and semi-implicit) Euler's real-axis stability bound
EULER_REAL_BOUND = 2.0
REAL_BOUNDS = {"rk4": RK4_REAL_BOUND, "euler": EULER_REAL_BOUND}
METHOD_NAMES = {"rk4": "RK4", "euler": "semi-implicit Euler"}
#: reference instants sampled (besides the start state)
SAMPLES = 64
#: the integrator's spectral radius may exceed max(1, exact) by this share before it is refused
GROWTH_TOLERANCE = 1e-3
#: the largest step refinement a fix suggests (dt / MAX_REFINE)
MAX_REFINE = 4096
#: joint velocity step (rad/s, m/s) of the drag slope's central difference
DRAG_DQD = 1e-3
#: in-stage damping terms, in order
TERMS = ("viscous friction b", "Coulomb friction F_c/ε", "fluid drag", "joint stop damping")


@dataclass(frozen=True)
class JointRate:
    """One joint's linearisation at its worst sample (module docstring): ``damping`` {term:
    coefficient} (N·m·s/rad; N·s/m), ``stiffness`` the stop's spring (N·m/rad) in the stages;
    ``held_damping``, ``held_stiffness`` the controller's slopes (same units) held over the
    control period; ``inertia`` 1/w (kg·m²; kg) at reference time ``time`` (s); ``growth``
    and ``exact`` the spectral radii of the integrator's and the exact map over one control
    period (``exact`` only where ``growth`` exceeds 1, else 0); ``stable`` the verdict."""

    index: int
    name: str
    time: float
    inertia: float
    damping: dict[str, float]
    stiffness: float
    held_damping: float
    held_stiffness: float
    growth: float
    exact: float
    stable: bool

    @property
    def rate(self) -> float:
        """λ = Σ damping / inertia (1/s): the joint's stiffest in-stage rate."""
        return sum(self.damping.values()) / self.inertia


def _maps(h: float, steps: int, T: float, a, s, kd, kp, method: str):
    """Spectral radii (integrator, exact) over one control period of steps × h = T of
    q̈ = −a q̇ − s q + u, u = −kp q_0 − kd q̇_0 held (arrays broadcast together); the exact
    one only where the integrator's exceeds 1 (0 elsewhere)."""
    a, s, kd, kp = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (a, s, kd, kp)))
    shape = a.shape
    a, s, kd, kp = (x.reshape(-1) for x in (a, s, kd, kp))
    m = a.size
    A = np.zeros((m, 3, 3))  # augmented [[A, B], [0, 0]], x̃ = (q, q̇, u)
    A[:, 0, 1] = 1.0
    A[:, 1, 0], A[:, 1, 1], A[:, 1, 2] = -s, -a, 1.0
    K = np.zeros((m, 3, 2))  # x̃_0 = K x_0: u = −kp q − kd q̇
    K[:, 0, 0] = K[:, 1, 1] = 1.0
    K[:, 2, 0], K[:, 2, 1] = -kp, -kd
    if method == "rk4":
        Z = h * A
        P = np.eye(3) + Z
        term = Z
        for j in range(2, 5):
            term = term @ Z / j
            P = P + term
    else:  # semi-implicit Euler: q̇ += h q̈(q, q̇), then q += h q̇
        P = np.zeros((m, 3, 3))
        P[:, 1, 0], P[:, 1, 1], P[:, 1, 2] = -h * s, 1.0 - h * a, h
        P[:, 0, 0], P[:, 0, 1], P[:, 0, 2] = 1.0 - h * h * s, h * (1.0 - h * a), h * h
        P[:, 2, 2] = 1.0
    G = (np.linalg.matrix_power(P, steps) @ K)[:, :2, :]
    growth = np.abs(np.linalg.eigvals(G)).max(axis=-1)
    exact = np.zeros(m)  # needed only where the integrator's map grows
    grows = growth > 1.0
    if grows.any():
        from scipy.linalg import expm

        E = (expm(T * A[grows]) @ K[grows])[:, :2, :]
        exact[grows] = np.abs(np.linalg.eigvals(E)).max(axis=-1)
    return growth.reshape(shape), exact.reshape(shape)


def _unstable(growth, exact):
    return growth > np.maximum(1.0, exact) * (1.0 + GROWTH_TOLERANCE)


@dataclass(frozen=True)
class _Linearisation:
    """Per sample (N,) and joint (n,): w, damping terms (len(TERMS), N, n), stop spring, held
    slopes; the sample times."""

    t: np.ndarray
    w: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    held_damping: np.ndarray
    held_stiffness: np.ndarray


def _drag_slope(sc, Q, QD, t) -> np.ndarray:
    """(N, n) ∂τ_drag,i/∂q̇_i by central differences (≥ 0); zeros without a fluid."""
    from hydroarm.plant.breakdown import hydro_breakdown

    env = sc.environment
    N, n = Q.shape
    if env is None or not env.density:
        return np.zeros((N, n))
    # one batch: for each joint i and sign, every sample with q̇_i shifted by ±DRAG_DQD
    shift = DRAG_DQD * np.concatenate([np.eye(n), -np.eye(n)])  # (2n, n)
    QDs = (QD[None, :, :] + shift[:, None, :]).reshape(-1, n)
    Qs = np.broadcast_to(Q, (2 * n, N, n)).reshape(-1, n)
    ts = np.broadcast_to(t, (2 * n, N)).reshape(-1)
    drag = hydro_breakdown(sc.model, Qs, QDs, np.zeros_like(Qs), env, base=sc.base, t=ts).drag
    drag = drag.reshape(2, n, N, n)
    idx = np.arange(n)
    out = (drag[0, idx, :, idx] - drag[1, idx, :, idx]).T / (2.0 * DRAG_DQD)  # (N, n)
    return np.maximum(out, 0.0)


def _linearise(sc) -> _Linearisation:
    from hydroarm.plant.api import mass_matrix

    model = sc.model
    P = model.packed
    n = model.dof
    ts = np.linspace(0.0, sc.duration, SAMPLES)
    ref = sc.trajectory.sample(ts)
    t = np.concatenate([[0.0], ts])
    Q = np.vstack([sc.q0, ref.q])
    QD = np.vstack([sc.qd0, ref.qd])
    N = len(t)
    M = mass_matrix(model, Q, env=sc.environment, base=sc.base, t=t)
    try:
        Minv = np.linalg.inv(M)
    except np.linalg.LinAlgError:
        raise ScenarioError(
            [
                "model: the mass matrix M(q) is singular on the reference path (a joint that "
                "moves no inertia: a massless link without armature); no integrator can step it"
            ],
            sc.source,
        ) from None
    w = np.diagonal(Minv, axis1=1, axis2=2).copy()
    damping = np.zeros((len(TERMS), N, n))
    damping[0] = P.viscous
    damping[1] = np.asarray(P.coulomb) / np.asarray(P.epsilon)
    damping[2] = _drag_slope(sc, Q, QD, t)
    stiffness = np.zeros((N, n))
    if sc.limits.enforce:
        at_stop = np.less(Q, P.q_lower) | np.greater(Q, P.q_upper)
        damping[3] = np.where(at_stop, sc.limits.damping, 0.0)
        stiffness = np.where(at_stop, sc.limits.stiffness, 0.0)
    c = sc.controller
    kp = np.broadcast_to(np.asarray(c.kp, dtype=float), (N, n))
    kd = np.broadcast_to(np.asarray(c.kd, dtype=float), (N, n))
    if c.kind == "none":
        kp = kd = np.zeros((N, n))
    elif c.kind == "computed_torque":
        # τ = M_c (q̈_r + Kp e + Kd ė) + the controller model's friction: slopes per w
        Mc = mass_matrix(c.model, Q, env=c.environment, base=sc.base, t=t)
        gain = np.diagonal(Minv @ Mc, axis1=1, axis2=2) / w
        Pc = c.model.packed
        kp = kp * gain
        kd = kd * gain - (np.asarray(Pc.viscous) + np.asarray(Pc.coulomb) / np.asarray(Pc.epsilon))
    return _Linearisation(t, w, damping, stiffness, kd, kp)


def _growth(sc, L: _Linearisation, w, damping, h: float, steps: int):
    """(integrator, exact) spectral radii per sample and joint for inverse inertia w and the
    in-stage damping coefficients ``damping`` (N, n)."""
    T = steps * h
    return _maps(
        h,
        steps,
        T,
        w * damping,
        w * L.stiffness,
        w * L.held_damping,
        w * L.held_stiffness,
        sc.integrator,
    )


def joint_rates(sc) -> list[JointRate]:
    """Each joint's linearisation (module docstring) at its worst sample of scenario ``sc``
    (a fixed-step run: integrator "rk4" or "euler")."""
    L = _linearise(sc)
    h, ce = float(sc.dt), int(sc.control_every)
    growth, exact = _growth(sc, L, L.w, L.damping.sum(axis=0), h, ce)
    out = []
    for i, joint in enumerate(sc.model.joints):
        k = int(np.argmax(growth[:, i] - np.maximum(1.0, exact[:, i])))
        out.append(
            JointRate(
                index=i,
                name=joint.name,
                time=float(L.t[k]),
                inertia=float(1.0 / L.w[k, i]),
                damping={term: float(L.damping[j, k, i]) for j, term in enumerate(TERMS)},
                stiffness=float(L.stiffness[k, i]),
                held_damping=float(L.held_damping[k, i]),
                held_stiffness=float(L.held_stiffness[k, i]),
                growth=float(growth[k, i]),
                exact=float(exact[k, i]),
                stable=not bool(_unstable(growth[:, i], exact[:, i]).any()),
            )
        )
    return out


def _stable_joint(sc, L: _Linearisation, i: int, w, damping, h: float, steps: int) -> bool:
    sub = _Linearisation(
        L.t,
        L.w[:, i],
        L.damping[:, :, i],
        L.stiffness[:, i],
        L.held_damping[:, i],
        L.held_stiffness[:, i],
    )
    g, e = _growth(sc, sub, w, damping, h, steps)
    return not bool(_unstable(g, e).any())


def _bisect(ok, good: float, bad: float, iterations: int = 60) -> float:
    """The point nearest ``bad`` where ``ok`` still holds, between ``good`` (ok) and ``bad``
    (not ok); ok changes once between them."""
    for _ in range(iterations):
        mid = 0.5 * (good + bad)
        good, bad = (mid, bad) if ok(mid) else (good, mid)
    return good


def _fixes(sc, L: _Linearisation, i: int) -> list[str]:
    """The changes that would make joint i stable, each alone."""
    P = sc.model.packed
    h, ce = float(sc.dt), int(sc.control_every)
    w, damping = L.w[:, i], L.damping[:, :, i].sum(axis=0)
    fixes = []

    def refined(r: int) -> bool:
        return _stable_joint(sc, L, i, w, damping, h / r, ce * r)

    hi = 2
    while hi <= MAX_REFINE and not refined(hi):  # doubling, then bisection: dt/refine
        hi *= 2
    if hi <= MAX_REFINE:
        lo = hi // 2  # unstable (or 1: the scenario's own dt)
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (lo, mid) if refined(mid) else (mid, hi)
        fixes.append(f"dt = {h / hi:.4g} s (dt/{hi}) or less")
    coulomb = L.damping[1, :, i]
    rest = damping - coulomb
    if coulomb.max() > 0.0 and _stable_joint(sc, L, i, w, rest, h, ce):
        share = _bisect(lambda f: _stable_joint(sc, L, i, w, rest + f * coulomb, h, ce), 0.0, 1.0)
        eps = float(P.epsilon[i]) / max(share, 1e-300)
        fixes.append(f"friction epsilon = {_round_up(eps)} or more (now {P.epsilon[i]:g})")
    J = 1.0 / w.min()

    def with_armature(x: float) -> bool:
        return _stable_joint(sc, L, i, w / (1.0 + w * x), damping, h, ce)

    if with_armature(1e6 * J):
        big = J
        while not with_armature(big):
            big *= 2.0
        need = _bisect(with_armature, big, 0.0)
        fixes.append(
            f"an armature (motor rotor_inertia·gear_ratio²) of {_round_up(need)} or more "
            f"(now {P.armature[i]:g})"
        )
    fixes.append('integrator = "adaptive" (with adaptive_method = "Radau" for stiff joints)')
    fixes.append("force = true (or --force) to run as it is; steps with a large error are events")
    return fixes


def _round_up(x: float) -> str:
    """``x`` rounded up to 2 significant digits, as text."""
    if x <= 0.0 or not math.isfinite(x):
        return f"{x:g}"
    e = math.floor(math.log10(x)) - 1
    return f"{math.ceil(x / 10.0**e * (1 - 1e-12)) * 10.0**e:.2g}"


def describe(sc, r: JointRate, fixes: list[str]) -> str:
    """The refusal sentence for joint rate ``r`` (its dominant term, dt·λ against the bound,
    the fixes)."""
    from hydroarm.model.model import PRISMATIC

    method = sc.integrator
    bound = REAL_BOUNDS[method]
    prismatic = sc.model.packed.joint_type[r.index] == PRISMATIC
    c_unit, m_unit = ("N·s/m", "kg") if prismatic else ("N·m·s/rad", "kg·m²")
    h = float(sc.dt)
    Tc = h * int(sc.control_every)
    term, coeff = max(r.damping.items(), key=lambda kv: kv[1])
    ratios = {
        "in_stage": h * r.rate / bound,
        "held": Tc * r.held_damping / r.inertia / EULER_REAL_BOUND,
    }
    if ratios["held"] > ratios["in_stage"]:
        what = (
            f"the controller's held damping Kd = {r.held_damping:.4g} {c_unit} over the "
            f"inertia {r.inertia:.3g} {m_unit} at t = {r.time:.4g} s: T_c·Kd/M = "
            f"{Tc * r.held_damping / r.inertia:.3g} against the zero-order hold's bound 2"
        )
    else:
        what = (
            f"{term} = {coeff:.4g} {c_unit} over the inertia {r.inertia:.3g} {m_unit} "
            f"(1/(M⁻¹)_ii, the smallest on the path, at t = {r.time:.4g} s): "
            f"dt·λ = {h * r.rate:.3g} against {METHOD_NAMES[method]}'s real-axis bound "
            f"{bound:.4g}"
        )
    return (
        f"dt: joint {r.name!r} is too stiff for {METHOD_NAMES[method]} at dt = {h:g} s: "
        f"{what}; its amplification per control period is {r.growth:.3g} (exact "
        f"{r.exact:.3g}): the integrator, not the physics, makes it grow. Fixes, any one: "
        + "; ".join(fixes)
    )


def check_stiffness(sc) -> list[JointRate]:
    """Raise ScenarioError (one problem per stiff joint: the joint, the term, dt·λ against
    the integrator's bound, the fixes) when scenario ``sc``'s fixed step is unstable for a
    joint; otherwise return joint_rates(sc)."""
    rates = joint_rates(sc)
    bad = [r for r in rates if not r.stable]
    if bad:
        L = _linearise(sc)
        raise ScenarioError([describe(sc, r, _fixes(sc, L, r.index)) for r in bad], sc.source)
    return rates


__all__ = [
    "EULER_REAL_BOUND",
    "RK4_REAL_BOUND",
    "JointRate",
    "check_stiffness",
    "joint_rates",
]
