"""The compiled contact geometry (contact_kernel, clearance_kernel, polygon) against its numpy oracle.

The oracle (tests/geometry_oracle.py) is the numpy and Python-float code the
kernels replaced. Outputs must agree to 1e-12 (points, normals, separations),
with the same point counts and order, the same errors and the same touching
reports, on random polytope pairs, random planar features, every geometry
scene at random configurations, and the undeclared-pair check, whose compiled
broad phase must never skip a pair that touches or penetrates.
"""

from __future__ import annotations

import os
import subprocess
import sys

import coal
import geometry_oracle as oracle
import numpy as np
import pinocchio as pin
import pytest

from jampin.contacts.frames import tangent_bases
from jampin.contacts.placements import PlacementViews
from jampin.geometry import pair_points, polygon
from jampin.geometry.clearance import BOUND_MARGIN, UndeclaredCheck, object_bounds, undeclared_pairs
from jampin.geometry.kernels import clearance_kernel
from jampin.geometry.polytope import (
    bounded_hull,
    box_polytope,
    convex_polytope,
    halfspace_polytope,
    polytope_contact,
)
from jampin.scenes import block_in_palm_geometry, panda_face_push, panda_peg_in_hole, panda_push
from jampin.scenes.panda_push import LEFT_TIP, RIGHT_TIP, panda_push_world

TOLERANCE = 1e-7


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    return pin.Quaternion(*rng.normal(size=4)).normalized().matrix()


def random_polytope(rng: np.random.Generator):
    if rng.random() < 0.5:
        return box_polytope(rng.uniform(0.02, 0.3, size=3))
    points = rng.normal(size=(int(rng.integers(5, 30)), 3)) * rng.uniform(0.05, 0.3, size=3)
    return convex_polytope(bounded_hull(points, "random"))


def turn_quarter(rng: np.random.Generator) -> np.ndarray:
    """A rotation by multiples of 90° about the axes: aligned faces and edges."""
    rotation = np.eye(3)
    for axis in "xyz":
        rotation = rotation @ pin.utils.rotate(axis, np.pi / 2 * int(rng.integers(4)))
    return rotation


def assert_same_contact(new, old) -> None:
    assert new.points.shape == old.points.shape
    np.testing.assert_allclose(new.points, old.points, rtol=0, atol=1e-12)
    np.testing.assert_allclose(new.normal, old.normal, rtol=0, atol=1e-12)
    assert abs(new.separation - old.separation) <= 1e-12


@pytest.mark.parametrize("seed", range(4))
def test_polytope_contacts_equal_the_numpy_oracle(seed):
    """Random boxes and hulls, turned at random or by quarter turns (face and edge contacts),
    brought into touch (separation within ±tolerance) along the oracle's normal."""
    rng = np.random.default_rng(seed)
    multi = 0
    for _ in range(60):
        aligned = rng.random() < 0.5
        a, b = random_polytope(rng), random_polytope(rng)
        if aligned:
            a, b = box_polytope(rng.uniform(0.02, 0.3, size=3)), box_polytope(rng.uniform(0.02, 0.3, size=3))
        rot_a = np.eye(3) if aligned else random_rotation(rng)
        rot_b = rot_a @ turn_quarter(rng) if aligned else random_rotation(rng)
        pos_a, pos_b = rng.normal(size=3) * 0.1, rng.normal(size=3)
        tolerance = 10.0 ** rng.uniform(-9, -4)
        first = oracle.polytope_contact(a, (rot_a, pos_a), b, (rot_b, pos_b), tolerance)
        target = rng.uniform(-1, 1) * tolerance if rng.random() < 0.8 else 0.0
        pos_b = pos_b + (target - first.separation) * first.normal
        for distance in (None, target):
            old = oracle.polytope_contact(a, (rot_a, pos_a), b, (rot_b, pos_b), tolerance, distance)
            new = polytope_contact(a, (rot_a, pos_a), b, (rot_b, pos_b), tolerance, distance)
            assert_same_contact(new, old)
            multi += len(old.points) > 1
    assert multi > 20  # edges and faces were met, not only vertices


@pytest.mark.parametrize("seed", range(2))
def test_halfspace_contacts_equal_the_numpy_oracle(seed):
    rng = np.random.default_rng(seed)
    for _ in range(60):
        body = random_polytope(rng)
        normal = rng.normal(size=3)
        plane = halfspace_polytope(normal / np.linalg.norm(normal), float(rng.normal()))
        rot_p, pos_p = random_rotation(rng), rng.normal(size=3)
        rot = rot_p @ turn_quarter(rng) if rng.random() < 0.5 else random_rotation(rng)
        pos = rng.normal(size=3)
        tolerance = 10.0 ** rng.uniform(-9, -4)
        for plane_first in (True, False):
            pair = ((plane, (rot_p, pos_p)), (body, (rot, pos)))
            (a, place_a), (b, place_b) = pair if plane_first else pair[::-1]
            old = oracle.polytope_contact(a, place_a, b, place_b, tolerance)
            new = polytope_contact(a, place_a, b, place_b, tolerance)
            assert_same_contact(new, old)


def random_feature(rng: np.random.Generator) -> np.ndarray:
    """2D points: a point, a segment, a polygon, with repeated and collinear points."""
    kind = rng.integers(4)
    if kind == 0:
        base = rng.normal(size=(1, 2)) * 0.1
        return base + rng.normal(size=(int(rng.integers(1, 4)), 2)) * 1e-9
    if kind == 1:
        ends = rng.normal(size=(2, 2)) * 0.1
        t = np.concatenate([[0.0, 1.0], rng.random(int(rng.integers(0, 3)))])
        return ends[0] + t[:, None] * (ends[1] - ends[0])
    points = rng.normal(size=(int(rng.integers(3, 9)), 2)) * 0.1
    if kind == 3:
        points = np.vstack([points, points[:2] + 1e-10])
    return points


def test_planar_feature_intersections_equal_the_python_oracle():
    rng = np.random.default_rng(3)
    sizes = set()
    for _ in range(400):
        a, b = random_feature(rng), random_feature(rng)
        tolerance = 10.0 ** rng.uniform(-9, -6)
        for has_a, has_b in ((True, True), (False, True), (True, False)):
            old = oracle.intersect_features(a if has_a else None, b if has_b else None, tolerance)
            new = polygon.intersect_features(a, has_a, b, has_b, tolerance)
            assert new.shape == old.shape
            np.testing.assert_allclose(new, old, rtol=0, atol=1e-12)
            sizes.add(len(old))
    assert {0, 1, 2, 3, 4} <= sizes


def outcome(call):
    try:
        return "ok", call()
    except Exception as error:  # compared by type and message
        return "error", type(error).__name__, str(error)


def assert_same_outcome(new, old) -> None:
    assert new[0] == old[0], (new, old)
    if new[0] == "error":
        assert new[1:] == old[1:]
        return
    (points, normals), touching = new[1]
    (old_points, old_normals), old_touching = old[1]
    assert points.shape == old_points.shape and touching == old_touching
    np.testing.assert_allclose(points, old_points, rtol=0, atol=1e-12)
    np.testing.assert_allclose(normals, old_normals, rtol=0, atol=1e-12)


def oracle_check(self, data):
    self.touching = oracle.sphere_check(self, data)
    return self.touching


@pytest.mark.parametrize("build", [panda_push, panda_face_push, panda_peg_in_hole, block_in_palm_geometry])
def test_geometry_scenes_locate_as_the_oracle(build, monkeypatch):
    """Planned and perturbed configurations (touching, apart, penetrating, another point
    count): the same points, normals, touching pairs and errors as the numpy code.

    coal's GJK starts from its previous answer (a cached guess), so its distances
    depend on the calls before: each side runs the same sequence on its own scene."""
    new_scene, old_scene = build(), build()
    model, rng = new_scene.analyzer.model, np.random.default_rng(5)
    lo, hi = new_scene.default_range
    planned = [new_scene.plan(float(s)).q for s in np.linspace(lo, hi, 8)]
    qs = planned + [
        pin.integrate(model, planned[rng.integers(len(planned))], rng.normal(size=model.nv) * 10.0 ** rng.uniform(-9, -1))
        for _ in range(60)
    ]

    def run(analyzer):
        data, outcomes = analyzer.model.createData(), []
        for q in qs:
            pin.forwardKinematics(analyzer.model, data, q)
            outcomes.append([outcome(lambda: (b.locate(data), b.touching())) for b in analyzer.bound_contacts])
        return outcomes

    new = run(new_scene.analyzer)
    with monkeypatch.context() as patched:
        patched.setattr(pair_points, "polytope_contact", oracle.polytope_contact)
        patched.setattr(pair_points, "merge_in_plane", oracle.merge_in_plane)
        patched.setattr(UndeclaredCheck, "check", oracle_check)
        old = run(old_scene.analyzer)
    kinds = set()
    for new_row, old_row in zip(new, old):
        for n, o in zip(new_row, old_row):
            assert_same_outcome(n, o)
            kinds.add(o[0] if o[0] == "ok" else o[1])
    assert "ok" in kinds and kinds & {"ContactError", "NotTouchingError"}  # some located, some refused


def test_undeclared_check_equals_the_sphere_check_over_the_workspace():
    """Random arm configurations: the same touching pairs and penetration errors
    (each check on its own geometry data, as coal's answers depend on its previous ones)."""
    world = panda_push_world()
    declared = [(LEFT_TIP, "box"), (RIGHT_TIP, "box"), ("table", "box")]
    model, data, rng = world.model, world.model.createData(), np.random.default_rng(8)
    checks = [UndeclaredCheck(model, undeclared_pairs(model, world.geometry, declared), TOLERANCE) for _ in range(2)]
    results = set()
    for _ in range(150):
        q = rng.uniform(np.maximum(model.lowerPositionLimit, -1.0), np.minimum(model.upperPositionLimit, 1.0))
        q[-7:] = pin.SE3ToXYZQUAT(pin.SE3(random_rotation(rng), rng.uniform(-0.5, 0.5, size=3) + [0.5, 0.0, 0.3]))
        pin.forwardKinematics(model, data, q)
        new = outcome(lambda: checks[0].check(data))
        old = outcome(lambda: oracle.sphere_check(checks[1], data))
        assert new == old
        results.add(new[0] if new[0] == "error" else len(new[1]))
    assert "error" in results and 0 in results


def small_mesh() -> coal.BVHModelOBBRSS:
    """A tetrahedron as a coal mesh."""
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(4, 4)
    mesh.addVertices(np.array([[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.0, 0.15, 0.0], [0.0, 0.0, 0.1]]) - 0.05)
    mesh.addTriangles(np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]))
    mesh.endModel()
    return mesh


SHAPES = [
    small_mesh,
    lambda: coal.Box(0.2, 0.1, 0.3),
    lambda: coal.Sphere(0.07),
    lambda: coal.Cylinder(0.05, 0.2),
    lambda: coal.Capsule(0.04, 0.15),
    lambda: bounded_hull(np.random.default_rng(1).normal(size=(20, 3)) * 0.1, "hull"),
]


def placed_pair_check(shape_a, shape_b, rot_b, pos_b):
    """An UndeclaredCheck of two free objects (A at the origin), and its data at B's placement."""
    model = pin.Model()
    joint = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "b")
    geometry = pin.GeometryModel()
    geometry.addGeometryObject(pin.GeometryObject("A", 0, 0, pin.SE3.Identity(), shape_a))
    geometry.addGeometryObject(pin.GeometryObject("B", joint, 0, pin.SE3(np.eye(3), np.array([0.01, -0.02, 0.03])), shape_b))
    check = UndeclaredCheck(model, undeclared_pairs(model, geometry, []), TOLERANCE)
    data = model.createData()
    pin.forwardKinematics(model, data, pin.SE3ToXYZQUAT(pin.SE3(rot_b, pos_b)))
    return check, data


@pytest.mark.parametrize("seed", range(3))
def test_the_broad_phase_never_skips_a_pair_within_reach(seed):
    """Pairs placed at signed distances just inside and outside the tolerance (and the margin):
    the bounds never exceed coal's distance, every pair coal finds touching or penetrating
    is checked, and boxes apart by more than tolerance + margin along a face are skipped."""
    rng = np.random.default_rng(seed)
    found = skipped = 0
    for _ in range(40):
        make_a = SHAPES[rng.integers(len(SHAPES))]
        make_b = SHAPES[rng.integers(len(SHAPES))]
        shape_a, shape_b = make_a(), make_b()
        plane = rng.random() < 0.2
        if plane:
            shape_a = coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0)
        rot_b, direction = random_rotation(rng), rng.normal(size=3)
        check, data = placed_pair_check(shape_a, shape_b, rot_b, 0.5 * direction / np.linalg.norm(direction))
        for target in (-2 * TOLERANCE, 0.0, 0.5 * TOLERANCE, 0.999 * TOLERANCE, 1.001 * TOLERANCE,
                       TOLERANCE + 0.5 * BOUND_MARGIN, TOLERANCE + 2 * BOUND_MARGIN, 0.01):
            distance = move_to_distance(check, data, target)
            if not abs(distance) < 1.0:
                break
            rotations, translations = check._placements.current()
            spheres, bounds = clearance_kernel().clearance_bounds(
                np.array(rotations), np.array(translations), check.pairs.centres, check.pairs.radii,
                check._box_centres, check._halves, check.pairs.objects, check._kinds, check._normals, check._offsets,
                *check._hulls,
            )
            assert bounds[0] <= max(distance, 0.0) + 1e-9 and spheres[0] <= bounds[0]
            candidates = clearance_kernel().clearance_candidates(
                np.array(rotations), np.array(translations), check.pairs.centres, check.pairs.radii,
                check._box_centres, check._halves, check.pairs.objects, check._kinds, check._normals,
                check._offsets, *check._hulls, *check._limits,
            )
            result = check.data.collisionResults[0]
            result.clear()
            if pin.computeCollision(check.pairs.geometry, check.data, 0):
                assert list(candidates) == [0], (target, distance)
                found += 1
            skipped += len(candidates) == 0
    assert found > 20 and skipped > 20


def move_to_distance(check: UndeclaredCheck, data: pin.Data, target: float) -> float:
    """Shift object B (joint 1) along the closest-point direction to signed distance ``target``;
    returns the distance then, by coal with tight GJK/EPA tolerances (the defaults, 1e-6,
    report 0 for boxes 1e-7 apart), or coal's failure value (-DBL_MAX) if it fails."""
    geometry, geometry_data = check.pairs.geometry, check.data
    request = coal.DistanceRequest()
    request.gjk_tolerance = request.epa_tolerance = 1e-12
    shapes = [obj.geometry for obj in geometry.geometryObjects]
    for step in range(4):
        pin.updateGeometryPlacements(check.model, data, geometry, geometry_data)
        placed = [coal.Transform3s(m.rotation, m.translation) for m in geometry_data.oMg]
        result = coal.DistanceResult()
        distance = coal.distance(shapes[0], placed[0], shapes[1], placed[1], request, result)
        if step == 3 or not abs(distance) < 1.0:  # coal's EPA gives -DBL_MAX when it fails
            return float(distance)
        data.oMi[1].translation = data.oMi[1].translation + (target - distance) * np.array(result.normal)


def test_boxes_apart_along_a_face_are_skipped():
    check, data = placed_pair_check(coal.Box(0.2, 0.2, 0.2), coal.Box(0.2, 0.2, 0.2), np.eye(3), np.zeros(3))
    for gap, skipped in ((TOLERANCE, False), (TOLERANCE + 2 * BOUND_MARGIN, True)):
        data.oMi[1].translation = np.array([0.2 + gap - 0.01, 0.0, 0.0])
        pin.updateGeometryPlacements(check.model, data, check.pairs.geometry, check.data)
        rotations, translations = check._placements.current()
        candidates = clearance_kernel().clearance_candidates(
            np.array(rotations), np.array(translations), check.pairs.centres, check.pairs.radii,
            check._box_centres, check._halves, check.pairs.objects, check._kinds, check._normals,
            check._offsets, *check._hulls, *check._limits,
        )
        assert (len(candidates) == 0) is skipped


def test_object_bounds_contain_their_shapes():
    """Every vertex of a hull lies in its bounding box; half-spaces are their own kind."""
    hull = SHAPES[-1]()
    check, _ = placed_pair_check(coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0), hull, np.eye(3), np.zeros(3))
    kinds, centres, halves = object_bounds(check.pairs)
    assert list(kinds) == [clearance_kernel().HALFSPACE, clearance_kernel().BOUNDED]
    points = np.array(hull.points())
    assert np.all(np.abs(points - centres[1]) <= halves[1] + 1e-15)


def test_placement_views_follow_updates_and_fall_back_to_reads():
    world = panda_push_world()
    model, geometry = world.model, world.geometry
    data, geometry_data = model.createData(), pin.GeometryData(geometry)
    views = PlacementViews(geometry_data.oMg)
    assert views.live and views._stacked is not None  # this stack shares the placements' memory
    for live in (True, False):
        views.live = live
        views._stacked = views._stacked if live else None
        for _ in range(3):
            pin.forwardKinematics(model, data, pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq)))
            pin.updateGeometryPlacements(model, data, geometry, geometry_data)
            rotations, translations = views.current()
            stacked_rotations, stacked_translations = views.stacked()
            for k, placement in enumerate(geometry_data.oMg):
                assert np.array_equal(rotations[k], placement.rotation)
                assert np.array_equal(translations[k], placement.translation)
                assert np.array_equal(stacked_rotations[k], placement.rotation)
                assert np.array_equal(stacked_translations[k], placement.translation)


def test_kernels_are_cached_on_disk_and_loaded_by_a_new_process(tmp_path):
    # Two fresh processes sharing a private cache folder: the first compiles and writes the
    # cache, the second loads every overload from it. (A private folder, so that other
    # processes of the suite writing the package's own cache cannot interfere.)
    code = (
        "import numpy as np; from jampin.geometry.polytope import box_polytope, polytope_contact\n"
        "from jampin.geometry.kernels import contact_kernel\n"
        "polytope_contact(box_polytope(np.ones(3)), (np.eye(3), np.zeros(3)), box_polytope(np.ones(3)),"
        " (np.eye(3), np.array([0.0, 0.0, 2.0])), 1e-9)\n"
        "stats = contact_kernel().separating_contact.stats\n"
        "print(sum(stats.cache_hits.values()), sum(stats.cache_misses.values()), stats.cache_path)"
    )
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    runs = []
    for _ in range(2):
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
        hits, misses, path = out.stdout.split()
        runs.append((int(hits), int(misses)))
        assert path.startswith(str(tmp_path))
    assert runs[0][1] >= 1  # compiled (the private cache was empty) ...
    assert runs[1][0] >= 1 and runs[1][1] == 0  # ... and loaded, not compiled again
    assert any(f.endswith(".nbi") for _, _, files in os.walk(tmp_path) for f in files)


def test_tangent_bases_equal_the_numpy_oracle():
    """Stacks of random normals, axis-aligned ones and ties between the least-aligned axes."""
    rng = np.random.default_rng(4)
    special = np.array([[1, 1, 1], [0, 0, 1], [1, 0, 0], [0, -1, 0], [0.6, 0.8, 0], [0, 0.6, -0.8]], dtype=float)
    for normals in (rng.normal(size=(7, 3)), rng.normal(size=(4, 5, 3)), rng.normal(size=3), special):
        normals = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
        for plane in (None, np.array([0.0, 0.0, 1.0]), np.array([0.6, 0.0, 0.8])):
            new, old = tangent_bases(normals, plane), oracle.tangent_bases(normals, plane)
            assert new.shape == old.shape
            np.testing.assert_allclose(new, old, rtol=0, atol=1e-15)


def test_planar_merging_equals_the_python_oracle():
    """Points in groups closer than the tolerance in the plane (any spread across it), or not."""
    rng = np.random.default_rng(6)
    merged = 0
    for _ in range(200):
        normal = rng.normal(size=3)
        plane = normal / np.linalg.norm(normal)
        tolerance = 10.0 ** rng.uniform(-9, -5)
        centres = rng.normal(size=(int(rng.integers(1, 4)), 3)) * 0.1
        points = centres[rng.integers(len(centres), size=int(rng.integers(1, 7)))]
        points = points + rng.normal(size=points.shape) * tolerance * 0.3 + np.outer(rng.normal(size=len(points)), plane)
        new, old = pair_points.merge_in_plane(points, plane, tolerance), oracle.merge_in_plane(points, plane, tolerance)
        assert new.shape == old.shape
        np.testing.assert_allclose(new, old, rtol=0, atol=1e-12)
        merged += len(old) < len(points)
    assert 50 < merged < 200
