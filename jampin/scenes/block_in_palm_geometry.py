"""The paper's block-in-palm (§4.1) with its contacts found by coal on the URDF's collision boxes.

Same model, roles and plan as :func:`jampin.scenes.block_in_palm`, but instead
of three explicit vertex–face contacts, two geometry pairs from
``urdf/block_in_palm.urdf``: the block's bottom face on the palm (coal's patch is
the 4 corners of the face; in the xy analysis the two depth corners at each end
merge, giving the paper's left and right palm contacts) and the block's top-left
edge on the finger's face (2 corners, merged into the paper's finger contact).
It must give the explicit scene's numbers; the tests hold it to that to 1e-9.
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.geometry.geometry_contacts import ContactPair, GeometryContacts
from jampin.plan.plan_point import PlanScene
from jampin.robots.bundled_urdf import urdf_path
from jampin.robots.models import load_urdf
from jampin.scenes.block_in_palm import DEPTH, block_in_palm, block_in_palm_model


def block_in_palm_collisions(alpha: float, beta: float) -> pin.GeometryModel:
    """The URDF's collision geometry with the block resized to ``beta × alpha × DEPTH`` [m]."""
    geometry = load_urdf(urdf_path("block_in_palm.urdf")).geometry
    block = geometry.geometryObjects[geometry.getGeometryId("block_box")]
    block.geometry = coal.Box(beta, alpha, DEPTH)
    block.placement = pin.SE3(np.eye(3), np.array([beta / 2, alpha / 2, 0.0]))
    return geometry


def block_in_palm_geometry(
    mu: float = 0.5,
    alpha: float = 1.0,
    beta: float = 2.0,
    mass: float = 1.0,
    gravity: float = 1.0,
    touch_tolerance: float = 1e-9,
) -> PlanScene:
    """The block-in-palm scene with geometry contacts; ``scene.analyze(x)`` at block position x [m].

    Args:
        mu: friction coefficient at all contacts.
        alpha: block height [m].
        beta: block width [m].
        mass: block mass [kg].
        gravity: gravitational acceleration along −y [m/s²].
        touch_tolerance: bodies closer than this [m] touch.
    """
    model = block_in_palm_model(alpha, beta, mass, gravity)
    contacts = GeometryContacts(
        block_in_palm_collisions(alpha, beta),
        [
            ContactPair("palm", "palm", "block_box", mu, "sliding", 2, ("left_palm", "right_palm")),
            ContactPair("finger", "finger_stick", "block_box", mu, "sliding", 1, ("finger",)),
        ],
        touch_tolerance=touch_tolerance,
        plane="xy",
    )
    analyzer = JamAnalyzer(model, [contacts], roles={"finger_joint": "position"}, plane="xy")
    explicit = block_in_palm(mu, alpha, beta, mass, gravity)
    return PlanScene(
        "block_in_palm_geometry",
        analyzer,
        explicit.parameter,
        explicit.plan,
        explicit.default_range,
        "paper §4.1 with contacts found by coal on the URDF's collision boxes",
    )
