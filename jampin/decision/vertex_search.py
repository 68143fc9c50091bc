"""Certificates found at vertices, for :func:`jampin.decision.certificate.decide_batch`: of the
whole system where it is small (:func:`decide_by_vertices`), of row blocks where it is larger
(:func:`decide_by_blocks`). The numba kernels (:mod:`jampin.decision.kernel`) propose;
numpy's re-check on the system's rows (:func:`jampin.decision.motzkin.certificate_residual`)
decides."""

from __future__ import annotations

import numpy as np

from jampin.decision.decision_record import VERTICES, BatchDecision
from jampin.decision.motzkin import (
    VERTEX_LIMIT,
    certificate_residual,
    support_blocks,
    vertex_subsets,
)
from jampin.decision.presolve import residual_floor
from jampin.tolerances import Tolerances
from jampin.verdict import IMPOSSIBLE


def decide_by_blocks(
    normalized: np.ndarray, rows: np.ndarray, n_y: int, tolerances: Tolerances, candidates: np.ndarray,
    out: BatchDecision,
) -> None:
    """Vertex certificates of row blocks (:func:`jampin.decision.motzkin.support_blocks`) for larger systems.

    Blocks of one shape are enumerated together (:func:`jampin.decision.kernel.first_vertex_certificate`);
    the first certificate, shape by shape and in block order, that numpy
    re-checks on the whole system (:func:`certificate_residual`) decides ``impossible``.
    """
    for i in np.flatnonzero(candidates):
        system = normalized[i][rows[i]]
        if residual_floor(system, n_y) > 2.0 * tolerances.certificate_residual:
            continue  # no λ can pass the check (docs/theory.md §5, "Presolve")
        blocks = support_blocks(system, n_y)
        if not blocks:
            continue
        from jampin.decision import kernel  # noqa: I001  (numba loads its cache only when a system needs it)

        for block_rows, columns, free in blocks:
            stack = np.ascontiguousarray(system[block_rows[:, :, None], columns[:, None, :]])
            index = 0
            while index >= 0 and out.verdict[i] != IMPOSSIBLE:
                index, found = kernel.first_vertex_certificate(stack, free, tolerances.certificate_residual, index)
                if index < 0:
                    break
                weights = np.zeros(len(normalized[i]))
                weights[np.flatnonzero(rows[i])[block_rows[index]]] = found
                record_vertex(out, i, normalized[i][rows[i]], rows[i], n_y, weights, tolerances)
                index += 1
            if out.verdict[i] == IMPOSSIBLE:
                break


def decide_by_vertices(
    normalized: np.ndarray, rows: np.ndarray, n_y: int, tolerances: Tolerances, candidates: np.ndarray,
    out: BatchDecision,
) -> None:
    """Certificates at vertices (:func:`jampin.decision.kernel.vertex_certificates`) for small systems.

    Writes ``impossible`` where one is found and re-checked by numpy
    (:func:`certificate_residual`); leaves the others (still undetermined) to the LP.
    """
    sizes = rows.sum(axis=1)
    width = normalized.shape[2]
    small = [
        i for i in np.flatnonzero(candidates) if vertex_subsets(int(sizes[i]), width, n_y) <= VERTEX_LIMIT
    ]
    if not small:
        return
    from jampin.decision import kernel  # noqa: I001  (numba loads its cache only when a system needs it)

    systems = np.array(small, dtype=np.int64)
    found = kernel.vertex_certificates(
        np.ascontiguousarray(normalized, dtype=float),
        np.ascontiguousarray(rows, dtype=bool),
        int(n_y),
        float(tolerances.certificate_residual),
        systems,
    )
    for weights, i in zip(found, small):
        if np.isfinite(weights).all():
            record_vertex(out, i, normalized[i][rows[i]], rows[i], n_y, weights, tolerances)


def record_vertex(
    out: BatchDecision, i: int, system: np.ndarray, rows: np.ndarray, n_y: int, weights: np.ndarray,
    tolerances: Tolerances,
) -> None:
    """Write ``impossible`` with the vertex certificate ``weights`` (over all r rows) into system i
    of ``out`` if numpy's re-check on the system's rows passes."""
    residual = certificate_residual(system, n_y, weights[rows])
    if residual <= tolerances.certificate_residual:  # the numpy re-check decides
        out.verdict[i], out.margin[i], out.proof_value[i] = IMPOSSIBLE, 0.0, residual
        out.method[i] = VERTICES
        out.certificate[i] = weights
