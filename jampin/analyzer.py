"""``JamAnalyzer``: the jamming test of Theorem 1 on a Pinocchio model."""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from .batch import BatchResult
from .certificate import MarginPrograms, decide_batch
from .contact import ContactSource, Mode, bind_all
from .inputs import CoordinateValues, check_model, finite_vector, numeric_array
from .failures import nonfinite_failure, weakest_entries
from .exceptions import InputError, NoSlipError, PlanarSystemError, RoleError, UnknownNameError
from .jamming_matrix import rounding_rows, row_norms, stacked_jamming
from .kinematics import ContactKinematics, KinematicsPlan, as_slice, normalization_error
from .patch import all_face_states, centres_of_pressure, face_of, placed_patches, refuse_planar_polygons, spinning_faces
from .result import JamResult
from .roles import Role, partition_roles
from .constraints import (
    detect_planar,
    planar_error,
    row_vectors,
    stacked_constraints,
    stacked_planar_violations,
    stacked_slip,
)
from .equilibration import equilibrated_solve, equilibration
from .frames import plane_normal
from .layout import ContactLayout
from .stability import StabilityFailure, stacked_cones
from .statics import stacked_wrenches
from .tolerances import Tolerances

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
        self.contact_names = tuple(n for c in self.bound_contacts for n in c.names)
        self.modes = tuple(m for c in self.bound_contacts for m in c.modes)
        self.mu = np.concatenate([c.mu for c in self.bound_contacts])
        self.layout = ContactLayout.build(self.modes, self.mu, self.planar, placed_patches(self.bound_contacts))
        if self.planar:
            refuse_planar_polygons(self.layout)
        self.intensity_labels = self.layout.intensity_labels(self.contact_names)
        self.sliding_names = tuple(
            n for n, m in zip(self.contact_names, self.modes) if m is Mode.SLIDING
        )
        self._check_counts()
        labels = self.partition.coordinate_labels
        self.position_labels = tuple(labels[i] for i in self.partition.group_two)
        self.column_labels = tuple(
            [] if self.planar else [f"{n}:y" for n in self.sliding_names]
        ) + tuple(f"{n}:z" for n in self.sliding_names)
        self.kinematics_plan = KinematicsPlan(model, contacts, self.bound_contacts)
        self.margin_programs = MarginPrograms()
        self._one = as_slice(self.partition.group_one)
        self._two = as_slice(self.partition.group_two)
        self._read = CoordinateValues(model, self.partition)
        self._jammed_cache: dict[tuple, np.ndarray] = {}  # names -> E_J, see _named_jammed
        self._jammed_labels: dict[bytes, tuple[str, ...]] = {}  # E_J bytes -> row labels

    def _row_labels(self, jammed: np.ndarray) -> tuple[str, ...]:
        """Labels of the jammed group-II coordinates, for E_J as a (n_II,) bool mask."""
        key = jammed.tobytes()
        labels = self._jammed_labels.get(key)
        if labels is None:
            coordinates = self.partition.coordinate_labels
            labels = tuple(coordinates[c] for c in self.partition.group_two[jammed])
            if len(self._jammed_labels) < 256:
                self._jammed_labels[key] = labels
        return labels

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
        v_two = self._read.one(v_plan, Role.POSITION, "v_plan")
        tau_one = np.zeros(len(self.partition.group_one)) if tau is None else self._read.one(
            tau, Role.EFFORT, "tau"
        )
        keep = self._jammed_mask(v_two, jammed)
        batch = self._analyze_stack(q[None], v_two[None], tau_one[None], keep[None], False)
        batch.seconds = time.perf_counter() - start
        result = batch.result(0)
        return result

    def analyze_batch(
        self,
        q: np.ndarray,
        v_plan: np.ndarray | Mapping[str, float | np.ndarray],
        tau: np.ndarray | Mapping[str, float | np.ndarray] | None = None,
        jammed: Sequence[str] | None = None,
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
            jammed: names of the jammed position-controlled joints (the same for
                every configuration); default: the moving ones, per configuration.

        Returns:
            A :class:`jampin.batch.BatchResult` (arrays; ``.result(i)`` gives a JamResult).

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
        keep = self._stacked_jammed(v_two, jammed)
        batch = self._analyze_stack(qs, v_two, tau_one, keep, True)
        batch.seconds = time.perf_counter() - start
        return batch

    def analyze_points(self, points: Sequence[object]) -> BatchResult:
        """Analyse plan points (each with ``q, v_plan, tau, jammed`` as for :meth:`analyze`).

        Each point is validated exactly as :meth:`analyze` validates it; the
        analysis is batched. Errors are raised for the first point (in order)
        that has one, as a loop over :meth:`analyze` would.
        """
        start = time.perf_counter()
        qs, v_two, tau_one, keep = [], [], [], []
        failure: Exception | None = None
        for i, point in enumerate(_iterable(points, "points")):
            try:
                if not all(hasattr(point, name) for name in ("q", "v_plan", "tau", "jammed")):
                    raise InputError(f"points[{i}]", f"expected a plan point (q, v_plan, tau, jammed), got {point!r}")
                q = self._configuration(point.q)
                v = self._read.one(point.v_plan, Role.POSITION, "v_plan")
                tau = np.zeros(len(self.partition.group_one)) if point.tau is None else self._read.one(
                    point.tau, Role.EFFORT, "tau"
                )
                jam = self._jammed_mask(v, point.jammed)
            except Exception as error:  # raised after the points before it
                failure = _noted(error, i)
                break
            qs.append(q), v_two.append(v), tau_one.append(tau), keep.append(jam)
        nq, n_two, n_one = self.model.nq, len(self.partition.group_two), len(self.partition.group_one)
        batch = self._analyze_stack(
            np.array(qs).reshape(-1, nq),
            np.array(v_two).reshape(-1, n_two),
            np.array(tau_one).reshape(-1, n_one),
            np.array(keep, dtype=bool).reshape(-1, n_two),
            False,
            noted=True,
        )
        if failure is not None:
            raise failure
        batch.seconds = time.perf_counter() - start
        return batch

    @np.errstate(divide="ignore", invalid="ignore", over="ignore")  # non-finite data is refused, not warned about
    def _analyze_stack(
        self,
        qs: np.ndarray,
        v_two: np.ndarray,
        tau_one: np.ndarray,
        keep: np.ndarray,
        check_q: bool,
        noted: bool | None = None,
    ) -> BatchResult:
        """The analysis of Theorem 1 on a stack of B configurations (docs/theory.md §3–5).

        Args:
            qs: configurations, (B, nq). v_two: planned group-II velocities, (B, n_II).
            tau_one: group-I efforts, (B, n_I). keep: jammed group-II coordinates, (B, n_II).
            check_q: check that each q is normalized (a single analysis did already).
        """
        one, two = self._one, self._two  # slices where the groups are contiguous (views, no copies)
        layout, tolerances, threshold = self.layout, self.tolerances, self.tolerances.singular_condition
        count, m = len(qs), layout.rows
        out = BatchResult(self, count, keep)
        kinematics = self.kinematics_plan.evaluate(self.model, self.data, qs, check_q)
        errors = dict(kinematics.errors)
        out.touching = kinematics.touching
        idx = np.arange(count)
        put: slice | np.ndarray = slice(None)  # rows of `out` being computed: all, until some drop out
        jac, normals = kinematics.jacobians, kinematics.normals
        gravity, v_two, tau_one, keep = kinematics.gravity, v_two, tau_one, keep
        if self.planar:
            bad = stacked_planar_violations(normals, jac, self.plane)
            if bad.any():
                for i in np.flatnonzero(bad.any(axis=1)):
                    if int(i) not in errors:
                        name = self.contact_names[int(np.argmax(bad[i]))]
                        errors[int(i)] = (0, planar_error(name, self.plane))
        if errors:
            alive = np.ones(count, dtype=bool)
            alive[list(errors)] = False
            idx, jac, normals = idx[alive], jac[alive], normals[alive]
            put = idx
            gravity, v_two, tau_one, keep = gravity[alive], v_two[alive], tau_one[alive], keep[alive]
        # Condition 1: A_I square and invertible; v_I = −A_I⁻¹ A_II v_II.
        directions = row_vectors(normals, layout, self.plane, kinematics.points[idx] if layout.transverse else None)
        constraints = stacked_constraints(jac, directions, layout)
        a_one = constraints[:, :, one]
        rhs = constraints[:, :, two] @ v_two[:, :, None]
        # Each group-I coordinate's natural size: its largest effect at a contact, max_k ‖D_k[:, j]‖.
        column_norms = np.sqrt((jac * jac).sum(axis=-2))  # ‖D_k[:, j]‖, (B, k, nv)
        reach = column_norms.max(axis=1)[:, one]
        solved, kinematic_condition, singular = equilibrated_solve(a_one, rhs, threshold, reach, "columns")
        out.conditioning[put, 0] = kinematic_condition
        ill = singular.copy()  # the derived v_I is named only where A_I is regular
        singular |= ~np.isfinite(solved).all(axis=(1, 2))  # also non-finite A, D or v_I: never decided
        if singular.any():
            labels = [self.partition.coordinate_labels[c] for c in self.partition.group_one]
            for j in np.flatnonzero(singular):
                i = int(idx[j])
                failure = nonfinite_failure(1, [
                    ("contact kinematics (D, n)", np.concatenate([jac[j], normals[j][..., None]], axis=2),
                     self.contact_names),
                ] + ([] if ill[j] else [("velocity v_I", solved[j], labels)]))
                if failure is not None:
                    out.fail(i, failure)
                    continue
                try:
                    self._refuse_if_planar(ContactKinematics(kinematics.points[i], normals[j], jac[j]))
                except PlanarSystemError as error:
                    errors[i] = (0, error)
                    continue
                where = weakest_entries(a_one[j], labels, "right")
                detail = (
                    f"A_I is singular (condition {kinematic_condition[j]:.3g}): the planned "
                    f"velocities do not determine {', '.join(where)}"
                )
                out.fail(i, StabilityFailure(1, where, detail))
            ok = ~singular
            idx, jac, normals, directions, reach = idx[ok], jac[ok], normals[ok], directions[ok], reach[ok]
            column_norms = column_norms[ok]
            put = idx
            solved = solved[ok]
            gravity, v_two, tau_one, keep = gravity[ok], v_two[ok], tau_one[ok], keep[ok]
        velocity = np.empty((len(idx), self.model.nv))
        velocity[:, two] = v_two
        velocity[:, one] = -solved[..., 0]
        slip, stuck, speed, scale = stacked_slip(jac, normals, velocity, layout, tolerances.slip, column_norms)
        stuck |= ~(np.isfinite(speed) & np.isfinite(scale))  # an overflowing slip is never decided
        if stuck.any():
            for j in np.flatnonzero(stuck.any(axis=1)):
                speeds = np.stack([speed[j], scale[j]], axis=1)
                failure = nonfinite_failure(1, [("slip speed and speed scale", speeds, self.sliding_names)])
                if failure is not None:
                    out.fail(int(idx[j]), failure)
                    continue
                first = int(np.argmax(stuck[j]))
                name = face_of(layout, int(layout.sliding[first])) or self.contact_names[layout.sliding[first]]
                errors[int(idx[j])] = (0, NoSlipError(name, float(speed[j, first]), float(scale[j, first])))
            ok = ~stuck.any(axis=1)
            idx, jac, normals, directions, reach = idx[ok], jac[ok], normals[ok], directions[ok], reach[ok]
            put = idx
            velocity, slip, speed, scale = velocity[ok], slip[ok], speed[ok], scale[ok]
            gravity, v_two, tau_one, keep = gravity[ok], v_two[ok], tau_one[ok], keep[ok]
        if layout.patches:
            spinning = spinning_faces(layout, slip, speed, scale, tolerances.slip)
            if spinning:
                for j, error in spinning.items():
                    errors[int(idx[j])] = (0, error)
                ok = np.ones(len(idx), dtype=bool)
                ok[list(spinning)] = False
                idx, jac, normals, directions, reach = idx[ok], jac[ok], normals[ok], directions[ok], reach[ok]
                put = idx
                velocity, slip = velocity[ok], slip[ok]
                gravity, v_two, tau_one, keep = gravity[ok], v_two[ok], tau_one[ok], keep[ok]
        out.velocity[put] = velocity
        out.slip[put] = slip
        # Condition 2: Φ_I invertible; c = Φ_I⁻¹ (g_I − τ_I); then X E_J M (eq. 9) over all group-II rows.
        wrenches = stacked_wrenches(jac, directions, normals, slip, layout, difference=True)
        phi_one, phi_two = wrenches[:, one, :m], wrenches[:, two, :m]
        rhs = wrenches[:, one, m - 1 :].copy()  # (a view when `one` is a slice)
        rhs[..., 0] = gravity[:, one] - tau_one
        solved, static_condition, singular = equilibrated_solve(phi_one, rhs, threshold, reach, "rows")
        intensities = solved[..., 0]
        efforts = gravity[:, two] - (phi_two @ intensities[..., None])[..., 0]
        _, intensity_scale = equilibration(phi_one, reach, "rows")
        signs = np.sign(v_two) * keep  # rows outside E_J are masked (zero)
        values, size = stacked_jamming(phi_two, wrenches[:, two, m:], solved[..., 1:], signs, intensity_scale)
        values = np.where(keep[..., None], values, 0.0)  # 0 · inf would be NaN outside E_J
        data = (gravity, intensities, efforts, values)
        ill = singular.copy()  # the derived c, τ_II and X E_J M are named only where Φ_I is regular
        singular |= ~np.logical_and.reduce([np.isfinite(a).all(axis=tuple(range(1, a.ndim))) for a in data])
        out.conditioning[put, 1] = static_condition
        if singular.any():
            coordinates = self.partition.coordinate_labels
            for j in np.flatnonzero(singular):
                failure = nonfinite_failure(2, [
                    ("wrench matrix Phi_I", phi_one[j], [coordinates[c] for c in self.partition.group_one]),
                    ("generalized gravity g(q)", gravity[j], coordinates),
                ] + ([] if ill[j] else [
                    ("contact intensities c", intensities[j], self.intensity_labels),
                    ("efforts tau_II", efforts[j], self.position_labels),
                    ("jamming matrix X E_J M", values[j], self.position_labels),
                ]))
                if failure is None:
                    where = weakest_entries(phi_one[j], self.intensity_labels, "right")
                    failure = StabilityFailure(2, where, (
                        f"Phi_I is singular (condition {static_condition[j]:.3g}): the intensities "
                        f"{', '.join(where)} are not determined by the applied efforts"
                    ))
                out.fail(int(idx[j]), failure)
            ok = ~singular
            idx, static_condition, intensities, efforts = idx[ok], static_condition[ok], intensities[ok], efforts[ok]
            values, size, keep = values[ok], size[ok], keep[ok]
            put = idx
        faces = ()
        if layout.patches:
            points, face_normals = kinematics.points[idx], kinematics.normals[idx]
            faces = all_face_states(layout, points, face_normals, row_vectors(face_normals, layout, self.plane, points))
        reported = layout.reported(intensities, faces)
        out.intensities[put], out.efforts[put] = reported, efforts
        if layout.patches:
            out.centres[put] = centres_of_pressure(layout, reported, faces)
        norms = row_norms(values)
        # Rows of unknown sign are left out of the decision (see decide_batch).
        condition = np.maximum(static_condition, out.conditioning[idx, 0])
        noise = keep & rounding_rows(norms, size, condition, tolerances.zero_row)
        row_scale = np.where(norms > 0.0, norms, 1.0)
        out.values[put], out.row_scale[put] = values, row_scale
        # Condition 3, then the decision with proof.
        pulls, outside = stacked_cones(intensities, layout, tolerances.cone, faces)
        cone_bad = (pulls | outside).any(axis=1)
        out.pulls[put], out.outside[put] = pulls, outside
        if cone_bad.any():
            out.failed[idx[cone_bad]] = 3
            ok = ~cone_bad
            idx, values, row_scale, keep, noise = idx[ok], values[ok], row_scale[ok], keep[ok], noise[ok]
            put = idx
        if len(idx):
            normalized = values / row_scale[..., None]
            decision = decide_batch(normalized, keep, out.n_y, tolerances, self.margin_programs, noise)
            out.decided(put, decision, row_scale)
        if errors:
            first = min(errors)
            note = check_q if noted is None else noted
            raise _noted(errors[first][1], first if note else None)
        return out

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
            raise normalization_error(self.model, q)
        return q

    def _jammed_mask(self, v_two: np.ndarray, jammed: Sequence[str] | None) -> np.ndarray:
        """Which group-II coordinates are jammed (E_J), shape (n_II,) bool."""
        keep = self._stacked_jammed(v_two[None], jammed, batch=False)
        return keep if keep.ndim == 1 else keep[0]

    def _stacked_jammed(
        self, v_two: np.ndarray, jammed: Sequence[str] | None, batch: bool = True
    ) -> np.ndarray:
        """Jammed group-II coordinates per configuration, shape (B, n_II) bool.

        With ``batch`` False (one configuration) a named E_J comes back as shape (n_II,).
        """
        if jammed is None:
            # Moving: faster than 1e-12 of the plan's fastest coordinate, so that rates at
            # rounding level (e.g. from inverse kinematics) neither jam nor give X a sign.
            speed = np.abs(v_two)
            keep = speed > 1e-12 * speed.max(axis=1, keepdims=True)
            idle = ~keep.any(axis=1)
            if idle.any():
                raise _noted(
                    InputError("v_plan", "no position-controlled joint moves: nothing can jam"),
                    int(np.argmax(idle)) if batch else None,
                )
            return keep
        if isinstance(jammed, str):
            raise InputError("jammed", f"expected a list of joint names, got the string {jammed!r}")
        named = self._named_jammed(jammed)
        still = named & (np.abs(v_two) <= 1e-12 * np.abs(v_two).max(axis=-1, keepdims=True))  # held
        if still.any():
            row = int(np.argmax(still.any(axis=1)))
            labels = [self.position_labels[i] for i in np.flatnonzero(still[row])]
            raise _noted(
                InputError(
                    "jammed", f"joints {labels} have zero planned velocity, so their error has no sign"
                ),
                row if batch else None,
            )
        if not named.any():
            raise InputError("jammed", "names no joint")
        return np.broadcast_to(named, v_two.shape) if batch else named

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




def _iterable(values: object, what: str) -> object:
    try:
        iter(values)
    except TypeError:
        raise InputError(what, f"expected a sequence, got {values!r}") from None
    return values


def _noted(error: Exception, configuration: int | None) -> Exception:
    """``error``, with a note naming the batch configuration it is about (if any)."""
    if configuration is not None and hasattr(error, "add_note"):
        error.add_note(f"(in configuration {configuration} of the batch)")
    return error
