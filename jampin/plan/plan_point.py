"""A plan parametrized by one number s: its inputs at one point, along many, and the scene.

* :class:`PlanPoint`: the inputs of :meth:`JamAnalyzer.analyze` at one s;
* :class:`PlanBatch`: the inputs of :meth:`JamAnalyzer.analyze_batch` at B values of s;
* :class:`PlanScene`: an analyzer and ``plan(s)``; the bundled scenes
  (:mod:`jampin.scenes`) are builders returning one.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from jampin.analysis.analyzer import JamAnalyzer
from jampin.analysis.batch import BatchResult
from jampin.analysis.result import JamResult


@dataclass(frozen=True)
class PlanPoint:
    """The inputs of :meth:`JamAnalyzer.analyze` at one point of a plan."""

    q: np.ndarray
    v_plan: Mapping[str, float] | np.ndarray
    tau: Mapping[str, float] | np.ndarray | None = None
    jammed: Sequence[str] | None = None


@dataclass(frozen=True)
class PlanBatch:
    """The inputs of :meth:`JamAnalyzer.analyze_batch` along B points of a plan.

    Attributes:
        q: configurations, shape (B, nq).
        v_plan: planned group-II velocities, shape (B, n_II) (or by joint name).
        tau: group-I efforts, shape (B, n_I) (or by joint name), or None for 0.
        jammed: jammed position-controlled joints (the same at every point), or None.
    """

    q: np.ndarray
    v_plan: Mapping[str, np.ndarray] | np.ndarray
    tau: Mapping[str, np.ndarray] | np.ndarray | None = None
    jammed: Sequence[str] | None = None


@dataclass(frozen=True)
class PlanScene:
    """A model, its contacts and roles, and a plan parametrized by one number s.

    Attributes:
        name: scene name.
        analyzer: the analyzer of the scene.
        parameter: name and unit of s, e.g. ``"x [m]"``.
        plan: ``plan(s)`` gives the configuration, planned velocities and efforts.
        default_range: the range of s the scene is meant for, ``(lo, hi)``.
        description: one sentence.
        outlines: optional ``outlines(s)`` giving the bodies for a planar
            drawing: a list of ``(label, polygon)`` with polygons of shape (n, 2)
            in world x, y [m]; a one-point polygon marks a point (used by
            :mod:`jampin.plots.plan_plots`).
        plan_batch: optional vectorized plan, ``plan_batch(s_values)`` gives a
            :class:`PlanBatch` equal to stacking ``plan(s)`` (tested); without it
            :meth:`analyze_batch` calls ``plan`` per value.
        geometry: optional ``geometry(scene)`` giving the collision geometry of
            ``scene.analyzer.model`` for a 3D drawing, or None (used by
            :func:`jampin.plots.scene_plots.draw_scene_3d` when it is given none); a
            module-level function, so that the scene stays picklable.
    """

    name: str
    analyzer: JamAnalyzer
    parameter: str
    plan: Callable[[float], PlanPoint] = field(repr=False)
    default_range: tuple[float, float]
    description: str = ""
    outlines: Callable[[float], Sequence[tuple[str, np.ndarray]]] | None = field(
        default=None, repr=False
    )
    plan_batch: Callable[[np.ndarray], PlanBatch] | None = field(default=None, repr=False)
    geometry: Callable[[PlanScene], pin.GeometryModel | None] | None = field(
        default=None, repr=False
    )

    def analyze(self, s: float) -> JamResult:
        """Analyse the plan at parameter value ``s``."""
        point = self.plan(s)
        return self.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)

    def analyze_batch(self, s_values: Sequence[float] | np.ndarray) -> BatchResult:
        """Analyse the plan at every value of ``s_values`` in one batch.

        ``analyze_batch(s).result(i)`` equals ``analyze(s[i])``.
        """
        s = np.asarray(s_values, dtype=float).ravel()
        if self.plan_batch is not None:
            batch = self.plan_batch(s)
            return self.analyzer.analyze_batch(batch.q, batch.v_plan, batch.tau, batch.jammed)
        return self.analyzer.analyze_points([self.plan(float(value)) for value in s])
