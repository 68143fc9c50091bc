"""Independent oracles for the reliability tests: the margin LP solved a second way.

Nothing here imports jampin's decision code: the margin LP is solved with
scipy's HiGHS and, for small cases, by enumerating every vertex of its
feasible polytope (a dense search that needs no solver at all).
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy.optimize import linprog


def highs_margin(normalized: np.ndarray, n_y: int) -> tuple[float, np.ndarray | None]:
    """``max t`` s.t. ``N c ≥ t``, ``|c| ≤ 1``, ``c_z ≥ 0``, by HiGHS; returns (t*, c*)."""
    m, k = normalized.shape
    if k == 0:
        return 0.0, np.zeros(0)
    cost = np.zeros(k + 1)
    cost[k] = -1.0
    a_ub = np.hstack([-normalized, np.ones((m, 1))])
    bounds = [(-1.0, 1.0)] * n_y + [(0.0, 1.0)] * (k - n_y) + [(None, None)]
    solution = linprog(cost, A_ub=a_ub, b_ub=np.zeros(m), bounds=bounds, method="highs")
    if solution.status != 0:
        return np.nan, None
    return float(solution.x[k]), np.asarray(solution.x[:k])


def vertex_margin(normalized: np.ndarray, n_y: int) -> tuple[float, np.ndarray | None]:
    """The same LP by brute force over the vertices of its polytope (small cases only).

    In the variables ``(c, t)`` the constraints are ``t − N_j c ≤ 0``,
    ``c_i ≤ 1``, ``−c_i ≤ 1`` (y) or ``−c_i ≤ 0`` (z). The feasible set is
    pointed and bounded above in t, so the maximum of t is attained at a
    vertex: k + 1 linearly independent active constraints.
    """
    m, k = normalized.shape
    if k == 0:
        return 0.0, np.zeros(0)
    rows = [np.concatenate([-normalized[j], [1.0]]) for j in range(m)]
    rhs = [0.0] * m
    for i in range(k):
        upper = np.zeros(k + 1)
        upper[i] = 1.0
        rows.append(upper)
        rhs.append(1.0)
        rows.append(-upper)
        rhs.append(1.0 if i < n_y else 0.0)
    rows, rhs = np.array(rows), np.array(rhs)
    best, best_c = -np.inf, None
    for active in itertools.combinations(range(len(rows)), k + 1):
        system = rows[list(active)]
        if abs(np.linalg.det(system)) < 1e-12:
            continue
        point = np.linalg.solve(system, rhs[list(active)])
        if np.all(rows @ point <= rhs + 1e-9) and point[k] > best:
            best, best_c = float(point[k]), point[:k]
    return best, best_c
