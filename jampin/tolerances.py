"""The numerical tolerances of an analysis, in one place (DESIGN.md §5)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerances:
    """Tolerances of an analysis; all are relative, so they do not depend on units.

    Attributes:
        singular_condition: ``A_I`` or ``Φ_I`` counts as singular when its
            condition number after row and column equilibration exceeds this.
        slip: a sliding contact must slip faster than this fraction of its
            speed scale ``Σ_j ‖D[:, j]‖ |v_j|``.
        cone: the strict cone and compression conditions need a margin of this
            fraction of ``max|c|``.
        zero_row: a jamming-matrix row smaller than this fraction of the terms
            it is the difference of is rounding noise and is not normalized up.
        witness_margin: a witness ``c`` (``|c| ≤ 1``, ``c_z ≥ 0``) must make every
            unit-normalized row of ``X E_J M`` at least this positive.
        certificate_residual: a certificate ``λ`` must bound every witness's
            normalized margin by at most this (see :func:`jampin.certificate.certificate_residual`).
            Must be smaller than ``witness_margin`` so no case can be both.
    """

    singular_condition: float = 1e12
    slip: float = 1e-9
    cone: float = 1e-9
    zero_row: float = 1e-12
    witness_margin: float = 1e-8
    certificate_residual: float = 1e-9

    def __post_init__(self) -> None:
        if not self.certificate_residual < self.witness_margin:
            raise ValueError(
                "Tolerances: certificate_residual must be smaller than witness_margin, "
                f"got {self.certificate_residual} >= {self.witness_margin}"
            )
        for name in ("singular_condition", "slip", "cone", "zero_row", "certificate_residual"):
            if not getattr(self, name) > 0:
                raise ValueError(f"Tolerances: {name} must be positive")
