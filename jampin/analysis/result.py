"""The result of one analysis: a verdict that carries its proof."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from jampin.analysis.jammed import REASON_TEXT
from jampin.analysis.jamming_matrix import JammingMatrix
from jampin.analysis.stability import StabilityFailure
from jampin.decision.certificate import certificate_residual, witness_margin
from jampin.decision.exact import ExactProof, verify_exact
from jampin.exceptions import UnknownNameError
from jampin.tolerances import Tolerances
from jampin.verdict import Verdict


@dataclass(frozen=True)
class Conditioning:
    """How well-posed the configuration was.

    Attributes:
        kinematics: equilibrated condition number of ``A_I`` (inf if not square).
        statics: equilibrated condition number of ``Φ_I`` (inf if not computed).
    """

    kinematics: float
    statics: float = np.inf


@dataclass(frozen=True)
class JamResult:
    """Everything one analysis found at one configuration (docs/theory.md §3–5).

    Attributes:
        verdict: ``impossible``, ``possible``, ``undetermined`` or ``not-stable``.
        failure: for ``not-stable``, which condition failed and where; else None.
        contact_names: contact point names, in order.
        velocity: full generalized velocity v from the plan, shape (nv,)
            (NaN if condition 1 failed).
        sliding_directions: unit direction of B's slip relative to A per
            contact, world axes, shape (k, 3); zero rows for rolling contacts.
        intensities: applicable intensities c_A [N] in contact order, labelled by
            ``intensity_labels`` (3 per rolling contact, 2 in a planar analysis,
            1 per sliding contact); None if condition 1 or 2 failed.
        intensity_labels: ``"<contact>:n"``, ``":t1"``, ``":t2"`` (planar ``":t"``).
        position_efforts: efforts the position-controlled coordinates must supply,
            τ_II [N or N·m], shape (n_II,); None if condition 1 or 2 failed.
        jamming_matrix: ``X E_J M`` with labels; None if condition 1 or 2 failed.
        margin: the jam margin t* (> 0 when possible, 0 when impossible, NaN otherwise).
        witness: for ``possible``, ``c = [c_y; c_z]`` with ``c_z ≥ 0`` and
            ``X E_J M c > 0``; else None.
        certificate: for ``impossible``, ``λ ≥ 0`` with ``Σλ = 1``,
            ``(X E_J M)_yᵀ λ = 0`` and ``(X E_J M)_zᵀ λ ≤ 0``, up to ``proof_value``; else None.
        proof_value: the witness's normalized margin, or the certificate's residual δ.
        method: how the verdict was reached: ``"rows"``, ``"vertices"`` (a certificate at a
            vertex of the Motzkin system, no LP), ``"lp"`` or ``"stability"``.
        solver_status: Clarabel's status if the LP ran.
        conditioning: condition numbers of ``A_I`` and ``Φ_I``.
        tolerances: the tolerances used.
        seconds: wall-clock time of the analysis [s].
        exact: the exact rational check of the proof (:class:`jampin.decision.exact.ExactProof`)
            when ``tolerances.require_exact`` was set; else None.
        undeclared_touching: collision object pairs ``"A/B"`` that touch at this
            configuration but are no declared contact (their forces are not analysed).
        centres_of_pressure: world centre of pressure [m], shape (3,), of each face
            contact by name (see :meth:`centre_of_pressure`).
        jammed_joints: labels of the position-controlled coordinates taken as
            jammed (E_J, the rows of ``jamming_matrix``).
        left_out: the position-controlled coordinates not in E_J, by label, with the
            reason: ``"still"`` (slower than ``Tolerances.moving``), ``"free"`` (no
            conversion force changes its effort), ``"unnamed"`` (not in the given
            list) or ``"alone"`` (policy ``"each"``: another joint jams on its own);
            see :data:`jampin.analysis.jammed.REASON_TEXT` and docs/theory.md §4.
    """

    verdict: Verdict
    failure: StabilityFailure | None
    contact_names: tuple[str, ...]
    velocity: np.ndarray
    sliding_directions: np.ndarray | None
    intensities: np.ndarray | None
    intensity_labels: tuple[str, ...]
    position_efforts: np.ndarray | None
    jamming_matrix: JammingMatrix | None
    margin: float
    witness: np.ndarray | None
    certificate: np.ndarray | None
    proof_value: float
    method: str
    solver_status: str | None
    conditioning: Conditioning
    tolerances: Tolerances = field(default_factory=Tolerances)
    seconds: float = 0.0
    exact: ExactProof | None = None
    undeclared_touching: tuple[str, ...] = ()
    centres_of_pressure: Mapping[str, np.ndarray] = field(default_factory=dict)
    jammed_joints: tuple[str, ...] = ()
    left_out: Mapping[str, str] = field(default_factory=dict)

    def centre_of_pressure(self, name: str) -> np.ndarray:
        """Centre of pressure of face contact ``name`` in world coordinates [m], shape (3,).

        NaN if the intensities are not known (condition 1 or 2 failed).

        Raises:
            UnknownNameError: ``name`` is not a face contact of the analysis.
        """
        if name not in self.centres_of_pressure:
            raise UnknownNameError("face contact", name, list(self.centres_of_pressure), "centre_of_pressure")
        return self.centres_of_pressure[name]

    def verify(self, exact: bool = False) -> bool:
        """Re-check the proof with numpy: True iff the verdict's proof holds.

        ``possible``: the witness makes every normalized row of ``X E_J M`` at
        least ``witness_margin`` positive. ``impossible``: the certificate's
        residual is at most ``certificate_residual``. Other verdicts carry no
        proof, and no proof holds on non-finite data (:meth:`finite`).
        With ``exact=True`` the proof is checked in rational arithmetic instead
        (:func:`jampin.decision.exact.verify_exact`).
        """
        if self.jamming_matrix is None or not self.finite():
            return False
        if exact:
            return verify_exact(self).holds
        normalized, n_y = self.jamming_matrix.normalized, self.jamming_matrix.n_y
        if self.verdict is Verdict.POSSIBLE and self.witness is not None:
            return witness_margin(normalized, n_y, self.witness) >= self.tolerances.witness_margin
        if self.verdict is Verdict.IMPOSSIBLE and self.certificate is not None:
            weights = self.certificate * self.jamming_matrix.row_scale
            weights = weights / weights.sum()
            residual = certificate_residual(normalized, n_y, weights)
            return residual <= self.tolerances.certificate_residual
        return False

    def finite(self) -> bool:
        """True iff every number the verdict rests on (v, c, τ_II, X E_J M, its proof) is finite."""
        matrix = self.jamming_matrix
        arrays = [self.velocity, self.intensities, self.position_efforts, self.witness, self.certificate]
        if matrix is not None:
            arrays += [matrix.values, matrix.row_scale]
        return all(a is None or bool(np.isfinite(a).all()) for a in arrays)

    def explain(self) -> str:
        """A few readable lines: the verdict, why, and what to look at."""
        lines = [f"verdict: {self.verdict.value}"]
        if self.failure is not None:
            lines.append(
                f"first-order stability condition {self.failure.condition} fails at "
                f"{', '.join(self.failure.where)}: {self.failure.detail}"
            )
        if self.verdict is Verdict.IMPOSSIBLE:
            lines.append(
                "jamming is impossible: the certificate lambda >= 0, sum 1, combines the rows of "
                f"X E_J M into a row with no positive entry (residual {self.proof_value:.2g}, "
                f"method {self.method})"
            )
        elif self.verdict is Verdict.POSSIBLE:
            lines.append(
                f"jamming is possible: the witness c gives every jammed joint an effort change "
                f"of the sign of its position error (margin {self.margin:.4g}, method {self.method})"
            )
        elif self.verdict is Verdict.UNDETERMINED:
            lines.append(
                "neither a witness nor a certificate could be verified "
                f"(solver status {self.solver_status}); treat jamming as possible"
            )
        if self.jammed_joints or self.left_out:
            lines.append(f"jammed joints (E_J): {', '.join(self.jammed_joints) or 'none'}")
        for label, reason in self.left_out.items():
            lines.append(f"left out of E_J: {label}, {REASON_TEXT[reason]}")
        if self.undeclared_touching:
            lines.append(
                "touching but not declared contacts (not analysed): "
                + ", ".join(self.undeclared_touching)
            )
        if self.exact is not None:
            lines.append(f"exact check: {'holds' if self.exact.holds else 'FAILS'} ({self.exact.detail})")
        if self.intensities is not None:
            pairs = ", ".join(f"{l}={v:.4g}" for l, v in zip(self.intensity_labels, self.intensities))
            lines.append(f"contact intensities [N]: {pairs}")
        for name, centre in self.centres_of_pressure.items():
            lines.append(f"centre of pressure of {name} [m, world]: {np.round(centre, 6).tolist()}")
        if self.jamming_matrix is not None:
            lines.append("jamming matrix X E_J M:")
            lines.append(str(self.jamming_matrix))
        lines.append(
            f"conditioning: A_I {self.conditioning.kinematics:.3g}, Phi_I {self.conditioning.statics:.3g}"
        )
        if self.tolerances.changed():
            lines.append(f"non-default tolerances: {self.tolerances.describe()}")
        return "\n".join(lines)


class _Later:
    """A value to make on first read (see :class:`DeferredResult`)."""

    __slots__ = ("make",)

    def __init__(self, make) -> None:
        self.make = make


class _Deferred:
    """A field of a :class:`DeferredResult`: made on first read, then kept."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, result: JamResult | None, owner: type | None = None):
        if result is None:
            return self
        value = result.__dict__[self.name]
        if type(value) is _Later:
            value = value.make()
            result.__dict__[self.name] = value
        return value

    def __set__(self, result: JamResult, value: object) -> None:
        result.__dict__[self.name] = value


class DeferredResult(JamResult):
    """A :class:`JamResult` whose failure and jamming matrix (labels, sentences) are made
    when first read; everything else, and every value read, is the same."""

    failure = _Deferred()
    jamming_matrix = _Deferred()

    @classmethod
    def of(cls, values: Mapping[str, object], **later) -> DeferredResult:
        """The result with these field ``values``; ``later``: fields to make on first read, by callables."""
        result = object.__new__(cls)
        result.__dict__.update(values)
        result.__dict__.update({name: _Later(make) for name, make in later.items()})
        return result

    def __getstate__(self) -> dict:
        self.failure, self.jamming_matrix  # noqa: B018  (made before pickling)
        return dict(self.__dict__)
