"""A bundled scene: an analyzer plus a one-parameter plan through it."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..analyzer import JamAnalyzer
from ..batch import BatchResult
from ..result import JamResult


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
            :mod:`jampin.plots`).
        plan_batch: optional vectorized plan, ``plan_batch(s_values)`` gives a
            :class:`PlanBatch` equal to stacking ``plan(s)`` (tested); without it
            :meth:`analyze_batch` calls ``plan`` per value.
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


def urdf_folder() -> Path:
    """The folder of the bundled URDFs.

    Installed, it is the package data ``jampin.urdf``; run from a source checkout
    without installing (``python -m jampin`` in the repository), ``jampin.urdf``
    does not exist and the repository's top-level ``urdf/`` folder is the same files.
    """
    try:
        return Path(str(resources.files("jampin.urdf")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[2] / "urdf"


def urdf_path(name: str) -> Path:
    """Path of a URDF bundled with jampin (the repository's ``urdf/`` folder)."""
    path = urdf_folder() / name
    if not path.is_file():
        available = sorted(p.name for p in path.parent.glob("*.urdf"))
        raise FileNotFoundError(f"no bundled URDF {name!r}; bundled: {available}")
    return path
