"""MuJoCo cross-check of a face contact: the block in palm in 3D, its bottom face on the palm.

jampin analyses the block's bottom face as one sliding face contact and the finger
on its top-left edge as a sliding edge (``jampin.scenes.block_in_palm_face``); MuJoCo
simulates the same box, free, with box-on-plane and box-on-box contacts (the face
and the edge as MuJoCo sees them), pushed by a position-servoed finger
(``mujoco_block_in_palm.simulate``, faithful settings with box contacts, and
MuJoCo's defaults). For each friction coefficient the table gives the last x where
jampin proves jamming impossible, the first x where the planned contact mode is not
first-order stable, and where the simulated push stalls.

Run: ``python benchmarks/mujoco_face_push.py`` (about a minute of CPU). Findings:
benchmarks/MUJOCO.md.
"""

from __future__ import annotations

import time
from dataclasses import replace

from mujoco_block_in_palm import FAITHFUL, MUJOCO_DEFAULTS, simulate

from jampin import Verdict
from jampin.scenes.block_in_palm_face import block_in_palm_face

FRICTIONS = (0.45, 0.5, 0.55)


def impossible_until(mu: float, lo: float = 0.3, hi: float = 1.5, tol: float = 1e-6) -> tuple[float, str]:
    """The x where jampin's verdict stops being ``impossible`` (bisection), and the verdict after it."""
    scene = block_in_palm_face(mu=mu)
    assert scene.analyze(lo).verdict is Verdict.IMPOSSIBLE and scene.analyze(lo).verify()
    after = scene.analyze(hi).verdict
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        result = scene.analyze(mid)
        if result.verdict is Verdict.IMPOSSIBLE:
            assert result.verify()
            lo = mid
        else:
            hi, after = mid, result.verdict
    return lo, after.value


def main() -> None:
    print(f"{'mu':>5} {'jampin: impossible up to':>25} {'then':>11} {'faithful boxes: stall':>22} {'defaults: stall':>16}")
    for mu in FRICTIONS:
        start = time.perf_counter()
        edge, after = impossible_until(mu)
        faithful = simulate(replace(FAITHFUL, contacts="boxes", mu=mu))
        defaults = simulate(replace(MUJOCO_DEFAULTS, mu=mu))
        stall = ["no stall" if r.x_stall is None else f"{r.x_stall:.4f} ({r.reason})" for r in (faithful, defaults)]
        print(f"{mu:5.2f} {edge:25.6f} {after:>11} {stall[0]:>22} {stall[1]:>16}   ({time.perf_counter() - start:.0f} s)")


if __name__ == "__main__":
    main()
