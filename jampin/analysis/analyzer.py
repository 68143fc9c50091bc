"""``JamAnalyzer``: the jamming test of Theorem 1 on a Pinocchio model."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from jampin.analysis.analysis_setup import AnalysisSetup, StackInput
from jampin.analysis.batch import BatchResult
from jampin.analysis.batch_context import BatchContext
from jampin.analysis.compiled_analysis import CompiledPipeline, reference, unsupported
from jampin.analysis.jammed import EACH, MOVING, NAMED, JamPolicy
from jampin.analysis.result import JamResult
from jampin.analysis.single_analysis import SingleAnalysis
from jampin.contacts.contact import ContactSource, Mode, bind_all
from jampin.contacts.frames import plane_normal
from jampin.contacts.kinematics import KinematicsPlan, as_slice, normalization_error
from jampin.contacts.layout import ContactLayout
from jampin.contacts.patch import placed_patches, refuse_planar_polygons
from jampin.decision.certificate import MarginPrograms
from jampin.exceptions import InputError, RoleError, UnknownNameError, note_configuration
from jampin.inputs import CoordinateValues, check_model, finite_vector, iterable, numeric_array
from jampin.roles import Role, partition_roles
from jampin.tolerances import NORMALIZED_Q, Tolerances

JointValues = Mapping[str, float | Sequence[float]] | Sequence[float] | np.ndarray
#: Which joints are jammed (E_J): None or a :class:`JamPolicy` (or its name), or a list of joint names.
JammedJoints = Sequence[str] | JamPolicy | str | None


class JamAnalyzer:
    """Decides, configuration by configuration, whether a plan can jam.

    The analyzer owns its ``pin.Data`` and never modifies the caller's model.
    Names (joints, frames, contacts) are validated here, once.

    Args:
        model: the Pinocchio model of everything that moves (robots and
            workpieces); the fixed surroundings are the universe. SI units.
        contacts: contact sources (:class:`jampin.Contact`,
            :class:`jampin.VertexFaceContact`, geometry contacts, ...).
        roles: role of each joint by name: ``"passive"``, ``"effort"`` or
            ``"position"``. Free-flyer and planar joints default to passive;
            every other joint with velocity coordinates must be named.
        plane: None for a 3D analysis, or ``"xy"``, ``"yz"``, ``"zx"`` or a unit
            world normal for a planar one (2 intensities per rolling contact,
            no transverse friction direction).
        tolerances: numerical tolerances (:class:`jampin.Tolerances`).

    Raises:
        UnknownNameError: a joint or frame name does not exist (valid ones listed).
        RoleError: roles are missing, invalid, or their counts cannot be
            first-order stable with these contacts.
        ContactError: a contact is malformed (μ < 0, non-unit normal, ...).
    """

    def __init__(
        self,
        model: pin.Model,
        contacts: Sequence[ContactSource],
        roles: Mapping[str, Role | str] | None = None,
        plane: str | Sequence[float] | None = None,
        tolerances: Tolerances = Tolerances(),
    ) -> None:
        check_model(model)
        if not isinstance(tolerances, Tolerances):
            raise InputError("tolerances", f"expected a jampin.Tolerances, got {tolerances!r}")
        self.model = model
        self.data = model.createData()
        self.tolerances = tolerances
        self.plane = plane_normal(plane)
        if roles is not None and not isinstance(roles, Mapping):
            raise InputError("roles", f"expected a mapping of joint names to roles, got {roles!r}")
        self.partition = partition_roles(model, roles)
        self.bound_contacts = bind_all(model, contacts)
        self.contacts = tuple(contacts)  # the sources, as given (with_tolerances rebuilds from them)
        self.roles = None if roles is None else dict(roles)
        self.contact_names = tuple(n for c in self.bound_contacts for n in c.names)
        self.modes = tuple(m for c in self.bound_contacts for m in c.modes)
        self.mu = np.concatenate([c.mu for c in self.bound_contacts])
        self.layout = ContactLayout.build(self.modes, self.mu, self.planar, placed_patches(self.bound_contacts))
        if self.planar:
            refuse_planar_polygons(self.layout)
        self.intensity_labels = self.layout.intensity_labels(self.contact_names)
        """Labels of the reported intensities c_A (``JamResult.intensities``), in row order:
        ``"name:n"`` (and ``:t``, or ``:t1``, ``:t2``, for a rolling contact) per point, a face's
        rows as it reports them."""
        self.sliding_names = tuple(
            n for n, m in zip(self.contact_names, self.modes) if m is Mode.SLIDING
        )
        self._check_counts()
        labels = self.partition.coordinate_labels
        self.position_labels = tuple(labels[i] for i in self.partition.group_two)
        self.column_labels = tuple(
            [] if self.planar else [f"{n}:y" for n in self.sliding_names]
        ) + tuple(f"{n}:z" for n in self.sliding_names)
        self.kinematics_plan = KinematicsPlan(model, self.bound_contacts)
        self.margin_programs = MarginPrograms()
        self._read = CoordinateValues(model, self.partition)
        self._zero_efforts = np.zeros(len(self.partition.group_one))
        self._zero_efforts.flags.writeable = False
        self._jammed_cache: dict[tuple, np.ndarray] = {}  # names -> E_J, see _named_jammed
        self._retuned: dict[Tolerances, JamAnalyzer] = {}  # see with_tolerances
        self._policies = {code: np.full(1, code, dtype=np.int8) for code in (MOVING, NAMED, EACH)}  # one analysis
        self.context = BatchContext(
            self.layout, self.contact_names, self.intensity_labels, self.position_labels,
            self.column_labels, tuple(labels), np.asarray(self.partition.group_two), model.nv, tolerances,
        )
        #: What both pipelines read of this analyzer, fixed at construction.
        self.setup = AnalysisSetup(
            model, self.data, self.layout, self.partition, self.kinematics_plan, tolerances, self.plane,
            self.margin_programs, self.context, as_slice(self.partition.group_one),
            as_slice(self.partition.group_two), self.contact_names, self.sliding_names,
            self.intensity_labels, self.position_labels,
        )
        #: None when the compiled kernel analyses this analyzer's configurations (the reference
        #: those it does not clear), else why the reference analyses them all.
        self.reference_reason: str | None = unsupported(self.setup)
        #: True when the compiled kernel analyses this analyzer's configurations.
        self.compiled = self.reference_reason is None
        self._pipeline = CompiledPipeline(self.setup) if self.compiled else None
        self._single = None if self._pipeline is None else SingleAnalysis(self.setup, self._pipeline)

    def _stack(
        self, qs: np.ndarray, v_two: np.ndarray, tau_one: np.ndarray, candidates: np.ndarray,
        check_q: bool, noted: bool | None = None, policy: np.ndarray | int = MOVING,
    ) -> BatchResult:
        """The analysis of a validated stack: compiled where supported, else the reference.

        ``candidates``: the candidate jammed coordinates (B, n_II); ``policy``: a code of
        :mod:`jampin.analysis.jammed` per configuration, shape (B,), or one for all.
        """
        if not isinstance(policy, np.ndarray):
            policy = self._policies[policy] if len(qs) == 1 else np.full(len(qs), policy, dtype=np.int8)
        inputs = StackInput(qs, v_two, tau_one, candidates, policy, check_q, noted)
        if self._pipeline is None:
            return reference(self.setup, inputs)
        return self._pipeline.analyze(self.setup, inputs)

    def planned_velocities(self, v_plan: JointValues) -> np.ndarray:
        """The group-II planned velocities ``v_plan`` (by joint name, or shape (n_II,)), read and
        checked as :meth:`analyze` reads them, shape (n_II,) [m/s or rad/s]."""
        return self._read.one(v_plan, Role.POSITION, "v_plan")

    def efforts(self, tau: JointValues | None) -> np.ndarray:
        """The group-I efforts ``tau`` (by joint name, or shape (n_I,); None: zero), read and
        checked as :meth:`analyze` reads them, shape (n_I,) [N or N·m]."""
        return self._zero_efforts if tau is None else self._read.one(tau, Role.EFFORT, "tau")

    def with_tolerances(self, tolerances: Tolerances) -> JamAnalyzer:
        """The same analyzer (model, contacts, roles, plane) with other tolerances (made once per value)."""
        if tolerances == self.tolerances:
            return self
        if tolerances not in self._retuned:
            self._retuned[tolerances] = JamAnalyzer(self.model, self.contacts, self.roles, self.plane, tolerances)
        return self._retuned[tolerances]

    @property
    def planar(self) -> bool:
        """True for a planar analysis."""
        return self.plane is not None

    def _check_counts(self) -> None:
        constraints = self.layout.rows
        free = len(self.partition.group_one)
        if constraints != free:
            hint = (
                " (if the system is planar, pass plane= for 2 rows per rolling contact)"
                if not self.planar and any(m is Mode.ROLLING for m in self.modes)
                else ""
            )
            raise RoleError(
                f"first-order stability needs as many passive + effort coordinates as contact "
                f"constraints: the contacts impose {constraints} "
                f"(3 per rolling contact in 3D, 2 in a plane, 1 per sliding contact, 3 per sliding "
                f"face, 2 per sliding edge) but "
                f"{free} coordinates are passive or effort-controlled "
                f"({', '.join(self.partition.joints_with_role(Role.PASSIVE, Role.EFFORT)) or 'none'})"
                f"{hint}; make {abs(constraints - free)} coordinate(s) "
                f"{'more' if constraints > free else 'fewer'} passive or effort-controlled"
            )

    def analyze(
        self,
        q: Sequence[float] | np.ndarray,
        v_plan: JointValues,
        tau: JointValues | None = None,
        jammed: JammedJoints = None,
    ) -> JamResult:
        """Analyse one configuration of the plan.

        Args:
            q: configuration, shape (nq,).
            v_plan: planned velocities of the position-controlled joints, by joint
                name (every position-controlled joint must be given; a held joint
                is 0), or an array of shape (n_II,) in ``position_labels`` order.
                [m/s] or [rad/s].
            tau: known efforts of the passive and effort-controlled joints by joint
                name [N] or [N·m] (default 0; a passive spring's effort goes here),
                or an array of shape (n_I,) in group-I order.
            jammed: which position-controlled joints are jammed (E_J): None or
                ``"moving"`` (default) for the moving joints some conversion force
                loads; ``"each"`` for the same joints one at a time (``impossible``
                only if no single one of them can jam); or a list of joint names.
                Either way a joint that stands still (``Tolerances.moving``) or that
                no conversion force loads is left out, and the result says so
                (``JamResult.jammed_joints``, ``left_out``; docs/theory.md §4).

        Returns:
            A :class:`JamResult`; a verdict is never an exception.

        Raises:
            InputError, UnknownNameError: malformed q, v_plan, tau or jammed.
            NoSlipError: a sliding contact does not slip under the plan.
            PlanarSystemError: the system is planar but a 3D analysis was asked
                (or a planar analysis of contacts that leave the plane).
        """
        start = time.perf_counter()
        q, v_two, tau_one, candidates, policy = self._point(q, v_plan, tau, jammed)
        if self._single is not None and self._pipeline is not None:  # the usual case, compiled to its result
            if (result := self._single.analyze(self.setup, q, v_two, tau_one, candidates, policy, start)) is not None:
                return result
        batch = self._stack(q[None], v_two[None], tau_one[None], candidates[None], False, None, policy)
        batch.seconds = time.perf_counter() - start
        return batch.result(0)

    def analyze_batch(
        self,
        q: np.ndarray,
        v_plan: np.ndarray | Mapping[str, float | np.ndarray],
        tau: np.ndarray | Mapping[str, float | np.ndarray] | None = None,
        jammed: JammedJoints = None,
    ) -> BatchResult:
        """Analyse B configurations at once: Pinocchio per configuration, the rest stacked.

        ``analyzer.analyze_batch(q, v).result(i)`` equals
        ``analyzer.analyze(q[i], v[i])`` (same code: :meth:`analyze` is a batch of one).

        Args:
            q: configurations, shape (B, nq).
            v_plan: planned velocities of the position-controlled coordinates,
                shape (B, n_II) in ``position_labels`` order (or (n_II,) for all),
                or by joint name (every position-controlled joint), each value a
                scalar or shape (B,) / (B, joint nv). [m/s] or [rad/s].
            tau: efforts of the group-I coordinates, shape (B, n_I) or (n_I,), or
                by joint name; default 0. [N] or [N·m].
            jammed: the jammed joints, as for :meth:`analyze` (the same policy or
                names for every configuration; the rules apply per configuration).

        Returns:
            A :class:`jampin.analysis.batch.BatchResult` (arrays; ``.result(i)`` gives a JamResult).

        Raises:
            The errors of :meth:`analyze`, for the first configuration (in order)
            that has one; the error carries a note naming that configuration.
        """
        start = time.perf_counter()
        qs = numeric_array(q, "q")
        if qs.ndim != 2 or qs.shape[1] != self.model.nq:
            raise InputError("q", f"expected shape (B, {self.model.nq}), got {qs.shape}")
        if not np.all(np.isfinite(qs)):
            raise InputError("q", f"contains NaN or infinite values in rows {np.flatnonzero(~np.all(np.isfinite(qs), axis=1)).tolist()}")
        count = len(qs)
        v_two = self._read.stacked(v_plan, Role.POSITION, "v_plan", count)
        tau_one = (
            np.zeros((count, len(self.partition.group_one)))
            if tau is None
            else self._read.stacked(tau, Role.EFFORT, "tau", count)
        )
        candidates, policy = self._candidates(v_two, jammed)
        batch = self._stack(qs, v_two, tau_one, np.ascontiguousarray(candidates), True, None, policy)
        batch.seconds = time.perf_counter() - start
        return batch

    def analyze_points(self, points: Sequence[object]) -> BatchResult:
        """Analyse plan points (each with ``q, v_plan, tau, jammed`` as for :meth:`analyze`).

        Each point is validated exactly as :meth:`analyze` validates it; the
        analysis is batched. Errors are raised for the first point (in order)
        that has one, as a loop over :meth:`analyze` would.
        """
        start = time.perf_counter()
        qs, v_two, tau_one, keep, policies = [], [], [], [], []
        failure: Exception | None = None
        for i, point in enumerate(iterable(points, "points")):
            try:
                if not all(hasattr(point, name) for name in ("q", "v_plan", "tau", "jammed")):
                    raise InputError(f"points[{i}]", f"expected a plan point (q, v_plan, tau, jammed), got {point!r}")
                q, v, tau, jam, policy = self._point(point.q, point.v_plan, point.tau, point.jammed)
            except Exception as error:  # raised after the points before it
                failure = note_configuration(error, i)
                break
            qs.append(q), v_two.append(v), tau_one.append(tau), keep.append(jam), policies.append(policy)
        nq, n_two, n_one = self.model.nq, len(self.partition.group_two), len(self.partition.group_one)
        batch = self._stack(
            np.array(qs).reshape(-1, nq),
            np.array(v_two).reshape(-1, n_two),
            np.array(tau_one).reshape(-1, n_one),
            np.array(keep, dtype=bool).reshape(-1, n_two),
            False,
            noted=True,
            policy=np.array(policies, dtype=np.int8),
        )
        if failure is not None:
            raise failure
        batch.seconds = time.perf_counter() - start
        return batch

    def _point(
        self, q: object, v_plan: object, tau: object, jammed: JammedJoints
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
        """One configuration's inputs, validated: ``(q, v_II, τ_I, candidates, policy)``,
        shapes (nq,), (n_II,), (n_I,), (n_II,) and a policy code (:mod:`jampin.analysis.jammed`)."""
        q = self._configuration(q)
        v_two = self.planned_velocities(v_plan)
        tau_one = self.efforts(tau)
        candidates, policy = self._candidates(v_two[None], jammed, batch=False)
        return q, v_two, tau_one, candidates[0], policy

    def _configuration(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        if type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (self.model.nq,):
            if math.isfinite(sum(q.tolist())) and pin.isNormalized(self.model, q, NORMALIZED_Q):  # the usual case
                return q
        q = finite_vector(q, self.model.nq, "q")
        if not pin.isNormalized(self.model, q, NORMALIZED_Q):
            raise normalization_error(self.model, q)
        return q

    def _candidates(self, v_two: np.ndarray, jammed: JammedJoints, batch: bool = True) -> tuple[np.ndarray, int]:
        """The joints that may jam before the pipeline's rules, (B, n_II) bool, and the policy code.

        The moving policies take every coordinate with a nonzero planned rate (the
        pipeline then leaves out those that stand still up to noise, and those no
        conversion force loads: :mod:`jampin.analysis.jammed`); a list takes the named ones
        that move.
        """
        policy, named = self.policy_of(jammed)
        moving = v_two != 0.0
        candidates = moving if named is None else moving & named
        if np.count_nonzero(candidates.any(axis=1) if batch else candidates) < (len(candidates) if batch else 1):
            idle = ~candidates.any(axis=1)
            row = int(np.argmax(idle)) if batch else None
            if named is None:
                raise note_configuration(InputError("v_plan", "no position-controlled joint moves: nothing can jam"), row)
            labels = list(self.context.row_labels(named))
            raise note_configuration(
                InputError("jammed", f"none of the jammed joints {labels} moves (planned velocity 0), so nothing named can jam"),
                row,
            )
        return candidates, policy

    def policy_of(self, jammed: JammedJoints) -> tuple[int, np.ndarray | None]:
        """The policy code of ``jammed`` and, for a list of names, its E_J mask (n_II,) (else None)."""
        if jammed is None:
            return MOVING, None
        if isinstance(jammed, str):
            try:
                jammed = JamPolicy(jammed)
            except ValueError:
                choices = ", ".join(repr(p.value) for p in JamPolicy)
                raise InputError(
                    "jammed", f"expected a list of joint names or a policy ({choices}), got the string {jammed!r}"
                ) from None
        if isinstance(jammed, JamPolicy):
            return (EACH if jammed is JamPolicy.EACH else MOVING), None
        if isinstance(jammed, (bytes, bytearray)):
            raise InputError("jammed", f"expected a list of joint names or a policy, got {jammed!r}")
        named = self._named_jammed(jammed)
        if not named.any():
            raise InputError("jammed", "names no joint")
        return NAMED, named

    def _named_jammed(self, jammed: Sequence[str]) -> np.ndarray:
        """E_J of the named joints, shape (n_II,) bool (read-only; remembered per list of names)."""
        try:
            given = tuple(jammed)
        except TypeError:
            raise InputError("jammed", f"expected a list of joint names, got {jammed!r}") from None
        try:
            key = given if isinstance(given, tuple) else None
            cached = None if key is None else self._jammed_cache.get(key)
        except TypeError:  # unhashable entries: not names; the loop below says which
            key, cached = None, None
        if cached is not None:
            return cached
        two = self.partition.group_two
        names = self.partition.joints_with_role(Role.POSITION)
        named = np.zeros(len(two), dtype=bool)
        for name in given:
            if name not in names:
                raise UnknownNameError("position-controlled joint", name, names, "jammed")
            joint = self.model.joints[self.model.getJointId(name)]
            named |= (two >= joint.idx_v) & (two < joint.idx_v + joint.nv)
        named.flags.writeable = False
        if key is not None and len(self._jammed_cache) < 256:
            self._jammed_cache[key] = named
        return named
