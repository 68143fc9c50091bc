"""The numerical tolerances of an analysis, in one place (DESIGN.md §5)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .exceptions import InputError


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of an analysis; all are relative, so they do not depend on units.

    Attributes:
        singular_condition: ``A_I`` or ``Φ_I`` counts as singular when its
            condition number after row and column equilibration exceeds this.
        slip: a sliding contact must slip faster than this fraction of the
            plan's speed scale, the largest ``Σ_j ‖D[:, j]‖ |v_j|`` over the contacts.
        cone: the strict cone and compression conditions need a margin of this
            fraction of ``max|c|``.
        zero_row: a nonzero jamming-matrix row smaller than this fraction of the
            terms it is the difference of, times the condition number of ``Φ_I``,
            is at rounding level: its sign is unknown, so it is left out of the
            decision, and a system that is not impossible without it is
            ``undetermined``. (Rows that are exactly zero, e.g. for μ = 0, stay.)
        witness_margin: a witness ``c`` (``|c| ≤ 1``, ``c_z ≥ 0``) must make every
            unit-normalized row of ``X E_J M`` at least this positive.
        certificate_residual: a certificate ``λ`` must bound every witness's
            normalized margin by at most this (see :func:`jampin.certificate.certificate_residual`).
            Must be smaller than ``witness_margin`` so no case can be both.
        require_exact: re-check every ``possible``/``impossible`` proof in exact
            rational arithmetic (:mod:`jampin.exact`); a proof that does not hold
            exactly for the computed jamming matrix makes the verdict ``undetermined``.
    """

    singular_condition: float = 1e12
    slip: float = 1e-9
    cone: float = 1e-9
    zero_row: float = 1e-12
    witness_margin: float = 1e-8
    certificate_residual: float = 1e-12
    require_exact: bool = False

    def __post_init__(self) -> None:
        for name in ("singular_condition", "slip", "cone", "zero_row", "witness_margin", "certificate_residual"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or not value > 0:
                raise InputError(f"Tolerances.{name}", f"must be a finite positive number, got {value!r}")
        if not isinstance(self.require_exact, bool):
            raise InputError("Tolerances.require_exact", f"must be True or False, got {self.require_exact!r}")
        if not self.certificate_residual < self.witness_margin:
            raise InputError(
                "Tolerances.certificate_residual",
                f"must be smaller than witness_margin (so no case can have both proofs), "
                f"got {self.certificate_residual} >= {self.witness_margin}",
            )
