"""The paper's peg-in-hole example (§4.2, Figures 3–4) as a bundled planar scene.

A peg of width d is inserted downward (−y) into a hole of width D whose walls
are the lines x = ±D/2 below the mouth y = 0. The manipulator
(``urdf/peg_in_hole.urdf``) has a prismatic x joint ``peg_x`` (effort-
controlled), a prismatic y joint ``peg_y`` (position-controlled, moving down)
and a revolute joint ``peg_rotation`` about z (effort-controlled) whose axis
passes through the compliance centre, the point on the peg axis
``compliance_height`` above the centre of the peg's bottom face; the peg is
fixed to that last link.

Two-point contact, both sliding:

* ``wall`` (contact 1): the peg's bottom-right corner on the right wall;
* ``corner`` (contact 2): the hole's top-left corner on the peg's left face.

The tilt φ [rad] is counter-clockwise (the top leans left) and fixes the
insertion depth l, the distance along the peg from its bottom face to contact 2,
by Whitney's relation ``l sin φ + d cos φ = D``. Insertion starts at
``φ = arccos(d/D)``, where the bottom-right corner is at the right wall's top
(depth 0 below the mouth), and proceeds towards φ = 0.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.contacts.contact import VertexFaceContact
from jampin.exceptions import InputError
from jampin.plan.plan_point import PlanPoint, PlanScene
from jampin.robots.bundled_urdf import urdf_path

INSERTION_SPEED = -1.0  # [m/s] of peg_y: downward
DEPTH = 0.2  # [m], thickness along z (for the peg's inertia only)
# At the very start tilt the peg turns about the hole's corner, so the corner contact does not
# slip; the default range stops this fraction short of it.
START_GAP = 1e-3


@dataclass(frozen=True)
class PegGeometry:
    """Dimensions of the peg-in-hole scene, all in [m].

    Attributes:
        d: peg width.
        D: hole width (D > d).
        compliance_height: height of the compliance centre above the centre of
            the peg's bottom face, along the peg axis.
        length: peg length (for drawings and the valid range of φ).
    """

    d: float
    D: float
    compliance_height: float
    length: float

    @property
    def start_tilt(self) -> float:
        """The largest tilt of the two-point contact, ``arccos(d/D)`` [rad]."""
        return math.acos(self.d / self.D)

    def depth(self, phi: float) -> float:
        """Insertion depth l [m] at tilt φ: ``l = (D − d cos φ) / sin φ``."""
        return (self.D - self.d * math.cos(phi)) / math.sin(phi)

    def tilt_at_depth(self, depth: float) -> float:
        """The tilt φ [rad] where the insertion depth is ``depth`` [m] (inverse of :meth:`depth`)."""
        # l sin φ + d cos φ = D  ⇔  R cos(φ − ψ) = D with R = hypot(l, d), ψ = atan2(l, d).
        radius, angle = math.hypot(depth, self.d), math.atan2(depth, self.d)
        return angle - math.acos(self.D / radius)

    def points(self, phi: float) -> dict[str, np.ndarray]:
        """World points [m], shape (2,) each, of the peg at tilt φ.

        Keys: ``wall`` (bottom-right corner, on the right wall), ``corner`` (the
        hole's top-left corner, on the peg's left face), ``bottom`` (centre of
        the bottom face), ``compliance`` (the compliance centre), ``axis``
        (unit vector up the peg), ``right`` (unit vector across the peg).
        """
        axis = np.array([-math.sin(phi), math.cos(phi)])
        right = np.array([math.cos(phi), math.sin(phi)])
        depth = self.depth(phi)
        wall = np.array([self.D / 2, self.d * math.sin(phi) - depth * math.cos(phi)])
        bottom = wall - self.d / 2 * right
        return dict(
            wall=wall,
            corner=np.array([-self.D / 2, 0.0]),
            bottom=bottom,
            compliance=bottom + self.compliance_height * axis,
            axis=axis,
            right=right,
        )


def peg_in_hole_model(geometry: PegGeometry, mass: float, gravity: float) -> pin.Model:
    """The peg-in-hole Pinocchio model from ``urdf/peg_in_hole.urdf``.

    The peg gets the inertia of a uniform ``d × length × DEPTH`` box of ``mass``
    [kg] centred on its axis at half its length; gravity is ``gravity`` [m/s²]
    along −y.
    """
    model = pin.buildModelFromUrdf(str(urdf_path("peg_in_hole.urdf")))
    peg = model.getJointId("peg_rotation")
    centre = np.array([0.0, geometry.length / 2 - geometry.compliance_height, 0.0])
    if mass > 0.0:
        model.inertias[peg] = pin.Inertia.FromBox(
            mass, geometry.d, geometry.length, DEPTH
        ).se3Action(pin.SE3(np.eye(3), centre))
    model.gravity = pin.Motion(np.array([0.0, -gravity, 0.0]), np.zeros(3))
    return model


def peg_in_hole_contacts(
    geometry: PegGeometry, mu_wall: float, mu_corner: float
) -> list[VertexFaceContact]:
    """The two sliding contacts, in the paper's order (wall, then corner).

    Both are given in the frame ``peg`` (at the compliance centre, y along the
    peg axis) and the world.
    """
    d, h = geometry.d, geometry.compliance_height
    wall = VertexFaceContact(
        "wall",
        "peg",
        (d / 2, -h, 0.0),
        face_body="universe",
        face_normal=(-1.0, 0.0, 0.0),
        face_point=(geometry.D / 2, 0.0, 0.0),
        mode="sliding",
        mu=mu_wall,
    )
    corner = VertexFaceContact(
        "corner",
        "universe",
        (-geometry.D / 2, 0.0, 0.0),
        face_body="peg",
        face_normal=(-1.0, 0.0, 0.0),
        face_point=(-d / 2, -h, 0.0),
        mode="sliding",
        mu=mu_corner,
    )
    return [wall, corner]


def peg_in_hole(
    d: float = 0.95,
    D: float = 1.0,
    compliance_height: float = 0.25,
    mu: float | Sequence[float] = 0.3,
    force_x: float = 0.0,
    moment: float = 1.0,
    mass: float = 0.0,
    gravity: float = 9.81,
    length: float = 2.0,
) -> PlanScene:
    """The two-point-contact peg-in-hole scene; ``scene.analyze(phi)`` analyses tilt φ [rad].

    Args:
        d: peg width [m].
        D: hole width [m], larger than ``d``.
        compliance_height: height [m] of the compliance centre (the axis of
            ``peg_rotation``) above the centre of the peg's bottom face.
        mu: friction coefficient, one for both contacts or ``(mu_wall, mu_corner)``.
        force_x: effort of the compliant x joint ``peg_x`` [N] (the lateral
            force the compliance applies to the peg at the compliance centre).
        moment: effort of the compliant joint ``peg_rotation`` [N·m]
            (counter-clockwise positive). The default 1 pushes the tilted peg
            against both contacts; with ``force_x = 0`` the two-point contact
            is first-order stable between the start of insertion and the tilt
            where ``Φ_I`` becomes singular (see ``docs/plan.md``).
        mass: peg mass [kg] (default massless, as in Whitney's analysis).
        gravity: gravitational acceleration along −y [m/s²].
        length: peg length [m]; the plan's range stops where the depth reaches it.

    Raises:
        InputError: non-positive dimensions, ``d >= D``, or a malformed ``mu``.
    """
    geometry = PegGeometry(float(d), float(D), float(compliance_height), float(length))
    _check_geometry(geometry)
    mu_wall, mu_corner = _friction_pair(mu)
    model = peg_in_hole_model(geometry, float(mass), float(gravity))
    analyzer = JamAnalyzer(
        model,
        peg_in_hole_contacts(geometry, mu_wall, mu_corner),
        roles={"peg_x": "effort", "peg_y": "position", "peg_rotation": "effort"},
        plane="xy",
    )
    efforts = {"peg_x": float(force_x), "peg_rotation": float(moment)}

    def plan(phi: float) -> PlanPoint:
        if not 0.0 < phi <= geometry.start_tilt + 1e-12:
            raise InputError(
                "phi",
                f"tilt {phi!r} rad is outside the two-point contact range "
                f"(0, arccos(d/D) = {geometry.start_tilt:.6g}]",
            )
        compliance = geometry.points(phi)["compliance"]
        return PlanPoint(
            np.array([compliance[0], compliance[1], phi]), {"peg_y": INSERTION_SPEED}, efforts
        )

    low = geometry.tilt_at_depth(length)
    return PlanScene(
        "peg_in_hole",
        analyzer,
        "tilt phi [rad]",
        plan,
        (max(low, 1e-3), (1.0 - START_GAP) * geometry.start_tilt),
        "paper §4.2: two-point contact of a peg entering a hole; jamming becomes impossible "
        "beyond a depth that grows with friction",
        lambda phi: peg_in_hole_outlines(geometry, phi),
    )


def peg_in_hole_outlines(geometry: PegGeometry, phi: float) -> list[tuple[str, np.ndarray]]:
    """Hole walls and peg at tilt φ as polygons in world x, y [m], and the compliance centre."""
    points = geometry.points(phi)
    bottom, axis, right = points["bottom"], points["axis"], points["right"]
    half, top = geometry.d / 2, geometry.length * axis
    peg = np.array(
        [
            bottom - half * right,
            bottom + half * right,
            bottom + half * right + top,
            bottom - half * right + top,
        ]
    )
    depth = 1.2 * max(geometry.depth(phi), geometry.D)
    width = 0.4 * geometry.D
    wall = lambda x0, x1: np.array([[x0, -depth], [x1, -depth], [x1, 0.0], [x0, 0.0]])  # noqa: E731
    return [
        ("left wall", wall(-geometry.D / 2 - width, -geometry.D / 2)),
        ("right wall", wall(geometry.D / 2, geometry.D / 2 + width)),
        ("peg", peg),
        ("compliance centre", points["compliance"][None]),
    ]


def _check_geometry(geometry: PegGeometry) -> None:
    for name in ("d", "D", "compliance_height", "length"):
        value = getattr(geometry, name)
        if (
            not math.isfinite(value)
            or value < 0.0
            or (value == 0.0 and name != "compliance_height")
        ):
            raise InputError(name, f"must be finite and positive, got {value!r}")
    if geometry.d >= geometry.D:
        raise InputError(
            "d", f"peg width {geometry.d} must be smaller than hole width D = {geometry.D}"
        )


def _friction_pair(mu: float | Sequence[float]) -> tuple[float, float]:
    values = np.atleast_1d(np.asarray(mu, dtype=float))
    if values.shape == (1,):
        return float(values[0]), float(values[0])
    if values.shape != (2,):
        raise InputError("mu", f"expected one coefficient or (mu_wall, mu_corner), got {mu!r}")
    return float(values[0]), float(values[1])
