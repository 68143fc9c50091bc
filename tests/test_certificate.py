"""Certificates of impossibility: the NNLS polish where interior-point duals fall short."""

from __future__ import annotations

import numpy as np
import pytest

from jampin import Tolerances, Verdict
from jampin.analysis.jamming_matrix import rounding_rows, stacked_jamming
from jampin.decision.certificate import (
    MarginPrograms,
    certificate_residual,
    decide,
    decide_batch,
    nonnegative_certificate,
    witness_margin,
)
from jampin.decision.margin_lp import decide_by_lp
from jampin.verdict import VERDICT_CODES


def certified_problem(seed: int, rows: int = 6, columns: int = 12, n_y: int = 6) -> np.ndarray:
    """Unit rows N with a Motzkin certificate by construction: N_yᵀλ = 0 and N_zᵀλ ≤ 0.

    Half the z-columns get N_zᵀλ = 0 exactly, which makes the margin LP's optimum
    t* = 0 degenerate (the case where Clarabel's duals can miss the residual tolerance (1e-9 then, 1e-12 now)).
    """
    rng = np.random.default_rng(seed)
    weights = rng.uniform(0.2, 1.0, rows)
    weights[rng.integers(rows)] = 0.0  # a row outside the support
    matrix = rng.normal(size=(rows, columns))
    target = np.zeros(columns)
    target[n_y + (columns - n_y) // 2 :] = -rng.uniform(0.1, 1.0, columns - n_y - (columns - n_y) // 2)
    last = int(np.flatnonzero(weights)[-1])
    matrix[last] += (target - weights @ matrix) / weights[last]
    return matrix / np.linalg.norm(matrix, axis=1)[:, None]


@pytest.mark.parametrize("seed", range(12))
def test_nonnegative_certificate_is_exact_when_one_exists(seed):
    normalized = certified_problem(seed)
    weights = nonnegative_certificate(normalized, 6)
    assert certificate_residual(normalized, 6, weights) <= 1e-12


@pytest.mark.parametrize("seed", range(12))
def test_lp_decision_is_impossible_with_a_verified_certificate(seed):
    normalized = certified_problem(seed)
    tolerances = Tolerances()
    for programs in (None, MarginPrograms()):
        decision = decide_by_lp(normalized, 6, tolerances, programs)
        assert decision.verdict is Verdict.IMPOSSIBLE
        assert certificate_residual(normalized, 6, decision.certificate) <= tolerances.certificate_residual
    assert decide(normalized, 6, tolerances).verdict is Verdict.IMPOSSIBLE


def test_nonnegative_certificate_fails_where_a_witness_exists():
    rng = np.random.default_rng(1)
    normalized = np.abs(rng.normal(size=(4, 5)))  # every row positive on c = (0, 1, 1, 1, 1)
    normalized /= np.linalg.norm(normalized, axis=1)[:, None]
    assert certificate_residual(normalized, 1, nonnegative_certificate(normalized, 1)) > 1e-3
    decision = decide(normalized, 1, Tolerances())
    assert decision.verdict is Verdict.POSSIBLE
    assert witness_margin(normalized, 1, decision.witness) >= Tolerances().witness_margin


# X E_J M (rows normalized) of benchmarks/scaling.py arm(6, seed=75): a 6-joint arm pushing a
# box, where the margin LP's optimum is degenerate (t* = 0, HiGHS agrees). Clarabel's duals
# give a certificate with residual 2.8e-9 (> the 1e-9 tolerance of the time) and the support least squares made it worse
# (0.043), so the analysis said "undetermined"; NNLS finds an exact one.
DEGENERATE = np.array([
    [0.08824166278406252, 0.08824166278406255, 0.08824166278406255, -0.13236249417609378,
     -0.13236249417609375, -0.165669382466737, 0.26472498835218755, 0.26472498835218755,
     0.26472498835218755, 0.17648332556812504, 0.1764833255681251, -0.8010140673234156],
    [0.0037630931564538207, 0.0037630931564538216, 0.0037630931564538216, -0.005644639734680731,
     -0.00564463973468073, 0.9989905284887133, 0.011289279469361462, 0.011289279469361462,
     0.011289279469361462, 0.0075261863129076415, 0.007526186312907643, -0.0376309315645382],
    [0.057031499621938805, 0.05703149962193881, 0.05703149962193881, -0.08554724943290822,
     -0.08554724943290819, -0.6485881420522472, 0.17109449886581643, 0.17109449886581643,
     0.17109449886581643, 0.11406299924387761, 0.11406299924387762, -0.6641522898788409],
    [-0.008233549393589749, -0.008233549393589749, -0.008233549393589749, 0.012350324090384621,
     0.01235032409038462, 0.49014282156909356, -0.024700648180769242, -0.024700648180769242,
     -0.024700648180769242, -0.016467098787179498, -0.016467098787179498, -0.8699878635363707],
    [-0.08796995795671482, -0.08796995795671482, -0.08796995795671482, 0.13195493693507224,
     0.13195493693507218, 0.8021369805626359, -0.2639098738701445, -0.2639098738701445,
     -0.2639098738701445, -0.17593991591342964, -0.17593991591342964, -0.16637590132091068],
    [0.07662188054996417, 0.07662188054996419, 0.07662188054996419, -0.11493282082494626,
     -0.11493282082494624, -0.6800391875488938, 0.2298656416498925, 0.2298656416498925,
     0.2298656416498925, 0.15324376109992835, 0.15324376109992838, -0.5366869839951302],
])


def test_degenerate_lp_gets_an_exact_certificate():
    tolerances = Tolerances()
    decision = decide_by_lp(DEGENERATE, 6, tolerances)
    assert decision.verdict is Verdict.IMPOSSIBLE
    assert decision.proof_value <= 1e-12
    assert certificate_residual(DEGENERATE, 6, decision.certificate) <= tolerances.certificate_residual


def test_rounding_level_rows_never_decide():
    """A row flagged as rounding noise is left out: alone it is undetermined, not impossible;
    a certificate on the other rows still proves impossible; a witness for the others does not
    prove possible."""
    tolerances = Tolerances()
    noise_row = np.array([[0.0, 1e-17]]) / 1e-17  # normalized noise: looks like a clear witness
    decision = decide_batch(noise_row[None], np.array([[True]]), 0, tolerances, None, np.array([[True]]))
    assert decision.verdict[0] == VERDICT_CODES.index(Verdict.UNDETERMINED)
    both = np.array([[[-1.0, -0.5], [0.0, 1.0]]])  # row 0 alone is a certificate
    decision = decide_batch(both, np.array([[True, True]]), 0, tolerances, None, np.array([[False, True]]))
    assert decision.verdict[0] == VERDICT_CODES.index(Verdict.IMPOSSIBLE)
    assert decision.certificate[0].tolist() == [1.0, 0.0]
    possible = np.array([[[1.0, 0.5], [0.0, 1.0]]])  # row 0 has a witness, row 1 is noise
    decision = decide_batch(possible, np.array([[True, True]]), 0, tolerances, None, np.array([[False, True]]))
    assert decision.verdict[0] == VERDICT_CODES.index(Verdict.UNDETERMINED)
    assert "rounding level" in decision.solver_status[0]


def test_a_row_zero_by_cancellation_is_rounding_noise_but_a_zero_row_of_zeros_is_not():
    """Terms that cancel to exactly 0.0 in floats give a row of unknown sign; μ = 0 gives true zeros."""
    # 0.30000000000000004 − 3 · 0.1 is exactly 0 in floats but 2.8e-17 in exact arithmetic
    values, size = stacked_jamming(
        np.array([[[3.0]]]), np.array([[[0.30000000000000004, 0.30000000000000004]]]),
        np.array([[[0.1, 0.1]]]), np.array([[-1.0]]), np.ones((1, 1)),
    )
    assert np.all(values == 0.0)
    assert rounding_rows(np.linalg.norm(values, axis=-1), size, np.array([1.0]), 1e-12).tolist() == [[True]]
    zeros, size = stacked_jamming(
        np.array([[[3.0]]]), np.zeros((1, 1, 2)), np.zeros((1, 1, 2)), np.array([[-1.0]]), np.ones((1, 1))
    )
    assert rounding_rows(np.linalg.norm(zeros, axis=-1), size, np.array([1.0]), 1e-12).tolist() == [[False]]
    # the floor grows with the condition number of Φ_I
    small, size = np.array([[[1e-9, 0.0]]]), np.array([[1.0]])
    assert rounding_rows(np.linalg.norm(small, axis=-1), size, np.array([1.0]), 1e-12).tolist() == [[False]]
    assert rounding_rows(np.linalg.norm(small, axis=-1), size, np.array([1e4]), 1e-12).tolist() == [[True]]
