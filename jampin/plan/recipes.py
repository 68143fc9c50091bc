"""Picklable recipes that rebuild a scene inside each worker process.

A :class:`jampin.JamAnalyzer` holds bound contacts (closures) and coal
geometry, so it does not pickle; a recipe holds only how to build the scene —
a module-level builder and its arguments — and builds it once per process (per
thread), on first use. A scene file's recipe is :class:`jampin.files.scene_file_sweep.SceneFileSweep`.
"""

from __future__ import annotations

import pickle
import threading
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from jampin.analysis.batch import BatchResult
from jampin.analysis.result import JamResult

CACHED = 8  # scenes kept per thread
_LOCAL = threading.local()  # an analyzer owns its pin.Data: one scene per thread, never shared


def built(key: object, build: Callable[[], Any]) -> Any:
    """``build()``, made once per thread of each process for each ``key`` (a picklable value)."""
    cache: dict[bytes, Any] = _LOCAL.__dict__.setdefault("scenes", {})
    name = pickle.dumps(key)
    if name not in cache:
        if len(cache) >= CACHED:
            cache.pop(next(iter(cache)))
        cache[name] = build()
    return cache[name]


@dataclass(frozen=True)
class SceneRecipe:
    """A scene (e.g. :class:`jampin.plan.plan_point.PlanScene`) as ``build(**arguments)``.

    It analyses like the scene it builds (``analyze``, ``analyze_batch``), so
    :func:`jampin.sweep` takes it in place of the scene, and sends it to workers.

    Attributes:
        build: a module-level function returning the scene, e.g.
            ``jampin.scenes.peg_in_hole``.
        arguments: its keyword arguments (picklable values).
    """

    build: Callable[..., Any]
    arguments: Mapping[str, Any] = field(default_factory=dict)

    def scene(self) -> Any:
        """The scene, built on first use in this process."""
        key = (self.build, sorted(self.arguments.items()))
        return built(key, lambda: self.build(**self.arguments))

    def analyze(self, s: float) -> JamResult:
        return self.scene().analyze(s)

    def analyze_batch(self, s_values: Sequence[float] | np.ndarray) -> BatchResult:
        return self.scene().analyze_batch(s_values)
