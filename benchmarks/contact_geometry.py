"""Per-configuration cost of the contact geometry of every geometry scene.

For each scene, at 16 plan points spread over its range: best-of-repeats CPU
time per configuration [µs] of what ``KinematicsPlan.evaluate`` runs for the
geometry contact sources after Pinocchio's kinematics, i.e. ``locate(data)``
(object placements, coal's signed distances, the exact polytope contacts and
patches, planar merging, ordering, the undeclared-pair check) and
``touching()``; and of ``analyze_points`` over the same points, for scale.

Compare two checkouts in one sitting (the machine is shared: CPU time, best of
repeats)::

    python benchmarks/contact_geometry.py                      # this checkout
    PYTHONPATH=/path/to/other python benchmarks/contact_geometry.py

The first run after a change compiles the numba kernels (reported separately
as "first call"); later runs load them from the on-disk cache.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pinocchio as pin

import jampin
from jampin.scenes import block_in_palm_geometry, panda_face_push, panda_peg_in_hole, panda_push

SCENES = {
    "panda_push": panda_push,
    "panda_face_push": panda_face_push,
    "panda_peg_in_hole": panda_peg_in_hole,
    "block_in_palm_geometry": block_in_palm_geometry,
}


def best_cpu(call, number: int, repeat: int) -> float:
    """Best-of-``repeat`` CPU time of ``call`` [µs] per call, over ``number`` calls."""
    best = np.inf
    for _ in range(repeat):
        start = time.process_time()
        for _ in range(number):
            call()
        best = min(best, time.process_time() - start)
    return best / number * 1e6


def measure(name: str, number: int, repeat: int) -> dict[str, float]:
    scene = SCENES[name]()
    analyzer = scene.analyzer
    lo, hi = scene.default_range
    points = [scene.plan(float(s)) for s in np.linspace(lo, hi, 16)]
    model, data = analyzer.model, analyzer.model.createData()
    configurations = [p.q for p in points]
    for q in configurations:  # every plan point is analysable: its geometry raises nothing
        pin.forwardKinematics(model, data, q)
        for contacts in analyzer.bound_contacts:
            contacts.locate(data)

    def geometry() -> None:
        for q in configurations:
            pin.forwardKinematics(model, data, q)
            for contacts in analyzer.bound_contacts:
                contacts.locate(data)
                contacts.touching()

    def kinematics() -> None:
        for q in configurations:
            pin.forwardKinematics(model, data, q)

    geometry_us = (best_cpu(geometry, number, repeat) - best_cpu(kinematics, number, repeat)) / len(points)
    batch_us = best_cpu(lambda: analyzer.analyze_points(points), max(1, number // 4), repeat) / len(points)
    return {"geometry_us": geometry_us, "analyze_points_us": batch_us}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--number", type=int, default=100, help="passes over the 16 points per repeat")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    print(f"jampin from {jampin.__file__}")
    print(f"{'scene':<26}{'geometry µs/config':>20}{'analyze_points µs/config':>27}")
    for name in SCENES:
        row = measure(name, args.number, args.repeat)
        print(f"{name:<26}{row['geometry_us']:>20.1f}{row['analyze_points_us']:>27.1f}")


if __name__ == "__main__":
    main()
