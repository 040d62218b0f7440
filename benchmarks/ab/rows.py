"""The core's benchmark rows of one source tree, as JSON {row: seconds per call} on stdout.

``python rows.py BENCHMARKS_DIR`` with that tree's ``src`` on PYTHONPATH (ab_core.py runs it).
The tree's API is detected: before issue 17 (commit 28d755b: the row kernels ``rnea_rigid(rows,
…)``, ``rnea(rows, …, hyd, tau)``) or after it (the arm buffer AB, the fluid buffer FB; the
batch row is the batch kernel, ``rnea_batch`` itself where it is compiled (610b049), else
``rnea_buffers`` on a workspace with the fluid's field switch)."""

from __future__ import annotations

import json
import sys
import time

import numpy as np

sys.path.insert(0, sys.argv[1])  # that tree's benchmarks/ (common.py)

import hydroarm  # noqa: E402
from common import per_call, resolved  # noqa: E402
from hydroarm.model.random import random_model  # noqa: E402
from hydroarm.sim.scenario import load_scenario  # noqa: E402
from hydroarm.sim.simulate import run_fixed_step  # noqa: E402

N = 1000


def api():
    """(arm buffer of a model, (arm, fluid) buffers of a model in env, base row, rigid rnea,
    crba, rigid aba, rnea, aba, the batch kernel, the argument order, the batch's argument
    order) of the tree."""
    try:
        from hydroarm.dynamics.aba import aba_rigid
        from hydroarm.dynamics.arrays import pack_arm
        from hydroarm.dynamics.crba import crba
        from hydroarm.dynamics.rnea import rnea_rigid
        from hydroarm.plant import compiled
        from hydroarm.plant.api import base_array, fluid_arrays
        from hydroarm.plant.compiled import aba, rnea

        def fluid_args(a, b, *rest):  # today: (AB, FB, q, …)
            return (a, b, *rest)

        if hasattr(compiled.rnea_batch, "overloads"):  # a compiled batch entry (610b049)
            return pack_arm, fluid_arrays, base_array, rnea_rigid, crba, aba_rigid, aba, rnea, \
                compiled.rnea_batch, fluid_args, fluid_args  # fmt: skip
        from hydroarm.hydro.fluid_arrays import field_switch

        def batch_args(a, b, *rest):  # (AB, FB, WS, Q, …, TAU, field)
            return (a, b, compiled.new_workspace(a), *rest, field_switch(b))

        return pack_arm, fluid_arrays, base_array, rnea_rigid, crba, aba_rigid, aba, rnea, \
            compiled.rnea_buffers, fluid_args, batch_args  # fmt: skip
    except ImportError:
        from hydroarm.dynamics.api import base_array
        from hydroarm.dynamics.packing import kernel_rows

        from hydroarm.dynamics.aba import aba, aba_rigid
        from hydroarm.dynamics.crba import crba
        from hydroarm.dynamics.rnea import rnea, rnea_batch, rnea_rigid
        from hydroarm.hydro.packing import hydro_arrays, hydro_rows

        def fluid_arrays(model, env):
            return hydro_rows(model, env), hydro_arrays(model, env)

        def fluid_args(rows, hyd, *rest):  # before: (rows, q, …, friction, hyd, out)
            return (rows, *rest[:-1], hyd, rest[-1])

        return kernel_rows, fluid_arrays, base_array, rnea_rigid, crba, aba_rigid, aba, rnea, \
            rnea_batch, fluid_args, fluid_args  # fmt: skip


def main() -> None:
    pack, fluid_arrays, base_array, rnea_rigid, crba, aba_rigid, aba, rnea, batch, fa, ba = api()
    out = {}
    arms = [hydroarm.load_model("seed")]
    arms += [random_model(n, seed=n, convention="dh", prismatic=0.0) for n in (6, 12, 30)]
    sea = hydroarm.Environment.seawater(current=(0.3, 0.1, 0.0))
    wave = {"height": 0.1, "period": 2.0}
    waves = hydroarm.Environment.seawater().with_(surface_z=0.6, waves=(wave,))
    fixed = hydroarm.FixedBase()
    for arm in arms:
        n = arm.dof
        key = "seed" if arm.name == "seed" else f"n{n}"
        rng = np.random.default_rng(0)
        q, qd, qdd = rng.uniform(-1, 1, (3, n))
        Q, QD, QDD = rng.uniform(-1, 1, (3, N, n))
        tau, M, a = np.empty(n), np.empty((n, n)), np.empty(n)
        fext, FEXT, TAU = np.zeros((n, 6)), np.zeros((N, n, 6)), np.empty((N, n))
        rows = pack(arm)
        base = base_array(fixed, 0.0, 1, None)[0]
        ra = (rows, q, qd, qdd, base, fext, False, False, tau)
        aa = (rows, q, qd, qdd, base, fext, False, False, a)
        e1, e2, e3 = resolved(rnea_rigid, *ra), resolved(crba, rows, q, M), resolved(aba_rigid, *aa)
        out[f"{key} rnea rigid"] = per_call(lambda e1=e1, ra=ra: e1(*ra))
        out[f"{key} crba rigid"] = per_call(lambda e2=e2, rows=rows: e2(rows, q, M))
        out[f"{key} aba rigid"] = per_call(lambda e3=e3, aa=aa: e3(*aa))
        cases = [("rigid", None), ("fluid", sea)] + ([("waves", waves)] if key == "seed" else [])
        for name, env in cases:
            AW, hw = fluid_arrays(arm, env)
            bw = base_array(fixed, 0.0, 1, env)[0]
            BW = np.tile(bw, (N, 1))
            bb = ba(AW, hw, Q, QD, QDD, BW, FEXT, False, env is not None, TAU)
            e7 = resolved(batch, *bb)
            out[f"{key} rnea batch {name}"] = per_call(lambda e7=e7, bb=bb: e7(*bb), repeat=3) / N
            if env is None:
                continue
            ra = fa(AW, hw, q, qd, qdd, bw, fext, False, True, tau)
            aa = fa(AW, hw, q, qd, qdd, bw, fext, False, True, a)
            e5, e6 = resolved(rnea, *ra), resolved(aba, *aa)
            out[f"{key} rnea {name}"] = per_call(lambda e5=e5, ra=ra: e5(*ra))
            out[f"{key} aba {name}"] = per_call(lambda e6=e6, aa=aa: e6(*aa))
            out[f"{key} mass_matrix {name} (public)"] = per_call(
                lambda arm=arm, env=env: hydroarm.mass_matrix(arm, q, env=env)
            )
    sc = load_scenario("seed")
    run_fixed_step(sc)
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        run_fixed_step(sc)
        best = min(best, time.perf_counter() - t0)
    out["seed loop"] = best
    print(json.dumps(out))


if __name__ == "__main__":
    main()
