"""What the geometry step costs per configuration, next to the rest of an analysis.

For each scene, at a few plan points, best-of-repeats wall time per call [µs] of:

* kinematics: ``pin.computeJointJacobians`` (forward kinematics + joint Jacobians);
* geometry:   ``locate(data)`` of the contact sources (for geometry contacts:
              placements, coal distances, exact patches, merging, ordering);
* matrices:   contact Jacobians D (after the geometry), A, Φ and the conversion
              columns Φʸᶻ (``jampin.contacts.kinematics`` / ``jampin.analysis.constraints`` / ``jampin.analysis.statics`` /
              ``jampin.analysis.jamming_matrix``), without the geometry;
* decide:     the jamming decision on the result's jamming matrix
              (``jampin.decision.certificate.decide``: rows test or Clarabel LP);
* analyze:    the whole ``JamAnalyzer.analyze`` call;
* rest:       analyze − kinematics − geometry − matrices − decide (solves, the
              jamming matrix product, checks, building the result).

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

from jampin.analysis.constraints import constraint_matrix
from jampin.analysis.jamming_matrix import conversion_columns
from jampin.analysis.statics import wrench_matrix
from jampin.contacts.kinematics import ContactKinematics, point_jacobian
from jampin.decision.certificate import decide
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
        located = [bound.locate(analyzer.data) for bound in analyzer.bound_contacts]
        points = np.vstack([p for p, _ in located])
        normals = np.vstack([n for _, n in located])
        joints = [
            (a, b) for bound in analyzer.bound_contacts for a, b in zip(bound.joint_a, bound.joint_b)
        ]
        modes, mu, plane = analyzer.modes, analyzer.mu, analyzer.plane
        directions = result.sliding_directions

        def matrices() -> None:
            model, data = analyzer.model, analyzer.data
            jacobians = np.stack([
                point_jacobian(model, data, b, p) - point_jacobian(model, data, a, p)
                for p, (a, b) in zip(points, joints)
            ])
            kinematics = ContactKinematics(points, normals, jacobians)
            constraint_matrix(kinematics, modes, plane)
            wrench_matrix(kinematics, modes, mu, directions, plane)
            conversion_columns(kinematics, modes, mu, directions, plane is not None)

        def decision() -> None:
            decide(matrix.normalized, matrix.n_y, analyzer.tolerances)

        def analysis() -> None:
            analyzer.analyze(point.q, point.v_plan, point.tau, point.jammed)

        row = {
            "kinematics": best(kinematics, number, repeat),
            "geometry": best(geometry, number, repeat),
            "matrices": best(matrices, number, repeat),
            "decide": best(decision, number, repeat),
            "analyze": best(analysis, max(number // 5, 1), repeat),
        }
        row["rest"] = row["analyze"] - sum(row[k] for k in ("kinematics", "geometry", "matrices", "decide"))
        rows.append(row)
    return {key: float(np.mean([r[key] for r in rows])) for key in rows[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--number", type=int, default=500)
    parser.add_argument("--json", default=None, help="write the figures to this file")
    args = parser.parse_args()
    keys = ("kinematics", "geometry", "matrices", "decide", "rest", "analyze")
    print(f"{'scene [µs]':<28}" + "".join(f"{k:>12}" for k in keys) + f"{'geometry/analyze':>30}")
    figures = {}
    for case in CASES:
        row = measure(case, args.number, args.repeat)
        figures[case.name] = row
        ratio = row["geometry"] / row["analyze"]
        print(f"{case.name:<28}" + "".join(f"{row[k]:>12.1f}" for k in keys) + f"{ratio:>12.2f} (target ≤ 0.50)")
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(figures, stream, indent=2)


if __name__ == "__main__":
    main()
