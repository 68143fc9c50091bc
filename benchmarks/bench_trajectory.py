"""check_trajectory against a loop of single analyses, side by side.

Run: python benchmarks/bench_trajectory.py [--repeat N]. Prints best-of-N wall-clock times of
``check_trajectory`` on the block-in-palm push (1000 samples; and a callable path refined to
1e-9 s) next to a Python loop of ``JamAnalyzer.analyze`` over the same 1000 samples, and
their ratio (the loop's time over the batched one: above 1, the batch is faster).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

import jampin
from jampin.scenes import block_in_palm


def best(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    analyzer = block_in_palm().analyzer
    t = np.linspace(0.0, 1.0, 1000)
    x = 0.3 + 0.7 * t
    q = np.column_stack([x, 0 * x, 1 + 0 * x, 0 * x, np.arctan2(1.0, x)])
    speed = -0.7 / (1.0 + x**2)  # the finger's rate along the push [rad/s]

    def path(s: float) -> np.ndarray:
        return np.array([0.3 + 0.7 * s, 0.0, 1.0, 0.0, math.atan2(1.0, 0.3 + 0.7 * s)])

    batched = best(lambda: jampin.check_trajectory(analyzer, q, times=t), args.repeat)
    loop = best(lambda: [analyzer.analyze(q[i], {"finger_joint": speed[i]}) for i in range(len(t))], args.repeat)
    refined = best(lambda: jampin.check_trajectory(analyzer, path, t_range=(0.0, 1.0)), args.repeat)
    report = jampin.check_trajectory(analyzer, path, t_range=(0.0, 1.0))
    print(f"check_trajectory, 1000 samples      {batched * 1e3:8.1f} ms")
    print(f"loop of analyze, 1000 samples       {loop * 1e3:8.1f} ms   ratio loop/batched {loop / batched:.1f}")
    print(
        f"check_trajectory, callable, tol 1e-9 {refined * 1e3:7.1f} ms   ({len(report.times)} points, "
        f"|first_unsafe - 0.45/0.7| = {abs(report.first_unsafe - 0.45 / 0.7):.1e} s)"
    )


if __name__ == "__main__":
    main()
