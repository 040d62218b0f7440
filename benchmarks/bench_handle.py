"""The prepared handle hydroarm.Dynamics per call, beside its kernel, the module function and
Pinocchio.

Run: ``python benchmarks/bench_handle.py``. The seed arm, one state per call, in vacuum, in still
seawater (the target: the handle ≤ 5 µs above its kernel for ``inverse`` and ``forward``), with
waves, and with what makes the base row depend on t (a ramped current, a moving base). Timed in
interleaved rounds (common.interleaved), best of nine:

- ``kernel``: the general entry point (plant/compiled.py rnea, aba: the arm buffer and the
  eight fluid arrays) called with prepared buffers, its overload resolved once (common.resolved);
- ``handle kernel``: the handle's own compiled call (handle.inverse_one / forward_one: one
  packed buffer, the finiteness checks and the status word) through Numba's dispatcher, as the
  handle calls it;
- ``dyn.inverse`` / ``dyn.forward``: the handle, validation and output included;
- ``inverse_dynamics`` / ``forward_dynamics``: the module functions (the handle kept per model);
- ``pin.rnea`` / ``pin.aba``: Pinocchio's rigid-body calls (no fluid) for scale.
"""

from __future__ import annotations

import numpy as np

import hydroarm
from common import interleaved, pinocchio_model, report, resolved
from hydroarm.plant.compiled import aba, rnea
from hydroarm.plant.handle import forward_one, inverse_one


def cases() -> dict:
    sea = hydroarm.Environment.seawater()
    moving = hydroarm.ConstantVelocity(linear_velocity=(0.3, 0.0, 0.0))
    return {
        "vacuum": (None, None),
        "seawater": (sea, None),
        "waves": (sea.with_(surface_z=0.6, waves=({"height": 0.1, "period": 2.0},)), None),
        "ramped current": (
            sea.with_(current=(0.3, 0.0, 0.0), current_schedule=((0.0, 10.0), (0.0, 1.0))),
            None,
        ),
        "moving base": (sea, moving),
    }


def main() -> None:
    import pinocchio as pin

    arm = hydroarm.load_model("seed")
    n = arm.dof
    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-1, 1, (3, n))
    pm, pd = pinocchio_model(arm)
    rows_out = []
    for name, (env, base) in cases().items():
        dyn = hydroarm.Dynamics(arm, env, base)
        t = 0.5
        AB, FB = dyn.AB, dyn._fresh_fluid()
        b = hydroarm.plant.api.base_array(dyn.base, t, 1, dyn.env)[0]
        fext = np.zeros((n, 6))
        tau, a = dyn.inverse(q, qd, qdd, t), np.empty(n)
        out = np.empty(n)
        row = b if dyn._row is None else dyn._row
        r_e = resolved(rnea, AB, FB, q, qd, qdd, b, fext, False, True, out)
        a_e = resolved(aba, AB, FB, q, qd, tau, b, fext, False, True, a)
        inverse_one(dyn._MB, dyn._limits, q, qd, qdd, row, t, True, out)
        forward_one(dyn._MB, dyn._limits, q, qd, tau, row, t, True, a)
        assert np.array_equal(dyn.forward(q, qd, tau, t), hydroarm.forward_dynamics(
            arm, q, qd, tau, env, base, t))  # fmt: skip
        T = interleaved(
            {
                "kernel": lambda: r_e(AB, FB, q, qd, qdd, b, fext, False, True, out),
                "handle kernel": lambda: inverse_one(
                    dyn._MB, dyn._limits, q, qd, qdd, row, t, True, out
                ),
                "dyn.inverse": lambda: dyn.inverse(q, qd, qdd, t),
                "inverse_dynamics": lambda: hydroarm.inverse_dynamics(
                    arm, q, qd, qdd, env, base, t
                ),
                "pin.rnea": lambda: pin.rnea(pm, pd, q, qd, qdd),
                "aba kernel": lambda: a_e(AB, FB, q, qd, tau, b, fext, False, True, a),
                "handle aba kernel": lambda: forward_one(
                    dyn._MB, dyn._limits, q, qd, tau, row, t, True, a
                ),
                "dyn.forward": lambda: dyn.forward(q, qd, tau, t),
                "forward_dynamics": lambda: hydroarm.forward_dynamics(
                    arm, q, qd, tau, env, base, t
                ),
                "pin.aba": lambda: pin.aba(pm, pd, q, qd, tau),
            }
        )
        us = {k: v * 1e6 for k, v in T.items()}
        rows_out.append(
            (
                name,
                us["kernel"],
                us["dyn.inverse"],
                us["dyn.inverse"] - us["kernel"],
                us["dyn.inverse"] - us["handle kernel"],
                us["inverse_dynamics"],
                us["dyn.inverse"] / us["pin.rnea"],
                us["inverse_dynamics"] / us["pin.rnea"],
                us["aba kernel"],
                us["dyn.forward"],
                us["dyn.forward"] - us["aba kernel"],
                us["dyn.forward"] - us["handle aba kernel"],
                us["forward_dynamics"],
                us["dyn.forward"] / us["pin.aba"],
            )
        )
    report(
        "Seed arm, one state per call (µs; '+' columns: the handle above the general kernel "
        "entry point / above its own compiled call; ÷pin: ratio to Pinocchio's rigid call)",
        rows_out,
        (
            "case",
            "rnea kernel",
            "dyn.inverse",
            "+kernel",
            "+own",
            "inverse_dynamics",
            "dyn÷pin.rnea",
            "module÷pin.rnea",
            "aba kernel",
            "dyn.forward",
            "+kernel",
            "+own",
            "forward_dynamics",
            "dyn÷pin.aba",
        ),
    )


if __name__ == "__main__":
    main()
