"""Batched RNEA per sample against the number of joints, chains and trees (issue 18): the
time should grow linearly (a log-log slope ≤ 1.1 from 30 to 300 joints), the recursions
walking λ(i) whatever the shape. Side by side with Pinocchio's ``rnea`` on the same model (its
URDF), per call from Python, interleaved.

Run: ``python benchmarks/bench_trees.py``.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pinocchio as pin

from common import interleaved
from hydroarm import export_urdf
from hydroarm.base_motion import FixedBase
from hydroarm.model.random import random_model
from hydroarm.plant.api import base_array, fluid_arrays
from hydroarm.plant.compiled import new_workspace, rnea_buffers

SIZES = (30, 60, 120, 300)
N = 200  # samples per batch


def rows() -> dict:
    """{(shape, n): (hydroarm s/sample, Pinocchio s/call)}."""
    out = {}
    rng = np.random.default_rng(0)
    for shape in ("chain", "tree"):
        for n in SIZES:
            model = random_model(n, seed=n, convention="origin", tree=shape == "tree")
            AB, FB = fluid_arrays(model, None)
            WS = new_workspace(AB)
            Q, QD, QDD = rng.uniform(-1, 1, (3, N, n))
            B = np.tile(base_array(FixedBase(), 0.0, 1, None)[0], (N, 1))
            F, TAU = np.zeros((N, n, 6)), np.empty((N, n))
            args = (AB, FB, WS, Q, QD, QDD, B, F, False, False, TAU, None)
            rnea_buffers(*args)  # compile or load
            with tempfile.TemporaryDirectory() as d:
                path = Path(d) / "m.urdf"
                export_urdf(model, path)
                pm = pin.buildModelFromUrdf(str(path))
            pd = pm.createData()
            qp = pin.neutral(pm)  # continuous joints: (cos, sin) of q = 0
            v, a = rng.uniform(-1, 1, (2, pm.nv))
            best = interleaved(
                {"hydroarm": lambda args=args: rnea_buffers(*args),
                 "pinocchio": lambda pm=pm, pd=pd, qp=qp, v=v, a=a: pin.rnea(pm, pd, qp, v, a)},
                rounds=5,
            )  # fmt: skip
            out[(shape, n)] = (best["hydroarm"] / N, best["pinocchio"])
    return out


def main() -> None:
    res = rows()
    print(f"{'shape':6s} {'n':>4s} {'hydroarm µs/sample':>19s} {'pin.rnea µs/call':>17s}")
    for (shape, n), (h, p) in res.items():
        print(f"{shape:6s} {n:4d} {h * 1e6:19.2f} {p * 1e6:17.2f}")
    for shape in ("chain", "tree"):
        t = np.array([res[(shape, n)][0] for n in SIZES])
        slope = np.polyfit(np.log(SIZES), np.log(t), 1)[0]
        print(f"{shape}: log-log slope of hydroarm's time per sample, 30 → 300 joints: {slope:.3f}")


if __name__ == "__main__":
    main()
