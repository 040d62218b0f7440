"""Issue 17's speed table: the core's rows before the redesign (commit 28d755b) and now, run
alternately in one sitting, best per row, the ratio new / old.

Run: ``git worktree add /tmp/before 28d755b`` then
``python benchmarks/ab/ab_core.py /tmp/before . ROUNDS`` from the repository (each side in a
fresh process with its own source tree on PYTHONPATH; rows.py detects each tree's API).
Rows: per-call entry points (rigid, every fluid effect, a wave with a free surface), batched
RNEA per sample, the public mass matrix, the seed scenario's loop."""

import json
import os
import subprocess
import sys

old_src, new_src, rounds = sys.argv[1], sys.argv[2], int(sys.argv[3])
here = os.path.dirname(os.path.abspath(__file__))
best = {"old": {}, "new": {}}
for r in range(rounds):
    for side, src in (("old", old_src), ("new", new_src)):
        env = dict(os.environ, PYTHONPATH=os.path.join(src, "src"))
        res = subprocess.run(
            [sys.executable, os.path.join(here, "rows.py"), os.path.join(src, "benchmarks")],
            env=env,
            capture_output=True,
            text=True,
            check=True,
        )
        rows = json.loads(res.stdout.strip().splitlines()[-1])
        for k, v in rows.items():
            best[side][k] = min(best[side].get(k, float("inf")), v)
    print(f"round {r + 1} done", file=sys.stderr)
print(f"{'row':40s} {'old µs':>10s} {'new µs':>10s} {'new/old':>8s}")
for k in best["old"]:
    o, n = best["old"][k], best["new"].get(k, float("nan"))
    unit = 1e3 if k == "seed loop" else 1e6
    print(f"{k:40s} {o * unit:10.2f} {n * unit:10.2f} {n / o:8.2f}")
