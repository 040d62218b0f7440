"""The ``hydroarm`` command line (click).

Layout: :mod:`hydroarm.cli.core` holds the root group :data:`cli`, the one-line error
handling and the shared helpers; each other module adds one command or command group.
Import stays light: rich (tables) loads only when a command renders them.
"""

from __future__ import annotations

import atexit
import gc
import sys
from typing import NoReturn

from hydroarm.cli import (  # noqa: F401  (importing a command module registers it)
    derive_cmd,
    dynamics_cmd,
    grip_cmd,
    kinematics_cmd,
    model_cmd,
    paper_cmd,
    simulate_cmd,
    trajectory_cmd,
)
from hydroarm.cli.core import PROG, HydroarmGroup, cli, emit_json, error_message, json_option
from hydroarm.cli.model_cmd import model_summary

__all__ = [
    "PROG",
    "HydroarmGroup",
    "cli",
    "emit_json",
    "error_message",
    "json_option",
    "main",
    "model_summary",
]


def main(argv: list[str] | None = None) -> NoReturn:
    """Entry point of the ``hydroarm`` script and ``python -m hydroarm``: runs the command
    line on ``argv`` (default: sys.argv[1:]) and exits with its status.

    At exit the objects are frozen out of the garbage collector (gc.freeze): the interpreter's
    last collection would otherwise walk everything the compiled kernels loaded, about 0.3 s
    after a simulation, to free memory the process is giving back anyway. atexit handlers and
    the teardown of modules still run; the command has closed its files by then."""
    atexit.register(gc.freeze)
    sys.exit(cli.main(args=argv, prog_name=PROG, standalone_mode=False))
