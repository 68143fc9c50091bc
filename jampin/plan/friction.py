"""Uncertain friction: critical friction scale and verdicts over friction intervals.

The paper's §5 names uncertain friction coefficients as the open extension.
The structure that makes it tractable: at a fixed configuration and plan,
kinematics (A, the velocities, the sliding directions) do not depend on μ, and
every column of Φ_I and Φʸᶻ is affine in the μ of its own contact
(``Dᵀn ∓ μ Dᵀs``). Hence, with ``Δ(μ) = det Φ_I(μ)``:

* ``Δ`` is **multi-affine** in μ (affine in each μ_k separately);
* every intensity times Δ (Cramer's rule) is multi-affine;
* every jamming-matrix element times Δ is multi-affine: it is the determinant
  of Φ_I bordered by one row of group II and one conversion column, and the
  conversion column of contact k combines with Φ's column k into
  ``2 μ_k det(…Dᵀn_k…, Dᵀs_k)``, so it vanishes at μ_k = 0;
* for a fixed λ (or c) the combination ``λᵀ (X E_J M) Δ`` (or ``(X E_J M) c Δ``)
  is multi-affine too.

A multi-affine function on a box takes its minimum and maximum at vertices. So
checking the 2ⁿ vertices of the box of the n uncertain coefficients proves a
sign over the **whole** box: :mod:`jampin.plan.friction_box` builds verdicts over
friction intervals on this.

Along the friction scale k (all μ multiplied by k), the same quantities are
polynomials in k of degree at most n + 1, so the verdict of the row test and
first-order stability can change only at their real roots;
:func:`critical_friction` seeds the boundary search with those roots.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.analysis.result import JamResult
from jampin.analysis.stack import ConfigurationStack
from jampin.analysis.stacked_analysis import configuration_view, solve_statics
from jampin.analysis.statics import stacked_wrenches
from jampin.contacts.contact import BoundContacts, Mode
from jampin.contacts.layout import ContactLayout, rows_per_contact
from jampin.exceptions import InputError, UnknownNameError
from jampin.plan.boundaries import Boundary, BoundarySearch, find_boundaries
from jampin.plan.plan_point import PlanPoint
from jampin.tolerances import BISECTION, beside, bisection_tol
from jampin.verdict import Verdict

#: A polynomial root whose imaginary part is below this fraction of the interval is real.
REAL_ROOT = 1e-9

# --------------------------------------------------------------------------- analyzers


@dataclass(frozen=True)
class _Rebound:
    """A contact source that returns already-bound contacts with new friction."""

    bound: BoundContacts
    mu: np.ndarray
    model: pin.Model = field(repr=False)

    def bind(self, model: pin.Model) -> BoundContacts:
        if model is not self.model:
            raise InputError(
                "model", "friction-replaced contacts can only be bound to their own model"
            )
        return replace(self.bound, mu=self.mu)


def with_friction(
    analyzer: JamAnalyzer, mu: float | Sequence[float] | Mapping[str, float]
) -> JamAnalyzer:
    """A new analyzer identical to ``analyzer`` except for the friction coefficients.

    Args:
        analyzer: the analyzer to copy (its model, roles, plane and tolerances are kept).
        mu: one coefficient for every contact point, one per contact point in
            ``analyzer.contact_names`` order, or a mapping from contact point
            names to coefficients (unnamed points keep theirs).

    Raises:
        InputError, UnknownNameError: wrong length, negative or unknown names.
    """
    values = friction_vector(analyzer, mu)
    sources, start = [], 0
    for bound in analyzer.bound_contacts:
        sources.append(_Rebound(bound, values[start : start + len(bound)], analyzer.model))
        start += len(bound)
    return JamAnalyzer(
        analyzer.model,
        sources,
        roles=dict(analyzer.partition.joint_roles),
        plane=analyzer.plane,
        tolerances=analyzer.tolerances,
    )


def friction_vector(
    analyzer: JamAnalyzer, mu: float | Sequence[float] | Mapping[str, float]
) -> np.ndarray:
    """Friction coefficients per contact point, shape (k,), from a scalar, sequence or mapping."""
    names = analyzer.contact_names
    if isinstance(mu, Mapping):
        values = np.array(analyzer.mu, dtype=float)
        for name, value in mu.items():
            if name not in names:
                raise UnknownNameError("contact", name, names, "mu")
            values[names.index(name)] = float(value)
    else:
        values = np.asarray(mu, dtype=float)
        if values.ndim == 0:
            values = np.full(len(names), float(values))
        if values.shape != (len(names),):
            raise InputError(
                "mu",
                f"expected one coefficient or {len(names)} (for {', '.join(names)}), "
                f"got {values.shape}",
            )
    bad = [n for n, v in zip(names, values) if not (math.isfinite(v) and v >= 0.0)]
    if bad:
        raise InputError("mu", f"friction coefficients must be finite and >= 0; bad at {bad}")
    return values


def analyze_point(analyzer: JamAnalyzer, point: PlanPoint) -> JamResult:
    """``analyzer.analyze`` on a :class:`PlanPoint`."""
    return analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)


# --------------------------------------------------------------------------- μ-dependence


@dataclass(frozen=True)
class FrictionDependence:
    """The statics of one configuration as a function of μ (module docstring).

    Kinematics, row directions and sliding directions do not depend on μ; they
    are the analyzer's pipeline arrays at the configuration
    (:func:`jampin.analysis.stacked_analysis.configuration_view`), and :meth:`evaluate`
    runs the pipeline's own statics (:func:`jampin.analysis.statics.stacked_wrenches`,
    :func:`jampin.analysis.stacked_analysis.solve_statics`) at each μ.

    Attributes:
        view: the pipeline's arrays at the configuration (a stack of one, with ``slip``).
        layout: the analyzer's contact layout.
        one, jammed: velocity indices of group I and of the jammed coordinates.
        signs: X, the sign of each jammed coordinate's planned velocity.
        rhs: ``g_I − τ_I``, shape (n_I,).
        rolling: per contact point, None for sliding or the intensity indices of
            ``(n, t…)`` for rolling.
        n_y: number of free conversion columns (3D only).
        planar: planar analysis.
        threshold: the singular-condition tolerance of Φ_I.
    """

    view: ConfigurationStack = field(repr=False)
    layout: ContactLayout = field(repr=False)
    one: np.ndarray
    jammed: np.ndarray
    signs: np.ndarray
    rhs: np.ndarray
    rolling: tuple
    n_y: int
    planar: bool
    threshold: float

    def evaluate(self, mu: np.ndarray) -> dict[str, np.ndarray]:
        """Δ, intensities×Δ, ``X E_J M`` and ``X E_J M``×Δ at each row of ``mu``, shape (V, k).

        Returns a dict with ``det`` (V,), ``hadamard`` (V,), ``intensities`` (V, m),
        ``matrix`` (V, n_J, n_c) and ``scale`` (V, n_J) (the cancellation size of
        each row, as the analysis measures it).
        """
        mu = np.atleast_2d(mu)
        count, view, layout = len(mu), self.view, self.layout
        stacked = {name: np.broadcast_to(a, (count, *a.shape[1:])) for name, a in (
            ("jacobians", view.jacobians), ("directions", view.directions),
            ("normals", view.normals), ("slip", view.slip), ("reach", view.reach),
        )}
        wrenches = stacked_wrenches(
            stacked["jacobians"], stacked["directions"], stacked["normals"], stacked["slip"], layout,
            difference=True, mu=mu[:, layout.sliding],
        )
        m = layout.rows
        solved, _, _, matrix, scale = solve_statics(
            wrenches, np.broadcast_to(self.rhs, (count, len(self.rhs))), stacked["reach"], self.one,
            self.jammed, np.broadcast_to(self.signs, (count, len(self.signs))), m, self.threshold,
        )
        phi_one = wrenches[:, self.one, :m]
        det = np.linalg.det(phi_one)
        hadamard = np.prod(np.linalg.norm(phi_one, axis=1), axis=1)
        return dict(det=det, hadamard=hadamard, intensities=solved[..., 0], matrix=matrix, scale=scale)


def refuse_friction_faces(analyzer: JamAnalyzer) -> None:
    """Refuse face contacts in the friction analysis, saying why the module's argument fails for them."""
    faces = [patch.name for _, _, patch in analyzer.layout.patches]
    if faces:
        raise InputError("contacts", (
            f"the friction analysis (critical_friction, verdict_over_intervals) does not support face "
            f"contacts {faces}: a face's d + 1 Phi columns share one mu, so det Phi_I is of degree d + 1 "
            "in it, not affine (the vertices of a friction box then prove nothing about its inside), and "
            "a rolling face's condition 3 is a cone program, not a polynomial sign (the roots along the "
            "friction scale do not bound it); analyse the scene with a JamAnalyzer at each mu of interest"
        ))


def friction_dependence(
    analyzer: JamAnalyzer, point: PlanPoint, nominal: JamResult
) -> FrictionDependence:
    """The μ-dependence of the statics at ``point`` (needs condition 1 to hold in ``nominal``).

    The kinematics are the analyzer's pipeline arrays at ``point.q``; the sliding
    directions those of ``nominal``.
    """
    refuse_friction_faces(analyzer)
    view = configuration_view(analyzer.setup, point.q, nominal.sliding_directions)
    rolling, start = [], 0
    for mode in analyzer.modes:
        count = rows_per_contact(mode, analyzer.planar)
        rolling.append(None if mode is Mode.SLIDING else tuple(range(start, start + count)))
        start += count
    one = analyzer.partition.group_one
    labels = analyzer.partition.coordinate_labels
    rows = np.array([labels.index(r) for r in nominal.jammed_joints], dtype=int)  # E_J as the analysis chose it
    return FrictionDependence(
        view=view,
        layout=analyzer.layout,
        one=one,
        jammed=rows,
        signs=np.sign(nominal.velocity[rows]),
        rhs=view.gravity[0, one] - analyzer.efforts(point.tau),  # as analyze() reads it
        rolling=tuple(rolling),
        n_y=0 if analyzer.planar else len(analyzer.layout.sliding),
        planar=analyzer.planar,
        threshold=analyzer.tolerances.singular_condition,
    )


# --------------------------------------------------------------------------- friction scale


@dataclass(frozen=True)
class CriticalFriction:
    """Where the verdict changes as every μ is multiplied by a scale k.

    Attributes:
        nominal: the verdict at k = 1 (the analyzer's own μ).
        below: the largest boundary with k < 1 (None if none in range).
        above: the smallest boundary with k > 1 (None if none in range).
        search: the full boundary search along k (:class:`BoundarySearch`).
        roots: real roots in range of the polynomials in k that govern the
            row test and first-order stability (module docstring); every change
            of those is at one of them.
    """

    nominal: Verdict
    below: Boundary | None
    above: Boundary | None
    search: BoundarySearch = field(repr=False)
    roots: tuple[float, ...] = ()

    @property
    def boundaries(self) -> tuple[Boundary, ...]:
        return self.search.boundaries


def critical_friction(
    analyzer: JamAnalyzer,
    point: PlanPoint,
    k_range: tuple[float, float] = (0.01, 4.0),
    tol: float = BISECTION,
    samples: int = 41,
) -> CriticalFriction:
    """Friction scales k at which the verdict at ``point`` changes (all μ times k).

    The search is :func:`jampin.find_boundaries` along k on
    ``with_friction(analyzer, k · analyzer.mu)``, seeded with the real roots of
    ``det Φ_I(k)``, of every intensity × det and of every jamming-matrix element × det
    (polynomials in k of degree ≤ number of contact points + 1, interpolated
    exactly from that many + 2 evaluations). So every change of the row test and
    of first-order stability lies at a seeded root and is bracketed to ``tol``;
    a change of a multi-row LP verdict elsewhere is found under the sampling
    guarantees of :mod:`jampin.plan.boundaries`. ``k_range`` starts above 0 because
    at k = 0 the jamming matrix is zero and its sign is rounding noise. ``tol`` is
    finite, positive and not a bool (an :class:`InputError` naming it, before any
    analysis); below the float resolution at k it is met by that resolution (the
    seeds are then the floats next to each root). Face contacts are refused
    (:func:`refuse_friction_faces`): a rolling face's cone test is not a polynomial
    sign in k, and the root layout here is written per point contact.
    """
    tol = bisection_tol(tol)
    refuse_friction_faces(analyzer)
    k_lo, k_hi = float(k_range[0]), float(k_range[1])
    if not 0.0 < k_lo < k_hi:
        raise InputError("k_range", f"need 0 < lo < hi, got {k_range!r}")
    nominal_mu = np.array(analyzer.mu, dtype=float)

    def analyze(k: float) -> JamResult:
        return analyze_point(with_friction(analyzer, k * nominal_mu), point)

    nominal = analyze(1.0)
    roots = _scale_roots(analyzer, point, nominal, nominal_mu, k_lo, k_hi)
    seeds = [float(x) for side in beside(np.array(roots, dtype=float), tol) for x in side]
    search = find_boundaries(analyze, k_lo, k_hi, tol=tol, samples=samples, points=seeds)
    below = max((b for b in search if b.hi <= 1.0), key=lambda b: b.s, default=None)
    above = min((b for b in search if b.lo >= 1.0), key=lambda b: b.s, default=None)
    return CriticalFriction(nominal.verdict, below, above, search, tuple(roots))


def _scale_roots(
    analyzer: JamAnalyzer,
    point: PlanPoint,
    nominal: JamResult,
    mu: np.ndarray,
    lo: float,
    hi: float,
) -> list[float]:
    if nominal.failure is not None and nominal.failure.condition == 1:
        return []
    dependence = friction_dependence(analyzer, point, nominal)
    degree = len(mu) + 1
    nodes = 0.5 * (lo + hi) + 0.5 * (hi - lo) * np.cos(
        np.pi * (np.arange(degree + 2) + 0.5) / (degree + 2)
    )
    values = dependence.evaluate(nodes[:, None] * mu[None])
    det = values["det"]
    signals = [det]
    signals += list((values["intensities"] * det[:, None]).T)
    signals += list((values["matrix"].reshape(len(nodes), -1) * det[:, None]).T)
    for k, rolling in enumerate(dependence.rolling):
        if rolling is not None:
            normal = values["intensities"][:, rolling[0]] * det * nodes * mu[k]
            for tangent in rolling[1:]:
                t = values["intensities"][:, tangent] * det
                signals += [normal + t, normal - t]
    roots: list[float] = []
    for signal in signals:
        if np.max(np.abs(signal)) == 0.0:
            continue
        series = np.polynomial.Chebyshev.fit(nodes, signal, degree, domain=[lo, hi])
        for root in series.roots():
            if abs(root.imag) <= REAL_ROOT * (hi - lo) and lo < root.real < hi:
                roots.append(float(root.real))
    return sorted(set(roots))
