"""A prepared dynamics handle: a model in an environment on a base, packed once.

``Dynamics(model, env=None, base=None)`` packs the model, its fluid and the base once (like
Pinocchio's ``(model, data)``) and then answers per call: ``inverse(q, qd, qdd)`` (RNEA),
``forward(q, qd, tau)`` (ABA), ``mass_matrix(q)`` (CRBA), ``gravity(q)`` and ``coriolis(q, qd)``,
each for one state (n,) or a batch (N, n) with the module functions' numbers, bit for bit.

One state of plain float arrays (C-contiguous, writable, float64, shape (n,)) takes the fast
path: one compiled call (``inverse_one``, ``forward_one``, ``mass_one``) that checks the inputs'
finiteness, computes, and reports in a status word whether the result is finite and whether a
drag correlation was used above its Reynolds range. Anything else — a batch, a list, another
dtype, external wrenches, a time-varying current or base motion (the base row is then built
for ``t``), a non-finite entry, a non-finite result, a Reynolds warning — takes the general path
(``dynamics/api.py``'s validation and batch kernels), which names a bad argument in an
InputError and issues the warnings exactly as the module functions do.

The module functions (``hydroarm.inverse_dynamics``, …) use a handle per (model, env, base),
kept on the model (``prepared``). A handle allocates its scratch per call inside the compiled
code, so one handle may serve several threads.
"""

from __future__ import annotations

import math

import numpy as np

from hydroarm.base_motion import as_base_motion
from hydroarm.dynamics.aba import aba_batch, aba_core, aba_views, aba_workspace_size
from hydroarm.dynamics.api import _fext as fext_array
from hydroarm.dynamics.api import (
    _finish,
    _reynolds_limits,
    _warn_reynolds,
    _wet_added_mass,
    as_environment,
    as_states,
    base_array,
    coriolis_matrix,
    fluid_arrays,
    static_environment,
)
from hydroarm.dynamics.crba import crba, crba_batch, crba_core
from hydroarm.dynamics.packed import pack_model, unpack
from hydroarm.dynamics.packing import B_T, BASE_LEN, COL_I
from hydroarm.dynamics.rnea import rnea_batch, rnea_core, rnea_views, rnea_workspace_size
from hydroarm.dynamics.spatial_nb import jit, kernel
from hydroarm.hydro.packing import field_mode
from hydroarm.model.model import Model

#: status bits of the fast-path kernels
NONFINITE_INPUT, NONFINITE_RESULT, ABOVE_REYNOLDS_RANGE = 1, 2, 4
#: numpy's flag bits a fast-path array needs: C-contiguous, aligned, writeable (Numba compiles
#: another overload for any other kind, so those go through the general path's conversion)
_PLAIN_MASK = 0x501
_PLAIN = np.empty(1).flags.num & _PLAIN_MASK
_F8 = np.dtype(np.float64)
_ARRAY = np.ndarray
#: the cache key part of an argument that cannot be a key (such handles are not kept)
_UNKEYED = object()


@kernel
def all_finite(x):
    """Whether every entry of the 1-D array ``x`` is finite."""
    for k in range(x.shape[0]):  # noqa: SIM110 (a loop with an early exit compiles flat)
        if not math.isfinite(x[k]):
            return False
    return True


@kernel
def prepared_status(out, remax, limits):
    """The status bits after a call: NONFINITE_RESULT if ``out`` (1-D) holds a non-finite
    entry, ABOVE_REYNOLDS_RANGE if a segment's largest Reynolds number ``remax`` exceeds its
    correlation's range ``limits``."""
    s = 0
    if not all_finite(out):
        s |= NONFINITE_RESULT
    for k in range(remax.shape[0]):
        if remax[k] > limits[k]:
            s |= ABOVE_REYNOLDS_RANGE
            break
    return s


@kernel
def base_at(base, t, out):
    """out = the base row ``base`` (BASE_LEN,) at time ``t`` (its time entry set)."""
    for k in range(BASE_LEN):
        out[k] = base[k]
    out[B_T] = t


@jit
def inverse_one(MB, limits, q, qd, qdd, base, t, friction, tau):
    """τ (n,) for one state on the packed buffer MB (dynamics/packed.py; its friction flag is
    ignored for ``friction``), the base row ``base`` at time ``t``; returns the status bits
    (NONFINITE_INPUT: nothing computed)."""
    if not (all_finite(q) and all_finite(qd) and all_finite(qdd) and math.isfinite(t)):
        return NONFINITE_INPUT
    rows, hyd, _ = unpack(MB)
    n = rows.shape[0]
    F, Rs, ps, W, FL = rnea_views(np.empty(rnea_workspace_size(n)), n)
    remax = np.zeros(hyd[6].shape[0])
    b = np.empty(BASE_LEN)
    base_at(base, t, b)
    h = (hyd[0], hyd[1], hyd[2], hyd[3], hyd[4], hyd[5], remax, hyd[7])
    # fext (F here) is never read: use_fext is False
    rnea_core(rows, q, qd, qdd, b, F, False, friction, h, tau, F, Rs, ps, W, FL)
    return prepared_status(tau, remax, limits)


@jit
def forward_one(MB, limits, q, qd, tau, base, t, friction, qdd):
    """q̈ (n,) for one state on MB, as inverse_one; returns the status bits."""
    if not (all_finite(q) and all_finite(qd) and all_finite(tau) and math.isfinite(t)):
        return NONFINITE_INPUT
    rows, hyd, _ = unpack(MB)
    n = rows.shape[0]
    ws = aba_views(np.empty(aba_workspace_size(n)), n)
    remax = np.zeros(hyd[6].shape[0])
    b = np.empty(BASE_LEN)
    base_at(base, t, b)
    h = (hyd[0], hyd[1], hyd[2], hyd[3], hyd[4], hyd[5], remax, hyd[7])
    # fext (V here) is never read: use_fext is False
    aba_core(rows, q, qd, tau, b, ws[2], False, friction, h, qdd, ws)
    return prepared_status(qdd, remax, limits)


@jit
def mass_one(rows, q, M):
    """M (n, n) for one configuration (CRBA on ``rows``); returns the status bits."""
    if not all_finite(q):
        return NONFINITE_INPUT
    n = rows.shape[0]
    crba_core(
        rows, q, M, np.empty((n, 6, 6)), np.empty((n, 3, 3)), np.empty((n, 3)), np.empty((3, 6, 6))
    )
    for i in range(n):
        if not all_finite(M[i]):
            return NONFINITE_RESULT
    return 0


class Dynamics:
    """``model`` (a Model or a built-in name) in ``env`` (None: vacuum with standard gravity;
    an Environment; a preset name) on ``base`` (None: fixed at the world origin; a 4×4 pose; a
    BaseMotion), packed once for per-call use (module docstring).

    Methods take one state (n,) or a batch (N, n) and the time ``t`` (s; a scalar, or (N,) for
    a batch) at which the base motion and the flow are read, and return what the module
    functions of the same name return: ``inverse`` τ, ``forward`` q̈, ``mass_matrix`` M,
    ``gravity`` G, ``coriolis`` C. ``friction`` and ``fext`` are as for inverse_dynamics.
    """

    def __init__(self, model, env=None, base=None):
        if not isinstance(model, Model):
            from hydroarm.model.loader import load_model

            model = load_model(model)
        self.model = model
        self.env = as_environment(env)
        self.base = as_base_motion(base)
        self.n = model.dof
        self._one = (self.n,)
        self.rows, self._hyd = fluid_arrays(model, self.env)
        self._MB = pack_model(model, self.env)
        self._limits = np.array(model.derived("hydro.re_limits", _reynolds_limits), dtype=float)
        self._field = field_mode(self.env)
        env = self.env
        scheduled = (
            env is not None
            and env.density > 0
            and env.has_current
            and env.current_schedule is not None
        )
        #: the base row does not depend on t but through its time entry
        self.steady = not self.base.moving and not scheduled
        self._row = base_array(self.base, 0.0, 1, env)[0] if self.steady else None
        self._static = None

    def __repr__(self) -> str:
        env = "vacuum" if self.env is None else (self.env.name or "custom")
        return f"Dynamics({self.model.name!r}, env={env!r}, steady={self.steady})"

    # ------------------------------------------------------------------ the fast path
    def _plain(self, a) -> bool:
        return (
            type(a) is np.ndarray
            and a.dtype is _F8
            and a.shape == self._one
            and a.flags.num & _PLAIN_MASK == _PLAIN
        )

    def inverse(self, q, qd, qdd, t=0.0, *, friction=True, fext=None) -> np.ndarray:
        """Joint torques τ (n,) or (N, n) for the motion q, q̇, q̈ (inverse_dynamics)."""
        return self._inverse(q, qd, qdd, t, friction, fext, 4)

    def _inverse(self, q, qd, qdd, t, friction, fext, stacklevel: int) -> np.ndarray:
        one = self._one
        if (
            type(q) is _ARRAY
            and type(qd) is _ARRAY
            and type(qdd) is _ARRAY
            and q.shape == one
            and qd.shape == one
            and qdd.shape == one
            and q.dtype is _F8
            and qd.dtype is _F8
            and qdd.dtype is _F8
            and q.flags.num & _PLAIN_MASK == _PLAIN
            and qd.flags.num & _PLAIN_MASK == _PLAIN
            and qdd.flags.num & _PLAIN_MASK == _PLAIN
            and type(t) is float
            and fext is None
            and self.steady
        ):
            tau = np.empty(self.n)
            status = inverse_one(
                self._MB, self._limits, q, qd, qdd, self._row, t, bool(friction), tau
            )
            if status == 0:
                return tau
        (Q, QD, QDD), single = as_states(self.model, [("q", q), ("qd", qd), ("qdd", qdd)])
        N = Q.shape[0]
        B = base_array(self.base, t, N, self.env)
        F, use = fext_array(self.model, fext, N, single)
        tau = np.empty((N, self.n))
        hyd = self._fresh_hyd()
        rnea_batch(self.rows, Q, QD, QDD, B, F, use, bool(friction), hyd, tau)
        _warn_reynolds(self.model, hyd, stacklevel)
        return _finish(tau, single)

    def forward(self, q, qd, tau, t=0.0, *, friction=True, fext=None) -> np.ndarray:
        """Joint accelerations q̈ (n,) or (N, n) under the torques τ (forward_dynamics)."""
        return self._forward(q, qd, tau, t, friction, fext, 4)

    def _forward(self, q, qd, tau, t, friction, fext, stacklevel: int) -> np.ndarray:
        one = self._one
        if (
            type(q) is _ARRAY
            and type(qd) is _ARRAY
            and type(tau) is _ARRAY
            and q.shape == one
            and qd.shape == one
            and tau.shape == one
            and q.dtype is _F8
            and qd.dtype is _F8
            and tau.dtype is _F8
            and q.flags.num & _PLAIN_MASK == _PLAIN
            and qd.flags.num & _PLAIN_MASK == _PLAIN
            and tau.flags.num & _PLAIN_MASK == _PLAIN
            and type(t) is float
            and fext is None
            and self.steady
        ):
            qdd = np.empty(self.n)
            status = forward_one(
                self._MB, self._limits, q, qd, tau, self._row, t, bool(friction), qdd
            )
            if status == 0:
                return qdd
        (Q, QD, TAU), single = as_states(self.model, [("q", q), ("qd", qd), ("tau", tau)])
        N = Q.shape[0]
        B = base_array(self.base, t, N, self.env)
        F, use = fext_array(self.model, fext, N, single)
        qdd = np.empty((N, self.n))
        hyd = self._fresh_hyd()
        aba_batch(self.rows, Q, QD, TAU, B, F, use, bool(friction), hyd, qdd)
        _warn_reynolds(self.model, hyd, stacklevel)
        return _finish(qdd, single)

    def _fresh_hyd(self) -> tuple:
        """The packed fluid with a fresh REMAX (the kernels write it; one per call)."""
        h = self._hyd
        return (h[0], h[1], h[2], h[3], h[4], h[5], np.zeros(h[6].shape[0]), h[7])

    # ------------------------------------------------------------------ the rest
    def mass_matrix(self, q, t=0.0) -> np.ndarray:
        """Joint-space mass matrix M(q) (n, n) or (N, n, n), added mass included
        (mass_matrix)."""
        if not self._field and self._plain(q):
            M = np.empty((self.n, self.n))
            if mass_one(self.rows, q, M) == 0:
                return M
        (Q,), single = as_states(self.model, [("q", q)])
        N, n = Q.shape
        M = np.empty((N, n, n))
        if self._field:
            DM = _wet_added_mass(self.model, self.env, self.rows, self._hyd, Q, self.base, t)
            for k in range(N):
                rk = self.rows.copy()
                rk[:, COL_I : COL_I + 36] += DM[k].reshape(n, 36)
                crba(rk, Q[k], M[k])
            return _finish(M, single)
        crba_batch(self.rows, Q, M)
        return _finish(M, single)

    def gravity(self, q, t=0.0) -> np.ndarray:
        """Torques G(q) (n,) or (N, n) that hold the arm still against gravity and buoyancy
        (gravity_torque): the still-water inverse dynamics at rest, base pose at ``t``."""
        if self.base.moving:
            static = Dynamics(self.model, static_environment(self.env), self._pose(t))
        else:
            if self._static is None:
                self._static = Dynamics(self.model, static_environment(self.env), self._pose(0.0))
            static = self._static
        (Q,), single = as_states(self.model, [("q", q)])
        Z = np.zeros_like(Q)
        if single:
            return static._inverse(Q[0], Z[0], Z[0], 0.0, False, None, 4)
        return static._inverse(Q, Z, Z, 0.0, False, None, 4)

    def _pose(self, t) -> np.ndarray:
        return self.base.state(float(t)).pose

    def coriolis(self, q, qd, t=0.0) -> np.ndarray:
        """Coriolis matrix C(q, q̇) (n, n) or (N, n, n), Ṁ − 2C skew (coriolis_matrix)."""
        return coriolis_matrix(self.model, q, qd, env=self.env, base=self.base, t=t)


#: handles kept per model (the most recently made first out when full)
CACHE_LEN = 16


def _key_of(x):
    """What identifies an ``env`` or ``base`` argument in the handle cache: None and preset
    names as they are, a pose (an array or nested lists) by its values, any other object (an
    Environment, a BaseMotion: immutable) by identity — the cache keeps the object, so its id
    stays its own; _UNKEYED if it cannot be a key."""
    if x is None or type(x) is str:
        return x
    if isinstance(x, np.ndarray | list | tuple):
        try:
            a = np.asarray(x, dtype=float)
        except (TypeError, ValueError):
            return _UNKEYED
        return ("values", a.shape, a.tobytes())
    return id(x)


def _new_cache(model: Model) -> dict:
    return {}


def prepared(model: Model, env=None, base=None) -> Dynamics:
    """The Dynamics handle of ``model`` in ``env`` on ``base``, made once and kept on the
    model (at most CACHE_LEN per model)."""
    cache = model.derived("dynamics.handles", _new_cache)
    key = (_key_of(env), _key_of(base))
    hit = cache.get(key)
    if hit is not None:
        return hit[0]
    dyn = Dynamics(model, env, base)
    if _UNKEYED not in key:
        if len(cache) >= CACHE_LEN:
            cache.pop(next(iter(cache)))
        cache[key] = (dyn, env, base)  # env and base kept: their ids stay unique
    return dyn
