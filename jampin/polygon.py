"""Convex polygons in a contact plane: 2D hulls and intersections of contact features.

The contact patch of two polytopes (:mod:`jampin.polytope`) is the intersection
of their contact features, projected onto the contact plane. The 2D work is
done on Python floats: with at most a few dozen vertices that is far cheaper
than numpy calls.
"""

from __future__ import annotations

import math

import numpy as np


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
