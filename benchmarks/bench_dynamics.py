"""Rigid-body dynamics: hydroarm's compiled RNEA, CRBA, ABA against Pinocchio, side by side.

Run: ``python benchmarks/bench_dynamics.py``. Arms: the seed arm and random standard-DH
revolute chains of 6, 12 and 30 joints. Reported, as µs and as ratios hydroarm / Pinocchio:

- the rigid-body kernel entry points per call (rnea_rigid, crba, aba_rigid: the arm packed
  once, dynamics/arrays.py pack_arm, no validation; the compiled overload resolved once,
  common.resolved) against pin.rnea, pin.crba, pin.aba called from Python (targets: ≤ 3×),
  and the same through Numba's dispatcher;
- batched inverse dynamics, N = 1000 states, per sample against pin.rnea per call (≤ 1.6×);
- the public functions (validation and allocation on top) per call;
- the paper's Lagrange formulation per call, to show its growth with n beside RNEA's.
"""

from __future__ import annotations

import numpy as np

import hydroarm
from common import per_call, pinocchio_model, report, resolved
from hydroarm.base_row import B_G, BASE_LEN
from hydroarm.dynamics.aba import aba_batch_rigid, aba_rigid
from hydroarm.dynamics.arrays import pack_arm
from hydroarm.dynamics.crba import crba
from hydroarm.dynamics.rnea import rnea_batch_rigid, rnea_rigid
from hydroarm.model.random import random_model

N_BATCH = 1000


def arms():
    return [hydroarm.load_model("seed")] + [
        random_model(n, seed=n, convention="dh", prismatic=0.0) for n in (6, 12, 30)
    ]


def main() -> None:
    import pinocchio as pin

    kernel_rows_out, public_rows, growth, dispatch_rows = [], [], [], []
    for arm in [arms()[0]] + arms():  # the first arm twice: the first pass warms up
        n = arm.dof
        rng = np.random.default_rng(0)
        q, qd, qdd = rng.uniform(-1, 1, (3, n))
        Q, QD, QDD = rng.uniform(-1, 1, (3, N_BATCH, n))
        rows = pack_arm(arm)
        base = np.zeros(BASE_LEN)
        base[B_G : B_G + 3] = [0.0, 0.0, -9.81]
        fext = np.zeros((n, 6))
        tau, M, a = np.empty(n), np.empty((n, n)), np.empty(n)
        BASE = np.tile(base, (N_BATCH, 1))
        FEXT = np.zeros((N_BATCH, n, 6))
        TAU = np.empty((N_BATCH, n))
        pm, pd = pinocchio_model(arm)
        # same numbers first
        rnea_rigid(rows, q, qd, qdd, base, fext, False, False, tau)
        assert np.allclose(tau, pin.rnea(pm, pd, q, qd, qdd), atol=1e-9 * max(1, abs(tau).max()))
        aba_rigid(rows, q, qd, tau, base, fext, False, False, a)
        crba(rows, q, M)
        rnea_batch_rigid(rows, Q, QD, QDD, BASE, FEXT, False, False, TAU)
        aba_batch_rigid(rows, Q, QD, TAU, BASE, FEXT, False, False, np.empty((N_BATCH, n)))

        rnea_args = (rows, q, qd, qdd, base, fext, False, False, tau)
        aba_args = (rows, q, qd, tau, base, fext, False, False, a)
        rnea_e, crba_e, aba_e = (
            resolved(rnea_rigid, *rnea_args),
            resolved(crba, rows, q, M),
            resolved(aba_rigid, *aba_args),
        )
        t_rnea = per_call(lambda: rnea_e(*rnea_args))
        t_crba = per_call(lambda: crba_e(rows, q, M))
        t_aba = per_call(lambda: aba_e(*aba_args))
        dispatch_rows.append(
            (
                arm.name,
                n,
                per_call(lambda: rnea_rigid(*rnea_args)) * 1e6,
                per_call(lambda: crba(rows, q, M)) * 1e6,
                per_call(lambda: aba_rigid(*aba_args)) * 1e6,
            )
        )
        t_batch = (
            per_call(
                lambda: rnea_batch_rigid(rows, Q, QD, QDD, BASE, FEXT, False, False, TAU),
                min_time=0.5,
            )
            / N_BATCH
        )
        p_rnea = per_call(lambda: pin.rnea(pm, pd, q, qd, qdd))
        p_crba = per_call(lambda: pin.crba(pm, pd, q))
        p_aba = per_call(lambda: pin.aba(pm, pd, q, qd, tau))
        kernel_rows_out.append(
            (
                arm.name,
                n,
                t_rnea * 1e6,
                p_rnea * 1e6,
                t_rnea / p_rnea,
                t_crba * 1e6,
                p_crba * 1e6,
                t_crba / p_crba,
                t_aba * 1e6,
                p_aba * 1e6,
                t_aba / p_aba,
                t_batch * 1e6,
                t_batch / p_rnea,
            )
        )
        f_id = per_call(lambda: hydroarm.inverse_dynamics(arm, q, qd, qdd, friction=False))
        f_m = per_call(lambda: hydroarm.mass_matrix(arm, q))
        f_fd = per_call(lambda: hydroarm.forward_dynamics(arm, q, qd, tau, friction=False))
        public_rows.append(
            (
                arm.name,
                n,
                f_id * 1e6,
                f_id / t_rnea,
                f_m * 1e6,
                f_m / t_crba,
                f_fd * 1e6,
                f_fd / t_aba,
            )
        )
        try:
            from hydroarm.dynamics.lagrange import inverse_dynamics_lagrange
        except ImportError:  # pragma: no cover
            inverse_dynamics_lagrange = None
        if inverse_dynamics_lagrange is not None and n <= 12:
            t_lag = per_call(lambda: inverse_dynamics_lagrange(arm, q, qd, qdd), min_time=0.1)
            growth.append((arm.name, n, t_rnea * 1e6, t_lag * 1e6, t_lag / t_rnea))
    # drop the warm-up pass (the first arm's first measurement)
    kernel_rows_out, public_rows, dispatch_rows = (
        kernel_rows_out[1:],
        public_rows[1:],
        dispatch_rows[1:],
    )
    growth = growth[1:]
    report(
        "Kernel entry points per call (µs) and ratios hydroarm / Pinocchio; batch: per sample",
        kernel_rows_out,
        (
            "arm",
            "n",
            "rnea",
            "pin.rnea",
            "÷",
            "crba",
            "pin.crba",
            "÷",
            "aba",
            "pin.aba",
            "÷",
            "rnea batch",
            "÷pin.rnea",
        ),
    )
    report(
        "The same kernels through Numba's dispatcher (µs per call: + type resolution of every "
        "argument)",
        dispatch_rows,
        ("arm", "n", "rnea", "crba", "aba"),
    )
    report(
        "Public functions per call (µs) and their overhead over the kernel",
        public_rows,
        (
            "arm",
            "n",
            "inverse_dynamics",
            "÷kernel",
            "mass_matrix",
            "÷kernel",
            "forward_dynamics",
            "÷kernel",
        ),
    )
    if growth:
        report(
            "Growth with n: compiled RNEA against the paper's Lagrange form (µs per call)",
            growth,
            ("arm", "n", "rnea kernel", "lagrange", "÷"),
        )


if __name__ == "__main__":
    main()
