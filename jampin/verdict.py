"""The four verdicts of a jamming analysis."""

from __future__ import annotations

from enum import Enum


class Verdict(str, Enum):
    """What the analysis concluded at one configuration.

    * ``impossible``: jamming cannot occur (Theorem 1), proven by a certificate.
    * ``possible``: the jamming inequalities are feasible, shown by a witness.
    * ``undetermined``: neither proof could be verified (near-degenerate data or
      solver trouble); treat as possible.
    * ``not-stable``: the plan is not first-order stable here, so the test does
      not apply; the result says which condition failed and where.
    """

    IMPOSSIBLE = "impossible"
    POSSIBLE = "possible"
    UNDETERMINED = "undetermined"
    NOT_STABLE = "not-stable"

    def __str__(self) -> str:
        return self.value


#: Verdicts as integer codes, the way batched results store them: code ``i`` is
#: ``VERDICT_CODES[i]``.
VERDICT_CODES = tuple(Verdict)
#: The code of each verdict (in the order of :data:`VERDICT_CODES`).
IMPOSSIBLE, POSSIBLE, UNDETERMINED, NOT_STABLE = range(4)
