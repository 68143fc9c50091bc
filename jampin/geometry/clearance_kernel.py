"""Compiled broad phase (numba) of the undeclared-pair check: lower bounds on pair distances.

:func:`clearance_candidates` gives the collision pairs that coal must test
(:mod:`jampin.geometry.clearance`): a pair is left out only when a lower bound on its
distance, from bounding spheres, bounding boxes or a convex shape's vertices
and face planes at the current placements, exceeds the limit. A projection on
a unit axis never lengthens a distance, so every bound here is one. Imported
on first use (:mod:`jampin.geometry.kernels`), compiled once and cached on
disk (``cache=True``); arrays are float64 (indices int64), lengths in metres.
"""

from __future__ import annotations

import math

import numpy as np

from jampin.compiled import kernel

#: Kinds of objects in :func:`clearance_bounds`.
BOUNDED, HALFSPACE, UNBOUNDED = 0, 1, 2


@kernel()
def clearance_bounds(
    rotations, translations, centres, radii, box_centres, halves, pairs, kinds, plane_normals, plane_offsets,
    hull_vertices, hull_starts, face_normals, face_supports, face_starts,
):
    """Lower bounds [m] on the distances of collision pairs at the given object placements.

    A bounded object has a bounding sphere (``centres`` in its frame, ``radii``)
    and a bounding box (``box_centres``, half sides ``halves``, axes of its
    frame) containing it; a half-space is ``plane_normals[o]·x ≤ plane_offsets[o]``
    in its frame; an unbounded object has no bound. Per pair: the gap of the two
    spheres (of the sphere above the half-space's plane), and the best bound,
    which is the larger of that and the largest separation of the two boxes over
    the 15 axes of the separating-axis test (of the box above the plane). A
    distance is never below either (rounding aside: compare with a margin); a
    pair with an unbounded object or two half-spaces gets −inf. An object may
    also list vertices whose hull contains it (a convex shape's): then its extent
    along the other object's box axes bounds the pair too.

    Args:
        rotations, translations: object placements, (o, 3, 3) and (o, 3).
        pairs: object indices (a, b) per pair, (p, 2); kinds: (o,) of
            ``BOUNDED``, ``HALFSPACE``, ``UNBOUNDED``.
        hull_vertices: the listed vertices in their objects' frames, (v, 3); object
            o's are rows ``hull_starts[o]:hull_starts[o + 1]`` (none: equal starts).
        face_normals, face_supports, face_starts: the same for unit directions d
            (f, 3) in the objects' frames with ``face_supports`` (f,) ≥ ``max d·x`` over
            the object: its extent along d, which bounds the pair against the
            other object's box.

    Returns:
        ``(sphere_gap, bound)``, each (p,).
    """
    world, boxes = _placed_centres(rotations, translations, centres, box_centres)
    placed_hulls, placed = np.empty(hull_vertices.shape), np.zeros(rotations.shape[0], dtype=np.bool_)
    count = pairs.shape[0]
    spheres = np.empty(count)
    bounds = np.empty(count)
    for p in range(count):
        a, b = pairs[p, 0], pairs[p, 1]
        spheres[p] = _sphere_gap(a, b, rotations, translations, world, radii, kinds, plane_normals, plane_offsets)
        box = _box_gap(a, b, rotations, translations, boxes, halves, kinds, plane_normals, plane_offsets)
        hull = -np.inf
        if kinds[a] == BOUNDED and kinds[b] == BOUNDED:
            hull = _hull_gap(a, b, rotations, translations, boxes, halves, hull_vertices, hull_starts, placed_hulls, placed)
            hull = max(hull, _face_gap(a, b, rotations, translations, boxes, halves, face_normals, face_supports, face_starts))
        bounds[p] = max(spheres[p], max(box, hull))
    return spheres, bounds


@kernel()
def clearance_candidates(
    rotations, translations, centres, radii, box_centres, halves, pairs, kinds, plane_normals, plane_offsets,
    hull_vertices, hull_starts, face_normals, face_supports, face_starts, sphere_limit, bound_limit,
):
    """Indices of the pairs that may touch, ascending: sphere gap ≤ ``sphere_limit`` and bound ≤ ``bound_limit``.

    The arguments are those of :func:`clearance_bounds`, then the two limits [m];
    the boxes are only tested for the pairs that the spheres leave.
    """
    world, boxes = _placed_centres(rotations, translations, centres, box_centres)
    placed_hulls, placed = np.empty(hull_vertices.shape), np.zeros(rotations.shape[0], dtype=np.bool_)
    chosen = np.empty(pairs.shape[0], dtype=np.int64)
    count = 0
    for p in range(pairs.shape[0]):
        a, b = pairs[p, 0], pairs[p, 1]
        if kinds[a] == BOUNDED and kinds[b] == BOUNDED:  # the common case, inline
            d0, d1, d2 = world[a, 0] - world[b, 0], world[a, 1] - world[b, 1], world[a, 2] - world[b, 2]
            if math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - radii[a] - radii[b] > sphere_limit:
                continue
        elif _sphere_gap(a, b, rotations, translations, world, radii, kinds, plane_normals, plane_offsets) > sphere_limit:
            continue
        if _box_gap(a, b, rotations, translations, boxes, halves, kinds, plane_normals, plane_offsets) > bound_limit:
            continue
        if kinds[a] == BOUNDED and kinds[b] == BOUNDED and (
            _face_gap(a, b, rotations, translations, boxes, halves, face_normals, face_supports, face_starts) > bound_limit
            or _hull_gap(a, b, rotations, translations, boxes, halves, hull_vertices, hull_starts, placed_hulls, placed)
            > bound_limit
        ):
            continue
        chosen[count] = p
        count += 1
    return chosen[:count]


@kernel()
def _placed_centres(rotations, translations, centres, box_centres):
    """World centres of the bounding spheres and of the boxes, each (o, 3)."""
    objects = rotations.shape[0]
    world = np.empty((objects, 3))
    boxes = np.empty((objects, 3))
    for o in range(objects):
        for i in range(3):
            world[o, i] = translations[o, i]
            boxes[o, i] = translations[o, i]
            for j in range(3):
                world[o, i] += rotations[o, i, j] * centres[o, j]
                boxes[o, i] += rotations[o, i, j] * box_centres[o, j]
    return world, boxes


@kernel()
def _world_plane(plane, rotations, translations, plane_normals, plane_offsets):
    """World normal (n0, n1, n2) and offset of half-space ``plane``: ``n·x ≤ offset``."""
    rotation, local = rotations[plane], plane_normals[plane]
    n0 = rotation[0, 0] * local[0] + rotation[0, 1] * local[1] + rotation[0, 2] * local[2]
    n1 = rotation[1, 0] * local[0] + rotation[1, 1] * local[1] + rotation[1, 2] * local[2]
    n2 = rotation[2, 0] * local[0] + rotation[2, 1] * local[1] + rotation[2, 2] * local[2]
    offset = plane_offsets[plane] + n0 * translations[plane, 0] + n1 * translations[plane, 1] + n2 * translations[plane, 2]
    return n0, n1, n2, offset


@kernel()
def _pair_case(a, b, kinds):
    """``(case, plane, other)``: case 0 no bound (an unbounded object, two half-spaces),
    1 a half-space ``plane`` and a bounded ``other``, 2 two bounded objects."""
    kind_a, kind_b = kinds[a], kinds[b]
    if kind_a == UNBOUNDED or kind_b == UNBOUNDED or (kind_a == HALFSPACE and kind_b == HALFSPACE):
        return 0, a, b
    if kind_a == HALFSPACE:
        return 1, a, b
    if kind_b == HALFSPACE:
        return 1, b, a
    return 2, a, b


@kernel()
def _box_low(n0, n1, n2, box, rotations, boxes, halves) -> float:
    """``min n·x`` over the placed bounding box of object ``box`` [m]."""
    lowest = n0 * boxes[box, 0] + n1 * boxes[box, 1] + n2 * boxes[box, 2]
    for k in range(3):
        lowest -= halves[box, k] * abs(n0 * rotations[box, 0, k] + n1 * rotations[box, 1, k] + n2 * rotations[box, 2, k])
    return lowest


@kernel()
def _sphere_gap(a, b, rotations, translations, world, radii, kinds, plane_normals, plane_offsets) -> float:
    """Gap of the bounding spheres of a and b (of a sphere above a half-space) [m]."""
    case, plane, other = _pair_case(a, b, kinds)
    if case == 0:
        return -np.inf
    if case == 2:
        d0, d1, d2 = world[a, 0] - world[b, 0], world[a, 1] - world[b, 1], world[a, 2] - world[b, 2]
        return math.sqrt(d0 * d0 + d1 * d1 + d2 * d2) - radii[a] - radii[b]
    n0, n1, n2, offset = _world_plane(plane, rotations, translations, plane_normals, plane_offsets)
    return n0 * world[other, 0] + n1 * world[other, 1] + n2 * world[other, 2] - offset - radii[other]


@kernel()
def _box_gap(a, b, rotations, translations, boxes, halves, kinds, plane_normals, plane_offsets) -> float:
    """Lower bound on the distance of the bounding boxes of a and b (a box above a half-space) [m]."""
    case, plane, other = _pair_case(a, b, kinds)
    if case == 0:
        return -np.inf
    if case == 1:
        n0, n1, n2, offset = _world_plane(plane, rotations, translations, plane_normals, plane_offsets)
        return _box_low(n0, n1, n2, other, rotations, boxes, halves) - offset
    return _box_separation(rotations[a], boxes[a], halves[a], rotations[b], boxes[b], halves[b])


@kernel()
def _hull_gap(a, b, rotations, translations, boxes, halves, hull_vertices, hull_starts, placed_hulls, placed) -> float:
    """Largest separation of one object's listed vertices from the other's box, along the box's axes [m].

    −inf when neither object lists vertices. World vertices are placed once per
    object (``placed`` flags, ``placed_hulls`` rows) and reused by later pairs.
    """
    best = -np.inf
    for side in range(2):
        box, other = (a, b) if side == 0 else (b, a)
        start, stop = hull_starts[other], hull_starts[other + 1]
        if stop == start:
            continue
        if not placed[other]:
            rotation = rotations[other]
            for v in range(start, stop):
                for i in range(3):
                    placed_hulls[v, i] = (
                        rotation[i, 0] * hull_vertices[v, 0] + rotation[i, 1] * hull_vertices[v, 1]
                        + rotation[i, 2] * hull_vertices[v, 2] + translations[other, i]
                    )
            placed[other] = True
        for k in range(3):
            l0, l1, l2 = rotations[box, 0, k], rotations[box, 1, k], rotations[box, 2, k]
            centre = l0 * boxes[box, 0] + l1 * boxes[box, 1] + l2 * boxes[box, 2]
            low, high = np.inf, -np.inf
            for v in range(start, stop):
                height = l0 * placed_hulls[v, 0] + l1 * placed_hulls[v, 1] + l2 * placed_hulls[v, 2]
                low, high = min(low, height), max(high, height)
            best = max(best, max(low - (centre + halves[box, k]), (centre - halves[box, k]) - high))
    return best


@kernel()
def _face_gap(a, b, rotations, translations, boxes, halves, face_normals, face_supports, face_starts) -> float:
    """Largest separation of one object's box from the other's extent along its listed directions [m].

    −inf when neither object lists directions.
    """
    best = -np.inf
    for side in range(2):
        box, other = (a, b) if side == 0 else (b, a)
        rotation = rotations[other]
        for f in range(face_starts[other], face_starts[other + 1]):
            d = face_normals[f]
            n0 = rotation[0, 0] * d[0] + rotation[0, 1] * d[1] + rotation[0, 2] * d[2]
            n1 = rotation[1, 0] * d[0] + rotation[1, 1] * d[1] + rotation[1, 2] * d[2]
            n2 = rotation[2, 0] * d[0] + rotation[2, 1] * d[1] + rotation[2, 2] * d[2]
            reach = face_supports[f] + n0 * translations[other, 0] + n1 * translations[other, 1] + n2 * translations[other, 2]
            best = max(best, _box_low(n0, n1, n2, box, rotations, boxes, halves) - reach)
    return best


#: Cross-product axes shorter than this are left out of the box test (only weakens the bound).
SHORT_AXIS = 1e-3


@kernel()
def _box_separation(rot_a, centre_a, half_a, rot_b, centre_b, half_b) -> float:
    """Largest separation of two oriented boxes over the 15 separating-axis candidates [m].

    Projected on a unit axis, points are no farther apart than in space, so the
    result never exceeds the boxes' distance (negative when no axis separates).
    Worked in A's axes: ``r[i, j] = a_i·b_j``, ``t`` the centre offset.
    """
    r = np.empty((3, 3))
    t = np.empty(3)
    for i in range(3):
        t[i] = (
            rot_a[0, i] * (centre_b[0] - centre_a[0]) + rot_a[1, i] * (centre_b[1] - centre_a[1])
            + rot_a[2, i] * (centre_b[2] - centre_a[2])
        )
        for j in range(3):
            r[i, j] = rot_a[0, i] * rot_b[0, j] + rot_a[1, i] * rot_b[1, j] + rot_a[2, i] * rot_b[2, j]
    best = -np.inf
    for i in range(3):  # A's axes
        gap = abs(t[i]) - half_a[i]
        for j in range(3):
            gap -= half_b[j] * abs(r[i, j])
        best = max(best, gap)
    for j in range(3):  # B's axes
        gap = abs(t[0] * r[0, j] + t[1] * r[1, j] + t[2] * r[2, j]) - half_b[j]
        for i in range(3):
            gap -= half_a[i] * abs(r[i, j])
        best = max(best, gap)
    for i in range(3):  # a_i × b_j
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            length = math.sqrt(max(0.0, 1.0 - r[i, j] * r[i, j]))
            if length < SHORT_AXIS:
                continue
            gap = (
                abs(t[i2] * r[i1, j] - t[i1] * r[i2, j])
                - half_a[i1] * abs(r[i2, j]) - half_a[i2] * abs(r[i1, j])
                - half_b[j1] * abs(r[i, j2]) - half_b[j2] * abs(r[i, j1])
            )
            best = max(best, gap / length)
    return best
