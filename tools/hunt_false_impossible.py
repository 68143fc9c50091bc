"""The long hunt for a false ``impossible``, outside CI (docs/reliability.md, "The long hunt").

Draws random scenes, scenes pushed to the boundary of impossibility, raw matrices, and
model-layer perturbations of random scenes (``--kind model``: a decoupled wheel, standing
joints' rates below ``Tolerances.moving``, μ = 0 at sliding contacts, the ``each`` policy;
tests/model_checks.py), and holds every verdict to independent oracles (the margin LP by scipy's HiGHS and, on small
cases, vertex enumeration; exact rational checks of every proof) with the same checks as
tests/test_adversarial.py (tests/fuzz_checks.py). A case whose check fails is recorded in
full and the hunt goes on; so is any error that is not a jampin error (a crash).

Run, e.g. at low priority in the background::

    nice -n 19 python tools/hunt_false_impossible.py --kind scenes --cases 40000 --seed 1 --out hunt-scenes.json

The JSON written (also every ``--every`` cases, so a stopped run keeps its counts) holds the
tally (cases, decided, verdicts, boundaries found, ...) and every failure found.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import traceback
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from fuzz_checks import check_boundary, check_matrix, check_scene  # noqa: E402
from model_checks import check_model  # noqa: E402
from random_scenes import random_case, random_matrix  # noqa: E402


def one_case(kind: str, rng: np.random.Generator, tally: Counter, worst: dict[str, float]) -> None:
    if kind == "scenes":
        check_scene(random_case(rng), tally, worst=worst)
    elif kind == "model":
        check_model(random_case(rng), tally)
    elif kind == "boundaries":
        check_boundary(random_case(rng), int(rng.integers(1, 13)), tally, worst=worst)
    else:
        values, n_y, matrix_kind = random_matrix(rng)
        check_matrix(values, n_y, matrix_kind, tally, worst=worst)


def hunt(kind: str, cases: int, seed: int, out: Path, every: int) -> dict:
    tally: Counter = Counter()
    worst: dict[str, float] = {}
    found: list[dict] = []
    start = time.time()

    def write() -> dict:
        summary = {
            "kind": kind, "cases": tally["cases"], "seed": seed, "seconds": round(time.time() - start, 1),
            "found": len([f for f in found if f["type"] == "assertion"]),
            "crashes": len([f for f in found if f["type"] == "crash"]),
            "worst_tiny_witness_within_residual": worst, "tally": dict(sorted(tally.items())),
            "failures": found,
        }
        out.write_text(json.dumps(summary, indent=1))
        return summary

    for case in range(cases):
        case_seed = [seed, case]
        rng = np.random.default_rng(case_seed)
        tally["cases"] += 1
        try:
            one_case(kind, rng, tally, worst)
        except AssertionError as error:
            found.append({"type": "assertion", "case_seed": case_seed, "message": str(error)[:4000]})
        except Exception as error:  # a crash is a bug too: recorded, the hunt goes on
            found.append({"type": "crash", "case_seed": case_seed, "error": repr(error)[:2000],
                          "traceback": traceback.format_exc()[-4000:]})
        if (case + 1) % every == 0:
            summary = write()
            print(f"{kind}: {case + 1} cases, found {summary['found']}, crashes {summary['crashes']}, "
                  f"{summary['seconds']} s", flush=True)
    return write()


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", choices=("scenes", "boundaries", "matrices", "model"), required=True)
    parser.add_argument("--cases", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=0, help="case i uses numpy seed [seed, i]")
    parser.add_argument("--out", type=Path, required=True, help="JSON summary (rewritten as the hunt goes)")
    parser.add_argument("--every", type=int, default=1000, help="write the summary every this many cases")
    args = parser.parse_args()
    summary = hunt(args.kind, args.cases, args.seed, args.out, args.every)
    print(json.dumps({k: v for k, v in summary.items() if k not in ("tally", "failures")}))
    return 1 if summary["found"] or summary["crashes"] else 0


if __name__ == "__main__":
    sys.exit(main())
