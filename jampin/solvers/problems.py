"""The problems of the solver layer and what a solve returns: :class:`LinearProgram`,
:class:`ConeProgram`, :class:`Solution` and its :class:`Status` (no backend here)."""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

import numpy as np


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
            (self.constraint_matrix() != 0.0).tobytes(),
        )

    def constraint_matrix(self) -> np.ndarray:
        """``[A_eq; A_ub]``, shape (p + m, n) (the block Clarabel's rows start with)."""
        if len(self.b_eq) == 0:
            return self.A_ub
        if len(self.b_ub) == 0:
            return self.A_eq
        return np.vstack([self.A_eq, self.A_ub])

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
        reused: the set-up solver of a :class:`jampin.solvers.clarabel_backend.SolverCache` was updated instead of built.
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
