"""hydroarm.warmup.compile_kernels reaches the kernels the public API calls (the xdist
controller runs it before the workers start: tests/conftest.py). Checked in a fresh process,
so that no other test has called the kernels first."""

from __future__ import annotations

import json
import os
import subprocess
import sys

PROBE = """
import json
import os
from hydroarm.dynamics.crba import crba_batch as crba_batch_rigid
from hydroarm.plant.compiled import (
    aba_buffers, crba_wet_buffers, details_buffers, rnea_buffers, wet_added_mass_buffers,
)
from hydroarm.plant.packed import aba_packed, rnea_packed
from hydroarm.sensors import gripper
from hydroarm.sim.loop_nb import step_chunk
from hydroarm.warmup import compile_kernels

kernels = {
    "rnea_buffers": rnea_buffers,
    "details_buffers": details_buffers,
    "crba_wet_buffers": crba_wet_buffers,
    "crba_batch_rigid": crba_batch_rigid,
    "aba_buffers": aba_buffers,
    "aba_packed": aba_packed,
    "rnea_packed": rnea_packed,
    "wet_added_mass_buffers": wet_added_mass_buffers,
    "step_chunk": step_chunk,
}
before = {name: len(k.signatures) for name, k in kernels.items()}
stages = []
seconds = compile_kernels(lambda stage, t: stages.append([stage, t]))
kernels["grip_steps"] = gripper._kernel()
after = {name: len(k.signatures) for name, k in kernels.items()}
print(json.dumps({"before": before, "after": after, "stages": stages, "seconds": seconds}))
"""


def test_compile_kernels_reaches_every_entry_kernel():
    out = subprocess.run(
        [sys.executable, "-c", PROBE],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )
    report = json.loads(out.stdout.strip().splitlines()[-1])
    assert not any(report["before"].values())  # nothing compiled or loaded before the call
    assert all(report["after"].values()), report["after"]
    stages = report["stages"]
    assert [s for s, _ in stages] == [
        "dynamics: vacuum",
        "dynamics: seawater",
        "dynamics: current",
        "dynamics: waves",
        "simulation runs",
    ]
    assert 0 < stages[0][1] <= stages[-1][1] <= report["seconds"]
