"""Ctrl-C in the ``jampin`` command: one line, exit 130, wherever it lands.

Importing Pinocchio, coal, Clarabel and numba takes seconds, before
:func:`jampin.cli.main.main` can catch anything. This module imports nothing heavy,
so the package can call :func:`interrupted_while_importing` from its own
imports: the command then ends as an interrupted run does, and a library user
gets the ``KeyboardInterrupt`` as usual. Once the command runs,
:func:`catch_interrupts` is its SIGINT handling (an interrupt lost inside a C
callback is raised again between chunks of work: the handler sets the flag of
:mod:`jampin.plan.interrupt_flag`, which the library's work loops read).
"""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable

from jampin.plan import interrupt_flag

EXIT_INTERRUPTED = 130  # the exit code of an interrupted run (jampin.cli.exit_codes.EXIT_CODES)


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


def catch_interrupts() -> Callable[[], None]:
    """Install the command's SIGINT handling; returns the function that puts Python's back.

    Like Python's own handler it raises ``KeyboardInterrupt``; it also remembers the
    interrupt (in :mod:`jampin.plan.interrupt_flag`), because an exception raised inside a
    C callback (llvmlite calls back into Python while numba compiles) is reported as
    "Exception ignored" and dropped, and the run would go on:
    :func:`jampin.plan.interrupt_flag.raise_if_interrupted` raises it again between
    chunks of work. Reports of such lost interrupts, and once interrupted every
    report of an object half-built by the interrupted code, are not printed: the run
    says "jampin: interrupted" once.
    """
    interrupt_flag.set_interrupted(False)
    handler, hook = signal.signal(signal.SIGINT, _on_interrupt), sys.unraisablehook

    def unraisable(report: object) -> None:
        if not (interrupt_flag.was_interrupted() or issubclass(report.exc_type, KeyboardInterrupt)):
            hook(report)

    sys.unraisablehook = unraisable

    def restore() -> None:
        signal.signal(signal.SIGINT, handler)
        sys.unraisablehook = hook
        interrupt_flag.set_interrupted(False)

    return restore


def _on_interrupt(_signum: int, _frame: object) -> None:
    interrupt_flag.set_interrupted(True)
    raise KeyboardInterrupt
