"""A kernel called from kernels compiles one specialisation per argument type, not per constant.

numba types a constant argument (``True``, ``1``) as a literal and, left alone, compiles the
called kernel once per literal value; :func:`jampin.compiled.plain_calls` (set by
:func:`jampin.compiled.kernel`) has it compiled for the plain type instead (issue 23: every
specialisation is paid by a fresh install). The kernels here are tiny and compiled in every run:
their disk cache is switched off, since a cached caller would load without compiling its callee.
"""

from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.core.caching import NullCache

from jampin.compiled import kernel


@kernel()
def scaled(values, by_rows, factor):
    """Sum of ``values`` (n, n) times ``factor``, over rows or over columns (same total)."""
    total = 0.0
    n = values.shape[0]
    for i in range(n):
        for j in range(n):
            total += (values[i, j] if by_rows else values[j, i]) * factor
    return total


@kernel()
def both_ways(values):
    """:func:`scaled` called with the constants True and False, 1 and -1."""
    return scaled(values, True, 1) + scaled(values, False, -1)


for _dispatcher in (scaled, both_ways):
    _dispatcher._cache = NullCache()  # compiled in this process, so its signatures are this run's


def test_constants_share_one_specialisation():
    values = np.arange(9.0).reshape(3, 3)
    assert both_ways(values) == 0.0
    integer_factors = [s for s in scaled.signatures if not isinstance(s[2], types.Float)]
    assert integer_factors == [(types.float64[:, ::1], types.boolean, types.int64)]


def test_plain_numba_would_compile_one_per_constant():
    """The behaviour plain_calls removes, so the test above can fail: njit alone specialises."""
    inner = njit(scaled.py_func)

    @njit
    def outer(values):
        return inner(values, True, 1) + inner(values, False, -1)

    assert outer(np.arange(9.0).reshape(3, 3)) == 0.0
    assert len(inner.signatures) == 2
    assert all(isinstance(s[1], types.Literal) for s in inner.signatures)


def test_called_from_python_as_before():
    values = np.arange(4.0).reshape(2, 2)
    assert scaled(values, True, 2.0) == 12.0
