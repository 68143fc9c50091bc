"""A workpiece body made of one coal primitive (box, cylinder, sphere) of uniform density."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import coal
import pinocchio as pin

from jampin.exceptions import InputError


@dataclass(frozen=True)
class Primitive:
    """A coal primitive workpiece body with uniform density.

    Attributes:
        shape: ``"box"`` (size = (lx, ly, lz)), ``"cylinder"`` (size = (radius,
            length), axis z) or ``"sphere"`` (size = (radius,)), in [m].
        size: dimensions [m] as above.
        mass: mass [kg].
    """

    shape: str
    size: Sequence[float]
    mass: float

    def collision_geometry(self) -> coal.CollisionGeometry:
        """The coal shape, centred on the body frame."""
        size = self._size()
        if self.shape == "box":
            return coal.Box(*size)
        if self.shape == "cylinder":
            return coal.Cylinder(size[0], size[1])
        return coal.Sphere(size[0])

    def inertia(self) -> pin.Inertia:
        """Spatial inertia of the uniform solid about the body frame."""
        size = self._size()
        if not self.mass > 0.0:
            raise InputError("Primitive.mass", f"must be > 0 [kg], got {self.mass!r}")
        if self.shape == "box":
            return pin.Inertia.FromBox(self.mass, *size)
        if self.shape == "cylinder":
            return pin.Inertia.FromCylinder(self.mass, size[0], size[1])
        return pin.Inertia.FromSphere(self.mass, size[0])

    def _size(self) -> tuple[float, ...]:
        counts = {"box": 3, "cylinder": 2, "sphere": 1}
        if self.shape not in counts:
            raise InputError("Primitive.shape", f"{self.shape!r} is not one of {sorted(counts)}")
        size = tuple(float(s) for s in self.size)
        if len(size) != counts[self.shape] or not all(s > 0.0 for s in size):
            raise InputError(
                "Primitive.size",
                f"a {self.shape} needs {counts[self.shape]} positive dimensions [m], got {self.size!r}",
            )
        return size
