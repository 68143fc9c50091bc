"""Conic programs: a problem in, a :class:`Solution` with its evidence out (Clarabel).

This layer is the one that calls Clarabel (in :mod:`jampin.solvers.clarabel_backend`;
the problem types are in :mod:`jampin.solvers.problems`). Every linear program of the
package goes through :func:`solve`: the margin LP of the decision
(:mod:`jampin.decision.certificate`), the impossibility margin of the role search
(:mod:`jampin.advice.compliance`), the certificates and witnesses over friction boxes
(:mod:`jampin.plan.friction_box`) and the grasp forces of the Allegro scene. A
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

The second-order cone program of :mod:`jampin.analysis.wrench_cone` (a rolling face's
wrench strictly inside its contact wrench cone) is a :class:`ConeProgram`, solved
by :func:`solve_cone`: ``A x + s = b`` with the rows ``[A_eq; A_cone]``, the
first block in the zero cone, then one second-order cone per entry of
:attr:`ConeProgram.cones` (a fresh setup each time, Clarabel's presolve on).

Every Clarabel status is mapped to a :class:`Status` explicitly. A status is
evidence, never a verdict: callers re-check what they use with numpy.
"""

from jampin.solvers.clarabel_backend import CACHE_SIZE, SolverCache, map_status, solve, solve_cone
from jampin.solvers.problems import ConeProgram, LinearProgram, Solution, Status

__all__ = [
    "CACHE_SIZE",
    "ConeProgram",
    "LinearProgram",
    "Solution",
    "SolverCache",
    "Status",
    "map_status",
    "solve",
    "solve_cone",
]
