"""The first run: hydroarm's cache marker, the stale-cache rule, and the kernels compiled once.

Every compiled function is cached by Numba on disk (``cache=True``, hydroarm.jit). Numba checks
a cached function against its *own* source file only: after an edit of a kernel, the cached
machine code of the functions in other files that call it (the loop, the batch entry points) is
loaded as it was. hydroarm therefore keeps a marker of its own next to Numba's cache
(:func:`marker_path`: the package's ``__pycache__``, or ``NUMBA_CACHE_DIR`` when set), a small
JSON file written once the kernels of a run are compiled, holding :func:`cache_key`: hydroarm's
version, Numba's, and a hash of the source of every compiled module (those that import
hydroarm.jit, and hydroarm.jit itself, whose options the cache does not record either). When
the marker is missing or its key differs, hydroarm's ``*.nbi``/``*.nbc`` files are deleted
(:func:`clear_stale`) before anything loads; once the scenario is read, the command says in one
line on stderr that it compiles the kernels once (:data:`COMPILE_LINE`), and
:func:`compile_run` compiles the run's kernels in two processes side by side, in two phases:
the plant's leaves (the kinematics pass, RNEA and ABA here, the fluid stage in a forked
process), then the integration loop here and the post-processing (inverse and forward
dynamics, the fluid's breakdown) there, each on a two-sample version of the run; both write
Numba's cache, and the run then finds its kernels compiled. The marker lists the kinds of
run compiled (run_kind): a new kind compiles the same way, without deleting anything. Later
runs find the marker and load the cache.

This module imports neither Numba nor the kernels on the path of a run whose marker is
current (:func:`compiled_runs`: the compiled modules read and hashed, a few ms).
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import os
import re
import time
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path

from hydroarm import __version__
from hydroarm.fileio import write_atomic

#: the package's source folder
PACKAGE = Path(__file__).resolve().parent
#: the marker's file name (in the cache folder, marker_path)
MARKER_NAME = "hydroarm-kernels.json"
#: the line the simulate command prints (stderr) when it compiles the kernels
COMPILE_LINE = "compiling the simulation kernels once (about half a minute; later runs load them)"
#: the longest a forked compile process waits for a sibling (s)
WAIT_LIMIT = 600.0
#: a module compiled with the decorators of hydroarm.jit (tests/test_jit.py's rule)
_USES_JIT = re.compile(r"^\s*from hydroarm\.jit import", re.MULTILINE)


def compiled_modules(package: Path = PACKAGE) -> list[Path]:
    """The source files whose functions Numba compiles and caches: ``jit.py`` and every
    module that imports it, sorted."""
    return sorted(_compiled_sources(package))


def _compiled_sources(package: Path) -> dict[Path, bytes]:
    """compiled_modules' files and their bytes (a few ms: every module read once)."""
    found = {package / "jit.py": (package / "jit.py").read_bytes()}
    for root, dirs, files in os.walk(package):
        dirs[:] = [d for d in dirs if d != "__pycache__"]  # Numba's cache: hundreds of files
        for name in files:
            if name.endswith(".py"):
                with open(os.path.join(root, name), "rb") as f:  # os, not pathlib: 3× faster
                    data = f.read()
                if b"from hydroarm.jit import" in data and _USES_JIT.search(data.decode()):
                    found[Path(root, name)] = data
    return found


def cache_key(package: Path = PACKAGE) -> str:
    """A SHA-256 of hydroarm's version, Numba's (its version file), and every compiled
    module's path and source: the key the marker holds."""
    h = hashlib.sha256(f"hydroarm {__version__}; numba ".encode())
    h.update(_numba_version_file().read_bytes() + b"\0")
    sources = _compiled_sources(package)
    for path in sorted(sources):
        h.update(path.relative_to(package).as_posix().encode() + b"\0")
        h.update(sources[path] + b"\0")
    return h.hexdigest()


def _numba_version_file() -> Path:
    """Numba's version file (its ``_version.py``, else its ``__init__.py``), found without
    importing Numba (importlib.metadata costs ≈ 0.1-0.3 s at start-up)."""
    import importlib.util

    spec = importlib.util.find_spec("numba")
    folder = Path(spec.origin).parent  # type: ignore[union-attr, arg-type]
    version = folder / "_version.py"
    return version if version.is_file() else folder / "__init__.py"


def marker_path(package: Path = PACKAGE) -> Path:
    """Where the marker is: ``NUMBA_CACHE_DIR`` when set, else the package's ``__pycache__``
    (where Numba caches the kernels), else, when the package's folder is read-only, Numba's
    user-wide cache folder (where Numba falls back to)."""
    user = os.environ.get("NUMBA_CACHE_DIR")
    if user:
        return Path(user) / MARKER_NAME
    tree = package / "__pycache__"
    if os.access(tree if tree.is_dir() else package, os.W_OK):
        return tree / MARKER_NAME
    from numba.misc.appdirs import AppDirs

    return Path(AppDirs(appname="numba", appauthor=False).user_cache_dir) / MARKER_NAME


def run_kind(sc) -> str:
    """The kind of run ``sc`` is, as far as its kernels go: "prescribed", "adaptive" (the
    ODE solver's right-hand side) or "fixed" (the compiled fixed-step loop, RK4 or Euler)."""
    if sc.mode == "prescribed":
        return "prescribed"
    return "adaptive" if sc.integrator == "adaptive" else "fixed"


def compiled_runs(package: Path = PACKAGE) -> set[str] | None:
    """The kinds of run (run_kind) whose kernels the marker says are compiled from today's
    sources; None when the marker is missing or holds another key (the cache is stale)."""
    try:
        data = json.loads(marker_path(package).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("key") != cache_key(package):
        return None
    runs = data.get("runs")
    return {str(r) for r in runs} if isinstance(runs, list) else set()


def write_marker(runs: Iterable[str], package: Path = PACKAGE) -> Path:
    """Write the marker: today's key and the kinds of run ``runs`` whose kernels are compiled
    (atomically); returns its path."""
    path = marker_path(package)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = {"key": cache_key(package), "hydroarm": __version__, "runs": sorted(set(runs))}
    write_atomic(path, json.dumps(data, indent=2) + "\n")
    return path


class FirstRun:
    """The first-run steps of a command that runs a scenario. Made before any kernel loads:
    when the marker is missing or stale, the stale cache files are deleted. ``compile(sc)``
    then, when the marker does not list the run's kind, says COMPILE_LINE and compiles the
    run's kernels side by side (compile_run); ``done(sc)`` adds the kind to the marker once the
    run has used them. An invalid scenario (no compile) says nothing."""

    def __init__(self, say: Callable[[str], None], package: Path = PACKAGE):
        self.say, self.package = say, package
        runs = compiled_runs(package)
        if runs is None:
            clear_stale(package)
        self.runs: set[str] = runs or set()

    def compile(self, sc) -> None:
        if run_kind(sc) in self.runs:
            return
        self.say(COMPILE_LINE)
        compile_run(sc)

    def done(self, sc) -> None:
        kind = run_kind(sc)
        if kind not in self.runs:
            self.runs.add(kind)
            with contextlib.suppress(OSError):  # unwritable: the next run says the line again
                write_marker(self.runs, self.package)


def cache_folders(files: Iterable[Path]) -> set[Path]:
    """The folders Numba caches ``files``' functions in, by Numba's own rule (its first
    locator that applies: ``NUMBA_CACHE_DIR``, the source's ``__pycache__``, the user-wide
    cache)."""
    from numba.core import caching

    # the class that picks a function's locator (CacheImpl; _CacheImpl before Numba 0.60)
    impl = getattr(caching, "CacheImpl", None) or caching._CacheImpl

    def probe() -> None:  # a function for the locators (they read its first line number)
        pass

    folders = set()
    for path in files:
        for cls in impl._locator_classes:
            locator = cls.from_function(probe, str(path))
            if locator is not None:
                folders.add(Path(locator.get_cache_path()))
                break
    return folders


def stale_files(package: Path = PACKAGE) -> list[Path]:
    """hydroarm's Numba cache files: ``<module>.<function>-<line>.py*.nbi`` / ``.nbc`` of each
    compiled module, in the folder Numba caches it in."""
    modules = compiled_modules(package)
    found = []
    for folder in cache_folders(modules):
        for path in modules:
            found += folder.glob(f"{glob_escape(path.stem)}.*.nb[ic]")
    return sorted(set(found))


def glob_escape(text: str) -> str:
    return re.sub(r"([*?\[])", r"[\1]", text)


def clear_stale(package: Path = PACKAGE) -> int:
    """Delete hydroarm's Numba cache files (stale_files) and the marker; returns how many
    cache files were deleted."""
    files = stale_files(package)
    for path in [*files, marker_path(package)]:
        with contextlib.suppress(OSError):  # a file Numba cannot replace either: it recompiles
            path.unlink(missing_ok=True)
    return len(files)


def run_in_parallel(columns: list[list[Callable[[], None]]]) -> None:
    """Run ``columns[0]`` here and each other column in a forked process, in phases: every
    process runs its column's first job, waits until the others have finished theirs, then
    runs its second, and so on (the compilations of independent entry points side by side:
    Numba compiles one function at a time per process; a later phase finds what the earlier
    ones compiled in Numba's cache). Where processes cannot be forked, or a forked one fails,
    nothing is lost: the run compiles what is still missing itself, and no process waits for
    one that has exited (a forked process for its siblings at most WAIT_LIMIT s)."""
    import multiprocessing

    if "fork" not in multiprocessing.get_all_start_methods():
        for column in columns:
            for job in column:
                _quiet(job)
        return
    ctx = multiprocessing.get_context("fork")
    phases = max(len(c) for c in columns)
    done = [[ctx.Event() for _ in range(phases)] for _ in columns]
    here = os.getpid()
    forked: list = []

    def alive(c: int) -> bool:  # column c's process, as far as this process can tell
        if os.getpid() == here:
            return c == 0 or forked[c - 1].is_alive()
        return os.getppid() == here if c == 0 else time.monotonic() < deadline

    def run(me: int) -> None:
        for k, job in enumerate(columns[me]):
            _quiet(job)
            done[me][k].set()
            for c in range(len(columns)):
                while c != me and k + 1 < len(columns[me]) and not done[c][k].wait(0.2):
                    if not alive(c):
                        break
        for event in done[me]:  # a shorter column: the others need not wait for its phases
            event.set()

    with cache_writes_locked(marker_path().with_name("hydroarm-kernels.lock")):
        deadline = time.monotonic() + WAIT_LIMIT
        forked += [ctx.Process(target=run, args=(c,), daemon=True) for c in range(1, len(columns))]
        for p in forked:
            p.start()
        run(0)
        for p in forked:
            p.join()


@contextlib.contextmanager
def cache_writes_locked(lock: Path):
    """Numba's cache writes serialised across processes by an exclusive lock on the file
    ``lock`` (the processes forked meanwhile inherit it). Numba adds an entry to a function's
    index by reading it, naming the entry's data file by its count and writing both; two
    processes adding two signatures of one callee at once (the loop's and the post-processing's
    ``rnea_core``) can interleave, and the index then names the other's data file. Without
    Numba's ``IndexDataCacheFile.save`` (another Numba release), nothing is locked."""
    import fcntl

    from numba.core import caching

    cls = getattr(caching, "IndexDataCacheFile", None)
    save = getattr(cls, "save", None)
    if save is None:
        yield
        return

    def locked_save(self, key, data):
        with open(lock, "a") as f:
            fcntl.flock(f, fcntl.LOCK_EX)  # released when the file closes
            return save(self, key, data)

    lock.parent.mkdir(parents=True, exist_ok=True)
    cls.save = locked_save
    try:
        yield
    finally:
        cls.save = save


def _quiet(job: Callable[[], None]) -> None:
    """``job()`` with its warnings (the small case's Reynolds-range notes) silenced; an error
    of it (a run that the real run will report properly) is dropped."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with contextlib.suppress(Exception):  # the run itself raises it, with its message
            job()


def short_scenario(sc):
    """``sc`` cut to its first few steps (two output samples, one control period): the same
    kernels with the same argument types, compiled in a fraction of a second of running."""
    period = math.lcm(int(sc.control_every), int(sc.output_every))
    return dataclasses.replace(sc, duration=min(sc.duration, 2 * period * sc.dt))


def _loop(sc) -> None:
    """The integration (or, for a prescribed run, the whole run) of ``sc`` cut short."""
    from hydroarm.sim import simulate as sim

    short = short_scenario(sc)
    if sc.mode == "prescribed":
        from hydroarm.sim.prescribed import run_prescribed

        run_prescribed(short)
    elif sc.integrator == "adaptive":
        sim.run_adaptive(short)
    else:
        sim.run_fixed_step(short)


def _postprocess(sc) -> None:
    """The post-processing of a two-sample run of ``sc`` at its initial state (build_result:
    forward and inverse dynamics, the fluid's breakdown and power)."""
    import numpy as np

    from hydroarm.sim.simulate import build_result

    n = sc.model.dof
    t = np.arange(2) * sc.dt
    X = np.tile(np.concatenate([sc.q0, sc.qd0]).astype(float), (2, 1))
    zero = np.zeros((2, n))
    build_result(sc, t, X, zero, zero.copy(), np.zeros((0, 3)), {})


def _stage(sc) -> None:
    """The fluid stage of ``sc``'s run (plant/compiled.py compile_stage_leaf)."""
    from hydroarm.plant.api import fluid_arrays
    from hydroarm.plant.compiled import compile_stage_leaf

    compile_stage_leaf(*fluid_arrays(sc.model, sc.environment))


def _algorithms(sc) -> None:
    """The kinematics pass, RNEA and ABA of ``sc``'s run (compile_algorithm_leaves)."""
    from hydroarm.plant.api import fluid_arrays
    from hydroarm.plant.compiled import compile_algorithm_leaves

    compile_algorithm_leaves(fluid_arrays(sc.model, sc.environment)[0])


def _states(sc) -> None:
    """The plant's per-state kernels of ``sc``'s run (compile_state_kernels)."""
    from hydroarm.plant.api import fluid_arrays
    from hydroarm.plant.compiled import compile_state_kernels

    compile_state_kernels(*fluid_arrays(sc.model, sc.environment))


def _mass_matrices(sc) -> None:
    """The mass matrices the post-processing's energy takes (rigid, and in the run's fluid)."""
    from hydroarm.plant.api import mass_matrix

    mass_matrix(sc.model, sc.q0)
    mass_matrix(sc.model, sc.q0, env=sc.environment, base=sc.base)


def compile_run(sc) -> None:
    """Compile the kernels of the run ``sc`` into Numba's cache, in two processes
    (run_in_parallel), in three phases of about equal halves: the plant's leaves (the
    kinematics pass, RNEA and ABA here, the fluid stage in the forked process); the per-state
    plant here, the mass matrices there; the loop here and the post-processing there, each
    finding what the other compiled in the cache. A prescribed run (its own post-processing)
    compiles in one piece here."""
    if sc.mode == "prescribed":
        run_in_parallel([[lambda: _loop(sc)]])
        return
    run_in_parallel(
        [
            [lambda: _algorithms(sc), lambda: _states(sc), lambda: _loop(sc)],
            [lambda: _stage(sc), lambda: _mass_matrices(sc), lambda: _postprocess(sc)],
        ]
    )


__all__ = [
    "COMPILE_LINE",
    "MARKER_NAME",
    "cache_key",
    "clear_stale",
    "compile_run",
    "compiled_modules",
    "FirstRun",
    "cache_writes_locked",
    "compiled_runs",
    "run_kind",
    "marker_path",
    "run_in_parallel",
    "stale_files",
    "write_marker",
]
