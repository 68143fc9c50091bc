"""The compiled kernels (jampin.decision.kernel) against their numpy references, and the vertex path
of the decision against the margin LP and the HiGHS oracle."""

from __future__ import annotations

import os

import numpy as np
import pytest
from oracles import highs_margin

from jampin import Tolerances, Verdict, scenes
from jampin.decision import kernel
from jampin.decision.certificate import decide
from jampin.decision.margin_lp import decide_by_lp
from jampin.decision.motzkin import certificate_residual, vertex_certificate, vertex_subsets

TOLERANCE = Tolerances().certificate_residual


def random_system(rng: np.random.Generator, certified: bool) -> tuple[np.ndarray, int]:
    """Unit rows (m ≤ 4, k ≤ 5); ``certified``: a Motzkin certificate built in, often degenerate."""
    m, k = int(rng.integers(2, 5)), int(rng.integers(1, 6))
    n_y = int(rng.integers(0, k + 1))
    matrix = rng.normal(size=(m, k))
    if certified:
        weights = rng.uniform(0.1, 1.0, m)
        weights[rng.random(m) < 0.3] = 0.0
        weights[0] = max(weights[0], 0.5)
        target = np.zeros(k)
        target[n_y:] = -rng.uniform(0.0, 1.0, k - n_y) * (rng.random(k - n_y) < 0.5)
        matrix[0] += (target - weights @ matrix) / weights[0]
    norms = np.linalg.norm(matrix, axis=1)
    if norms.min() < 1e-3:  # a (nearly) zero row: draw again
        return random_system(rng, certified)
    return matrix / norms[:, None], n_y


def scene_systems() -> list[tuple[np.ndarray, int]]:
    """Jamming matrices of every bundled scene at a few plan points."""
    systems = []
    for build in (
        scenes.block_in_palm,
        scenes.peg_in_hole,
        scenes.block_in_palm_geometry,
        scenes.stacked_boxes,
        scenes.panda_push,
        scenes.panda_peg_in_hole,
        scenes.allegro_ball,
    ):
        scene = build()
        lo, hi = scene.default_range
        for s in np.linspace(lo, hi, 4):
            matrix = scene.analyze(float(s)).jamming_matrix
            if matrix is not None and matrix.shape[0] > 0:
                systems.append((np.ascontiguousarray(matrix.normalized), matrix.n_y))
    return systems


@pytest.fixture(scope="module")
def bundled():
    return scene_systems()


def random_systems(count: int = 300) -> list[tuple[np.ndarray, int]]:
    rng = np.random.default_rng(12)
    return [random_system(rng, certified=bool(i % 2)) for i in range(count)]


def test_vertex_kernel_equals_its_numpy_reference(bundled):
    found = 0
    for normalized, n_y in bundled + random_systems():
        compiled = kernel.vertex_certificate(normalized, n_y, TOLERANCE)
        reference = vertex_certificate(normalized, n_y, TOLERANCE)
        assert np.isfinite(compiled).all() == np.isfinite(reference).all()
        if np.isfinite(reference).all():
            found += 1
            np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12)
            assert certificate_residual(normalized, n_y, compiled) <= TOLERANCE
    assert found >= 100


def test_vertex_certificates_agree_with_the_lp_and_highs(bundled):
    """A vertex certificate exists exactly where HiGHS finds margin ≤ 0 (away from the tolerance
    band) and the margin LP says impossible; decide() keeps the LP's verdict elsewhere."""
    tolerances = Tolerances()
    checked = {Verdict.IMPOSSIBLE: 0, Verdict.POSSIBLE: 0}
    for normalized, n_y in bundled + random_systems():
        if vertex_subsets(*normalized.shape, n_y) > 600:
            continue
        weights = kernel.vertex_certificate(normalized, n_y, TOLERANCE)
        highs, _ = highs_margin(normalized, n_y)
        lp = decide_by_lp(normalized, n_y, tolerances)
        decision = decide(normalized, n_y, tolerances)
        if np.isfinite(weights).all():
            assert highs <= 1e-9 and lp.verdict is Verdict.IMPOSSIBLE
            assert decision.verdict is Verdict.IMPOSSIBLE
            checked[Verdict.IMPOSSIBLE] += 1
        elif highs >= 1e-7:
            assert lp.verdict is decision.verdict is Verdict.POSSIBLE
            checked[Verdict.POSSIBLE] += 1
        elif highs <= -1e-7:  # strictly impossible: the enumeration must not miss it
            pytest.fail(f"no vertex certificate although HiGHS margin {highs}")
        if decision.verdict is Verdict.IMPOSSIBLE:
            assert certificate_residual(normalized, n_y, decision.certificate) <= TOLERANCE
    assert min(checked.values()) >= 50


def test_decision_by_vertices_is_reported_and_verifiable():
    normalized = np.array([[1.0, -1.0], [-1.0, -1.0]]) / np.sqrt(2.0)  # rows sum to (0, -√2)
    decision = decide(normalized, 1, Tolerances())
    assert decision.verdict is Verdict.IMPOSSIBLE and decision.method == "vertices"
    np.testing.assert_allclose(decision.certificate, [0.5, 0.5], atol=1e-15)
    assert decision.solver_status is None


def test_kernels_are_cached_on_disk():
    """cache=True: each compiled kernel has an index file on disk, so later processes load it."""
    kernel.vertex_certificate(np.eye(2), 0, TOLERANCE)
    for function in (kernel.vertex_certificate,):
        assert function.signatures, f"{function.__name__} was not compiled"
        files = os.listdir(function._cache._cache_path)
        assert any(f.startswith(f"kernel.{function.__name__}-") and f.endswith(".nbi") for f in files)
