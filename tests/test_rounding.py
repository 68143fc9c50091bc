"""A jamming matrix that is zero in exact arithmetic is not decided by its rounding noise.

The scene: a free box (half extents a, b, h = 0.2, 0.15, 0.1 m) tilted 0.4 rad about x and
yawed, standing on its bottom edge y = −b. Its corner (−a, −b, −h) rolls on the floor (μ = 1),
the corner (a, −b, −h) slides on it (μ = 0), and a fingertip on three prismatic joints (x, y
position-controlled, z effort-controlled) rolls under the bottom face (μ = 1). The plan moves
the tip by v = (0.1, 0.05) m/s.

In exact arithmetic X E_J M = 0: the sliding corner slips perpendicular to the edge, so the
sideways force s⊥ = n × s is along the edge and goes straight into the rolling pivot, loading
no joint; and with μ = 0 the inward column Dᵀ(n + μ s) equals the contact's own Φ column. The
computed matrix has entries ~1e-16, and their signs depend on the yaw. The rows are compared
with the size of the terms they are computed from *before* the solve Φ_I⁻¹ Φʸᶻ_I cancels them
(:func:`jampin.analysis.jamming_matrix.stacked_jamming`), so the verdict is ``undetermined`` at every
yaw, in any world frame and in any units: a row within rounding of zero could be, in truth, a
tiny row of either sign, and normalized, that is "possible with margin 1" as much as
"impossible". No witness or certificate is made of noise.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from jampin import Contact, JamAnalyzer, Verdict

A, B, H, TILT = 0.2, 0.15, 0.1, 0.4
HOLDING_EFFORT = 6.0  # [N] on tip_z, per kg of box and per unit of length: first-order stable


def tilted_box(
    yaw: float,
    rotation: np.ndarray = np.eye(3),
    translation: np.ndarray = np.zeros(3),
    length: float = 1.0,
    mass: float = 1.0,
    mu_edge: float = 0.0,
) -> tuple[JamAnalyzer, np.ndarray, dict[str, float], dict[str, float]]:
    """The scene in a world moved by (rotation, translation), lengths × ``length``, masses × ``mass``.

    Returns the analyzer, q, the plan velocities and the efforts (gravity scales with the
    length unit, so efforts scale with ``length · mass``).
    """
    world = pin.SE3(rotation, translation * length)
    model = pin.Model()
    model.gravity = pin.Motion(rotation @ np.array([0.0, 0.0, -9.81 * length]), np.zeros(3))
    box = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "box_joint")
    inertia = pin.Inertia.FromBox(mass, 2 * A * length, 2 * B * length, 2 * H * length)
    model.appendBodyToJoint(box, inertia, pin.SE3.Identity())
    model.addBodyFrame("box", box, pin.SE3.Identity(), model.addJointFrame(box))
    parent, placement = 0, world
    for axis in "XYZ":
        parent = model.addJoint(parent, getattr(pin, f"JointModelP{axis}")(), placement, f"tip_{axis.lower()}")
        model.appendBodyToJoint(parent, pin.Inertia.FromSphere(0.1 * mass, 0.01 * length), pin.SE3.Identity())
        placement = pin.SE3.Identity()
    model.addBodyFrame("tip", parent, pin.SE3.Identity(), model.addJointFrame(parent))
    pose = pin.utils.rotate("z", yaw) @ pin.utils.rotate("x", TILT)
    pivot, edge, tip = (np.array(p) * length for p in ((-A, -B, -H), (A, -B, -H), (0.05, 0.05, -H)))
    box_world = world * pin.SE3(pose, -pose @ pivot)  # the pivot corner at the world origin
    q = np.concatenate([
        box_world.translation, pin.Quaternion(box_world.rotation).coeffs(), pose @ (tip - pivot),
    ])
    up = rotation @ np.array([0.0, 0.0, 1.0])
    contacts = [
        Contact("pivot", "universe", "box", box_world.act(pivot), up, "rolling", 1.0),
        Contact("edge", "universe", "box", box_world.act(edge), up, "sliding", mu_edge),
        Contact("tip", "tip", "box", box_world.act(tip), box_world.rotation[:, 2], "rolling", 1.0),
    ]
    analyzer = JamAnalyzer(model, contacts, {"tip_x": "position", "tip_y": "position", "tip_z": "effort"})
    return analyzer, q, {"tip_x": 0.1 * length, "tip_y": 0.05 * length}, {"tip_z": HOLDING_EFFORT * length * mass}


YAWS = np.linspace(0.0, 2.0 * np.pi, 12, endpoint=False) + 0.05
TRANSFORMS = [
    dict(),
    dict(rotation=pin.utils.rotate("y", 0.7) @ pin.utils.rotate("x", -1.1), translation=np.array([1.0, -2.0, 0.5])),
    dict(length=1e-3, mass=1e3),
    dict(length=1e2, mass=1e-2, rotation=pin.utils.rotate("z", 2.0), translation=np.array([0.3, 0.0, 0.0])),
]


@pytest.mark.parametrize("transform", range(len(TRANSFORMS)))
def test_a_frictionless_sliding_corner_gives_an_exactly_zero_jamming_matrix(transform):
    """The sliding corner is frictionless, so it cannot stick: both its columns are exactly zero
    (its y column used to be free and its M entries zero only up to rounding, hence
    ``undetermined``), and jamming is impossible in every frame and unit system."""
    for yaw in YAWS:
        analyzer, q, v, tau = tilted_box(yaw, **TRANSFORMS[transform])
        result = analyzer.analyze(q, v, tau=tau)
        assert result.failure is None, (yaw, result.failure)
        values = result.jamming_matrix.values
        assert not values.any(), (yaw, values.tolist())
        assert result.verdict is Verdict.IMPOSSIBLE and result.verify(), yaw
        assert result.verify(exact=True)


def test_the_same_scene_with_friction_at_the_edge_is_decided_alike_everywhere():
    """μ = 0.3 at the sliding corner gives the inward force a moment about the pivot: a real
    jamming matrix, decided the same way at every yaw and in every frame and unit system."""
    verdicts = set()
    for transform in TRANSFORMS:
        for yaw in YAWS[::3]:
            analyzer, q, v, tau = tilted_box(yaw, mu_edge=0.3, **transform)
            result = analyzer.analyze(q, v, tau=tau)
            if result.failure is not None:
                continue
            assert result.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE), (yaw, transform, result.solver_status)
            assert result.verify()  # within its residual: the y-column is noise in a real row
            verdicts.add(result.verdict)
    assert verdicts == {Verdict.IMPOSSIBLE}, verdicts
