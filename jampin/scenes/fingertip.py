"""A spherical fingertip touching a ball: a small explicit contact source.

The contact normal runs along the line of the two centres; the contact point
is on the ball's surface, ``p = c_ball + R·n`` with ``n = (c_tip − c_ball) /
‖c_tip − c_ball‖`` (equivalently ``c_tip − r·n``). Body A is the ball, body B
the fingertip, so ``n`` is the direction of the force on the fingertip
(docs/theory.md §2). ``locate`` refuses a configuration where the spheres do not
touch: the gap ``‖c_tip − c_ball‖ − (R + r)`` must be within ``touch_tolerance``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin.contacts.contact import (
    BoundContacts,
    Mode,
    check_bodies,
    check_mu,
    finite_vector,
    parse_mode,
    resolve_body,
)
from jampin.exceptions import ContactError


@dataclass(frozen=True)
class FingertipOnBall:
    """A sphere of radius ``tip_radius`` on one body touching a ball on another.

    Attributes:
        name: contact name.
        tip_body: frame or joint name of the fingertip's body (B).
        tip_radius: fingertip sphere radius [m].
        ball_body: frame or joint name of the ball's body (A).
        ball_radius: ball radius [m].
        mode: ``"rolling"`` or ``"sliding"``.
        mu: Coulomb friction coefficient, ≥ 0.
        tip_centre: fingertip centre in the tip frame [m], shape (3,).
        ball_centre: ball centre in the ball frame [m], shape (3,).
        touch_tolerance: allowed gap or overlap of the spheres [m].
    """

    name: str
    tip_body: str
    tip_radius: float
    ball_body: str
    ball_radius: float
    mode: Mode | str
    mu: float
    tip_centre: Sequence[float] = (0.0, 0.0, 0.0)
    ball_centre: Sequence[float] = (0.0, 0.0, 0.0)
    touch_tolerance: float = 1e-7

    def bind(self, model: pin.Model) -> BoundContacts:
        """Validate names, radii and mode against ``model``."""
        where = f"contact {self.name!r}"
        ball = resolve_body(model, self.ball_body, where)
        tip = resolve_body(model, self.tip_body, where)
        check_bodies(self.name, ball, tip)
        for what, radius in (("tip_radius", self.tip_radius), ("ball_radius", self.ball_radius)):
            if not (np.isfinite(radius) and radius > 0.0):
                raise ContactError(self.name, f"{what} = {radius!r} must be a positive length [m]")
        tip_in_joint = tip.joint_from_frame.act(finite_vector(self.tip_centre, 3, f"{where} tip_centre"))
        ball_in_joint = ball.joint_from_frame.act(finite_vector(self.ball_centre, 3, f"{where} ball_centre"))
        name, big, small = self.name, float(self.ball_radius), float(self.tip_radius)
        tolerance = float(self.touch_tolerance)

        def locate(data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
            ball_centre = data.oMi[ball.joint].act(ball_in_joint)
            offset = data.oMi[tip.joint].act(tip_in_joint) - ball_centre
            distance = float(np.linalg.norm(offset))
            gap = distance - big - small
            if abs(gap) > tolerance or distance == 0.0:
                raise ContactError(
                    name,
                    f"the fingertip is {gap:.6g} m from the ball's surface (tolerance "
                    f"{tolerance:g} m): they do not touch at this q",
                )
            normal = offset / distance
            return (ball_centre + big * normal).reshape(1, 3), normal.reshape(1, 3)

        return BoundContacts(
            (self.name,),
            (ball.joint,),
            (tip.joint,),
            (parse_mode(self.mode, self.name),),
            np.array([check_mu(self.mu, self.name)]),
            locate,
        )
