"""Test-session set-up: with pytest-xdist (``pytest -n auto``), the controller compiles every
Numba kernel into the on-disk cache before the workers start, so that the workers load the
kernels rather than each compiling the same ones (hydroarm.warmup). The simulate command's
first-run marker is moved to a session folder (first_run_marker)."""

from __future__ import annotations

import time

import pytest


def pytest_configure(config) -> None:
    if hasattr(config, "workerinput"):  # an xdist worker: the controller has compiled
        return
    if not getattr(config.option, "numprocesses", None):  # one process: compiles as it goes
        return
    from hydroarm.warmup import compile_kernels

    t0 = time.perf_counter()
    compile_kernels()
    reporter = config.pluginmanager.get_plugin("terminalreporter")
    if reporter is not None:
        seconds = time.perf_counter() - t0
        reporter.write_line(f"hydroarm: kernels compiled or loaded in {seconds:.1f} s")


@pytest.fixture(autouse=True, scope="session")
def first_run_marker(tmp_path_factory):
    """The first-run marker of the commands run in this process in a session folder, current
    for every kind of run: they neither print the first-run line into the output the tests
    read nor delete the tree's cache (tests/test_first_run.py tests both, with its own)."""
    from hydroarm import first_run

    path = tmp_path_factory.mktemp("first-run") / first_run.MARKER_NAME
    patch = pytest.MonkeyPatch()
    patch.setattr(first_run, "marker_path", lambda package=first_run.PACKAGE: path)
    first_run.write_marker(["adaptive", "fixed", "prescribed"])
    yield path
    patch.undo()
