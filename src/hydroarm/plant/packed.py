"""A model in an environment as one flat buffer, and the per-call kernel entry points on it.

For per-call use from Python (a controller, an estimator, a real-time loop) the plant's
general entry points (plant/compiled.py rnea, aba) take the arm buffer AB and the fluid buffer
FB, each unboxed on every call (what that costs: benchmarks/README.md). ``pack_model`` puts
both into one float64 buffer MB, and ``aba_packed`` / ``rnea_packed`` take

    (MB, WS, q, qd, x, base, out)

with WS a scratch buffer from ``packed_workspace(MB)`` and base a base row (hydroarm.base_row;
``plant.api.base_array``). MB holds the fluid stage's scratch and the largest Reynolds number
met per segment (REMAX, FB's; the kernels write both): like WS, one MB per thread. ``unpack``
gives AB and FB, views into MB; the plant's kernels carve their named views from them. No
external wrenches; joint friction as packed. The same numbers as forward_dynamics /
inverse_dynamics (tests/test_dynamics_packed.py). The Reynolds-range warnings are not issued
here.

MB layout: header (HEADER floats: version, n, AB length, FB length, friction flag) | AB
(dynamics/arrays.py pack_arm) | FB (hydro/fluid_arrays.py pack_fluid).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.arrays import arm_data, arm_links
from hydroarm.errors import InputError
from hydroarm.jit import jit, kernel, views
from hydroarm.plant.api import fluid_arrays
from hydroarm.plant.compiled import forward_state, inverse_state, workspace_size
from hydroarm.spatial_nb import carve

#: MB's header: its length and the entries it names
HEADER = 5
H_VERSION, H_N, H_ARM, H_FLUID, H_FRICTION = range(HEADER)
VERSION = 3.0


def pack_model(model, env=None, friction: bool = True) -> np.ndarray:
    """The flat buffer MB of ``model`` in ``env`` (an Environment or None: vacuum), a fresh
    one per call (module docstring: one per thread). Its REMAX starts at zero and the kernels
    update it."""
    AB, FB = fluid_arrays(model, env)
    head = np.zeros(HEADER)
    head[H_VERSION] = VERSION
    head[H_N] = model.dof
    head[H_ARM] = AB.size
    head[H_FLUID] = FB.size
    head[H_FRICTION] = float(friction)
    return np.concatenate([head, AB, FB])


@kernel
def packed_links(MB):
    """n, the links of the arm MB packs."""
    return int(MB[H_N])


@kernel
def packed_fluid_size(MB):
    """The length of MB's fluid buffer FB."""
    return int(MB[H_FLUID])


@views
def unpack(MB):
    """(AB, FB, friction): views into MB (no copies); inlined into its caller
    (hydroarm.jit.views: in a kernel the views cost no reference counts)."""
    na = int(MB[H_ARM])
    AB = carve(MB, HEADER, (na,))
    FB = carve(MB, HEADER + na, (int(MB[H_FLUID]),))
    return AB, FB, MB[H_FRICTION] != 0.0


def packed_fluid(MB: np.ndarray) -> np.ndarray:
    """MB's fluid buffer FB, a view (hydro/fluid_arrays.py: ``remax(packed_fluid(MB))`` is
    what the kernels recorded)."""
    na = int(MB[H_ARM])
    return MB[HEADER + na : HEADER + na + int(MB[H_FLUID])]


def packed_workspace(MB: np.ndarray) -> np.ndarray:
    """A scratch buffer for aba_packed / rnea_packed on MB (reuse it across calls)."""
    if MB.ndim != 1 or MB.size < HEADER or MB[H_VERSION] != VERSION:
        raise InputError("not a hydroarm packed model buffer (use pack_model)")
    return np.empty(workspace_size(int(MB[H_N])))


@kernel
def packed_buffers(MB, WS, q, qd, x, base, out, inverse):
    """aba_packed's and rnea_packed's compiled body: q̈ = ABA (``inverse`` False) or τ = RNEA
    of (q, q̇, x) into ``out`` (the stage's field path compiled: MB may pack any fluid)."""
    AB, FB, friction = unpack(MB)
    fext = arm_data(WS, arm_links(AB)).f  # never read: use_fext is False
    if inverse:
        inverse_state(AB, FB, WS, q, qd, x, base, fext, np.bool_(False), friction, out,
                      np.bool_(True))  # fmt: skip
    else:
        forward_state(AB, FB, WS, q, qd, x, base, fext, np.bool_(False), friction, out,
                      np.bool_(True))  # fmt: skip


@jit
def aba_packed(MB, WS, q, qd, tau, base, qdd):
    """qdd (n,) = forward dynamics for one state, every effect MB packs (module docstring)."""
    packed_buffers(MB, WS, q, qd, tau, base, qdd, False)


@jit
def rnea_packed(MB, WS, q, qd, qdd, base, tau):
    """tau (n,) = inverse dynamics for one state, every effect MB packs (module docstring)."""
    packed_buffers(MB, WS, q, qd, qdd, base, tau, True)
