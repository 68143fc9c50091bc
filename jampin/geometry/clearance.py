"""Collision pairs that no contact declares: penetration is refused, touching is reported.

A contact analysis only knows the forces of the declared contacts. If two other
collision objects penetrate (a shelf cutting into the hand), the real system has
a force the analysis ignores, and its verdict is about a different system: that
is a :class:`jampin.exceptions.PenetrationError` naming both objects and the
depth. Undeclared pairs that merely touch (within the touch tolerance) are
listed, so that a result can say which contacts it did not analyse.

Checked pairs: every two objects of the geometry model on different joints,
except declared pairs, pairs given as ``ignored``, two objects of the fixed
world, and objects on a joint and its parent joint unless that joint is a
free-flyer or planar one (neighbouring links of a robot overlap at their
joint by design; a workpiece does not). Meshes are checked as meshes (coal's
triangle–shape collision); bounding spheres and boxes skip far pairs first (compiled).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Sequence
from dataclasses import dataclass, replace

import coal
import numpy as np
import pinocchio as pin

from jampin.contacts.contact import BoundContacts, bind_all, check_tolerance
from jampin.contacts.patch import placed_patches
from jampin.contacts.placements import PlacementViews
from jampin.exceptions import ContactError, InputError, PenetrationError, UnknownNameError
from jampin.geometry.coal_requests import geometry_data as new_geometry_data
from jampin.geometry.kernels import clearance_kernel
from jampin.geometry.polytope import convex_polytope
from jampin.tolerances import TOUCH

#: Contacts coal reports per mesh pair; the deepest one gives the depth.
MAX_CONTACTS = 64


@dataclass(frozen=True)
class UndeclaredPairs:
    """The undeclared collision pairs of one geometry model, on a private copy of their objects.

    Attributes:
        geometry: private geometry model holding the objects of the pairs, with
            one collision pair per checked pair.
        pairs: object names (A, B) per checked pair.
        objects: private object indices (a, b) per pair, shape (p, 2).
        centres: bounding-sphere centres in each object's frame [m], shape (o, 3).
        radii: bounding-sphere radii [m], shape (o,); inf for a half-space.
        planes: for half-spaces, (normal, offset) in the object's frame; else None.
    """

    geometry: pin.GeometryModel
    pairs: tuple[tuple[str, str], ...]
    objects: np.ndarray
    centres: np.ndarray
    radii: np.ndarray
    planes: tuple[tuple[np.ndarray, float] | None, ...]

    def __len__(self) -> int:
        return len(self.pairs)


def undeclared_pairs(
    model: pin.Model,
    geometry: pin.GeometryModel,
    declared: Collection[tuple[str, str]],
    ignored: Sequence[tuple[str, str]] = (),
) -> UndeclaredPairs:
    """The pairs of ``geometry`` to check (see the module docstring).

    Raises:
        UnknownNameError: an ignored pair names an object that does not exist.
    """
    names = [g.name for g in geometry.geometryObjects]
    skip = {frozenset(pair) for pair in declared}
    for pair in ignored:
        for name in pair:
            if name not in names:
                raise UnknownNameError("geometry object", name, names, "ignored_pairs")
        skip.add(frozenset(pair))
    objects = geometry.geometryObjects
    chosen = []
    for i in range(len(objects)):
        for j in range(i + 1, len(objects)):
            joint_i, joint_j = objects[i].parentJoint, objects[j].parentJoint
            if joint_i == joint_j or frozenset((names[i], names[j])) in skip:
                continue
            if not neighbours(model, joint_i, joint_j):
                chosen.append((i, j))
    private = pin.GeometryModel()
    index: dict[int, int] = {}
    for source in sorted({k for pair in chosen for k in pair}):
        index[source] = private.addGeometryObject(pin.GeometryObject(objects[source]))
    for i, j in chosen:
        private.addCollisionPair(pin.CollisionPair(index[i], index[j]))
    centres, radii, planes = [], [], []
    for obj in private.geometryObjects:
        shape = obj.geometry
        if isinstance(shape, coal.Halfspace):
            centres.append(np.zeros(3)), radii.append(np.inf)
            planes.append((np.array(shape.n, dtype=float), float(shape.d)))
            continue
        shape.computeLocalAABB()
        centres.append(np.array(shape.aabb_center, dtype=float)), radii.append(float(shape.aabb_radius))
        planes.append(None)
    return UndeclaredPairs(
        private,
        tuple((names[i], names[j]) for i, j in chosen),
        np.array([(index[i], index[j]) for i, j in chosen], dtype=int).reshape(-1, 2),
        np.array(centres).reshape(-1, 3),
        np.array(radii),
        tuple(planes),
    )


FREE_JOINTS = ("JointModelFreeFlyer", "JointModelPlanar")


def neighbours(model: pin.Model, joint_i: int, joint_j: int) -> bool:
    """True if one joint is the other's parent, through a joint that is not free-flyer or planar.

    Neighbouring links of a robot overlap at their joint by design; a workpiece on
    a free joint is not attached to its parent that way and is checked.
    """
    for child, parent in ((joint_i, joint_j), (joint_j, joint_i)):
        if child and model.parents[child] == parent:
            return model.joints[child].shortname() not in FREE_JOINTS
    return False


#: A pair is left to coal unless a bound proves its distance above the tolerance by this
#: much [m] (covers rounding in the bounds and coal's own accuracy at the security margin).
BOUND_MARGIN = 1e-5


class UndeclaredCheck:
    """Checks :class:`UndeclaredPairs` at the joint placements of a ``pin.Data``.

    :meth:`check` raises on penetration and returns the touching pairs;
    :attr:`touching` keeps the last answer (read by :class:`jampin.contacts.contact.BoundContacts`).
    A pair goes to coal unless its bounding spheres are farther apart than the
    tolerance, or its bounding boxes (each object's local AABB, placed) are, by
    the separating-axis test, farther apart than the tolerance plus
    :data:`BOUND_MARGIN` (:func:`jampin.geometry.clearance_kernel.clearance_bounds`).
    """

    def __init__(self, model: pin.Model, pairs: UndeclaredPairs, tolerance: float) -> None:
        self.model, self.pairs, self.tolerance = model, pairs, tolerance
        self.data = new_geometry_data(pairs.geometry)
        for request in self.data.collisionRequests:
            request.enable_contact = True
            request.num_max_contacts = MAX_CONTACTS
            request.security_margin = tolerance
        self.touching: tuple[str, ...] = ()
        self._results = [self.data.collisionResults[k] for k in range(len(pairs))]
        self._placements = PlacementViews(self.data.oMg)
        self._kinds, self._box_centres, self._halves = object_bounds(pairs)
        self._hulls = hull_vertices(pairs)
        self._normals = np.array([plane[0] if plane else np.zeros(3) for plane in pairs.planes]).reshape(-1, 3)
        self._offsets = np.array([plane[1] if plane else 0.0 for plane in pairs.planes])
        self._limits = (tolerance, tolerance + BOUND_MARGIN)
        #: Pairs the broad phase chose in the last stacked check, tested by coal as each configuration
        #: of the next is placed (:class:`jampin.geometry.stacked_contacts.StackedCheck`).
        self.recent = np.zeros(0, dtype=np.int64)
        #: The broad phase's arguments after the placements (fixed at construction).
        self._bounds = (
            pairs.centres, pairs.radii, self._box_centres, self._halves, pairs.objects, self._kinds,
            self._normals, self._offsets, *self._hulls, *self._limits,
        )

    def check(self, data: pin.Data) -> tuple[str, ...]:
        """Names ``"A/B"`` of the undeclared pairs touching at ``data``'s placements.

        Raises:
            PenetrationError: an undeclared pair penetrates deeper than the tolerance.
        """
        pairs = self.pairs
        self.touching = ()
        if not len(pairs):
            return ()
        pin.updateGeometryPlacements(self.model, data, pairs.geometry, self.data)
        rotations, translations = self._placements.stacked()
        candidates = clearance_kernel().clearance_candidates(rotations, translations, *self._bounds)
        return self.narrow(candidates.tolist())

    def depth(self, k: int) -> float | None:
        """coal's test of pair k at the current placements: its penetration depth [m] (the deepest of
        its contacts; ≤ 0 when it only touches within the tolerance), or None when it is apart."""
        result = self._results[k]
        result.clear()
        if not pin.computeCollision(self.pairs.geometry, self.data, k):
            return None
        return -min(result.getContact(c).penetration_depth for c in range(result.numContacts()))

    def narrow(self, candidates: list[int], depth: Callable[[int], float | None] | None = None) -> tuple[str, ...]:
        """The names of the touching pairs among ``candidates`` (ascending), also kept as :attr:`touching`.

        ``depth``: each pair's :meth:`depth` (default: coal's test at the current placements).

        Raises:
            PenetrationError: a pair penetrates deeper than the tolerance.
        """
        pairs, tolerance = self.pairs, self.tolerance
        depth = self.depth if depth is None else depth
        self.touching = ()
        touching = []
        for k in candidates:
            found = depth(k)
            if found is None:
                continue
            name_a, name_b = pairs.pairs[k]
            if found > tolerance:
                raise PenetrationError(name_a, name_b, found, tolerance)
            touching.append(f"{name_a}/{name_b}")
        self.touching = tuple(touching)
        return self.touching


#: Convex shapes with at most this many vertices list them for the hull bound of the broad phase
#: (placing them costs about what coal's narrow phase on the pair costs; a mesh's many vertices
#: would cost more than coal's test they could save).
MAX_LISTED_VERTICES = 256


def hull_vertices(pairs: UndeclaredPairs) -> tuple[np.ndarray, ...]:
    """Vertices [m] and face planes of the convex shapes of ``pairs.geometry``.

    A convex shape is the hull of its points, so their extent bounds it, as do
    its face normals and offsets (its extent along them). Returns ``(vertices (v, 3),
    starts (o + 1,), normals (f, 3), offsets (f,), starts (o + 1,))``, in the
    objects' frames; object o's rows are ``starts[o]:starts[o + 1]``.
    """
    blocks, starts = [], [0]
    normals, offsets, face_starts = [np.zeros((0, 3))], [np.zeros(0)], [0]
    for obj in pairs.geometry.geometryObjects:
        faces = convex_polytope(obj.geometry) if isinstance(obj.geometry, coal.ConvexBase) else None
        normals.append(faces.normals if faces is not None else np.zeros((0, 3)))
        offsets.append(faces.offsets if faces is not None else np.zeros(0))
        face_starts.append(face_starts[-1] + len(normals[-1]))
    for obj in pairs.geometry.geometryObjects:
        shape = obj.geometry
        points = np.zeros((0, 3))
        if isinstance(shape, coal.ConvexBase):
            points = np.array(shape.points(), dtype=float).reshape(-1, 3)
        if len(points) > MAX_LISTED_VERTICES:
            points = np.zeros((0, 3))
        blocks.append(points)
        starts.append(starts[-1] + len(points))
    return (
        np.concatenate([np.zeros((0, 3)), *blocks]), np.array(starts, dtype=np.int64),
        np.concatenate(normals), np.concatenate(offsets), np.array(face_starts, dtype=np.int64),
    )


def object_bounds(pairs: UndeclaredPairs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per object of ``pairs.geometry``: its kind and its local bounding box.

    Returns:
        ``(kinds (o,), box centres (o, 3), half sides (o, 3))``; the kinds are those of
        :func:`jampin.geometry.clearance_kernel.clearance_candidates` (bounded, half-space,
        unbounded: any other shape without a finite bounding sphere).
    """
    kernel_module = clearance_kernel()
    kinds, centres, halves = [], [], []
    for obj, radius, plane in zip(pairs.geometry.geometryObjects, pairs.radii, pairs.planes):
        if plane is not None:
            kinds.append(kernel_module.HALFSPACE)
        elif not np.isfinite(radius):
            kinds.append(kernel_module.UNBOUNDED)
        else:
            kinds.append(kernel_module.BOUNDED)
        box = obj.geometry.aabb_local
        low, high = np.array(box.min_, dtype=float), np.array(box.max_, dtype=float)
        bounded = kinds[-1] == kernel_module.BOUNDED
        centres.append(0.5 * (low + high) if bounded else np.zeros(3))
        halves.append(0.5 * (high - low) if bounded else np.zeros(3))
    return np.array(kinds, dtype=np.int64), np.array(centres).reshape(-1, 3), np.array(halves).reshape(-1, 3)


def check_geometry_joints(model: pin.Model, geometry: pin.GeometryModel) -> None:
    """Refuse a geometry model whose parent joints do not exist in ``model``."""
    for obj in geometry.geometryObjects:
        if obj.parentJoint >= model.njoints:
            raise InputError(
                "geometry",
                f"object {obj.name!r} is attached to joint index {obj.parentJoint}, but the model "
                f"has only {model.njoints} joints ({', '.join(model.names)}): the geometry model "
                "does not belong to this model",
            )


#: The probe for a contact point: coal has no point shape, a sphere of 0 radius serves.
POINT = coal.Sphere(0.0)


@dataclass(frozen=True)
class OnSurfaces:
    """Explicit contacts checked against collision geometry: every point must be on both bodies.

    A :class:`jampin.contacts.contact.VertexFaceContact` without ``face_point`` (or a
    :class:`jampin.contacts.contact.Contact`) says nothing about where the bodies' surfaces
    are; with the collision geometry of the scene, each located point is checked
    to lie within ``touch_tolerance`` of the surface of body A and of body B
    (coal's distance from the point to the body's nearest collision object; a
    body without collision objects, or the universe without any, is not checked).
    The contacts are otherwise unchanged: same names, modes, friction and points.

    Attributes:
        geometry: collision geometry of the model passed to :meth:`bind`. Never modified.
        contacts: the explicit contact sources.
        touch_tolerance: distance [m] a point may be off a surface.
    """

    geometry: pin.GeometryModel
    contacts: Sequence[object]
    touch_tolerance: float = TOUCH

    def bind(self, model: pin.Model) -> BoundContacts:
        """Bind the contacts and attach the surface check.

        Raises:
            InputError: the geometry does not belong to ``model``; a bad tolerance.
            The errors of the contacts' own ``bind``.
        """
        check_geometry_joints(model, self.geometry)
        tolerance = check_tolerance(self.touch_tolerance, "OnSurfaces")
        bound = bind_all(model, list(self.contacts))
        private = pin.GeometryModel()
        by_joint: dict[int, list[int]] = {}
        for obj in self.geometry.geometryObjects:
            by_joint.setdefault(obj.parentJoint, []).append(private.addGeometryObject(pin.GeometryObject(obj)))
        geometry_data = new_geometry_data(private)
        names = tuple(n for b in bound for n in b.names)
        sides = [(b.joint_a[k], b.joint_b[k]) for b in bound for k in range(len(b))]

        def locate(data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
            located = [b.locate(data) for b in bound]
            points = np.vstack([p for p, _ in located])
            normals = np.vstack([n for _, n in located])
            pin.updateGeometryPlacements(model, data, private, geometry_data)
            for name, point, joints in zip(names, points, sides):
                for side, joint in zip("AB", joints):
                    if joint not in by_joint:
                        continue
                    gap = surface_distance(private, geometry_data, by_joint[joint], point)
                    if abs(gap) > tolerance:
                        objects = [private.geometryObjects[k].name for k in by_joint[joint]]
                        raise ContactError(
                            name, f"its point {np.round(point, 9).tolist()} is {abs(gap):.6g} m "
                            f"{'outside' if gap > 0 else 'inside'} the surface of body {side} "
                            f"(collision objects {objects}); touch tolerance {tolerance:g} m "
                            "(set by OnSurfaces(touch_tolerance=...))"
                        )
            return points, normals

        return BoundContacts(
            names,
            tuple(j for b in bound for j in b.joint_a),
            tuple(j for b in bound for j in b.joint_b),
            tuple(m for b in bound for m in b.modes),
            np.concatenate([b.mu for b in bound]),
            locate,
            patches=tuple(replace(patch, start=first) for first, patch in placed_patches(bound)),
        )


def surface_distance(
    geometry: pin.GeometryModel, geometry_data: pin.GeometryData, objects: Sequence[int], point: np.ndarray
) -> float:
    """Signed distance [m] of a world point to the nearest of ``objects`` (negative: inside)."""
    at = coal.Transform3s(np.eye(3), point)
    request, best = coal.DistanceRequest(), np.inf
    for k in objects:
        result = coal.DistanceResult()
        placement = geometry_data.oMg[k]
        shape_at = coal.Transform3s(placement.rotation, placement.translation)
        distance = coal.distance(geometry.geometryObjects[k].geometry, shape_at, POINT, at, request, result)
        best = distance if abs(distance) < abs(best) else best
    return float(best)
