"""Exact linear algebra over the rationals: solves of ``system x = rhs`` in :class:`Fraction`.

Used by :mod:`jampin.decision.exact` to rebuild certificates in rational arithmetic.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from fractions import Fraction


def _integer_rows(system: list[list[Fraction]], rhs: list[Fraction]) -> list[list[int]]:
    """Each row of ``[system | rhs]`` times the LCM of its denominators: integer rows."""
    rows = []
    for row, b in zip(system, rhs):
        entries = list(row) + [b]
        common = math.lcm(*(e.denominator for e in entries))
        rows.append([e.numerator * (common // e.denominator) for e in entries])
    return rows


def _bareiss_echelon(rows: list[list[int]], n: int) -> tuple[list[list[int]], list[int]] | None:
    """Fraction-free (Bareiss) row echelon form of integer rows; None if a division is inexact."""
    rows = [list(r) for r in rows]
    pivots: list[int] = []
    previous, r = 1, 0
    for col in range(n):
        best = max(range(r, len(rows)), key=lambda i: abs(rows[i][col]), default=None)
        if best is None or rows[best][col] == 0:
            continue
        rows[r], rows[best] = rows[best], rows[r]
        pivot_row = rows[r]
        pivot = pivot_row[col]
        for i in range(r + 1, len(rows)):
            row = rows[i]
            factor = row[col]
            updated = row[: col + 1]
            for j in range(col + 1, n + 1):
                numerator = pivot * row[j] - factor * pivot_row[j]
                quotient, remainder = divmod(numerator, previous)
                if remainder:
                    return None
                updated.append(quotient)
            updated[col] = 0
            rows[i] = updated
        previous = pivot
        pivots.append(col)
        r += 1
        if r == len(rows):
            break
    return rows, pivots


def _gauss_jordan(
    system: list[list[Fraction]], rhs: list[Fraction], guess: Sequence[Fraction]
) -> list[Fraction] | None:
    """Reference elimination over :class:`Fraction` (used if Bareiss is ever inexact)."""
    rows = [list(r) + [b] for r, b in zip(system, rhs)]
    n = len(guess)
    pivots: list[int] = []
    r = 0
    for col in range(n):
        best = max(range(r, len(rows)), key=lambda i: abs(rows[i][col]), default=None)
        if best is None or rows[best][col] == 0:
            continue
        rows[r], rows[best] = rows[best], rows[r]
        pivot = rows[r][col]
        rows[r] = [x / pivot for x in rows[r]]
        for i in range(len(rows)):
            if i != r and rows[i][col] != 0:
                factor = rows[i][col]
                rows[i] = [a - factor * b for a, b in zip(rows[i], rows[r])]
        pivots.append(col)
        r += 1
        if r == len(rows):
            break
    if any(row[-1] != 0 for row in rows[r:]):
        return None
    solution = list(guess)
    pivot_set = set(pivots)
    for i, col in enumerate(pivots):
        row = rows[i]
        solution[col] = row[-1] - sum(
            (row[j] * solution[j] for j in range(n) if j not in pivot_set and row[j] != 0),
            Fraction(0),
        )
    return solution


def solve_exact(
    system: list[list[Fraction]], rhs: list[Fraction], guess: Sequence[Fraction]
) -> list[Fraction] | None:
    """Solve ``system x = rhs`` exactly; free unknowns take their value from ``guess``.

    Rows are brought to integers and reduced by fraction-free (Bareiss)
    elimination with the largest pivot in each column; the pivot unknowns are
    then found by back substitution over the rationals. Returns None if the
    system is inconsistent.

    Args:
        system: matrix as rows of Fractions, shape (r, n).
        rhs: right-hand side, length r.
        guess: value of each unknown used when it is free, length n.
    """
    n = len(guess)
    reduced = _bareiss_echelon(_integer_rows(system, rhs), n)
    if reduced is None:  # pragma: no cover - Bareiss divisions are exact; kept as a safety net
        return _gauss_jordan(system, rhs, guess)
    rows, pivots = reduced
    if any(row[-1] != 0 for row in rows[len(pivots):]):
        return None
    solution = list(guess)
    for i in reversed(range(len(pivots))):
        row, col = rows[i], pivots[i]
        total = Fraction(row[-1])
        for j in range(col + 1, n):
            if row[j]:
                total -= row[j] * solution[j]
        solution[col] = total / row[col]
    return solution
