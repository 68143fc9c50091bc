"""A plain-text report on a plan: its verdict boundaries and its critical friction."""

from __future__ import annotations

import textwrap
import time
from collections.abc import Sequence

from jampin.plan.boundaries import Boundary, find_boundaries
from jampin.plan.friction import critical_friction
from jampin.plan.plan_point import PlanScene
from jampin.tolerances import BISECTION, bisection_tol
from jampin.verdict import Verdict

#: Two boundaries closer than this in s are reported as one place.
SAME_PLACE = 1e-6

WIDTH = 80


def plan_report(
    scene: PlanScene,
    configurations: Sequence[float] | None = None,
    tol: float = BISECTION,
    samples: int = 201,
    k_range: tuple[float, float] = (0.01, 4.0),
) -> str:
    """Boundaries along the scene's default plan and critical friction at a few points.

    Args:
        scene: a bundled or user scene (``scene.analyze(s)``, ``scene.plan(s)``).
        configurations: parameter values for the critical friction (default:
            a quarter, half and three quarters of the default range).
        tol: bracket width of the boundaries, in units of s and of k (or the float
            resolution there, where that is coarser); finite, positive, not a bool.
        samples: initial samples of the boundary search.
        k_range: range of the friction scale k searched.

    Returns:
        Text of at most 80 columns per line.
    """
    tol = bisection_tol(tol)
    start = time.perf_counter()
    lo, hi = scene.default_range
    search = find_boundaries(scene.analyze, lo, hi, tol=tol, samples=samples)
    lines = [f"== {scene.name}: {scene.parameter} in [{lo:.6g}, {hi:.6g}]"]
    lines += _wrap(scene.description)
    lines.append(
        f"boundaries (tol {tol:g}; {search.evaluations} analyses in {search.seconds:.2f} s; "
        f"sample spacing {search.spacing:.3g}):"
    )
    if not search.boundaries:
        lines.append("  none")
    for boundary in search:
        lines += _wrap(_describe(boundary), indent="  ", subsequent="      ")
    lines.append("regions:")
    for begin, end, state in search.regions():
        lines.append(f"  [{begin:.9g}, {end:.9g}]: {state}")
    if configurations is None:
        configurations = [lo + f * (hi - lo) for f in (0.25, 0.5, 0.75)]
    names = ", ".join(f"{n} {m:g}" for n, m in zip(scene.analyzer.contact_names, scene.analyzer.mu))
    lines.append("critical friction scale k (every mu times k; nominal mu:")
    lines += _wrap(f"{names}):", indent="  ")
    for s in configurations:
        found = critical_friction(scene.analyzer, scene.plan(float(s)), k_range=k_range, tol=tol)
        lines.append(f"  at {s:.6g}: {found.nominal.value} at k = 1")
        below = sorted((b for b in found.boundaries if b.hi <= 1.0), key=lambda b: -b.s)
        above = sorted((b for b in found.boundaries if b.lo >= 1.0), key=lambda b: b.s)
        for direction, side in (("down", below), ("up", above)):
            lines += _wrap(_side(direction, side), indent="    ", subsequent="      ")
    lines.append(f"(report took {time.perf_counter() - start:.2f} s)")
    return "\n".join(line[:WIDTH] for line in lines)


def _describe(boundary: Boundary) -> str:
    signals = f" [{', '.join(boundary.signals)}]" if boundary.signals else ""
    return (
        f"s = {boundary.s:.10g} +- {(boundary.hi - boundary.lo) / 2:.1e}: {boundary.left_state} "
        f"-> {boundary.right_state}; cause: {boundary.cause}{signals}"
    )


def _side(direction: str, boundaries: list[Boundary]) -> str:
    """The nearest change going ``direction`` from k = 1; a narrow undetermined band counts once."""
    if not boundaries:
        return f"{direction}: no change in range"
    first = boundaries[0]
    near, far = (
        (first.right_state, first.left_state)
        if direction == "down"
        else (first.left_state, first.right_state)
    )
    if far.verdict is Verdict.UNDETERMINED and len(boundaries) > 1:
        second = boundaries[1]
        if abs(second.s - first.s) < SAME_PLACE:
            beyond = second.left_state if direction == "down" else second.right_state
            return (
                f"{direction}: k = {first.s:.9g}: {near} -> {beyond} (through an undetermined "
                f"band {abs(second.s - first.s):.1e} wide)"
            )
    return f"{direction}: k = {first.s:.9g}: {near} -> {far}"


def _wrap(text: str, indent: str = "", subsequent: str | None = None) -> list[str]:
    return textwrap.wrap(
        text,
        WIDTH,
        initial_indent=indent,
        subsequent_indent=indent if subsequent is None else subsequent,
    ) or [indent]
