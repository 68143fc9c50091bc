"""The Clarabel backend: every problem of :mod:`jampin.solvers.problems` is solved here, and
this is the one module of the package that imports Clarabel (see :mod:`jampin.solvers`)."""

from __future__ import annotations

import time
from dataclasses import dataclass

import clarabel
import numpy as np

from jampin.solvers.problems import ConeProgram, LinearProgram, Solution, Status

_CLARABEL_STATUS = {
    "Solved": Status.SOLVED,
    "AlmostSolved": Status.ALMOST_SOLVED,
    "PrimalInfeasible": Status.INFEASIBLE,
    "AlmostPrimalInfeasible": Status.ALMOST_INFEASIBLE,
    "DualInfeasible": Status.UNBOUNDED,
    "AlmostDualInfeasible": Status.ALMOST_UNBOUNDED,
    "MaxIterations": Status.ITERATION_LIMIT,
    "MaxTime": Status.TIME_LIMIT,
    "NumericalError": Status.NUMERICAL_ERROR,
    "InsufficientProgress": Status.INSUFFICIENT_PROGRESS,
    "CallbackTerminated": Status.INTERRUPTED,
    "Unsolved": Status.UNSOLVED,
}


def map_status(raw: str) -> Status:
    """The :class:`Status` of Clarabel's status name (``str(solution.status)``)."""
    return _CLARABEL_STATUS.get(raw, Status.UNKNOWN)


CACHE_SIZE = 64  # set-up solvers a SolverCache keeps (the least recently used goes first)


@dataclass
class _Setup:
    solver: object
    data: np.ndarray  # CSC values of A, in the pattern the solver was set up with
    dense: np.ndarray  # positions of the nonzero A_eq/A_ub entries in ``data``, column-major
    take: np.ndarray  # those entries' positions in the column-major ravel of [A_eq; A_ub]
    b: np.ndarray
    q: np.ndarray
    problem: LinearProgram  # the last problem solved (its right-hand sides are in the solver)


class SolverCache:
    """Set-up Clarabel solvers, one per :attr:`LinearProgram.structure`, updated in place.

    Attributes:
        setups: solvers built; updates: solves that reused one.
    """

    def __init__(self) -> None:
        self._setups: dict[tuple, _Setup] = {}
        self.setups = 0
        self.updates = 0

    def solve(self, problem: LinearProgram) -> Solution:
        """Solve ``problem``, reusing the solver of its structure when there is one."""
        start = time.perf_counter()
        key = problem.structure
        setup = self._setups.pop(key, None)
        if setup is None:
            setup = _set_up(problem)
            self._setups[key] = setup
            if len(self._setups) > CACHE_SIZE:
                del self._setups[next(iter(self._setups))]
            self.setups += 1
            return _run(setup.solver, setup.b, problem, start, reused=False)
        self._setups[key] = setup  # most recently used last
        data = setup.data
        data[setup.dense] = problem.constraint_matrix().T.ravel()[setup.take]
        changes = {"A": data}
        last = setup.problem
        if not (
            problem.b_ub is last.b_ub
            and problem.b_eq is last.b_eq
            and problem.upper is last.upper
            and problem.lower is last.lower
        ):
            b = _rhs(problem)
            if not np.array_equal(b, setup.b):
                changes["b"] = setup.b = b
        if problem.cost is not last.cost and not np.array_equal(problem.cost, setup.q):
            changes["q"] = setup.q = problem.cost.copy()
        setup.problem = problem
        setup.solver.update(**changes)
        self.updates += 1
        return _run(setup.solver, setup.b, problem, start, reused=True)


def solve(problem: LinearProgram, cache: SolverCache | None = None) -> Solution:
    """Solve ``problem`` with Clarabel (a fresh setup, or ``cache``'s)."""
    if cache is not None:
        return cache.solve(problem)
    start = time.perf_counter()
    setup = _set_up(problem)
    return _run(setup.solver, setup.b, problem, start, reused=False)


def solve_cone(problem: ConeProgram) -> Solution:
    """Solve ``problem`` with Clarabel (a fresh setup, with Clarabel's presolve)."""
    from scipy import sparse  # here, not at import: a run that solves no program never loads scipy

    start = time.perf_counter()
    n, p = len(problem.cost), len(problem.b_eq)
    A = sparse.csc_matrix(np.vstack([problem.A_eq, problem.A_cone]))
    b = np.concatenate([problem.b_eq, problem.b_cone])
    cones = [clarabel.ZeroConeT(p)] if p else []
    cones += [clarabel.SecondOrderConeT(size) for size in problem.cones]
    solver = clarabel.DefaultSolver(
        sparse.csc_matrix((n, n)), problem.cost, A, b, cones, _settings(updatable=False)
    )
    return _run(solver, b, problem, start, reused=False)


def _settings(updatable: bool = True):
    """Clarabel's default settings, quiet; ``updatable``: presolve off, which keeps the
    pattern fixed, so updates are allowed."""
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    if updatable:
        settings.presolve_enable = False
    return settings


def _rhs(problem: LinearProgram) -> np.ndarray:
    upper, lower = problem.upper, problem.lower
    return np.concatenate(
        [problem.b_eq, problem.b_ub, upper[np.isfinite(upper)], -lower[np.isfinite(lower)]]
    )


def _set_up(problem: LinearProgram) -> _Setup:
    """CSC arrays of ``[A_eq; A_ub; I_upper; −I_lower]`` with the blocks' nonzeros stored."""
    from scipy import sparse  # here, not at import: a run that solves no program never loads scipy

    n, p, m = len(problem.cost), len(problem.b_eq), len(problem.b_ub)
    has_upper, has_lower = np.isfinite(problem.upper), np.isfinite(problem.lower)
    upper_row = p + m + np.cumsum(has_upper) - 1
    lower_row = p + m + int(has_upper.sum()) + np.cumsum(has_lower) - 1
    block = problem.constraint_matrix()
    nonzero = block.T != 0.0  # (n, p + m), column-major order of the block
    indices, values, indptr, dense = [], [], [0], []
    for j in range(n):
        stored = np.flatnonzero(nonzero[j])
        dense.append(len(values) + np.arange(len(stored)))
        column_rows, column_values = stored.tolist(), [0.0] * len(stored)
        if has_upper[j]:
            column_rows.append(int(upper_row[j]))
            column_values.append(1.0)
        if has_lower[j]:
            column_rows.append(int(lower_row[j]))
            column_values.append(-1.0)
        indices += column_rows
        values += column_values
        indptr.append(len(values))
    data = np.array(values, dtype=float)
    dense = np.concatenate(dense).astype(np.int64) if n else np.zeros(0, dtype=np.int64)
    take = np.flatnonzero(nonzero.ravel())
    data[dense] = block.T.ravel()[take]
    rows = p + m + int(has_upper.sum()) + int(has_lower.sum())
    A = sparse.csc_matrix(
        (data, np.array(indices, dtype=np.int64), np.array(indptr, dtype=np.int64)), shape=(rows, n)
    )
    cones = []
    if p:
        cones.append(clarabel.ZeroConeT(p))
    if rows - p:
        cones.append(clarabel.NonnegativeConeT(rows - p))
    b = _rhs(problem)
    q = problem.cost.copy()
    solver = clarabel.DefaultSolver(sparse.csc_matrix((n, n)), q, A, b, cones, _settings())
    return _Setup(solver, A.data, dense, take, b, q, problem)


def _run(
    solver: object, b: np.ndarray, problem: LinearProgram | ConeProgram, start: float, reused: bool
) -> Solution:
    """Solve with the set-up ``solver`` (right-hand side ``b``); ``start``: when its setup began."""
    ready = time.perf_counter()
    raw = solver.solve()
    solved = time.perf_counter()
    duals = np.array(raw.z, dtype=float)
    if duals.shape != b.shape:  # no duals of the expected size: NaN rather than a guess
        duals = np.full(b.shape, np.nan)
    raw_status = str(raw.status)
    return Solution(
        map_status(raw_status),
        raw_status,
        np.array(raw.x, dtype=float),
        duals,
        raw.obj_val,
        raw.r_prim,
        raw.r_dual,
        abs(raw.obj_val - raw.obj_val_dual),
        raw.iterations,
        ready - start,
        solved - ready,
        reused,
        problem,
    )
