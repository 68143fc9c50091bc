"""Cost of checking the undeclared collision pairs (GeometryContacts(check_undeclared=...)).

Runs the panda_push analysis (129 undeclared pairs: the Panda's link meshes, the
finger boxes, the box and the table) with the check on and off, side by side,
and prints the median time per analysis and their ratio.

    python benchmarks/undeclared_check.py
"""

from __future__ import annotations

import time

import numpy as np

import jampin.geometry as geometry
from jampin.scenes.panda_push import panda_push


def median_microseconds(repeats: int = 300) -> float:
    scene = panda_push()
    point, analyzer = scene.plan(0.0), scene.analyzer
    for _ in range(20):
        analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
        times.append(time.perf_counter() - start)
    return float(np.median(times)) * 1e6


def main() -> None:
    on = median_microseconds()
    original = geometry.GeometryContacts.__init__

    def without_check(self, *args, **options):
        options.setdefault("check_undeclared", False)
        original(self, *args, **options)

    geometry.GeometryContacts.__init__ = without_check
    try:
        off = median_microseconds()
    finally:
        geometry.GeometryContacts.__init__ = original
    print(f"panda_push analyze: check on {on:.0f} us, off {off:.0f} us, ratio {on / off:.2f}")


if __name__ == "__main__":
    main()
