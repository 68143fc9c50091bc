"""A plain-text report on a plan: its verdict boundaries and its critical friction."""

from __future__ import annotations

import textwrap
import time
from collections.abc import Sequence

from .boundaries import Boundary, find_boundaries
from .friction import critical_friction
from .scenes.scene import PlanScene

WIDTH = 80


def plan_report(
    scene: PlanScene,
    configurations: Sequence[float] | None = None,
    tol: float = 1e-9,
    samples: int = 201,
    k_range: tuple[float, float] = (0.01, 4.0),
) -> str:
    """Boundaries along the scene's default plan and critical friction at a few points.

    Args:
        scene: a bundled or user scene (``scene.analyze(s)``, ``scene.plan(s)``).
        configurations: parameter values for the critical friction (default:
            a quarter, half and three quarters of the default range).
        tol: bracket width of the boundaries, in units of s and of k.
        samples: initial samples of the boundary search.
        k_range: range of the friction scale k searched.

    Returns:
        Text of at most 80 columns per line.
    """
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
        lines.append("    " + _side("down", found.below))
        lines.append("    " + _side("up", found.above))
    lines.append(f"(report took {time.perf_counter() - start:.2f} s)")
    return "\n".join(line[:WIDTH] for line in lines)


def _describe(boundary: Boundary) -> str:
    signals = f" [{', '.join(boundary.signals)}]" if boundary.signals else ""
    return (
        f"s = {boundary.s:.10g} +- {(boundary.hi - boundary.lo) / 2:.1e}: {boundary.left_state} "
        f"-> {boundary.right_state}; cause: {boundary.cause}{signals}"
    )


def _side(direction: str, boundary: Boundary | None) -> str:
    if boundary is None:
        return f"{direction}: no change in range"
    return f"{direction}: k = {boundary.s:.9g}: {boundary.left_state} -> {boundary.right_state}"


def _wrap(text: str, indent: str = "", subsequent: str | None = None) -> list[str]:
    return textwrap.wrap(
        text, WIDTH, initial_indent=indent, subsequent_indent=indent if subsequent is None else subsequent
    ) or [indent]


def bundled_reports() -> str:
    """The plan report of both bundled scenes (block in palm, peg in hole)."""
    from .scenes import block_in_palm, peg_in_hole

    return "\n\n".join(plan_report(scene) for scene in (block_in_palm(), peg_in_hole()))

