"""Results of a batched analysis: one array per result field, along the batch.

:meth:`jampin.JamAnalyzer.analyze_batch` fills a :class:`BatchResult`;
``batch.result(i)`` builds the :class:`jampin.JamResult` of configuration i,
the same one :meth:`jampin.JamAnalyzer.analyze` returns (which is a batch of
one). Sweeps read the arrays directly and never build per-configuration objects.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from .certificate import METHODS, VERDICT_CODES, BatchDecision
from .exact import ExactProof, check_certificate, check_witness
from .jamming_matrix import JammingMatrix
from .result import Conditioning, JamResult
from .failures import cone_failure
from .stability import StabilityFailure
from .verdict import Verdict

if TYPE_CHECKING:  # pragma: no cover
    from .analyzer import JamAnalyzer

NOT_STABLE = VERDICT_CODES.index(Verdict.NOT_STABLE)
STABILITY = METHODS.index("stability")


class BatchResult:
    """The analysis of B configurations, as arrays (NaN where a field does not apply).

    Attributes:
        verdict: verdict codes, index into ``tuple(Verdict)``, shape (B,).
        failed: first-order stability condition that failed (1–3), 0 if none, (B,).
        velocity: generalized velocity v, (B, nv) (NaN where condition 1 failed).
        slip: sliding directions s, (B, k, 3) (NaN where condition 1 failed).
        intensities: contact intensities c_A [N], (B, m) (NaN where condition 1 or 2 failed).
        efforts: position-controlled efforts τ_II [N or N·m], (B, n_II).
        values: ``X E_J M`` over all group-II rows, (B, n_II, n_c); rows outside
            E_J (``jammed`` False) are zero.
        jammed: E_J per configuration, (B, n_II) bool.
        row_scale: the jamming matrix's row normalization, (B, n_II).
        margin, proof_value: (B,). witness: (B, n_c). certificate: λ over the
            group-II rows (0 outside E_J), (B, n_II). method: index into
            ``("rows", "lp", "stability", "vertices")``, (B,). solver_status: length B.
        conditioning: condition numbers of A_I and Φ_I, (B, 2) (inf if not computed).
        centres: centre of pressure of each face contact [m], world, (B, faces, 3)
            (NaN where condition 2 failed).
        seconds: wall-clock time of the whole batch [s].
    """

    def __init__(self, analyzer: JamAnalyzer, count: int, jammed: np.ndarray) -> None:
        layout = analyzer.layout
        fields, width = _field_layout(analyzer)
        self.analyzer = analyzer
        self.n_y = 0 if analyzer.planar else len(layout.sliding)
        buffer = np.full((count, width), np.nan)  # one allocation, NaN = not computed
        for name, start, stop, shape in fields:  # views of the buffer, shaped (count, *shape)
            if not shape:
                view = buffer[:, start]
            elif len(shape) == 1:
                view = buffer[:, start:stop]
            else:
                view = buffer[:, start:stop].reshape((count, *shape))
            setattr(self, name, view)
        codes = np.empty((3, count), dtype=int)
        codes[0], codes[1], codes[2] = NOT_STABLE, 0, STABILITY
        self.verdict, self.failed, self.method = codes
        self.jammed = np.asarray(jammed, dtype=bool)
        self.solver_status: list = [None] * count
        self.conditioning = np.full((count, 2), np.inf)
        self.pulls, self.outside = np.zeros((2, count, len(layout.modes)), dtype=bool)
        self.centres = np.full((count, len(layout.patches), 3), np.nan)  # faces' CoP [m], world
        self.failures: dict[int, StabilityFailure] = {}
        self.exact: dict[int, ExactProof] = {}  # with require_exact: each decided proof's check
        self.touching: dict[int, tuple[str, ...]] = {}  # undeclared collision pairs touching, per configuration
        self.seconds = 0.0

    def __len__(self) -> int:
        return len(self.verdict)

    def __iter__(self) -> Iterator[JamResult]:
        return (self.result(i) for i in range(len(self)))

    def fail(self, i: int, failure: StabilityFailure) -> None:
        """Record a condition-1 or -2 failure of configuration ``i``."""
        self.failed[i] = failure.condition
        self.failures[i] = failure

    def decided(self, index: np.ndarray | slice, decision: BatchDecision, row_scale: np.ndarray) -> None:
        """Store the decisions of the configurations ``index`` (an index array or a slice).

        The certificate is mapped back from the normalized rows to the rows of
        ``X E_J M``: ``λ / row_scale``, renormalized to sum 1.
        """
        self.verdict[index] = decision.verdict
        self.margin[index] = decision.margin
        self.proof_value[index] = decision.proof_value
        self.method[index] = decision.method
        self.witness[index] = decision.witness
        impossible = decision.verdict == 0
        if impossible.all():  # the rows are those of `index`, in order
            weights = decision.certificate / row_scale
            self.certificate[index] = weights / weights.sum(axis=1, keepdims=True)
        elif impossible.any():
            rows = np.arange(len(self))[index][impossible]
            weights = decision.certificate[impossible] / row_scale[impossible]
            self.certificate[rows] = weights / weights.sum(axis=1, keepdims=True)
        if any(status is not None for status in decision.solver_status):
            rows = np.arange(len(self))[index]
            for j, status in enumerate(decision.solver_status):
                if status is not None:
                    self.solver_status[int(rows[j])] = status
        if self.analyzer.tolerances.require_exact:
            self._require_exact(np.arange(len(self))[index][decision.verdict <= 1])

    def _require_exact(self, positions: np.ndarray) -> None:
        """Downgrade to undetermined every decided verdict whose proof fails in rationals.

        Done on the arrays, so that sweeps and exit codes, which read them, see the
        same verdicts as :meth:`result`.
        """
        for i in positions.tolist():
            matrix = self.jamming_matrix(i)
            if self.verdict[i] == 1:
                proof = check_witness(matrix.values, matrix.n_y, self.witness[i])
            else:
                proof = check_certificate(matrix.values, matrix.n_y, self.certificate[i][self.jammed[i]])
            self.exact[i] = proof
            if not proof.holds:
                self.verdict[i] = VERDICT_CODES.index(Verdict.UNDETERMINED)
                self.margin[i] = np.nan
                self.solver_status[i] = f"exact check failed: {proof.detail}"

    @property
    def verdicts(self) -> tuple[Verdict, ...]:
        """The verdicts as :class:`Verdict` values, length B."""
        return tuple(VERDICT_CODES[c] for c in self.verdict.tolist())

    def failure(self, i: int) -> StabilityFailure | None:
        """Which first-order stability condition failed at configuration ``i`` (None if none)."""
        condition = self.failed[i]
        if condition == 0:
            return None
        if condition in (1, 2):
            return self.failures[i]
        analyzer = self.analyzer
        return cone_failure(
            self.intensities[i], self.pulls[i], self.outside[i], analyzer.layout, analyzer.contact_names
        )

    def jamming_matrix(self, i: int) -> JammingMatrix | None:
        """``X E_J M`` of configuration ``i`` with its labels (None if condition 1 or 2 failed)."""
        if self.failed[i] in (1, 2):
            return None
        analyzer, rows = self.analyzer, self.jammed[i]
        return JammingMatrix(
            self.values[i][rows],
            analyzer._row_labels(rows),
            analyzer.column_labels,
            self.n_y,
            self.row_scale[i][rows],
        )

    def result(self, i: int) -> JamResult:
        """The :class:`JamResult` of configuration ``i`` (``seconds`` is the batch's share)."""
        result = self._result(i)
        patches = self.analyzer.layout.patches
        if patches:  # NaN where condition 1 or 2 failed
            centres = {patch.name: self.centres[i, f].copy() for f, (_, _, patch) in enumerate(patches)}
            result = replace(result, centres_of_pressure=centres)
        touching = self.touching.get(i)
        return result if not touching else replace(result, undeclared_touching=touching)

    def _result(self, i: int) -> JamResult:
        analyzer = self.analyzer
        condition = int(self.failed[i])
        seconds = self.seconds / max(len(self), 1)
        if condition == 1:
            return JamResult(
                Verdict.NOT_STABLE, self.failures[i], analyzer.contact_names,
                np.full(analyzer.model.nv, np.nan), None, None, analyzer.intensity_labels,
                None, None, np.nan, None, None, np.nan, "stability", None,
                Conditioning(float(self.conditioning[i, 0])), analyzer.tolerances, seconds,
            )
        conditioning = Conditioning(float(self.conditioning[i, 0]), float(self.conditioning[i, 1]))
        if condition == 2:
            return JamResult(
                Verdict.NOT_STABLE, self.failures[i], analyzer.contact_names,
                self.velocity[i].copy(), self.slip[i].copy(), None, analyzer.intensity_labels,
                None, None, np.nan, None, None, np.nan, "stability", None,
                conditioning, analyzer.tolerances, seconds,
            )
        verdict = VERDICT_CODES[int(self.verdict[i])]
        rows = self.jammed[i]
        own = _owned if len(self) > 1 else _view  # a batch of one hands its buffer over
        result = JamResult(
            verdict,
            self.failure(i) if condition == 3 else None,
            analyzer.contact_names,
            own(self.velocity[i]),
            own(self.slip[i]),
            own(self.intensities[i]),
            analyzer.intensity_labels,
            own(self.efforts[i]),
            self.jamming_matrix(i),
            float(self.margin[i]),
            own(self.witness[i]) if verdict is Verdict.POSSIBLE else None,
            self.certificate[i][rows] if verdict is Verdict.IMPOSSIBLE else None,
            float(self.proof_value[i]),
            METHODS[int(self.method[i])],
            self.solver_status[i],
            conditioning,
            analyzer.tolerances,
            seconds,
        )
        if i in self.exact:  # the rational check made when the proof was decided
            return replace(result, exact=self.exact[i])
        return result


def _owned(array: np.ndarray) -> np.ndarray:
    return array.copy()


def _view(array: np.ndarray) -> np.ndarray:
    return array


_LAYOUTS: dict[tuple[int, ...], tuple[tuple[tuple[str, int, int, tuple[int, ...]], ...], int]] = {}


def _field_layout(analyzer: JamAnalyzer) -> tuple[tuple[tuple[str, int, int, tuple[int, ...]], ...], int]:
    """Where each float field lives in the result buffer: ``(name, start, stop, shape)``, width."""
    layout = analyzer.layout
    n_two, n_c, nv, k = len(analyzer.position_labels), layout.columns, analyzer.model.nv, len(layout.modes)
    key = (n_two, n_c, nv, k, layout.rows)
    if key not in _LAYOUTS:
        shapes = {
            "velocity": (nv,), "slip": (k, 3), "intensities": (layout.rows,), "efforts": (n_two,),
            "values": (n_two, n_c), "row_scale": (n_two,), "margin": (), "proof_value": (),
            "witness": (n_c,), "certificate": (n_two,),
        }
        fields, start = [], 0
        for name, shape in shapes.items():
            size = int(np.prod(shape))
            fields.append((name, start, start + size, shape))
            start += size
        _LAYOUTS[key] = tuple(fields), start
    return _LAYOUTS[key]
