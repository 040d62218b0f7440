"""Compile hydroarm's Numba kernels ahead of use, into Numba's on-disk cache.

Every kernel is compiled with ``cache=True``: the first process that calls a kernel with a
given argument signature compiles it (seconds to minutes) and writes it to the cache; later
processes load it. :func:`compile_kernels` makes those first calls in one process, through the
public API on small cases (the seed arm, a few samples), so that processes started after it
(test workers, sweep workers on a cluster node, a container image built with it) load every
kernel instead of compiling the same ones side by side. It keeps hydroarm's cache marker as the
simulate command does (hydroarm.first_run): stale cache files are deleted first when the
marker is missing or its key is not today's, and the marker is written at the end, listing the
kinds of run compiled (so the command's next run says nothing and compiles nothing).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable


def _dynamics(env) -> None:
    """The dynamics API's kernels (RNEA, CRBA, ABA, details, wet added mass) and the packed
    entry points in ``env``."""
    import numpy as np

    import hydroarm

    arm = hydroarm.load_model("seed")
    q = np.array([[0.3, -0.7, 0.5], [0.1, 0.2, -0.3]])
    qd = np.array([[0.5, -0.4, 0.8], [0.0, 0.1, 0.2]])
    hydroarm.inverse_dynamics(arm, q, qd, qd, env=env)
    hydroarm.inverse_dynamics(arm, q[0], qd[0], qd[0], env=env)
    hydroarm.inverse_dynamics_details(arm, q, qd, qd, env=env)
    hydroarm.forward_dynamics(arm, q, qd, qd, env=env)
    hydroarm.forward_dynamics(arm, q[0], qd[0], qd[0], env=env)
    hydroarm.mass_matrix(arm, q, env=env)
    hydroarm.mass_matrix(arm, q[0], env=env)
    hydroarm.gravity_torque(arm, q, env=env)
    hydroarm.coriolis_matrix(arm, q[0], qd[0], env=env)
    _packed(arm, env)


def _packed(arm, env) -> None:
    """The one-buffer entry points aba_packed / rnea_packed (hydroarm.plant.packed)."""
    import numpy as np

    from hydroarm.base_motion import FixedBase
    from hydroarm.plant.api import base_array
    from hydroarm.plant.packed import aba_packed, pack_model, packed_workspace, rnea_packed

    MB = pack_model(arm, env)
    WS = packed_workspace(MB)
    b = base_array(FixedBase(), 0.0, 1, env)[0]
    q, qd, out = np.array([0.3, -0.7, 0.5]), np.array([0.5, -0.4, 0.8]), np.empty(arm.dof)
    aba_packed(MB, WS, q, qd, np.zeros(arm.dof), b, out)
    rnea_packed(MB, WS, q, qd, np.zeros(arm.dof), b, out)


def _environments() -> list[tuple[str, object]]:
    """Vacuum, still seawater, a uniform current, and a free surface with a wave (the
    field-mode kernels)."""
    from hydroarm.hydro import Environment

    sea = Environment.seawater()
    return [
        ("vacuum", None),
        ("seawater", sea),
        ("current", sea.with_(current=(0.3, 0.1, 0.0))),
        ("waves", sea.with_(surface_z=0.6, waves=({"height": 0.1, "period": 2.0},))),
    ]


def _runs() -> set[str]:
    """The simulation loop (fixed step and adaptive), prescribed runs, and the gripper;
    returns the kinds of run compiled (hydroarm.first_run.run_kind)."""
    import hydroarm
    from hydroarm.first_run import run_kind
    from hydroarm.sensors.gripper import simulate_grip

    kinds = set()
    for name, overrides in (
        ("seed", ["duration=0.02"]),
        ("seed", ["duration=0.02", 'integrator="euler"', "force=true"]),  # too stiff at rest
        ("seed", ["duration=0.02", 'integrator="adaptive"']),
        ("trajectory", ["duration=0.05"]),
        ("adams", ["duration=0.05"]),
    ):
        sc = hydroarm.load_scenario(name, overrides)
        hydroarm.simulate(sc)
        kinds.add(run_kind(sc))
    simulate_grip("grip")
    return kinds


def compile_kernels(progress: Callable[[str, float], None] | None = None) -> float:
    """Compile (or load from the cache) every kernel the public API reaches on the seed arm:
    the dynamics in vacuum, water, a current and waves; the simulation loop with each
    integrator; prescribed runs; the gripper. ``progress(stage, seconds)`` is called after
    each stage. Returns the seconds it took in all. A missing or stale cache marker deletes
    hydroarm's cache files first; the marker is written at the end (hydroarm.first_run)."""
    from hydroarm import first_run

    t0 = time.perf_counter()
    if first_run.compiled_runs() is None:
        first_run.clear_stale()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Reynolds-range and similar notes of the small cases
        for label, env in _environments():
            _dynamics(env)
            if progress:
                progress(f"dynamics: {label}", time.perf_counter() - t0)
        kinds = _runs()
        if progress:
            progress("simulation runs", time.perf_counter() - t0)
    first_run.write_marker(kinds | (first_run.compiled_runs() or set()))
    return time.perf_counter() - t0
