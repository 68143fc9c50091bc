"""How role assignments are ranked: impossibility margin, stability slack, conditioning.

Used by :func:`jampin.advice.compliance.search_roles`; see its module docstring.
"""

from __future__ import annotations

import numpy as np

from jampin import solvers
from jampin.analysis.analyzer import JamAnalyzer
from jampin.analysis.result import JamResult
from jampin.analysis.stacked_analysis import configuration_view
from jampin.analysis.wrench_cone import polygon_inside
from jampin.contacts.contact import Mode
from jampin.contacts.patch import FaceState, Patch, all_face_states
from jampin.solvers import LinearProgram, SolverCache, Status
from jampin.tolerances import SIMPLEX

#: The impossibility margin's λ must cancel the y columns to this (absolute, rows of unit norm).
FREE_COLUMNS = 1e-9
#: Polishing keeps the weights above this fraction of the largest, and the z columns within
#: ACTIVE of the optimum as active.
SUPPORT, ACTIVE = 1e-7, 1e-6


def impossibility_margin(normalized: np.ndarray, n_y: int, cache: SolverCache | None = None) -> float:
    """``s* = max { s : λ ≥ 0, Σλ = 1, N_yᵀλ = 0, N_zᵀλ ≤ −s }`` (NaN if the LP fails).

    ``s* ≥ 0`` iff jamming is impossible for the row-normalized jamming
    matrix ``N`` (Motzkin); ``−inf`` if no ``λ`` has ``N_yᵀλ = 0``.
    Variables ``[λ, s]``, minimize ``−s`` (:mod:`jampin.solvers`, reusing
    ``cache``'s setups); the value returned is the one the polished λ achieves.
    """
    m, k = normalized.shape
    n_z = k - n_y
    cost = np.zeros(m + 1)
    cost[m] = -1.0
    equalities = np.zeros((1 + n_y, m + 1))
    equalities[0, :m] = 1.0  # Σλ = 1
    equalities[1:, :m] = normalized[:, :n_y].T  # N_yᵀλ = 0
    inequalities = np.ones((n_z, m + 1))
    inequalities[:, :m] = normalized[:, n_y:].T  # N_zᵀλ + s ≤ 0
    problem = LinearProgram.build(
        cost, inequalities, np.zeros(n_z), equalities, np.r_[1.0, np.zeros(n_y)],
        lower=np.r_[np.zeros(m), -np.inf],
    )
    solution = solvers.solve(problem, cache)
    if solution.status is Status.INFEASIBLE:
        return -np.inf
    if not solution.found:
        return np.nan
    weights = _polish(normalized, n_y, solution.x[:m], float(solution.x[m]))
    combined = normalized.T @ weights
    # the value the λ actually achieves, not the solver's claim
    if np.abs(combined[:n_y]).sum() > FREE_COLUMNS:
        return np.nan
    return float(-np.max(combined[n_y:]))


def _polish(normalized: np.ndarray, n_y: int, weights: np.ndarray, value: float) -> np.ndarray:
    """Solve the optimal face exactly: support of λ, y-columns zero, active z-columns at −s."""
    weights = np.maximum(weights, 0.0)
    weights /= weights.sum()
    support = weights > SUPPORT * weights.max()
    combined = normalized.T @ weights
    active = np.flatnonzero(combined[n_y:] > -value - ACTIVE) + n_y
    columns = list(range(n_y)) + list(active)
    k = int(support.sum())
    # unknowns [λ_S, s]: N_yᵀλ = 0, N_activeᵀλ + s = 0, Σλ = 1
    system = np.zeros((len(columns) + 1, k + 1))
    system[: len(columns), :k] = normalized[support][:, columns].T
    system[n_y : len(columns), k] = 1.0
    system[-1, :k] = 1.0
    rhs = np.zeros(len(columns) + 1)
    rhs[-1] = 1.0
    solution, *_ = np.linalg.lstsq(system, rhs, rcond=None)
    polished = np.zeros_like(weights)
    polished[support] = solution[:k]
    if np.any(polished < 0.0) or abs(polished.sum() - 1.0) > SIMPLEX:
        return weights
    better = normalized.T @ polished
    if np.abs(better[:n_y]).sum() <= np.abs(combined[:n_y]).sum() + SIMPLEX and np.max(better[n_y:]) <= np.max(combined[n_y:]) + SIMPLEX:
        return polished
    return weights


def stability_slack(result: JamResult, analyzer: JamAnalyzer, q: np.ndarray) -> float:
    """Smallest condition-3 slack over the contacts, over ``max|c|`` (> 0 when condition 3 holds).

    A point: ``μ c_n − ‖c_t‖`` (rolling) or ``c_n`` (sliding). A face, from the
    analysis's own face state at ``q`` (:func:`jampin.contacts.patch.all_face_states`):
    sliding, ``min(N, N·h_e(CoP)/w_e)`` over its edges (the quantities
    :func:`jampin.analysis.stability.face_cones` tests); a rolling edge in a plane,
    the smaller end force or ``μN − |F_t|``; a rolling polygon, the largest
    smallest vertex-cone margin that produces its wrench
    (:func:`jampin.analysis.wrench_cone.polygon_inside`). NaN if the intensities
    are unknown (or a rolling polygon's cone program fails).
    """
    c = result.intensities
    if c is None:
        return np.nan
    layout = analyzer.layout
    scale = float(np.max(np.abs(c))) or 1.0
    values = [float(c[layout.normal_row[k]]) for k in layout.single if layout.modes[k] is Mode.SLIDING]
    for i, k in enumerate(layout.rolling):
        normal = float(c[layout.normal_row[k]])
        values.append(min(normal, layout.mu[k] * normal - float(np.linalg.norm(c[layout.tangent_rows[i]]))))
    if layout.patches:
        view = configuration_view(analyzer.setup, q)
        states = all_face_states(layout, view.points, view.normals, view.directions)
        for (first, row, patch), state in zip(layout.patches, states):
            values.append(_face_slack(patch, state, c[row : row + patch.rows], float(layout.mu[first])))
    return float(min(values) / scale) if values else np.nan


def _face_slack(patch: Patch, state: FaceState, reported: np.ndarray, mu: float) -> float:
    """A face's condition-3 slack [N] from its reported intensities (see :func:`stability_slack`)."""
    total = float(reported[0])
    if patch.mode is Mode.SLIDING:
        vertex = np.linalg.solve(state.report[0], reported)  # the basis vertices' forces
        return min(total, float(np.min(state.edges[0] @ vertex)))
    if total <= 0.0:
        return total
    if patch.rows == 3:  # a planar edge: the end forces follow from (N, M) exactly, as in edge_inside
        a0, a1 = state.coordinates[0, list(patch.basis), 0]
        far = (float(reported[2]) - a0 * total) / (a1 - a0)
        return min(total - far, far, mu * total - abs(float(reported[1])))
    inside, forces = polygon_inside(reported, state.coordinates[0], mu, -np.inf)
    if forces is None:
        return np.nan
    return float(np.min(mu * forces[:, 2] - np.hypot(forces[:, 0], forces[:, 1])))


def scaled_conditioning(analyzer: JamAnalyzer, q: np.ndarray, result: JamResult) -> tuple[float, float]:
    """How close ``A_I`` and ``Φ_I`` are to singular, scaled by the *whole* system's rows and columns.

    A ranking measure, stricter than the analyzer's singularity test (which
    scales each coordinate by its largest reach at one contact and compares a
    condition number with 1e12): a column that is rounding noise (a joint that
    moves the contact points only tangentially, e.g. a wrist spinning a tool
    about its face normal) must count against a partition. Here every row of ``A`` is scaled by its norm over all
    ``nv`` coordinates, every column ``j`` of ``A_I`` by the norm of the
    contact-point motion ``‖D[:, :, j]‖`` the coordinate causes, and
    ``Φ_I`` (rows: coordinates, columns: intensities) likewise by the
    coordinate's ``‖D[:, :, j]‖`` and the intensity's column norm over all
    coordinates; all scalings are by positive per-unit factors, so the figure
    is still independent of units, but a negligible column stays negligible.
    The figure is ``1 / σ_min`` of the scaled block (its entries are ≤ 1, so
    ``σ_max ≤ √n``): unlike a condition number it also sees a block that is
    rounding noise as a whole (a joint whose axis lies in the plane of all
    contact forces feels none of them).

    Returns:
        ``(kinematics, statics)``; ``inf`` when a scale is zero.
    """
    view = configuration_view(analyzer.setup, q, result.sliding_directions)
    constraints, jacobians = view.constraints[0], view.jacobians[0]
    one = analyzer.partition.group_one
    motion = np.sqrt(np.sum(jacobians**2, axis=(0, 1)))  # per coordinate, shape (nv,)
    rows = np.linalg.norm(constraints, axis=1)
    if np.any(rows == 0.0) or np.any(motion[one] == 0.0):
        return np.inf, np.inf
    kinematic = _inverse_smallest_singular_value(constraints[:, one] / rows[:, None] / motion[one])
    if result.sliding_directions is None:
        return kinematic, np.inf
    wrench = view.wrenches[0, :, : analyzer.layout.rows]  # Φ
    columns = np.linalg.norm(wrench / np.where(motion > 0, motion, 1.0)[:, None], axis=0)
    if np.any(columns == 0.0):
        return kinematic, np.inf
    static = _inverse_smallest_singular_value(wrench[one] / motion[one][:, None] / columns)
    return kinematic, static


def _inverse_smallest_singular_value(scaled: np.ndarray) -> float:
    """``1 / σ_min`` of a block whose entries are at most 1 after whole-system scaling."""
    smallest = float(np.linalg.svd(scaled, compute_uv=False)[-1])
    return np.inf if smallest == 0.0 else 1.0 / smallest
