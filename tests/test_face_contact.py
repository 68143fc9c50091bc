"""Face contacts: a sliding patch is its support points, made determinate.

Scenes built in code: a free box (0.4 × 0.3 × 0.2 m, frame at the middle of its
bottom-left edge) on the floor z = 0, pushed in +x. Two variants:

* fence: two corners of its back face slide along a fence (y = 0.15) and one
  pusher tip slides up its left face (the fence absorbs torsion about z);
* wall: one point of its back face slides along a wall and two pushers, moving
  at the same x speed in different directions, slide on its left face (the
  torsion goes into the pushers, so each vertex's column of M differs).

The floor contact is a triangle (three sliding points, or one FaceContact) or the
rectangle of the bottom face (one FaceContact). Lengths scale by ``length``,
masses by ``mass``, and the whole world moves by ``world``.
"""

from __future__ import annotations

import itertools

import numpy as np
import pinocchio as pin
import pytest

from jampin import ContactError, FaceContact, InputError, JamAnalyzer, Verdict, VertexFaceContact
from jampin.analysis.constraints import row_vectors
from jampin.analysis.statics import stacked_wrenches
from jampin.contacts.kinematics import contact_kinematics
from jampin.scenes.block_in_palm import block_in_palm, block_in_palm_contacts

TRIANGLE = [(0.0, 0.0, 0.0), (0.4, -0.15, 0.0), (0.4, 0.15, 0.0)]
RECTANGLE = [(0.0, -0.15, 0.0), (0.4, -0.15, 0.0), (0.4, 0.15, 0.0), (0.0, 0.15, 0.0)]
SLANT = 0.3
BOX_X = 0.5
WALL_X = 0.0


def pushed(
    support: str = "face",
    wall: bool = False,
    world: pin.SE3 = pin.SE3.Identity(),
    length: float = 1.0,
    mass: float = 1.0,
    vertices=TRIANGLE,
    basis=None,
    mu=(0.3, 0.2, 0.5),
    floor_offset: float = 0.0,
):
    """The analyzer, q and planned velocities of the pushed box (see the module docstring)."""
    mu_floor, mu_fence, mu_pusher = mu
    model = pin.Model()
    model.gravity = pin.Motion(world.rotation @ np.array([0.0, 0.0, -9.81]), np.zeros(3))
    box = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "box_joint")
    inertia = pin.Inertia.FromBox(mass, 0.4 * length, 0.3 * length, 0.2 * length)
    model.appendBodyToJoint(box, inertia.se3Action(pin.SE3(np.eye(3), np.array([0.2, 0.0, 0.1]) * length)), pin.SE3.Identity())
    model.addBodyFrame("box", box, pin.SE3.Identity(), 0)
    pushers = [(-0.1 - BOX_X * SLANT, SLANT), (0.1 - BOX_X * SLANT / 3, SLANT / 3)] if wall else [(-0.15, SLANT)]
    contacts, q_pushers, v_plan = [], [], {}
    for i, (y0, slant) in enumerate(pushers):
        axis = np.array([1.0, slant, 0.0]) / np.hypot(1.0, slant)
        joint = model.addJoint(
            0, pin.JointModelPrismaticUnaligned(axis), world * pin.SE3(np.eye(3), np.array([0.0, y0, 0.0]) * length),
            f"pusher{i}_joint",
        )
        model.appendBodyToJoint(joint, pin.Inertia.Zero(), pin.SE3.Identity())
        model.addBodyFrame(f"pusher{i}", joint, pin.SE3.Identity(), 0)
        contacts.append(VertexFaceContact(
            f"pusher{i}_tip", f"pusher{i}", np.array([0.0, 0.0, 0.05]) * length, face_body="box",
            face_normal=(-1, 0, 0), face_point=(0, 0, 0), mode="sliding", mu=mu_pusher,
        ))
        q_pushers.append(BOX_X * length / axis[0])
        v_plan[f"pusher{i}_joint"] = 0.1 * length / axis[0]  # every pusher at 0.1 [length/s] along x
    fixed = dict(face_body="universe", mode="sliding")
    fence_normal, fence_point = world.rotation @ np.array([0.0, -1.0, 0.0]), world.act(np.array([0.0, 0.15, 0.0]) * length)
    guides = [(WALL_X, 0.15, 0.1)] if wall else [(0.0, 0.15, 0.1), (0.4, 0.15, 0.1)]
    for i, vertex in enumerate(guides):
        contacts.append(VertexFaceContact(
            f"guide{i}", "box", np.array(vertex) * length, face_normal=fence_normal,
            face_point=fence_point, mu=mu_fence, **fixed,
        ))
    up = world.rotation @ np.array([0.0, 0.0, 1.0])
    floor = dict(face_normal=up, face_point=world.translation + floor_offset * up)
    corners = np.array(vertices) * length
    if support == "face":
        contacts.insert(0, FaceContact("floor", "box", corners, "universe", mu=mu_floor, basis=basis, **floor))
    else:
        for i, corner in enumerate(corners):
            contacts.insert(i, VertexFaceContact(f"floor[{i}]", "box", corner, mu=mu_floor, **fixed, **floor))
    roles = {f"pusher{i}_joint": "position" for i in range(len(pushers))}
    analyzer = JamAnalyzer(model, contacts, roles=roles)
    placement = world * pin.SE3(np.eye(3), np.array([BOX_X, 0.0, 0.0]) * length)
    q = np.concatenate([pin.SE3ToXYZQUAT(placement), q_pushers])
    return analyzer, q, v_plan


def box_tau(analyzer: JamAnalyzer, wrench) -> dict:
    """A box wrench [N, N·m] in the box frame (body-local free-flyer efforts)."""
    return {"box_joint": np.asarray(wrench, dtype=float)}


@pytest.mark.parametrize("wall", [False, True])
@pytest.mark.parametrize("mu", [(0.3, 0.2, 0.5), (0.5, 0.3, 0.3), (0.1, 0.6, 0.2)])
def test_triangle_face_is_three_point_support(wall, mu):
    face, q, v = pushed("face", wall, mu=mu)
    points, _, _ = pushed("points", wall, mu=mu)
    a, b = face.analyze(q, v), points.analyze(q, v)
    assert a.verdict is b.verdict and a.verdict is not Verdict.NOT_STABLE
    assert np.isfinite(a.conditioning.statics) and np.isfinite(a.conditioning.kinematics)
    np.testing.assert_allclose(a.position_efforts, b.position_efforts, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(np.asarray(a.jamming_matrix), np.asarray(b.jamming_matrix), rtol=1e-9, atol=1e-12)
    assert a.margin == pytest.approx(b.margin, rel=1e-9, abs=1e-12)
    assert a.verify() and b.verify()
    # The face reports N and its first moments; the points' forces give the same N and CoP.
    forces = b.intensities[:3]
    assert a.intensities[0] == pytest.approx(forces.sum(), rel=1e-10)
    corners = np.array(TRIANGLE) + [BOX_X, 0.0, 0.0]
    np.testing.assert_allclose(a.centre_of_pressure("floor"), forces @ corners / forces.sum(), atol=1e-12)
    assert a.jamming_matrix.columns[:3] == ("floor[0]:y", "floor[1]:y", "floor[2]:y")
    assert a.intensity_labels[:3] == ("floor:n", "floor:m1", "floor:m2")
    if wall:  # torsion reaches the pushers: the vertices' z columns differ
        z = np.asarray(a.jamming_matrix)[:, a.jamming_matrix.n_y : a.jamming_matrix.n_y + 3]
        assert np.ptp(z, axis=1).max() > 1e-3 * np.abs(z).max()


def wrench_block(analyzer: JamAnalyzer, q: np.ndarray, v: dict) -> tuple[np.ndarray, np.ndarray]:
    """Φ's columns of the floor contact and every vertex's ``D_iᵀ(n − μ s)``, shape (nv, ·)."""
    result = analyzer.analyze(q, v)
    kin = contact_kinematics(analyzer.model, analyzer.data, q, analyzer.bound_contacts)
    layout = analyzer.layout
    directions = row_vectors(kin.normals[None], layout, None)
    phi = stacked_wrenches(kin.jacobians[None], directions, kin.normals[None], result.sliding_directions[None], layout)[0]
    k = 4 if analyzer.contact_names[3].startswith("floor") else 3
    floor_rows = [r for r, p in enumerate(layout.row_contact) if p < k]
    edges = np.stack([
        kin.jacobians[i].T @ (kin.normals[i] - analyzer.mu[i] * result.sliding_directions[i]) for i in range(k)
    ], axis=1)
    return phi[:, floor_rows], edges


@pytest.mark.parametrize("wall", [False, True])
def test_phi_blocks_span_the_same_space(wall):
    face, q, v = pushed("face", wall)
    points, _, _ = pushed("points", wall)
    block, _ = wrench_block(face, q, v)
    three, _ = wrench_block(points, q, v)
    assert np.linalg.matrix_rank(block, tol=1e-9) == 3
    assert np.linalg.matrix_rank(np.hstack([block, three]), tol=1e-9) == 3
    rectangle, _, _ = pushed("face", wall, vertices=RECTANGLE)
    block, edges = wrench_block(rectangle, q, v)
    assert edges.shape[1] == 4
    assert np.linalg.matrix_rank(np.hstack([block, edges]), tol=1e-9) == 3


@pytest.mark.parametrize("wall", [False, True])
def test_rectangle_does_not_depend_on_its_basis(wall):
    reference = None
    for basis in itertools.combinations(range(4), 3):
        analyzer, q, v = pushed("face", wall, vertices=RECTANGLE, basis=basis)
        result = analyzer.analyze(q, v)
        assert result.verify()
        if reference is None:
            reference = result
            continue
        assert result.verdict is reference.verdict
        np.testing.assert_allclose(result.position_efforts, reference.position_efforts, rtol=1e-10)
        np.testing.assert_allclose(result.intensities, reference.intensities, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(np.asarray(result.jamming_matrix), np.asarray(reference.jamming_matrix), rtol=1e-9, atol=1e-12)
        assert result.margin == pytest.approx(reference.margin, rel=1e-9, abs=1e-12)


def inside_rectangle(point: np.ndarray) -> bool:
    x, y = point[0] - BOX_X, point[1]
    return bool(0.0 < x < 0.4 and -0.15 < y < 0.15)


@pytest.mark.parametrize("axis", [1, 0])
def test_centre_of_pressure_across_the_edge(axis):
    """A torque on the box moves the CoP linearly; not-stable exactly where it leaves the rectangle."""
    rectangle, q, v = pushed("face", vertices=RECTANGLE)
    points, _, _ = pushed("points", vertices=RECTANGLE[:3])  # three corners: the same barycentric split

    def centre(torque: float) -> tuple[np.ndarray, object]:
        wrench = np.zeros(6)
        wrench[3 + axis] = torque
        result = rectangle.analyze(q, v, tau=box_tau(rectangle, wrench))
        oracle = points.analyze(q, v, tau=box_tau(points, wrench))
        forces = oracle.intensities[:3]
        expected = forces @ (np.array(RECTANGLE[:3]) + [BOX_X, 0, 0]) / forces.sum()
        np.testing.assert_allclose(result.centre_of_pressure("floor"), expected, atol=1e-12)
        return expected, result

    # The CoP is affine in the torque: find where it crosses each edge, then probe either side.
    c0, c1 = centre(0.0)[0], centre(1.0)[0]
    slope = c1 - c0
    coordinate = 0 if axis == 1 else 1
    bounds = (BOX_X, BOX_X + 0.4) if coordinate == 0 else (-0.15, 0.15)
    for bound in bounds:
        critical = (bound - c0[coordinate]) / slope[coordinate]
        for factor, stable in ((1 - 1e-6, True), (1 + 1e-6, False), (1.5, False)):
            point, result = centre(critical * factor)
            assert inside_rectangle(point) is stable
            if stable:  # other contacts may fail condition 3 under a large torque, never the floor
                assert result.failure is None or "floor" not in result.failure.where
            else:
                assert result.verdict is Verdict.NOT_STABLE and result.failure.condition == 3
                assert "floor" in result.failure.where
                assert "centre of pressure leaves the patch" in result.explain()
        assert centre(0.0)[1].verdict is Verdict.POSSIBLE


def world_placements():
    rotation = pin.utils.rpyToMatrix(0.3, -0.7, 1.9)
    return [pin.SE3(rotation, np.array([0.4, -1.3, 2.2])), pin.SE3(pin.utils.rpyToMatrix(3.0, 0.2, -0.4), np.zeros(3))]


@pytest.mark.parametrize("wall", [False, True])
@pytest.mark.parametrize("world", world_placements())
def test_invariance_to_world_motion_and_units(wall, world):
    reference, q, v = pushed("face", wall, vertices=RECTANGLE)
    expected = reference.analyze(q, v)
    length, mass = 0.03, 250.0
    moved, q2, v2 = pushed("face", wall, world=world, length=length, mass=mass, vertices=RECTANGLE)
    result = moved.analyze(q2, v2)
    assert result.verdict is expected.verdict
    assert result.margin == pytest.approx(expected.margin, rel=1e-7, abs=1e-10)
    np.testing.assert_allclose(result.position_efforts, expected.position_efforts * mass, rtol=1e-7)
    np.testing.assert_allclose(result.intensities[0], expected.intensities[0] * mass, rtol=1e-7)
    cop = world.act((expected.centre_of_pressure("floor")) * length)
    np.testing.assert_allclose(result.centre_of_pressure("floor"), cop, atol=1e-9 * length)
    assert result.verify()


def test_spinning_face_is_refused():
    """Two pushers at different x speeds turn the box about the floor normal."""
    analyzer, q, v = pushed("face", wall=True)
    v = dict(v)
    v["pusher1_joint"] *= 1.3
    with pytest.raises(ContactError, match="'floor'.*turns about its normal"):
        analyzer.analyze(q, v)
    points, _, _ = pushed("points", wall=True)  # as points the same plan is fine
    assert points.analyze(q, v).verdict in tuple(Verdict)


def test_planar_edge_face_is_two_point_model():
    scene = block_in_palm()
    model = scene.analyzer.model
    palm, _, finger = block_in_palm_contacts(0.5, 1.0, 2.0)
    edge = FaceContact(
        "palm", "block", [(0.0, 0.0, 0.0), (2.0, 0.0, 0.0)], "universe", (0.0, 1.0, 0.0), (0.0, 0.0, 0.0), mu=0.5
    )
    analyzer = JamAnalyzer(model, [edge, finger], roles={"finger_joint": "position"}, plane="xy")
    assert analyzer.intensity_labels == ("palm:n", "palm:m1", "finger:n")
    for x in (0.3, 0.5, 0.76, 1.2):
        point = scene.plan(x)
        a, b = analyzer.analyze(point.q, point.v_plan), scene.analyze(x)
        assert a.verdict is b.verdict
        if b.position_efforts is not None:
            np.testing.assert_allclose(a.position_efforts, b.position_efforts, rtol=1e-10)
            np.testing.assert_allclose(np.asarray(a.jamming_matrix), np.asarray(b.jamming_matrix), rtol=1e-10)
            assert a.intensities[0] == pytest.approx(b.intensities[:2].sum(), rel=1e-10)
        assert a.margin == pytest.approx(b.margin, rel=1e-10, abs=1e-12) or np.isnan(b.margin)
    with pytest.raises(ContactError, match="'floor'.*planar analysis"):
        JamAnalyzer(model, [FaceContact("floor", "block", TRIANGLE, "universe", (0, 1, 0)), finger],
                    roles={"finger_joint": "position"}, plane="xy")


@pytest.mark.parametrize(
    ("vertices", "message"),
    [
        ([(0, 0, 0), (0.4, 0, 0), (0.4, 0.3, 0.01), (0, 0.3, 0)], "not coplanar"),
        ([(0, 0, 0), (0.4, 0.3, 0), (0.4, 0.3, 0), (0, 0.3, 0)], "vertices 1 and 2 coincide"),
        ([(0, 0, 0), (0.2, 0, 0), (0.4, 0, 0)], "collinear"),
        ([(0, 0, 0), (0, 0, 0)], "coincide"),
        ([(0, 0, 0)], "at least 2 vertices"),
        ([[0, 0], [1, 1], [2, 0]], r"\(k, 3\)"),
    ],
)
def test_malformed_faces_are_refused(vertices, message):
    analyzer, _, _ = pushed("face")
    with pytest.raises(ContactError, match=message):
        FaceContact("bad", "box", vertices, "universe", (0, 0, 1)).bind(analyzer.model)


def test_face_must_lie_on_its_plane():
    analyzer, q, v = pushed("face", floor_offset=0.01)
    with pytest.raises(ContactError, match="'floor'.*off the face"):
        analyzer.analyze(q, v)


def test_the_friction_analysis_refuses_faces_and_says_why():
    from jampin.plan.friction import critical_friction
    from jampin.plan.friction_box import verdict_over_intervals
    from jampin.plan.plan_point import PlanPoint

    analyzer, q, v = pushed("face")
    with pytest.raises(InputError, match="face contacts \\['floor'\\]: a face's d \\+ 1 Phi columns share one mu"):
        critical_friction(analyzer, PlanPoint(q, v))
    with pytest.raises(InputError, match="not affine"):
        verdict_over_intervals(analyzer, PlanPoint(q, v), 0.4, 0.6)


@pytest.mark.parametrize("mu", [0.45, 0.5, 0.55])
def test_block_in_palm_with_a_palm_face_is_the_planar_model(mu):
    """The paper's example in 3D (palm face, finger edge) gives the planar two-point answers."""
    from jampin.scenes.block_in_palm_face import block_in_palm_face

    spatial, planar = block_in_palm_face(mu=mu), block_in_palm(mu=mu)
    for x in (0.3, 0.5, 0.6, 0.7, 0.8, 1.0, 1.4):
        a, b = spatial.analyze(x), planar.analyze(x)
        assert a.verdict is b.verdict
        np.testing.assert_allclose(a.position_efforts, b.position_efforts, rtol=1e-9)
        assert a.intensities[0] == pytest.approx(b.intensities[:2].sum(), rel=1e-9)
        if a.verdict is Verdict.IMPOSSIBLE:
            assert a.verify()


def test_batch_equals_single_analyses_with_faces():
    analyzer, q, v = pushed("face", vertices=RECTANGLE)
    torques = np.array([0.0, 1.0, 40.0])  # the last tips the box over its front edge
    tau = np.zeros((3, 6))
    tau[:, 4] = torques
    batch = analyzer.analyze_batch(np.stack([q] * 3), np.array([list(v.values())] * 3), tau)
    for i in range(3):
        single = analyzer.analyze(q, v, tau={"box_joint": tau[i]})
        result = batch.result(i)
        assert result.verdict is single.verdict
        np.testing.assert_allclose(result.intensities, single.intensities, rtol=1e-12)
        np.testing.assert_allclose(result.centre_of_pressure("floor"), single.centre_of_pressure("floor"), rtol=1e-12)
    assert batch.result(2).failure.where == ("floor",)


def test_face_vertices_belong_to_their_face():
    from jampin.contacts.patch import face_of

    analyzer, _, _ = pushed("face", vertices=RECTANGLE)
    assert [face_of(analyzer.layout, k) for k in range(len(analyzer.contact_names))] == ["floor"] * 4 + [None] * 3


def test_a_face_has_at_most_max_face_vertices_from_python_as_from_scene_files():
    from jampin.contacts.face_polygon import MAX_FACE_VERTICES

    def circle(k: int) -> np.ndarray:
        angle = np.linspace(0.0, 2.0 * np.pi, k, endpoint=False)
        return np.column_stack([0.2 * np.cos(angle), 0.2 * np.sin(angle), np.zeros(k)])

    analyzer, q, v = pushed("face", vertices=circle(MAX_FACE_VERTICES))  # the limit itself is analysed
    assert analyzer.analyze(q, v).verdict in set(Verdict)
    with pytest.raises(ContactError, match=f"'floor'.*1025 vertices, more than the limit of {MAX_FACE_VERTICES}"):
        pushed("face", vertices=circle(MAX_FACE_VERTICES + 1))
