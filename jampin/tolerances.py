"""The numerical tolerances of an analysis, in one place (docs/reliability.md).

Every tolerance has a documented safe range (:data:`SAFE_RANGES`): outside it a
value could let rounding noise decide a verdict, or let a certificate through
for a matrix that has a witness. Values outside the range are refused with an
:class:`~jampin.exceptions.InputError` naming the tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from jampin.exceptions import InputError

# (smallest, largest) accepted value of each numerical tolerance, and why (docs/reliability.md);
# checked in this order, the one that guards `impossible` first.
SAFE_RANGES: dict[str, tuple[float, float]] = {
    # A residual above 1e-9 could certify a matrix whose witnesses have a visible margin.
    "certificate_residual": (1e-300, 1e-9),
    # A witness margin above 1e-2 is no longer "positive up to rounding" but a design margin.
    "witness_margin": (1e-12, 1e-2),
    # Above 1e13 a solve keeps fewer than ~3 correct digits (κ·eps ≈ 2e-3): signs become unsafe.
    "singular_condition": (1e2, 1e13),
    # Below 1e-12 a slip made of rounding noise would count as sliding and pick s.
    "slip": (1e-12, 1e-3),
    # Below 1e-12 an intensity on the cone boundary up to rounding would count as inside it.
    "cone": (1e-12, 1e-2),
    # Below 1e-13 (≈ 500 eps) rounding-level rows would be decided by their noise.
    "zero_row": (1e-13, 1e-6),
    # Below 1e-6 the rate noise of inverse kinematics and QP-based IK (~1e-9 … 1e-7 of the plan's
    # speed) would count as motion and give X a random sign; above 1e-1 joints that clearly move
    # would be left out (sound, but the test loses power).
    "moving": (1e-6, 1e-1),
}

# witness_margin must be at least this many times certificate_residual.
MARGIN_FACTOR = 1e3

# Fixed thresholds of input checks and numerics, the same wherever they are used (not tunable:
# each is a property of the input's representation, not of the analysis).

#: A configuration's quaternions and unit complex numbers are normalized when their norm is 1
#: within this (``pin.isNormalized``'s precision; Pinocchio's own integrators keep 1e-12).
NORMALIZED_Q = 1e-9
#: A vector given as unit length (contact normals, plane normals) may be off by this.
UNIT_LENGTH = 1e-6
#: A planar analysis refuses a contact whose normal, or whose motion relative to the size of
#: its Jacobian, leaves the plane by more than this.
OFF_PLANE = 1e-9
#: Norms outside (TINY_NORM, HUGE_NORM) (but nonzero) would under- or overflow when squared:
#: such rows are left to the numpy reference, which rescales them.
TINY_NORM, HUGE_NORM = 1e-150, 1e150
#: The weights λ of a Motzkin certificate are a convex combination when they sum to 1 within this.
SIMPLEX = 1e-12
#: In the vertex search, a column whose QR pivot is below this fraction of the largest is dependent.
RANK = 1e-10
#: A basic solution of the vertex search must solve its system to this residual (relative).
CONSISTENT = 1e-12
#: Default resolution of the bisections along a plan (boundaries, trajectories, friction) in s.
#: A bracket is done when it is at most this wide *or* when it is as narrow as the float spacing at
#: its place allows (its midpoint rounds onto an end): a ``tol`` below the resolution at ``|s|``
#: (about ``2.2e-16 |s|``) is met by that resolution (:func:`bracket_open`).
BISECTION = 1e-9
#: Default touching tolerance [m] of contacts checked on collision geometry (a gap or a
#: penetration larger than this is not a touch): coal's GJK tolerance is 1e-6 m.
TOUCH = 1e-6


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
            size of the terms it is computed from (before the solve cancels them,
            see :func:`jampin.analysis.jamming_matrix.stacked_jamming`), times the condition
            numbers of ``A_I`` and ``Φ_I``, is at rounding level: its joint is one
            no conversion force measurably loads, so it is left out of E_J as free,
            like an exactly zero row (:mod:`jampin.analysis.jammed`). Where every candidate
            row is free, exactly zero rows are a certificate and rounding-level rows
            make the verdict ``undetermined``.
        moving: a position-controlled joint is *moving* (may jam, and enters E_J)
            when the speed it gives a contact point, ``|v_j| · max_k ‖D_k[:, j]‖``,
            exceeds this fraction of the fastest joint's; slower joints stand
            still up to planner noise, their position error has no trustworthy
            sign, and they are left out of E_J (which can only remove
            inequalities, never create an ``impossible``).
        witness_margin: a witness ``c`` (``|c| ≤ 1``, ``c_z ≥ 0``) must make every
            unit-normalized row of ``X E_J M`` at least this positive.
        certificate_residual: a certificate ``λ`` must bound every witness's
            normalized margin by at most this (see :func:`jampin.decision.certificate.certificate_residual`).
            Must be at most ``witness_margin / MARGIN_FACTOR`` so no case can be both.
        require_exact: re-check every ``possible``/``impossible`` proof in exact
            rational arithmetic (:mod:`jampin.decision.exact`); a proof that does not hold
            exactly for the computed jamming matrix makes the verdict ``undetermined``.
    """

    singular_condition: float = 1e12
    slip: float = 1e-9
    cone: float = 1e-9
    zero_row: float = 1e-12
    moving: float = 1e-4
    witness_margin: float = 1e-8
    certificate_residual: float = 1e-12
    require_exact: bool = False

    def __post_init__(self) -> None:
        for name, (low, high) in SAFE_RANGES.items():
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
                math.isfinite(value) and value > 0
            ):
                raise InputError(f"Tolerances.{name}", f"must be a finite positive number, got {value!r}")
            if not low <= value <= high:
                raise InputError(
                    f"Tolerances.{name}",
                    f"{value!r} is outside its safe range [{low:g}, {high:g}] (docs/reliability.md)",
                )
        if not isinstance(self.require_exact, bool):
            raise InputError("Tolerances.require_exact", f"must be True or False, got {self.require_exact!r}")
        if not self.certificate_residual * MARGIN_FACTOR <= self.witness_margin:
            raise InputError(
                "Tolerances.certificate_residual",
                f"must be at most witness_margin / {MARGIN_FACTOR:g} (so no case can have both "
                f"proofs), got {self.certificate_residual!r} with witness_margin {self.witness_margin!r}",
            )

    def changed(self) -> dict[str, float | bool]:
        """The tolerances that differ from their defaults, by name."""
        default = Tolerances()
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if getattr(self, f.name) != getattr(default, f.name)
        }

    def describe(self) -> str:
        """``"name=value, ..."`` of the non-default tolerances, or ``""`` if all are defaults."""
        return ", ".join(f"{name}={value!r}" for name, value in self.changed().items())


def bisection_tol(tol: object, what: str = "tol") -> float:
    """``tol`` of a bisection as a float, or an :class:`InputError` naming ``what``.

    It must be a finite positive real number; ``True``/``False``, complex numbers,
    strings, NaN, infinity, zero and negative values are refused (not converted).
    """
    if isinstance(tol, (bool, np.bool_)) or not isinstance(tol, (int, float, np.integer, np.floating)):
        raise InputError(what, f"must be a positive real number, got {tol!r}")
    value = float(tol)
    if not (math.isfinite(value) and value > 0.0):
        raise InputError(what, f"must be a finite positive number, got {tol!r}")
    return value


def midpoint(lo: np.ndarray | float, hi: np.ndarray | float) -> np.ndarray | float:
    """The bisection point of ``[lo, hi]``: ``lo/2 + hi/2`` (never overflows; rounds onto an
    end only when ``lo`` and ``hi`` are neighbouring floats)."""
    return 0.5 * lo + 0.5 * hi


def bracket_open(lo: np.ndarray | float, hi: np.ndarray | float, tol: float) -> np.ndarray | bool:
    """True where the bracket ``[lo, hi]`` still needs a midpoint: wider than ``tol``, and
    with a midpoint strictly inside (else ``lo`` and ``hi`` are neighbouring floats and the
    bracket is at the float resolution at ``|s|``, whatever ``tol`` asked). Elementwise."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    mid = midpoint(lo, hi)
    result = (hi - lo > tol) & (lo < mid) & (mid < hi)
    return bool(result) if result.ndim == 0 else result


def beside(s: np.ndarray | float, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """The points ``s ∓ tol``, or the neighbouring floats where ``tol`` is below the spacing at s."""
    s = np.asarray(s, dtype=float)
    return np.minimum(s - tol, np.nextafter(s, -np.inf)), np.maximum(s + tol, np.nextafter(s, np.inf))
