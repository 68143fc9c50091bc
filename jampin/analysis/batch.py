"""Results of a batched analysis: one array per result field, along the batch.

:meth:`jampin.JamAnalyzer.analyze_batch` fills a :class:`BatchResult`;
``batch.result(i)`` builds the :class:`jampin.JamResult` of configuration i,
the same one :meth:`jampin.JamAnalyzer.analyze` returns. Sweeps read the arrays
directly and never build per-configuration objects. A batch holds only its
arrays and an immutable :class:`BatchContext` (names, labels, layout,
tolerances), so it pickles and never reaches back into its analyzer.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import replace
from functools import partial

import numpy as np

from jampin.analysis.batch_context import BatchContext
from jampin.analysis.failures import cone_failure
from jampin.analysis.jamming_matrix import JammingMatrix
from jampin.analysis.result import Conditioning, DeferredResult, JamResult
from jampin.analysis.stability import StabilityFailure
from jampin.decision.decision_record import METHODS, BatchDecision
from jampin.decision.exact import ExactProof, check_certificate, check_witness
from jampin.verdict import IMPOSSIBLE, POSSIBLE, UNDETERMINED, VERDICT_CODES, Verdict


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
        left_out: why each group-II coordinate is or is not in E_J, a code of
            :mod:`jampin.analysis.jammed` (0 in E_J, else unnamed, still, free, alone), (B, n_II) int8.
        row_scale: the jamming matrix's row normalization, (B, n_II).
        margin, proof_value: (B,). witness: (B, n_c). certificate: λ over the
            group-II rows (0 outside E_J), (B, n_II). method: index into
            ``("rows", "lp", "stability", "vertices")``, (B,). solver_status: length B.
        conditioning: condition numbers of A_I and Φ_I, (B, 2) (inf if not computed).
        centres: centre of pressure of each face contact [m], world, (B, faces, 3)
            (NaN where condition 2 failed).
        seconds: wall-clock time of the whole batch [s].
    """

    def __init__(
        self, context: BatchContext, count: int, jammed: np.ndarray, left_out: np.ndarray | None = None
    ) -> None:
        blank = context.blank
        self.context = context
        self.n_y = context.n_y
        # One allocation (NaN = not computed); the float fields are views of it (below).
        self.buffer = _copies(blank.buffer, count)
        self.verdict, self.failed, self.method = _copies(blank.codes, count).T
        self.jammed = np.array(jammed, dtype=bool)
        self.left_out = (
            np.zeros(self.jammed.shape, dtype=np.int8) if left_out is None else np.array(left_out, dtype=np.int8)
        )
        self.solver_status: list = [None] * count
        self.conditioning = _copies(blank.conditioning, count)
        self.pulls, self.outside = np.zeros((2, count, blank.pulls.shape[1]), dtype=bool)
        self.centres = _copies(blank.centres, count)  # faces' CoP [m], world
        self.failures: dict[int, StabilityFailure] = {}
        self.exact: dict[int, ExactProof] = {}  # with require_exact: each decided proof's check
        self.touching: dict[int, tuple[str, ...]] = {}  # undeclared collision pairs touching, per configuration
        self.referred = np.zeros(count, dtype=bool)  # analysed by the numpy reference (not compiled)
        self.seconds = 0.0

    def __len__(self) -> int:
        return len(self.verdict)

    def __getstate__(self) -> dict:
        """The batch without its field views (they are made again from the buffer)."""
        return {name: value for name, value in self.__dict__.items() if name not in BUFFER_FIELDS}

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
        if len(self) == 1 and isinstance(index, slice):  # one analysis: scalars, no index arrays
            self._decided_one(decision, row_scale[0])
            return
        self.verdict[index] = decision.verdict
        self.margin[index] = decision.margin
        self.proof_value[index] = decision.proof_value
        self.method[index] = decision.method
        self.witness[index] = decision.witness
        impossible = decision.verdict == IMPOSSIBLE
        if impossible.all():  # the rows are those of `index`, in order
            weights = decision.certificate / row_scale
            self.certificate[index] = weights / weights.sum(axis=1, keepdims=True)
        elif impossible.any():
            rows = np.arange(len(self))[index][impossible]
            weights = decision.certificate[impossible] / row_scale[impossible]
            self.certificate[rows] = weights / weights.sum(axis=1, keepdims=True)
        if decision.solver_status.count(None) != len(decision.solver_status):  # (count: no Python loop)
            rows = np.arange(len(self))[index]
            for j, status in enumerate(decision.solver_status):
                if status is not None:
                    self.solver_status[int(rows[j])] = status
        if self.context.tolerances.require_exact:
            decided = decision.verdict <= POSSIBLE  # impossible or possible: a proof to check
            self._require_exact(np.arange(len(self))[index][decided])

    def _decided_one(self, decision: BatchDecision, row_scale: np.ndarray) -> None:
        """:meth:`decided` of a batch of one configuration."""
        verdict = int(decision.verdict[0])
        self.verdict[0], self.method[0] = verdict, decision.method[0]
        self.margin[0], self.proof_value[0] = decision.margin[0], decision.proof_value[0]
        self.witness[0] = decision.witness[0]
        if verdict == IMPOSSIBLE:
            weights = decision.certificate[0] / row_scale
            self.certificate[0] = weights / weights.sum()
        if decision.solver_status[0] is not None:
            self.solver_status[0] = decision.solver_status[0]
        if self.context.tolerances.require_exact and verdict in (IMPOSSIBLE, POSSIBLE):
            self._require_exact(np.zeros(1, dtype=int))

    def insert(self, rows: np.ndarray, other: BatchResult) -> None:
        """Take every field of configurations ``rows`` (B',) from ``other``, a batch of B' of them."""
        self.buffer[rows] = other.buffer
        for name in ("verdict", "failed", "method", "conditioning", "pulls", "outside", "centres", "jammed",
                     "left_out"):
            getattr(self, name)[rows] = getattr(other, name)
        self.referred[rows] = True
        positions = rows.tolist()
        for j, status in enumerate(other.solver_status):
            self.solver_status[positions[j]] = status
        for own, theirs in ((self.failures, other.failures), (self.exact, other.exact),
                            (self.touching, other.touching)):
            own.update((positions[j], value) for j, value in theirs.items())

    def _require_exact(self, positions: np.ndarray) -> None:
        """Downgrade to undetermined every decided verdict whose proof fails in rationals.

        Done on the arrays, so that sweeps and exit codes, which read them, see the
        same verdicts as :meth:`result`.
        """
        for i in positions.tolist():
            matrix = self.jamming_matrix(i)
            if self.verdict[i] == POSSIBLE:
                proof = check_witness(matrix.values, matrix.n_y, self.witness[i])
            else:
                proof = check_certificate(matrix.values, matrix.n_y, self.certificate[i][self.jammed[i]])
            self.exact[i] = proof
            if not proof.holds:
                self.verdict[i] = UNDETERMINED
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
        context = self.context
        return cone_failure(
            self.intensities[i], self.pulls[i], self.outside[i], context.layout, context.contact_names
        )

    def jamming_matrix(self, i: int) -> JammingMatrix | None:
        """``X E_J M`` of configuration ``i`` with its labels (None if condition 1 or 2 failed)."""
        if self.failed[i] in (1, 2):
            return None
        context, rows = self.context, self.jammed[i]
        return JammingMatrix(
            self.values[i][rows],
            context.row_labels(rows),
            context.column_labels,
            self.n_y,
            self.row_scale[i][rows],
        )

    def jammed_joints(self, i: int) -> tuple[tuple[str, ...], dict[str, str]]:
        """E_J of configuration ``i`` by label, and the coordinates left out with their reasons."""
        return self.context.row_labels(self.jammed[i]), self.context.left_out_labels(self.left_out[i])

    def result(self, i: int) -> JamResult:
        """The :class:`JamResult` of configuration ``i`` (``seconds`` is the batch's share)."""
        result = self._result(i)
        patches = self.context.layout.patches
        if patches:  # NaN where condition 1 or 2 failed
            centres = {patch.name: self.centres[i, f].copy() for f, (_, _, patch) in enumerate(patches)}
            result = replace(result, centres_of_pressure=centres)
        touching = self.touching.get(i)
        return result if not touching else replace(result, undeclared_touching=touching)

    def _result(self, i: int) -> JamResult:
        context = self.context
        condition = int(self.failed[i])
        seconds = self.seconds / max(len(self), 1)
        jammed, left = self.jammed_joints(i)
        if condition == 1:
            return JamResult(
                Verdict.NOT_STABLE, self.failures[i], context.contact_names,
                np.full(context.nv, np.nan), None, None, context.intensity_labels,
                None, None, np.nan, None, None, np.nan, "stability", None,
                Conditioning(float(self.conditioning[i, 0])), context.tolerances, seconds,
                jammed_joints=jammed, left_out=left,
            )
        conditioning = Conditioning(float(self.conditioning[i, 0]), float(self.conditioning[i, 1]))
        if condition == 2:
            return JamResult(
                Verdict.NOT_STABLE, self.failures[i], context.contact_names,
                self.velocity[i].copy(), self.slip[i].copy(), None, context.intensity_labels,
                None, None, np.nan, None, None, np.nan, "stability", None,
                conditioning, context.tolerances, seconds, jammed_joints=jammed, left_out=left,
            )
        verdict = VERDICT_CODES[int(self.verdict[i])]
        own = _owned if len(self) > 1 else _view  # a batch of one hands its buffer over
        result = decided_result(
            context, verdict, own(self.velocity[i]), own(self.slip[i]), own(self.intensities[i]),
            own(self.efforts[i]), float(self.margin[i]),
            own(self.witness[i]) if verdict is Verdict.POSSIBLE else None,
            self.certificate[i][self.jammed[i]] if verdict is Verdict.IMPOSSIBLE else None,
            float(self.proof_value[i]), int(self.method[i]), self.solver_status[i], conditioning, seconds,
            jammed, left, partial(self.jamming_matrix, i),
            partial(self.failure, i) if condition == 3 else _no_failure,
        )
        if i in self.exact:  # the rational check made when the proof was decided
            return replace(result, exact=self.exact[i])
        return result


def decided_result(
    context: BatchContext, verdict: Verdict, velocity: np.ndarray, slip: np.ndarray, intensities: np.ndarray,
    efforts: np.ndarray, margin: float, witness: np.ndarray | None, certificate: np.ndarray | None,
    proof_value: float, method: int, solver_status: str | None, conditioning: Conditioning, seconds: float,
    jammed: tuple[str, ...], left: dict[str, str], jamming_matrix: Callable[[], JammingMatrix | None],
    failure: Callable[[], StabilityFailure | None],
) -> JamResult:
    """The :class:`JamResult` of a configuration past conditions 1 and 2, from its fields
    (``method``: an index into ``METHODS``); the jamming matrix and the failure are made on first read."""
    return DeferredResult.of(
        dict(
            verdict=verdict,
            contact_names=context.contact_names,
            velocity=velocity,
            sliding_directions=slip,
            intensities=intensities,
            intensity_labels=context.intensity_labels,
            position_efforts=efforts,
            margin=margin,
            witness=witness,
            certificate=certificate,
            proof_value=proof_value,
            method=METHODS[method],
            solver_status=solver_status,
            conditioning=conditioning,
            tolerances=context.tolerances,
            seconds=seconds,
            exact=None,
            undeclared_touching=(),
            centres_of_pressure={},
            jammed_joints=jammed,
            left_out=left,
        ),
        jamming_matrix=jamming_matrix,
        failure=failure,
    )


class _BufferField:
    """A float field of a batch: a view of its buffer, shaped (B, *shape), made on first access."""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, batch: BatchResult | None, owner: type | None = None) -> np.ndarray:
        if batch is None:
            return self
        start, stop, shape = batch.context.fields[self.name]
        if not shape:
            view = batch.buffer[:, start]
        else:
            view = batch.buffer[:, start:stop]
            if len(shape) > 1:
                view = view.reshape((len(view), *shape))
        batch.__dict__[self.name] = view  # later reads skip this method
        return view


BUFFER_FIELDS = ("velocity", "slip", "intensities", "efforts", "values", "row_scale", "margin",
                 "proof_value", "witness", "certificate")
for _name in BUFFER_FIELDS:
    _field = _BufferField()
    _field.__set_name__(BatchResult, _name)
    setattr(BatchResult, _name, _field)


def _copies(array: np.ndarray, count: int) -> np.ndarray:
    """``count`` copies of ``array`` (shape (1, ...)) along its first axis."""
    return array.copy() if count == 1 else np.repeat(array, count, axis=0)


def _no_failure() -> None:
    return None


def _owned(array: np.ndarray) -> np.ndarray:
    return array.copy()


def _view(array: np.ndarray) -> np.ndarray:
    return array
