"""Conic programs: a problem in, a :class:`Solution` with its evidence out (Clarabel).

This is the one module that calls Clarabel. Every linear program of the
package goes through :func:`solve`: the margin LP of the decision
(:mod:`jampin.certificate`), the impossibility margin of the role search
(:mod:`jampin.compliance`), the certificates and witnesses over friction boxes
(:mod:`jampin.friction_box`) and the grasp forces of the Allegro scene. A
problem is

    minimize costᵀx  subject to  A_eq x = b_eq,  A_ub x ≤ b_ub,  lower ≤ x ≤ upper

(infinite bounds allowed). It is handed to Clarabel as ``A x + s = b`` with
the rows ``[A_eq; A_ub; x ≤ upper (finite); −x ≤ −lower (finite)]``, the
first block in the zero cone, the rest in the nonnegative cone. Only the
nonzero entries of the ``A_eq`` and ``A_ub`` blocks are stored (jamming
matrices are mostly zeros: a 30-contact hand's is 78 % zeros, and storing them
made Clarabel's factorizations seven times slower), so the sparsity pattern is
part of the problem's :attr:`LinearProgram.structure`; a :class:`SolverCache`
keeps one set-up Clarabel solver per structure (the most recent
:data:`CACHE_SIZE`) and later problems of the same structure only overwrite
values (``solver.update``; presolve is off so updates are allowed).

The second-order cone program of :mod:`jampin.wrench_cone` (a rolling face's
wrench strictly inside its contact wrench cone) is a :class:`ConeProgram`, solved
by :func:`solve_cone`: ``A x + s = b`` with the rows ``[A_eq; A_cone]``, the
first block in the zero cone, then one second-order cone per entry of
:attr:`ConeProgram.cones` (a fresh setup each time, Clarabel's presolve on).

Every Clarabel status is mapped to a :class:`Status` explicitly. A status is
evidence, never a verdict: callers re-check what they use with numpy.
"""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass, field

import clarabel
import numpy as np
from scipy import sparse


class Status(enum.Enum):
    """What the solver says about a problem (Clarabel's status, by name)."""

    SOLVED = "solved"
    ALMOST_SOLVED = "almost solved"  # to the reduced accuracy of Clarabel's 'reduced' tolerances
    INFEASIBLE = "infeasible"  # the duals are a Farkas certificate (to be re-checked)
    ALMOST_INFEASIBLE = "almost infeasible"
    UNBOUNDED = "unbounded"  # dual infeasible
    ALMOST_UNBOUNDED = "almost unbounded"
    ITERATION_LIMIT = "iteration limit"
    TIME_LIMIT = "time limit"
    NUMERICAL_ERROR = "numerical error"
    INSUFFICIENT_PROGRESS = "insufficient progress"
    INTERRUPTED = "interrupted"  # a termination callback stopped it
    UNSOLVED = "unsolved"
    UNKNOWN = "unknown"  # a status this mapping does not know (a newer Clarabel)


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


@dataclass(frozen=True)
class LinearProgram:
    """``min costᵀx`` s.t. ``A_eq x = b_eq``, ``A_ub x ≤ b_ub``, ``lower ≤ x ≤ upper``.

    Attributes:
        cost: shape (n,).
        A_ub, b_ub: shape (m, n) and (m,) (m may be 0).
        A_eq, b_eq: shape (p, n) and (p,) (p may be 0).
        lower, upper: shape (n,); ``-inf`` / ``inf`` where unbounded.
    """

    cost: np.ndarray
    A_ub: np.ndarray
    b_ub: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    lower: np.ndarray
    upper: np.ndarray

    @classmethod
    def build(
        cls,
        cost: np.ndarray,
        A_ub: np.ndarray | None = None,
        b_ub: np.ndarray | None = None,
        A_eq: np.ndarray | None = None,
        b_eq: np.ndarray | None = None,
        lower: np.ndarray | float | None = None,
        upper: np.ndarray | float | None = None,
    ) -> LinearProgram:
        """A problem with missing blocks empty and missing bounds infinite."""
        cost = np.asarray(cost, dtype=float)
        n = len(cost)

        def block(matrix, rhs):
            if matrix is None:
                return np.zeros((0, n)), np.zeros(0)
            return np.asarray(matrix, dtype=float).reshape(-1, n), np.asarray(rhs, dtype=float)

        def bound(value, default):
            return np.full(n, default) if value is None else np.broadcast_to(np.asarray(value, dtype=float), (n,))

        A_ub, b_ub = block(A_ub, b_ub)
        A_eq, b_eq = block(A_eq, b_eq)
        return cls(cost, A_ub, b_ub, A_eq, b_eq, bound(lower, -np.inf), bound(upper, np.inf))

    @property
    def structure(self) -> tuple:
        """What fixes the Clarabel sparsity pattern: sizes, finite bounds, nonzeros of the blocks."""
        return (
            len(self.cost),
            len(self.b_eq),
            len(self.b_ub),
            np.isfinite(self.upper).tobytes(),
            np.isfinite(self.lower).tobytes(),
            (_dense_block(self) != 0.0).tobytes(),
        )

    def violation(self, x: np.ndarray) -> float:
        """The largest violation of any constraint at ``x`` (0 when feasible), by numpy."""
        parts = [
            np.abs(self.A_eq @ x - self.b_eq),
            self.A_ub @ x - self.b_ub,
            x - self.upper,
            self.lower - x,
        ]
        return float(max((float(np.max(p)) for p in parts if len(p)), default=0.0))


@dataclass(frozen=True)
class ConeProgram:
    """``min costᵀx`` s.t. ``A_eq x = b_eq`` and ``b_cone − A_cone x`` in second-order cones.

    ``s = b_cone − A_cone x`` is cut, in order, into blocks of the sizes in
    ``cones``; each block must satisfy ``‖s[1:]‖₂ ≤ s[0]``.

    Attributes:
        cost: shape (n,).
        A_eq, b_eq: shape (p, n) and (p,) (p may be 0).
        A_cone, b_cone: shape (Σ cones, n) and (Σ cones,).
        cones: the size of each second-order cone, in row order.
    """

    cost: np.ndarray
    A_eq: np.ndarray
    b_eq: np.ndarray
    A_cone: np.ndarray
    b_cone: np.ndarray
    cones: tuple[int, ...]


@dataclass(frozen=True)
class Solution:
    """The answer of one solve and its evidence.

    Attributes:
        status: the mapped solver status.
        raw_status: Clarabel's own status name.
        x: the primal point, shape (n,) (meaningful only when :attr:`found`).
        duals: Clarabel's ``z`` over the rows ``[A_eq; A_ub; finite upper; finite lower]``
            of a linear program (see :attr:`eq_duals` and the others), ``[A_eq; A_cone]``
            of a :class:`ConeProgram`; for an infeasible problem, a Farkas certificate
            (to be re-checked).
        objective: ``costᵀx`` as the solver reports it.
        primal_residual, dual_residual: Clarabel's scaled residuals.
        duality_gap: ``|primal objective − dual objective|``.
        iterations: interior-point iterations.
        setup_seconds, solve_seconds: time building (or updating) the solver, and solving [s].
        reused: the set-up solver of a :class:`SolverCache` was updated instead of built.
        problem: the problem solved.
    """

    status: Status
    raw_status: str
    x: np.ndarray
    duals: np.ndarray
    objective: float
    primal_residual: float
    dual_residual: float
    duality_gap: float
    iterations: int
    setup_seconds: float
    solve_seconds: float
    reused: bool
    problem: LinearProgram | ConeProgram = field(repr=False)

    @property
    def found(self) -> bool:
        """Solved (or almost) with a finite primal point of the right size."""
        return (
            self.status in (Status.SOLVED, Status.ALMOST_SOLVED)
            and self.x.shape == self.problem.cost.shape
            and bool(np.isfinite(self.x).all())
        )

    @property
    def eq_duals(self) -> np.ndarray:
        """Multipliers of ``A_eq x = b_eq``, shape (p,)."""
        return self.duals[: len(self.problem.b_eq)]

    @property
    def ub_duals(self) -> np.ndarray:
        """Multipliers of ``A_ub x ≤ b_ub`` (≥ 0), shape (m,) (a linear program's)."""
        p = len(self.problem.b_eq)
        return self.duals[p : p + len(self.problem.b_ub)]

    @property
    def upper_duals(self) -> np.ndarray:
        """Multipliers of ``x ≤ upper``, shape (n,), 0 where the bound is infinite (a linear program's)."""
        return self._bound_duals(upper=True)

    @property
    def lower_duals(self) -> np.ndarray:
        """Multipliers of ``lower ≤ x``, shape (n,), 0 where the bound is infinite (a linear program's)."""
        return self._bound_duals(upper=False)

    def _bound_duals(self, upper: bool) -> np.ndarray:
        problem = self.problem
        finite_upper, finite_lower = np.isfinite(problem.upper), np.isfinite(problem.lower)
        start = len(problem.b_eq) + len(problem.b_ub)
        if not upper:
            start += int(finite_upper.sum())
        finite = finite_upper if upper else finite_lower
        out = np.zeros(len(problem.cost))
        out[finite] = self.duals[start : start + int(finite.sum())]
        return out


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
        data[setup.dense] = _dense_block(problem).T.ravel()[setup.take]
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


def _dense_block(problem: LinearProgram) -> np.ndarray:
    if len(problem.b_eq) == 0:
        return problem.A_ub
    if len(problem.b_ub) == 0:
        return problem.A_eq
    return np.vstack([problem.A_eq, problem.A_ub])


def _rhs(problem: LinearProgram) -> np.ndarray:
    upper, lower = problem.upper, problem.lower
    return np.concatenate(
        [problem.b_eq, problem.b_ub, upper[np.isfinite(upper)], -lower[np.isfinite(lower)]]
    )


def _set_up(problem: LinearProgram) -> _Setup:
    """CSC arrays of ``[A_eq; A_ub; I_upper; −I_lower]`` with the blocks' nonzeros stored."""
    n, p, m = len(problem.cost), len(problem.b_eq), len(problem.b_ub)
    has_upper, has_lower = np.isfinite(problem.upper), np.isfinite(problem.lower)
    upper_row = p + m + np.cumsum(has_upper) - 1
    lower_row = p + m + int(has_upper.sum()) + np.cumsum(has_lower) - 1
    block = _dense_block(problem)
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
