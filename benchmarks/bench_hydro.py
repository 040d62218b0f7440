"""Dynamics with every hydrodynamic effect against Pinocchio's rigid-body calls, side by side.

Run: ``python benchmarks/bench_hydro.py``. The seed arm in seawater at 15 °C with a current of
(0.3, 0.1, 0) m/s: added mass, buoyancy, strip-theory drag (White C_d, default Gauss points),
the current's terms. Reported as µs and ratios hydroarm / Pinocchio:

- forward dynamics per call with every effect, against pin.aba (rigid; target ≤ 3×): the
  per-call entry point ``aba_packed`` (plant/packed.py: the model and its fluid in one
  buffer, a reusable workspace, like Pinocchio's (model, data)), and the general entry ``aba``
  (plant/compiled.py: the arm buffer and eight fluid arrays); both with the compiled overload
  resolved once (common.resolved), ``aba`` also through Numba's dispatcher;
- batched inverse dynamics with every effect, N = 1000, per sample against pin.rnea per call
  (target ≤ 3×);
- the same kernels in vacuum, to show what the water costs;
- the public forward_dynamics / inverse_dynamics in water (validation on top).
"""

from __future__ import annotations

import numpy as np

import hydroarm
from common import interleaved, per_call, pinocchio_model, report, resolved
from hydroarm.plant.api import base_array, fluid_arrays
from hydroarm.plant.compiled import aba, rnea_batch
from hydroarm.plant.packed import aba_packed, pack_model, packed_workspace

N_BATCH = 1000


def main() -> None:
    import pinocchio as pin

    arm = hydroarm.load_model("seed")
    env = hydroarm.Environment.seawater(current=(0.3, 0.1, 0.0))
    n = arm.dof
    rng = np.random.default_rng(0)
    q, qd, tau = rng.uniform(-1, 1, (3, n))
    Q, QD, QDD = rng.uniform(-1, 1, (3, N_BATCH, n))
    pm, pd = pinocchio_model(arm)
    AB_w, FB_w = fluid_arrays(arm, env)
    AB_v, FB_v = fluid_arrays(arm, None)
    base_w = base_array(hydroarm.FixedBase(), 0.0, 1, env)[0]
    base_v = base_array(hydroarm.FixedBase(), 0.0, 1, None)[0]
    BASE_W = np.tile(base_w, (N_BATCH, 1))
    BASE_V = np.tile(base_v, (N_BATCH, 1))
    fext = np.zeros((n, 6))
    FEXT = np.zeros((N_BATCH, n, 6))
    a = np.empty(n)
    TAU = np.empty((N_BATCH, n))
    # compile, and the same numbers as the public functions
    aba(AB_w, FB_w, q, qd, tau, base_w, fext, False, True, a)
    assert np.allclose(a, hydroarm.forward_dynamics(arm, q, qd, tau, env=env), atol=1e-10)
    rnea_batch(AB_w, FB_w, Q, QD, QDD, BASE_W, FEXT, False, True, TAU)
    assert np.allclose(TAU, hydroarm.inverse_dynamics(arm, Q, QD, QDD, env=env), atol=1e-10)

    args_w = (AB_w, FB_w, q, qd, tau, base_w, fext, False, True, a)
    args_v = (AB_v, FB_v, q, qd, tau, base_v, fext, False, True, a)
    aba_e = resolved(aba, *args_w)
    MB_w, MB_v = pack_model(arm, env), pack_model(arm, None)
    WS = packed_workspace(MB_w)
    pargs_w = (MB_w, WS, q, qd, tau, base_w, a)
    pargs_v = (MB_v, WS, q, qd, tau, base_v, a)
    abp_e = resolved(aba_packed, *pargs_w)
    assert np.allclose(a, hydroarm.forward_dynamics(arm, q, qd, tau, env=env), atol=1e-10)
    t = interleaved(
        {
            "abp_w": lambda: abp_e(*pargs_w),
            "abp_v": lambda: abp_e(*pargs_v),
            "aba_w": lambda: aba_e(*args_w),
            "aba_v": lambda: aba_e(*args_v),
            "aba_wd": lambda: aba(*args_w),
            "id_w": lambda: rnea_batch(AB_w, FB_w, Q, QD, QDD, BASE_W, FEXT, False, True, TAU),
            "id_v": lambda: rnea_batch(AB_v, FB_v, Q, QD, QDD, BASE_V, FEXT, False, True, TAU),
            "p_aba": lambda: pin.aba(pm, pd, q, qd, tau),
            "p_rnea": lambda: pin.rnea(pm, pd, q, qd, tau),
        }
    )
    t_aba_w, t_aba_v, t_aba_wd = t["aba_w"], t["aba_v"], t["aba_wd"]
    t_abp_w, t_abp_v = t["abp_w"], t["abp_v"]
    t_id_w, t_id_v = t["id_w"] / N_BATCH, t["id_v"] / N_BATCH
    p_aba, p_rnea = t["p_aba"], t["p_rnea"]
    f_fd = per_call(lambda: hydroarm.forward_dynamics(arm, q, qd, tau, env=env))
    f_id = per_call(lambda: hydroarm.inverse_dynamics(arm, q, qd, tau, env=env))
    report(
        "Seed arm in seawater with a current, every hydro effect (µs; ratios hydroarm / pin)",
        [
            ("aba_packed, water", t_abp_w * 1e6, "pin.aba", p_aba * 1e6, t_abp_w / p_aba),
            ("aba_packed, vacuum", t_abp_v * 1e6, "pin.aba", p_aba * 1e6, t_abp_v / p_aba),
            ("aba kernel, water", t_aba_w * 1e6, "pin.aba", p_aba * 1e6, t_aba_w / p_aba),
            ("aba kernel, vacuum", t_aba_v * 1e6, "pin.aba", p_aba * 1e6, t_aba_v / p_aba),
            ("aba via dispatcher, water", t_aba_wd * 1e6, "pin.aba", p_aba * 1e6, t_aba_wd / p_aba),
            ("rnea batch/sample, water", t_id_w * 1e6, "pin.rnea", p_rnea * 1e6, t_id_w / p_rnea),
            ("rnea batch/sample, vacuum", t_id_v * 1e6, "pin.rnea", p_rnea * 1e6, t_id_v / p_rnea),
            ("forward_dynamics (public)", f_fd * 1e6, "pin.aba", p_aba * 1e6, f_fd / p_aba),
            ("inverse_dynamics (public)", f_id * 1e6, "pin.rnea", p_rnea * 1e6, f_id / p_rnea),
        ],
        ("hydroarm", "µs", "pinocchio", "µs", "÷"),
    )


if __name__ == "__main__":
    main()
