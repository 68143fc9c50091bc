"""Vertex certificates re-checked together equal those re-checked one system at a time, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from jampin import Tolerances
from jampin.decision import kernel
from jampin.decision.decision_record import BatchDecision
from jampin.decision.vertex_search import record_vertex, record_vertices


def blank(count: int, height: int, width: int) -> BatchDecision:
    def nan(*shape: int) -> np.ndarray:
        return np.full(shape, np.nan)

    return BatchDecision(np.full(count, 2), nan(count), nan(count, width), nan(count, height), nan(count),
                         np.zeros(count, dtype=int), [None] * count)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("n_y", [0, 1, 2])
def test_batched_recheck_equals_one_at_a_time(seed, n_y):
    rng = np.random.default_rng(seed)
    count, height, width = 300, 4, 5
    normalized = rng.normal(size=(count, height, width))
    normalized[: count // 2, :, n_y:] = -np.abs(normalized[: count // 2, :, n_y:])  # many impossible systems
    normalized /= np.linalg.norm(normalized, axis=2, keepdims=True)
    rows = rng.random((count, height)) < 0.8
    rows[:, 0] = True  # at least one row each; several masks in one batch
    systems = np.arange(count, dtype=np.int64)
    tolerances = Tolerances()
    found = kernel.vertex_certificates(normalized, rows, n_y, tolerances.certificate_residual, systems)
    found[::7] = found[::7] * 1.5  # proposals the simplex test refuses
    one, together = blank(count, height, width), blank(count, height, width)
    for weights, i in zip(found, systems):
        if np.isfinite(weights).all():
            record_vertex(one, int(i), normalized[i][rows[i]], rows[i], n_y, weights, tolerances)
    record_vertices(together, normalized, rows, n_y, found, systems, tolerances)
    assert (one.verdict == 0).any() and (one.verdict != 0).any()  # both outcomes occur
    for name in ("verdict", "margin", "proof_value", "method", "certificate"):
        assert np.asarray(getattr(one, name)).tobytes() == np.asarray(getattr(together, name)).tobytes(), name
