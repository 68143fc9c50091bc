"""Compiled drivers (numba) running the per-configuration geometry kernels over a stack of configurations.

A trajectory or a batch analyses many configurations of one scene; calling
:func:`jampin.geometry.contact_kernel.separating_contact` (or the broad phase
:func:`jampin.geometry.clearance_kernel.clearance_candidates`) from Python once per
pair and configuration costs a few µs of dispatch each, more than the computation.
The loops here call the same kernels, unchanged, once per configuration and pair,
inside one compiled call: the results are bit for bit those of the calls one by one.

Imported on first use (:mod:`jampin.geometry.kernels`), compiled once and cached on
disk. Arrays are float64 (indices int64); placements are those of
``GeometryData.oMg``, rotations (B, o, 3, 3) and translations (B, o, 3) [m].
"""

from __future__ import annotations

import numpy as np

from jampin.compiled import kernel
from jampin.geometry.clearance_kernel import clearance_candidates
from jampin.geometry.contact_kernel import halfspace_support, separating_contact


@kernel()
def stacked_pair_contacts(
    rotations, translations, distances, objects, shapes, vertices, normals, offsets, edges, tolerances, ties,
    point, normal,
):
    """The contact of every single-point pair at every configuration, as the kernels give it one by one.

    Args:
        rotations, translations: object placements per configuration, (B, o, 3, 3) and (B, o, 3).
        distances: coal's signed distance of every pair per configuration [m], (B, P).
        objects: object indices (a, b) of each pair, (P, 2).
        shapes: per pair and side (A, B), ``(vertex start, vertex stop, face start, face stop,
            edge start, edge stop, half-space)`` into the stacked polytope tables, (P, 2, 7).
        vertices, normals, offsets, edges: the polytopes' tables (their own frames):
            (v, 3), (f, 3), (f,), (e, 3).
        tolerances: each pair's touch tolerance [m], (P,); ties: each pair's tie of the
            axis search [m] (``DEGENERATE`` times the sum of the two radii), (P,).
        point, normal: outputs (B, P, 3), written: each pair's patch point [m] and its normal
            (A into B), world.

    Returns:
        ``fine`` (B,) bool: every pair touches within its tolerance (coal's distance and the
        separation along the normal) with a patch of exactly one point; the other rows of
        ``point`` and ``normal`` are not the contact (two half-spaces have no patch at all).
    """
    count, pairs = distances.shape[0], distances.shape[1]
    fine = np.ones(count, dtype=np.bool_)
    for p in range(pairs):
        a, b = objects[p, 0], objects[p, 1]
        sa, sb = shapes[p, 0], shapes[p, 1]
        tolerance = tolerances[p]
        if sa[6] and sb[6]:
            for i in range(count):
                fine[i] = False
            continue
        for i in range(count):
            rot_a, pos_a = rotations[i, a], translations[i, a]
            rot_b, pos_b = rotations[i, b], translations[i, b]
            if sa[6] or sb[6]:
                plane_first = sa[6] != 0
                plane, body = (sa, sb) if plane_first else (sb, sa)
                rot_p, pos_p, rot, pos = (rot_a, pos_a, rot_b, pos_b) if plane_first else (rot_b, pos_b, rot_a, pos_a)
                gap, axis, patch = halfspace_support(
                    normals[plane[2]], offsets[plane[2]], rot_p, pos_p, vertices[body[0] : body[1]], rot, pos,
                    tolerance, plane_first,
                )
            else:
                gap, axis, patch = separating_contact(
                    vertices[sa[0] : sa[1]], normals[sa[2] : sa[3]], edges[sa[4] : sa[5]],
                    vertices[sb[0] : sb[1]], normals[sb[2] : sb[3]], edges[sb[4] : sb[5]],
                    rot_a, pos_a, rot_b, pos_b, tolerance, distances[i, p], True, ties[p],
                )
            if not (abs(distances[i, p]) <= tolerance and abs(gap) <= tolerance and patch.shape[0] == 1):
                fine[i] = False
            for k in range(3):
                normal[i, p, k] = axis[k]
                point[i, p, k] = patch[0, k] if patch.shape[0] > 0 else 0.0
    return fine


@kernel()
def stacked_clearance_candidates(
    rotations, translations, centres, radii, box_centres, halves, pairs, kinds, plane_normals, plane_offsets,
    hull_vertices, hull_starts, face_normals, face_supports, face_starts, sphere_limit, bound_limit,
):
    """:func:`jampin.geometry.clearance_kernel.clearance_candidates` at every configuration:
    placements (B, o, 3, 3) and (B, o, 3), the other arguments its own; a mask (B, p) of the
    pairs that coal must test."""
    count = rotations.shape[0]
    chosen = np.zeros((count, pairs.shape[0]), dtype=np.bool_)
    for i in range(count):
        candidates = clearance_candidates(
            rotations[i], translations[i], centres, radii, box_centres, halves, pairs, kinds, plane_normals,
            plane_offsets, hull_vertices, hull_starts, face_normals, face_supports, face_starts, sphere_limit,
            bound_limit,
        )
        for k in candidates:
            chosen[i, k] = True
    return chosen
