"""The compiled path of the analysis: Pinocchio per configuration, then one numba kernel.

:class:`CompiledPipeline` holds, once per analyzer, the constants of
:mod:`jampin.analysis.pipeline_kernel` (layout index arrays, μ, tolerances, the result
buffer's field offsets) and runs a stack of configurations: Pinocchio per
configuration, the contact geometry and conditions 1–3 compiled, then the
decision (:func:`jampin.decision.certificate.decide_batch`) on the normalized rows. The
numpy pipeline (:func:`jampin.analysis.stacked_analysis.analyze_stack`) stays the
reference: every configuration the kernel does not clear (a failure of
condition 1 or 2, non-finite data, a contact that does not slip, a kinematics
error …) is analysed again by it, so failures, messages and exceptions are the
reference's. Which path ran is recorded: ``JamAnalyzer.compiled`` (``reference_reason`` says why
the analyzer uses the reference only) and ``BatchResult.referred``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from jampin.analysis.analysis_setup import AnalysisSetup, StackInput
from jampin.analysis.batch import BatchResult
from jampin.analysis.batch_context import field_layout
from jampin.analysis.jammed import STILL, initial_reasons
from jampin.analysis.stacked_analysis import analyze_stack, decide_stack
from jampin.contacts.kinematics import KinematicsBatch
from jampin.tolerances import NORMALIZED_Q


def unsupported(setup: AnalysisSetup) -> str | None:
    """Why an analysis cannot use the compiled path (None if it can)."""
    layout = setup.layout
    if layout.patches:
        return "face contacts (patches) are analysed by the numpy reference"
    if layout.transverse:
        return "torsion rows are analysed by the numpy reference"
    if len(setup.partition.group_one) != layout.rows:
        return "A_I is not square"
    return None


class CompiledPipeline:
    """The compiled analysis of one analyzer's configurations (point contacts only).

    Args:
        setup: the analyzer's setup; :func:`unsupported` must be None for it.
    """

    def __init__(self, setup: AnalysisSetup) -> None:
        layout, tolerances, plan = setup.layout, setup.tolerances, setup.kinematics_plan
        partition = setup.partition
        self.one = np.ascontiguousarray(partition.group_one, dtype=np.int64)
        self.two = np.ascontiguousarray(partition.group_two, dtype=np.int64)
        ints = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
        self.layout_arrays = (
            ints(layout.row_contact), ints(layout.row_kind), ints(layout.sliding),
            ints(layout.normal_row), ints(layout.rolling), ints(layout.tangent_rows),
            np.ascontiguousarray(layout.mu, dtype=float),
        )
        context = setup.context
        self.n_y = context.n_y
        self.sizes = np.array([
            len(self.one), len(self.two), layout.rows, len(layout.modes), setup.model.nv,
            self.n_y, layout.columns, int(layout.planar),
        ], dtype=np.int64)
        plane = np.zeros(3) if setup.plane is None else np.asarray(setup.plane, dtype=float)
        self.limits = np.array([
            tolerances.singular_condition, tolerances.slip, tolerances.zero_row, tolerances.cone, *plane,
            tolerances.moving,
        ])
        fields, _ = field_layout(context)
        starts = {name: start for name, start, _, _ in fields}
        self.offsets = np.array(
            [starts[name] for name in ("velocity", "slip", "intensities", "efforts", "values", "row_scale")],
            dtype=np.int64,
        )
        self._kernel = self._rigid_kernel = None
        self._pool: pin.ModelPool | None = None  # for the batch's gravity, made on first use
        self.rigid = bool(plan.all_rigid)
        if self.rigid:
            self.placement_table = (
                ints(plan.frame_slot), np.ascontiguousarray(plan.local, dtype=float),
                np.ascontiguousarray(plan.masks, dtype=float), ints(plan.checked),
                np.ascontiguousarray(plan.tolerance, dtype=float),
            )
            self.slots = plan.slots
            self._world = np.empty((1, 6, setup.model.nv))  # of one analysis, reused
            self._placements = np.empty((1, len(self.slots) + 1, 4, 4))
            self._placements[0, 0] = _EYE4

    def analyze(self, setup: AnalysisSetup, inputs: StackInput) -> BatchResult:
        """The analysis of B configurations, as :func:`jampin.analysis.stacked_analysis.analyze_stack`."""
        kernel = self._kernel or self._load()
        qs, candidates, policy, check_q = inputs.qs, inputs.candidates, inputs.policy, inputs.check_q
        count = len(qs)
        v_two, tau_one = _writable(inputs.v_two, float), _writable(inputs.tau_one, float)
        keep = np.array(candidates, dtype=bool)  # the kernel leaves out the still joints in place
        status = np.zeros(count, dtype=np.int8)
        out = BatchResult(setup.context, count, candidates, initial_reasons(candidates, policy))
        n_two, n_c = len(self.two), int(self.sizes[kernel.N_C])
        noise = np.zeros((count, n_two), dtype=bool)
        normalized = np.empty((count, n_two, n_c))
        results = (self.sizes, self.limits, self.offsets, status, out.buffer, out.conditioning,
                   out.pulls, out.outside, noise, normalized)
        jacobians, normals, gravity, kinematics = self.place(setup, qs, check_q, status)
        if kinematics is not None:
            if kinematics.errors:  # raised by the reference, naming the configuration
                return reference(setup, inputs)
            out.touching = kinematics.touching
        kernel.analyze_points(jacobians, normals, gravity, v_two, tau_one, keep, self.one, self.two,
                              *self.layout_arrays, *results)
        if np.count_nonzero(keep) != np.count_nonzero(candidates):  # keep ⊆ candidates
            out.jammed[:] = keep
            out.left_out[candidates & ~keep] = STILL
        if count == 1:  # the usual single analysis: no index arrays
            code = int(status[0])
            if code == kernel.CLEAR:
                decide_stack(out, slice(None), normalized, keep, noise, out.row_scale, policy, setup)
                return out
            if code == kernel.CONE:
                out.failed[0] = 3
                return out
        else:
            out.failed[status == kernel.CONE] = 3
            clear = np.flatnonzero(status == kernel.CLEAR)
            if len(clear):
                decide_stack(out, clear, normalized[clear], keep[clear], noise[clear], out.row_scale[clear],
                             policy[clear], setup)
        refer = np.flatnonzero(status == kernel.REFER)
        if len(refer):
            self._refer(setup, inputs, refer, out)
        return out

    def place(
        self, setup: AnalysisSetup, qs: np.ndarray, check_q: bool, status: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, KinematicsBatch | None]:
        """The contacts at every configuration of ``qs`` (B, nq): Jacobians D (B, k, 3, nv),
        world normals (B, k, 3) and g (B, nv) [N or N·m]. Rigid contacts are placed by Pinocchio
        and :func:`jampin.analysis.rigid_kernel.place_rigid` (a configuration it cannot place gets
        ``status`` REFER; the batch returned is None); other contacts by the kinematics plan, whose
        batch (errors, undeclared pairs touching) is returned too."""
        kernel, rigid = self.kernels()
        if self.rigid:
            world, placements, gravity = self._pinocchio(setup, qs, check_q, status, kernel)
            _, normals, jacobians = rigid.place_rigid(world, placements, *self.placement_table, status)
            return jacobians, normals, gravity, None
        kinematics = setup.kinematics_plan.evaluate(setup.model, setup.data, qs, check_q)
        return kinematics.jacobians, kinematics.normals, kinematics.gravity, kinematics

    def kernels(self):
        """The kernel modules ``(pipeline_kernel, rigid_kernel)``, loaded on first use."""
        if self._kernel is None:
            self._load()
        return self._kernel, self._rigid_kernel

    def _load(self):
        """The kernel modules (numba loads with the first compiled analysis, not with jampin)."""
        from jampin.analysis import pipeline_kernel, rigid_kernel

        self._kernel, self._rigid_kernel = pipeline_kernel, rigid_kernel
        return pipeline_kernel

    def _pinocchio(
        self, setup: AnalysisSetup, qs: np.ndarray, check_q: bool, status: np.ndarray, kernel
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pinocchio per configuration: ``data.J`` (B, 6, nv), joint placements (B, slots, 4, 4), g (B, nv)."""
        model, data = setup.model, setup.data
        compute_jacobians, compute_gravity = pin.computeJointJacobians, pin.computeGeneralizedGravity
        slot_placements, jacobian = setup.kinematics_plan.references.of(data)
        if len(qs) == 1 and not check_q:  # one analysis: into buffers reused from call to call
            q = qs[0]
            gravity = compute_gravity(model, data, q)[None]
            compute_jacobians(model, data, q)
            world, placements = self._world, self._placements
            world[0] = jacobian
            for slot, placement in slot_placements:
                placements[0, slot] = placement.homogeneous
            return world, placements, gravity
        count, nv = len(qs), model.nv
        world = np.empty((count, 6, nv))
        gravity = self._gravity(setup, qs)
        placements = np.empty((count, len(slot_placements) + 1, 4, 4))
        placements[:, 0] = _EYE4
        for i in range(count):
            q = qs[i]
            if check_q and not pin.isNormalized(model, q, NORMALIZED_Q):
                status[i] = kernel.REFER  # the reference names the joints at fault
                world[i], gravity[i], placements[i, 1:] = 0.0, 0.0, _EYE4
                continue
            compute_jacobians(model, data, q)
            world[i] = jacobian
            placed = placements[i]
            for slot, placement in slot_placements:
                placed[slot] = placement.homogeneous
        return world, placements, gravity

    def _gravity(self, setup: AnalysisSetup, qs: np.ndarray) -> np.ndarray:
        """g(q) of every configuration (B, nv) [N or N·m]: Pinocchio's RNEA at v = a = 0 over the
        whole batch (``pin.rneaInParallel``, one thread), the same numbers as
        ``pin.computeGeneralizedGravity`` per configuration (tests/test_compiled.py checks the bits)."""
        if self._pool is None:
            self._pool = pin.ModelPool(setup.model, 1)
        count, nv = len(qs), setup.model.nv
        gravity = np.empty((count, nv))
        still = np.zeros((nv, count), order="F")
        pin.rneaInParallel(1, self._pool, np.ascontiguousarray(qs).T, still, still, gravity.T)  # in place
        return gravity

    def _refer(self, setup: AnalysisSetup, inputs: StackInput, rows: np.ndarray, out: BatchResult) -> None:
        """Analyse configurations ``rows`` by the reference and store them in ``out``.

        Where the reference raises, it raises for the whole stack (so that the error
        names the configuration as the reference alone would).
        """
        try:
            part = reference(setup, inputs.rows(rows))
        except Exception:
            reference(setup, inputs)
            raise
        out.insert(rows, part)


def reference(setup: AnalysisSetup, inputs: StackInput) -> BatchResult:
    """The numpy reference analysis of the stack, every configuration marked as referred."""
    out = analyze_stack(setup, inputs)
    out.referred[:] = True
    return out


def _writable(array: np.ndarray, dtype: type) -> np.ndarray:
    """``array`` as a contiguous, writable array of ``dtype`` (one kernel signature for all inputs)."""
    array = np.ascontiguousarray(array, dtype=dtype)
    return array if array.flags.writeable else array.copy()


_EYE4 = np.eye(4)
