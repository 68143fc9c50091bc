"""Placements of a Pinocchio vector of SE3 (``GeometryData.oMg``) read without a call per element.

``geometry_data.oMg[k].rotation`` costs ~0.6 µs of Python binding per read. The
bindings hand out numpy arrays that share the C++ memory of the placement, so
views taken once follow every later ``pin.updateGeometryPlacements``; whether
they do is checked when the views are made (a second read of the same element
must give an array at the same address), and if not, every :meth:`PlacementViews.current`
reads the placements afresh. When the elements also lie evenly spaced in
memory (a ``std::vector``), :meth:`PlacementViews.stacked` is one strided view of all of them,
checked element by element against the views.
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
        self._stacked = self._strided() if self.live else None

    def _strided(self) -> tuple[np.ndarray, np.ndarray] | None:
        """Views (o, 3, 3) and (o, 3) over the vector's storage, if every element is where they say."""
        count = len(self._rotations)
        if count < 2:
            return None
        stride = _address(self._rotations[1]) - _address(self._rotations[0])
        rotations = np.lib.stride_tricks.as_strided(
            self._rotations[0], (count, 3, 3), (stride, *self._rotations[0].strides), writeable=False
        )
        translations = np.lib.stride_tricks.as_strided(
            self._translations[0], (count, 3), (stride, *self._translations[0].strides), writeable=False
        )
        for k in range(count):
            if (
                _address(rotations[k]) != _address(self._rotations[k])
                or rotations[k].strides != self._rotations[k].strides
                or _address(translations[k]) != _address(self._translations[k])
                or translations[k].strides != self._translations[k].strides
            ):
                return None
        return rotations, translations

    def current(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """The rotations and translations as they are now (views, or fresh reads)."""
        if self.live:
            return self._rotations, self._translations
        elements = [self.placements[k] for k in range(len(self.placements))]
        return [m.rotation for m in elements], [m.translation for m in elements]

    def write(self, k: int, rotation: np.ndarray, translation: np.ndarray) -> None:
        """Set element ``k`` to ``(rotation (3, 3), translation (3,))`` [m], copied exactly."""
        if self.live:
            self._rotations[k][...] = rotation
            self._translations[k][...] = translation
        else:
            self.placements[k] = pin.SE3(np.array(rotation), np.array(translation))

    def stacked(self) -> tuple[np.ndarray, np.ndarray]:
        """All rotations (o, 3, 3) and translations (o, 3) as they are now (read-only)."""
        if self._stacked is not None:
            return self._stacked
        rotations, translations = self.current()
        return np.array(rotations).reshape(-1, 3, 3), np.array(translations).reshape(-1, 3)
