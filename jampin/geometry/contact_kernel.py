"""Compiled kernels (numba) of the per-configuration contact geometry.

* :func:`separating_contact`: the separating-axis search of two polytopes and
  their contact features (the method of :mod:`jampin.geometry.polytope`), and the
  contact point when one feature is a single vertex;
* :func:`halfspace_support`: the same for a polytope on a half-space;
* :func:`merge_in_plane`: a planar analysis's merging of points that coincide in its plane;
* :func:`face_patch`: the contact patch of two features on their mid-plane, in the tangents of
  :func:`jampin.contacts.frame_kernel.plane_basis`.

The module is imported on first use (:mod:`jampin.geometry.kernels`; numba
itself takes ~0.5 s to import); the kernels are compiled once and cached on disk
(``cache=True``). Arrays are float64; rotations (3, 3) and translations (3,)
are the placements of the polytopes' frames in the world [m].
"""

from __future__ import annotations

import math

import numpy as np

from jampin.compiled import kernel
from jampin.contacts.frame_kernel import plane_basis
from jampin.geometry.polygon import intersect_features

#: Two edge directions whose cross product is shorter than this are parallel: no axis.
PARALLEL = 1e-6


@kernel()
def _mat_t_vec(rotation: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``rotationᵀ @ vector``, shape (3,)."""
    out = np.empty(3)
    for i in range(3):
        out[i] = rotation[0, i] * vector[0] + rotation[1, i] * vector[1] + rotation[2, i] * vector[2]
    return out


@kernel()
def _mat_vec(rotation: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``rotation @ vector``, shape (3,)."""
    out = np.empty(3)
    for i in range(3):
        out[i] = rotation[i, 0] * vector[0] + rotation[i, 1] * vector[1] + rotation[i, 2] * vector[2]
    return out


@kernel()
def _support_point(vertex: np.ndarray, middle: float, normal: np.ndarray) -> np.ndarray:
    """``vertex`` moved along ``normal`` onto the mid-plane ``normal·x = middle``."""
    step = middle - (vertex[0] * normal[0] + vertex[1] * normal[1] + vertex[2] * normal[2])
    out = np.empty(3)
    for i in range(3):
        out[i] = vertex[i] + step * normal[i]
    return out


@kernel()
def separating_contact(
    vertices_a, normals_a, edges_a, vertices_b, normals_b, edges_b,
    rot_a, pos_a, rot_b, pos_b, tolerance, distance, use_distance, tie,
):
    """Separating axis and contact features of polytopes A and B (frames placed in the world).

    The search runs in A's frame over the candidate axes, in this order: A's
    face normals, B's negated face normals, then (unless ``use_distance`` and a
    face axis already separates by ``distance − 1e-3·tolerance``) the normalized
    cross products of the edge directions, all with + sign, then all with −.
    The axis is the first whose separation ``min_B a·x − max_A a·x`` is within
    ``tie`` of the largest.

    The features are the vertices within ``tolerance`` of each body's support
    plane along the axis; the patch is their intersection (:func:`face_patch`),
    or the vertex when a feature is one vertex (A's tried first).

    Returns:
        ``(separation [m], normal (3,), points (k, 3))`` in the world: the
        separation along the axis (negative: penetration), the axis, the patch.
    """
    count_a, count_b = vertices_a.shape[0], vertices_b.shape[0]
    relative = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            relative[i, j] = rot_a[0, i] * rot_b[0, j] + rot_a[1, i] * rot_b[1, j] + rot_a[2, i] * rot_b[2, j]
    shift = np.empty(3)
    for k in range(3):
        shift[k] = pos_b[k] - pos_a[k]
    offset = _mat_t_vec(rot_a, shift)
    b_local = np.empty((count_b, 3))
    for m in range(count_b):
        for i in range(3):
            b_local[m, i] = (
                vertices_b[m, 0] * relative[i, 0] + vertices_b[m, 1] * relative[i, 1]
                + vertices_b[m, 2] * relative[i, 2] + offset[i]
            )
    faces_a, faces_b = normals_a.shape[0], normals_b.shape[0]
    crossing = edges_a.shape[0] * edges_b.shape[0]
    axes = np.empty((faces_a + faces_b + 2 * crossing, 3))
    for f in range(faces_a):
        for i in range(3):
            axes[f, i] = normals_a[f, i]
    for f in range(faces_b):
        for i in range(3):
            axes[faces_a + f, i] = -(
                normals_b[f, 0] * relative[i, 0] + normals_b[f, 1] * relative[i, 1] + normals_b[f, 2] * relative[i, 2]
            )
    top = np.empty(axes.shape[0])
    bottom = np.empty(axes.shape[0])
    count = faces_a + faces_b
    _project(vertices_a, b_local, axes, 0, count, top, bottom)
    best = -np.inf
    for x in range(count):
        best = max(best, bottom[x] - top[x])
    if not use_distance or best < distance - 1e-3 * tolerance:
        edges_b_local = np.empty((edges_b.shape[0], 3))
        for j in range(edges_b.shape[0]):
            for i in range(3):
                edges_b_local[j, i] = (
                    edges_b[j, 0] * relative[i, 0] + edges_b[j, 1] * relative[i, 1] + edges_b[j, 2] * relative[i, 2]
                )
        kept = 0
        for i in range(edges_a.shape[0]):
            e0, e1, e2 = edges_a[i, 0], edges_a[i, 1], edges_a[i, 2]
            for j in range(edges_b_local.shape[0]):
                f0, f1, f2 = edges_b_local[j, 0], edges_b_local[j, 1], edges_b_local[j, 2]
                c0, c1, c2 = e1 * f2 - e2 * f1, e2 * f0 - e0 * f2, e0 * f1 - e1 * f0
                norm = math.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
                if norm > PARALLEL:
                    axes[count + kept, 0] = c0 / norm
                    axes[count + kept, 1] = c1 / norm
                    axes[count + kept, 2] = c2 / norm
                    kept += 1
        for c in range(kept):
            for i in range(3):
                axes[count + kept + c, i] = -axes[count + c, i]
        _project_both_signs(vertices_a, b_local, axes, count, kept, top, bottom)
        count += 2 * kept
        for x in range(faces_a + faces_b, count):
            best = max(best, bottom[x] - top[x])
    index = 0
    for x in range(count):
        if bottom[x] - top[x] >= best - tie:
            index = x
            break
    axis = axes[index].copy()
    mask_a = np.empty(count_a, dtype=np.bool_)
    mask_b = np.empty(count_b, dtype=np.bool_)
    first_a, first_b, in_a, in_b = -1, -1, 0, 0
    for m in range(count_a):
        height = vertices_a[m, 0] * axis[0] + vertices_a[m, 1] * axis[1] + vertices_a[m, 2] * axis[2]
        mask_a[m] = height >= top[index] - tolerance
        if mask_a[m]:
            in_a += 1
            first_a = m if first_a < 0 else first_a
    for m in range(count_b):
        height = b_local[m, 0] * axis[0] + b_local[m, 1] * axis[1] + b_local[m, 2] * axis[2]
        mask_b[m] = height <= bottom[index] + tolerance
        if mask_b[m]:
            in_b += 1
            first_b = m if first_b < 0 else first_b
    middle = 0.5 * (top[index] + bottom[index])
    normal = _mat_vec(rot_a, axis)
    if in_a == 1 or in_b == 1:
        vertex = vertices_a[first_a] if in_a == 1 else b_local[first_b]
        local = _support_point(vertex, middle, axis).reshape(1, 3)
    else:
        local = face_patch(axis, middle, vertices_a[mask_a], True, b_local[mask_b], True, tolerance)
    points = np.empty(local.shape)
    for k in range(local.shape[0]):
        for i in range(3):
            points[k, i] = rot_a[i, 0] * local[k, 0] + rot_a[i, 1] * local[k, 1] + rot_a[i, 2] * local[k, 2] + pos_a[i]
    return bottom[index] - top[index], normal, points


@kernel()
def _project(vertices_a, b_local, axes, start, stop, top, bottom) -> None:
    """``top[x] = max_A a_x·v``, ``bottom[x] = min_B a_x·v`` for axes ``start..stop``."""
    for x in range(start, stop):
        a0, a1, a2 = axes[x, 0], axes[x, 1], axes[x, 2]
        high = -np.inf
        for m in range(vertices_a.shape[0]):
            high = max(high, vertices_a[m, 0] * a0 + vertices_a[m, 1] * a1 + vertices_a[m, 2] * a2)
        low = np.inf
        for m in range(b_local.shape[0]):
            low = min(low, b_local[m, 0] * a0 + b_local[m, 1] * a1 + b_local[m, 2] * a2)
        top[x], bottom[x] = high, low


@kernel()
def _project_both_signs(vertices_a, b_local, axes, start, kept, top, bottom) -> None:
    """:func:`_project` for axes ``start..start+kept`` and their negations (the next ``kept``).

    One pass over the vertices serves both signs: ``max(−a·v) = −min(a·v)`` exactly.
    """
    for x in range(start, start + kept):
        a0, a1, a2 = axes[x, 0], axes[x, 1], axes[x, 2]
        high_a, low_a = -np.inf, np.inf
        for m in range(vertices_a.shape[0]):
            height = vertices_a[m, 0] * a0 + vertices_a[m, 1] * a1 + vertices_a[m, 2] * a2
            high_a, low_a = max(high_a, height), min(low_a, height)
        high_b, low_b = -np.inf, np.inf
        for m in range(b_local.shape[0]):
            height = b_local[m, 0] * a0 + b_local[m, 1] * a1 + b_local[m, 2] * a2
            high_b, low_b = max(high_b, height), min(low_b, height)
        top[x], bottom[x] = high_a, low_b
        top[x + kept], bottom[x + kept] = -low_a, -high_b


@kernel()
def halfspace_support(plane_normal, plane_offset, plane_rot, plane_pos, vertices, rot, pos, tolerance, plane_first):
    """Contact of a polytope with a half-space ``plane_normal·x ≤ plane_offset`` (own frames).

    The normal is the half-space's outward normal in the world, negated when the
    half-space is body B (``plane_first`` False); the polytope's feature is its
    world vertices within ``tolerance`` of its support plane along it.

    Returns:
        ``(separation [m], normal (3,), points (k, 3))`` in the world, as
        :func:`separating_contact`.
    """
    outward = _mat_vec(plane_rot, plane_normal)
    lift = plane_offset + (outward[0] * plane_pos[0] + outward[1] * plane_pos[1] + outward[2] * plane_pos[2])
    normal = outward.copy() if plane_first else -outward
    count = vertices.shape[0]
    world = np.empty((count, 3))
    heights = np.empty(count)
    for m in range(count):
        for i in range(3):
            world[m, i] = rot[i, 0] * vertices[m, 0] + rot[i, 1] * vertices[m, 1] + rot[i, 2] * vertices[m, 2] + pos[i]
        heights[m] = world[m, 0] * normal[0] + world[m, 1] * normal[1] + world[m, 2] * normal[2]
    mask = np.empty(count, dtype=np.bool_)
    if plane_first:
        top, bottom = lift, heights.min()
        for m in range(count):
            mask[m] = heights[m] <= bottom + tolerance
    else:
        top, bottom = heights.max(), -lift
        for m in range(count):
            mask[m] = heights[m] >= top - tolerance
    first, inside = -1, 0
    for m in range(count):
        if mask[m]:
            inside += 1
            first = m if first < 0 else first
    middle = 0.5 * (top + bottom)
    if inside == 1:
        points = _support_point(world[first], middle, normal).reshape(1, 3)
    else:
        points = face_patch(normal, middle, world[mask], not plane_first, world[mask], plane_first, tolerance)
    return bottom - top, normal, points


@kernel()
def face_patch(normal, middle, feature_a, has_a, feature_b, has_b, tolerance):
    """The contact patch on the mid-plane ``normal·x = middle`` of two features, (k, 3).

    A feature is the vertices of a body within tolerance of its support plane,
    (n, 3); ``has_a``/``has_b`` False stands for a half-space's whole plane. The
    features are projected on :func:`~jampin.contacts.frame_kernel.plane_basis` and intersected
    (:func:`jampin.geometry.polygon.intersect_features`).
    """
    first, second = plane_basis(normal)
    flat_a = _flatten(feature_a, first, second)
    flat_b = _flatten(feature_b, first, second)
    flat = intersect_features(flat_a, has_a, flat_b, has_b, tolerance)
    points = np.empty((flat.shape[0], 3))
    for k in range(flat.shape[0]):
        for i in range(3):
            points[k, i] = middle * normal[i] + (flat[k, 0] * first[i] + flat[k, 1] * second[i])
    return points


@kernel()
def _flatten(points, first, second):
    """Coordinates of 3D points (n, 3) along two tangents, (n, 2)."""
    flat = np.empty((points.shape[0], 2))
    for k in range(points.shape[0]):
        flat[k, 0] = points[k, 0] * first[0] + points[k, 1] * first[1] + points[k, 2] * first[2]
        flat[k, 1] = points[k, 0] * second[0] + points[k, 1] * second[1] + points[k, 2] * second[2]
    return flat


@kernel()
def merge_in_plane(points, plane, tolerance):
    """Points (m, 3) whose projections onto the plane (unit normal) lie within ``tolerance``
    of a group's first point join that group; each group becomes its mean, in order of first
    appearance, (m', 3)."""
    count = points.shape[0]
    projected = np.empty((count, 3))
    for k in range(count):
        height = points[k, 0] * plane[0] + points[k, 1] * plane[1] + points[k, 2] * plane[2]
        for i in range(3):
            projected[k, i] = points[k, i] - height * plane[i]
    group = np.empty(count, dtype=np.int64)  # group of each point
    firsts = np.empty(count, dtype=np.int64)  # first point of each group
    groups = 0
    for k in range(count):
        group[k] = -1
        for g in range(groups):
            first = firsts[g]
            d0, d1, d2 = projected[first, 0] - projected[k, 0], projected[first, 1] - projected[k, 1], projected[first, 2] - projected[k, 2]
            if math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) <= tolerance:
                group[k] = g
                break
        if group[k] < 0:
            firsts[groups] = k
            group[k] = groups
            groups += 1
    if groups == count:
        return points.copy()
    means = np.zeros((groups, 3))
    sizes = np.zeros(groups)
    for k in range(count):
        sizes[group[k]] += 1.0
        for i in range(3):
            means[group[k], i] += points[k, i]
    for g in range(groups):
        for i in range(3):
            means[g, i] /= sizes[g]
    return means
