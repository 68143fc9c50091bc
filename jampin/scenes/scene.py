"""A bundled scene: an analyzer plus a one-parameter plan through it."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..analyzer import JamAnalyzer
from ..result import JamResult


@dataclass(frozen=True)
class PlanPoint:
    """The inputs of :meth:`JamAnalyzer.analyze` at one point of a plan."""

    q: np.ndarray
    v_plan: Mapping[str, float] | np.ndarray
    tau: Mapping[str, float] | np.ndarray | None = None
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

    def analyze(self, s: float) -> JamResult:
        """Analyse the plan at parameter value ``s``."""
        point = self.plan(s)
        return self.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)


def urdf_path(name: str) -> Path:
    """Path of a URDF bundled with jampin (the repository's ``urdf/`` folder)."""
    path = Path(str(resources.files("jampin.urdf").joinpath(name)))
    if not path.is_file():
        available = sorted(p.name for p in path.parent.glob("*.urdf"))
        raise FileNotFoundError(f"no bundled URDF {name!r}; bundled: {available}")
    return path
