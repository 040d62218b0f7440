"""A model in an environment as one flat buffer, and the per-call kernel entry points on it.

For per-call use from Python (a controller, an estimator, a real-time loop) the kernels'
general entry points (rnea, aba) take the joint rows and eight fluid arrays, each unboxed on
every call (what that costs: benchmarks/README.md). ``pack_model`` puts the rows and
the fluid arrays into one float64 buffer MB, and ``aba_packed`` / ``rnea_packed`` take

    (MB, WS, q, qd, x, base, out)

with WS a scratch buffer from ``packed_workspace(MB)`` (like Pinocchio's ``Data``: one per
thread) and base a BASE_LEN array (dynamics/packing.py; ``dynamics.api.base_array``). No
external wrenches; joint friction as packed. The same numbers as forward_dynamics /
inverse_dynamics (tests/test_dynamics_packed.py). The Reynolds-range warnings are not issued
here; the largest Reynolds number met per segment is kept in the buffer (``unpack``).

MB layout: header (HEADER floats: version, n, segment rows, quadrature rows, table length, flow
length, friction flag, REMAX length) | rows (n, NCOL) | LH | SH | QP | TRE | TCD | ENV | REMAX
| FLOW (hydro/packing.py).
"""

from __future__ import annotations

import numpy as np

from hydroarm.dynamics.aba import aba_core, aba_views, aba_workspace_size
from hydroarm.dynamics.packing import NCOL
from hydroarm.dynamics.rnea import rnea_core, rnea_views, rnea_workspace_size
from hydroarm.errors import InputError
from hydroarm.hydro.packing import ENV_LEN, LH_LEN, SH_LEN, hydro_arrays, hydro_rows
from hydroarm.jit import jit
from hydroarm.spatial_nb import view2

HEADER = 8
VERSION = 1.0


def pack_model(model, env=None, friction: bool = True) -> np.ndarray:
    """The flat buffer MB of ``model`` in ``env`` (an Environment or None: vacuum). Its REMAX
    part starts at zero and the kernels update it."""
    rows = hydro_rows(model, env)
    LH, SH, QP, TRE, TCD, ENV, REMAX, FLOW = hydro_arrays(model, env)
    head = [VERSION, rows.shape[0], SH.shape[0], QP.shape[0], TRE.size, FLOW.size,
            float(friction), REMAX.size]  # fmt: skip
    parts = [np.asarray(head, dtype=float)]
    parts += [np.ravel(a).astype(float) for a in (rows, LH, SH, QP, TRE, TCD, ENV, REMAX, FLOW)]
    return np.concatenate(parts)


@jit
def unpack(MB):
    """(rows, hyd, friction): views into MB (no copies)."""
    n, m, nq, nt, nf, nr = int(MB[1]), int(MB[2]), int(MB[3]), int(MB[4]), int(MB[5]), int(MB[7])
    o = HEADER
    rows = view2(MB, o, n, NCOL)
    o += n * NCOL
    LH = view2(MB, o, n, LH_LEN)
    o += n * LH_LEN
    SH = view2(MB, o, m, SH_LEN)
    o += m * SH_LEN
    QP = view2(MB, o, nq, 2)
    o += 2 * nq
    TRE = MB[o : o + nt]
    o += nt
    TCD = MB[o : o + nt]
    o += nt
    ENV = MB[o : o + ENV_LEN]
    o += ENV_LEN
    REMAX = MB[o : o + nr]
    o += nr
    FLOW = MB[o : o + nf]
    return rows, (LH, SH, QP, TRE, TCD, ENV, REMAX, FLOW), MB[6] != 0.0


@jit
def _workspace_size(n):
    return max(aba_workspace_size(n), rnea_workspace_size(n))


def packed_workspace(MB: np.ndarray) -> np.ndarray:
    """A scratch buffer for aba_packed / rnea_packed on MB (reuse it across calls)."""
    if MB.ndim != 1 or MB.size < HEADER or MB[0] != VERSION:
        raise InputError("not a hydroarm packed model buffer (use pack_model)")
    return np.empty(_workspace_size(int(MB[1])))


@jit
def aba_packed(MB, WS, q, qd, tau, base, qdd):
    """qdd (n,) = forward dynamics for one state, every effect MB packs (module docstring)."""
    rows, hyd, friction = unpack(MB)
    ws = aba_views(WS, rows.shape[0])
    # fext (V here) is never read: use_fext is False
    aba_core(rows, q, qd, tau, base, ws[2], False, friction, hyd, qdd, ws)


@jit
def rnea_packed(MB, WS, q, qd, qdd, base, tau):
    """tau (n,) = inverse dynamics for one state, every effect MB packs (module docstring)."""
    rows, hyd, friction = unpack(MB)
    n = rows.shape[0]
    F, Rs, ps, W, FL = rnea_views(WS, n)
    # fext (F here) is never read: use_fext is False
    rnea_core(rows, q, qd, qdd, base, F, False, friction, hyd, tau, F, Rs, ps, W, FL)
