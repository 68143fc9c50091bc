"""What the geometry step costs per configuration, next to the rest of an analysis.

For each scene, at a few plan points, best-of-repeats wall time per call [µs] of:

* kinematics: ``pin.computeJointJacobians`` (forward kinematics + joint Jacobians);
* geometry:   ``locate(data)`` of the contact sources (for geometry contacts:
              placements, coal distances, exact patches, merging, ordering);
* decide:     the jamming decision on the result's jamming matrix
              (``jampin.certificate.decide``: rows test or Clarabel LP);
* analyze:    the whole ``JamAnalyzer.analyze`` call;
* rest:       analyze − kinematics − geometry − decide (contact Jacobians, A, Φ,
              solves, jamming matrix, checks, result).

The block-in-palm runs twice, with explicit contacts and with geometry
contacts, so the geometry's extra cost shows directly. Targets (from the issue:
"the geometry step must not dominate"): geometry ≤ 0.5 × analyze.

Usage: ``python benchmarks/geometry_cost.py [--repeat N] [--json out.json]``
"""

from __future__ import annotations

import argparse
import json
import time
import timeit
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from jampin.certificate import decide
from jampin.scenes import block_in_palm, block_in_palm_geometry, panda_push


@dataclass(frozen=True)
class Case:
    name: str
    build: object
    points: tuple[float, ...]


CASES = (
    Case("block_in_palm (explicit)", block_in_palm, (0.3, 0.5)),
    Case("block_in_palm (geometry)", block_in_palm_geometry, (0.3, 0.5)),
    Case("panda_push (geometry)", panda_push, (-0.05, 0.05)),
)


def best(call, number: int, repeat: int) -> float:
    """Best-of-``repeat`` mean CPU time of ``call`` [µs] over ``number`` calls, after a warm-up.

    CPU time of this process (``time.process_time``), so other jobs on a shared
    machine inflate the figures less than wall time would.
    """
    call()
    timings = timeit.repeat(call, number=number, repeat=repeat, timer=time.process_time)
    return min(timings) / number * 1e6


def measure(case: Case, number: int, repeat: int) -> dict[str, float]:
    scene = case.build()
    analyzer = scene.analyzer
    rows = []
    for s in case.points:
        point = scene.plan(s)
        q = point.q

        def kinematics() -> None:
            pin.computeJointJacobians(analyzer.model, analyzer.data, q)

        kinematics()

        def geometry() -> None:
            for bound in analyzer.bound_contacts:
                bound.locate(analyzer.data)

        result = analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)
        matrix = result.jamming_matrix

        def decision() -> None:
            decide(matrix.normalized, matrix.n_y, analyzer.tolerances)

        def analysis() -> None:
            analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)

        row = {
            "kinematics": best(kinematics, number, repeat),
            "geometry": best(geometry, number, repeat),
            "decide": best(decision, number, repeat),
            "analyze": best(analysis, max(number // 5, 1), repeat),
        }
        row["rest"] = row["analyze"] - row["kinematics"] - row["geometry"] - row["decide"]
        rows.append(row)
    return {key: float(np.mean([r[key] for r in rows])) for key in rows[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--number", type=int, default=500)
    parser.add_argument("--json", default=None, help="write the figures to this file")
    args = parser.parse_args()
    keys = ("kinematics", "geometry", "decide", "rest", "analyze")
    print(f"{'scene':<28}" + "".join(f"{k + ' [µs]':>16}" for k in keys) + f"{'geometry/analyze':>18}")
    figures = {}
    for case in CASES:
        row = measure(case, args.number, args.repeat)
        figures[case.name] = row
        ratio = row["geometry"] / row["analyze"]
        print(f"{case.name:<28}" + "".join(f"{row[k]:>16.1f}" for k in keys) + f"{ratio:>12.2f} (target ≤ 0.50)")
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(figures, stream, indent=2)


if __name__ == "__main__":
    main()
