"""A face's vertices as a convex polygon: validation, hull order, axes and basis.

A face contact's vertices are a set of coplanar points, in any order (coal's
patches and CAD exports list them as they come). :func:`patch_frame` checks
them once, when the contact is bound: coplanar within the touch tolerance, and
every point a *strict* corner of their convex hull (Andrew's monotone chain in
the patch plane, O(k log k)). It refuses, naming the vertex by the user's
index: a point off the plane, a repeated point, a point inside the hull or on
a hull edge, and a polygon whose points are collinear.

"On an edge" is judged relative to the face's size: a point whose distance to
the chord of its hull neighbours is at most ``EDGE_TOLERANCE`` times the
largest distance of a vertex from the vertex mean counts as on that chord (a
redundant mid-edge point, up to rounding) and is refused. The touch tolerance
[m] is not used for this: a finely tessellated disc has corners much closer
than that to their chords and is a valid face.

The vertices are never reordered: each keeps its index (its point is named
``"<name>[i]"``, a user ``basis`` uses those indices). The hull order only fixes
the patch axes: e₁ runs from vertex 0 to its hull neighbour of lower index
(vertex 1 for a face given in convex order, as before), e₂ = n × e₁.
"""

from __future__ import annotations

import itertools
import math
from typing import NamedTuple

import numpy as np

from jampin.exceptions import ContactError

#: A face axis or an area excess below this (relative to the face's size) is rounding.
DEGENERATE = 1e-12

EDGE_TOLERANCE = 1e-9  # relative to the face's radius: a corner this close to its chord is on an edge
EXHAUSTIVE_BASIS = 12  # up to this many vertices the default basis is the largest triangle (all triples)
#: The most vertices a face may have, from Python (:class:`jampin.FaceContact`) and from scene files
#: (a contact pair's face anchors) alike. Measured on the block in the palm's face: 1,024 vertices
#: cost 41 ms to bind and 89 ms per analysis; 4,096 cost 0.4 s and 1.9 s.
MAX_FACE_VERTICES = 1024


class PatchFrame(NamedTuple):
    """A validated face in its own axes.

    Attributes:
        coordinates: the vertices about their mean in the patch axes [m], shape (k, d).
        axes: e₁ (and e₂ for a polygon) in the vertices' frame, shape (d, 3).
        d: 1 for an edge, 2 for a polygon.
        ring: vertex indices in hull order, from vertex 0 towards its lower-indexed
            hull neighbour (``(0, 1)`` for an edge), shape (k,).
    """

    coordinates: np.ndarray
    axes: np.ndarray
    d: int
    ring: np.ndarray


def patch_frame(vertices: np.ndarray, name: str, tolerance: float) -> PatchFrame:
    """Validate a face's vertices (in B's frame [m], shape (k, 3), any order) and find its axes.

    The first axis runs along the hull edge from vertex 0 to ``ring[1]``, the
    second (polygons) completes the plane; the origin is the vertex mean.

    Raises:
        ContactError: fewer than two vertices, coinciding vertices, a vertex more
            than ``tolerance`` [m] off the vertices' plane, three or more collinear
            vertices, or a vertex that is not a strict corner of the hull.
    """
    k = len(vertices)
    if k > MAX_FACE_VERTICES:
        raise ContactError(name, f"has {k} vertices, more than the limit of {MAX_FACE_VERTICES} of a face")
    if k < 2:
        raise ContactError(name, f"a face needs at least 2 vertices (an edge) or 3 (a polygon), got {k}")
    centred = vertices - vertices.mean(axis=0)
    # Small faces as always (the same axes to the bit); above, without the k × k factor U.
    _, singular, axes = np.linalg.svd(centred, full_matrices=k <= EXHAUSTIVE_BASIS)
    size = singular[0]
    if size == 0.0:
        raise ContactError(name, "all vertices coincide: the face is degenerate")
    if k >= 3:
        offsets = np.abs(centred @ axes[2])
        worst = int(np.argmax(offsets))
        if offsets[worst] > tolerance:
            raise ContactError(
                name, f"vertices are not coplanar: vertex {worst} is {offsets[worst]:.3g} m off their plane "
                f"(tolerance {tolerance:g} m)"
            )
    if k == 2:
        first = vertices[1] - vertices[0]
        if np.linalg.norm(first) <= DEGENERATE * size:
            raise ContactError(name, "vertices 0 and 1 coincide")
        e1 = first / np.linalg.norm(first)
        return PatchFrame((centred @ e1)[:, None], e1[None], 1, np.arange(2))
    plane = centred @ axes[:2].T
    ring = convex_ring(plane, name)
    at = int(np.flatnonzero(ring == 0)[0])
    after, before = int(ring[(at + 1) % len(ring)]), int(ring[at - 1])
    ring = np.roll(ring, -at) if after < before else np.roll(ring[::-1], at + 1)
    first = vertices[ring[1]] - vertices[0]
    e1 = first / np.linalg.norm(first)
    normal = np.cross(axes[0], axes[1])
    e2 = np.cross(normal, e1)
    return PatchFrame(centred @ np.stack([e1, e2]).T, np.stack([e1, e2]), 2, ring)


def convex_ring(points: np.ndarray, name: str) -> np.ndarray:
    """Indices of ``points`` (k, 2) in counter-clockwise hull order, when every point is a strict corner.

    Andrew's monotone chain on the lexicographically sorted points, O(k log k):
    a point within ``EDGE_TOLERANCE`` (relative) of the chord of its neighbours
    is dropped, and every dropped point is then refused by name.

    Raises:
        ContactError: naming the first offending vertex (see :func:`refuse_outside`).
    """
    scale = float(np.sqrt((points * points).sum(axis=1)).max())
    gap = EDGE_TOLERANCE * scale
    order = np.lexsort((points[:, 1], points[:, 0])).tolist()

    xs, ys = points[:, 0].tolist(), points[:, 1].tolist()  # Python floats: a fast scalar loop

    def chain(indices: list[int]) -> list[int]:
        kept: list[int] = []
        for i in indices:
            while len(kept) >= 2:
                o, a = kept[-2], kept[-1]
                chord_x, chord_y = xs[i] - xs[o], ys[i] - ys[o]
                turn = (xs[a] - xs[o]) * chord_y - (ys[a] - ys[o]) * chord_x
                if turn > gap * math.hypot(chord_x, chord_y):
                    break  # o → a → i turns left by more than the gap: a is a corner so far
                kept.pop()
            kept.append(i)
        return kept

    lower, upper = chain(order), chain(order[::-1])
    ring = np.array(lower[:-1] + upper[:-1], dtype=int)
    refuse_outside(points, ring, gap, name)
    return ring


def refuse_outside(points: np.ndarray, ring: np.ndarray, gap: float, name: str) -> None:
    """Refuse, naming the vertex, every point that is not a strict corner of the hull ``ring``.

    Args:
        points: the vertices in the patch plane [m], shape (k, 2).
        ring: indices of the hull's corners in cyclic order.
        gap: distance [m] within which a point is on a chord, or repeats a point.
    """
    k = len(points)
    outside = np.setdiff1d(np.arange(k), ring)
    for i in outside:  # a repeated point never is a corner: it is dropped
        distance = np.sqrt(((points - points[i]) ** 2).sum(axis=1))
        distance[i] = np.inf
        j = int(np.argmin(distance))
        if distance[j] <= gap:
            raise ContactError(name, f"vertices {min(i, j)} and {max(i, j)} coincide: {corners_hint()}")
    if len(ring) < 3:
        middle = [int(i) for i in sorted(outside)]
        which = f"vertex {middle[0]} lies" if len(middle) == 1 else f"vertices {middle} lie"
        raise ContactError(
            name, f"the {k} vertices are collinear ({which} between the ends {min(ring)} and {max(ring)}): "
            "give an edge by its two end points"
        )
    # The chain's two ends were never tested against their final neighbours: test every corner.
    before, after = points[np.roll(ring, 1)], points[np.roll(ring, -1)]
    chord, arm = after - before, points[ring] - before
    distance = np.abs(chord[:, 0] * arm[:, 1] - chord[:, 1] * arm[:, 0]) / np.hypot(chord[:, 0], chord[:, 1])
    for i in np.flatnonzero(distance <= gap):
        on_edge(name, int(ring[i]), int(ring[i - 1]), int(ring[(i + 1) % len(ring)]))
    a, b = points[ring], points[np.roll(ring, -1)]
    along = b - a
    for i in outside:
        t = np.clip(((points[i] - a) * along).sum(axis=1) / (along * along).sum(axis=1), 0.0, 1.0)
        distance = np.sqrt(((points[i] - a - t[:, None] * along) ** 2).sum(axis=1))
        edge = int(np.argmin(distance))
        if distance[edge] <= gap:
            on_edge(name, int(i), int(ring[edge]), int(ring[(edge + 1) % len(ring)]))
        raise ContactError(name, f"vertex {i} lies strictly inside the convex hull of the others: {corners_hint()}")


def on_edge(name: str, vertex: int, end: int, other: int) -> None:
    """Refuse ``vertex``, which lies on the hull edge between ``end`` and ``other``."""
    low, high = sorted((end, other))
    raise ContactError(name, f"vertex {vertex} lies on the edge between vertices {low} and {high}: {corners_hint()}")


def corners_hint() -> str:
    """The rule for a face's vertices, for error messages."""
    return "a face's vertices must be the corners of a convex polygon (in any order), each given once"


def default_basis(coordinates: np.ndarray) -> tuple[int, ...]:
    """The d + 1 basis vertices: the edge's ends; a polygon's largest or a wide triangle.

    Up to ``EXHAUSTIVE_BASIS`` vertices, the largest triangle over all triples
    (the first in index order among equals); above, :func:`wide_triangle`.
    Returns sorted vertex indices.
    """
    k, d = coordinates.shape
    if d == 1:
        return (int(np.argmin(coordinates[:, 0])), int(np.argmax(coordinates[:, 0])))
    if k > EXHAUSTIVE_BASIS:
        return wide_triangle(coordinates)
    return largest_triangle(coordinates)


def largest_triangle(coordinates: np.ndarray) -> tuple[int, ...]:
    """The three vertices (sorted indices) spanning the largest triangle, over all C(k, 3) triples."""
    best, chosen = -1.0, (0, 1, 2)
    for triple in itertools.combinations(range(len(coordinates)), 3):
        a, b, c = coordinates[list(triple)]
        area = abs((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0])
        if area > best:
            best, chosen = area, triple
    return tuple(sorted(int(i) for i in chosen))


def wide_triangle(coordinates: np.ndarray, rounds: int = 100) -> tuple[int, ...]:
    """Three vertices (sorted indices) of a triangle with at least 1/4 of the hull's area, in O(k) per round.

    Start from the leftmost vertex a, the vertex b farthest from a and the vertex
    c farthest from line ab; then move each corner in turn to the vertex
    farthest from the line of the other two while that enlarges the triangle.
    At the end every corner is farthest from its opposite side, so the hull
    lies in the triangle whose sides pass through the corners parallel to the
    opposite sides, 4 times the area. ``rounds`` bounds the passes (a few suffice).
    """

    def far_from(p: np.ndarray, q: np.ndarray) -> tuple[int, float]:
        arm = coordinates - p
        twice = np.abs((q - p)[0] * arm[:, 1] - (q - p)[1] * arm[:, 0])
        best = int(np.argmax(twice))
        return best, float(twice[best])

    a = int(np.argmin(coordinates[:, 0]))
    b = int(np.argmax(((coordinates - coordinates[a]) ** 2).sum(axis=1)))
    c, area = far_from(coordinates[a], coordinates[b])
    corners = [a, b, c]
    for _ in range(rounds):
        moved = False
        for slot in range(3):
            p, q = (coordinates[corners[j]] for j in range(3) if j != slot)
            best, twice = far_from(p, q)
            if twice > area * (1.0 + DEGENERATE):
                corners[slot], area, moved = best, twice, True
        if not moved:
            break
    return tuple(sorted(corners))
