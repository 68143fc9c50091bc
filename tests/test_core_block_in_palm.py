"""The paper's block-in-palm (§4.1): eqs. (20) and (21), verdicts, equilibrium."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from conftest import generalized_contact_force

from jampin import Verdict
from jampin.scenes import block_in_palm


def paper_intensities(x: float) -> np.ndarray:
    """Eq. (20) with mg = 1 (μ = 0.5, α = 1, β = 2)."""
    d = 2 * x - 1.5
    return np.array([-(3 + x) / 4 / d, -5 * (1 - x) / 4 / d, -math.sqrt(x * x + 1) / d])


def paper_jamming_matrix(x: float) -> np.ndarray:
    """Eq. (21): X E_J (Z_II − Q_II Q_I⁻¹ Z_I), 1 × 3."""
    d = 2 * x - 1.5
    g = math.sqrt(x * x + 1)
    return np.array([2 * (x * x + 1) / d, 2 * (x * x + 1) / d, g + 2.5 * g / d])


GRID = [x for x in np.linspace(0.02, 1.5, 75) if abs(x - 0.75) > 1e-3]


@pytest.mark.parametrize("x", GRID)
def test_eqs_20_and_21(palm, x):
    result = palm.analyze(x)
    assert result.jamming_matrix is not None
    np.testing.assert_allclose(np.asarray(result.jamming_matrix)[0], paper_jamming_matrix(x), rtol=1e-10)
    np.testing.assert_allclose(result.intensities, paper_intensities(x), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(result.position_efforts, [(x * x + 1) / (2 * x - 1.5)], rtol=1e-10)


def test_design_reference_numbers(palm):
    """docs/theory.md §7's table, to the digits printed there."""
    result = palm.analyze(0.3)
    np.testing.assert_allclose(result.intensities, [0.9167, 0.9722, 1.1600], atol=5e-5)
    np.testing.assert_allclose(result.position_efforts, [-1.2111], atol=5e-5)
    np.testing.assert_allclose(np.asarray(result.jamming_matrix), [[-2.4222, -2.4222, -1.8561]], atol=5e-5)
    result = palm.analyze(0.76)
    assert result.verdict is Verdict.NOT_STABLE
    np.testing.assert_allclose(np.asarray(result.jamming_matrix), [[157.76, 157.76, 158.26]], atol=5e-3)


@pytest.mark.parametrize("x", [x for x in GRID if x < 0.75])
def test_impossible_with_verified_certificate_before_three_quarters(palm, x):
    result = palm.analyze(x)
    assert result.verdict is Verdict.IMPOSSIBLE
    assert result.verify()
    matrix = np.asarray(result.jamming_matrix)
    weights = result.certificate
    assert np.all(weights >= 0) and weights.sum() == pytest.approx(1.0)
    assert np.all(matrix.T @ weights <= 0.0)


@pytest.mark.parametrize("x", [x for x in GRID if x > 0.75])
def test_not_stable_after_three_quarters(palm, x):
    result = palm.analyze(x)
    assert result.verdict is Verdict.NOT_STABLE
    assert result.failure.condition == 3
    small = 1e-9 * np.abs(result.intensities).max()
    pulling = {name for name, c in zip(result.contact_names, result.intensities) if c <= small}
    assert pulling and set(result.failure.where) == pulling  # eq. (20): right palm pushes for x > 1
    assert "pulls" in result.explain()


def test_singular_statics_at_three_quarters(palm):
    result = palm.analyze(0.75)
    assert result.verdict is Verdict.NOT_STABLE
    assert result.failure.condition == 2
    assert result.jamming_matrix is None
    assert result.conditioning.statics > 1e12


@pytest.mark.parametrize("x", [0.1, 0.3, 0.6, 1.2])
def test_equilibrium_holds_for_computed_forces(palm, x):
    """τ + Σ Dᵀ f = g, with Σ Dᵀ f recomputed by pin.rnea with external forces."""
    result = palm.analyze(x)
    analyzer = palm.analyzer
    point = palm.plan(x)
    kin_points, kin_normals = [], []
    for contacts in analyzer.bound_contacts:
        p, n = contacts.locate(analyzer.data)
        kin_points.append(p[0])
        kin_normals.append(n[0])
    forces = [
        (contacts.joint_a[0], contacts.joint_b[0], p, c * (n - 0.5 * s))
        for contacts, p, n, s, c in zip(
            analyzer.bound_contacts, kin_points, kin_normals, result.sliding_directions, result.intensities
        )
    ]
    generalized = generalized_contact_force(analyzer.model, analyzer.data, point.q, forces)
    tau = np.zeros(analyzer.model.nv)
    tau[analyzer.partition.group_two] = result.position_efforts
    gravity = pin.computeGeneralizedGravity(analyzer.model, analyzer.data, point.q)
    np.testing.assert_allclose(tau + generalized, gravity, atol=1e-10)


def test_mu_zero_gives_zero_jamming_matrix():
    scene = block_in_palm(mu=0.0)
    for x in [0.2, 0.5, 0.9, 1.4]:
        result = scene.analyze(x)
        np.testing.assert_allclose(np.asarray(result.jamming_matrix), 0.0, atol=1e-12)
        if result.failure is None:
            assert result.verdict is Verdict.IMPOSSIBLE and result.verify()


def test_sliding_directions_follow_the_plan(palm):
    result = palm.analyze(0.3)
    np.testing.assert_allclose(result.sliding_directions[0], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(result.sliding_directions[1], [1, 0, 0], atol=1e-12)
    theta = math.atan2(1.0, 0.3)
    np.testing.assert_allclose(result.sliding_directions[2], [math.cos(theta), math.sin(theta), 0], atol=1e-12)
    assert result.velocity[-1] == -1.0


def test_explain_is_readable(palm):
    text = palm.analyze(0.3).explain()
    assert text.startswith("verdict: impossible")
    assert "finger_joint" in text and "left_palm:z" in text
