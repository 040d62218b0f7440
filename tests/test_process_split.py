"""`hydroarm simulate` in two processes: a forked leader reads the scenario file (pydantic) and
prepares the figures while the command's own process loads the compiled kernels; the
Scenario crosses by pickle. Checked here: lazy package imports, Model and Scenario pickling,
the command's process never importing pydantic, and the fallbacks (no fork, a dead leader,
an invalid file)."""

from __future__ import annotations

import json
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest
from click.testing import CliRunner

import hydroarm
from hydroarm.cli import cli
from hydroarm.sim.scenario import ScenarioError, load_scenario
from hydroarm.sim.simulate import simulate

SHORT = ["duration=0.3"]


@pytest.mark.parametrize("package", ["hydroarm", "hydroarm.model", "hydroarm.sim"])
def test_lazy_packages_give_every_public_name(package):
    import importlib

    mod = importlib.import_module(package)
    for name in mod.__all__:
        assert getattr(mod, name) is not None, name
        assert name in dir(mod)
    with pytest.raises(AttributeError, match="no attribute 'nonexistent'"):
        mod.nonexistent  # noqa: B018
    ns: dict = {}
    exec(f"from {package} import *", ns)
    assert set(mod.__all__) <= set(ns)


def test_a_model_pickles_read_only_and_equal():
    m = hydroarm.load_model("seed")
    m.packed  # noqa: B018  (a cache: not pickled, built again on use)
    m2 = pickle.loads(pickle.dumps(m))
    assert m2 == m and m2 is not m
    assert "packed" not in vars(m2)
    assert not m2.base.flags.writeable and not m2.links[1].com.flags.writeable
    with pytest.raises(TypeError):
        m2.joints[0].params["a"] = 1.0  # still a read-only mapping
    assert np.array_equal(m2.packed.mass, m.packed.mass)


def test_a_scenario_pickles_and_simulates_the_same():
    sc = load_scenario("seed", overrides=SHORT)
    sc2 = pickle.loads(pickle.dumps(sc))
    assert sc2 == sc
    a, b = simulate(sc), simulate(sc2)
    assert np.array_equal(a.q, b.q) and np.array_equal(a.tau, b.tau)


def test_the_simulate_side_never_imports_pydantic(tmp_path):
    """A pickled Scenario loads, runs and is saved with pydantic never imported; and the
    simulate command's own process does not import it either."""
    blob = tmp_path / "sc.pkl"
    blob.write_bytes(pickle.dumps(load_scenario("seed", overrides=SHORT)))
    code = (
        "import pickle, sys; from hydroarm.sim.simulate import simulate; "
        f"r = simulate(pickle.loads(open({str(blob)!r}, 'rb').read())); "
        f"r.save({str(tmp_path / 'a')!r}); print('pydantic' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
    code = (
        "import sys\nfrom hydroarm.cli import main\ntry:\n"
        f"    main(['simulate', '--set', 'duration=0.3', '--out', {str(tmp_path / 'b')!r}])\n"
        "except SystemExit as e:\n    print(e.code, 'pydantic' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "0 False"
    assert (tmp_path / "b" / "joint_torques.png").exists()


def _simulate_cli(tmp_path, *extra: str):
    args = ["simulate", "--set", "duration=0.3", "--out", str(tmp_path), "--json", *extra]
    res = CliRunner().invoke(cli, args, catch_exceptions=False)
    return res


def _check_run(tmp_path, res):
    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    want = simulate(load_scenario("seed", overrides=SHORT))
    got = [j["tracking_rms"] for j in doc["summary"]["joints"].values()]
    assert got == pytest.approx(want.tracking_rms.tolist(), rel=1e-12)
    names = {p.split("/")[-1] for p in doc["files"]}
    assert {"joints.csv", "joint_torques.png", "torque_by_effect.png"} <= names
    assert all(os.path.exists(p) for p in doc["files"])


def test_simulate_loads_the_scenario_here_where_it_cannot_fork(tmp_path, monkeypatch):
    import multiprocessing

    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    _check_run(tmp_path, _simulate_cli(tmp_path))


def test_simulate_loads_the_scenario_here_when_the_leader_dies(tmp_path, monkeypatch):
    from hydroarm.viz import plot_pool

    def die(conn, *args):
        os._exit(3)  # before it sends anything (the forked child runs this)

    monkeypatch.setattr(plot_pool, "_load_then_lead", die)
    _check_run(tmp_path, _simulate_cli(tmp_path))


def test_an_invalid_scenario_is_reported_as_it_would_be_in_one_process(tmp_path):
    with pytest.raises(ScenarioError) as want:
        load_scenario("seed", overrides=["controller.kp=[1,2]"])
    res = CliRunner().invoke(
        cli, ["simulate", "--set", "controller.kp=[1,2]", "--out", str(tmp_path)]
    )
    assert res.exit_code != 0
    assert str(want.value).splitlines()[0] in res.output
    assert "Traceback" not in res.output
    assert not tmp_path.exists() or not any(tmp_path.iterdir())
