"""Exact verification of a verdict's proof in rational arithmetic.

Every float is a rational number (a dyadic one, ``n / 2^k``), so the jamming
matrix ``X E_J M`` that an analysis computed and the proof it returned can be
checked with no rounding at all:

* ``possible``: the witness ``c`` must have ``c_z ≥ 0`` and ``X E_J M c > 0``
  exactly. This is done in Python integers (each float's exact integer ratio,
  brought to a common power-of-two denominator per row).
* ``impossible``: Motzkin's system ``λ ≥ 0``, ``λ ≠ 0``, ``M_yᵀλ = 0``,
  ``M_zᵀλ ≤ 0`` must hold exactly. A float ``λ`` from an interior-point solver
  rarely makes ``M_yᵀλ = 0`` hold exactly, so an exact certificate is
  reconstructed on the support of ``λ``: keep the rows where ``λ`` is not
  negligible and the z-columns where ``M_zᵀλ`` is (nearly) zero, solve
  ``M_{S,y∪A}ᵀ λ_S = 0``, ``Σ λ_S = 1`` by exact Gaussian elimination over
  :class:`fractions.Fraction` (free unknowns keep their float values), then
  check ``λ ≥ 0`` and ``M_zᵀλ ≤ 0`` exactly over *every* column.

What this proves: the verdict is exactly right **for the floating-point matrix
the analysis computed**. It does not bound the rounding made while computing
that matrix from the model (that error grows with the condition number of
``Φ_I``, reported in ``JamResult.conditioning``); see ``docs/reliability.md``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from fractions import Fraction
from typing import Protocol, TypeVar

import numpy as np

from jampin.decision.motzkin import certificate_support
from jampin.decision.rational import solve_exact
from jampin.verdict import Verdict

# (support, active) relative thresholds tried in turn when reconstructing a certificate.
RECONSTRUCTION_THRESHOLDS: tuple[tuple[float, float], ...] = (
    (1e-9, 1e-9),
    (1e-6, 1e-9),
    (1e-9, 1e-12),
    (1e-9, 1e-6),
    (1e-12, 1e-14),
    (1e-6, 1e-4),
    (1e-3, 1e-6),
)


@dataclass(frozen=True)
class ExactProof:
    """The outcome of an exact check.

    Attributes:
        holds: True iff the proof holds exactly for the float jamming matrix.
        kind: ``"witness"``, ``"certificate"`` or ``"none"`` (no proof to check).
        value: for a witness, ``min_j (X E_J M c)_j`` exactly (> 0 when it holds);
            for a certificate, ``max_k (M_zᵀλ)_k`` exactly (≤ 0 when it holds, with
            ``Σλ = 1``; ``0`` when there are no z-columns); None if not computed.
        certificate: the exact certificate ``λ`` (``Σλ = 1``) over the rows of
            ``X E_J M``, or None.
        detail: one readable sentence.
        seconds: wall-clock time of the check [s].
    """

    holds: bool
    kind: str
    value: Fraction | None
    certificate: tuple[Fraction, ...] | None
    detail: str
    seconds: float = 0.0


def _ratio(x: float) -> tuple[int, int]:
    """Exact ``(numerator, denominator)`` of a finite float; the denominator is a power of 2."""
    return float(x).as_integer_ratio()


def _finite(array: np.ndarray) -> bool:
    return bool(np.all(np.isfinite(array)))


def exact_products(values: np.ndarray, vector: np.ndarray) -> list[Fraction]:
    """``values @ vector`` computed exactly, one :class:`Fraction` per row.

    Args:
        values: float matrix, shape (m, k), finite.
        vector: float vector, shape (k,), finite.
    """
    ratios = [_ratio(v) for v in vector]
    results = []
    for row in values:
        terms = []
        for a, (bn, bd) in zip(row.tolist(), ratios):
            if a == 0.0 or bn == 0:
                continue
            an, ad = _ratio(a)
            terms.append((an * bn, ad * bd))
        if not terms:
            results.append(Fraction(0))
            continue
        common = max(d for _, d in terms)  # powers of two: the max is the LCM
        results.append(Fraction(sum(n * (common // d) for n, d in terms), common))
    return results


def check_witness(values: np.ndarray, n_y: int, witness: np.ndarray) -> ExactProof:
    """Check ``c_z ≥ 0`` and ``X E_J M c > 0`` exactly.

    Args:
        values: ``X E_J M`` as computed, shape (n_J, n_y + n_z).
        n_y: number of free (``c_y``) columns, which come first.
        witness: ``c = [c_y; c_z]``, shape (n_y + n_z,).
    """
    values, witness = np.asarray(values, dtype=float), np.asarray(witness, dtype=float)
    if witness.shape != (values.shape[1],) or not (_finite(values) and _finite(witness)):
        return ExactProof(False, "witness", None, None, "witness or matrix is not finite or has the wrong shape")
    if np.any(witness[n_y:] < 0.0):
        return ExactProof(False, "witness", None, None, "witness has a negative c_z entry")
    products = exact_products(values, witness)
    value = min(products)
    if value > 0:
        return ExactProof(True, "witness", value, None, "X E_J M c > 0 holds exactly")
    worst = int(np.argmin([float(p) for p in products]))
    return ExactProof(
        False, "witness", value, None, f"row {worst} of X E_J M c is {float(value):.3g} <= 0 exactly"
    )


def _combination(values: np.ndarray, weights: Sequence[Fraction]) -> list[Fraction]:
    """``valuesᵀ λ`` exactly, for exact weights, in integer arithmetic.

    The weights are brought to one common denominator and each float entry to
    its exact power-of-two ratio, so each column is one integer sum.
    """
    common = math.lcm(*(w.denominator for w in weights))
    scaled = [w.numerator * (common // w.denominator) for w in weights]
    columns = []
    for column in values.T.tolist():
        terms = [
            (p * n, d)
            for p, entry in zip(scaled, column)
            if p and entry != 0.0
            for n, d in (_ratio(entry),)
        ]
        if not terms:
            columns.append(Fraction(0))
            continue
        denominator = max(d for _, d in terms)  # powers of two
        columns.append(Fraction(sum(n * (denominator // d) for n, d in terms), denominator * common))
    return columns


def _certificate_holds(values: np.ndarray, n_y: int, weights: Sequence[Fraction]) -> tuple[bool, Fraction | None]:
    """Whether exact ``λ`` satisfies Motzkin's system; returns (holds, max z-combination)."""
    if any(w < 0 for w in weights) or sum(weights) <= 0:
        return False, None
    combination = _combination(values, weights)
    z_max = max(combination[n_y:], default=Fraction(0))
    return all(c == 0 for c in combination[:n_y]) and z_max <= 0, z_max


def single_row_certificate(values: np.ndarray, n_y: int) -> int | None:
    """A row with ``y``-entries exactly 0 and ``z``-entries ≤ 0 (λ = e_j), if any.

    Float comparisons with zero are exact, so no rational arithmetic is needed.
    """
    rows = np.flatnonzero(np.all(values[:, :n_y] == 0.0, axis=1) & np.all(values[:, n_y:] <= 0.0, axis=1))
    return int(rows[0]) if len(rows) else None


def reconstruct_certificate(
    values: np.ndarray, n_y: int, approximate: np.ndarray, support: float, active: float
) -> list[Fraction] | None:
    """An exact certificate near the float ``approximate`` on its support, or None.

    Args:
        values: ``X E_J M``, shape (m, n_y + n_z).
        n_y: number of free columns.
        approximate: float ``λ ≥ 0``, shape (m,).
        support: rows with ``λ_j > support · max λ`` are kept.
        active: z-columns with ``(M_zᵀλ)_k > −active · Σ_j λ_j max|M_j|`` are made equalities.
    """
    weights = np.maximum(approximate, 0.0)
    if weights.max(initial=0.0) <= 0.0:
        return None
    weights = weights / weights.sum()
    scale = float(weights @ np.max(np.abs(values), axis=1, initial=0.0))
    if not (np.isfinite(scale) and scale > 0.0):
        scale = 1.0
    row_mask, column_mask = certificate_support(values, n_y, weights, support, active, scale)
    rows, columns = np.flatnonzero(row_mask), np.flatnonzero(column_mask).tolist()
    sub = values[np.ix_(rows, columns)]
    system = [[Fraction(float(sub[j, i])) for j in range(len(rows))] for i in range(len(columns))]
    system.append([Fraction(1)] * len(rows))
    rhs = [Fraction(0)] * len(columns) + [Fraction(1)]
    guess = [Fraction(float(w)) for w in weights[rows]]
    solution = solve_exact(system, rhs, guess)
    if solution is None:
        return None
    full = [Fraction(0)] * len(weights)
    for j, value in zip(rows, solution):
        full[j] = value
    return full


def check_certificate(values: np.ndarray, n_y: int, certificate: np.ndarray) -> ExactProof:
    """Check Motzkin's system exactly, reconstructing an exact ``λ`` if needed.

    Tries, in order: ``λ`` as given (rationalized), a single row that is a
    certificate by itself, and reconstructions on the support of ``λ`` for the
    thresholds in :data:`RECONSTRUCTION_THRESHOLDS`.

    Args:
        values: ``X E_J M`` as computed, shape (n_J, n_y + n_z).
        n_y: number of free columns, which come first.
        certificate: float ``λ`` over the rows, shape (n_J,).
    """
    values, certificate = np.asarray(values, dtype=float), np.asarray(certificate, dtype=float)
    if certificate.shape != (values.shape[0],) or not (_finite(values) and _finite(certificate)):
        return ExactProof(False, "certificate", None, None, "certificate or matrix is not finite or has the wrong shape")
    if np.any(certificate < 0.0) or certificate.sum() <= 0.0:
        return ExactProof(False, "certificate", None, None, "certificate has a negative entry or sums to <= 0")
    given = [Fraction(float(w)) for w in certificate]
    total = sum(given)
    given = [w / total for w in given]
    holds, z_max = _certificate_holds(values, n_y, given)
    if holds:
        return ExactProof(True, "certificate", z_max, tuple(given), "the certificate holds exactly as given")
    row = single_row_certificate(values, n_y)
    if row is not None:
        unit = tuple(Fraction(int(j == row)) for j in range(values.shape[0]))
        z_max = max((Fraction(float(v)) for v in values[row, n_y:]), default=Fraction(0))
        return ExactProof(True, "certificate", z_max, unit, f"row {row} alone is an exact certificate")
    tried = set()
    for support, active in RECONSTRUCTION_THRESHOLDS:
        weights = reconstruct_certificate(values, n_y, certificate, support, active)
        if weights is None or tuple(weights) in tried:
            continue
        tried.add(tuple(weights))
        holds, z_max = _certificate_holds(values, n_y, weights)
        if holds:
            return ExactProof(
                True, "certificate", z_max, tuple(weights),
                f"exact certificate reconstructed on {sum(1 for w in weights if w)} rows",
            )
    return ExactProof(
        False, "certificate", None, None,
        "no exact certificate found on the support of lambda (the float proof holds only up to its residual)",
    )


class ProvedMatrix(Protocol):
    """What an exact check reads of a jamming matrix (:class:`jampin.analysis.jamming_matrix.JammingMatrix` is one):
    ``values``, ``X E_J M`` as computed, shape (n_J, n_y + n_z), and ``n_y``, the number
    of free (``c_y``) columns, which come first."""

    @property
    def values(self) -> np.ndarray: ...

    @property
    def n_y(self) -> int: ...


class ProvedResult(Protocol):
    """What an exact check reads of a result (:class:`jampin.JamResult` is one): the
    verdict, the jamming matrix it rests on, and its witness or certificate."""

    @property
    def verdict(self) -> Verdict: ...

    @property
    def jamming_matrix(self) -> ProvedMatrix | None: ...

    @property
    def witness(self) -> np.ndarray | None: ...

    @property
    def certificate(self) -> np.ndarray | None: ...


Result = TypeVar("Result", bound=ProvedResult)


def verify_exact(result: ProvedResult) -> ExactProof:
    """Exactly check the proof a result (a :class:`~jampin.JamResult`) carries.

    ``possible`` checks the witness, ``impossible`` the certificate; other
    verdicts carry no proof (``kind="none"``, ``holds=False``).
    """
    start = time.perf_counter()
    matrix = result.jamming_matrix
    if matrix is None:
        proof = ExactProof(False, "none", None, None, "no jamming matrix")
    elif result.verdict is Verdict.POSSIBLE and result.witness is not None:
        proof = check_witness(matrix.values, matrix.n_y, result.witness)
    elif result.verdict is Verdict.IMPOSSIBLE and result.certificate is not None:
        proof = check_certificate(matrix.values, matrix.n_y, result.certificate)
    else:
        proof = ExactProof(False, "none", None, None, f"verdict {result.verdict.value} carries no proof")
    return replace(proof, seconds=time.perf_counter() - start)


def require_exact(result: Result) -> Result:
    """``result`` with its exact check attached; a proof that fails makes it ``undetermined``.

    ``result`` is a :class:`~jampin.JamResult` (a dataclass with the fields of
    :class:`ProvedResult` and ``margin`` and ``exact``).

    Verdicts without a proof (``not-stable``, ``undetermined``) are returned
    unchanged. A failed proof keeps the matrix but drops the witness or
    certificate, so nothing unverified is handed on.
    """
    if result.verdict not in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        return result
    proof = verify_exact(result)
    if proof.holds:
        return replace(result, exact=proof)
    return replace(
        result, verdict=Verdict.UNDETERMINED, margin=math.nan, witness=None, certificate=None,
        exact=proof,
    )
