"""The decision of a stack of jamming systems as arrays (:class:`BatchDecision`), and the codes
of the methods that reach a verdict."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: How a verdict was reached, as integer codes (``JamResult.method`` names them):
#: code ``i`` is ``METHODS[i]``.
METHODS = ("rows", "lp", "stability", "vertices")
#: The code of each method (in the order of :data:`METHODS`).
ROWS, LP, STABILITY, VERTICES = range(4)


@dataclass(frozen=True)
class BatchDecision:
    """Decisions of a stack of B jamming systems, as arrays.

    Attributes:
        verdict: verdict codes (:mod:`jampin.verdict`: ``IMPOSSIBLE``, ``POSSIBLE``,
            ``UNDETERMINED``), (B,).
        margin: the jam margin t* (0 when impossible, NaN when undetermined), (B,).
        witness: ``c = [c_y; c_z]`` where possible, else NaN, (B, n_c).
        certificate: ``λ`` over the rows of the normalized matrix where impossible
            (0 on rows outside the system), else NaN, (B, r).
        proof_value: verified witness margin or certificate residual δ, (B,).
        method: method codes (``ROWS``, ``LP``, ``VERTICES``; index into ``METHODS``), (B,).
        solver_status: Clarabel's status where the LP ran, else None, length B.
    """

    verdict: np.ndarray
    margin: np.ndarray
    witness: np.ndarray
    certificate: np.ndarray
    proof_value: np.ndarray
    method: np.ndarray
    solver_status: list
