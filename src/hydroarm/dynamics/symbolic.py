"""Closed-form rigid-arm dynamics with SymPy: M(q), C(q, q̇), G(q) and τ (the paper's §V).

The paper derives its arm's equations of motion symbolically in MATLAB; this module does it
for any hydroarm model with SymPy (imported here only: ``import hydroarm`` does not load it).
``derive_dynamics(model)`` returns a :class:`SymbolicDynamics` holding

- ``M`` (n×n): M = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ I_i J_ω,i + diag(armature), with J_v,i the
  Jacobian of link i's centre of mass (base frame) and J_ω,i that of its angular velocity in
  link-i axes, where the inertia I_i about the CoM is constant;
- ``C`` (n×n): the Christoffel matrix C_jk = Σ_l Γ_jkl q̇_l,
  Γ_jkl = ½ (∂M_jk/∂q_l + ∂M_jl/∂q_k − ∂M_kl/∂q_j) (equal to hydroarm.coriolis_matrix and to
  Pinocchio's; Ṁ − 2C is skew);
- ``G`` (n): G = ∂V/∂q, V = −Σ_i m_i gᵀ c_i(q), with gravity g in the arm's mounting frame
  (the frame the model's ``base`` transform places DH frame 0 in; the world for a fixed base);
- ``tau`` (n): τ = M q̈ + C q̇ + G (+ joint friction b q̇ + F_c tanh(q̇/ε) if asked),
  written as the paper's eq. (24): τ_i = Σ_j M_ij q̈_j + Σ_{k≤l} (2 − δ_kl) Γ_ikl q̇_k q̇_l + G_i.

The kinematics are the model's joints ^{i-1}T_i = A_i J(q_i) B_i (revolute about z, prismatic
along z) after its base transform, as in hydroarm.kinematics.symbolic, with every number made
exact: multiples of π for angles where they are, short rationals where a number is one
(0.35 = 7/20), otherwise the float's exact decimal value. Generic angles (random arms) give
rational cosines and sines, so the closed form is exact for the float model, and SymPy's
simplification never meets the nested radicals that ``nsimplify`` would invent for them.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import sympy as sp
from sympy.simplify.fu import TR8

from hydroarm.model.model import Model
from hydroarm.validation import InputError

__all__ = ["NumericDynamics", "SymbolicDynamics", "derive_dynamics"]

_ZERO_TOL = 1e-14


# --------------------------------------------------------------------------------------------
# Exact numbers


def exact_number(x: float) -> sp.Expr:
    """``x`` as an exact SymPy number: 0 for round-off zeros (|x| < 1e-14), a short rational
    (denominator ≤ 10⁴) or a short rational times √2 or √3 when x is one to 1e-15, otherwise
    the exact value of the float's shortest decimal representation (0.00291667)."""
    x = float(x)
    if not math.isfinite(x):
        raise InputError(f"cannot derive closed-form dynamics with a non-finite number ({x})")
    if abs(x) < _ZERO_TOL:
        return sp.Integer(0)
    tol = 1e-15 * max(1.0, abs(x))
    for root in (1, 2, 3):
        f = Fraction(x / math.sqrt(root)).limit_denominator(10_000)
        if abs(float(f) * math.sqrt(root) - x) <= tol:
            return sp.Rational(f.numerator, f.denominator) * sp.sqrt(root)
    return sp.Rational(repr(x))


def _cos_sin(angle: float) -> tuple[sp.Expr, sp.Expr]:
    """(cos, sin) of an angle (rad) as exact numbers with cos² + sin² = 1 exactly: SymPy's
    closed form for a rational multiple of π that has one (π/2, π/6, π/4, …), else the
    rational point ((1 − t²)/(1 + t²), 2t/(1 + t²)) of t = tan(angle/2) made exact."""
    angle = float(angle)
    f = Fraction(angle / math.pi).limit_denominator(720)
    if abs(float(f) * math.pi - angle) <= 1e-12 * max(1.0, abs(angle)):
        th = sp.Rational(f.numerator, f.denominator) * sp.pi
        c, s = sp.cos(th), sp.sin(th)
        if not (c.has(sp.cos, sp.sin) or s.has(sp.cos, sp.sin)):
            return c, s
    t = exact_number(math.tan(0.5 * angle))
    return (1 - t**2) / (1 + t**2), 2 * t / (1 + t**2)


def _rot_z(c, s) -> sp.Matrix:
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _rot_y(c, s) -> sp.Matrix:
    return sp.Matrix([[c, 0, s, 0], [0, 1, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])


def _rot_x(c, s) -> sp.Matrix:
    return sp.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _trans(x=0, y=0, z=0) -> sp.Matrix:
    return sp.Matrix([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])


def _exact_transform(T: np.ndarray) -> sp.Matrix:
    """A rigid transform (4×4 floats) as an exact SymPy matrix whose rotation is exactly
    orthogonal: its entries made exact if that keeps RRᵀ = 1 (0, ±1, √2/2, …), else the
    product R_z R_y R_x of its Z-Y-X angles, each from :func:`_cos_sin`."""
    T = np.asarray(T, dtype=float)
    R = sp.Matrix(3, 3, [exact_number(x) for x in T[:3, :3].ravel()])
    if not (R @ R.T - sp.eye(3)).expand().is_zero_matrix:
        Rn = T[:3, :3]
        b = math.asin(max(-1.0, min(1.0, -Rn[2, 0])))
        if abs(Rn[2, 0]) < 1.0 - 1e-12:
            a, c = math.atan2(Rn[1, 0], Rn[0, 0]), math.atan2(Rn[2, 1], Rn[2, 2])
        else:  # gimbal lock: R = R_z(a) R_y(±π/2), the x angle folded into a
            a, c = math.atan2(-Rn[0, 1], Rn[1, 1]), 0.0
        R = (_rot_z(*_cos_sin(a)) @ _rot_y(*_cos_sin(b)) @ _rot_x(*_cos_sin(c)))[:3, :3]
        err = float(np.max(np.abs(np.array(R.evalf(), dtype=float) - Rn)))
        if err > 1e-12:  # pragma: no cover - a non-rotation would fail model validation
            raise InputError(f"not a rotation matrix (exact form differs by {err:.3g})")
    out = sp.eye(4)
    out[:3, :3] = R
    for k in range(3):
        out[k, 3] = exact_number(T[k, 3])
    return out


# --------------------------------------------------------------------------------------------
# Parameters (numbers or symbols)


@dataclass
class _Params:
    """Turns model numbers into SymPy values: exact numbers, or named symbols whose model
    values are recorded in ``values`` (``symbolic``). Zeros stay 0 either way."""

    symbolic: bool
    values: dict = field(default_factory=dict)

    def get(self, x: float, name: str, positive: bool = False) -> sp.Expr:
        e = exact_number(x)
        if not self.symbolic or e == 0:
            return e
        s = sp.Symbol(name, positive=True) if positive else sp.Symbol(name, real=True)
        self.values[s] = float(x)
        return s


def _joint_factors(joint, i: int, P: _Params) -> tuple[sp.Matrix, sp.Matrix]:
    """(A, B) with ^{i-1}T_i = A · J(q_i) · B exactly (see hydroarm.model.model); DH lengths
    become symbols d_i, a_i with symbolic parameters."""
    prismatic = joint.type == "prismatic"
    if joint.convention in ("dh", "mdh"):
        p = joint.params
        d = P.get(p.get("d", 0.0), f"d_{i}")
        a = P.get(p.get("a", 0.0), f"a_{i}")
        Rz = _rot_z(*_cos_sin(float(p.get("theta", 0.0))))
        Rx = _rot_x(*_cos_sin(float(p.get("alpha", 0.0))))
        if joint.convention == "dh":
            if prismatic:
                return Rz @ _trans(z=d), _trans(x=a) @ Rx
            return Rz, _trans(z=d) @ _trans(x=a) @ Rx
        return Rx @ _trans(x=a) @ Rz @ _trans(z=d), sp.eye(4)
    return _exact_transform(joint.A), _exact_transform(joint.B)


def _joint_motion(q, prismatic: bool) -> sp.Matrix:
    return _trans(z=q) if prismatic else _rot_z(sp.cos(q), sp.sin(q))


# --------------------------------------------------------------------------------------------
# Simplification


def _simp(e: sp.Expr, on: bool, masses: Sequence[sp.Symbol] = ()) -> sp.Expr:
    """One entry expanded and, if ``on``, simplified: products of sines and cosines turned
    into sines and cosines of sums of joint angles (``fu.TR8``), a canonical form in which
    every cancellation happens (sin² + cos² = 1 included), then collected by those terms.
    With mass symbols (symbolic parameters), each coefficient is collected by mass, with
    factored coefficients: m_3 (a_3 + c_x3)²."""
    e = sp.expand(e)
    if not on or e.is_number:
        return e
    e = sp.expand(TR8(e))
    trig = sorted(e.atoms(sp.sin, sp.cos), key=sp.default_sort_key)
    if not masses:
        return sp.collect(e, trig) if trig else e
    parts = sp.collect(e, trig, evaluate=False) if trig else {sp.S.One: e}
    return sp.Add(*[k * sp.collect(v, list(masses), func=sp.factor) for k, v in parts.items()])


def _simp_matrix(A: sp.Matrix, on: bool) -> sp.Matrix:
    return A.applyfunc(lambda e: _simp(e, on))


# --------------------------------------------------------------------------------------------
# Results


@dataclass(frozen=True)
class NumericDynamics:
    """Numeric functions of a derivation (``sympy.lambdify``, common subexpressions
    eliminated, numpy): ``M(q)`` (n, n), ``C(q, qd)`` (n, n), ``G(q)`` (n,) and
    ``tau(q, qd, qdd)`` (n,), each for one state of (n,) arrays (rad, m; rad/s; rad/s²)."""

    dof: int
    M: Callable[[np.ndarray], np.ndarray]
    C: Callable[[np.ndarray, np.ndarray], np.ndarray]
    G: Callable[[np.ndarray], np.ndarray]
    tau: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class SymbolicDynamics:
    """The closed-form dynamics of a model (see the module docstring for the formulas).

    ``q``, ``qd``, ``qdd``: the joint symbols q1…qn, qd1…qdn, qdd1…qddn; ``M``, ``C`` (n×n)
    and ``G``, ``tau`` (n×1) immutable SymPy matrices in them; ``parameters``: the model
    value of each parameter symbol (empty unless derived with ``symbolic_parameters``);
    ``joint_types`` ("revolute" | "prismatic"), ``gravity`` (m/s², mounting frame), whether
    ``friction`` is in τ, whether the expressions were ``simplified`` and the derivation time
    ``seconds``.
    """

    model_name: str
    dof: int
    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    qdd: tuple[sp.Symbol, ...]
    M: sp.ImmutableMatrix
    C: sp.ImmutableMatrix
    G: sp.ImmutableMatrix
    tau: sp.ImmutableMatrix
    joint_types: tuple[str, ...]
    gravity: tuple[float, float, float]
    parameters: dict = field(default_factory=dict)
    friction: bool = False
    simplified: bool = True
    seconds: float = 0.0

    # ---- display -----------------------------------------------------------------------

    def symbol_names(self) -> dict:
        """LaTeX names of the joint symbols: θ_i (revolute) or q_i (prismatic), with dots."""
        out = {}
        for i, kind in enumerate(self.joint_types):
            base = r"\theta" if kind == "revolute" else "q"
            j = i + 1
            out[self.q[i]] = rf"{base}_{{{j}}}"
            out[self.qd[i]] = rf"\dot{{{base}}}_{{{j}}}"
            out[self.qdd[i]] = rf"\ddot{{{base}}}_{{{j}}}"
        return out

    def rounded(self, expr: sp.Expr, digits: int | None) -> sp.Expr:
        """``expr`` with its non-integer numbers as decimals of ``digits`` significant
        digits (None: exact; with symbolic parameters, always exact)."""
        if digits is None or self.parameters:
            return expr
        reps = {r: sp.Float(r, digits) for r in expr.atoms(sp.Rational) if not r.is_Integer}
        reps.update({r: sp.Float(r, digits) for r in expr.atoms(sp.Pow) if r.is_number})
        return expr.xreplace(reps)

    def entries(self) -> list[tuple[str, str, sp.Expr]]:
        """(name, LaTeX name, expression) of every entry shown: M_jk for j ≤ k (M is
        symmetric), every C_jk, G_j and τ_j (1-based)."""
        n = self.dof
        out = []
        for j in range(n):
            for k in range(j, n):
                out.append((f"M{j + 1}{k + 1}", f"M_{{{j + 1}{k + 1}}}", self.M[j, k]))
        for j in range(n):
            for k in range(n):
                out.append((f"C{j + 1}{k + 1}", f"C_{{{j + 1}{k + 1}}}", self.C[j, k]))
        for j in range(n):
            out.append((f"G{j + 1}", f"G_{{{j + 1}}}", self.G[j]))
        for j in range(n):
            out.append((f"tau{j + 1}", rf"\tau_{{{j + 1}}}", self.tau[j]))
        return out

    def latex(self, digits: int | None = 6) -> str:
        """LaTeX of M, C, G and τ, one ``align*`` environment per quantity, entry by entry
        (θ_i, θ̇_i, θ̈_i for revolute joints; q_i for prismatic ones). ``digits``: significant
        digits of the numbers (None: exact rationals)."""
        names = self.symbol_names()
        groups = {"M": [], "C": [], "G": [], "tau": []}
        for name, tex, e in self.entries():
            key = "tau" if name.startswith("tau") else name[0]
            body = sp.latex(self.rounded(e, digits), symbol_names=names)
            groups[key].append(f"  {tex} &= {body}")
        titles = {
            "M": "mass matrix M(q) (symmetric: the upper triangle)",
            "C": "Coriolis matrix C(q, qd), Christoffel symbols",
            "G": "gravity torques G(q)",
            "tau": "joint torques tau = M qdd + C qd + G",
        }
        parts = [f"% hydroarm: closed-form dynamics of model {self.model_name!r}, {self.dof} DOF"]
        for key, lines in groups.items():
            parts.append(f"% {titles[key]}")
            parts.append("\\begin{align*}\n" + " \\\\\n".join(lines) + "\n\\end{align*}")
        return "\n".join(parts) + "\n"

    def text(self, digits: int | None = 6) -> str:
        """Plain-text (SymPy str) listing of the entries, ``name = expression`` per line."""
        lines = [f"# {self.model_name}: {self.dof} DOF, closed-form rigid-body dynamics"]
        lines += [f"{name} = {sp.sstr(self.rounded(e, digits))}" for name, _, e in self.entries()]
        return "\n".join(lines) + "\n"

    def christoffel(self) -> sp.ImmutableDenseNDimArray:
        """The Christoffel symbols Γ_jkl = ∂C_jk/∂q̇_l (n×n×n), symmetric in k, l: the
        paper's D_jkl of eq. (21)-(22), corrected."""
        n = self.dof
        return sp.ImmutableDenseNDimArray(
            [
                [[sp.diff(self.C[j, k], self.qd[l]) for l in range(n)] for k in range(n)]
                for j in range(n)
            ]
        )

    # ---- numbers -----------------------------------------------------------------------

    def substituted(self, expr):
        """``expr`` with the parameter symbols replaced by the model's values."""
        if not self.parameters:
            return expr
        return expr.xreplace({s: sp.Float(v, 17) for s, v in self.parameters.items()})

    def numeric(self) -> NumericDynamics:
        """Numeric functions M(q), C(q, qd), G(q), tau(q, qd, qdd) (lambdify, cse, numpy)."""
        n = self.dof
        q, qd, qdd = list(self.q), list(self.qd), list(self.qdd)
        fM = sp.lambdify([q], self.substituted(self.M), modules="numpy", cse=True)
        fC = sp.lambdify([q, qd], self.substituted(self.C), modules="numpy", cse=True)
        fG = sp.lambdify([q], self.substituted(self.G), modules="numpy", cse=True)
        ft = sp.lambdify([q, qd, qdd], self.substituted(self.tau), modules="numpy", cse=True)

        def state(x, name: str) -> np.ndarray:
            a = np.asarray(x, dtype=float)
            if a.shape != (n,) or not np.all(np.isfinite(a)):
                raise InputError(f"{name} must be {n} finite numbers, got shape {a.shape}")
            return a

        def M(q):
            return np.asarray(fM(state(q, "q")), dtype=float).reshape(n, n)

        def C(q, qd):
            return np.asarray(fC(state(q, "q"), state(qd, "qd")), dtype=float).reshape(n, n)

        def G(q):
            return np.asarray(fG(state(q, "q")), dtype=float).reshape(n)

        def tau(q, qd, qdd):
            out = ft(state(q, "q"), state(qd, "qd"), state(qdd, "qdd"))
            return np.asarray(out, dtype=float).reshape(n)

        return NumericDynamics(dof=n, M=M, C=C, G=G, tau=tau)


# --------------------------------------------------------------------------------------------
# Derivation


def _gravity(gravity: Sequence[float], P: _Params) -> sp.Matrix:
    g = np.asarray(gravity, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)):
        raise InputError(f"gravity must be 3 finite numbers (m/s²), got {gravity!r}")
    norm = float(np.linalg.norm(g))
    if P.symbolic and norm > 0.0:
        gs = P.get(norm, "g", positive=True)
        return sp.Matrix([exact_number(x / norm) for x in g]) * gs
    return sp.Matrix([exact_number(x) for x in g])


def _inertia(model: Model, i: int, P: _Params) -> tuple[sp.Expr, sp.Matrix, sp.Matrix]:
    """(mass, CoM (3×1), inertia about the CoM (3×3)) of link i (payload merged)."""
    pk = model.packed
    j = i + 1
    m = P.get(pk.mass[i], f"m_{j}", positive=True)
    c = sp.Matrix([P.get(pk.com[i, k], f"c_{'xyz'[k]}{j}") for k in range(3)])
    Ic = pk.inertia_com[i]
    I = sp.zeros(3, 3)
    for a in range(3):
        for b in range(a, 3):
            ab = "xyz"[a] + "xyz"[b]
            I[a, b] = I[b, a] = P.get(0.5 * (Ic[a, b] + Ic[b, a]), f"I_{ab}{j}")
    return m, c, I


def derive_dynamics(
    model: Model | str,
    simplify: bool = True,
    gravity: Sequence[float] = (0.0, 0.0, -9.81),
    friction: bool = False,
    symbolic_parameters: bool = False,
) -> SymbolicDynamics:
    """The closed-form M(q), C(q, q̇), G(q) and τ of ``model`` (a Model, built-in name or
    model file; see the module docstring for the formulas).

    ``gravity`` (m/s²) is in the arm's mounting frame (the world for a fixed base at the
    origin, as hydroarm.inverse_dynamics with ``base=None``). ``simplify``: trigonometric
    simplification of every entry (compact expressions; the seed arm takes a few seconds).
    ``friction``: add b q̇ + F_c tanh(q̇/ε) to τ. ``symbolic_parameters``: keep the nonzero
    masses m_i, CoM coordinates c_xi…, inertias I_xxi…, DH lengths d_i, a_i, armatures Ia_i,
    friction b_i, Fc_i, eps_i and |g| as symbols (``parameters`` holds the model's values).
    """
    t0 = time.perf_counter()
    if isinstance(model, str):
        from hydroarm.model import load_model

        model = load_model(model)
    n = model.dof
    P = _Params(symbolic_parameters)
    q = sp.symbols(f"q1:{n + 1}", real=True)
    qd = sp.symbols(f"qd1:{n + 1}", real=True)
    qdd = sp.symbols(f"qdd1:{n + 1}", real=True)
    g = _gravity(gravity, P)
    kinds = tuple(jt.type for jt in model.joints)

    # kinematics: link frames T_i and joint axes z_j, base frame
    T = _exact_transform(model.base)
    frames, axes = [], []
    for i, jt in enumerate(model.joints):
        A, B = _joint_factors(jt, i + 1, P)
        F = T @ A  # joint frame before the motion: its z-axis is the joint axis
        axes.append(_simp_matrix(F[:3, 2], simplify))
        T = _simp_matrix(F @ _joint_motion(q[i], kinds[i] == "prismatic") @ B, simplify)
        frames.append(T)

    # mass matrix from the link Jacobians, and the potential energy
    M = sp.zeros(n, n)
    V = sp.Integer(0)
    masses = []  # mass symbols (symbolic parameters), to collect by
    for i in range(n):
        m, c, I = _inertia(model, i, P)
        if m.is_Symbol:
            masses.append(m)
        R, o = frames[i][:3, :3], frames[i][:3, 3]
        pc = R @ c + o
        Jv = _simp_matrix(pc.jacobian(q), simplify)
        Jw = sp.zeros(3, n)
        for j in range(i + 1):
            if kinds[j] == "revolute":
                Jw[:, j] = axes[j]
        Jw = _simp_matrix(R.T @ Jw, simplify)  # angular velocity in link-i axes
        M += m * (Jv.T @ Jv) + Jw.T @ I @ Jw
        V -= m * (g.T @ pc)[0, 0]
    for j in range(n):
        arm = model.joints[j].armature
        M[j, j] += P.get(arm, f"Ia_{j + 1}", positive=True)
    for j in range(n):
        for k in range(j, n):
            M[j, k] = _simp(M[j, k], simplify, masses)
            M[k, j] = M[j, k]

    # Christoffel symbols Γ_jkl = ½(∂_l M_jk + ∂_k M_jl − ∂_j M_kl), symmetric in k, l
    dM = [M.diff(q[l]) for l in range(n)]
    Gam = {}
    for j in range(n):
        for k in range(n):
            for l in range(k, n):
                e = (dM[l][j, k] + dM[k][j, l] - dM[j][k, l]) / 2
                Gam[j, k, l] = Gam[j, l, k] = _simp(e, simplify, masses)
    C = sp.zeros(n, n)
    for j in range(n):
        for k in range(n):
            C[j, k] = sum((Gam[j, k, l] * qd[l] for l in range(n)), sp.Integer(0))
    Gv = sp.Matrix([_simp(sp.diff(V, q[j]), simplify, masses) for j in range(n)])

    # τ as the paper's eq. (24)
    tau = sp.zeros(n, 1)
    for i in range(n):
        e = sum((M[i, j] * qdd[j] for j in range(n)), sp.Integer(0))
        for k in range(n):
            for l in range(k, n):
                if Gam[i, k, l] != 0:
                    e += (1 if k == l else 2) * Gam[i, k, l] * qd[k] * qd[l]
        e += Gv[i]
        if friction:
            jt = model.joints[i]
            b = P.get(jt.viscous, f"b_{i + 1}", positive=True)
            fc = P.get(jt.coulomb, f"Fc_{i + 1}", positive=True)
            eps = P.get(jt.epsilon, f"eps_{i + 1}", positive=True)
            e += b * qd[i] + fc * sp.tanh(qd[i] / eps)
        tau[i] = e
    return SymbolicDynamics(
        model_name=model.name,
        dof=n,
        q=tuple(q),
        qd=tuple(qd),
        qdd=tuple(qdd),
        M=sp.ImmutableMatrix(M),
        C=sp.ImmutableMatrix(C),
        G=sp.ImmutableMatrix(Gv),
        tau=sp.ImmutableMatrix(tau),
        joint_types=kinds,
        gravity=tuple(float(x) for x in gravity),
        parameters=dict(P.values),
        friction=friction,
        simplified=simplify,
        seconds=time.perf_counter() - t0,
    )
