"""Convex polygons in a contact plane: 2D hulls and intersections of contact features (compiled).

The contact patch of two polytopes (:mod:`jampin.geometry.polytope`) is the intersection
of their contact features, projected onto the contact plane. A feature is a
point, a segment or a convex polygon given by its vertices; its hull drops
repeated points (within the tolerance) and collinear ones. The kernels are
numba functions (``cache=True``) called by :mod:`jampin.geometry.contact_kernel`; a point
list is an array (n, 2) [m] and the number of its rows in use.
"""

from __future__ import annotations

import math

import numpy as np

from jampin.compiled import kernel

#: Two polygon edges whose cross rate is below this are parallel (no crossing point).
PARALLEL_EDGES = 1e-15


@kernel()
def dedupe(points, count, tolerance):
    """The first ``count`` points with those within ``tolerance`` of an earlier kept one removed, order kept."""
    kept = np.empty((max(count, 1), 2))
    size = 0
    for i in range(count):
        x, y = points[i, 0], points[i, 1]
        repeated = False
        for k in range(size):
            dx, dy = x - kept[k, 0], y - kept[k, 1]
            if abs(dx) <= tolerance and abs(dy) <= tolerance and math.hypot(dx, dy) <= tolerance:
                repeated = True
                break
        if not repeated:
            kept[size, 0], kept[size, 1] = x, y
            size += 1
    return kept, size


@kernel()
def _before(first, second) -> bool:
    """Lexicographic order of two 2D points (x, then y)."""
    return first[0] < second[0] or (first[0] == second[0] and first[1] < second[1])


@kernel()
def _half_chain(ordered, count, step, tolerance):
    """One monotone chain of the hull over ``ordered`` (``step`` ±1), collinear points dropped."""
    chain = np.empty((count, 2))
    size = 0
    for n in range(count):
        p = ordered[n] if step > 0 else ordered[count - 1 - n]
        px, py = p[0], p[1]
        while size >= 2:
            ox, oy = chain[size - 2, 0], chain[size - 2, 1]
            ax, ay = chain[size - 1, 0], chain[size - 1, 1]
            left = (ax - ox) * (py - oy) - (ay - oy) * (px - ox)
            if left > tolerance * math.hypot(px - ox, py - oy):
                break
            size -= 1
        chain[size, 0], chain[size, 1] = px, py
        size += 1
    return chain, size


@kernel()
def extreme_pair(points, count):
    """The two points farthest apart (the last such pair in index order), in index order."""
    best, first, second = -1.0, 0, 0
    for i in range(count):
        for j in range(i + 1, count):
            distance = math.hypot(points[i, 0] - points[j, 0], points[i, 1] - points[j, 1])
            if distance >= best:
                best, first, second = distance, i, j
    pair = np.empty((2, 2))
    pair[0, 0], pair[0, 1] = points[first, 0], points[first, 1]  # not a slice copy: see jampin.compiled
    pair[1, 0], pair[1, 1] = points[second, 0], points[second, 1]
    return pair, 2


@kernel()
def hull(points, tolerance):
    """Convex hull of 2D points (n, 2), counter-clockwise, collinear points dropped.

    Returns one point when all lie within ``tolerance`` of each other and the
    two extreme points when they are collinear within ``tolerance``.
    """
    unique, count = dedupe(points, points.shape[0], tolerance)
    if count <= 2:
        return unique, count
    ordered = unique[:count].copy()
    for i in range(1, count):  # insertion sort, lexicographic
        point = ordered[i].copy()
        j = i - 1
        while j >= 0 and _before(point, ordered[j]):
            ordered[j + 1, 0], ordered[j + 1, 1] = ordered[j, 0], ordered[j, 1]  # not a slice copy: jampin.compiled
            j -= 1
        ordered[j + 1, 0], ordered[j + 1, 1] = point[0], point[1]
    lower, lower_size = _half_chain(ordered, count, 1, tolerance)
    upper, upper_size = _half_chain(ordered, count, -1, tolerance)
    size = lower_size - 1 + upper_size - 1
    if size < 3:
        return extreme_pair(unique, count)
    out = np.empty((size, 2))
    for i in range(lower_size - 1):  # element loops, not slice copies: see jampin.compiled
        out[i, 0], out[i, 1] = lower[i, 0], lower[i, 1]
    for i in range(upper_size - 1):
        out[lower_size - 1 + i, 0], out[lower_size - 1 + i, 1] = upper[i, 0], upper[i, 1]
    return out, size


@kernel()
def _offset(sx, sy, ex, ey, px, py) -> float:
    """Distance of point p to the left of the directed line s → e."""
    return ((ex - sx) * (py - sy) - (ey - sy) * (px - sx)) / math.hypot(sx - ex, sy - ey)


@kernel()
def clip_polygon(subject, subject_size, clip, clip_size, tolerance):
    """Sutherland–Hodgman: ``subject`` clipped by the convex CCW polygon ``clip``."""
    output, size = subject[:subject_size].copy(), subject_size
    for k in range(clip_size):
        if size == 0:
            break
        sx, sy = clip[k, 0], clip[k, 1]
        ex, ey = clip[(k + 1) % clip_size, 0], clip[(k + 1) % clip_size, 1]
        inside = np.empty(size)
        for i in range(size):
            inside[i] = _offset(sx, sy, ex, ey, output[i, 0], output[i, 1])
        kept = np.empty((2 * size, 2))
        count = 0
        for i in range(size):
            j = (i + 1) % size
            if inside[i] >= -tolerance:
                kept[count, 0], kept[count, 1] = output[i, 0], output[i, 1]  # not a slice copy: jampin.compiled
                count += 1
            if (inside[i] >= -tolerance) != (inside[j] >= -tolerance):
                fraction = inside[i] / (inside[i] - inside[j])
                kept[count, 0] = output[i, 0] + fraction * (output[j, 0] - output[i, 0])
                kept[count, 1] = output[i, 1] + fraction * (output[j, 1] - output[i, 1])
                count += 1
        output, size = kept, count
    return output, size


@kernel()
def clip_segment(segment, polygon, polygon_size, tolerance):
    """The part of ``segment`` (2, 2) inside the convex CCW ``polygon``, as its endpoints."""
    x0, y0, x1, y1 = segment[0, 0], segment[0, 1], segment[1, 0], segment[1, 1]
    low, high = 0.0, 1.0
    for k in range(polygon_size):
        sx, sy = polygon[k, 0], polygon[k, 1]
        ex, ey = polygon[(k + 1) % polygon_size, 0], polygon[(k + 1) % polygon_size, 1]
        inside_start = _offset(sx, sy, ex, ey, x0, y0)
        rate = _offset(sx, sy, ex, ey, x1, y1) - inside_start
        if abs(rate) < PARALLEL_EDGES:
            continue
        bound = -(inside_start + tolerance) / rate
        if rate > 0.0:
            low = max(low, bound)
        else:
            high = min(high, bound)
    ends = np.empty((2, 2))
    for row, t in enumerate((max(low, 0.0), min(high, 1.0))):
        ends[row, 0], ends[row, 1] = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
    return dedupe(ends, 2, tolerance)


@kernel()
def segment_segment(first, second, tolerance):
    """Intersection of two segments (2, 2): their crossing point, or the overlap's endpoints."""
    ax, ay, bx, by = first[0, 0], first[0, 1], first[1, 0], first[1, 1]
    cx, cy, dx, dy = second[0, 0], second[0, 1], second[1, 0], second[1, 1]
    d10, d11, d20, d21 = bx - ax, by - ay, dx - cx, dy - cy
    cross_value = d10 * d21 - d11 * d20
    length_1, length_2 = math.hypot(d10, d11), math.hypot(d20, d21)
    if abs(cross_value) > tolerance * min(length_1, length_2):
        along = ((cx - ax) * d21 - (cy - ay) * d20) / cross_value
        point = np.empty((1, 2))
        point[0, 0], point[0, 1] = ax + along * d10, ay + along * d11
        return point, 1
    ux, uy = d10 / length_1, d11 / length_1
    end_c, end_d = (cx - ax) * ux + (cy - ay) * uy, (dx - ax) * ux + (dy - ay) * uy
    low, high = max(0.0, min(end_c, end_d)), min(length_1, max(end_c, end_d))
    ends = np.empty((2, 2))
    ends[0, 0], ends[0, 1] = ax + low * ux, ay + low * uy
    ends[1, 0], ends[1, 1] = ax + high * ux, ay + high * uy
    return dedupe(ends, 2, tolerance)


@kernel()
def intersect_features(feature_a, has_a, feature_b, has_b, tolerance):
    """Vertices of the intersection of two convex features in the contact plane, (k, 2).

    A feature is its vertices in plane coordinates (a point, a segment or a
    polygon); ``has_a`` False stands for a half-space's whole plane (at least one
    of the two is a feature).
    """
    hull_a, size_a = hull(feature_a, tolerance) if has_a else (feature_a, 0)
    hull_b, size_b = hull(feature_b, tolerance) if has_b else (feature_b, 0)
    if not has_a:
        result, size = hull_b, size_b
    elif not has_b or size_a == 1:
        result, size = hull_a, size_a
    elif size_b == 1:
        result, size = hull_b, size_b
    elif size_a >= 3 and size_b >= 3:
        clipped, count = clip_polygon(hull_b, size_b, hull_a, size_a, tolerance)
        result, size = dedupe(clipped, count, tolerance)
    elif size_a == 2 and size_b == 2:
        result, size = segment_segment(hull_a, hull_b, tolerance)
    elif size_a == 2:
        result, size = clip_segment(hull_a, hull_b, size_b, tolerance)
    else:
        result, size = clip_segment(hull_b, hull_a, size_a, tolerance)
    return result[:size].copy()
