"""`hydroarm simulate`'s start-up: a figure worker reads the scenario file while the command's
process loads the compiled kernels; the Scenario comes back pickled, the Result goes to the
figure workers pickled. Checked here: the lazy package namespaces, Model and Scenario
pickling, the command's process never importing the file schemas (pydantic models), and the
fallbacks (no fork, workers that die, an invalid file)."""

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
def test_packages_give_every_public_name(package):
    import importlib

    mod = importlib.import_module(package)
    for name in mod.__all__:
        assert getattr(mod, name) is not None, name
        assert name in dir(mod)
    with pytest.raises(AttributeError, match="nonexistent"):
        mod.nonexistent  # noqa: B018
    ns: dict = {}
    exec(f"from {package} import *", ns)
    assert set(mod.__all__) <= set(ns)


def test_hydroarm_loads_its_heavier_subpackages_on_first_use():
    code = (
        "import sys, hydroarm; before = 'hydroarm.sim' in sys.modules; "
        "print(before, hydroarm.sim.Scenario.__name__, hydroarm.sensors.__name__)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "Scenario", "hydroarm.sensors"]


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


#: the scenario and model file schemas (pydantic models): read by a figure worker only
SCHEMAS = ("hydroarm.sim.scenario", "hydroarm.sim.scenario_schema", "hydroarm.model.schema")


def test_the_simulate_side_never_imports_the_file_schemas(tmp_path):
    """A pickled Scenario loads, runs and is saved without the file schemas; and the
    simulate command's own process does not import them either."""
    blob = tmp_path / "sc.pkl"
    blob.write_bytes(pickle.dumps(load_scenario("seed", overrides=SHORT)))
    code = (
        "import pickle, sys; from hydroarm.sim.simulate import simulate; "
        f"r = simulate(pickle.loads(open({str(blob)!r}, 'rb').read())); "
        f"r.save({str(tmp_path / 'a')!r}); print([m for m in {SCHEMAS!r} if m in sys.modules])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
    code = (
        "import sys\nfrom hydroarm.cli import main\ntry:\n"
        f"    main(['simulate', '--set', 'duration=0.3', '--out', {str(tmp_path / 'b')!r}])\n"
        "except SystemExit as e:\n"
        f"    print(e.code, [m for m in {SCHEMAS!r} if m in sys.modules])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "0 []"
    assert (tmp_path / "b" / "joint_torques.png").exists()


def _simulate_cli(tmp_path, *extra: str):
    args = ["simulate", "--set", "duration=0.3", "--out", str(tmp_path), "--json", *extra]
    res = CliRunner().invoke(cli, args, catch_exceptions=False)
    return res


def _check_run(tmp_path, res):
    from matplotlib.image import imread

    assert res.exit_code == 0, res.output
    doc = json.loads(res.output)
    want = simulate(load_scenario("seed", overrides=SHORT))
    got = [j["tracking_rms"] for j in doc["summary"]["joints"].values()]
    assert got == pytest.approx(want.tracking_rms.tolist(), rel=1e-12)
    names = {p.split("/")[-1] for p in doc["files"]}
    assert {"joints.csv", "joint_torques.png", "torque_by_effect.png"} <= names
    assert all(os.path.exists(p) for p in doc["files"])
    seq = want.plot(tmp_path.parent / f"{tmp_path.name}-here")  # drawn in one process
    for p in seq:
        assert np.array_equal(imread(p), imread(tmp_path / p.name)), p.name


def test_simulate_draws_here_where_it_cannot_fork(tmp_path, monkeypatch):
    import multiprocessing

    monkeypatch.setattr(multiprocessing, "get_all_start_methods", lambda: ["spawn"])
    _check_run(tmp_path / "out", _simulate_cli(tmp_path / "out"))


_PARENT = os.getpid()


def _die_in_a_worker(scenario: str, overrides: tuple[str, ...]):
    """simulate_cmd's scenario reader that kills the figure worker that runs it (the pool
    breaks); in this process it reads the scenario. (Module level: jobs pickle by name.)"""
    if os.getpid() != _PARENT:
        os._exit(3)
    return load_scenario(scenario, overrides=list(overrides))


def test_simulate_loads_and_draws_here_when_its_figure_workers_die(tmp_path, monkeypatch):
    from hydroarm.cli import simulate_cmd

    monkeypatch.setattr(simulate_cmd, "_load_scenario", _die_in_a_worker)
    _check_run(tmp_path / "out", _simulate_cli(tmp_path / "out"))


def test_an_invalid_scenario_is_reported_in_one_line(tmp_path):
    with pytest.raises(ScenarioError) as want:
        load_scenario("seed", overrides=["controller.kp=[1,2]"])
    res = CliRunner().invoke(
        cli, ["simulate", "--set", "controller.kp=[1,2]", "--out", str(tmp_path)]
    )
    assert res.exit_code != 0
    assert str(want.value).splitlines()[0] in res.output
    assert "Traceback" not in res.output
    assert not tmp_path.exists() or not any(tmp_path.iterdir())


def test_the_command_line_leaves_the_garbage_collector_frozen_at_exit():
    # main() registers gc.freeze at exit, so the interpreter's last collection skips what the
    # kernels loaded; a handler registered before main runs after it and sees the freeze
    code = (
        "import atexit, gc\n"
        "atexit.register(lambda: print('frozen', gc.get_freeze_count() > 0))\n"
        "from hydroarm.cli import main\n"
        "main(['--version'])\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert p.stdout.splitlines()[-1] == "frozen True"


@pytest.mark.parametrize("enabled", [True, False])
def test_warm_kernels_leaves_the_garbage_collector_as_it_found_it(enabled):
    import gc

    from hydroarm.sim.simulate import warm_kernels

    (gc.enable if enabled else gc.disable)()
    try:
        warm_kernels()
        assert gc.isenabled() is enabled
    finally:
        gc.enable()
