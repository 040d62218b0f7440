"""Package-level promises: light import, stable public names, the README's commands."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import hydroarm

ROOT = Path(__file__).resolve().parent.parent


def test_import_is_light():
    code = (
        "import sys, hydroarm; heavy = [m for m in ('sympy', 'matplotlib', 'numba', 'scipy') "
        "if m in sys.modules]; print(','.join(heavy))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_public_names():
    m = hydroarm.load_model("seed")
    assert m.dof == 3 and len(m.links) == 3 and len(m.joints) == 3
    assert callable(hydroarm.export_urdf)
    assert isinstance(hydroarm.__version__, str)


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text()
    ci = (ROOT / ".ci" / "run").read_text()
    cmd = "pip install -e '.[test]' && pytest"
    assert cmd in readme
    assert cmd in ci
