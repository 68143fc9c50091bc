"""Ctrl-C while the ``jampin`` command is still importing its dependencies.

Importing Pinocchio, coal, Clarabel and numba takes seconds, before
:func:`jampin.cli.main` can catch anything. This module imports nothing heavy,
so the package can call :func:`interrupted_while_importing` from its own
imports: the command then ends as an interrupted run does (one line, exit 130),
and a library user gets the ``KeyboardInterrupt`` as usual.
"""

from __future__ import annotations

import os
import sys

EXIT_INTERRUPTED = 130  # the same code as jampin.cli_exit.EXIT_INTERRUPTED (tested)


def running_as_command() -> bool:
    """True when this interpreter runs the ``jampin`` console script or ``python -m jampin``."""
    if os.path.basename(sys.argv[0]) in ("jampin", "jampin.exe"):
        return True
    words = list(getattr(sys, "orig_argv", ()))
    return any(a == "-m" and b == "jampin" for a, b in zip(words, words[1:]))


def interrupted_while_importing() -> None:
    """End the command with one line and exit 130; return (to re-raise) for a library user."""
    if running_as_command():
        print("jampin: interrupted", file=sys.stderr)
        sys.stdout.flush()
        sys.stderr.flush()
        # Not SystemExit: an interrupt that passed through exec() inside a dependency's import
        # (scipy does that) leaves CPython set to re-kill itself with SIGINT at exit (code -2).
        # Nothing has been written yet, so there is nothing to clean up.
        os._exit(EXIT_INTERRUPTED)
