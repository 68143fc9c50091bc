"""Timings of the plan tools (sweep, find_boundaries, critical friction, interval verdicts).

Run: python benchmarks/bench_plan.py [--repeat N]. Prints best-of-N wall-clock times and the
ratio measured/target (below 1 is on target). Targets are what a planner
calling these per plan segment can afford on the 2-core reference machine.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

import jampin
from jampin.plan.friction import critical_friction
from jampin.plan.friction_box import verdict_over_intervals
from jampin.scenes import block_in_palm, peg_in_hole

# name: (target seconds, description)
TARGETS = {
    "sweep_block_10000": (2.0, "jampin.sweep, 10,000 block-in-palm configurations"),
    "boundaries_block": (
        0.5,
        "find_boundaries on block-in-palm [0.05, 1.5], 201 samples, tol 1e-9",
    ),
    "boundaries_peg": (0.5, "find_boundaries on peg-in-hole default range, 201 samples"),
    "critical_friction_block": (0.2, "critical_friction at block x = 0.3"),
    "interval_peg": (0.05, "verdict_over_intervals, peg phi = 0.13, 2 uncertain mu"),
}


def cases():
    block, peg = block_in_palm(), peg_in_hole(mu=0.3)
    grid = np.linspace(0.05, 1.5, 10_000)
    return {
        "sweep_block_10000": lambda: jampin.sweep(block.analyze, grid, progress=False),
        "boundaries_block": lambda: jampin.find_boundaries(block.analyze, 0.05, 1.5),
        "boundaries_peg": lambda: jampin.find_boundaries(peg.analyze, *peg.default_range),
        "critical_friction_block": lambda: critical_friction(block.analyzer, block.plan(0.3)),
        "interval_peg": lambda: verdict_over_intervals(
            peg.analyzer, peg.plan(0.13), [0.0, 0.0], [0.31, 0.8]
        ),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--json", help="write results to this file")
    args = parser.parse_args()
    results = {}
    for name, run in cases().items():
        run()  # warm-up
        times = []
        for _ in range(args.repeat):
            start = time.perf_counter()
            run()
            times.append(time.perf_counter() - start)
        target, what = TARGETS[name]
        best = min(times)
        results[name] = dict(best=best, median=float(np.median(times)), target=target)
        print(
            f"{name:26s} best {best * 1e3:9.1f} ms  target {target * 1e3:7.0f} ms  "
            f"ratio {best / target:5.2f}  ({what})"
        )
    if args.json:
        with open(args.json, "w") as handle:
            json.dump(results, handle, indent=2)


if __name__ == "__main__":
    main()
