"""``JamAnalyzer``: the jamming test of Theorem 1 on a Pinocchio model."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from .certificate import decide
from .contact import ContactSource, Mode, bind_all, finite_vector
from .exact import require_exact
from .exceptions import InputError, PlanarSystemError, RoleError, UnknownNameError
from .jamming_matrix import JammingMatrix, conversion_columns, jamming_matrix
from .kinematics import ContactKinematics, contact_kinematics
from .result import Conditioning, JamResult
from .roles import Role, partition_roles
from .stability import (
    StabilityFailure,
    check_planar,
    cone_failures,
    constraint_matrix,
    detect_planar,
    equilibrated_condition,
    intensity_labels,
    plane_normal,
    rows_per_contact,
    sliding_directions,
    weakest_entries,
    wrench_matrix,
)
from .tolerances import Tolerances
from .verdict import Verdict

JointValues = Mapping[str, float | Sequence[float]] | Sequence[float] | np.ndarray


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
        self.model = model
        self.data = model.createData()
        self.tolerances = tolerances
        self.plane = plane_normal(plane)
        self.partition = partition_roles(model, roles)
        self.bound_contacts = bind_all(model, contacts)
        self.contact_names = tuple(n for c in self.bound_contacts for n in c.names)
        self.modes = tuple(m for c in self.bound_contacts for m in c.modes)
        self.mu = np.concatenate([c.mu for c in self.bound_contacts])
        self.intensity_labels = intensity_labels(self.contact_names, self.modes, self.planar)
        self.sliding_names = tuple(
            n for n, m in zip(self.contact_names, self.modes) if m is Mode.SLIDING
        )
        self._check_counts()
        labels = self.partition.coordinate_labels
        self.position_labels = tuple(labels[i] for i in self.partition.group_two)
        self.column_labels = tuple(
            [] if self.planar else [f"{n}:y" for n in self.sliding_names]
        ) + tuple(f"{n}:z" for n in self.sliding_names)

    @property
    def planar(self) -> bool:
        """True for a planar analysis."""
        return self.plane is not None

    def _check_counts(self) -> None:
        constraints = sum(rows_per_contact(m, self.planar) for m in self.modes)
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
                f"(3 per rolling contact in 3D, 2 in a plane, 1 per sliding contact) but "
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
        jammed: Sequence[str] | None = None,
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
            jammed: names of the jammed position-controlled joints (E_J); default:
                those whose planned speed is nonzero.

        Returns:
            A :class:`JamResult`; a verdict is never an exception.

        Raises:
            InputError, UnknownNameError: malformed q, v_plan, tau or jammed.
            NoSlipError: a sliding contact does not slip under the plan.
            PlanarSystemError: the system is planar but a 3D analysis was asked
                (or a planar analysis of contacts that leave the plane).
        """
        start = time.perf_counter()
        q = self._configuration(q)
        v_two = self._values(v_plan, Role.POSITION, "v_plan")
        tau_one = np.zeros(len(self.partition.group_one)) if tau is None else self._values(
            tau, Role.EFFORT, "tau"
        )
        rows, signs = self._jammed_rows(v_two, jammed)
        kinematics = contact_kinematics(self.model, self.data, q, self.bound_contacts)
        if self.planar:
            check_planar(kinematics, self.contact_names, self.plane)
        result = self._analyze(q, kinematics, v_two, tau_one, rows, signs)
        if self.tolerances.require_exact:  # issue 8: exact rational check of the proof
            result = require_exact(result)
        return _with_time(result, time.perf_counter() - start)

    def _analyze(
        self,
        q: np.ndarray,
        kinematics: ContactKinematics,
        v_two: np.ndarray,
        tau_one: np.ndarray,
        rows: np.ndarray,
        signs: np.ndarray,
    ) -> JamResult:
        one, two = self.partition.group_one, self.partition.group_two
        constraints = constraint_matrix(kinematics, self.modes, self.plane)
        kinematic_condition = equilibrated_condition(constraints[:, one])
        if kinematic_condition > self.tolerances.singular_condition:
            self._refuse_if_planar(kinematics)
            labels = [self.partition.coordinate_labels[i] for i in one]
            where = weakest_entries(constraints[:, one], labels, "right")
            detail = (
                f"A_I is singular (condition {kinematic_condition:.3g}): the planned velocities "
                f"do not determine {', '.join(where)}"
            )
            return self._not_stable(StabilityFailure(1, where, detail), Conditioning(kinematic_condition))
        velocity = np.zeros(self.model.nv)
        velocity[two] = v_two
        velocity[one] = -np.linalg.solve(constraints[:, one], constraints[:, two] @ v_two)
        directions = sliding_directions(
            kinematics, velocity, self.modes, self.contact_names, self.tolerances.slip
        )
        wrench = wrench_matrix(kinematics, self.modes, self.mu, directions, self.plane)
        static_condition = equilibrated_condition(wrench[one])
        conditioning = Conditioning(kinematic_condition, static_condition)
        if static_condition > self.tolerances.singular_condition:
            where = weakest_entries(wrench[one], self.intensity_labels, "right")
            detail = (
                f"Phi_I is singular (condition {static_condition:.3g}): the intensities "
                f"{', '.join(where)} are not determined by the applied efforts"
            )
            return self._not_stable(
                StabilityFailure(2, where, detail), conditioning, velocity, directions
            )
        gravity = pin.computeGeneralizedGravity(self.model, self.data, q)
        conversion = conversion_columns(kinematics, self.modes, self.mu, directions, self.planar)
        solved = np.linalg.solve(
            wrench[one], np.column_stack([gravity[one] - tau_one, conversion[one]])
        )
        intensities = solved[:, 0]
        efforts = gravity[two] - wrench[two] @ intensities
        values, scale = jamming_matrix(wrench, conversion, solved[:, 1:], rows, signs)
        matrix = JammingMatrix(
            values,
            tuple(self.partition.coordinate_labels[i] for i in rows),
            self.column_labels,
            0 if self.planar else len(self.sliding_names),
            np.maximum(np.linalg.norm(values, axis=1), np.maximum(self.tolerances.zero_row * scale, 1e-300)),
        )
        failure = cone_failures(
            intensities, self.modes, self.mu, self.contact_names, self.planar, self.tolerances.cone
        )
        common = dict(
            contact_names=self.contact_names,
            velocity=velocity,
            sliding_directions=directions,
            intensities=intensities,
            intensity_labels=self.intensity_labels,
            position_efforts=efforts,
            jamming_matrix=matrix,
            conditioning=conditioning,
            tolerances=self.tolerances,
        )
        if failure is not None:
            return JamResult(
                Verdict.NOT_STABLE, failure, margin=np.nan, witness=None, certificate=None,
                proof_value=np.nan, method="stability", solver_status=None, **common,
            )
        decision = decide(matrix.normalized, matrix.n_y, self.tolerances)
        certificate = None
        if decision.certificate is not None:
            weights = decision.certificate / matrix.row_scale
            certificate = weights / weights.sum()
        return JamResult(
            decision.verdict, None, margin=decision.margin, witness=decision.witness,
            certificate=certificate, proof_value=decision.proof_value, method=decision.method,
            solver_status=decision.solver_status, **common,
        )

    def _not_stable(
        self,
        failure: StabilityFailure,
        conditioning: Conditioning,
        velocity: np.ndarray | None = None,
        directions: np.ndarray | None = None,
    ) -> JamResult:
        return JamResult(
            Verdict.NOT_STABLE,
            failure,
            self.contact_names,
            np.full(self.model.nv, np.nan) if velocity is None else velocity,
            directions,
            None,
            self.intensity_labels,
            None,
            None,
            np.nan,
            None,
            None,
            np.nan,
            "stability",
            None,
            conditioning,
            self.tolerances,
        )

    def _refuse_if_planar(self, kinematics: ContactKinematics) -> None:
        if self.planar:
            return
        direction = detect_planar(kinematics)
        if direction is not None:
            raise PlanarSystemError(
                "the contacts move and push only in a plane with world normal "
                f"{np.round(direction, 12).tolist()}, so a 3D analysis cannot be first-order "
                "stable; pass plane= to JamAnalyzer for a planar analysis",
                direction,
            )

    def _configuration(self, q: Sequence[float] | np.ndarray) -> np.ndarray:
        q = finite_vector(q, self.model.nq, "q")
        if not pin.isNormalized(self.model, q, 1e-9):
            raise InputError(
                "q", "is not normalized (a free-flyer quaternion or planar cos/sin pair is not unit)"
            )
        return q

    def _values(self, values: JointValues, role: Role, what: str) -> np.ndarray:
        """Per-coordinate values for group II (``role`` position) or group I."""
        indices = self.partition.group_two if role is Role.POSITION else self.partition.group_one
        if not isinstance(values, Mapping):
            return finite_vector(values, len(indices), what)
        wanted = (
            {Role.POSITION} if role is Role.POSITION else {Role.PASSIVE, Role.EFFORT}
        )
        names = [n for n, r in self.partition.joint_roles.items() if r in wanted]
        for name in values:
            if name not in names:
                raise UnknownNameError(
                    f"{'position-controlled' if role is Role.POSITION else 'passive or effort'} joint",
                    name,
                    names,
                    what,
                )
        if role is Role.POSITION:
            missing = [n for n in names if n not in values]
            if missing:
                raise InputError(
                    what, f"no planned velocity for position-controlled joints {missing} (give 0 for a held joint)"
                )
        full = np.zeros(self.model.nv)
        for name, value in values.items():
            joint = self.model.joints[self.model.getJointId(name)]
            full[joint.idx_v : joint.idx_v + joint.nv] = finite_vector(
                np.atleast_1d(np.asarray(value, dtype=float)), joint.nv, f"{what}[{name!r}]"
            )
        return full[indices]

    def _jammed_rows(
        self, v_two: np.ndarray, jammed: Sequence[str] | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Velocity indices of the jammed coordinates (E_J) and their signs (X)."""
        two = self.partition.group_two
        if jammed is None:
            keep = v_two != 0.0
            if not np.any(keep):
                raise InputError("v_plan", "no position-controlled joint moves: nothing can jam")
        else:
            names = self.partition.joints_with_role(Role.POSITION)
            keep = np.zeros(len(two), dtype=bool)
            for name in jammed:
                if name not in names:
                    raise UnknownNameError("position-controlled joint", name, names, "jammed")
                joint = self.model.joints[self.model.getJointId(name)]
                keep |= (two >= joint.idx_v) & (two < joint.idx_v + joint.nv)
            still = [self.position_labels[i] for i in np.flatnonzero(keep & (v_two == 0.0))]
            if still:
                raise InputError(
                    "jammed", f"joints {still} have zero planned velocity, so their error has no sign"
                )
            if not np.any(keep):
                raise InputError("jammed", "names no joint")
        return two[keep], np.sign(v_two[keep])


def _with_time(result: JamResult, seconds: float) -> JamResult:
    from dataclasses import replace

    return replace(result, seconds=seconds)
