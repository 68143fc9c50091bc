"""The contact geometry as numpy and Python code: the oracle of the compiled kernels.

The reference implementation that jampin's contact geometry had before it was
compiled (:mod:`jampin.geometry.contact_kernel`, :mod:`jampin.geometry.polygon`): the
separating-axis search with numpy (:func:`polytope_contact`), the contact
patch with 2D work on Python floats (:func:`intersect_features`), and the
undeclared-pair check with its bounding-sphere test alone (:func:`sphere_check`).
The tests hold the compiled code equal to it to 1e-12.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from jampin.exceptions import PenetrationError
from jampin.geometry.polytope import Polytope, PolytopeContact


def edge_crosses(a: Polytope, b_edges_in_a: np.ndarray) -> np.ndarray:
    """Unit cross products of A's edges with B's (both in A's frame), ± each, shape (2c, 3)."""
    count_a, count_b = len(a.edges), len(b_edges_in_a)
    skews = [np.array([[0.0, -e[2], e[1]], [e[2], 0.0, -e[0]], [-e[1], e[0], 0.0]]) for e in a.edges]
    edge_skews = np.vstack(skews) if skews else np.zeros((0, 3))
    crosses = (edge_skews @ b_edges_in_a.T).reshape(count_a, 3, count_b).transpose(0, 2, 1)
    crosses = crosses.reshape(count_a * count_b, 3)
    norms = np.sqrt(np.einsum("ij,ij->i", crosses, crosses))
    keep = norms > 1e-6
    crosses = crosses[keep] / norms[keep, None]
    return np.vstack([crosses, -crosses])


def polytope_contact(
    a: Polytope,
    placement_a: tuple[np.ndarray, np.ndarray],
    b: Polytope,
    placement_b: tuple[np.ndarray, np.ndarray],
    feature_tolerance: float,
    distance: float | None = None,
) -> PolytopeContact:
    """:func:`jampin.geometry.polytope.polytope_contact` in numpy (same arguments, same result)."""
    rot_a, pos_a = placement_a
    rot_b, pos_b = placement_b
    if a.halfspace and b.halfspace:
        raise ValueError("two half-spaces have no contact patch")
    if a.halfspace or b.halfspace:
        return halfspace_contact(a, rot_a, pos_a, b, rot_b, pos_b, feature_tolerance)
    relative = rot_a.T @ rot_b
    b_vertices = b.vertices @ relative.T + rot_a.T @ (pos_b - pos_a)
    axes = np.vstack([a.normals, b.normals @ -relative.T])
    projected_a, projected_b = a.vertices @ axes.T, b_vertices @ axes.T
    top_a, bottom_b = projected_a.max(axis=0), projected_b.min(axis=0)
    separations = bottom_b - top_a
    if distance is None or separations.max() < distance - 1e-3 * feature_tolerance:
        axes = np.vstack([axes, edge_crosses(a, b.edges @ relative.T)])
        projected_a, projected_b = a.vertices @ axes.T, b_vertices @ axes.T
        top_a, bottom_b = projected_a.max(axis=0), projected_b.min(axis=0)
        separations = bottom_b - top_a
    tie = 1e-12 * (a.radius + b.radius)
    index = int(np.argmax(separations >= separations.max() - tie))
    feature_a = a.vertices[projected_a[:, index] >= top_a[index] - feature_tolerance]
    feature_b = b_vertices[projected_b[:, index] <= bottom_b[index] + feature_tolerance]
    local = patch(axes[index], top_a[index], bottom_b[index], feature_a, feature_b, feature_tolerance)
    return PolytopeContact(
        local.separation, rot_a @ local.normal, local.points @ rot_a.T + pos_a
    )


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
    if a.halfspace:
        normal = rot_a @ a.normals[0]
        top = float(a.offsets[0] + normal @ pos_a)
        world_b = b.vertices @ rot_b.T + pos_b
        heights = world_b @ normal
        bottom = float(heights.min())
        feature = world_b[heights <= bottom + feature_tolerance]
        return patch(normal, top, bottom, None, feature, feature_tolerance)
    normal = -(rot_b @ b.normals[0])
    bottom = float(-(b.offsets[0] + (rot_b @ b.normals[0]) @ pos_b))
    world_a = a.vertices @ rot_a.T + pos_a
    heights = world_a @ normal
    top = float(heights.max())
    feature = world_a[heights >= top - feature_tolerance]
    return patch(normal, top, bottom, feature, None, feature_tolerance)


def patch(
    normal: np.ndarray,
    top_a: float,
    bottom_b: float,
    feature_a: np.ndarray | None,
    feature_b: np.ndarray | None,
    tolerance: float,
) -> PolytopeContact:
    """The contact patch on the mid-plane between A's support plane and B's.

    A feature is the world vertices of a body within tolerance of its support
    plane (None for a half-space's whole plane). A single vertex on either
    side is the whole patch; otherwise the features are intersected in the plane.
    """
    middle = 0.5 * (top_a + bottom_b)
    separation = float(bottom_b - top_a)
    for feature in (feature_a, feature_b):
        if feature is not None and len(feature) == 1:
            point = feature[0] + (middle - feature[0] @ normal) * normal
            return PolytopeContact(separation, normal, point.reshape(1, 3))
    tangents = plane_basis(normal)
    flat = intersect_features(
        None if feature_a is None else feature_a @ tangents,
        None if feature_b is None else feature_b @ tangents,
        tolerance,
    )
    return PolytopeContact(separation, normal, middle * normal + flat @ tangents.T)


def plane_basis(normal: np.ndarray) -> np.ndarray:
    """Two unit tangents orthogonal to ``normal``, as columns, shape (3, 2).

    ``t₁ = n × e`` for the world axis e least aligned with n, ``t₂ = n × t₁``
    (computed on Python floats: this runs once per contact patch).
    """
    n0, n1, n2 = normal.tolist()
    magnitudes = [abs(n0), abs(n1), abs(n2)]
    axis = magnitudes.index(min(magnitudes))
    if axis == 0:
        t = (0.0, n2, -n1)
    elif axis == 1:
        t = (-n2, 0.0, n0)
    else:
        t = (n1, -n0, 0.0)
    length = math.sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2])
    t0, t1, t2 = t[0] / length, t[1] / length, t[2] / length
    return np.array([[t0, n1 * t2 - n2 * t1], [t1, n2 * t0 - n0 * t2], [t2, n0 * t1 - n1 * t0]])


Point2 = tuple[float, float]


def intersect_features(
    feature_a: np.ndarray | None, feature_b: np.ndarray | None, tolerance: float
) -> np.ndarray:
    """Vertices of the intersection of two convex features in the contact plane, shape (k, 2).

    A feature is its vertices in plane coordinates (a point, a segment or a
    polygon), or None for a half-space's whole plane. The 2D work is done on
    Python floats: with at most a few dozen vertices that is far cheaper than
    numpy calls.
    """
    hull_a = None if feature_a is None else hull_2d(feature_a.tolist(), tolerance)
    hull_b = None if feature_b is None else hull_2d(feature_b.tolist(), tolerance)
    if hull_a is None:
        result = hull_b
    elif hull_b is None or len(hull_a) == 1:
        result = hull_a
    elif len(hull_b) == 1:
        result = hull_b
    elif len(hull_a) >= 3 and len(hull_b) >= 3:
        result = dedupe(clip_polygon(hull_b, hull_a, tolerance), tolerance)
    elif len(hull_a) == 2 and len(hull_b) == 2:
        result = segment_segment(hull_a, hull_b, tolerance)
    else:
        segment, polygon = (hull_a, hull_b) if len(hull_a) == 2 else (hull_b, hull_a)
        result = clip_segment(segment, polygon, tolerance)
    return np.array(result, dtype=float).reshape(-1, 2)


def hull_2d(points: list[list[float]], tolerance: float) -> list[Point2]:
    """Convex hull of 2D points, counter-clockwise, collinear points dropped.

    Returns one point when all lie within ``tolerance`` of each other and the
    two extreme points when they are collinear within ``tolerance``.
    """
    unique = dedupe([(p[0], p[1]) for p in points], tolerance)
    if len(unique) <= 2:
        return unique
    ordered = sorted(unique)

    def half(sequence: list[Point2]) -> list[Point2]:
        chain: list[Point2] = []
        for px, py in sequence:
            while len(chain) >= 2:
                (ox, oy), (ax, ay) = chain[-2], chain[-1]
                left = (ax - ox) * (py - oy) - (ay - oy) * (px - ox)
                if left > tolerance * math.hypot(px - ox, py - oy):
                    break
                chain.pop()
            chain.append((px, py))
        return chain

    hull = half(ordered)[:-1] + half(ordered[::-1])[:-1]
    if len(hull) < 3:
        return extreme_pair(unique)
    return hull


def distance(first: Point2, second: Point2) -> float:
    """Euclidean distance of two 2D points."""
    return math.hypot(first[0] - second[0], first[1] - second[1])


def turn(o: Point2, a: Point2, b: Point2) -> float:
    """z component of ``(a − o) × (b − o)`` (positive for a left turn)."""
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def extreme_pair(points: list[Point2]) -> list[Point2]:
    """The two points farthest apart, in their input order."""
    pairs = [(distance(p, q), i, j) for i, p in enumerate(points) for j, q in enumerate(points) if i < j]
    _, i, j = max(pairs)
    return [points[i], points[j]]


def dedupe(points: list[Point2], tolerance: float) -> list[Point2]:
    """Points with those within ``tolerance`` of an earlier one removed, order kept."""
    kept: list[Point2] = []
    for x, y in points:
        for kx, ky in kept:
            if abs(x - kx) <= tolerance and abs(y - ky) <= tolerance and math.hypot(x - kx, y - ky) <= tolerance:
                break
        else:
            kept.append((x, y))
    return kept


def signed_offset(start: Point2, end: Point2, point: Point2) -> float:
    """Distance of ``point`` to the left of the directed line ``start → end``."""
    return turn(start, end, point) / distance(start, end)


def clip_polygon(subject: list[Point2], clip: list[Point2], tolerance: float) -> list[Point2]:
    """Sutherland–Hodgman: ``subject`` clipped by the convex CCW polygon ``clip``."""
    output = subject
    for k in range(len(clip)):
        if not output:
            break
        start, end = clip[k], clip[(k + 1) % len(clip)]
        inside = [signed_offset(start, end, p) for p in output]
        kept: list[Point2] = []
        for i, point in enumerate(output):
            j = (i + 1) % len(output)
            if inside[i] >= -tolerance:
                kept.append(point)
            if (inside[i] >= -tolerance) != (inside[j] >= -tolerance):
                fraction = inside[i] / (inside[i] - inside[j])
                other = output[j]
                kept.append(
                    (point[0] + fraction * (other[0] - point[0]), point[1] + fraction * (other[1] - point[1]))
                )
        output = kept
    return output


def clip_segment(segment: list[Point2], polygon: list[Point2], tolerance: float) -> list[Point2]:
    """The part of ``segment`` inside the convex CCW ``polygon``, as its endpoints."""
    (x0, y0), (x1, y1) = segment
    low, high = 0.0, 1.0
    for k in range(len(polygon)):
        start, end = polygon[k], polygon[(k + 1) % len(polygon)]
        inside_start = signed_offset(start, end, (x0, y0))
        rate = signed_offset(start, end, (x1, y1)) - inside_start
        if abs(rate) < 1e-15:
            continue
        bound = -(inside_start + tolerance) / rate
        if rate > 0.0:
            low = max(low, bound)
        else:
            high = min(high, bound)
    ends = [(x0 + t * (x1 - x0), y0 + t * (y1 - y0)) for t in (max(low, 0.0), min(high, 1.0))]
    return dedupe(ends, tolerance)


def segment_segment(first: list[Point2], second: list[Point2], tolerance: float) -> list[Point2]:
    """Intersection of two segments: their crossing point, or the overlap's endpoints."""
    (ax, ay), (bx, by) = first
    (cx, cy), (dx, dy) = second
    d1, d2 = (bx - ax, by - ay), (dx - cx, dy - cy)
    cross_value = d1[0] * d2[1] - d1[1] * d2[0]
    length_1, length_2 = math.hypot(*d1), math.hypot(*d2)
    if abs(cross_value) > tolerance * min(length_1, length_2):
        along = ((cx - ax) * d2[1] - (cy - ay) * d2[0]) / cross_value
        return [(ax + along * d1[0], ay + along * d1[1])]
    ux, uy = d1[0] / length_1, d1[1] / length_1
    ends = [(cx - ax) * ux + (cy - ay) * uy, (dx - ax) * ux + (dy - ay) * uy]
    low, high = max(0.0, min(ends)), min(length_1, max(ends))
    return dedupe([(ax + low * ux, ay + low * uy), (ax + high * ux, ay + high * uy)], tolerance)


def sphere_check(check, data: pin.Data) -> tuple[str, ...]:
    """:meth:`jampin.geometry.clearance.UndeclaredCheck.check` with the bounding-sphere test alone (numpy)."""
    pairs = check.pairs
    if not len(pairs):
        return ()
    geometry, geometry_data, tolerance = pairs.geometry, check.data, check.tolerance
    finite = np.isfinite(pairs.radii)
    first, second = pairs.objects[:, 0], pairs.objects[:, 1]
    spheres = np.flatnonzero(finite[first] & finite[second])
    planes = np.flatnonzero(~(finite[first] & finite[second]))
    plane_first = ~finite[first[planes]]
    plane = np.where(plane_first, first[planes], second[planes])
    other = np.where(plane_first, second[planes], first[planes])
    plane_normals = np.array([pairs.planes[k][0] for k in plane]).reshape(-1, 3)
    plane_offsets = np.array([pairs.planes[k][1] for k in plane])
    pin.updateGeometryPlacements(check.model, data, geometry, geometry_data)
    placed = np.array([geometry_data.oMg[k].homogeneous for k in range(len(pairs.radii))])
    rotations, translations = placed[:, :3, :3], placed[:, :3, 3]
    centres = np.einsum("oij,oj->oi", rotations, pairs.centres) + translations
    radii = pairs.radii
    gap = np.empty(len(pairs))
    a, b = first[spheres], second[spheres]
    gap[spheres] = np.linalg.norm(centres[a] - centres[b], axis=1) - radii[a] - radii[b]
    if len(planes):
        normals = np.einsum("pij,pj->pi", rotations[plane], plane_normals)
        offsets = plane_offsets + np.einsum("pi,pi->p", normals, translations[plane])
        heights = np.einsum("pi,pi->p", normals, centres[other]) - offsets
        gap[planes] = heights - radii[other]
    touching = []
    for k in np.flatnonzero(gap <= tolerance):
        result = geometry_data.collisionResults[int(k)]
        result.clear()
        if not pin.computeCollision(geometry, geometry_data, int(k)):
            continue
        depth = -min(result.getContact(c).penetration_depth for c in range(result.numContacts()))
        name_a, name_b = pairs.pairs[int(k)]
        if depth > tolerance:
            raise PenetrationError(name_a, name_b, depth, tolerance)
        touching.append(f"{name_a}/{name_b}")
    return tuple(touching)


def tangent_bases(normals: np.ndarray, plane: np.ndarray | None) -> np.ndarray:
    """:func:`jampin.contacts.frames.tangent_bases` in numpy: (..., r, 3)."""
    def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                         a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)

    if plane is not None:
        return cross(np.broadcast_to(plane, normals.shape), normals)[..., None, :]
    axis = np.eye(3)[np.argmin(np.abs(normals), axis=-1)]
    t1 = cross(normals, axis)
    t1 /= np.sqrt((t1 * t1).sum(axis=-1, keepdims=True))
    return np.stack([t1, cross(normals, t1)], axis=-2)


def merge_in_plane(points: np.ndarray, plane: np.ndarray, tolerance: float) -> np.ndarray:
    """:func:`jampin.geometry.pair_points.merge_in_plane` on Python floats."""
    projected = (points - np.outer(points @ plane, plane)).tolist()
    groups: list[list[int]] = []
    for index, point in enumerate(projected):
        for group in groups:
            if math.dist(projected[group[0]], point) <= tolerance:
                group.append(index)
                break
        else:
            groups.append([index])
    if len(groups) == len(points):
        return points
    rows = points.tolist()
    means = [[sum(rows[i][k] for i in group) / len(group) for k in range(3)] for group in groups]
    return np.array(means)
