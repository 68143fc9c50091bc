"""A face's vertices in any order: validation, hull order, axes and basis (jampin.contacts.face_polygon).

Scenes: the pushed box of ``test_face_contact`` (floor face in its box frame,
which is parallel to the world's), with the floor face's vertices given in other
orders. A face's verdict, margin, N, centre of pressure and jamming matrix (its
columns per named vertex) do not depend on the order; its moments ``N·a, N·b``
are reported along the patch axes, which follow vertex 0 and its hull neighbour
of lower index, so they are compared as one world vector.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from test_face_contact import RECTANGLE, box_tau, pushed

from jampin import ContactError, FaceContact, Verdict
from jampin.contacts.face_polygon import default_basis, largest_triangle, patch_frame, wide_triangle

UP = np.array([0.0, 0.0, 1.0])


def floor_axes(analyzer, vertices) -> np.ndarray:
    """The floor face's patch axes e₁, e₂ (world = box frame axes), shape (2, 3)."""
    patch = analyzer.layout.patches[0][2]
    first = np.asarray(vertices[patch.axis[1]], dtype=float) - np.asarray(vertices[patch.axis[0]], dtype=float)
    e1 = first / np.linalg.norm(first)
    return np.stack([e1, np.cross(UP, e1)])


def analyse(vertices, wall: bool, torque: float, basis=None):
    """The pushed box on a floor face with ``vertices`` under a box torque about y [N·m]."""
    analyzer, q, v = pushed("face", wall, vertices=vertices, basis=basis)
    wrench = np.zeros(6)
    wrench[4] = torque
    return analyzer, analyzer.analyze(q, v, tau=box_tau(analyzer, wrench))


def assert_same_face(result, analyzer, vertices, reference, reference_analyzer, reference_vertices, order):
    """``result`` (vertices = reference_vertices[order]) equals ``reference``, per named vertex."""
    assert result.verdict is reference.verdict
    assert result.margin == pytest.approx(reference.margin, rel=1e-12, abs=1e-12, nan_ok=True)
    n, moments = result.intensities[0], result.intensities[1:3]
    assert n == pytest.approx(reference.intensities[0], rel=1e-12)
    world = reference.intensities[1:3] @ floor_axes(reference_analyzer, reference_vertices)
    np.testing.assert_allclose(moments, floor_axes(analyzer, vertices) @ world, rtol=0, atol=1e-12 * abs(n))
    np.testing.assert_allclose(result.intensities[3:], reference.intensities[3:], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(result.centre_of_pressure("floor"), reference.centre_of_pressure("floor"), atol=1e-12)
    np.testing.assert_allclose(result.position_efforts, reference.position_efforts, rtol=1e-12)
    if reference.jamming_matrix is not None:
        named = {f"floor[{i}]": f"floor[{j}]" for i, j in enumerate(order)}
        columns = list(reference.jamming_matrix.columns)
        pick = [columns.index(":".join([named.get(c.split(":")[0], c.split(":")[0]), c.split(":")[1]]))
                for c in result.jamming_matrix.columns]
        expected = np.asarray(reference.jamming_matrix)[:, pick]
        np.testing.assert_allclose(np.asarray(result.jamming_matrix), expected, rtol=0,
                                   atol=1e-12 * np.abs(expected).max())


@pytest.mark.parametrize("wall", [False, True])
@pytest.mark.parametrize("torque", [0.0, 1.0, 40.0])  # 40 N·m tips the box over its front edge
def test_rectangle_in_every_order(wall, torque):
    reference_analyzer, reference = analyse(RECTANGLE, wall, torque)
    assert (reference.verdict is Verdict.NOT_STABLE) is (torque == 40.0)
    for order in itertools.permutations(range(4)):
        vertices = [RECTANGLE[j] for j in order]
        analyzer, result = analyse(vertices, wall, torque)
        assert analyzer.contact_names[:4] == ("floor[0]", "floor[1]", "floor[2]", "floor[3]")
        assert_same_face(result, analyzer, vertices, reference, reference_analyzer, RECTANGLE, order)


def convex_polygon(rng: np.random.Generator, k: int) -> list[tuple[float, float, float]]:
    """k corners in convex order of a polygon inscribed in an ellipse inside the box's bottom face [m]."""
    angles = np.sort(rng.uniform(0.0, 2 * np.pi, k))
    while np.diff(np.r_[angles, angles[0] + 2 * np.pi]).min() < 0.2 / k:
        angles = np.sort(rng.uniform(0.0, 2 * np.pi, k))
    centre, radii = (0.2 + rng.uniform(-0.03, 0.03), rng.uniform(-0.02, 0.02)), (rng.uniform(0.08, 0.17), 0.12)
    return [(centre[0] + radii[0] * np.cos(a), centre[1] + radii[1] * np.sin(a), 0.0) for a in angles]


@pytest.mark.parametrize("k", [3, 5, 8, 12, 13, 40])
def test_random_convex_polygons_shuffled(k):
    rng = np.random.default_rng(19 + k)
    for _ in range(3):
        polygon = convex_polygon(rng, k)
        torque = rng.uniform(-0.6, 0.6)
        wall = bool(rng.integers(2))
        reference_analyzer, reference = analyse(polygon, wall, torque)
        order = rng.permutation(k)
        vertices = [polygon[j] for j in order]
        analyzer, result = analyse(vertices, wall, torque)
        assert_same_face(result, analyzer, vertices, reference, reference_analyzer, polygon, order)


def test_convex_order_keeps_the_first_edge_as_axis():
    for vertices in (RECTANGLE, RECTANGLE[::-1], RECTANGLE[1:] + RECTANGLE[:1]):
        frame = patch_frame(np.array(vertices, dtype=float), "floor", 1e-6)
        np.testing.assert_array_equal(frame.ring, np.arange(4))
    shuffled = [RECTANGLE[j] for j in (2, 0, 3, 1)]  # vertex 0's hull neighbours are 2 and 3
    np.testing.assert_array_equal(patch_frame(np.array(shuffled, dtype=float), "floor", 1e-6).ring, [0, 2, 1, 3])


@pytest.mark.parametrize(("k", "seed"), [(8, 5), (9, 1), (10, 4), (12, 0)])  # faces where the rules differ
def test_basis_rules_agree(k, seed):
    """The exhaustive largest triangle and the O(k) wide triangle give the same analysis."""
    polygon = convex_polygon(np.random.default_rng(seed), k)
    coordinates = patch_frame(np.array(polygon, dtype=float), "floor", 1e-6).coordinates
    bases = largest_triangle(coordinates), wide_triangle(coordinates)
    assert bases[0] != bases[1]
    for wall, torque in ((False, 0.0), (True, 0.5), (True, -3.0)):
        a, b = (analyse(polygon, wall, torque, basis)[1] for basis in bases)
        assert a.verdict is b.verdict
        assert (a.verdict is Verdict.NOT_STABLE) is (torque == -3.0)
        assert a.margin == pytest.approx(b.margin, rel=1e-9, abs=1e-12, nan_ok=True)
        np.testing.assert_allclose(a.intensities, b.intensities, rtol=1e-9, atol=1e-10)
        np.testing.assert_allclose(a.centre_of_pressure("floor"), b.centre_of_pressure("floor"), atol=1e-12)
        if a.jamming_matrix is not None:
            np.testing.assert_allclose(np.asarray(a.jamming_matrix), np.asarray(b.jamming_matrix), rtol=1e-9, atol=1e-12)


def hull_area(points: np.ndarray, ring: np.ndarray) -> float:
    x, y = points[ring, 0], points[ring, 1]
    return 0.5 * abs(float(x @ np.roll(y, -1) - y @ np.roll(x, -1)))


def test_thousand_vertices_on_a_circle():
    """The default basis of a large face is a wide triangle, found without enumerating triples."""
    k, radius = 1000, 0.14
    angles = 2 * np.pi * np.arange(k) / k
    circle = np.column_stack([0.2 + radius * np.cos(angles), radius * np.sin(angles), np.zeros(k)])
    shuffled = circle[np.random.default_rng(1).permutation(k)]
    frame = patch_frame(shuffled, "floor", 1e-6)
    assert sorted(frame.ring) == list(range(k)) and frame.ring[0] == 0
    basis = default_basis(frame.coordinates)
    a, b, c = frame.coordinates[list(basis)]
    area = 0.5 * abs((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0])
    assert area >= 0.25 * hull_area(frame.coordinates, frame.ring)
    assert area >= 0.95 * 3 * np.sqrt(3) / 4 * radius**2  # nearly the inscribed equilateral triangle
    reference, ordered = analyse(circle, False, 1.0)
    analyzer, result = analyse(shuffled, False, 1.0)
    assert analyzer.layout.patches[0][2].basis == basis
    assert result.verdict is ordered.verdict
    assert result.intensities[0] == pytest.approx(ordered.intensities[0], rel=1e-12)
    np.testing.assert_allclose(result.centre_of_pressure("floor"), ordered.centre_of_pressure("floor"), atol=1e-12)


@pytest.mark.parametrize("k", [13, 50, 300])
def test_wide_triangle_is_wide(k):
    rng = np.random.default_rng(k)
    polygon = np.array(convex_polygon(rng, k))
    frame = patch_frame(polygon, "floor", 1e-6)
    a, b, c = frame.coordinates[list(wide_triangle(frame.coordinates))]
    area = 0.5 * abs((b - a)[0] * (c - a)[1] - (b - a)[1] * (c - a)[0])
    assert area >= 0.25 * hull_area(frame.coordinates, frame.ring)


SQUARE = [(0.0, 0.0, 0.0), (0.4, 0.0, 0.0), (0.4, 0.3, 0.0), (0.0, 0.3, 0.0)]


@pytest.mark.parametrize(("vertices", "message"), [
    (SQUARE + [(0.2, 0.15, 0.01)], r"'bad'.*not coplanar: vertex 4 is"),
    (SQUARE[:2] + [(0.2, 0.15, 0.0)] + SQUARE[2:], r"'bad'.*vertex 2 lies strictly inside"),
    (SQUARE[:1] + [(0.2, 0.0, 0.0)] + SQUARE[1:], r"'bad'.*vertex 1 lies on the edge between vertices 0 and 2"),
    (SQUARE + [(0.4, 0.1, 0.0)], r"'bad'.*vertex 4 lies on the edge between vertices 1 and 2"),
    (SQUARE + [(0.4, 0.0, 0.0)], r"'bad'.*vertices 1 and 4 coincide"),
    ([SQUARE[2], SQUARE[0], SQUARE[2], SQUARE[1]], r"'bad'.*vertices 0 and 2 coincide"),
    ([(0.0, 0.0, 0.0), (0.4, 0.0, 0.0), (0.1, 0.0, 0.0)], r"'bad'.*collinear \(vertex 2 lies between the ends 0 and 1\)"),
    ([(0.3, 0.3, 0.0), (0.1, 0.1, 0.0), (0.0, 0.0, 0.0), (0.4, 0.4, 0.0)], r"'bad'.*collinear \(vertices \[0, 1\] lie"),
])
def test_vertices_that_are_not_corners_are_refused(vertices, message):
    analyzer, _, _ = pushed("face")
    with pytest.raises(ContactError, match=message):
        FaceContact("bad", "box", vertices, "universe", (0, 0, 1)).bind(analyzer.model)


def test_mid_edge_point_within_rounding_is_on_the_edge():
    """A mid-edge point 1e-12 m off its edge is on it; 1e-6 m off (1e-5 of the face) it is a corner."""
    analyzer, _, _ = pushed("face")
    with pytest.raises(ContactError, match="vertex 4 lies on the edge between vertices 0 and 1"):
        FaceContact("bad", "box", SQUARE + [(0.2, -1e-12, 0.0)], "universe", (0, 0, 1)).bind(analyzer.model)
    bound = FaceContact("ok", "box", SQUARE + [(0.2, -1e-6, 0.0)], "universe", (0, 0, 1)).bind(analyzer.model)
    assert bound.names[4] == "ok[4]" and bound.patches[0].points == 5
