"""Rolling faces: a box riding stuck on the pushed box is the two boxes welded together.

The pushed box of ``test_face_contact`` (fence variant, triangle support) carries
a second box, 0.2 × 0.3 × 0.1 m, 0.5 kg, whose bottom face (a rectangle) sticks
on the lower box's top face: one rolling FaceContact (6 rows). While its wrench is
strictly inside the contact wrench cone, the analysis equals that of one rigid
body with both boxes' inertia. A force or a torque on the rider pushes the wrench
to the cone's boundary at closed-form values: ``|F| = μ N`` for a force through
the patch centre, ``|τ| = μ N r`` for a torque about the normal (the rectangle's
corners all at distance r from its centre).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from test_face_contact import BOX_X, pushed

from jampin import ContactError, FaceContact, JamAnalyzer, Verdict
from jampin.analysis.wrench_cone import edge_inside, polygon_inside

RIDER = (0.2, 0.3, 0.1)
RIDER_MASS = 0.5
RIDER_AT = np.array([0.1, 0.0, 0.2])  # rider frame (centre of its bottom face) in the lower box frame
MU_RIDER = 0.1


def rider_scene(weld: bool, order=(0, 1, 2, 3)):
    """The pushed box with the rider: as a second body on a rolling face (its corners in ``order``),
    or welded to the box."""
    analyzer, q, v = pushed("face")
    model = analyzer.model.copy()
    box = model.getJointId("box_joint")
    inertia = pin.Inertia.FromBox(RIDER_MASS, *RIDER).se3Action(pin.SE3(np.eye(3), np.array([0.0, 0.0, RIDER[2] / 2])))
    sources = list(_contacts(analyzer))
    if weld:
        model.appendBodyToJoint(box, inertia.se3Action(pin.SE3(np.eye(3), RIDER_AT)), pin.SE3.Identity())
        return JamAnalyzer(model, sources, roles={"pusher0_joint": "position"}), q, v
    top = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "rider_joint")
    model.appendBodyToJoint(top, inertia, pin.SE3.Identity())
    model.addBodyFrame("rider", top, pin.SE3.Identity(), 0)
    hx, hy = RIDER[0] / 2, RIDER[1] / 2
    corners = [[(-hx, -hy, 0.0), (hx, -hy, 0.0), (hx, hy, 0.0), (-hx, hy, 0.0)][j] for j in order]
    sources.append(FaceContact("rider", "rider", corners, "box", (0, 0, 1), (0, 0, 0.2), mode="rolling", mu=MU_RIDER))
    rider_q = pin.SE3ToXYZQUAT(pin.SE3(np.eye(3), RIDER_AT + [BOX_X, 0.0, 0.0]))
    return JamAnalyzer(model, sources, roles={"pusher0_joint": "position"}), np.concatenate([q, rider_q]), v


def _contacts(analyzer):
    from test_face_contact import TRIANGLE  # the same contacts as pushed("face"), rebuilt

    from jampin import VertexFaceContact

    fixed = dict(face_body="universe", mode="sliding")
    fence = dict(face_normal=(0.0, -1.0, 0.0), face_point=(0.0, 0.15, 0.0), mu=0.2, **fixed)
    return [
        FaceContact("floor", "box", TRIANGLE, "universe", (0, 0, 1), (0, 0, 0), mu=0.3),
        VertexFaceContact("pusher0_tip", "pusher0", (0.0, 0.0, 0.05), face_body="box", face_normal=(-1, 0, 0),
                          face_point=(0, 0, 0), mode="sliding", mu=0.5),
        VertexFaceContact("guide0", "box", (0.0, 0.15, 0.1), **fence),
        VertexFaceContact("guide1", "box", (0.4, 0.15, 0.1), **fence),
    ]


def test_rolling_face_is_a_weld():
    welded, q, v = rider_scene(weld=True)
    riding, q2, _ = rider_scene(weld=False)
    assert riding.intensity_labels[-6:] == tuple(f"rider:{s}" for s in ("n", "t1", "t2", "m1", "m2", "mn"))
    a, b = welded.analyze(q, v), riding.analyze(q2, v)
    assert a.verdict is b.verdict and b.verdict is not Verdict.NOT_STABLE and b.verify()
    np.testing.assert_allclose(b.position_efforts, a.position_efforts, rtol=1e-9)
    np.testing.assert_allclose(np.asarray(b.jamming_matrix), np.asarray(a.jamming_matrix), rtol=1e-9, atol=1e-12)
    assert b.margin == pytest.approx(a.margin, rel=1e-9)
    assert b.jamming_matrix.columns == a.jamming_matrix.columns  # a rolling face adds no columns
    # The rider's wrench: its weight on the patch centre, and the push that accelerates nothing.
    wrench = b.intensities[-6:]
    assert wrench[0] == pytest.approx(RIDER_MASS * 9.81, rel=1e-9)
    np.testing.assert_allclose(b.centre_of_pressure("rider"), RIDER_AT + [BOX_X, 0, 0], atol=1e-9)


@pytest.mark.parametrize(("component", "threshold"), [
    (0, MU_RIDER * RIDER_MASS * 9.81),  # force along x through the patch centre
    (1, MU_RIDER * RIDER_MASS * 9.81),
    (5, MU_RIDER * RIDER_MASS * 9.81 * np.hypot(RIDER[0] / 2, RIDER[1] / 2)),  # torque about z
])
def test_rolling_face_leaves_its_cone_where_the_closed_form_says(component, threshold):
    riding, q, v = rider_scene(weld=False)
    for factor, inside in ((0.999, True), (1.001, False), (-0.999, True), (-1.001, False)):
        load = np.zeros(6)
        load[component] = factor * threshold
        result = riding.analyze(q, v, tau={"rider_joint": load})
        failed = result.failure is not None and "rider" in result.failure.where
        assert failed is not inside, (factor, result.explain())
        if failed:
            assert "contact wrench cone" in result.explain()


def test_rolling_face_corners_in_any_order():
    """The rider's corners in every order: the same verdict, margin, wrench (as world vectors) and CoP."""
    import itertools

    riding, q, v = rider_scene(weld=False)
    load = {"rider_joint": np.array([0.2, -0.1, 0.0, 0.01, 0.0, 0.03])}
    reference = riding.analyze(q, v, tau=load)

    def world_wrench(analyzer, result, order):
        patch = analyzer.layout.patches[-1][2]
        corners = np.array([(-1, -1), (1, -1), (1, 1), (-1, 1)], dtype=float)[list(order)] * np.array(RIDER[:2]) / 2
        e1 = corners[patch.axis[1]] - corners[patch.axis[0]]
        e1 = np.r_[e1, 0.0] / np.linalg.norm(e1)
        e2 = np.cross((0.0, 0.0, 1.0), e1)
        n, t1, t2, m1, m2, mn = result.intensities[-6:]
        return n, t1 * e1 + t2 * e2, m1 * e1 + m2 * e2, mn

    expected = world_wrench(riding, reference, (0, 1, 2, 3))
    for order in itertools.permutations(range(4)):
        analyzer, q2, _ = rider_scene(weld=False, order=order)
        result = analyzer.analyze(q2, v, tau=load)
        assert result.verdict is reference.verdict and result.verdict is not Verdict.NOT_STABLE
        assert result.margin == pytest.approx(reference.margin, rel=1e-12)
        for got, want in zip(world_wrench(analyzer, result, order), expected):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
        np.testing.assert_allclose(result.centre_of_pressure("rider"), reference.centre_of_pressure("rider"), atol=1e-12)


def test_wrench_cone_tests_against_brute_force():
    """The exact edge test and the verified SOCP agree with sampled vertex-force splits."""
    rng = np.random.default_rng(3)
    square = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    for _ in range(40):
        forces = np.column_stack([rng.normal(size=(4, 2)) * 0.3, rng.uniform(0.2, 1.0, 4)])
        slack = 0.5 * forces[:, 2] - np.hypot(forces[:, 0], forces[:, 1])
        wrench = np.array([
            forces[:, 2].sum(), forces[:, 0].sum(), forces[:, 1].sum(),
            (square[:, 1] * forces[:, 2]).sum(), (-square[:, 0] * forces[:, 2]).sum(),
            (square[:, 0] * forces[:, 1] - square[:, 1] * forces[:, 0]).sum(),
        ])
        inside, witness = polygon_inside(wrench, square, 0.5, 1e-9)
        if (slack > 0).all():
            assert inside  # a strictly inside split exists, so the test must find one
        if inside:
            assert (0.5 * witness[:, 2] - np.hypot(witness[:, 0], witness[:, 1]) > 0).all()
    assert not polygon_inside(np.array([1.0, 0.6, 0, 0, 0, 0]), square, 0.5, 1e-9)[0]  # |F_t| > mu N
    assert not polygon_inside(np.array([1.0, 0, 0, 0.2, 0, 0]), square, 0.5, 1e-9)[0]  # CoP off the patch
    assert edge_inside(np.array([1.0, 0.4, 0.0]), np.array([-0.5, 0.5]), 0.5, 1e-9)
    assert not edge_inside(np.array([1.0, 0.5, 0.0]), np.array([-0.5, 0.5]), 0.5, 1e-9)
    assert not edge_inside(np.array([1.0, 0.0, 0.5]), np.array([-0.5, 0.5]), 0.5, 1e-9)


def test_rolling_edge_in_3d_is_refused():
    riding, _, _ = rider_scene(weld=False)
    edge = FaceContact("edge", "rider", [(0, 0, 0), (0.1, 0, 0)], "box", (0, 0, 1), mode="rolling")
    with pytest.raises(ContactError, match="'edge'.*rolling edge"):
        JamAnalyzer(riding.model, [*_contacts(riding), edge], roles={"pusher0_joint": "position"})


def planar_rolling_edge(weld: bool, mu_palm: float = 0.5):
    """The block in palm with its bottom edge stuck on the palm (a rolling edge), the finger
    pivot on a position-controlled slider, the finger torque-controlled; or the block welded."""
    from jampin import VertexFaceContact
    from jampin.scenes.block_in_palm import slider_finger_model

    model = slider_finger_model()
    finger = VertexFaceContact(
        "finger", "universe" if weld else "block", (1.0, 1.0, 0.0) if weld else (0.0, 1.0, 0.0),
        face_body="finger", face_normal=(0.0, -1.0, 0.0), face_point=(0.0, 0.0, 0.0), mode="sliding", mu=0.5,
    )
    contacts = [finger]
    roles = {"slider": "position", "finger_joint": "effort"}
    if not weld:
        contacts.insert(0, FaceContact(
            "palm", "block", [(0.0, 0.0, 0.0), (2.0, 0.0, 0.0)], "universe", (0.0, 1.0, 0.0), (0.0, 0.0, 0.0),
            mode="rolling", mu=mu_palm,
        ))
        roles["block_planar"] = "passive"
    else:  # the block is gone: its joint is held still by position control
        roles["block_planar"] = "position"
    analyzer = JamAnalyzer(model, contacts, roles=roles, plane="xy")
    q = np.array([0.2, np.arctan2(1.0, 1.0 - 0.2), 1.0, 0.0, 1.0, 0.0])
    v = {"slider": 1.0} | ({} if not weld else {"block_planar": np.zeros(3)})
    return analyzer, q, v


def test_planar_rolling_edge_is_a_weld():
    rolling, q, v = planar_rolling_edge(weld=False)
    welded, _, v_weld = planar_rolling_edge(weld=True)
    tau = {"finger_joint": -0.3}  # clockwise: the finger presses on the corner
    a = rolling.analyze(q, v, tau)
    b = welded.analyze(q, v_weld, tau, jammed=["slider"])
    assert rolling.intensity_labels[:3] == ("palm:n", "palm:t", "palm:m")
    assert a.verdict is b.verdict and a.verdict is not Verdict.NOT_STABLE and a.verify()
    assert a.position_efforts[0] == pytest.approx(b.position_efforts[0], rel=1e-9)
    np.testing.assert_allclose(np.asarray(a.jamming_matrix), np.asarray(b.jamming_matrix), rtol=1e-9, atol=1e-12)
    # Little palm friction: the finger's push exceeds mu N and the edge would slip.
    slippery, _, _ = planar_rolling_edge(weld=False, mu_palm=0.01)
    result = slippery.analyze(q, v, tau)
    assert result.verdict is Verdict.NOT_STABLE and result.failure.where == ("palm",)
    assert abs(result.intensities[1]) >= 0.01 * result.intensities[0]
