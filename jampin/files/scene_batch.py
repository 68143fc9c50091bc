"""A scene file's sweep in batches: plan points stacked, analysed by ``analyze_batch``.

The per-value sweep function of :meth:`jampin.files.scene_file.SceneFile.sweep_function`
builds the plan point of each value and calls :meth:`jampin.JamAnalyzer.analyze`;
:class:`SceneFileBatch` builds the same plan points (same reader, same checks,
the file's expressions evaluated once over the chunk's array of values) and
analyses a chunk of them at once, which gives the same results
(``analyze_batch(...).result(i) == analyze(...)``, tested on every bundled
scene). When a chunk cannot be stacked (the analyzer depends on the swept
parameter, the points differ in which joints they name, or some point has an
input error), :meth:`SceneFileBatch.analyze` returns None and the caller
analyses that chunk value by value, so errors read exactly as before.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from jampin.analysis.batch import BatchResult
from jampin.exceptions import JampinError
from jampin.files.scene_file import CONFIGURATION, SceneFile
from jampin.plan.plan_point import PlanBatch, PlanPoint


class SceneFileBatch:
    """``analyze_batch(s_values)`` of a scene file with one parameter swept, built once.

    Attributes:
        file: the scene file.
        parameter: the swept parameter (or ``"configuration"``: indices into the list).
        fixed: values of every parameter (the swept one's replaced per value).
        batched: False when the analyzer depends on ``parameter`` (then every
            chunk is analysed value by value).
    """

    def __init__(self, file: SceneFile, parameter: str, fixed: Mapping[str, float]) -> None:
        self.file, self.parameter = file, parameter
        self.fixed = file.values(fixed)
        self.built = file.build(self.fixed)
        self.batched = parameter == CONFIGURATION or parameter not in file.model_parameters

    def points(self, s_values: np.ndarray) -> list[PlanPoint]:
        """The plan point at each value (as the per-value sweep function makes it)."""
        file, built, fixed = self.file, self.built, self.fixed
        if self.parameter == CONFIGURATION:
            return [file.plan(built, fixed, round(s)) for s in s_values.tolist()]
        return [file.plan(built, {**fixed, self.parameter: s}) for s in s_values.tolist()]

    def plan_batch(self, s_values: np.ndarray) -> PlanBatch | None:
        """The plan points at all values at once, equal to :meth:`points` stacked.

        For a parameter, the scene file's expressions are evaluated once over
        the array of values (:mod:`jampin.files.scene_expression`); for a list of
        configurations, the points are made one by one and stacked. None if
        they cannot be stacked.

        Raises:
            JampinError: the plan is wrong at some value (which one and why is
                what :meth:`points` or the per-value sweep function says).
        """
        if self.parameter == CONFIGURATION:
            return stack_points(self.points(s_values))
        point = self.file.plan(self.built, {**self.fixed, self.parameter: s_values})
        return PlanBatch(point.q, point.v_plan, point.tau, point.jammed)

    def analyze(self, s_values: np.ndarray) -> BatchResult | None:
        """The chunk analysed at once, or None if it must go value by value."""
        if not self.batched or len(s_values) == 0:
            return None
        try:
            stacked = self.plan_batch(np.asarray(s_values, dtype=float))
            if stacked is None:
                return None
            return self.built.analyzer.analyze_batch(
                stacked.q, stacked.v_plan, stacked.tau, stacked.jammed
            )
        except JampinError:  # reproduced, with its per-value message, by the caller
            return None


def stack_points(points: Sequence[PlanPoint]) -> PlanBatch | None:
    """The points as one :class:`PlanBatch`, or None if they name different joints or jam differently."""
    first = points[0]
    if not all(
        p.jammed == first.jammed and _names(p.v_plan) == _names(first.v_plan)
        and _names(p.tau) == _names(first.tau)
        for p in points
    ):
        return None
    return PlanBatch(
        np.array([p.q for p in points], dtype=float),
        _stacked([p.v_plan for p in points]),
        None if first.tau is None else _stacked([p.tau for p in points]),
        first.jammed,
    )


def _names(values: Mapping[str, object] | np.ndarray | None) -> tuple[str, ...] | str | None:
    """The joint names of per-joint values (an array: its kind, so arrays stack only with arrays)."""
    if values is None:
        return None
    if isinstance(values, Mapping):
        return tuple(values)
    return "array"


def _stacked(values: list) -> Mapping[str, np.ndarray] | np.ndarray:
    """Per-point values (by joint name or arrays) stacked along a first axis of length B."""
    if isinstance(values[0], Mapping):
        return {name: np.array([v[name] for v in values], dtype=float) for name in values[0]}
    return np.array(values, dtype=float)
