"""Placements of a Pinocchio vector of SE3 (``GeometryData.oMg``) read without a call per element.

``geometry_data.oMg[k].rotation`` costs ~0.6 µs of Python binding per read. The
bindings hand out numpy arrays that share the C++ memory of the placement, so
views taken once follow every later ``pin.updateGeometryPlacements``; whether
they do is checked when the views are made (a second read of the same element
must give an array at the same address), and if not, every :meth:`current`
reads the placements afresh.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin


def _address(array: np.ndarray) -> int:
    return array.__array_interface__["data"][0]


class PlacementViews:
    """Rotations (3, 3) and translations (3,) [m] of every element of ``placements``.

    The vector must keep its size while the views are used (a ``GeometryData``'s
    ``oMg`` does); this object keeps it alive.
    """

    def __init__(self, placements: pin.StdVec_SE3) -> None:
        self.placements = placements
        self._elements = [placements[k] for k in range(len(placements))]
        self._rotations = [element.rotation for element in self._elements]
        self._translations = [element.translation for element in self._elements]
        self.live = all(
            _address(rotation) == _address(placements[k].rotation)
            and _address(translation) == _address(placements[k].translation)
            for k, (rotation, translation) in enumerate(zip(self._rotations, self._translations))
        )

    def current(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """The rotations and translations as they are now (views, or fresh reads)."""
        if self.live:
            return self._rotations, self._translations
        elements = [self.placements[k] for k in range(len(self.placements))]
        return [m.rotation for m in elements], [m.translation for m in elements]
