"""Contacts: where two bodies touch, in which mode, with which friction.

A contact source yields, at any configuration, contact points ``p`` and unit
normals ``n`` in world coordinates, the bodies A and B that touch there, the
planned mode (rolling or sliding) and the Coulomb friction coefficient.
``n`` is the direction of the contact force on body B, so it points from A
into B (docs/theory.md §2). Either body may be the universe, never both.

The protocol is two steps, so that names are validated once and the hot path
does no look-ups:

* ``source.bind(model)`` checks every name against the model and returns a
  :class:`BoundContacts`;
* ``bound.locate(data)`` returns the points and normals, shape (k, 3) each,
  from a ``pin.Data`` on which forward kinematics has run (``data.oMi``).

:class:`Contact` (fixed in the world) and :class:`VertexFaceContact` (a point
of one body on a plane of another) are the two explicit sources; contacts
found by coal on collision geometry implement the same protocol.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import Enum
from typing import Protocol, runtime_checkable

import numpy as np
import pinocchio as pin

from jampin.exceptions import ContactError, InputError, UnknownNameError
from jampin.inputs import NOT_NUMBERS, finite_vector, short_repr
from jampin.tolerances import TOUCH, UNIT_LENGTH

UNIVERSE_NAMES = ("universe", "world")


class Mode(str, Enum):
    """Planned contact mode (the paper's §3)."""

    ROLLING = "rolling"
    SLIDING = "sliding"


@dataclass(frozen=True)
class RigidPlacement:
    """Where an explicit contact point and its normal are fixed on their bodies' joints.

    A contact that carries one is placed from the joint placements ``data.oMi``
    alone, by :class:`jampin.contacts.kinematics.KinematicsPlan` (stacked over
    configurations): ``p = oMi[point_joint] · point``, ``n = R(oMi[normal_joint]) · normal``.

    Attributes:
        point_joint: joint the point moves with (0: fixed in the world).
        point: the point in that joint's frame [m], shape (3,).
        normal_joint: joint the normal (the face) moves with (0: the world).
        normal: unit normal in that joint's frame, shape (3,).
        face_point: a point of the face in ``normal_joint``'s frame [m], shape (3,),
            or None; when given, a point farther than ``tolerance`` [m] from the
            face (along n) is an error (:func:`off_face_error`).
        tolerance: allowed distance of the point from the face [m].
    """

    point_joint: int
    point: np.ndarray
    normal_joint: int
    normal: np.ndarray
    face_point: np.ndarray | None = None
    tolerance: float = 0.0


@dataclass(frozen=True)
class BoundContacts:
    """Contact points of one source, resolved against one model.

    Attributes:
        names: one name per contact point.
        joint_a: Pinocchio joint index of body A per point (0 is the universe).
        joint_b: Pinocchio joint index of body B per point.
        modes: planned mode per point.
        mu: Coulomb friction coefficient per point, shape (k,), dimensionless.
        locate: ``locate(data) -> (points, normals)``, each shape (k, 3) in world
            coordinates [m] and unit vectors, from a ``pin.Data`` with forward
            kinematics done.
        touching: ``touching()`` after ``locate``: the pairs of collision objects
            that no contact declares but that touch there (``"A/B"``); a source
            without collision geometry has none.
        patches: the faces among these points (:class:`jampin.contacts.patch.Patch`,
            in point order, each over consecutive points); every other point is a
            point contact.
        placements: one :class:`RigidPlacement` per point when every point is
            fixed on its bodies (``locate`` then gives the same points and
            normals), else empty (``locate`` is called at each configuration).
    """

    names: tuple[str, ...]
    joint_a: tuple[int, ...]
    joint_b: tuple[int, ...]
    modes: tuple[Mode, ...]
    mu: np.ndarray
    locate: Callable[[pin.Data], tuple[np.ndarray, np.ndarray]] = field(repr=False)
    touching: Callable[[], tuple[str, ...]] = field(default=tuple, repr=False)
    patches: tuple = ()
    placements: tuple[RigidPlacement, ...] = ()

    def __len__(self) -> int:
        return len(self.names)


@runtime_checkable
class ContactSource(Protocol):
    """Anything that yields contact points at any configuration."""

    def bind(self, model: pin.Model) -> BoundContacts:
        """Validate names against ``model`` and return the bound contacts."""
        ...


@dataclass(frozen=True)
class BodyRef:
    """A body of the model: the joint it moves with and a frame fixed on it.

    Attributes:
        joint: Pinocchio joint index (0 for the universe).
        joint_from_frame: placement of the named frame in the joint frame.
    """

    joint: int
    joint_from_frame: pin.SE3


def resolve_body(model: pin.Model, name: str, where: str) -> BodyRef:
    """Find the body named ``name``: a joint name, a frame name, or the universe.

    Raises:
        UnknownNameError: listing every joint and frame name of the model.
    """
    if name in UNIVERSE_NAMES:
        return BodyRef(0, pin.SE3.Identity())
    if model.existJointName(name):
        return BodyRef(model.getJointId(name), pin.SE3.Identity())
    if model.existFrame(name):
        frame = model.frames[model.getFrameId(name)]
        return BodyRef(frame.parentJoint, frame.placement)
    valid = set(model.names) | {f.name for f in model.frames} | set(UNIVERSE_NAMES)
    raise UnknownNameError("frame or joint", name, valid, where)


def parse_mode(mode: Mode | str, contact: str) -> Mode:
    """Return ``mode`` as a :class:`Mode`, or raise naming the contact."""
    try:
        return Mode(mode)
    except ValueError:
        raise ContactError(
            contact, f"mode {mode!r} is not one of {[m.value for m in Mode]}"
        ) from None


def check_mu(mu: float, contact: str) -> float:
    """Return ``mu`` as a float after checking it is finite and ≥ 0."""
    return nonnegative(mu, contact, "friction coefficient mu")


def nonnegative(value: float, contact: str, what: str, unit: str = "") -> float:
    """``value`` as a float, or a :class:`ContactError` naming the contact if it is not a finite number ≥ 0.

    Booleans, complex numbers and strings are not numbers here (``True`` is not μ = 1).
    """
    try:
        if isinstance(value, NOT_NUMBERS):
            raise TypeError
        number = float(value)
    except (TypeError, ValueError):
        raise ContactError(contact, f"{what} = {short_repr(value)} is not a number") from None
    if not math.isfinite(number) or number < 0.0:
        raise ContactError(contact, f"{what} = {number!r} must be finite and >= 0{unit}")
    return number


def unit_vector(vector: Sequence[float], contact: str, what: str = "normal") -> np.ndarray:
    """Return ``vector`` as a float array, shape (3,), after checking it is unit length.

    A normal that is not unit length within :data:`~jampin.tolerances.UNIT_LENGTH` is an input error, not
    something to normalize silently: it usually means a wrong frame.
    """
    array = finite_vector(vector, 3, f"contact {contact!r} {what}")
    norm = float(np.linalg.norm(array))
    if abs(norm - 1.0) > UNIT_LENGTH:
        raise ContactError(contact, f"{what} {array.tolist()} has norm {norm:.6g}, not 1")
    return array / norm


def check_bodies(
    name: str, body_a: BodyRef, body_b: BodyRef, names: tuple[str, str] | None = None
) -> None:
    """Refuse a contact whose two sides move with the same joint.

    ``names`` (the frame or joint names given for A and B) make the message precise.
    """
    if body_a.joint == body_b.joint:
        given = f" ({names[0]!r} and {names[1]!r})" if names else ""
        if body_a.joint == 0:
            reason = f"bodies A and B{given} are both the fixed world (universe)"
        else:
            reason = f"bodies A and B{given} move with the same joint (joint index {body_a.joint})"
        raise ContactError(name, f"{reason}; a contact needs two different bodies")


def check_tolerance(value: float, contact: str, what: str = "touch_tolerance") -> float:
    """Return ``value`` [m] as a float after checking it is finite and ≥ 0."""
    return nonnegative(value, contact, what, " [m]")


@dataclass(frozen=True)
class Contact:
    """A contact fixed in the world: the same point and normal at every q.

    Attributes:
        name: contact name, used in results and errors.
        body_a: frame or joint name of body A ("universe" for the fixed world).
        body_b: frame or joint name of body B, on which the force acts along ``normal``.
        point: contact point in world coordinates [m], shape (3,).
        normal: unit normal in world coordinates, from A into B, shape (3,).
        mode: ``"rolling"`` or ``"sliding"``.
        mu: Coulomb friction coefficient, dimensionless, ≥ 0.
    """

    name: str
    body_a: str
    body_b: str
    point: Sequence[float]
    normal: Sequence[float]
    mode: Mode | str
    mu: float

    def bind(self, model: pin.Model) -> BoundContacts:
        """Validate the contact against ``model``."""
        where = f"contact {self.name!r}"
        body_a = resolve_body(model, self.body_a, where)
        body_b = resolve_body(model, self.body_b, where)
        check_bodies(self.name, body_a, body_b, (self.body_a, self.body_b))
        point = finite_vector(self.point, 3, f"{where} point").reshape(1, 3)
        normal = unit_vector(self.normal, self.name).reshape(1, 3)

        def locate(data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
            return point, normal

        return BoundContacts(
            (self.name,),
            (body_a.joint,),
            (body_b.joint,),
            (parse_mode(self.mode, self.name),),
            np.array([check_mu(self.mu, self.name)]),
            locate,
            placements=(RigidPlacement(0, point[0], 0, normal[0]),),
        )


def off_face_error(contact: str, distance: float, tolerance: float) -> ContactError:
    """The error for a vertex ``distance`` [m] off its face (positive: apart)."""
    state = (
        f"is {distance:.6g} m away from the face (the bodies are apart)"
        if distance > 0
        else f"penetrates the face by {-distance:.6g} m"
    )
    return ContactError(
        contact,
        f"vertex {state} at this q; tolerance {tolerance:g} m "
        "(signed distance along the face normal; set by the contact's touch_tolerance)",
    )


@dataclass(frozen=True)
class VertexFaceContact:
    """A vertex fixed on one body touching a plane (face) fixed on another.

    Body A is the face's body and body B the vertex's body, so the contact
    normal is the face's outward normal (the force on the vertex pushes it out
    of the face). The contact point is the vertex.

    Attributes:
        name: contact name.
        vertex_body: frame or joint name of the body carrying the vertex (B).
        vertex: vertex position in that frame [m], shape (3,).
        face_body: frame or joint name of the body carrying the face (A).
        face_normal: outward unit normal of the face in that frame, shape (3,).
        mode: ``"rolling"`` or ``"sliding"``.
        mu: Coulomb friction coefficient, dimensionless, ≥ 0.
        face_point: optional point of the face in the face frame [m]; when
            given, ``locate`` checks the vertex lies on the face within
            ``touch_tolerance`` [m] and raises :class:`ContactError` otherwise.
        touch_tolerance: allowed distance of the vertex from the face [m].
    """

    name: str
    vertex_body: str
    vertex: Sequence[float]
    face_body: str
    face_normal: Sequence[float]
    mode: Mode | str
    mu: float
    face_point: Sequence[float] | None = None
    touch_tolerance: float = TOUCH

    def bind(self, model: pin.Model) -> BoundContacts:
        """Validate the contact against ``model``."""
        where = f"contact {self.name!r}"
        face = resolve_body(model, self.face_body, where)
        vertex_body = resolve_body(model, self.vertex_body, where)
        check_bodies(self.name, face, vertex_body, (self.face_body, self.vertex_body))
        vertex_in_joint = vertex_body.joint_from_frame.act(
            finite_vector(self.vertex, 3, f"{where} vertex")
        )
        normal_in_joint = face.joint_from_frame.rotation @ unit_vector(
            self.face_normal, self.name, "face normal"
        )
        face_point_in_joint = (
            None
            if self.face_point is None
            else face.joint_from_frame.act(finite_vector(self.face_point, 3, f"{where} face point"))
        )
        name, tolerance = self.name, check_tolerance(self.touch_tolerance, self.name)

        def locate(data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
            point = data.oMi[vertex_body.joint].act(vertex_in_joint)
            face_placement = data.oMi[face.joint]
            normal = face_placement.rotation @ normal_in_joint
            if face_point_in_joint is not None:
                distance = float(normal @ (point - face_placement.act(face_point_in_joint)))
                if not abs(distance) <= tolerance:  # NaN-safe
                    raise off_face_error(name, distance, tolerance)
            return point.reshape(1, 3), normal.reshape(1, 3)

        return BoundContacts(
            (self.name,),
            (face.joint,),
            (vertex_body.joint,),
            (parse_mode(self.mode, self.name),),
            np.array([check_mu(self.mu, self.name)]),
            locate,
            placements=(RigidPlacement(
                vertex_body.joint, vertex_in_joint, face.joint, normal_in_joint, face_point_in_joint, tolerance
            ),),
        )


def bind_all(model: pin.Model, sources: Sequence[ContactSource]) -> list[BoundContacts]:
    """Bind every source, checking that contact names are unique."""
    if isinstance(sources, (str, bytes)) or not isinstance(sources, Sequence):
        raise InputError("contacts", f"expected a list of contact sources, got {short_repr(sources)}")
    if len(sources) == 0:
        raise InputError("contacts", "at least one contact is needed")
    bound = []
    for source in sources:
        if not isinstance(source, ContactSource):
            raise InputError(
                "contacts", f"{source!r} is not a contact source (it has no bind(model) method)"
            )
        bound.append(source.bind(model))
    names = [name for contacts in bound for name in contacts.names]
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise InputError("contacts", f"contact names must be unique; repeated: {duplicates}")
    return bound
