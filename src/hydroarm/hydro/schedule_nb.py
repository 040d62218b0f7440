"""Compiled current schedule for the dynamics kernels (Numba, allocation-free).

Get the arrays once per call with ``schedule_arrays(env)``, then evaluate inside a kernel::

    times, scale = schedule_arrays(env)
    current_at(env.current, times, scale, t, u_c, du_c)

Imports Numba: import this module only from compiled code paths, never from ``hydroarm``'s
top level.
"""

from __future__ import annotations

import numba as nb

from hydroarm.hydro.environment import schedule_arrays

jit = nb.njit(cache=True, nogil=True)

__all__ = ["current_at", "schedule_arrays"]


@jit
def current_at(current, times, scale, t, out_u, out_du):
    """Write the current velocity (m/s) and acceleration (m/s²) at time ``t`` (s) into
    ``out_u`` (3,) and ``out_du`` (3,): ``current * scale(t)`` and ``current * scale'(t)`` for
    the piecewise-linear schedule ``(times (k,), scale (k,))``, held constant beyond its ends;
    at a breakpoint the right-hand slope. A NaN ``t`` gives a NaN velocity."""
    k = times.shape[0]
    if t != t:
        s = t
        ds = t
    elif k == 1 or t < times[0]:
        s = scale[0]
        ds = 0.0
    elif t >= times[k - 1]:
        s = scale[k - 1]
        ds = 0.0
    else:
        lo = 0
        hi = k - 1
        while hi - lo > 1:  # times[lo] <= t < times[hi]
            mid = (lo + hi) // 2
            if times[mid] <= t:
                lo = mid
            else:
                hi = mid
        h = times[lo + 1] - times[lo]
        d = scale[lo + 1] - scale[lo]
        s = scale[lo] + ((t - times[lo]) / h) * d
        ds = d / h
    for j in range(3):
        out_u[j] = current[j] * s
        out_du[j] = current[j] * ds
