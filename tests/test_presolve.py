"""The exact presolve of the margin LP, the row-block certificates and the batch-of-one path.

Each is held to the unreduced margin LP (Clarabel, no presolve) and to HiGHS:
verdicts never flip between possible and impossible, margins agree, and every
proof is re-checked on the full matrix.
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles import highs_margin

from jampin import Tolerances, Verdict, solvers
from jampin.decision.certificate import METHODS, decide_batch
from jampin.decision.margin_lp import decide_by_lp, margin_problem
from jampin.decision.motzkin import certificate_residual, support_blocks
from jampin.decision.presolve import presolve

TOLERANCES = Tolerances()


def normalized(values: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(values, axis=1)
    return values / np.where(norms > 0.0, norms, 1.0)[:, None]


def one_signed_matrix(rng: np.random.Generator) -> tuple[np.ndarray, int]:
    """A random matrix with some columns of one sign (or zero) and sometimes constant rows."""
    m, n_y, n_z = int(rng.integers(2, 9)), int(rng.integers(0, 5)), int(rng.integers(1, 6))
    values = rng.normal(size=(m, n_y + n_z))
    for c in range(n_y + n_z):
        kind = rng.integers(0, 5)
        if kind == 0:
            values[:, c] = np.abs(values[:, c])
        elif kind == 1:
            values[:, c] = -np.abs(values[:, c])
        elif kind == 2:
            values[:, c] = 0.0
    values[rng.random(values.shape) < 0.3] = 0.0
    return normalized(values), n_y


def unreduced_margin(matrix: np.ndarray, n_y: int) -> float:
    solution = solvers.solve(margin_problem(matrix, n_y))
    assert solution.found
    return float(solution.x[-1])


@pytest.mark.parametrize("seed", range(4))
def test_presolved_lp_keeps_the_margin_and_its_proofs(seed):
    rng = np.random.default_rng(seed)
    reduced_cases = decided = 0
    for _ in range(60):
        matrix, n_y = one_signed_matrix(rng)
        reduction = presolve(matrix, n_y)
        reduced_cases += reduction is not None
        oracle, _ = highs_margin(matrix, n_y)
        assert unreduced_margin(matrix, n_y) == pytest.approx(oracle, abs=1e-7)
        decision = decide_by_lp(matrix, n_y, TOLERANCES)
        if decision.verdict is Verdict.POSSIBLE:
            assert oracle > 0.0
            assert decision.margin == pytest.approx(oracle, abs=1e-7)
            assert np.min(matrix @ decision.witness) == decision.proof_value >= TOLERANCES.witness_margin
            assert np.all(decision.witness[n_y:] >= 0.0) and np.all(np.abs(decision.witness) <= 1.0)
        elif decision.verdict is Verdict.IMPOSSIBLE:
            assert oracle <= 1e-7
            residual = certificate_residual(matrix, n_y, decision.certificate)
            assert residual == decision.proof_value <= TOLERANCES.certificate_residual
        decided += decision.verdict is not Verdict.UNDETERMINED
    assert reduced_cases >= 40 and decided >= 55


def test_presolve_fixes_one_signed_columns_at_their_best_bound():
    matrix = normalized(np.array([
        [1.0, -2.0, 0.5, -1.0, 0.0, 2.0],
        [0.5, -1.0, -0.5, -3.0, 0.0, 1.0],
        [2.0, 0.0, 1.0, 0.0, 0.0, 0.0],
    ]))
    reduction = presolve(matrix, 3)
    # free: ≥ 0 at +1, ≤ 0 at −1, mixed kept; z: ≤ 0 at 0, zero at 0, ≥ 0 at 1
    np.testing.assert_array_equal(reduction.fixed, [1.0, -1.0, 0.0, 0.0, 0.0, 1.0])
    np.testing.assert_array_equal(reduction.columns, [2])
    assert reduction.n_y == 1
    np.testing.assert_allclose(reduction.offset, (matrix @ reduction.fixed)[reduction.rows])
    assert np.all(reduction.offset >= 0.0)
    # every row varies with the kept column: no constant row
    np.testing.assert_array_equal(reduction.rows, [0, 1, 2])
    assert reduction.constant == np.inf


def test_all_rows_constant_is_decided_without_a_solver():
    matrix = normalized(np.array([[1.0, -0.5, 2.0], [0.3, -1.0, 0.0]]))
    decision = decide_by_lp(matrix, 1, TOLERANCES)
    oracle, _ = highs_margin(matrix, 1)
    assert decision.verdict is Verdict.POSSIBLE and decision.solver_status is None
    assert decision.margin == pytest.approx(oracle, abs=1e-9)
    np.testing.assert_array_equal(decision.witness, [1.0, 0.0, 1.0])


def block_matrix(rng: np.random.Generator, fingers: int) -> np.ndarray:
    """Dense rows over every column, then a pair of rows per finger on its own (y, z) columns."""
    k = 2 * fingers  # columns: y_0..y_{f-1}, z_0..z_{f-1}
    dense = rng.normal(size=(3, k))
    pairs = np.zeros((2 * fingers, k))
    for f in range(fingers):
        pairs[2 * f : 2 * f + 2, [f, fingers + f]] = rng.normal(size=(2, 2))
    return normalized(np.vstack([dense, pairs]))


def test_row_blocks_are_the_rows_of_one_support():
    matrix = block_matrix(np.random.default_rng(3), 4)
    blocks = support_blocks(matrix, 4)
    assert len(blocks) == 2  # the dense rows, then the pairs (one shape), in the order of their first rows
    rows, columns, free = blocks[0]
    np.testing.assert_array_equal(rows, [[0, 1, 2]])
    np.testing.assert_array_equal(columns, [np.arange(8)])
    assert free == 4
    rows, columns, free = blocks[1]
    np.testing.assert_array_equal(rows, [[3, 4], [5, 6], [7, 8], [9, 10]])
    np.testing.assert_array_equal(columns, [[0, 4], [1, 5], [2, 6], [3, 7]])
    assert free == 1


@pytest.mark.parametrize("seed", range(3))
def test_block_certificates_agree_with_the_lp_and_highs(seed):
    rng = np.random.default_rng(seed)
    methods = set()
    for _ in range(40):
        fingers = int(rng.integers(2, 7))
        matrix = block_matrix(rng, fingers)
        decision = decide_batch(matrix[None], np.ones((1, len(matrix)), dtype=bool), fingers, TOLERANCES)
        verdict = tuple(Verdict)[int(decision.verdict[0])]
        oracle, _ = highs_margin(matrix, fingers)
        lp = decide_by_lp(matrix, fingers, TOLERANCES)
        assert verdict is lp.verdict
        if verdict is Verdict.IMPOSSIBLE:
            assert oracle <= 1e-7
            residual = certificate_residual(matrix, fingers, decision.certificate[0])
            assert residual == decision.proof_value[0] <= TOLERANCES.certificate_residual
        else:
            assert oracle > 0.0
        methods.add(METHODS[int(decision.method[0])])
    assert {"vertices", "lp"} <= methods


@pytest.mark.parametrize("seed", range(3))
def test_a_batch_of_one_decides_like_the_stack(seed):
    """The batch-of-one path gives the same arrays as the same system inside a stack of two."""
    rng = np.random.default_rng(seed)
    paths = set()
    for _ in range(80):
        m, n_y, n_z = int(rng.integers(1, 5)), int(rng.integers(0, 2)), int(rng.integers(1, 3))
        matrix = normalized(rng.normal(size=(m, n_y + n_z)) - rng.uniform(0, 1.5))
        rows = np.ones((1, m), dtype=bool)
        if m > 2 and rng.random() < 0.3:
            rows[0, 0] = False
        one = decide_batch(matrix[None], rows, n_y, TOLERANCES)
        two = decide_batch(np.stack([matrix, matrix]), np.vstack([rows, rows]), n_y, TOLERANCES)
        for field in ("verdict", "margin", "witness", "certificate", "proof_value", "method"):
            np.testing.assert_allclose(getattr(one, field)[0], getattr(two, field)[0], rtol=0, atol=1e-9)
        paths.add(METHODS[int(one.method[0])])
    assert {"rows", "vertices", "lp"} <= paths


def test_a_one_row_system_decides_exactly_like_the_stack():
    """The one-row path (the common single-joint push) gives the stack path's arrays bit for bit."""
    rng = np.random.default_rng(8)
    verdicts = set()
    for _ in range(3000):
        r, width = int(rng.integers(1, 4)), int(rng.integers(1, 6))
        n_y = int(rng.integers(0, width + 1))
        matrix = rng.normal(size=(1, r, width)) * rng.choice([1.0, 1e-13, 0.0], size=(1, r, width), p=[0.7, 0.15, 0.15])
        if rng.random() < 0.3:
            matrix[..., n_y:] = -np.abs(matrix[..., n_y:])
        if rng.random() < 0.05:
            matrix[0, :, 0] = rng.choice([np.inf, np.nan])
        rows = np.zeros((1, r), dtype=bool)
        rows[0, rng.integers(r)] = True
        one = decide_batch(matrix, rows, n_y, TOLERANCES)
        two = decide_batch(np.concatenate([matrix, matrix]), np.vstack([rows, rows]), n_y, TOLERANCES)
        for field in ("verdict", "margin", "witness", "certificate", "proof_value", "method"):
            np.testing.assert_array_equal(getattr(one, field)[0], getattr(two, field)[0])
        assert one.solver_status[0] == two.solver_status[0]
        verdicts.add(int(one.verdict[0]))
    assert verdicts == {0, 1, 2}


def test_a_constant_row_at_zero_is_a_certificate_without_a_solver():
    # row 1 is constant (its only entry is in a z-column ≤ 0, fixed at 0) with value 0
    matrix = normalized(np.array([[1.0, -1.0, -0.5], [0.0, 0.0, -1.0], [-1.0, 1.0, 0.0]]))
    decision = decide_by_lp(matrix, 2, TOLERANCES)
    assert decision.verdict is Verdict.IMPOSSIBLE and decision.solver_status is None
    np.testing.assert_array_equal(decision.certificate, [0.0, 1.0, 0.0])


@pytest.mark.parametrize("compiled", [False, True])
def test_the_batch_of_one_path_with_and_without_numba_loaded(compiled):
    """Both orders of the batch-of-one path (numpy row test first, or the compiled proposal) decide alike."""
    from jampin.decision.certificate import _decide_one

    rng = np.random.default_rng(5)
    decided = set()
    for _ in range(120):
        m, n_y, n_z = int(rng.integers(2, 5)), int(rng.integers(0, 2)), int(rng.integers(1, 3))
        matrix = normalized(rng.normal(size=(m, n_y + n_z)) - rng.uniform(0, 1.5))
        if rng.random() < 0.1:
            matrix[0, 0] = rng.choice([np.inf, np.nan])
        rows = np.ones((1, m), dtype=bool)
        one = _decide_one(matrix[None], rows, n_y, TOLERANCES, compiled)
        stack = decide_batch(np.stack([matrix, matrix]), np.vstack([rows, rows]), n_y, TOLERANCES)
        if isinstance(one, bool):
            assert stack.verdict[0] != 0 or stack.method[0] == METHODS.index("lp")
            continue
        for field in ("verdict", "margin", "certificate", "proof_value", "method"):
            np.testing.assert_array_equal(getattr(one, field)[0], getattr(stack, field)[0])
        decided.add(METHODS[int(one.method[0])])
    assert decided == {"rows", "vertices"}


def test_residual_floor_bounds_every_certificate_and_the_kernel_agrees():
    from jampin.decision import kernel
    from jampin.decision.presolve import residual_floor

    rng = np.random.default_rng(9)
    positive = 0
    for _ in range(200):
        matrix, n_y = one_signed_matrix(rng)
        floor = residual_floor(matrix, n_y)
        assert kernel.residual_floor(matrix, n_y) == pytest.approx(floor, abs=1e-12)
        for _ in range(5):  # every λ on the simplex has δ(λ) ≥ the floor
            weights = rng.random(len(matrix)) ** 4
            weights /= weights.sum()
            assert certificate_residual(matrix, n_y, weights) >= floor - 1e-12
        positive += floor > 0.0
    assert positive >= 20
