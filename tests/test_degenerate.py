"""Near-degenerate configurations of the block-in-palm.

The truth comes from the paper's own matrices (eqs. 15–19), evaluated in
60-digit decimal arithmetic for the exact float inputs, independently of
jampin: ``Q_I c_A = [0, mg, (x + β/2) mg]`` gives the intensities (eq. 20)
and ``−(Z_II − Q_II Q_I⁻¹ Z_I)`` the jamming matrix ``X E_J M`` (eq. 21, X = −1).
``det Q_I = β (sin θ (1 − μ²) − 2 μ cos θ)`` vanishes at
``x* = α (1 − μ²) / (2 μ)`` (3/4 for the paper's μ = 0.5, α = 1), where
Φ_I is singular.

Every verdict must be right or ``undetermined``:

* ``impossible`` only where the truth is impossible (c_A > 0 and every entry
  of X E_J M ≤ 0), with a proof that holds exactly;
* ``not-stable`` (condition 3) only where some true intensity is ≤ 0, or is
  within the documented cone tolerance (``Tolerances.cone · max|c|``) of 0;
* ``not-stable`` (condition 2, Φ_I singular) only where the true equilibrated
  condition number of Φ_I is within a factor 10⁴ of the singularity threshold;
* never ``possible`` (this system is never first-order stable with jamming possible).

and the result reports the conditioning it saw.
"""

from __future__ import annotations

import math
from decimal import Decimal, getcontext

import numpy as np
import pytest

from jampin import Tolerances, Verdict
from jampin.scenes import block_in_palm

getcontext().prec = 60
THRESHOLD = Tolerances().singular_condition
CONE = Tolerances().cone


def _det3(m):
    return (
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    )


def _solve3(m, b):
    d = _det3(m)
    solution = []
    for i in range(3):
        replaced = [row[:] for row in m]
        for r in range(3):
            replaced[r][i] = b[r]
        solution.append(_det3(replaced) / d)
    return solution


def paper_truth(x: float, mu: float, alpha: float, beta: float, mg: float) -> dict:
    """The paper's c_A and X E_J M at the float inputs, in 60-digit arithmetic.

    The finger angle is the scene's ``atan2(alpha, x)`` (so γ = √(x² + α²)).
    """
    x, mu, alpha, beta, mg = (Decimal(v) for v in (x, mu, alpha, beta, mg))
    gamma = (x * x + alpha * alpha).sqrt()
    s, c = alpha / gamma, x / gamma
    q_one = [[-mu, -mu, s - mu * c], [Decimal(1), Decimal(1), -c - mu * s], [x, x + beta, -gamma]]
    z_one = [[mu, mu, s + mu * c], [Decimal(1), Decimal(1), -c + mu * s], [x, x + beta, -gamma]]
    det = _det3(q_one)
    if det == 0:
        return {"singular": True}
    intensities = _solve3(q_one, [Decimal(0), mg, (x + beta / 2) * mg])
    transposed = [[q_one[j][i] for j in range(3)] for i in range(3)]
    w = _solve3(transposed, [Decimal(0), Decimal(0), -gamma])
    z_two = [Decimal(0), Decimal(0), -gamma]
    row = [-(z_two[k] - sum(w[i] * z_one[i][k] for i in range(3))) for k in range(3)]
    scaled = np.array([[float(v) for v in r] for r in q_one])
    scaled /= np.linalg.norm(scaled, axis=1)[:, None]
    scaled /= np.linalg.norm(scaled, axis=0)
    # condition of the equilibrated Q_I: its smallest singular value is ~|det| / (product of norms)
    return {
        "singular": False,
        "intensities": [float(v) for v in intensities],
        "row": [float(v) for v in row],
        "det": det,
        "stable": all(v > 0 for v in intensities),
        "impossible": all(v > 0 for v in intensities) and all(v <= 0 for v in row),
        "equilibrated_det": abs(float(det)) / float(
            np.prod([math.sqrt(sum(float(e) ** 2 for e in r)) for r in q_one])
        ),
    }


def singular_x(mu: float, alpha: float) -> float:
    """``x*`` where Φ_I is singular, ``α (1 − μ²) / (2μ)``."""
    return alpha * (1.0 - mu * mu) / (2.0 * mu)


def check_verdict(result, truth: dict, context: str) -> str:
    """Assert the verdict is right or undetermined; return a short outcome label."""
    conditioning = result.conditioning
    assert conditioning.kinematics > 0 and np.isfinite(conditioning.kinematics), context
    assert conditioning.statics > 0, context
    verdict = result.verdict
    if verdict is Verdict.UNDETERMINED:
        return "undetermined"
    assert verdict is not Verdict.POSSIBLE, f"possible where the truth is never stable-and-possible: {context}"
    if verdict is Verdict.IMPOSSIBLE:
        assert not truth["singular"] and truth["impossible"], f"FALSE IMPOSSIBLE: {context} {truth}"
        assert result.verify() and result.verify(exact=True), context
        return "impossible"
    assert result.failure is not None, context
    if result.failure.condition == 3:
        if truth["singular"] or not truth["stable"]:
            return "not-stable:3"
        # the strict cone test has a margin of tolerances.cone · max|c| (the safe side)
        true_c = np.abs(truth["intensities"])
        assert true_c.min() <= 10 * CONE * true_c.max(), f"condition 3 but c_A > 0: {context} {truth}"
        return "not-stable:3 (within the cone tolerance)"
    if result.failure.condition == 1:
        # far out (x ~ 1/μ) the finger's normal is nearly vertical and hardly fixes the block's
        # x velocity: A_I, scaled by each coordinate's reach, is that ill-conditioned (safe side)
        assert conditioning.kinematics > THRESHOLD, context
        return "not-stable:1"
    assert result.failure.condition == 2, f"unexpected failure {result.failure}: {context}"
    assert truth["singular"] or truth["equilibrated_det"] < 1e4 / THRESHOLD, (
        f"Phi_I called singular but its equilibrated determinant is {truth['equilibrated_det']:.3g}: {context}"
    )
    assert conditioning.statics > THRESHOLD, context
    return "not-stable:2"


OFFSETS = [sign * 10.0**-k for k in range(1, 13) for sign in (-1.0, 1.0)]


@pytest.mark.parametrize("length", [1e-4, 1e-2, 1.0, 1e3])
@pytest.mark.parametrize("mass", [1e-3, 1.0, 1e3])
def test_approach_the_singular_configuration_from_both_sides(length, mass):
    scene = block_in_palm(mu=0.5, alpha=length, beta=2.0 * length, mass=mass, gravity=9.81)
    outcomes = {}
    for offset in sorted(OFFSETS, key=abs, reverse=True):
        x = length * (0.75 + offset)
        truth = paper_truth(x, 0.5, length, 2.0 * length, mass * 9.81)
        result = scene.analyze(x)
        outcome = check_verdict(result, truth, f"L={length} m={mass} x={x!r}")
        outcomes[offset] = outcome
    # far from the singularity the verdict is decided, not undetermined: right on both sides
    assert outcomes[-0.1] == "impossible" and outcomes[-1e-3] == "impossible"
    assert outcomes[0.1] == "not-stable:3" and outcomes[1e-3] == "not-stable:3"


def test_conditioning_grows_as_the_singularity_is_approached():
    scene = block_in_palm()
    conditions = [scene.analyze(0.75 - 10.0**-k).conditioning.statics for k in range(1, 13)]
    assert all(b > a for a, b in zip(conditions, conditions[1:]))
    # the condition number of Φ_I grows like 1/|x − x*|: within a decade of 10^k each step
    ratios = np.array(conditions[1:]) / np.array(conditions[:-1])
    assert np.all((ratios > 3) & (ratios < 30))
    explained = scene.analyze(0.75 - 1e-6).explain()
    assert "Phi_I" in explained


@pytest.mark.parametrize("mu", [0.0, 1e-12, 1e-9, 1e-6, 1e-3, 0.1, 0.5, 0.9, 0.999, 1.0, 1.001, 2.0, 10.0, 1e3, 1e6])
def test_friction_from_zero_to_huge(mu):
    scene = block_in_palm(mu=mu)
    xs = [0.05, 0.3, 0.75, 1.5, 10.0]
    if 0 < mu < 1:
        star = singular_x(mu, 1.0)
        xs += [star * (1 + sign * 10.0**-k) for k in (1, 3, 6, 9, 12) for sign in (-1, 1)]
    seen = []
    for x in xs:
        truth = paper_truth(x, mu, 1.0, 2.0, 1.0)
        result = scene.analyze(x)
        seen.append(check_verdict(result, truth, f"mu={mu} x={x!r}"))
    if 1e-3 <= mu <= 0.9:
        assert "impossible" in seen  # the stable side is decided


def test_zero_friction_gives_a_zero_jamming_matrix():
    # μ = 0: the z-direction of each contact is its own normal, so M = 0 in exact arithmetic
    # (X E_J M c = 0 is never > 0). The frictionless finger cannot push: its force is 0, so
    # the plan is not first-order stable (condition 3 at the finger), exactly as the truth says.
    result = block_in_palm(mu=0.0).analyze(0.3)
    truth = paper_truth(0.3, 0.0, 1.0, 2.0, 1.0)
    assert max(abs(v) for v in truth["row"]) < 1e-40 and abs(truth["intensities"][2]) < 1e-40
    assert result.verdict is Verdict.NOT_STABLE
    assert result.failure.condition == 3 and result.failure.where == ("finger",)
    assert np.max(np.abs(result.jamming_matrix.values)) < 1e-12


def test_masses_over_six_orders_give_the_same_verdicts_and_matrix():
    reference = block_in_palm(mass=1.0).analyze(0.5)
    for mass in (1e-3, 1e-1, 1e1, 1e3):
        result = block_in_palm(mass=mass).analyze(0.5)
        assert result.verdict is reference.verdict is Verdict.IMPOSSIBLE
        np.testing.assert_allclose(result.jamming_matrix.values, reference.jamming_matrix.values, rtol=1e-12)
        np.testing.assert_allclose(result.intensities, mass * reference.intensities, rtol=1e-12)


def test_exact_mode_near_the_singularity_is_never_wrong():
    from jampin import JamAnalyzer
    from jampin.scenes.block_in_palm import block_in_palm_contacts

    scene = block_in_palm()
    strict = JamAnalyzer(
        scene.analyzer.model, block_in_palm_contacts(0.5, 1.0, 2.0), {"finger_joint": "position"},
        plane="xy", tolerances=Tolerances(require_exact=True),
    )
    for offset in OFFSETS:
        point = scene.plan(0.75 + offset)
        result = strict.analyze(point.q, point.v_plan)
        outcome = check_verdict(result, paper_truth(0.75 + offset, 0.5, 1.0, 2.0, 1.0), f"x=3/4{offset:+g}")
        if outcome == "impossible":
            assert result.exact is not None and result.exact.holds
