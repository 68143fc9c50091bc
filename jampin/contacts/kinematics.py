"""Contact kinematics: relative-velocity Jacobians at the contact points.

For a contact between bodies A and B at world point p, ``D = J_B(p) − J_A(p)``,
shape (3, nv), where ``J_X(p)`` maps the generalized velocity v to the world
velocity of the material point of body X at p (docs/theory.md §2). ``D v`` is the
velocity of B relative to A; ``Dᵀ f`` is the generalized force of a force f
on B at p (and −f on A).

One formula, :class:`KinematicsPlan`, for a stack of configurations
(:meth:`KinematicsPlan.at` and :func:`contact_kinematics` are its view at one
configuration). Pinocchio runs once per configuration (``computeJointJacobians``,
``computeGeneralizedGravity``, the joint placements the contacts need);
everything after it (point shifts, ``D = ΔJ_lin − [p]× ΔJ_ang``, contact
placements of rigid contacts) is stacked numpy. ``getJointJacobian(j, WORLD)``
is the columns of ``data.J`` of the joints supporting j, so ``J_B − J_A`` is
``data.J`` times a signed column mask fixed per contact.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from jampin.contacts.contact import BoundContacts, RigidPlacement, off_face_error
from jampin.exceptions import InputError
from jampin.tolerances import NORMALIZED_Q

# skew(p) = p @ SKEW, reshaped to (3, 3): skew(p)_{ij} = −ε_{ijk} p_k.
SKEW = np.zeros((3, 9))
for _i, _j, _k, _s in [(0, 1, 2, -1), (0, 2, 1, 1), (1, 0, 2, 1), (1, 2, 0, -1), (2, 0, 1, -1), (2, 1, 0, 1)]:
    SKEW[_k, 3 * _i + _j] = _s


@dataclass(frozen=True)
class ContactKinematics:
    """Where the contacts are at one configuration and how they move.

    Attributes:
        points: contact points in world coordinates [m], shape (k, 3).
        normals: unit normals in world coordinates (force direction on B), shape (k, 3).
        jacobians: relative-velocity Jacobians D, shape (k, 3, nv); columns of
            revolute coordinates in [m/rad], of prismatic ones dimensionless.
    """

    points: np.ndarray
    normals: np.ndarray
    jacobians: np.ndarray


@dataclass(frozen=True)
class KinematicsBatch:
    """Contact kinematics and gravity at a stack of B configurations.

    Attributes:
        points: contact points [m], world, shape (B, k, 3).
        normals: unit normals, world, shape (B, k, 3).
        jacobians: relative-velocity Jacobians D, shape (B, k, 3, nv).
        gravity: generalized gravity g(q) [N or N·m], shape (B, nv).
        errors: configuration index -> (contact index, error) of the first contact
            (in contact order) whose location failed there; those rows are garbage.
        touching: configuration index -> undeclared collision pairs touching there
            (``BoundContacts.touching``), for the configurations that have some.
    """

    points: np.ndarray
    normals: np.ndarray
    jacobians: np.ndarray
    gravity: np.ndarray
    errors: dict[int, tuple[int, Exception]]
    touching: dict[int, tuple[str, ...]] = field(default_factory=dict)


def point_jacobian(model: pin.Model, data: pin.Data, joint: int, point: np.ndarray) -> np.ndarray:
    """Jacobian of the world velocity of the point of ``joint``'s body at ``point`` [m], world.

    The formula of the contact Jacobians (:func:`shifted_jacobians`) for one
    body. Needs ``pin.computeJointJacobians`` to have run on ``data``. The
    universe (joint 0) does not move. Returns shape (3, nv).
    """
    if joint == 0:
        return np.zeros((3, model.nv))
    world = pin.getJointJacobian(model, data, joint, pin.ReferenceFrame.WORLD)  # data.J on joint's support
    return shifted_jacobians(world[None], np.ones((1, model.nv)), np.asarray(point, dtype=float)[None, None])[0, 0]


def contact_kinematics(
    model: pin.Model, data: pin.Data, q: np.ndarray, contacts: Sequence[BoundContacts]
) -> ContactKinematics:
    """Points, normals and Jacobians D of all contacts at ``q``: :class:`KinematicsPlan` on a stack of one.

    For contacts an analyzer holds, ``analyzer.kinematics_plan.at(...)`` saves
    building the plan. Raises the error of the first contact that cannot be placed.
    """
    return KinematicsPlan(model, contacts).at(model, data, q)


def support_masks(model: pin.Model, contacts: Sequence[BoundContacts]) -> np.ndarray:
    """Signed column masks ``S_B − S_A`` per contact, shape (k, nv).

    ``S_j[c] = 1`` when velocity column c belongs to a joint supporting joint j
    (the columns ``getJointJacobian(j)`` keeps); the universe has none.
    """
    joints_a = [j for source in contacts for j in source.joint_a]
    joints_b = [j for source in contacts for j in source.joint_b]
    table = _supports(model)
    return table[joints_b] - table[joints_a]


def _supports(model: pin.Model) -> np.ndarray:
    """``S_j`` of every joint j, shape (njoints, nv): its parent's columns and its own."""
    parents, idx_vs, nvs = list(model.parents), list(model.idx_vs), list(model.nvs)
    table = np.zeros((model.njoints, model.nv))
    for j in range(1, model.njoints):
        table[j] = table[parents[j]]
        table[j, idx_vs[j] : idx_vs[j] + nvs[j]] = 1.0
    return table


def shifted_jacobians(world: np.ndarray, masks: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Relative point Jacobians ``D = ΔJ_lin − [p]× ΔJ_ang``, shape (B, k, 3, nv).

    Args:
        world: ``data.J`` (world-frame joint Jacobians) per configuration, shape (B, 6, nv).
        masks: signed support masks, shape (k, nv) (see :func:`support_masks`).
        points: contact points [m], shape (B, k, 3).
    """
    delta = world[:, None] * masks[None, :, None, :]
    skew = (points @ SKEW).reshape(points.shape[:-1] + (3, 3))
    return delta[:, :, :3] - skew @ delta[:, :, 3:]


class DataReferences:
    """References into a ``pin.Data`` that Pinocchio updates in place: ``(slot, data.oMi[joint])``
    of every slot and a view of ``data.J`` (6, nv), so that reading them per configuration costs
    no lookup. Made on first use for each Data; a copy or a pickle drops them (a copied
    reference would be a copy of the placement, no longer updated), and they are made again
    for the Data then in use.

    Args:
        slots: ``(slot, joint)`` pairs.
    """

    def __init__(self, slots: tuple[tuple[int, int], ...]) -> None:
        self.slots = slots
        self._data: pin.Data | None = None
        self._placements: tuple[tuple[int, pin.SE3], ...] = ()
        self._jacobian: np.ndarray | None = None

    def of(self, data: pin.Data) -> tuple[tuple[tuple[int, pin.SE3], ...], np.ndarray]:
        """The slots' placements and the Jacobian view of ``data``."""
        if self._data is not data:
            self._placements = tuple((slot, data.oMi[joint]) for slot, joint in self.slots)
            self._jacobian, self._data = data.J, data
        return self._placements, self._jacobian

    def __getstate__(self) -> dict:
        return {"slots": self.slots, "_data": None, "_placements": (), "_jacobian": None}


class KinematicsPlan:
    """Precomputed index arrays to evaluate contact kinematics over a stack of q.

    Contacts that carry their rigid placement (:class:`jampin.contacts.contact.RigidPlacement`,
    e.g. :class:`jampin.contacts.contact.Contact` and
    :class:`jampin.contacts.contact.VertexFaceContact`) are placed by stacked
    numpy from the joint placements ``data.oMi``; any other source (geometry
    contacts) has its ``locate(data)`` called per configuration. Both give the
    points and normals the source's own ``locate`` gives (tested).

    Args:
        model: the analyzer's model.
        bound: the contact sources bound to ``model``, in the analyzer's order.
    """

    def __init__(self, model: pin.Model, bound: Sequence[BoundContacts]) -> None:
        self.nv = model.nv
        self.masks = support_masks(model, bound)
        self.k = len(self.masks)
        slots: dict[int, int] = {0: 0}  # joint -> slot in the placement stack; slot 0 = universe
        rigid: list[tuple[int, RigidPlacement, str]] = []  # (point, placement, name)
        generic = []
        start = 0
        for contacts in bound:
            part = slice(start, start + len(contacts))
            start += len(contacts)
            if contacts.placements:
                rigid += [(part.start + i, placed, name) for i, (placed, name)
                          in enumerate(zip(contacts.placements, contacts.names))]
            else:
                generic.append((part, contacts))
        for _, placed, _ in rigid:
            slots.setdefault(placed.point_joint, len(slots))
            slots.setdefault(placed.normal_joint, len(slots))
        self.slot_joints = tuple(j for j, _ in sorted(slots.items(), key=lambda kv: kv[1]) if j != 0)
        self.generic = tuple(generic)
        self.slots = tuple(enumerate(self.slot_joints, start=1))  # (slot, joint)
        self.references = DataReferences(self.slots)
        self.rigid_index = np.array([k for k, _, _ in rigid], dtype=int)
        self.all_rigid = len(rigid) == self.k and np.array_equal(self.rigid_index, np.arange(self.k))
        entries = [placed for _, placed, _ in rigid]
        checked = [i for i, e in enumerate(entries) if e.face_point is not None]
        # One table of local homogeneous vectors, placed by one stacked product:
        # the points (w = 1), the normals (w = 0), then the checked face points (w = 1).
        self.frame_slot = np.array(
            [slots[e.point_joint] for e in entries] + [slots[e.normal_joint] for e in entries]
            + [slots[entries[i].normal_joint] for i in checked],
            dtype=int,
        )
        self.local = np.array(
            [[*e.point, 1.0] for e in entries] + [[*e.normal, 0.0] for e in entries]
            + [[*entries[i].face_point, 1.0] for i in checked]
        ).reshape(-1, 4, 1)
        self.checked = np.array(checked, dtype=int)
        # Where the checked vertices and their faces' normals sit in the placed table.
        self._checked_points = as_slice(self.checked)
        self._checked_normals = as_slice(len(rigid) + self.checked)
        self.tolerance = np.array([entries[i].tolerance for i in checked])
        self.checked_names = tuple(rigid[i][2] for i in checked)

    def evaluate(
        self, model: pin.Model, data: pin.Data, qs: np.ndarray, check_q: bool = False
    ) -> KinematicsBatch:
        """Kinematics, contact placements and gravity at every row of ``qs`` (B, nq).

        Pinocchio runs per configuration; the contact geometry is stacked.
        ``data`` is left holding the kinematics of the last configuration.
        With ``check_q`` a q that is not normalized is recorded as an error.
        """
        count = len(qs)
        world = np.empty((count, 6, self.nv))
        gravity = np.empty((count, self.nv))
        placements = np.empty((count, len(self.slot_joints) + 1, 4, 4))
        placements[:, 0] = _EYE4
        errors: dict[int, tuple[int, Exception]] = {}
        touching: dict[int, tuple[str, ...]] = {}
        slot_placements, jacobian = self.references.of(data)
        generic = self.generic
        if generic:
            points = np.empty((count, self.k, 3))
            normals = np.empty((count, self.k, 3))
        compute_jacobians, compute_gravity = pin.computeJointJacobians, pin.computeGeneralizedGravity
        recorders = _recorders(generic, count)
        records = None if recorders is None else [r for recorder in recorders for r in recorder.records()]
        for i in range(count):
            q = qs[i]
            if check_q and not pin.isNormalized(model, q, NORMALIZED_Q):
                errors[i] = (-1, normalization_error(model, q, f"q[{i}]"))
                world[i] = 0.0
                gravity[i] = 0.0
                placements[i, 1:] = _EYE4
                continue
            gravity[i] = compute_gravity(model, data, q)
            compute_jacobians(model, data, q)
            world[i] = jacobian
            placed = placements[i]
            for slot, placement in slot_placements:
                placed[slot] = placement.homogeneous
            if records is not None:
                for record in records:
                    record(i, data)
                continue
            for part, contacts in generic:
                _locate(i, part, contacts, data, points, normals, errors, touching)
        if recorders is not None:
            self._finish(model, data, qs, recorders, points, normals, errors, touching)
        if len(self.rigid_index):
            placed = (placements[:, self.frame_slot] @ self.local)[..., :3, 0]
            r = len(self.rigid_index)
            if self.all_rigid:
                points, normals = placed[:, :r], placed[:, r : 2 * r]
            else:
                points[:, self.rigid_index], normals[:, self.rigid_index] = placed[:, :r], placed[:, r : 2 * r]
            if len(self.checked):
                self._check_faces(placed, r, errors)
        jacobians = shifted_jacobians(world, self.masks, points)
        return KinematicsBatch(points, normals, jacobians, gravity, errors, touching)

    def _finish(self, model, data, qs, recorders, points, normals, errors, touching) -> None:
        """The stacked geometry of every generic source, in source order, as the loop one configuration
        at a time would have it; the configurations a recorder leaves are located one by one (their
        kinematics computed again), and ``data`` is left at the last configuration."""
        redone = False
        for (part, contacts), recorder in zip(self.generic, recorders):
            p, n, found, redo = recorder.finish()
            points[:, part], normals[:, part] = p, n
            for i, pairs in found.items():
                touching[i] = touching.get(i, ()) + pairs
            for i in np.flatnonzero(redo).tolist():
                pin.computeJointJacobians(model, data, qs[i])
                _locate(i, part, contacts, data, points, normals, errors, touching)
                redone = True
        recorded = np.flatnonzero(recorders[0].recorded) if redone else ()
        if len(recorded):  # back to the last configuration the loop computed
            pin.computeGeneralizedGravity(model, data, qs[recorded[-1]])
            pin.computeJointJacobians(model, data, qs[recorded[-1]])
        for table in (errors, touching):  # in configuration order, as the loop fills them
            ordered = sorted(table.items())
            table.clear()
            table.update(ordered)

    def at(self, model: pin.Model, data: pin.Data, q: np.ndarray) -> ContactKinematics:
        """The kinematics at one configuration ``q`` (nq,): :meth:`evaluate` on a stack of one.

        Raises the error of the first contact that cannot be placed there.
        """
        batch = self.evaluate(model, data, np.asarray(q, dtype=float)[None])
        if batch.errors:
            raise batch.errors[0][1]
        return ContactKinematics(batch.points[0], batch.normals[0], batch.jacobians[0])

    def _check_faces(self, placed: np.ndarray, r: int, errors: dict[int, tuple[int, Exception]]) -> None:
        """Record a ContactError where a vertex is off its face by more than its tolerance."""
        checked = self.checked
        offset = placed[:, self._checked_points] - placed[:, 2 * r :]
        distance = (placed[:, self._checked_normals] * offset).sum(axis=-1)
        bad = np.abs(distance) > self.tolerance
        if not bad.any():
            return
        for i, c in zip(*np.nonzero(bad)):
            i, k = int(i), int(self.rigid_index[checked[c]])
            if i in errors and errors[i][0] <= k:
                continue
            name, tolerance = self.checked_names[c], self.tolerance[c]
            errors[i] = k, off_face_error(name, float(distance[i, c]), float(tolerance))


def _recorders(generic: tuple, count: int) -> list | None:
    """One stacked recorder per generic source (``locate.stacked(count)``), or None if a source has none."""
    recorders = []
    for _, contacts in generic:
        stacked = getattr(contacts.locate, "stacked", None)
        recorder = None if stacked is None else stacked(count)
        if recorder is None:
            return None
        recorders.append(recorder)
    return recorders or None


def _locate(i, part, contacts, data, points, normals, errors, touching) -> None:
    """``contacts.locate(data)`` into row i of ``points`` and ``normals``; its error recorded, not raised."""
    try:
        p, n = contacts.locate(data)
        points[i, part], normals[i, part] = p, n
        found = contacts.touching()
        if found:
            touching[i] = touching.get(i, ()) + found
    except Exception as error:  # recorded; raised in configuration order
        if i not in errors:
            errors[i] = (part.start, error)
        points[i, part], normals[i, part] = 0.0, 0.0


_EYE4 = np.eye(4)


def as_slice(index: np.ndarray) -> slice | np.ndarray:
    """``index`` as a slice when it is a contiguous increasing range (a view, no copy), else unchanged."""
    if len(index) and np.array_equal(index, np.arange(index[0], index[0] + len(index))):
        return slice(int(index[0]), int(index[0]) + len(index))
    return index


def normalization_error(model: pin.Model, q: np.ndarray, what: str = "q") -> InputError:
    """The error for a configuration that is not normalized, naming the joints at fault."""
    bad = []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        part = q[joint.idx_q : joint.idx_q + joint.nq]
        if joint.nq != joint.nv and not pin.isNormalized(model, _with(q, joint, pin.neutral(model)), NORMALIZED_Q):
            bad.append(f"{model.names[j]} {np.round(part, 9).tolist()}")
    return InputError(
        what,
        "is not normalized (a free-flyer quaternion or planar cos/sin pair is not unit): "
        + ("; ".join(bad) if bad else "see pinocchio.isNormalized"),
    )


def _with(q: np.ndarray, joint, neutral: np.ndarray) -> np.ndarray:
    """The neutral configuration with ``joint``'s coordinates taken from ``q``."""
    mixed = neutral.copy()
    mixed[joint.idx_q : joint.idx_q + joint.nq] = q[joint.idx_q : joint.idx_q + joint.nq]
    return mixed
