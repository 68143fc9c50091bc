"""The collision geometry of the bundled 3D scenes, for their pictures (:mod:`jampin.plots3d`)."""

from __future__ import annotations

import coal
import pinocchio as pin

from ..plan_point import PlanScene


def bundled_geometry(scene: PlanScene) -> pin.GeometryModel | None:
    """Collision geometry of a bundled 3D scene, for ``scene.analyzer.model``; None if not bundled.

    * ``panda_push``: the Panda (its fingers are boxes; its links are meshes,
      not drawn), the box, the table half-space (default ``Grasp``);
    * ``panda_peg_in_hole`` (and ``_planar``): the peg prism and the hole's ring of boxes;
    * ``allegro_ball``: the hand's collision boxes and fingertip spheres from the
      URDF and the ball as a sphere on ``ball_joint``;
    * ``stacked_boxes``: the boxes, floor, fence and pusher rods of its URDF.
    """
    model = scene.analyzer.model
    if scene.name == "panda_push":
        from .panda_push import panda_push_world

        return panda_push_world().geometry
    if scene.name.startswith("panda_peg_in_hole"):
        from .panda_peg_in_hole import peg_geometry

        return peg_geometry(model)
    if scene.name == "allegro_ball":
        return allegro_geometry(model)
    if scene.name == "stacked_boxes":
        from ..bundled_urdf import urdf_path
        from ..robots import name_collisions

        urdf = urdf_path("stacked_boxes.urdf")
        geometry = pin.buildGeomFromUrdf(model, str(urdf), pin.GeometryType.COLLISION)
        name_collisions(geometry, urdf)  # floor, fence, lower_box, upper_box, pusher_*_rod
        return geometry
    return None


def allegro_geometry(model: pin.Model) -> pin.GeometryModel:
    """The Allegro hand's URDF collision geometry plus the ball (sphere on ``ball_joint``)."""
    from ..robots import example_robot_data_share
    from .allegro_ball import HAND_URDF, allegro_ball_model
    from .robot_data import example_robot_urdf

    urdf = str(example_robot_urdf(HAND_URDF))
    geometry = pin.buildGeomFromUrdf(
        model, urdf, pin.GeometryType.COLLISION, None, [str(example_robot_data_share())]
    )
    radius = allegro_ball_model()[1]
    ball = pin.GeometryObject(
        "ball", model.getJointId("ball_joint"), pin.SE3.Identity(), coal.Sphere(radius)
    )
    geometry.addGeometryObject(ball)
    return geometry
