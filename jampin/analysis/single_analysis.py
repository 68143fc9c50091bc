"""One configuration, compiled, straight to its :class:`jampin.JamResult`.

:meth:`jampin.JamAnalyzer.analyze` of a compiled analyzer (point contacts, rigid or found in
collision geometry) runs here first: the contacts placed as the batched path places them
(:meth:`jampin.analysis.compiled_analysis.CompiledPipeline.place`, into its buffers for one
configuration), the batched kernel
:func:`jampin.analysis.pipeline_kernel.analyze_points` on a stack of one, the decision (a single
row by :func:`jampin.decision.certificate.row_decision`, a larger system by
:func:`jampin.decision.certificate.decide_batch`: the row test, vertex certificates re-checked by
numpy, the margin LP), and the result built from the kernel's fields, with none of a batch's
bookkeeping. It answers the usual case only: the kernel clears the configuration (or finds a
cone failure), no row of ``X E_J M`` is at rounding level or free, the policy ``each`` has one
row, no exact rational check is asked and no undeclared pair touches. Anything else returns None
and the analyzer runs the batch of one, whose result it would equal
(``tests/test_single_analysis.py`` compares the two field by field).
"""

from __future__ import annotations

import time

import numpy as np

from jampin.analysis.analysis_setup import AnalysisSetup
from jampin.analysis.batch import decided_result
from jampin.analysis.compiled_analysis import CompiledPipeline
from jampin.analysis.failures import cone_failure
from jampin.analysis.jammed import EACH, STILL, initial_reasons
from jampin.analysis.jamming_matrix import JammingMatrix
from jampin.analysis.result import Conditioning, JamResult
from jampin.analysis.stability import StabilityFailure
from jampin.decision.certificate import decide_batch, row_decision
from jampin.decision.decision_record import ROWS, STABILITY
from jampin.verdict import IMPOSSIBLE, POSSIBLE, VERDICT_CODES, Verdict


class SingleAnalysis:
    """The compiled analysis of one configuration of one analyzer (point contacts).

    Args:
        setup: the analyzer's setup.
        pipeline: its compiled pipeline.
    """

    def __init__(self, setup: AnalysisSetup, pipeline: CompiledPipeline) -> None:
        self.pipeline = pipeline
        context = setup.context
        n_one, n_two = len(pipeline.one), len(pipeline.two)
        self.n_c = setup.layout.columns
        self.v_two, self.tau_one = np.empty((1, n_two)), np.empty((1, n_one))
        self.status = np.zeros(1, dtype=np.int8)
        self.conditioning = np.empty((1, 2))
        self.pulls, self.outside = np.zeros((2, 1, len(setup.layout.modes)), dtype=bool)
        self.noise = np.zeros((1, n_two), dtype=bool)
        self.normalized = np.empty((1, n_two, self.n_c))
        self.blank = context.blank.buffer
        self.slices = tuple(slice(*context.fields[name][:2]) for name in
                            ("velocity", "slip", "intensities", "efforts", "values", "row_scale"))
        self.each = np.full(1, EACH, dtype=np.int8)
        # The kernels' arguments that stay from call to call, in their order.
        self.kernel_layout = (pipeline.one, pipeline.two, *pipeline.layout_arrays, pipeline.sizes, pipeline.limits,
                              pipeline.offsets, self.status)
        self.kernel_outputs = (self.conditioning, self.pulls, self.outside, self.noise, self.normalized)

    def analyze(
        self, setup: AnalysisSetup, q: np.ndarray, v_two: np.ndarray, tau_one: np.ndarray,
        candidates: np.ndarray, policy: int, start: float,
    ) -> JamResult | None:
        """The result at ``q`` (nq,) of validated inputs (see :meth:`jampin.JamAnalyzer.analyze`),
        or None when the batch of one must answer; ``start``: ``time.perf_counter()`` of the call."""
        kernel, _ = self.pipeline.kernels()
        status = self.status
        status[0] = 0
        jacobians, normals, gravity, kinematics = self.pipeline.place(setup, q[None], False, status)
        if kinematics is not None and (kinematics.errors or kinematics.touching):
            return None  # the batch names the error, or reports the undeclared pairs
        self.v_two[0], self.tau_one[0] = v_two, tau_one
        keep = candidates[None].copy()  # the kernel leaves out the still joints in place: E_J
        buffer = self.blank.copy()
        kernel.analyze_points(jacobians, normals, gravity, self.v_two, self.tau_one, keep, *self.kernel_layout,
                              buffer, *self.kernel_outputs)
        jammed = keep[0]
        code = status.item()
        if code == kernel.CONE:  # condition 3 fails: no decision
            return self._result(setup, buffer[0], jammed, candidates, policy, None, start)
        if code != kernel.CLEAR:
            return None
        rows = [j for j, jams in enumerate(jammed.tolist()) if jams]
        if True in self.noise[0].tolist() or (policy == EACH and len(rows) > 1):
            return None  # rows at rounding level, or one system per row: the batch's rules
        normalized = self.normalized
        values = normalized[0].tolist()
        if not all(any(value != 0.0 for value in values[j]) for j in rows):
            return None  # a free row: the batch's row rules
        tolerances, n_y = setup.tolerances, setup.context.n_y
        decision = row_decision(normalized[:, rows[0]], n_y, tolerances) if len(rows) == 1 else None
        if decision is not None:  # λ = 1 on the one row, as the batch's record has it
            code, margin, proof, witness = decision
            weights = np.zeros(len(jammed))
            weights[rows[0]] = 1.0
            decision = (code, margin, proof, witness, weights, ROWS, None)
        else:  # vertices, the margin LP, or a non-finite system: the batch's decision of one
            whole = decide_batch(normalized, jammed[None], n_y, tolerances, setup.margin_programs)
            code = int(whole.verdict[0])
            decision = (
                code, float(whole.margin[0]), float(whole.proof_value[0]),
                whole.witness[0] if code == POSSIBLE else None, whole.certificate[0], int(whole.method[0]),
                whole.solver_status[0],
            )
        if tolerances.require_exact and decision[0] in (IMPOSSIBLE, POSSIBLE):
            return None  # the rational check of the batch
        return self._result(setup, buffer[0], jammed, candidates, policy, decision, start)

    def _result(
        self, setup: AnalysisSetup, row: np.ndarray, jammed: np.ndarray, candidates: np.ndarray, policy: int,
        decision: tuple | None, start: float,
    ) -> JamResult:
        """The result of a configuration from its buffer ``row`` and ``decision``: ``(verdict
        code, margin, proof value, witness or None, certificate over the group-II rows, method
        code, solver status)``, or None where condition 3 failed (``not-stable``, its failure
        made from the cone test on first read)."""
        context = setup.context
        chosen = candidates.tolist()
        if jammed.tolist() == chosen and all(chosen):
            left = {}  # every candidate jams: nothing left out
        else:
            policies = self.each if policy == EACH else np.full(1, policy, dtype=np.int8)
            codes = initial_reasons(candidates[None], policies)[0]
            codes[candidates & ~jammed] = STILL  # the kernel left out the joints that stand still
            left = context.left_out_labels(codes)
        at_velocity, at_slip, at_intensities, at_efforts, at_values, at_scale = self.slices
        values, row_scale = row[at_values].reshape(len(jammed), self.n_c), row[at_scale]
        labels = context.row_labels(jammed)
        n_y = context.n_y

        def jamming_matrix() -> JammingMatrix:
            return JammingMatrix(values[jammed], labels, context.column_labels, n_y, row_scale[jammed])

        intensities = row[at_intensities]
        parts = (row[at_velocity], row[at_slip].reshape(-1, 3), intensities, row[at_efforts])
        conditioning = Conditioning(*self.conditioning[0].tolist())
        if decision is None:
            pulls, outside = self.pulls[0].copy(), self.outside[0].copy()

            def failure() -> StabilityFailure:
                return cone_failure(intensities, pulls, outside, context.layout, context.contact_names)

            return decided_result(
                context, Verdict.NOT_STABLE, *parts, np.nan, None, None, np.nan, STABILITY, None, conditioning,
                time.perf_counter() - start, labels, left, jamming_matrix, failure,
            )
        code, margin, proof, witness, weights, method, status = decision
        certificate = None
        if code == IMPOSSIBLE:  # mapped back to the rows of X E_J M, as a batch maps it
            weights = weights / row_scale
            certificate = (weights / weights.sum())[jammed]
        return decided_result(
            context, VERDICT_CODES[code], *parts, margin, witness, certificate, proof, method, status,
            conditioning, time.perf_counter() - start, labels, left, jamming_matrix, _no_failure,
        )


def _no_failure() -> None:
    return None
