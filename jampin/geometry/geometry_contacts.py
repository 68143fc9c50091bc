"""Contacts found on collision geometry: coal says where the bodies touch.

:class:`GeometryContacts` is a contact source (the protocol of
:mod:`jampin.contacts.contact`) built on a ``pin.GeometryModel``. For each named
:class:`ContactPair` of collision objects, at every configuration:

1. the object placements follow the joints (``pin.updateGeometryPlacements``
   from ``data.oMi``);
2. coal computes the signed distance; a pair apart, or penetrating, by more than
   its touch tolerance (the pair's ``touch_tolerance``, else the source's) is a
   :class:`jampin.exceptions.NotTouchingError` giving the distance, both names and the parameter
   that sets the tolerance;
3. the contact normal and the contact patch are computed: for polytopes
   (boxes, half-spaces, convex hulls) exactly, by the separating-axis theorem
   (:mod:`jampin.geometry.polytope`; coal's own EPA normals are only good to ~1e-5 rad on
   face contacts), for curved shapes (spheres, cylinders, capsules, ...) by
   coal's contact patch. An edge or face contact becomes the vertices of the
   patch polygon (the paper's edge modelled by its two corners);
4. in a planar analysis (``plane=``), points that coincide once projected onto
   the plane (the two depth corners of a box edge) are merged into their mean;
5. the points are put in a deterministic order and matched to the pair's modes:
   each pair declares how many points it has (a different count at some q is a
   :class:`ContactError` naming the pair), and either gives ``anchors`` (one
   point per contact in object B's frame; each found point goes to the nearest
   anchor, an optimal assignment) or accepts the default order, lexicographic
   in object B's frame.

Normals follow the convention of :mod:`jampin.contacts.contact`: the force on body B, from A into B
(coal's normal points from its first object to its second, so A is passed
first). Meshes have no signed distance in coal: they are refused, or replaced
by their convex hull with ``meshes="convex-hull"``.

Example (docs/geometry.md has the full, tested version):
    >>> robot = jampin.robots.models.load_urdf(urdf_path("block_in_palm.urdf"))  # model + geometry
    >>> contacts = GeometryContacts(robot.geometry, [
    ...     ContactPair("palm", "palm", "block_box", mu=0.5, mode="sliding", points=2),
    ...     ContactPair("finger", "finger_stick", "block_box", mu=0.5, mode="sliding")],
    ...     plane="xy")
    >>> JamAnalyzer(robot.model, [contacts], roles={"finger_joint": "position"}, plane="xy")

For a planar analysis give the same ``plane`` to the source and the analyzer
(the source merges points in that plane; the analyzer does not tell it).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import coal
import numpy as np
import pinocchio as pin

from jampin.contacts.contact import BoundContacts, Mode, check_mu, parse_mode
from jampin.contacts.face_polygon import MAX_FACE_VERTICES
from jampin.contacts.frames import plane_normal
from jampin.contacts.patch import Patch
from jampin.exceptions import ContactError, InputError, UnknownNameError
from jampin.geometry.clearance import UndeclaredCheck, check_geometry_joints, undeclared_pairs
from jampin.geometry.coal_requests import geometry_data as new_geometry_data
from jampin.geometry.pair_points import BoundPair, PairLocator
from jampin.geometry.stacked_contacts import GeometryLocate
from jampin.geometry.polytope import (
    Polytope,
    bounded_hull,
    box_polytope,
    check_edge_pairs,
    convex_polytope,
    halfspace_polytope,
)
from jampin.tolerances import TOUCH

MESH_POLICIES = ("refuse", "convex-hull")
MAX_PAIR_POINTS = 64  # points one pair may declare (a box-box patch has at most 8); face anchors: MAX_FACE_VERTICES


@dataclass(frozen=True)
class ContactPair:
    """Two collision objects that touch, and how the plan treats their contact points.

    Attributes:
        name: pair name; point names are ``"<name>[k]"`` unless ``point_names``
            (as a :class:`jampin.FaceContact` names its vertices).
        object_a: geometry object name of body A (the force on A is −f).
        object_b: geometry object name of body B (the normal is the force
            direction on B, from A into B).
        mu: Coulomb friction coefficient of every point, dimensionless, ≥ 0.
        mode: ``"rolling"`` or ``"sliding"`` for every point, or a sequence with
            one mode per point.
        points: how many contact points the pair has (after planar merging);
            default: ``len(mode)`` for a sequence, else 1. ``"face"``: the patch
            is one sliding :class:`jampin.FaceContact` in a 3D analysis (its
            ``len(anchors)`` vertices, default 4: a box face), and its two
            determinate points (an edge) in a planar one.
        point_names: one name per point (default ``"<name>[0]"``, ...).
        anchors: optional, one point per contact in object B's frame [m],
            shape (points, 3); found points are assigned to the nearest anchors,
            which pins contact identity along a path. Default: points ordered
            lexicographically by their coordinates in object B's frame.
        touch_tolerance: this pair's touch tolerance [m] (> 0), or None for the
            ``touch_tolerance`` of its :class:`GeometryContacts`.
    """

    name: str
    object_a: str
    object_b: str
    mu: float
    mode: Mode | str | Sequence[Mode | str] = "sliding"
    points: int | str | None = None
    point_names: Sequence[str] | None = None
    anchors: Sequence[Sequence[float]] | np.ndarray | None = None
    touch_tolerance: float | None = None

    @property
    def face(self) -> bool:
        """True when the pair's patch is one face contact (``points="face"``)."""
        return self.points == "face"

    def count(self, planar: bool = False) -> int:
        """Number of contact points the pair declares (a face: 2 in a planar analysis)."""
        if self.face:
            if planar:
                return 2
            if self.anchors is not None and len(self.anchors) > MAX_FACE_VERTICES:
                raise ContactError(
                    self.name, f"{len(self.anchors)} anchors is more than a face has (at most {MAX_FACE_VERTICES})"
                )
            return 4 if self.anchors is None else len(self.anchors)
        if self.points is not None:
            if isinstance(self.points, str) or int(self.points) != self.points or self.points < 1:
                raise ContactError(self.name, f"points = {self.points!r} must be a positive integer or \"face\"")
            if self.points > MAX_PAIR_POINTS:
                raise ContactError(
                    self.name, f"points = {self.points} is more than a contact patch has (at most {MAX_PAIR_POINTS})"
                )
            return int(self.points)
        return 1 if isinstance(self.mode, (str, Mode)) else len(self.mode)

    def modes(self, planar: bool = False) -> tuple[Mode, ...]:
        """One mode per point."""
        count = self.count(planar)
        if self.face and (not isinstance(self.mode, (str, Mode)) or parse_mode(self.mode, self.name) is not Mode.SLIDING):
            raise ContactError(self.name, 'points = "face" needs mode = "sliding" (faces only slide)')
        if isinstance(self.mode, (str, Mode)):
            return (parse_mode(self.mode, self.name),) * count
        modes = tuple(parse_mode(m, self.name) for m in self.mode)
        if len(modes) != count:
            raise ContactError(
                self.name, f"{len(modes)} modes given for {count} points; give one mode per point"
            )
        return modes

    def names(self, planar: bool = False) -> tuple[str, ...]:
        """One name per point."""
        count = self.count(planar)
        if self.point_names is None:
            return tuple(f"{self.name}[{k}]" for k in range(count))
        names = tuple(self.point_names)
        if len(names) != count:
            raise ContactError(self.name, f"{len(names)} point names given for {count} points")
        return names


@dataclass(frozen=True)
class GeometryContacts:
    """Contact points and normals found by coal on a ``pin.GeometryModel``.

    Attributes:
        geometry: the collision geometry; its objects' parent joints refer to the
            model later passed to :meth:`bind`. Never modified.
        pairs: the touching pairs, in contact order.
        touch_tolerance: bodies closer than this [m] (signed distance in
            ``[−tol, tol]``) touch; a vertex within this distance of the
            contact plane belongs to the patch. Default 1e-6 m
            (:data:`jampin.tolerances.TOUCH`, coal's GJK tolerance); a pair's own
            ``touch_tolerance`` replaces it for that pair.
        plane: None for 3D, or ``"xy"``/``"yz"``/``"zx"``/a unit normal for a
            planar analysis (the same plane as the analyzer's): points that
            coincide when projected onto it are merged.
        meshes: ``"refuse"`` (default) or ``"convex-hull"`` (a mesh object is
            replaced by its convex hull; never right for a concave part).
        check_undeclared: check the pairs of objects that are not declared
            contacts at every configuration (:mod:`jampin.geometry.clearance`): a
            penetration deeper than ``touch_tolerance`` is a
            :class:`jampin.exceptions.PenetrationError`, touching pairs are reported by the bound
            contacts' ``touching()`` (and listed in each result).
        ignored_pairs: object name pairs (A, B) left out of that check.
        tolerance_origin: how the caller sets ``touch_tolerance``, as errors
            name it (a scene file: ``"[analysis] touch_tolerance of FILE"``, a
            scene builder: ``"panda_push(touch_tolerance=...)"``); None:
            ``"GeometryContacts(touch_tolerance=...)"``.
    """

    geometry: pin.GeometryModel
    pairs: Sequence[ContactPair]
    touch_tolerance: float = TOUCH
    plane: str | Sequence[float] | None = None
    meshes: str = "refuse"
    check_undeclared: bool = True
    ignored_pairs: Sequence[tuple[str, str]] = ()
    tolerance_origin: str | None = None

    def bind(self, model: pin.Model) -> BoundContacts:
        """Check names, shapes and joints against ``model``; return the bound contacts.

        Raises:
            UnknownNameError: an object name is not in the geometry model.
            ContactError: a pair is malformed, uses a mesh with ``meshes="refuse"``
                or an unsupported shape, or its two objects move with the same joint.
            InputError: the geometry does not belong to ``model``, a bad option.
        """
        if self.meshes not in MESH_POLICIES:
            raise InputError("meshes", f"{self.meshes!r} is not one of {list(MESH_POLICIES)}")
        if not self.touch_tolerance > 0.0:
            raise InputError("touch_tolerance", f"must be > 0 [m], got {self.touch_tolerance!r}")
        if len(self.pairs) == 0:
            raise InputError("pairs", "at least one contact pair is needed")
        check_geometry_joints(model, self.geometry)
        plane = plane_normal(self.plane)
        pair_names = [pair.name for pair in self.pairs]
        repeated = sorted({n for n in pair_names if pair_names.count(n) > 1})
        if repeated:
            raise InputError("pairs", f"pair names must be unique; repeated: {repeated}")
        private = pin.GeometryModel()
        bound = [self._bind_pair(model, private, pair, plane is not None) for pair in self.pairs]
        geometry_data = new_geometry_data(private)
        tolerance = float(self.touch_tolerance)
        located = PairLocator(model, private, geometry_data, tuple(bound), plane)
        check = None
        if self.check_undeclared:
            declared = [(pair.object_a, pair.object_b) for pair in self.pairs]
            pairs = undeclared_pairs(model, self.geometry, declared, self.ignored_pairs)
            check = UndeclaredCheck(model, pairs, tolerance)
        locate = GeometryLocate(located, check)  # also over a stack of configurations
        return BoundContacts(
            tuple(n for b in bound for n in b.names),
            tuple(b.joint_a for b in bound for _ in b.names),
            tuple(b.joint_b for b in bound for _ in b.names),
            tuple(m for b in bound for m in b.modes),
            np.concatenate([np.full(len(b.names), b.mu) for b in bound]),
            locate,
            locate.touching,
            face_patches(self.pairs, bound, plane is not None),
        )

    def _bind_pair(
        self, model: pin.Model, private: pin.GeometryModel, pair: ContactPair, planar: bool
    ) -> BoundPair:
        objects = []
        for role, name in (("A", pair.object_a), ("B", pair.object_b)):
            if not self.geometry.existGeometryName(name):
                raise UnknownNameError(
                    "geometry object",
                    name,
                    [g.name for g in self.geometry.geometryObjects],
                    f"contact pair {pair.name!r} (object {role})",
                )
            source = self.geometry.geometryObjects[self.geometry.getGeometryId(name)]
            objects.append(private_object(source, pair.name, self.meshes))
        object_a, object_b = objects
        if object_a.parentJoint == object_b.parentJoint:
            raise ContactError(
                pair.name,
                f"objects {pair.object_a!r} and {pair.object_b!r} move with the same joint "
                f"{model.names[object_a.parentJoint]!r}; a contact needs two different bodies",
            )
        index_a = private.addGeometryObject(object_a)
        index_b = private.addGeometryObject(object_b)
        private.addCollisionPair(pin.CollisionPair(index_a, index_b))
        polytope_a = shape_polytope(object_a.geometry, pair.name, pair.object_a)
        polytope_b = shape_polytope(object_b.geometry, pair.name, pair.object_b)
        if polytope_a is not None and polytope_b is not None:
            costly = check_edge_pairs(polytope_a, polytope_b)
            if costly:
                raise ContactError(pair.name, f"{pair.object_a!r} and {pair.object_b!r}: {costly}")
        count = pair.count(planar)
        anchors = None
        if pair.anchors is not None and not (pair.face and planar):
            anchors = np.asarray(pair.anchors, dtype=float)
            if anchors.shape != (count, 3) or not np.all(np.isfinite(anchors)):
                raise ContactError(
                    pair.name, f"anchors must be finite with shape ({count}, 3), got {anchors.shape}"
                )
        return BoundPair(
            pair.name,
            pair.object_a,
            pair.object_b,
            index_a,
            index_b,
            len(private.collisionPairs) - 1,
            polytope_a,
            polytope_b,
            object_a.parentJoint,
            object_b.parentJoint,
            pair.names(planar),
            pair.modes(planar),
            check_mu(pair.mu, pair.name),
            anchors,
            *self._pair_tolerance(pair),
        )

    def _pair_tolerance(self, pair: ContactPair) -> tuple[float, str]:
        """The pair's touch tolerance [m] and the words naming the parameter that sets it."""
        own = f"touch_tolerance of contact pair {pair.name!r}"
        if pair.touch_tolerance is not None:
            try:
                tolerance = float(pair.touch_tolerance)
            except (TypeError, ValueError):
                tolerance = math.nan
            if not 0.0 < tolerance < math.inf:
                raise ContactError(pair.name, f"touch_tolerance must be a finite length > 0 [m], got {pair.touch_tolerance!r}")
            return tolerance, own
        origin = self.tolerance_origin or "GeometryContacts(touch_tolerance=...)"
        return float(self.touch_tolerance), f"{origin}; for this pair alone: {own}"


def face_patches(pairs: Sequence[ContactPair], bound: Sequence[BoundPair], planar: bool) -> tuple:
    """The patches of the ``points="face"`` pairs of a 3D analysis (a planar one keeps points).

    The vertices come in lexicographic order in B's frame (or the anchors'), so
    for a rectangle the first three span it and carry the face's rows.
    """
    if planar:
        return ()
    patches, start = [], 0
    for pair, placed in zip(pairs, bound):
        if pair.face:
            patches.append(Patch(pair.name, len(placed.names), (0, 1, 2), start=start))
        start += len(placed.names)
    return tuple(patches)


def private_object(source: pin.GeometryObject, pair: str, meshes: str) -> pin.GeometryObject:
    """A copy of ``source`` for jampin's own geometry model (meshes per ``meshes``)."""
    copy = pin.GeometryObject(source)
    geometry = source.geometry
    if isinstance(geometry, coal.BVHModelBase):
        if meshes == "refuse":
            raise ContactError(
                pair,
                f"object {source.name!r} is a mesh ({type(geometry).__name__}); coal gives meshes "
                "no signed distance, so penetration cannot be checked. Pass "
                "meshes='convex-hull' to GeometryContacts to use its convex hull (only right for "
                "a convex part), or model the part with primitives (box, sphere, cylinder)",
            )
        try:
            copy.geometry = bounded_hull(np.asarray(geometry.vertices()), source.name)
        except ValueError as error:
            raise ContactError(pair, str(error)) from None
    return copy


CURVED_SHAPES = (coal.Sphere, coal.Cylinder, coal.Capsule, coal.Cone, coal.Ellipsoid)


def shape_polytope(shape: coal.CollisionGeometry, pair: str, name: str) -> Polytope | None:
    """The polytope of a box, half-space or convex hull; None for a curved shape.

    Raises:
        ContactError: naming the pair and object, for shapes jampin cannot treat
            (planes, height fields, octrees, ...).
    """
    if isinstance(shape, coal.Box):
        return box_polytope(np.array(shape.halfSide, dtype=float))
    if isinstance(shape, coal.Halfspace):
        return halfspace_polytope(np.array(shape.n, dtype=float), float(shape.d))
    if isinstance(shape, coal.ConvexBase):
        return convex_polytope(shape)
    if isinstance(shape, CURVED_SHAPES):
        return None
    raise ContactError(
        pair,
        f"object {name!r} is a {type(shape).__name__}, which is not supported; use Box, Halfspace, Sphere, Cylinder, "
        "Capsule, Cone, Ellipsoid or a convex mesh (coal.Plane is two-sided: use Halfspace)",
    )
