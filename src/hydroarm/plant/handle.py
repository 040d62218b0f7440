"""A prepared dynamics handle: a model in an environment on a base, packed once.

``Dynamics(model, env=None, base=None)`` packs the model, its fluid and the base once (like
Pinocchio's ``(model, data)``) and then answers per call: ``inverse(q, qd, qdd)`` (RNEA),
``forward(q, qd, tau)`` (ABA), ``mass_matrix(q)`` (CRBA), ``gravity(q)`` and ``coriolis(q, qd)``,
each for one state (n,) or a batch (N, n) with the module functions' numbers, bit for bit.

One state of plain float arrays (C-contiguous, writable, float64, shape (n,)) takes the fast
path: one compiled call (``inverse_one``, ``forward_one``) that checks the inputs' lengths and
finiteness, computes, and reports in a status word whether the result is finite and whether a
drag correlation was used above its Reynolds range (``mass_matrix``: cheap NumPy checks, then
the batch CRBA on a batch of one). Anything else — a batch, a list, another dtype, external
wrenches, a non-finite entry, a non-finite result, a Reynolds warning — takes the general path
(``dynamics/api.py``'s validation and batch kernels), which names a bad argument in an
InputError and issues the warnings exactly as the module functions do. With a current
schedule or a moving base the base row is built for each ``t`` (``api.base_array``).

The module functions (``hydroarm.inverse_dynamics``, …) use a handle per (model, env, base),
kept on the model (``prepared``). A handle allocates its scratch per call inside the compiled
code (the workspace, and a copy of its fluid buffer, which holds the fluid stage's scratch and
REMAX), so one handle may serve several threads.
"""

from __future__ import annotations

import math

import numpy as np

from hydroarm.base_motion import as_base_motion
from hydroarm.base_row import B_T, BASE_LEN
from hydroarm.dynamics.arrays import arm_data, arm_links
from hydroarm.dynamics.crba import crba_batch as crba_batch_rigid
from hydroarm.hydro.fluid_arrays import fluid_model
from hydroarm.hydro.packing import field_mode
from hydroarm.jit import jit, kernel
from hydroarm.model.model import Model
from hydroarm.plant.api import _fext as fext_array
from hydroarm.plant.api import (
    _finish,
    _reynolds_limits,
    _warn_reynolds,
    as_environment,
    as_states,
    base_array,
    coriolis_matrix,
    fluid_arrays,
    static_environment,
)
from hydroarm.plant.compiled import (
    aba_batch,
    crba_batch,
    forward_state,
    inverse_state,
    rnea_batch,
    workspace_size,
)
from hydroarm.plant.packed import pack_model, packed_fluid_size, packed_links, unpack

#: status bits of the fast-path kernels (BAD_INPUT: a wrong length or a non-finite entry,
#: nothing computed)
BAD_INPUT, NONFINITE_RESULT, ABOVE_REYNOLDS_RANGE = 1, 2, 4
_F8 = np.dtype(np.float64)
#: numpy's flags an array needs for the kernels' one overload: C-contiguous, aligned, writeable
_PLAIN_FLAGS = np.empty(1).flags.num & 0x501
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
def same_length(n, a, b, c, d):
    """Whether the 1-D arrays a, b, c, d all have n entries."""
    return a.shape[0] == n and b.shape[0] == n and c.shape[0] == n and d.shape[0] == n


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


@kernel
def one_state_buffers(MB, WS, FB, b, limits, q, qd, x, base, t, friction, out, inverse, field):
    """inverse_one's and forward_one's compiled body on their buffers (WS the workspace, FB
    the call's own fluid buffer (its scratch and REMAX written), b the base row's scratch,
    ``field`` FB's field_switch): the checks, then τ = RNEA (``inverse``) or q̈ = ABA of
    (q, q̇, x) into ``out``; returns the status bits."""
    AB, FB0, _ = unpack(MB)
    for k in range(FB0.shape[0]):
        FB[k] = FB0[k]
    n = arm_links(AB)
    if not (same_length(n, q, qd, x, out) and math.isfinite(t)):
        return BAD_INPUT
    if not (all_finite(q) and all_finite(qd) and all_finite(x)):
        return BAD_INPUT
    base_at(base, t, b)
    fext = arm_data(WS, n).f  # never read: use_fext is False
    if inverse:
        inverse_state(AB, FB, WS, q, qd, x, b, fext, np.bool_(False), friction, out, field)
    else:
        forward_state(AB, FB, WS, q, qd, x, b, fext, np.bool_(False), friction, out, field)
    return prepared_status(out, fluid_model(FB).REMAX, limits)


@jit
def inverse_one(MB, limits, q, qd, qdd, base, t, friction, tau):
    """τ (n,) for one state on the packed buffer MB (plant/packed.py; its friction flag is
    ignored for ``friction``), the base row ``base`` at time ``t``; returns the status bits
    (BAD_INPUT: nothing computed). The stage's field path is compiled (one kernel for every
    handle: MB may pack any fluid)."""
    WS = np.empty(workspace_size(packed_links(MB)))
    FB = np.empty(packed_fluid_size(MB))
    b = np.empty(BASE_LEN)
    return one_state_buffers(MB, WS, FB, b, limits, q, qd, qdd, base, t, friction, tau, True,
                             np.bool_(True))  # fmt: skip


@jit
def forward_one(MB, limits, q, qd, tau, base, t, friction, qdd):
    """q̈ (n,) for one state on MB, as inverse_one; returns the status bits."""
    WS = np.empty(workspace_size(packed_links(MB)))
    FB = np.empty(packed_fluid_size(MB))
    b = np.empty(BASE_LEN)
    return one_state_buffers(MB, WS, FB, b, limits, q, qd, tau, base, t, friction, qdd, False,
                             np.bool_(True))  # fmt: skip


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
        self.AB, self._FB = fluid_arrays(model, self.env)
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
    def inverse(self, q, qd, qdd, t=0.0, *, friction=True, fext=None) -> np.ndarray:
        """Joint torques τ (n,) or (N, n) for the motion q, q̇, q̈ (inverse_dynamics)."""
        return self._inverse(q, qd, qdd, t, friction, fext, 4)

    def _inverse(self, q, qd, qdd, t, friction, fext, stacklevel: int) -> np.ndarray:
        names = ("q", "qd", "qdd")
        return self._solve(
            inverse_one, rnea_batch, names, q, qd, qdd, t, friction, fext, stacklevel
        )

    def forward(self, q, qd, tau, t=0.0, *, friction=True, fext=None) -> np.ndarray:
        """Joint accelerations q̈ (n,) or (N, n) under the torques τ (forward_dynamics)."""
        return self._forward(q, qd, tau, t, friction, fext, 4)

    def _forward(self, q, qd, tau, t, friction, fext, stacklevel: int) -> np.ndarray:
        names = ("q", "qd", "tau")
        return self._solve(forward_one, aba_batch, names, q, qd, tau, t, friction, fext, stacklevel)

    def _solve(self, one, batch, names, q, qd, x, t, friction, fext, stacklevel: int):
        """inverse's and forward's shared body: the single-state kernel ``one`` when it takes
        the call (plain float arrays (n,), a float t, no fext, a finite result in range), else
        the general checks and the batch kernel ``batch``; ``x`` is q̈ or τ, named ``names``."""
        if fext is None and isinstance(t, float):
            if one not in _SEALED:
                z = np.zeros(self.n)
                _seal(one, self._MB, self._limits, z, z, z, self._base_row(), 0.0, True, z)
            out = np.empty(self.n)
            row = self._row if self.steady else base_array(self.base, t, 1, self.env)[0]
            try:
                status = one(self._MB, self._limits, q, qd, x, row, t, bool(friction), out)
            except TypeError:  # not plain float arrays (n,): the general path converts them
                status = BAD_INPUT
            if status == 0:
                return out
        (Q, QD, X), single = as_states(self.model, list(zip(names, (q, qd, x), strict=True)))
        N = Q.shape[0]
        B = base_array(self.base, t, N, self.env)
        F, use = fext_array(self.model, fext, N, single)
        out = np.empty((N, self.n))
        FB = self._fresh_fluid()
        batch(self.AB, FB, Q, QD, X, B, F, use, bool(friction), out)
        _warn_reynolds(self.model, FB, stacklevel + 1)  # + this frame
        return _finish(out, single)

    def _base_row(self) -> np.ndarray:
        """The base row (BASE_LEN,) at t = 0."""
        return base_array(self.base, 0.0, 1, self.env)[0]

    def _fresh_fluid(self) -> np.ndarray:
        """A fresh copy of the fluid buffer FB (the stage writes its scratch and REMAX: one
        per call, so that the handle is thread-safe)."""
        return self._FB.copy()

    # ------------------------------------------------------------------ the rest
    def mass_matrix(self, q, t=0.0) -> np.ndarray:
        """Joint-space mass matrix M(q) (n, n) or (N, n, n), added mass included
        (mass_matrix)."""
        if (
            not self._field
            and type(q) is np.ndarray
            and q.dtype is _F8
            and q.shape == (self.n,)
            and q.flags.num & _PLAIN_FLAGS == _PLAIN_FLAGS
            and math.isfinite(q @ q)
        ):
            # the batch kernel on a batch of one (already compiled for the module functions)
            M = np.empty((1, self.n, self.n))
            crba_batch_rigid(self.AB, q[None], M)
            if math.isfinite(M.sum()):
                return M[0]
        (Q,), single = as_states(self.model, [("q", q)])
        N, n = Q.shape
        M = np.empty((N, n, n))
        if self._field:
            B = base_array(self.base, t, N, self.env)
            crba_batch(self.AB, self._fresh_fluid(), Q, B, M)
            return _finish(M, single)
        crba_batch_rigid(self.AB, Q, M)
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


#: the fast-path kernels already compiled (or loaded) for plain arrays and closed to others
_SEALED: set = set()


def _seal(kernel_, *args) -> None:
    """Compile (or load) the fast-path kernel ``kernel_`` for plain arrays (``args``), once per
    process, then let Numba compile no other overload of it: any other argument (a list, a
    float32, read-only or strided array, a batch) makes the call raise TypeError, and the
    handle takes the general path, which converts it. This spares the per-call Python checks
    of dtype, shape and flags (≈ 1.5 µs for three arrays); tests/test_dynamics_handle.py checks
    that Numba still works so. Done at a kernel's first use, so that a process calling only
    batches never loads it."""
    kernel_(*args)
    kernel_.disable_compile()
    _SEALED.add(kernel_)


#: handles kept per model (the most recently made first out when full)
CACHE_LEN = 16


_VALUE_TYPES = (np.ndarray, list, tuple)


def _key_of(x):
    """What identifies an ``env`` or ``base`` argument in the handle cache: None and preset
    names as they are, a pose (an array or nested lists) by its values, any other object (an
    Environment, a BaseMotion: immutable) by identity — the cache keeps the object, so its id
    stays its own; _UNKEYED if it cannot be a key."""
    if x is None or type(x) is str:
        return x
    if isinstance(x, _VALUE_TYPES):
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
