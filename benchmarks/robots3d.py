"""Timings of the 3D scenes, role search and diagnosis. Prints median times.

Run: python benchmarks/robots3d.py   (no assertions; the numbers go in the report)
Target: NOTES-stack.md's floor for one Panda analysis with two contacts and one LP,
~115 µs; ratios are measured / target.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from jampin import diagnose, search_roles
from jampin.advice.compliance import bound_holding_efforts
from jampin.scenes import allegro_ball, panda_peg_in_hole, stacked_boxes
from jampin.scenes.panda_peg_in_hole import ARM, FINGERS, HOLDING, panda_peg_model, peg_contacts

TARGET = 115e-6  # [s]


def median_time(function, repeats: int = 30) -> float:
    function()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    rows = []
    for scene, s in ((stacked_boxes(), 0.05), (allegro_ball(), 0.3), (panda_peg_in_hole(), 0.25)):
        point = scene.plan(s)
        analyze = lambda: scene.analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)  # noqa: E731
        rows.append((f"{scene.name}: analyze", median_time(analyze)))
        rows.append((f"{scene.name}: plan + analyze", median_time(lambda: scene.analyze(s), 10)))
    boxes = stacked_boxes().analyze(0.05)
    rows.append(("stacked_boxes: diagnose (12 sliding)", median_time(lambda: diagnose(boxes), 5)))
    scene = panda_peg_in_hole()
    point, velocity = scene.plan(0.25), scene.analyze(0.25).velocity
    model = scene.analyzer.model
    tau = bound_holding_efforts(model, scene.analyzer.bound_contacts, point.q, velocity, HOLDING)
    contacts = peg_contacts(panda_peg_model()[1], 0.3, 0.3)
    rows.append((
        "panda_peg_in_hole: search_roles (21)",
        median_time(lambda: search_roles(model, [contacts], point.q, velocity, list(ARM),
                                         {f: "position" for f in FINGERS}, tau), 3),
    ))
    width = max(len(name) for name, _ in rows)
    for name, seconds in rows:
        print(f"{name:<{width}}  {seconds * 1e3:9.3f} ms   ratio to 115 us: {seconds / TARGET:8.1f}")


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
