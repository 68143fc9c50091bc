"""The ``jampin`` command: with no arguments, the main job on the bundled scenes."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from .scenes import block_in_palm
from .sweep import sweep


def block_in_palm_report(samples: int = 30) -> str:
    """Verdict and margin of the paper's block-in-palm at a range of x, and where it changes."""
    scene = block_in_palm()
    lo, hi = scene.default_range
    lines = [
        "block_in_palm  (paper §4.1: mu = 0.5, alpha = 1, beta = 2, finger clockwise)",
        f"{'x [m]':>8}  {'verdict':<13}{'margin':>8}  {'tau_finger [N m]':>17}  X E_J M",
    ]
    for x in np.linspace(lo, hi, samples):
        result = scene.analyze(float(x))
        effort = "" if result.position_efforts is None else f"{result.position_efforts[0]:.4f}"
        matrix = "" if result.jamming_matrix is None else " ".join(
            f"{v:8.3f}" for v in np.asarray(result.jamming_matrix).ravel()
        )
        margin = "" if np.isnan(result.margin) else f"{result.margin:.3g}"
        lines.append(f"{x:8.3f}  {result.verdict.value:<13}{margin:>8}  {effort:>17}  {matrix}")
    changes = sweep(scene.analyze, np.linspace(lo, hi, 2001), progress=False).changes()
    for left, right, before, after in changes:
        lines.append(f"verdict changes from {before.value} to {after.value} between x = {left:.4f} and {right:.4f}")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``jampin`` console script and ``python -m jampin``."""
    parser = argparse.ArgumentParser(
        prog="jampin", description="Tell when quasistatic jamming is impossible (bundled scenes)."
    )
    parser.parse_args(argv)
    print(block_in_palm_report())
    return 0


if __name__ == "__main__":
    sys.exit(main())
