"""The configurations an analysis still carries, with their arrays, dropped together.

The stages of :func:`jampin.analysis.stacked_analysis.analyze_stack` (kinematics,
condition 1, slip, condition 2, condition 3) read the per-configuration arrays
they need from one :class:`ConfigurationStack` and add the ones they compute.
A configuration that fails a stage leaves every array at once, by
:meth:`ConfigurationStack.keep`.
"""

from __future__ import annotations

import numpy as np


class ConfigurationStack:
    """Per-configuration arrays of the surviving configurations of a stack of B.

    Every array held has the survivors along its first axis, in their original
    order. The arrays a stage reads or adds (shapes with B' survivors):

    Attributes:
        index: positions of the survivors in the original stack, shape (B',).
        rows: where the survivors' entries go in arrays over the original stack:
            ``slice(None)`` until :meth:`keep` is first called, then ``index``.
        points, normals: contact points [m] and unit normals, world, (B', k, 3).
        jacobians: relative-velocity Jacobians D, (B', k, 3, nv).
        gravity: generalized gravity g(q), (B', nv).
        v_two: planned group-II velocities, (B', n_II). tau_one: group-I efforts, (B', n_I).
        jammed: E_J, the jammed group-II coordinates, (B', n_II) bool.
        directions: unit row directions of A, (B', m, 3). constraints: A, (B', m, nv).
        column_norms: ‖D_k[:, j]‖, (B', k, nv). reach: max_k ‖D_k[:, j]‖ over group I, (B', n_I).
        velocity: generalized velocity v, (B', nv). slip: sliding directions s, (B', k, 3).
        wrenches: ``[Φ | Φʸᶻ]`` (z columns in difference form), (B', nv, m + n_c).
        intensities: c, (B', m). values: ``X E_J M`` over all group-II rows, (B', n_II, n_c).
    """

    index: np.ndarray
    rows: slice | np.ndarray
    points: np.ndarray
    normals: np.ndarray
    jacobians: np.ndarray
    gravity: np.ndarray
    v_two: np.ndarray
    tau_one: np.ndarray
    jammed: np.ndarray
    directions: np.ndarray
    constraints: np.ndarray
    column_norms: np.ndarray
    reach: np.ndarray
    velocity: np.ndarray
    slip: np.ndarray
    wrenches: np.ndarray
    intensities: np.ndarray
    values: np.ndarray

    __slots__ = ("index", "rows", "__dict__")  # the arrays carried are exactly the instance __dict__

    def __init__(self, count: int, **arrays: np.ndarray) -> None:
        self.index = np.arange(count)
        self.rows = slice(None)
        self.__dict__.update(arrays)

    def __len__(self) -> int:
        return len(self.index)

    def add(self, **arrays: np.ndarray) -> None:
        """Carry these arrays (first axis: the survivors) from now on (as does assigning one)."""
        self.__dict__.update(arrays)

    def keep(self, mask: np.ndarray, carry: tuple[str, ...] | None = None) -> None:
        """Keep the survivors where ``mask`` (B',) bool is True, in every array carried.

        ``carry``: the only arrays later stages read; the others are no longer carried.
        """
        self.index = self.index[mask]
        self.rows = self.index
        arrays = self.__dict__
        self.__dict__ = {name: arrays[name][mask] for name in (arrays if carry is None else carry)}

    def drop(self, positions, carry: tuple[str, ...] | None = None) -> None:
        """Drop the survivors at these positions (indices into the current survivors); ``carry`` as for :meth:`keep`."""
        mask = np.ones(len(self.index), dtype=bool)
        mask[list(positions)] = False
        self.keep(mask, carry)
