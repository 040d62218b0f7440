"""Symbolic forward kinematics with SymPy (imported when called, never at ``import hydroarm``).

``link_transforms_symbolic(model)`` gives ^0T_i(q) as exact SymPy matrices: numbers of the model
become exact rationals (``nsimplify``), angles exact multiples of π where they are, so that
products of sines and cosines simplify. It is the kinematic basis of the paper's formulation
(eq. 17: ^0T_n = A_1 A_2 … A_n) and of the symbolic dynamics.
"""

from __future__ import annotations

from collections.abc import Sequence


def _exact(x: float):
    import sympy as sp

    x = float(x)
    if abs(x) < 1e-14:  # round-off of an exact zero (cos 90° = 6e-17)
        return sp.Integer(0)
    return sp.nsimplify(x, [sp.pi], tolerance=1e-12, rational=False)


def _rz(th):
    import sympy as sp

    c, s = sp.cos(th), sp.sin(th)
    return sp.Matrix([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _rx(al):
    import sympy as sp

    c, s = sp.cos(al), sp.sin(al)
    return sp.Matrix([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def _tz(d):
    import sympy as sp

    return sp.Matrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, d], [0, 0, 0, 1]])


def _tx(a):
    import sympy as sp

    return sp.Matrix([[1, 0, 0, a], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def _exact_matrix(T):
    import sympy as sp

    return sp.Matrix(4, 4, [_exact(x) for x in T.ravel()])


def joint_transform_symbolic(joint, q, params: dict | None = None):
    """^{i-1}T_i(q) of one joint as a SymPy matrix; ``params`` overrides DH values (symbols).

    DH joints are built from their parameters (d, a, alpha, theta); "origin" joints from the
    exact form of their constant matrices A and B.
    """
    p = {k: _exact(v) for k, v in joint.params.items() if k in ("d", "a", "alpha", "theta")}
    if params:
        p.update(params)
    prismatic = joint.type == "prismatic"
    if joint.convention == "dh":
        th = p["theta"] + (0 if prismatic else q)
        d = p["d"] + (q if prismatic else 0)
        return _rz(th) @ _tz(d) @ _tx(p["a"]) @ _rx(p["alpha"])
    if joint.convention == "mdh":
        th = p["theta"] + (0 if prismatic else q)
        d = p["d"] + (q if prismatic else 0)
        return _rx(p["alpha"]) @ _tx(p["a"]) @ _rz(th) @ _tz(d)
    J = _tz(q) if prismatic else _rz(q)
    return _exact_matrix(joint.A) @ J @ _exact_matrix(joint.B)


def link_transforms_symbolic(model, q: Sequence | None = None, params=None, tool=True):
    """(q symbols, [^0T_1 … ^0T_n], ^0T_tool) as SymPy matrices, simplified.

    ``q`` defaults to symbols q1..qn; ``params`` is an optional list (one dict per joint) of
    DH values to replace by symbols, e.g. ``[{"d": L0}, {"a": L1}, {"a": L2}]``.
    """
    import sympy as sp

    n = model.dof
    qs = list(q) if q is not None else list(sp.symbols(f"q1:{n + 1}", real=True))
    T = _exact_matrix(model.base)
    out = []
    for i, jt in enumerate(model.joints):
        T = T @ joint_transform_symbolic(jt, qs[i], params[i] if params else None)
        T = sp.simplify(T)
        out.append(T)
    T_tool = sp.simplify(T @ _exact_matrix(model.tool)) if tool else None
    return qs, out, T_tool
