"""``locate`` of :class:`jampin.geometry.geometry_contacts.GeometryContacts`, one configuration at a
time or over a stack of them.

:class:`GeometryLocate` is the bound contacts' ``locate(data)`` (the pairs' points and normals,
then the check of the undeclared pairs) and ``touching()``. Its :meth:`GeometryLocate.stacked`
gives :class:`StackedLocate`, which :class:`jampin.contacts.kinematics.KinematicsPlan` uses over a
stack of configurations: inside the Pinocchio loop it only places the objects and asks coal for
the pairs' distances (:meth:`StackedLocate.record`); the contacts and the broad phase of the
undeclared pairs then run for every configuration in one compiled call each
(:meth:`StackedLocate.finish`), with the same kernels and the same numbers as one configuration
at a time, so with the same answers. A configuration where something is wrong (a pair apart or
penetrating, a patch of another size, an undeclared pair penetrating) is left to ``locate``
itself, which raises the error naming it.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from jampin.exceptions import PenetrationError
from jampin.geometry.clearance import UndeclaredCheck
from jampin.geometry.kernels import clearance_kernel, stacked_kernel
from jampin.geometry.pair_points import PairLocator, StackedPairs

#: At most this many pairs of the last stacked check are tested again as each configuration is placed.
RECENT = 8


class GeometryLocate:
    """Points and normals (k, 3) of the pairs at a ``pin.Data`` with forward kinematics done, world [m].

    Args:
        located: the pairs' locator.
        check: the undeclared pairs' check, or None (``check_undeclared=False``).
    """

    def __init__(self, located: PairLocator, check: UndeclaredCheck | None) -> None:
        self.located, self.check = located, check

    def __call__(self, data: pin.Data) -> tuple[np.ndarray, np.ndarray]:
        found = self.located(data)
        if self.check is not None:
            self.check.check(data)
        return found

    def touching(self) -> tuple[str, ...]:
        """The undeclared pairs touching at the last configuration located (``"A/B"``)."""
        return () if self.check is None else self.check.touching

    def stacked(self, count: int) -> StackedLocate | None:
        """A recorder of ``count`` configurations, or None if a pair needs one configuration at a time."""
        pairs = self.located.stacked(count)
        if pairs is None:
            return None
        return StackedLocate(pairs, None if self.check is None or not len(self.check.pairs) else StackedCheck(self.check, count))


class StackedLocate:
    """:class:`GeometryLocate` over a stack of B configurations (module docstring)."""

    def __init__(self, pairs: StackedPairs, check: StackedCheck | None) -> None:
        self.pairs, self.check = pairs, check

    @property
    def recorded(self) -> np.ndarray:
        """Which configurations were recorded (B,) bool (a configuration refused before is not)."""
        return self.pairs.recorded

    def record(self, i: int, data: pin.Data) -> None:
        """Keep what configuration i needs (``data`` holds its forward kinematics)."""
        for record in self.records():
            record(i, data)

    def records(self) -> list:
        """The ``record(i, data)`` functions that :meth:`record` calls, in order (for a caller's loop)."""
        return [self.pairs.record] + ([] if self.check is None else [self.check.record])

    def finish(self) -> tuple[np.ndarray, np.ndarray, dict[int, tuple[str, ...]], np.ndarray]:
        """Points and normals (B, k, 3) [m], the touching undeclared pairs per configuration that has
        some, and the recorded configurations left to ``locate`` (B,) bool (their points are garbage)."""
        points, normals, redo = self.pairs.finish()
        touching: dict[int, tuple[str, ...]] = {}
        if self.check is not None:
            touching, penetrating = self.check.finish(self.pairs.recorded & ~redo)
            redo[penetrating] = True
        return points, normals, touching, redo


class StackedCheck:
    """:meth:`UndeclaredCheck.check` over a stack of configurations, with the same answers.

    :meth:`record` keeps the object placements of one configuration and has coal test, right
    there, the pairs the broad phase chose in the previous stacked check (``check.recent``; at the
    first one, those it chooses at the first configuration); :meth:`finish` runs the broad phase on
    every configuration in one compiled call
    (:func:`jampin.geometry.stacked_kernel.stacked_clearance_candidates`) and has coal test the
    candidates not tested yet, the configuration's placements written back into the geometry
    data. coal's queries start from its default guess (:mod:`jampin.geometry.coal_requests`), so a
    pair's answer depends on its two placements only: the same as at the configuration itself.
    """

    def __init__(self, check: UndeclaredCheck, count: int) -> None:
        self.check = check
        objects, pairs = len(check.pairs.geometry.geometryObjects), len(check.pairs)
        self.rotations = np.zeros((count, objects, 3, 3))
        self.translations = np.zeros((count, objects, 3))
        self.tested = np.zeros((count, pairs), dtype=bool)
        self.collided = np.zeros((count, pairs), dtype=bool)
        self.depths = np.zeros((count, pairs))  # [m], where collided
        self._seeded = len(check.recent) > 0

    def record(self, i: int, data: pin.Data) -> None:
        """Place the objects at ``data``'s joint placements, keep them and test the recent pairs (row i)."""
        check = self.check
        pin.updateGeometryPlacements(check.model, data, check.pairs.geometry, check.data)
        rotations, translations = check._placements.stacked()
        self.rotations[i], self.translations[i] = rotations, translations
        if not self._seeded:  # the first stacked check: the pairs of its first configuration
            check.recent = clearance_kernel().clearance_candidates(rotations, translations, *check._bounds)[:RECENT]
            self._seeded = True
        for k in check.recent.tolist():
            self._test(i, k)

    def _test(self, i: int, k: int) -> None:
        depth = self.check.depth(k)
        self.tested[i, k] = True
        if depth is not None:
            self.collided[i, k], self.depths[i, k] = True, depth

    def finish(self, rows: np.ndarray) -> tuple[dict[int, tuple[str, ...]], list[int]]:
        """The touching pairs of each row in ``rows`` (B,) bool that has some, and the rows where a pair
        penetrates (left to :meth:`UndeclaredCheck.check`, which raises the error naming it)."""
        check = self.check
        every = rows.all()
        index = np.arange(len(rows)) if every else np.flatnonzero(rows)
        part = slice(None) if every else index
        try:
            chosen = stacked_kernel().stacked_clearance_candidates(
                self.rotations[part], self.translations[part], *check._bounds
            )
        except Exception:  # odd placements: every pair of every row goes to coal
            chosen = np.ones((len(index), len(check.pairs)), dtype=bool)
        counts = chosen.sum(axis=0)
        used = np.flatnonzero(counts)
        if len(used) > RECENT:  # the most often chosen, ties to the first
            used = np.sort(np.argsort(-counts, kind="stable")[:RECENT])
        if len(index):
            check.recent = used
        tested, collided = self.tested[part], self.collided[part]
        missing = chosen & ~tested
        if missing.any():
            objects = check.pairs.objects
            for row in np.flatnonzero(missing.any(axis=1)).tolist():
                i, pairs = int(index[row]), np.flatnonzero(missing[row]).tolist()
                for o in np.unique(objects[pairs]).tolist():
                    check._placements.write(o, self.rotations[i, o], self.translations[i, o])
                for k in pairs:
                    self._test(i, k)
            collided = self.collided[part]
        touching: dict[int, tuple[str, ...]] = {}
        penetrating: list[int] = []
        hits = chosen & collided
        for row in np.flatnonzero(hits.any(axis=1)).tolist() if hits.any() else ():
            i = int(index[row])
            hit, depths = self.collided[i], self.depths[i]
            try:
                found = check.narrow(np.flatnonzero(chosen[row]).tolist(), lambda k: float(depths[k]) if hit[k] else None)
            except PenetrationError:
                penetrating.append(i)
                continue
            if found:
                touching[i] = found
        check.touching = touching.get(int(index[-1]), ()) if len(index) else ()
        return touching, penetrating
