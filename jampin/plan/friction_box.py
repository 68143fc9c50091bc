"""Verdicts over friction intervals: one proof for every μ in a box.

The structure is in :mod:`jampin.plan.friction`: at a fixed configuration and plan
every determinant-scaled quantity is multi-affine in the μ of the contacts, so
a sign proven at the 2ⁿ vertices of the box of the n uncertain coefficients
holds on the whole box. :func:`verdict_over_intervals` uses this:

* ``impossible`` only when Δ has one strict sign at every vertex (so Φ_I is
  invertible on the box), the stability conditions hold at every vertex in the
  form above (sliding intensities compressive; planar rolling contacts
  ``μ c_n ± c_t > 0``; in 3D the sufficient ``μ c_n ± c_t1 ± c_t2 > 0``), and one
  λ ≥ 0, Σλ = 1 satisfies the Motzkin conditions at every vertex (found by
  NNLS or a Clarabel LP, and re-checked). This is a proof for every μ in the
  box, up to the same rounding tolerance as the core's certificates.
* ``possible`` when some μ in the box (a vertex or a sampled point) has a
  verified witness; ``everywhere`` is True when one witness c works at every
  vertex, hence on the whole box.
* ``not-stable`` when Δ changes sign between vertices (Φ_I is singular
  somewhere in the box) or some vertex or sample is not first-order stable.
* ``undetermined`` otherwise; never ``impossible`` from samples.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from jampin import solvers
from jampin.analysis.analyzer import JamAnalyzer
from jampin.decision.certificate import (
    certificate_residual,
    margin_problem,
    nonnegative_certificate,
    refine_certificate,
)
from jampin.exceptions import InputError
from jampin.plan.friction import (
    FrictionDependence,
    analyze_point,
    friction_dependence,
    friction_vector,
    refuse_friction_faces,
    with_friction,
)
from jampin.plan.plan_point import PlanPoint
from jampin.verdict import Verdict

MAX_UNCERTAIN = 12  # 2**12 vertices
SIGN_MARGIN = 1e-10  # relative margin for a strict sign of a vertex value


@dataclass(frozen=True)
class IntervalVerdict:
    """A verdict for every friction coefficient in per-contact intervals.

    Attributes:
        verdict: ``impossible`` (proven for every μ in the box), ``possible``
            (proven for at least one μ in the box: ``example_mu``), ``not-stable``
            (some μ in the box is not first-order stable: ``example_mu``, or Φ_I
            is singular somewhere in the box), ``undetermined`` (nothing proven).
        mu_lo, mu_hi: the box, per contact point, shape (k,).
        proof: how the verdict was established, one sentence.
        everywhere: for ``possible``, True if one witness works on the whole box.
        stable_on_box: first-order stability proven on the whole box.
        certificate: for ``impossible``, λ over the rows of ``X E_J M`` valid at every μ.
        witness: for ``possible`` everywhere, c valid at every μ.
        example_mu: a μ in the box where the verdict (possible / not-stable) holds.
        vertex_verdicts: the analyzer's verdict at each vertex (vertex order of ``vertices``).
        vertices: the vertices examined, shape (V, k).
        samples: number of interior points analysed (sampling only adds
            ``possible`` / ``not-stable`` evidence, never ``impossible``).
    """

    verdict: Verdict
    mu_lo: np.ndarray
    mu_hi: np.ndarray
    proof: str
    everywhere: bool = False
    stable_on_box: bool = False
    certificate: np.ndarray | None = None
    witness: np.ndarray | None = None
    example_mu: np.ndarray | None = None
    vertex_verdicts: tuple[Verdict, ...] = ()
    vertices: np.ndarray | None = field(default=None, repr=False)
    samples: int = 0


def verdict_over_intervals(
    analyzer: JamAnalyzer,
    point: PlanPoint,
    mu_lo: float | Sequence[float] | Mapping[str, float],
    mu_hi: float | Sequence[float] | Mapping[str, float],
    samples: int = 64,
    seed: int = 0,
) -> IntervalVerdict:
    """The verdict at ``point`` valid for every μ with ``mu_lo ≤ μ ≤ mu_hi`` per contact.

    Args:
        analyzer: the analyzer (its own μ is not used).
        point: configuration, plan and efforts (``scene.plan(s)``).
        mu_lo, mu_hi: interval ends per contact point (scalar, sequence in
            ``analyzer.contact_names`` order, or mapping by name).
        samples: interior points analysed when the vertices prove nothing.
        seed: seed of the interior sampling.

    Returns:
        An :class:`IntervalVerdict`; ``impossible`` only with a proof that covers the box.

    Raises:
        InputError: a contact is a face (:func:`jampin.plan.friction.refuse_friction_faces`:
            a face's columns share one μ, so the box's vertices do not bound its inside).
    """
    refuse_friction_faces(analyzer)
    lo, hi = friction_vector(analyzer, mu_lo), friction_vector(analyzer, mu_hi)
    if np.any(lo > hi):
        bad = [n for n, a, b in zip(analyzer.contact_names, lo, hi) if a > b]
        raise InputError("mu_lo", f"lower ends exceed upper ends at {bad}")
    free = np.flatnonzero(hi > lo)
    if len(free) > MAX_UNCERTAIN:
        raise InputError(
            "mu_lo", f"at most {MAX_UNCERTAIN} uncertain coefficients ({len(free)} given)"
        )
    vertices = np.repeat(lo[None], 2 ** len(free), axis=0)
    for row, corner in enumerate(itertools.product((0, 1), repeat=len(free))):
        vertices[row, free] = np.where(np.array(corner, dtype=bool), hi[free], lo[free])
    results = [analyze_point(with_friction(analyzer, mu), point) for mu in vertices]
    verdicts = tuple(r.verdict for r in results)
    common = dict(mu_lo=lo, mu_hi=hi, vertex_verdicts=verdicts, vertices=vertices)
    kinematic = next(
        (r for r in results if r.failure is not None and r.failure.condition == 1), None
    )
    if kinematic is not None:
        return IntervalVerdict(
            Verdict.NOT_STABLE,
            proof="A_I is singular; kinematics do not depend on mu, so for every mu",
            example_mu=lo,
            **common,
        )
    reference = next((r for r in results if r.jamming_matrix is not None), results[0])
    dependence = friction_dependence(analyzer, point, reference)
    values = dependence.evaluate(vertices)
    det = values["det"]
    if not (
        np.all(det > SIGN_MARGIN * values["hadamard"])
        or np.all(det < -SIGN_MARGIN * values["hadamard"])
    ):
        return IntervalVerdict(
            Verdict.NOT_STABLE,
            proof="det Phi_I changes sign (or vanishes) between vertices, so Phi_I is singular "
            "at some mu in the box",
            example_mu=vertices[int(np.argmin(np.abs(det) / values["hadamard"]))],
            **common,
        )
    unstable = [i for i, r in enumerate(results) if r.verdict is Verdict.NOT_STABLE]
    if unstable:
        return IntervalVerdict(
            Verdict.NOT_STABLE,
            proof="the analyzer finds a vertex of the box not first-order stable",
            example_mu=vertices[unstable[0]],
            **common,
        )
    stable = _stable_on_box(dependence, values, vertices, analyzer.tolerances.cone)
    certificate = _box_certificate(values, dependence.n_y, analyzer.tolerances.certificate_residual)
    if stable and certificate is not None:
        return IntervalVerdict(
            Verdict.IMPOSSIBLE,
            proof="one Motzkin certificate holds at every vertex and det Phi_I keeps its sign; "
            "both are multi-affine in mu, so it holds on the whole box",
            stable_on_box=True,
            certificate=certificate,
            **common,
        )
    witness = _box_witness(values, dependence.n_y, analyzer.tolerances.witness_margin)
    possible = [i for i, r in enumerate(results) if r.verdict is Verdict.POSSIBLE and r.verify()]
    if possible:
        return IntervalVerdict(
            Verdict.POSSIBLE,
            proof="verified witness at a vertex"
            + (
                "; one witness holds at every vertex, hence on the whole box"
                if witness is not None
                else ""
            ),
            everywhere=witness is not None and stable,
            stable_on_box=stable,
            witness=witness,
            example_mu=vertices[possible[0]],
            **common,
        )
    rng = np.random.default_rng(seed)
    interior = lo + (hi - lo) * rng.random((samples, len(lo)))
    for count, mu in enumerate(interior, start=1):
        result = analyze_point(with_friction(analyzer, mu), point)
        if result.verdict in (Verdict.POSSIBLE, Verdict.NOT_STABLE) and (
            result.verdict is Verdict.NOT_STABLE or result.verify()
        ):
            return IntervalVerdict(
                result.verdict,
                proof=f"found at a sampled interior mu ({count} samples)",
                stable_on_box=stable,
                example_mu=mu,
                samples=count,
                **common,
            )
    reason = (
        "first-order stability could not be proven on the box"
        if not stable
        else ("no single certificate covers every vertex")
    )
    return IntervalVerdict(
        Verdict.UNDETERMINED,
        proof=f"{reason}; no sampled mu ({samples}) gave possible or not-stable "
        "(sampling never proves impossible)",
        stable_on_box=stable,
        samples=samples,
        **common,
    )


def _stable_on_box(
    dependence: FrictionDependence, values, vertices: np.ndarray, cone: float
) -> bool:
    """Conditions 2–3 at every vertex in multi-affine form (sufficient for the whole box)."""
    sign = np.sign(values["det"][0])
    scaled = values["intensities"] * values["det"][:, None] * sign  # c·|Δ|, multi-affine
    margin = cone * np.max(np.abs(scaled), axis=1)
    column = 0
    for k, rolling in enumerate(dependence.rolling):
        if rolling is None:
            if np.any(scaled[:, column] <= margin):
                return False
            column += 1
            continue
        normal, tangents = scaled[:, rolling[0]], scaled[:, list(rolling[1:])]
        for signs in itertools.product((-1.0, 1.0), repeat=tangents.shape[1]):
            if np.any(vertices[:, k] * normal + tangents @ np.array(signs) <= margin):
                return False
        column += len(rolling)
    return True


def _box_certificate(values, n_y: int, residual: float) -> np.ndarray | None:
    """λ ≥ 0, Σλ = 1 with λᵀ N_y(v) = 0 and λᵀ N_z(v) ≤ 0 at every vertex v, or None.

    Works on ``N(v) |Δ(v)| / max|Δ|`` so that ``λᵀ N Δ`` (multi-affine) is what is
    bounded. Side by side, the vertex matrices are one Motzkin system (free
    columns ``N_y(v)`` of every vertex, then the ``N_z(v)``), so its candidates
    are those of the core: single rows, then NNLS (exact to rounding), then the
    margin LP's duals (:mod:`jampin.solvers`) polished on their support. Each is
    re-checked: inside the box ``λᵀ N(μ) = λᵀ N Δ / Δ(μ)`` exceeds the vertex residual
    by at most ``max|Δ| / min|Δ|`` (both extremes are at vertices), so the vertex
    residual times that spread must stay within the tolerance times the largest row scale.
    """
    matrix = values["matrix"]  # (V, J, C)
    magnitude = np.abs(values["det"])
    weight = magnitude / np.max(magnitude)
    scaled = matrix * weight[:, None, None]
    scale = float(np.max(values["scale"])) / (np.max(magnitude) / np.min(magnitude))
    n_rows = matrix.shape[1]
    for j in range(n_rows):
        candidate = np.zeros(n_rows)
        candidate[j] = 1.0
        if _certificate_residual(scaled, n_y, candidate) <= residual * scale:
            return candidate
    if n_rows == 1:
        return None
    side_by_side = np.hstack([np.hstack(list(scaled[:, :, :n_y])), np.hstack(list(scaled[:, :, n_y:]))])
    free = scaled.shape[0] * n_y
    for candidate in _certificate_candidates(side_by_side, free):
        if np.all(np.isfinite(candidate)) and _certificate_residual(scaled, n_y, candidate) <= residual * scale:
            return candidate
    return None


def _certificate_candidates(side_by_side: np.ndarray, free: int):
    """Motzkin certificates of one (J, n) system, cheapest first (each to be re-checked)."""
    yield nonnegative_certificate(side_by_side, free)
    solution = solvers.solve(margin_problem(side_by_side, free))
    if solution.found:
        duals = np.maximum(np.nan_to_num(solution.ub_duals), 0.0)
        if duals.sum() > 0:
            duals = duals / duals.sum()
            yield refine_certificate(side_by_side, free, duals)
            yield duals


def _certificate_residual(scaled: np.ndarray, n_y: int, weights: np.ndarray) -> float:
    """The largest residual of one certificate over the vertex matrices ``scaled`` (V, J, n_c)."""
    return max(certificate_residual(matrix, n_y, weights) for matrix in scaled)


def _box_witness(values, n_y: int, margin: float) -> np.ndarray | None:
    """c (|c| ≤ 1, c_z ≥ 0) with N(v) c |Δ(v)| > 0 at every vertex, or None.

    The margin LP (:func:`jampin.decision.certificate.margin_problem`) of every vertex's
    rows stacked, each row scaled by its cancellation scale and ``|Δ(v)|``; the
    witness is re-checked by numpy.
    """
    matrix = values["matrix"]
    weight = np.abs(values["det"]) / np.max(np.abs(values["det"]))
    norms = np.maximum(values["scale"], 1e-300)
    rows = (matrix / norms[:, :, None] * weight[:, None, None]).reshape(-1, matrix.shape[2])
    k = matrix.shape[2]
    solution = solvers.solve(margin_problem(rows, n_y))
    if not solution.found:
        return None
    witness = np.clip(solution.x[:k], -1.0, 1.0)
    witness[n_y:] = np.maximum(witness[n_y:], 0.0)
    if float(np.min(rows @ witness)) >= margin * float(np.min(weight)):
        return witness
    return None
