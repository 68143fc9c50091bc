"""Condition 3 of a rolling face: its wrench strictly inside the contact wrench cone.

The contact wrench cone (CWC) of a convex patch with vertices ``r_i`` and
friction μ is ``{Σ_i (f_i, (r_i − o) × f_i) : ‖f_i,t‖ ≤ μ f_i,n}`` (a force at
a point of the patch is a convex combination of that force at the vertices).
The wrench map from the vertex forces is onto (3 non-collinear vertices), so
the wrench is in the CWC's interior iff some vertex forces *strictly* inside
their cones produce it. That is what is tested, with the second-order
(circular) friction cones of the point contacts:

* an edge in a planar analysis: exactly, with no optimisation — the two end
  forces' normal parts are fixed by ``(N, M)``; strictly inside iff both are
  positive and ``|F_t| < μ N``;
* a polygon in 3D: Clarabel (:func:`jampin.solvers.solve_cone`) maximises
  the smallest cone margin ``t = min_i (μ f_i,n − ‖f_i,t‖)`` over the vertex
  forces that produce the wrench; the answer is "inside" only for a witness re-checked here: its
  vertex forces are projected back onto the wrench equations and each must be
  inside its cone by more than the margin. Anything else (no witness, solver
  trouble) counts as not strictly inside: a first-order stability failure,
  never a jamming verdict.
"""

from __future__ import annotations

import numpy as np

from jampin.solvers import ConeProgram, Status, solve_cone


def edge_inside(wrench: np.ndarray, ends: np.ndarray, mu: float, margin: float) -> bool:
    """A planar rolling edge: ``wrench = (N, F_t, M)`` about the origin of ``ends`` = (a₀, a₁) [m]."""
    normal, tangential, moment = wrench
    a0, a1 = ends
    f1 = (moment - a0 * normal) / (a1 - a0)
    f0 = normal - f1
    return bool(min(f0, f1) > margin and mu * normal - abs(tangential) > margin)


def polygon_inside(
    wrench: np.ndarray, coordinates: np.ndarray, mu: float, margin: float
) -> tuple[bool, np.ndarray | None]:
    """A 3D rolling face: is ``wrench`` strictly inside the CWC, with the vertex forces that show it.

    Args:
        wrench: ``(F·n, F·e₁, F·e₂, M·e₁, M·e₂, M·n)`` about the vertex mean [N, N·m].
        coordinates: the vertices in the patch axes (e₁, e₂) [m], shape (k, 2).
        mu: friction coefficient.
        margin: each vertex force must be inside its cone by more than this [N].

    Returns:
        ``(inside, forces)``; ``forces`` (k, 3) as (along e₁, along e₂, along n), verified, or None.
    """
    k = len(coordinates)
    size = float(np.abs(coordinates).max()) or 1.0
    a, b = coordinates[:, 0] / size, coordinates[:, 1] / size
    equations = np.zeros((6, 3 * k))  # rows: N, F1, F2, M1/size, M2/size, Mn/size
    equations[0, 2::3] = 1.0
    equations[1, 0::3] = 1.0
    equations[2, 1::3] = 1.0
    equations[3, 2::3] = b
    equations[4, 2::3] = -a
    equations[5, 0::3], equations[5, 1::3] = -b, a
    target = np.asarray(wrench, dtype=float) / np.array([1, 1, 1, size, size, size])
    if mu <= 0.0 or not np.isfinite(target).all():
        return False, None
    # Variables [f (3k), t]; maximise t with (μ f_n − t, f_1, f_2) in a second-order cone per vertex.
    cone_rows = np.zeros((3 * k, 3 * k + 1))
    for i in range(k):
        cone_rows[3 * i, 3 * i + 2], cone_rows[3 * i, -1] = -mu, 1.0
        cone_rows[3 * i + 1, 3 * i] = -1.0
        cone_rows[3 * i + 2, 3 * i + 1] = -1.0
    program = ConeProgram(
        cost=np.concatenate([np.zeros(3 * k), [-1.0]]),
        A_eq=np.hstack([equations, np.zeros((6, 1))]),
        b_eq=target,
        A_cone=cone_rows,
        b_cone=np.zeros(3 * k),
        cones=(3,) * k,
    )
    solution = solve_cone(program)
    if solution.status not in (Status.SOLVED, Status.ALMOST_SOLVED):
        return False, None
    forces = solution.x[: 3 * k]
    # Re-check: put the forces back on the wrench equations, then test every cone strictly.
    correction = np.linalg.lstsq(equations, target - equations @ forces, rcond=None)[0]
    forces = (forces + correction).reshape(k, 3)
    slack = mu * forces[:, 2] - np.hypot(forces[:, 0], forces[:, 1])
    if not (slack > margin).all():
        return False, None
    return True, forces
