"""A model in an environment as one flat buffer, and the per-call kernel entry points on it.

For per-call use from Python (a controller, an estimator, a real-time loop) the plant's
general entry points (plant/compiled.py rnea, aba) take the arm buffer and eight fluid arrays,
each unboxed on every call (what that costs: benchmarks/README.md). ``pack_model`` puts the arm
buffer AB and the fluid arrays into one float64 buffer MB, and ``aba_packed`` / ``rnea_packed``
take

    (MB, WS, q, qd, x, base, out)

with WS a scratch buffer from ``packed_workspace(MB)`` (like Pinocchio's ``Data``: one per
thread) and base a base row (hydroarm.base_row; ``plant.api.base_array``). ``unpack`` gives
the named views once per call (the ArmModel through ``arm_model(AB)``). No external wrenches;
joint friction as packed. The same numbers as forward_dynamics / inverse_dynamics
(tests/test_dynamics_packed.py). The Reynolds-range warnings are not issued here; the largest
Reynolds number met per segment is kept in the buffer (``unpack``).

MB layout: header (HEADER floats: version, n, segment rows, quadrature rows, table length, flow
length, friction flag, REMAX length) | AB (dynamics/arrays.py) | LH | SH | QP | TRE | TCD | ENV
| REMAX | FLOW (hydro/packing.py).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.arrays import arm_model, arm_model_size
from hydroarm.errors import InputError
from hydroarm.hydro.packing import ENV_LEN, LH_LEN, SH_LEN
from hydroarm.jit import jit, kernel, views
from hydroarm.plant.api import fluid_arrays
from hydroarm.plant.compiled import forward_state, inverse_state, plant_workspace, workspace_size
from hydroarm.spatial_nb import carve

#: MB's header: its length and the entries it names
HEADER = 8
H_VERSION, H_N, H_SEGMENTS, H_QUAD, H_TABLE, H_FLOW, H_FRICTION, H_REMAX = range(HEADER)
VERSION = 2.0


def pack_model(model, env=None, friction: bool = True) -> np.ndarray:
    """The flat buffer MB of ``model`` in ``env`` (an Environment or None: vacuum). Its REMAX
    part starts at zero and the kernels update it."""
    AB, (LH, SH, QP, TRE, TCD, ENV, REMAX, FLOW) = fluid_arrays(model, env)
    head = np.zeros(HEADER)
    head[H_VERSION] = VERSION
    head[H_N] = model.dof
    head[H_SEGMENTS] = SH.shape[0]
    head[H_QUAD] = QP.shape[0]
    head[H_TABLE] = TRE.size
    head[H_FLOW] = FLOW.size
    head[H_FRICTION] = float(friction)
    head[H_REMAX] = REMAX.size
    parts = [
        head,
        *(np.ravel(a).astype(float) for a in (AB, LH, SH, QP, TRE, TCD, ENV, REMAX, FLOW)),
    ]
    return np.concatenate(parts)


@kernel
def packed_links(MB):
    """n, the links of the arm MB packs."""
    return int(MB[H_N])


@kernel
def packed_segments(MB):
    """The length of MB's REMAX (one per segment, at least one)."""
    return int(MB[H_REMAX])


@views
def unpack(MB):
    """(AB, hyd, friction): views into MB (no copies); inlined into its caller
    (hydroarm.jit.views: in a kernel the views cost no reference counts)."""
    n, m, nq = int(MB[H_N]), int(MB[H_SEGMENTS]), int(MB[H_QUAD])
    nt, nf, nr = int(MB[H_TABLE]), int(MB[H_FLOW]), int(MB[H_REMAX])
    o = HEADER
    na = arm_model_size(n)
    AB = carve(MB, o, (na,))
    o += na
    LH = carve(MB, o, (n, LH_LEN))
    o += n * LH_LEN
    SH = carve(MB, o, (m, SH_LEN))
    o += m * SH_LEN
    QP = carve(MB, o, (nq, 2))
    o += 2 * nq
    TRE = carve(MB, o, (nt,))
    o += nt
    TCD = carve(MB, o, (nt,))
    o += nt
    ENV = carve(MB, o, (ENV_LEN,))
    o += ENV_LEN
    REMAX = carve(MB, o, (nr,))
    o += nr
    FLOW = carve(MB, o, (nf,))
    return AB, (LH, SH, QP, TRE, TCD, ENV, REMAX, FLOW), MB[H_FRICTION] != 0.0


def packed_workspace(MB: np.ndarray) -> np.ndarray:
    """A scratch buffer for aba_packed / rnea_packed on MB (reuse it across calls)."""
    if MB.ndim != 1 or MB.size < HEADER or MB[H_VERSION] != VERSION:
        raise InputError("not a hydroarm packed model buffer (use pack_model)")
    return np.empty(workspace_size(int(MB[H_N])))


@kernel
def packed_buffers(MB, WS, q, qd, x, base, out, inverse):
    """aba_packed's and rnea_packed's compiled body: q̈ = ABA (``inverse`` False) or τ = RNEA
    of (q, q̇, x) into ``out``."""
    AB, hyd, friction = unpack(MB)
    m = arm_model(AB)
    fl, d = plant_workspace(hyd, WS, m.parent.shape[0])
    # fext (d.f here) is never read: use_fext is False
    if inverse:
        inverse_state(m, fl, d, q, qd, x, base, d.f, np.bool_(False), friction, out)
    else:
        forward_state(m, fl, d, q, qd, x, base, d.f, np.bool_(False), friction, out)


@jit
def aba_packed(MB, WS, q, qd, tau, base, qdd):
    """qdd (n,) = forward dynamics for one state, every effect MB packs (module docstring)."""
    packed_buffers(MB, WS, q, qd, tau, base, qdd, False)


@jit
def rnea_packed(MB, WS, q, qd, qdd, base, tau):
    """tau (n,) = inverse dynamics for one state, every effect MB packs (module docstring)."""
    packed_buffers(MB, WS, q, qd, qdd, base, tau, True)
