"""What exact rational verification costs.

For jamming matrices of growing size (rows = jammed joints, columns = 2 per sliding
contact in 3D, half of them free ``c_y``), decide with jampin, then time the exact
check of the proof it returned: the witness in integer arithmetic, the
certificate by rational reconstruction on its support. Also times one full
block-in-palm analysis with and without ``Tolerances(require_exact=True)``.

Prints µs per check (median and 90th percentile over the cases) and the ratio to
the target: the exact check should cost no more than one analysis (~100 µs on
this machine for small systems, DESIGN/NOTES-stack "floor for one analysis").

Usage: ``python benchmarks/exact_cost.py [--cases 200] [--json out.json]``
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from jampin import JamAnalyzer, Tolerances, Verdict
from jampin.decision.certificate import decide
from jampin.decision.exact import check_certificate, check_witness
from jampin.scenes import block_in_palm
from jampin.scenes.block_in_palm import block_in_palm_contacts

SIZES = [(1, 3, 0), (3, 4, 2), (2, 4, 2), (4, 6, 3), (5, 8, 4), (8, 12, 6), (7, 12, 6), (13, 24, 12)]
TARGET_US = 100.0


def random_cases(m: int, k: int, n_y: int, count: int, rng: np.random.Generator):
    """Row-normalized random matrices; every other one is made impossible.

    An impossible one is built around a random ``λ > 0``: the rows are shifted so
    that ``λᵀ values = [0_y; −0.1·1_z]``, a certificate with full support (the
    hardest case for the exact reconstruction).
    """
    for i in range(count):
        values = rng.normal(size=(m, k))
        if i % 2:
            weights = rng.random(m) + 0.1
            target = np.concatenate([np.zeros(n_y), -0.1 * np.ones(k - n_y)])
            values -= np.outer(weights, weights @ values - target) / (weights @ weights)
        yield values / np.linalg.norm(values, axis=1)[:, None], n_y


def time_call(function, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best * 1e6


def bench_sizes(cases: int) -> list[dict]:
    rng = np.random.default_rng(0)
    rows = []
    for m, k, n_y in SIZES:
        witness_us, certificate_us, failures = [], [], 0
        for normalized, ny in random_cases(m, k, n_y, cases, rng):
            decision = decide(normalized, ny, Tolerances())
            if decision.verdict is Verdict.POSSIBLE:
                witness_us.append(time_call(lambda: check_witness(normalized, ny, decision.witness)))
            elif decision.verdict is Verdict.IMPOSSIBLE:
                proof = check_certificate(normalized, ny, decision.certificate)
                failures += not proof.holds
                certificate_us.append(time_call(lambda: check_certificate(normalized, ny, decision.certificate)))
        rows.append(
            {
                "size": f"{m}x{k} (n_y={n_y})",
                "witness_us_median": float(np.median(witness_us)) if witness_us else None,
                "witness_us_p90": float(np.percentile(witness_us, 90)) if witness_us else None,
                "certificate_us_median": float(np.median(certificate_us)) if certificate_us else None,
                "certificate_us_p90": float(np.percentile(certificate_us, 90)) if certificate_us else None,
                "witnesses": len(witness_us),
                "certificates": len(certificate_us),
                "certificates_not_exact": failures,
            }
        )
    return rows


def bench_analysis(repeat: int = 300) -> dict:
    scene = block_in_palm()
    strict = JamAnalyzer(
        scene.analyzer.model, block_in_palm_contacts(0.5, 1.0, 2.0), {"finger_joint": "position"},
        plane="xy", tolerances=Tolerances(require_exact=True),
    )
    point = scene.plan(0.3)
    out = {}
    for name, analyzer in (("default", scene.analyzer), ("require_exact", strict)):
        for _ in range(20):
            analyzer.analyze(point.q, point.v_plan)
        samples = []
        for _ in range(repeat):
            start = time.perf_counter()
            analyzer.analyze(point.q, point.v_plan)
            samples.append((time.perf_counter() - start) * 1e6)
        out[name] = float(np.median(samples))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=100, help="random matrices per size")
    parser.add_argument("--json", help="write the numbers to this file")
    args = parser.parse_args()
    rows = bench_sizes(args.cases)
    print(f"{'size':<18}{'witness µs (med/p90)':>24}{'certificate µs (med/p90)':>28}{'ratio to target':>18}  not exact")
    for row in rows:
        w = row["witness_us_median"], row["witness_us_p90"]
        c = row["certificate_us_median"], row["certificate_us_p90"]
        fmt = lambda pair: "-" if pair[0] is None else f"{pair[0]:.1f}/{pair[1]:.1f}"
        worst = max(v for v in (w[0], c[0]) if v is not None)
        print(f"{row['size']:<18}{fmt(w):>24}{fmt(c):>28}{worst / TARGET_US:>18.2f}  "
              f"{row['certificates_not_exact']}/{row['certificates']}")
    analysis = bench_analysis()
    print(
        f"block_in_palm analyze: default {analysis['default']:.1f} µs, require_exact "
        f"{analysis['require_exact']:.1f} µs (+{analysis['require_exact'] - analysis['default']:.1f} µs)"
    )
    if args.json:
        with open(args.json, "w") as stream:
            json.dump({"sizes": rows, "analysis_us": analysis}, stream, indent=2)


if __name__ == "__main__":
    main()
