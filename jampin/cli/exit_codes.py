"""Exit codes of the ``jampin`` command and the error for a wrong argument."""

from __future__ import annotations

from collections.abc import Sequence

from jampin.cli.interrupt import EXIT_INTERRUPTED
from jampin.verdict import Verdict

EXIT_IMPOSSIBLE = 0
EXIT_USAGE = 2
EXIT_POSSIBLE = 3
EXIT_UNDETERMINED = 4
EXIT_NOT_STABLE = 5
EXIT_BROKEN_PIPE = 141  # 128 + SIGPIPE, as a shell reports a command killed by a closed pipe
EXIT_CODES = {
    EXIT_IMPOSSIBLE: "jamming is impossible at every analysed configuration (or: command done)",
    1: "internal error (a bug: please report it with the traceback)",
    EXIT_USAGE: "usage or input error: bad arguments, or a scene file that is wrong",
    EXIT_POSSIBLE: "jamming is possible at some analysed configuration",
    EXIT_UNDETERMINED: "undetermined at some configuration (no proof either way), none possible",
    EXIT_NOT_STABLE: "not first-order stable at some configuration, none possible or undetermined",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C): no partial file is left; the manifest says so",
    EXIT_BROKEN_PIPE: "standard output was closed early (broken pipe): the printed verdicts are incomplete",
}
VERDICT_EXIT = {
    Verdict.IMPOSSIBLE: EXIT_IMPOSSIBLE,
    Verdict.POSSIBLE: EXIT_POSSIBLE,
    Verdict.UNDETERMINED: EXIT_UNDETERMINED,
    Verdict.NOT_STABLE: EXIT_NOT_STABLE,
}


class UsageError(Exception):
    """A command-line argument that is wrong; the message says what would be valid."""


def exit_code(verdicts: Sequence[Verdict]) -> int:
    """The exit code for the verdicts of one command: the most serious one wins.

    Order: possible (3) > undetermined (4) > not-stable (5) > impossible (0).
    """
    for verdict in (Verdict.POSSIBLE, Verdict.UNDETERMINED, Verdict.NOT_STABLE):
        if verdict in verdicts:
            return VERDICT_EXIT[verdict]
    return EXIT_IMPOSSIBLE
