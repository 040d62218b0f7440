"""Shared helpers of the benchmark scripts: timing, the competing engines, reporting.

Benchmarks compare side by side in one process and report ratios (the machines are shared and
noisy): a ratio is hydroarm's time divided by the reference engine's time, so < 1 is faster.
"""

from __future__ import annotations

import os
import sys
import tempfile
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))


def per_call(fn, min_time: float = 0.2, repeat: int = 5) -> float:
    """Best-of-``repeat`` time of one call of ``fn`` (s), each run lasting >= ``min_time``."""
    timer = timeit.Timer(fn)
    number, _ = timer.autorange()
    number = max(1, int(number * min_time / 0.2))
    return min(timer.repeat(repeat=repeat, number=number)) / number


def interleaved(fns: dict, rounds: int = 9, min_time: float = 0.05) -> dict:
    """Best time of one call (s) of each function in ``fns`` (name -> callable), measured in
    ``rounds`` interleaved rounds (a, b, c, a, b, c, ...) so that a slow spell of a shared
    machine hits every contender alike rather than whichever ran during it."""
    timers = {k: timeit.Timer(f) for k, f in fns.items()}
    numbers = {}
    for k, t in timers.items():
        n, _ = t.autorange()
        numbers[k] = max(1, int(n * min_time / 0.2))
    best = {k: float("inf") for k in fns}
    for _ in range(rounds):
        for k, t in timers.items():
            best[k] = min(best[k], t.timeit(numbers[k]) / numbers[k])
    return best


def pinocchio_model(model):
    """(pin.Model, pin.Data) of a hydroarm model, through its URDF export."""
    import pinocchio as pin

    import hydroarm

    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, f"{model.name}.urdf")
        hydroarm.export_urdf(model, path)
        pm = pin.buildModelFromUrdf(path)
    return pm, pm.createData()


def rtb_robot(model):
    """A Robotics Toolbox DHRobot of a standard-DH hydroarm model (revolute and prismatic)."""
    import roboticstoolbox as rtb
    from spatialmath import SE3

    links = []
    for j in model.joints:
        if j.convention != "dh":
            raise ValueError("rtb_robot needs a standard-DH model")
        p = j.params
        if j.type == "revolute":
            links.append(rtb.RevoluteDH(d=p["d"], a=p["a"], alpha=p["alpha"], offset=p["theta"]))
        else:
            links.append(
                rtb.PrismaticDH(theta=p["theta"], a=p["a"], alpha=p["alpha"], offset=p["d"])
            )
    return rtb.DHRobot(links, base=SE3(np.array(model.base)), tool=SE3(np.array(model.tool)))


def report(title: str, rows: list[tuple], headers: tuple) -> None:
    """Print a table of results."""
    print(f"\n{title}")
    widths = [max(len(str(h)), *(len(_cell(r[i])) for r in rows)) for i, h in enumerate(headers)]
    print("  ".join(str(h).ljust(w) for h, w in zip(headers, widths, strict=True)))
    for r in rows:
        print("  ".join(_cell(c).ljust(w) for c, w in zip(r, widths, strict=True)))


def _cell(x) -> str:
    if isinstance(x, float):
        return f"{x:.3g}"
    return str(x)


def resolved(dispatcher, *args):
    """The compiled entry point of a Numba ``dispatcher`` for ``args``' types: the machine
    code with its argument unboxing, without the dispatcher's per-call type resolution
    (``typeof`` of every argument, which for a tuple of arrays costs more than the kernel on
    a 3-joint arm). Calling it once first compiles (or loads) the kernel."""
    dispatcher(*args)
    sig = tuple(dispatcher.typeof_pyval(a) for a in args)
    return dispatcher.overloads[sig].entry_point
