"""Where a bound contact pair touches at one configuration: its points, normal and order.

The per-configuration half of :class:`jampin.geometry.geometry_contacts.GeometryContacts`: coal's
signed distance, the exact polytope contact (:mod:`jampin.geometry.polytope`) or coal's
contact patch for curved shapes, the planar merge and the deterministic order.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin.contacts.contact import Mode
from jampin.contacts.placements import PlacementViews
from jampin.exceptions import ContactError, NotTouchingError
from jampin.geometry.kernels import contact_kernel, stacked_kernel
from jampin.geometry.polytope import DEGENERATE, Polytope, polytope_contact


@dataclass(frozen=True)
class BoundPair:
    """A contact pair resolved against a private geometry model (internal).

    ``tolerance`` [m] is the pair's touch tolerance; ``setting`` names the parameter
    that sets it, for errors (e.g. ``"touch_tolerance of contact pair 'table'"``).
    """

    name: str
    object_a: str
    object_b: str
    index_a: int
    index_b: int
    collision_pair: int
    polytope_a: Polytope | None
    polytope_b: Polytope | None
    joint_a: int
    joint_b: int
    names: tuple[str, ...]
    modes: tuple[Mode, ...]
    mu: float
    anchors: np.ndarray | None
    tolerance: float
    setting: str


class PairLocator:
    """``locate(data)`` of :class:`jampin.geometry.geometry_contacts.GeometryContacts`: points and normals of the pairs, each (k, 3).

    Args:
        model: the model whose ``data.oMi`` place the objects.
        geometry, geometry_data: the private geometry model of the pairs and its data.
        pairs: the bound pairs, in contact order.
        plane: the unit normal of a planar analysis, or None.

    Each pair is checked, merged and ordered with its own ``tolerance`` [m].
    """

    def __init__(
        self,
        model: pin.Model,
        geometry: pin.GeometryModel,
        geometry_data: pin.GeometryData,
        pairs: tuple[BoundPair, ...],
        plane: np.ndarray | None,
    ) -> None:
        self.model, self.geometry, self.geometry_data = model, geometry, geometry_data
        self.pairs, self.plane = pairs, plane
        self.count = sum(len(pair.names) for pair in pairs)
        self.placements = PlacementViews(geometry_data.oMg)
        self.tables = stacked_tables(geometry, geometry_data, pairs)

    def __call__(self, data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
        geometry, geometry_data, plane = self.geometry, self.geometry_data, self.plane
        pin.updateGeometryPlacements(self.model, data, geometry, geometry_data)
        rotations, translations = self.placements.current()
        points, normals = np.empty((self.count, 3)), np.empty((self.count, 3))
        start = 0
        for pair in self.pairs:
            tolerance = pair.tolerance
            placement_a = rotations[pair.index_a], translations[pair.index_a]
            placement_b = rotations[pair.index_b], translations[pair.index_b]
            pair_points, normal = pair_contact(geometry, geometry_data, pair, tolerance, placement_a, placement_b)
            if plane is not None and len(pair_points) > 1:
                pair_points = merge_in_plane(pair_points, plane, tolerance)
            stop = start + len(pair.names)
            points[start:stop] = order_points(pair, placement_b, pair_points, tolerance)
            normals[start:stop] = normal
            start = stop
        return points, normals


    def stacked(self, count: int) -> StackedPairs | None:
        """A recorder of ``count`` configurations for the stacked path, or None when a pair needs the
        path one configuration at a time (more than one point, or a curved shape)."""
        return None if self.tables is None else StackedPairs(self, count)


@dataclass(frozen=True)
class StackedTables:
    """What :func:`jampin.geometry.stacked_kernel.stacked_pair_contacts` reads of the pairs (built once)."""

    objects: np.ndarray  # (P, 2) object indices
    shapes: np.ndarray  # (P, 2, 7) polytope table rows
    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    edges: np.ndarray
    tolerances: np.ndarray  # (P,) [m]
    ties: np.ndarray  # (P,) [m]
    results: tuple  # the pairs' coal DistanceResults, in pair order
    together: bool  # pin.computeDistances computes exactly the pairs (all active, none disabled)


def stacked_tables(
    geometry: pin.GeometryModel, geometry_data: pin.GeometryData, pairs: tuple[BoundPair, ...]
) -> StackedTables | None:
    """The stacked path's tables, or None if a pair is not a polytope pair with one point."""
    if not pairs or any(len(p.names) != 1 or p.polytope_a is None or p.polytope_b is None for p in pairs):
        return None
    polytopes = [shape for p in pairs for shape in (p.polytope_a, p.polytope_b)]
    starts = {name: np.cumsum([0] + [len(getattr(s, name)) for s in polytopes]) for name in ("vertices", "normals", "edges")}
    rows = [
        [starts["vertices"][k], starts["vertices"][k + 1], starts["normals"][k], starts["normals"][k + 1],
         starts["edges"][k], starts["edges"][k + 1], int(shape.halfspace)]
        for k, shape in enumerate(polytopes)
    ]
    stack = lambda name, width: np.ascontiguousarray(  # noqa: E731
        np.concatenate([np.zeros((0, width))] + [np.reshape(getattr(s, name), (-1, width)) for s in polytopes]))
    ordered = [p.collision_pair for p in pairs] == list(range(len(geometry.collisionPairs)))
    enabled = all(geometry_data.activeCollisionPairs) and not any(o.disableCollision for o in geometry.geometryObjects)
    return StackedTables(
        np.array([(p.index_a, p.index_b) for p in pairs], dtype=np.int64),
        np.array(rows, dtype=np.int64).reshape(len(pairs), 2, 7),
        stack("vertices", 3), stack("normals", 3), stack("offsets", 1).ravel(), stack("edges", 3),
        np.array([p.tolerance for p in pairs], dtype=float),
        np.array([DEGENERATE * (p.polytope_a.radius + p.polytope_b.radius) for p in pairs]),
        tuple(geometry_data.distanceResults[p.collision_pair] for p in pairs),
        ordered and enabled,
    )


class StackedPairs:
    """The pairs' contacts over a stack of configurations: coal's distances and the object
    placements recorded per configuration (:meth:`record`), the contacts computed for all at once
    (:meth:`finish`) by the kernels of :meth:`PairLocator.__call__`, bit for bit.

    A configuration where a pair is not touching, or its patch has other than one point, is left
    to :meth:`PairLocator.__call__` (which raises the error naming it).
    """

    def __init__(self, locator: PairLocator, count: int) -> None:
        self.locator, self.tables = locator, locator.tables
        objects = len(locator.geometry.geometryObjects)
        self.rotations = np.zeros((count, objects, 3, 3))
        self.translations = np.zeros((count, objects, 3))
        self.distances = np.zeros((count, len(locator.pairs)))
        self.recorded = np.zeros(count, dtype=bool)

    def record(self, i: int, data: pin.Data) -> None:
        """Place the objects at ``data``'s joint placements and keep them with coal's distances (row i)."""
        locator, tables = self.locator, self.tables
        geometry, geometry_data = locator.geometry, locator.geometry_data
        pin.updateGeometryPlacements(locator.model, data, geometry, geometry_data)
        if tables.together:
            pin.computeDistances(geometry, geometry_data)
        else:
            for pair in locator.pairs:
                pin.computeDistance(geometry, geometry_data, pair.collision_pair)
        rotations, translations = locator.placements.stacked()
        self.rotations[i], self.translations[i] = rotations, translations
        self.distances[i] = [result.min_distance for result in tables.results]
        self.recorded[i] = True

    def finish(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points and normals (B, k, 3) [m] of the recorded rows, and the rows left to the locator (B,) bool."""
        t, recorded = self.tables, self.recorded
        count = len(recorded)
        points, normals = np.zeros((count, len(t.ties), 3)), np.zeros((count, len(t.ties), 3))
        every = recorded.all()
        rows = slice(None) if every else np.flatnonzero(recorded)
        point, normal = (points, normals) if every else (points[rows], normals[rows])
        try:
            fine = stacked_kernel().stacked_pair_contacts(
                self.rotations[rows], self.translations[rows], self.distances[rows], t.objects, t.shapes,
                t.vertices, t.normals, t.offsets, t.edges, t.tolerances, t.ties, point, normal,
            )
        except Exception:  # odd placements: every row one by one, where the error is named
            return points, normals, recorded.copy()
        if every:
            return points, normals, ~fine
        points[rows], normals[rows] = point, normal
        redo = np.zeros(count, dtype=bool)
        redo[rows] = ~fine
        return points, normals, redo


Placement = tuple[np.ndarray, np.ndarray]


def pair_contact(
    geometry: pin.GeometryModel,
    geometry_data: pin.GeometryData,
    pair: BoundPair,
    tolerance: float,
    placement_a: Placement,
    placement_b: Placement,
) -> tuple[np.ndarray, np.ndarray]:
    """Contact patch points (m, 3) and the normal (3,) of one pair at the current placements.

    ``placement_a``, ``placement_b``: (rotation (3, 3), translation (3,)) of the
    pair's objects, as in ``geometry_data.oMg``.
    """
    distance = signed_distance(geometry, geometry_data, pair)
    check_touching(pair, distance, tolerance)
    if pair.polytope_a is not None and pair.polytope_b is not None:
        contact = polytope_contact(
            pair.polytope_a, placement_a, pair.polytope_b, placement_b, tolerance, distance
        )
        check_touching(pair, contact.separation, tolerance)
        return contact.points, contact.normal
    return coal_patch(geometry, geometry_data, pair, tolerance)


def signed_distance(
    geometry: pin.GeometryModel, geometry_data: pin.GeometryData, pair: BoundPair
) -> float:
    """coal's signed distance [m] between the pair's objects (negative: penetration)."""
    geometry_data.distanceResults[pair.collision_pair].clear()
    result = pin.computeDistance(geometry, geometry_data, pair.collision_pair)
    return float(result.min_distance)


def check_touching(pair: BoundPair, distance: float, tolerance: float) -> None:
    """Raise :class:`jampin.exceptions.NotTouchingError` (naming ``pair.setting``) unless ``|distance| <= tolerance``."""
    if abs(distance) <= tolerance:
        return
    state = "apart" if distance > 0 else "penetrating"
    raise NotTouchingError(
        pair.name,
        f"objects {pair.object_a!r} and {pair.object_b!r} are {state}: signed distance "
        f"{distance:.6g} m exceeds the touching tolerance {tolerance:g} m at this configuration "
        f"(set by {pair.setting})",
        distance,
        tolerance,
        pair.setting,
    )


def coal_patch(
    geometry: pin.GeometryModel,
    geometry_data: pin.GeometryData,
    pair: BoundPair,
    tolerance: float,
) -> tuple[np.ndarray, np.ndarray]:
    """coal's contact patch of a pair with a curved shape: points (m, 3), normal A→B (3,)."""
    request = geometry_data.collisionRequests[pair.collision_pair]
    request.enable_contact = True
    request.num_max_contacts = 1
    request.security_margin = tolerance
    patch_request = geometry_data.contactPatchRequests[pair.collision_pair]
    patch_request.setPatchTolerance(tolerance)
    geometry_data.collisionResults[pair.collision_pair].clear()
    pin.computeCollision(geometry, geometry_data, pair.collision_pair)
    pin.computeContactPatch(geometry, geometry_data, pair.collision_pair)
    patches = geometry_data.contactPatchResults[pair.collision_pair]
    if patches.numContactPatches() == 0:
        raise ContactError(
            pair.name, f"coal found no contact patch between {pair.object_a!r} and {pair.object_b!r}"
        )
    patch = patches.getContactPatch(0)
    points = np.array([patch.getPoint(k) for k in range(patch.size())], dtype=float)
    normal = np.array(patch.getNormal(), dtype=float)
    return points, normal / np.linalg.norm(normal)


def merge_in_plane(points: np.ndarray, plane: np.ndarray, tolerance: float) -> np.ndarray:
    """Merge points whose projections onto the plane coincide within ``tolerance``.

    Each group is replaced by its mean, in order of first appearance. Shape (m', 3)
    (compiled: :func:`jampin.geometry.contact_kernel.merge_in_plane`).
    """
    return contact_kernel().merge_in_plane(np.ascontiguousarray(points, dtype=float), plane, tolerance)


def order_points(
    pair: BoundPair, placement_b: Placement, points: np.ndarray, tolerance: float
) -> np.ndarray:
    """The pair's points in contact order (anchors, else lexicographic in B's frame).

    ``placement_b``: (rotation (3, 3), translation (3,)) of object B in the world.
    """
    if len(points) != len(pair.names):
        raise ContactError(
            pair.name,
            f"coal found {len(points)} contact point(s) between {pair.object_a!r} and "
            f"{pair.object_b!r} but the pair declares {len(pair.names)} ({', '.join(pair.names)}); "
            "the contact changed (an edge or face came into or out of contact) or points= is wrong",
        )
    if len(points) == 1:
        return points
    rotation, translation = placement_b
    local = (points - translation) @ rotation
    if pair.anchors is not None:
        cost = np.sum((local[:, None, :] - pair.anchors[None, :, :]) ** 2, axis=2)
        from scipy.optimize import linear_sum_assignment  # not at import: scipy takes 0.3 s to load

        found, anchor = linear_sum_assignment(cost)
        order = found[np.argsort(anchor)]
    else:
        coordinates = local.tolist()
        order = sorted(range(len(points)), key=functools.cmp_to_key(
            lambda i, j: lexicographic(coordinates[i], coordinates[j], tolerance)
        ))
    return points[np.asarray(order, dtype=int)]


def lexicographic(first: Sequence[float], second: Sequence[float], tolerance: float) -> int:
    """Compare two points by x, then y, then z; coordinates within ``tolerance`` tie."""
    for a, b in zip(first, second):
        if abs(a - b) > tolerance:
            return -1 if a < b else 1
    return 0
