"""hydroarm.first_run: the cache marker, the one line of a first run, the stale-cache rule, and
the simulate command through them.

The mechanism's tests put the marker and Numba's cache in a temporary folder (NUMBA_CACHE_DIR)
and stub the compile step; the command's tests run `hydroarm simulate` for real on the warm
cache of this source tree, with the marker moved to a temporary file, so nothing here
recompiles the kernels nor touches the tree's own marker."""

from __future__ import annotations

import importlib.util
import json
import os
import sys
from pathlib import Path
from types import SimpleNamespace

import numba
import pytest
from click.testing import CliRunner

from hydroarm import first_run
from hydroarm.cli import cli
from hydroarm.first_run import COMPILE_LINE, FirstRun

#: the marker's real location rule (tests/conftest.py moves the marker for the session)
MARKER_PATH = first_run.marker_path
FIXED = SimpleNamespace(mode="simulate", integrator="rk4")
ADAPTIVE = SimpleNamespace(mode="simulate", integrator="adaptive")


@pytest.fixture
def cache(tmp_path, monkeypatch) -> SimpleNamespace:
    """Numba's cache and hydroarm's marker in a temporary folder (``folder``); the compile
    step stubbed (its calls recorded in ``compiled``)."""
    folder = tmp_path / "numba-cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(folder))
    monkeypatch.setattr(numba.config, "CACHE_DIR", str(folder))
    monkeypatch.setattr(first_run, "marker_path", MARKER_PATH)
    compiled: list = []
    monkeypatch.setattr(first_run, "compile_run", compiled.append)
    return SimpleNamespace(folder=folder, compiled=compiled)


def _said():
    lines: list[str] = []
    return lines, lines.append


def test_marker_written_once_the_run_has_compiled_and_the_line_shown_once(cache):
    lines, say = _said()
    first = FirstRun(say)  # no marker: nothing said until the run is known (it may be invalid)
    assert lines == []
    first.compile(FIXED)
    assert lines == [COMPILE_LINE] and cache.compiled == [FIXED]
    assert not first_run.marker_path().exists()  # written once the run has used them
    first.done(FIXED)
    marker = first_run.marker_path()
    assert marker == cache.folder / first_run.MARKER_NAME
    data = json.loads(marker.read_text(encoding="utf-8"))
    assert data["key"] == first_run.cache_key() and data["runs"] == ["fixed"]
    assert lines == [COMPILE_LINE]

    again = FirstRun(say)  # the next run: silent, compiles nothing
    again.compile(FIXED)
    again.done(FIXED)
    assert lines == [COMPILE_LINE] and cache.compiled == [FIXED]

    other = FirstRun(say)  # a kind of run not compiled yet: said when it is known
    assert lines == [COMPILE_LINE]
    other.compile(ADAPTIVE)
    other.done(ADAPTIVE)
    assert lines == [COMPILE_LINE, COMPILE_LINE] and cache.compiled == [FIXED, ADAPTIVE]
    assert json.loads(marker.read_text(encoding="utf-8"))["runs"] == ["adaptive", "fixed"]


def _fake_cache_files() -> tuple[list[Path], list[Path]]:
    """A cache file of every compiled module of hydroarm where Numba would put it, and files
    that are not hydroarm's (another package's module, another kind of file)."""
    modules = first_run.compiled_modules()
    (folder,) = first_run.cache_folders(modules[:1])
    ours, others = [], []
    for path in modules:
        (where,) = first_run.cache_folders([path])
        for suffix in ("nbi", "0.nbc"):
            f = where / f"{path.stem}.some_function-12.py311.{suffix}"
            f.write_bytes(b"x")
            ours.append(f)
    for name in ("otherpkg.f-3.py311.nbi", f"{modules[0].stem}.pyc", "notes.txt"):
        (folder / name).write_bytes(b"x")
        others.append(folder / name)
    return ours, others


def test_a_stale_key_deletes_hydroarm_cache_files_before_compiling(cache):
    ours, others = _fake_cache_files()
    assert len(ours) >= 2 * 13 and all(f.is_file() for f in ours)  # every compiled module
    first_run.write_marker(["fixed"])
    lines, say = _said()
    FirstRun(say)  # the key is today's: nothing deleted, nothing said
    assert lines == [] and all(f.is_file() for f in ours)

    marker = first_run.marker_path()
    data = json.loads(marker.read_text(encoding="utf-8"))
    marker.write_text(json.dumps({**data, "key": "0" * 64}), encoding="utf-8")  # stale
    first = FirstRun(say)  # deleted before anything loads
    assert not any(f.exists() for f in ours)
    assert all(f.is_file() for f in others)
    assert not marker.exists() and first.runs == set()
    first.compile(FIXED)
    assert lines == [COMPILE_LINE] and cache.compiled == [FIXED]


def test_the_key_follows_the_compiled_modules_source_only(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "jit.py").write_text("OPTIONS = {}\n", encoding="utf-8")
    kernel = pkg / "sub" / "kernel_nb.py"
    kernel.write_text("from hydroarm.jit import kernel\n\nX = 1\n", encoding="utf-8")
    plain = pkg / "plain.py"
    plain.write_text("Y = 1\n", encoding="utf-8")
    assert first_run.compiled_modules(pkg) == [pkg / "jit.py", kernel]
    key = first_run.cache_key(pkg)
    plain.write_text("Y = 2\n", encoding="utf-8")  # not compiled: same key
    assert first_run.cache_key(pkg) == key
    kernel.write_text("from hydroarm.jit import kernel\n\nX = 2\n", encoding="utf-8")
    changed = first_run.cache_key(pkg)
    assert changed != key
    (pkg / "jit.py").write_text("OPTIONS = {'fastmath': True}\n", encoding="utf-8")
    assert first_run.cache_key(pkg) not in (key, changed)  # an option changed


@pytest.mark.parametrize("numba_cache_dir", [False, True])
def test_cache_folders_are_where_numba_writes(tmp_path, monkeypatch, numba_cache_dir):
    """A function compiled with cache=True in a module of a package: Numba writes its
    index where cache_folders says, and stale_files finds it."""
    if numba_cache_dir:
        monkeypatch.setattr(numba.config, "CACHE_DIR", str(tmp_path / "nc"))
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "jit.py").write_text("", encoding="utf-8")
    src = pkg / "tiny_nb.py"
    src.write_text(
        "from hydroarm.jit import jit\n\n\n@jit\ndef twice(x):\n    return 2.0 * x\n",
        encoding="utf-8",
    )
    spec = importlib.util.spec_from_file_location("tiny_nb_for_first_run", src)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.twice(1.5) == 3.0
    (folder,) = first_run.cache_folders([src])
    assert (folder == src.parent / "__pycache__") is not numba_cache_dir
    written = sorted(folder.glob("tiny_nb.twice-*.nb[ic]"))
    assert len(written) == 2  # the index and one overload
    assert first_run.stale_files(pkg) == written


# ---- the command, for real, on this tree's warm cache ----------------------------------------


@pytest.fixture
def marker(tmp_path, monkeypatch) -> Path:
    """The marker moved to a temporary file (the tree's own is left alone), and a guard: the
    tree's cache files must not be deleted here."""
    path = tmp_path / first_run.MARKER_NAME
    monkeypatch.setattr(first_run, "marker_path", lambda package=first_run.PACKAGE: path)

    def refuse(package=first_run.PACKAGE):
        raise AssertionError("the warm cache would be deleted")

    monkeypatch.setattr(first_run, "clear_stale", refuse)
    return path


def _simulate(tmp_path: Path):
    args = ["simulate", "--out", str(tmp_path / "out"), "--set", "duration=0.3", "--no-plots"]
    return CliRunner().invoke(cli, args, catch_exceptions=False)


def test_simulate_with_a_current_marker_says_nothing(tmp_path, marker):
    first_run.write_marker(["fixed"])
    r = _simulate(tmp_path)
    assert r.exit_code == 0, r.output
    assert COMPILE_LINE not in r.stderr and "compiling" not in r.output
    assert "seed: 0.3 s, 31 samples" in r.stdout


def test_simulate_compiles_a_new_kind_of_run_through_the_mechanism(tmp_path, marker, monkeypatch):
    """The key is today's but the marker lists no fixed-step run: the command says so in one
    line on stderr (not on --json's stdout), compiles in two processes (the arm's leaves then
    the loop here, the fluid stage then the post-processing forked; loaded from the warm
    cache), runs, and adds the kind to the marker."""
    first_run.write_marker([])
    calls = []
    real = first_run.run_in_parallel
    monkeypatch.setattr(first_run, "run_in_parallel", lambda cols: calls.append(cols) or real(cols))
    args = ["simulate", "--out", str(tmp_path / "out"), "--set", "duration=0.3", "--no-plots"]
    r = CliRunner().invoke(cli, [*args, "--json"], catch_exceptions=False)
    assert r.exit_code == 0, r.output
    assert r.stderr.splitlines().count(f"hydroarm: {COMPILE_LINE}") == 1
    assert json.loads(r.stdout)["summary"]["samples"] == 31  # stdout is the JSON only
    assert len(calls) == 1 and [len(c) for c in calls[0]] == [3, 3]  # two processes, 3 phases
    assert json.loads(marker.read_text(encoding="utf-8"))["runs"] == ["fixed"]
    r = _simulate(tmp_path)  # and the next run is silent
    assert r.exit_code == 0 and COMPILE_LINE not in r.stderr


def test_short_scenario_keeps_the_kernels_argument_types():
    """The compile step's run: the scenario cut to two output samples and nothing else."""
    import hydroarm

    sc = hydroarm.load_scenario("seed")
    short = first_run.short_scenario(sc)
    assert short.steps == 2 * sc.output_every and short.samples == 3
    assert (short.dt, short.model, short.environment) == (sc.dt, sc.model, sc.environment)
    assert first_run.run_kind(short) == first_run.run_kind(sc) == "fixed"


def test_import_of_first_run_leaves_numba_out():
    import subprocess

    code = "import hydroarm.first_run as f, sys; f.compiled_runs(); print('numba' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_compile_kernels_keeps_the_marker(cache, monkeypatch):
    """hydroarm.warmup.compile_kernels (the test session's warm-up) follows the same rule: a
    stale marker deletes hydroarm's cache files first; the marker then lists what it ran
    (its compiling runs stubbed here)."""
    from hydroarm import warmup

    ours, others = _fake_cache_files()
    monkeypatch.setattr(warmup, "_dynamics", lambda env: None)
    monkeypatch.setattr(warmup, "_runs", lambda: {"fixed", "prescribed"})
    warmup.compile_kernels()
    assert not any(f.exists() for f in ours) and all(f.is_file() for f in others)
    data = json.loads(first_run.marker_path().read_text(encoding="utf-8"))
    assert data["runs"] == ["fixed", "prescribed"] and data["key"] == first_run.cache_key()
    ours, _ = _fake_cache_files()
    warmup.compile_kernels()  # the marker current: nothing deleted
    assert all(f.is_file() for f in ours)


def _tiny_module(tmp_path: Path, name: str, monkeypatch):
    """A module of one function compiled with hydroarm.jit's options (cache=True), imported
    under ``name`` (Numba's cached functions refer to their module by name)."""
    src = tmp_path / f"{name}.py"
    src.write_text(
        "from hydroarm.jit import jit\n\n\n@jit\ndef twice(x):\n    return 2.0 * x\n",
        encoding="utf-8",
    )
    spec = importlib.util.spec_from_file_location(name, src)
    module = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, name, module)
    spec.loader.exec_module(module)
    return module


def test_parallel_compiles_of_one_function_keep_its_cache_index_whole(cache, tmp_path, monkeypatch):
    """Two processes compiling two signatures of one function (run_in_parallel, Numba's cache
    writes locked): its index names both, each its own data file, each loading as itself."""
    import pickle

    import numpy as np

    module = _tiny_module(tmp_path, "tiny_parallel_nb", monkeypatch)
    first_run.run_in_parallel([[lambda: module.twice(1.5)], [lambda: module.twice(np.int64(3))]])
    assert first_run.marker_path().with_name("hydroarm-kernels.lock").is_file()
    (index,) = first_run.cache_folders([Path(module.__file__)])
    (nbi,) = index.glob("tiny_parallel_nb.twice-*.nbi")
    with open(nbi, "rb") as f:
        pickle.load(f)  # Numba's version
        _, overloads = pickle.loads(f.read())
    assert len(overloads) == 2 and len(set(overloads.values())) == 2
    fresh = _tiny_module(tmp_path, "tiny_parallel_nb", monkeypatch)  # a new dispatcher
    assert fresh.twice(1.5) == 3.0 and fresh.twice(np.int64(3)) == 6.0
    assert sorted(str(s) for s in fresh.twice.stats.cache_hits) == sorted(
        str(s) for s in fresh.twice.signatures
    )


def test_run_in_parallel_runs_phases_in_order_across_processes(tmp_path):
    """A column's second job starts only after every column's first job has ended: the forked
    process's second job sees what this process's first job wrote, and this process's second
    job what the forked one's first wrote."""
    import time

    a, b = tmp_path / "a", tmp_path / "b"

    def slow_write(path):
        time.sleep(0.5)
        path.write_text("done", encoding="utf-8")

    def check(path, out):
        out.write_text(path.read_text(encoding="utf-8") if path.exists() else "missing")

    seen_here, seen_there = tmp_path / "here", tmp_path / "there"
    first_run.run_in_parallel(
        [
            [lambda: slow_write(a), lambda: check(b, seen_here)],
            [lambda: slow_write(b), lambda: check(a, seen_there)],
        ]
    )
    assert seen_here.read_text() == "done" and seen_there.read_text() == "done"


def test_run_in_parallel_does_not_wait_for_a_process_that_died(tmp_path):
    """A forked process that exits in its first job (a crash) does not hold this process at
    the phase's end: its second job runs at once."""
    import time

    out = tmp_path / "second"
    t0 = time.monotonic()
    first_run.run_in_parallel(
        [[lambda: None, lambda: out.write_text("ran")], [lambda: os._exit(3), lambda: None]]
    )
    assert out.read_text() == "ran" and time.monotonic() - t0 < 30.0


LEAVES_PROBE = """
import json
import os
import hydroarm
from hydroarm.dynamics.aba import aba_passes
from hydroarm.dynamics.kinematics_nb import kinematics_pass
from hydroarm.dynamics.rnea import rnea_forces
from hydroarm.first_run import _algorithms, _loop, _mass_matrices, _postprocess, _stage, _states
from hydroarm.plant.compiled import forward_state, inverse_state
from hydroarm.hydro.stage_nb import fluid_stage

out = {}
for name in ("seed", "seed_waves"):
    sets = [] if name == "seed" else [
        "environment.surface_z=3.0", "environment.depth=20.0",
        "environment.waves=[{height=0.6,period=4.0,direction_deg=30.0}]",
    ]
    sc = hydroarm.load_scenario("seed", overrides=["duration=0.05", *sets])
    _algorithms(sc)
    _stage(sc)
    _states(sc)
    _mass_matrices(sc)
    kernels = (fluid_stage, kinematics_pass, rnea_forces, aba_passes, inverse_state, forward_state)
    before = {k.py_func.__name__: len(k.signatures) for k in kernels}
    _loop(sc)
    _postprocess(sc)
    after = {k.py_func.__name__: len(k.signatures) for k in kernels}
    out[name] = [before, after]
print(json.dumps(out))
"""


def test_compile_leaves_compiles_the_signatures_the_run_uses():
    """The first phases' kernels (plant/compiled.py compile_stage_leaf,
    compile_algorithm_leaves, compile_state_kernels) are the very overloads the loop and the
    post-processing call: a run after them adds no signature (else the split would compile
    them twice), in uniform flow and in field mode (a fresh process, where no other test has
    called the kernels)."""
    import subprocess

    out = subprocess.run(
        [sys.executable, "-c", LEAVES_PROBE], capture_output=True, text=True, check=True,
        env={**os.environ, "MPLBACKEND": "Agg"},
    )  # fmt: skip
    report = json.loads(out.stdout.strip().splitlines()[-1])
    uniform_before, uniform_after = report["seed"]
    assert uniform_before == uniform_after == dict.fromkeys(uniform_before, 1), report
    waves_before, waves_after = report["seed_waves"]
    # field mode: the stage's second signature (field = np.True_), the algorithms' same one
    assert waves_before == waves_after, report
    assert waves_after["fluid_stage"] == 2 and waves_after["aba_passes"] == 1, report
    assert waves_after["forward_state"] == 2, report  # field None and np.True_


def test_run_in_parallel_takes_columns_of_different_lengths(tmp_path):
    """A column with fewer phases than the others holds nobody up: the forked column's later
    jobs run at once after this process's only one (no wait for phases it does not have,
    though this process is still alive, joining)."""
    import time

    out = tmp_path / "third"
    t0 = time.monotonic()
    first_run.run_in_parallel(
        [[lambda: None], [lambda: None, lambda: None, lambda: out.write_text("ran")]]
    )
    assert out.read_text() == "ran" and time.monotonic() - t0 < 30.0
