"""An interrupt that may have been lost, remembered until the work can raise it again.

An exception raised inside a C callback (llvmlite calls back into Python while
numba compiles) is reported as "Exception ignored" and dropped, and the run
would go on. The ``jampin`` command's SIGINT handler
(:func:`jampin.cli.interrupt.catch_interrupts`) sets this flag before it raises
``KeyboardInterrupt``; :func:`jampin.plan.executor.map_chunks` calls
:func:`raise_if_interrupted` between chunks of work. Without the command's
handler nothing sets the flag, and :func:`raise_if_interrupted` does nothing.

This module imports nothing, so the library's work loops depend on it and not on
the command line.
"""

from __future__ import annotations

_interrupted = False


def set_interrupted(interrupted: bool) -> None:
    """Remember an interrupt (True), or forget it (False)."""
    global _interrupted
    _interrupted = interrupted


def was_interrupted() -> bool:
    """True once the flag is set (by the command's SIGINT handler), until it is cleared."""
    return _interrupted


def raise_if_interrupted() -> None:
    """Raise ``KeyboardInterrupt`` if the flag is set (the interrupt's exception may have been lost)."""
    if _interrupted:
        raise KeyboardInterrupt
