"""Exact contact features of touching convex polytopes (boxes, convex hulls, half-spaces).

coal's GJK/EPA gives signed distances to about 1e-10 m but contact normals only to
about 1e-5 rad when two faces touch, and its contact patch, cut with a tolerance
around that tilted normal, then loses corners (a box face on a box face comes back
as one point). For polytopes the exact answer is cheap, so jampin computes it
here, by the separating-axis theorem:

* the contact normal is the candidate axis (face normals of A, negated face
  normals of B, normalized cross products of their edge directions) with the
  largest separation ``min_B a·x − max_A a·x``; for touching or slightly
  penetrating polytopes that separation is the signed distance;
* the contact feature of each body is its set of vertices within a tolerance of
  its support plane along that normal (a vertex, an edge or a face);
* the contact patch is the intersection of the two features projected onto the
  contact plane, a convex polygon whose vertices are the contact points
  (the paper's "edge contact modelled by its two corners").

All functions work on world-coordinate arrays; nothing here knows Pinocchio.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import coal
import numpy as np

from jampin.geometry.kernels import contact_kernel

#: A triangle normal, a hull's rank or an axis shorter than this (relative to the largest, or to
#: the bodies' radii) is degenerate.
DEGENERATE = 1e-12
#: Two unit directions closer than this are the same one.
SAME_DIRECTION = 1e-9


@dataclass(frozen=True)
class Polytope:
    """A convex polytope in its own frame.

    Attributes:
        vertices: vertices [m], shape (m, 3); empty for a half-space.
        normals: outward unit face normals, shape (f, 3).
        offsets: face offsets [m], shape (f,): the faces are ``normals @ x <= offsets``.
        edges: unit edge directions (deduplicated up to sign), shape (e, 3).
        halfspace: True for a half-space (one face, no vertices).
        radius: largest vertex distance from the frame origin [m] (0 for a half-space).
    """

    vertices: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    edges: np.ndarray
    halfspace: bool = False
    radius: float = field(init=False)

    def __post_init__(self) -> None:
        radius = float(np.max(np.linalg.norm(self.vertices, axis=1), initial=0.0))
        object.__setattr__(self, "radius", radius)


def box_polytope(half_sides: np.ndarray) -> Polytope:
    """The polytope of a coal ``Box`` with half side lengths ``half_sides`` [m], shape (3,)."""
    signs = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)], dtype=float)
    axes = np.eye(3)
    return Polytope(
        signs * half_sides,
        np.vstack([axes, -axes]),
        np.concatenate([half_sides, half_sides]),
        axes,
    )


def halfspace_polytope(normal: np.ndarray, offset: float) -> Polytope:
    """The polytope of a coal ``Halfspace`` ``normal @ x <= offset`` (solid)."""
    return Polytope(
        np.zeros((0, 3)), normal.reshape(1, 3), np.array([offset]), np.zeros((0, 3)), True
    )


def convex_polytope(convex: coal.Convex) -> Polytope:
    """The polytope of a triangulated coal ``Convex`` (e.g. a mesh's convex hull).

    Coplanar triangles are merged into faces and parallel edges into one
    direction, so the separating-axis search stays small.
    """
    points = np.array(convex.points(), dtype=float)
    triangles = np.array(
        [[convex.polygons(i)[k] for k in range(3)] for i in range(convex.num_polygons)], dtype=int
    )
    a, b, c = points[triangles[:, 0]], points[triangles[:, 1]], points[triangles[:, 2]]
    normals = cross(b - a, c - a)
    lengths = np.linalg.norm(normals, axis=1)
    keep = lengths > DEGENERATE * max(float(np.max(lengths, initial=0.0)), 1e-300)
    normals = normals[keep] / lengths[keep, None]
    centroid = points.mean(axis=0)
    flip = np.einsum("ij,ij->i", normals, a[keep] - centroid) < 0.0
    normals[flip] *= -1.0
    normals = unique_directions(normals, signed=True)
    offsets = np.max(points @ normals.T, axis=0)
    edges = np.vstack([b - a, c - b, a - c])
    edge_lengths = np.linalg.norm(edges, axis=1)
    edges = edges[edge_lengths > 0.0] / edge_lengths[edge_lengths > 0.0, None]
    return Polytope(points, normals, offsets, unique_directions(edges, signed=False))


def unique_directions(directions: np.ndarray, signed: bool, tolerance: float = SAME_DIRECTION) -> np.ndarray:
    """Unit directions with (near-)duplicates removed; ``signed=False`` also merges ±d.

    Each direction is kept unless an earlier kept one lies within ``tolerance``;
    neighbours are found with a k-d tree, so the cost is O(n log n).
    """
    directions = np.asarray(directions, dtype=float).reshape(-1, 3)
    if not signed:
        leading = directions[np.arange(len(directions)), np.argmax(np.abs(directions), axis=1)]
        directions = np.where((leading < 0.0)[:, None], -directions, directions)
    if len(directions) < 2:
        return directions.copy()
    from scipy.spatial import cKDTree  # here, not at import: scipy.spatial takes 0.3 s to load

    neighbours = cKDTree(directions).query_ball_point(directions, tolerance)
    dropped = np.zeros(len(directions), dtype=bool)
    kept = []
    for index, close in enumerate(neighbours):
        if dropped[index]:
            continue
        kept.append(index)
        dropped[close] = True
    return directions[kept]


#: A mesh's convex hull is used with at most this many vertices (the largest hull of a
#: collision mesh of example-robot-data 6 outside z1's gripper has 220).
MAX_HULL_VERTICES = 256
#: ... and is computed from at most this many distinct mesh vertices (qhull takes ~1 s).
MAX_HULL_INPUT = 100_000


#: Two polytopes are searched for their contact only if their edge directions give at
#: most this many cross products (each a candidate axis projected on every vertex).
MAX_EDGE_PAIRS = 10_000


def check_edge_pairs(a: Polytope, b: Polytope) -> str | None:
    """Why the contact of ``a`` and ``b`` would be too costly to search, or None."""
    if a.halfspace or b.halfspace or len(a.edges) * len(b.edges) <= MAX_EDGE_PAIRS:
        return None
    return (
        f"the two convex shapes have {len(a.edges)} and {len(b.edges)} edge directions, whose "
        f"{len(a.edges) * len(b.edges)} pairs exceed the {MAX_EDGE_PAIRS} the exact contact search "
        "takes; use a primitive (box, sphere, ...) for one of them or simpler meshes"
    )


def bounded_hull(vertices: np.ndarray, name: str) -> coal.ConvexBase:
    """The convex hull of a mesh's vertices [m], shape (n, 3), in bounded time.

    Raises:
        ValueError: naming ``name``, when the mesh has more than ``MAX_HULL_INPUT``
            distinct vertices or its hull more than ``MAX_HULL_VERTICES`` (the
            contact search grows with the hull's edges squared), or is flat.
    """
    points = np.unique(np.asarray(vertices, dtype=float).reshape(-1, 3), axis=0)
    if len(points) > MAX_HULL_INPUT:
        raise ValueError(
            f"mesh {name!r} has {len(points)} distinct vertices, more than the {MAX_HULL_INPUT} "
            "whose convex hull jampin computes; simplify the mesh or model the part with primitives"
        )
    if len(points) < 4 or np.linalg.matrix_rank(points[1:] - points[0], tol=DEGENERATE) < 3:
        raise ValueError(f"mesh {name!r} is flat or degenerate: it has no solid convex hull")
    stacked = coal.StdVec_Vec3s()
    stacked.extend(points)
    hull = coal.ConvexBase.convexHull(stacked, True, None)
    if hull.num_points > MAX_HULL_VERTICES:
        raise ValueError(
            f"the convex hull of mesh {name!r} has {hull.num_points} vertices, more than the "
            f"{MAX_HULL_VERTICES} jampin uses; simplify the mesh (e.g. a decimated collision mesh) "
            "or model the part with primitives"
        )
    return hull


@dataclass(frozen=True)
class PolytopeContact:
    """The exact contact of two touching polytopes A and B.

    Attributes:
        separation: signed distance along the normal [m] (negative: penetration).
        normal: unit normal from A into B (the force direction on B), shape (3,).
        points: contact patch vertices on the mid-plane [m], shape (k, 3).
    """

    separation: float
    normal: np.ndarray
    points: np.ndarray


def cross(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """Cross products along the last axis (broadcasting); faster than ``np.cross`` for 3-vectors."""
    a0, a1, a2 = first[..., 0], first[..., 1], first[..., 2]
    b0, b1, b2 = second[..., 0], second[..., 1], second[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def polytope_contact(
    a: Polytope,
    placement_a: tuple[np.ndarray, np.ndarray],
    b: Polytope,
    placement_b: tuple[np.ndarray, np.ndarray],
    feature_tolerance: float,
    distance: float | None = None,
) -> PolytopeContact:
    """Normal, signed separation and contact patch of two touching polytopes.

    The search runs in A's frame (compiled: :func:`jampin.geometry.contact_kernel.separating_contact`).
    When coal's signed ``distance`` is given and
    a face normal already separates the bodies by that much (within
    ``1e-3 · feature_tolerance``), the edge–edge axes are skipped: the contact
    is on a face, which is the common case and 2× cheaper. Candidate axes, in this order (ties in
    separation go to the first): A's face normals, B's negated face normals,
    ± the normalized cross products of their edge directions.

    Args:
        a, b: the polytopes in their own frames.
        placement_a, placement_b: ``(rotation (3, 3), translation (3,))`` of each
            polytope's frame in the world.
        feature_tolerance: a vertex within this distance [m] of its body's support
            plane belongs to the contact feature.

    Returns:
        The contact in world coordinates.
    """
    rot_a, pos_a = placement_a
    rot_b, pos_b = placement_b
    if a.halfspace and b.halfspace:
        raise ValueError("two half-spaces have no contact patch")
    if a.halfspace or b.halfspace:
        return halfspace_contact(a, rot_a, pos_a, b, rot_b, pos_b, feature_tolerance)
    separation, normal, points = contact_kernel().separating_contact(
        a.vertices, a.normals, a.edges, b.vertices, b.normals, b.edges, rot_a, pos_a, rot_b, pos_b,
        feature_tolerance, 0.0 if distance is None else distance, distance is not None,
        DEGENERATE * (a.radius + b.radius),
    )
    return PolytopeContact(separation, normal, points)


def halfspace_contact(
    a: Polytope,
    rot_a: np.ndarray,
    pos_a: np.ndarray,
    b: Polytope,
    rot_b: np.ndarray,
    pos_b: np.ndarray,
    feature_tolerance: float,
) -> PolytopeContact:
    """Contact of a polytope with a half-space: the half-space's normal, the other's support feature."""
    plane_first = a.halfspace
    plane, rot_p, pos_p, body, rot, pos = (a, rot_a, pos_a, b, rot_b, pos_b) if plane_first else (b, rot_b, pos_b, a, rot_a, pos_a)
    separation, normal, points = contact_kernel().halfspace_support(
        plane.normals[0], float(plane.offsets[0]), rot_p, pos_p, body.vertices, rot, pos, feature_tolerance, plane_first
    )
    return PolytopeContact(separation, normal, points)
