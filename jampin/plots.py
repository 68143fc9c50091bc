"""Pictures of plans (matplotlib, Agg backend, PNG files; nothing is shown on screen).

* :func:`plot_jamming_matrix`: the jamming-matrix elements along the plan's
  parameter for several friction coefficients (the paper's Figure 4), one panel
  per μ, with the verdict regions shaded and the boundaries marked.
* :func:`draw_planar_scene`: a planar scene at one configuration: bodies,
  contact points, normals, friction cones and sliding directions.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from .boundaries import BoundarySearch, find_boundaries
from .contact import Mode
from .output_files import atomic_file
from .result import JamResult
from .scenes.scene import PlanScene
from .sweep import sweep
from .verdict import Verdict

COLOURS = {
    Verdict.IMPOSSIBLE: "#b7e4c7",
    Verdict.POSSIBLE: "#f4a3a3",
    Verdict.UNDETERMINED: "#f9e79f",
    Verdict.NOT_STABLE: "#d5d8dc",
}


def _pyplot():
    """matplotlib's pyplot on the Agg backend (imported here: no work at import time)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_jamming_matrix(
    scene_for_mu: Callable[[float], PlanScene],
    mus: Sequence[float],
    path: str | Path,
    samples: int = 400,
    s_range: tuple[float, float] | None = None,
    title: str | None = None,
) -> Path:
    """Plot the jamming-matrix elements along the plan for each μ (paper Figure 4).

    Args:
        scene_for_mu: builds the scene for one friction coefficient, e.g.
            ``lambda mu: jampin.scenes.peg_in_hole(mu=mu)``.
        mus: friction coefficients, one panel each.
        path: PNG file to write.
        samples: points per curve.
        s_range: parameter range (default: the scene's ``default_range``).
        title: figure title (default: the scene's name).

    Returns:
        The path written. Elements are drawn wherever the jamming matrix is
        defined (also where condition 3 fails); the background is shaded by the
        state found by :func:`jampin.find_boundaries` and boundaries are dashed lines.
    """
    plt = _pyplot()
    path = Path(path)
    fig, axes = plt.subplots(
        len(mus), 1, figsize=(8, 2.4 * len(mus) + 0.8), sharex=True, squeeze=False
    )
    scene = None
    for ax, mu in zip(axes[:, 0], mus):
        scene = scene_for_mu(mu)
        lo, hi = s_range or scene.default_range
        values = sweep(scene.analyze, np.linspace(lo, hi, samples), progress=False)
        search = find_boundaries(scene.analyze, lo, hi, samples=101)
        _shade(ax, search)
        matrices = values.jamming_matrices
        limit = _robust_limit(matrices)
        styles = ("-", "--", ":", "-.")
        for j, row in enumerate(values.matrix_rows):
            for k, column in enumerate(values.matrix_columns):
                curve = np.where(np.abs(matrices[:, j, k]) > 4 * limit, np.nan, matrices[:, j, k])
                label = column if len(values.matrix_rows) == 1 else f"{row}/{column}"
                # equal elements (the block's two palm corners) stay visible as dashes over a line
                ax.plot(values.s, curve, lw=1.8, ls=styles[k % len(styles)], label=label)
        ax.axhline(0.0, color="k", lw=0.7)
        for boundary in search:
            ax.axvline(boundary.s, color="k", ls="--", lw=0.9)
        ax.set_ylim(-1.1 * limit, 1.1 * limit)
        ax.set_xlim(lo, hi)
        ax.set_ylabel(f"mu = {mu:g}\nX E_J M")
        ax.legend(loc="upper left", fontsize=8, ncol=3, framealpha=0.8)
    axes[-1, 0].set_xlabel(scene.parameter if scene else "s")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLOURS.values()]
    fig.legend(
        handles, [v.value for v in COLOURS], loc="lower center", ncol=4, fontsize=8, frameon=False
    )
    fig.suptitle(
        title or f"{scene.name if scene else ''}: jamming-matrix elements (dashed: boundaries)"
    )
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    save_png(plt, fig, path)
    return path


def save_png(plt, fig, path: Path, colors: int = 128, fast: bool = False) -> None:
    """Write ``fig`` at 100 dpi as a palette PNG of ``colors`` colours (a quarter of RGBA, same look).

    ``fast`` uses the fast-octree quantizer, which keeps smooth shading (3D pictures).
    """
    from io import BytesIO

    from PIL import Image

    buffer = BytesIO()
    fig.savefig(buffer, format="png", dpi=100)
    plt.close(fig)
    buffer.seek(0)
    image = Image.open(buffer).convert("RGB")
    method = Image.Quantize.FASTOCTREE if fast else None
    with atomic_file(path, "wb") as handle:  # whole or not at all
        image.quantize(colors=colors, method=method).save(handle, format="PNG", optimize=True)


def _shade(ax, search: BoundarySearch) -> None:
    for start, end, state in search.regions():
        ax.axvspan(start, end, color=COLOURS[state.verdict], alpha=0.7, lw=0)


def _robust_limit(matrices: np.ndarray) -> float:
    finite = np.abs(matrices[np.isfinite(matrices)])
    if finite.size == 0:
        return 1.0
    return float(max(np.percentile(finite, 90), 1e-9))


def draw_planar_scene(
    scene: PlanScene, s: float, path: str | Path, title: str | None = None
) -> Path:
    """Draw a planar scene at parameter ``s``: bodies, contacts, normals, cones, sliding.

    Bodies come from ``scene.outlines(s)`` (if the scene has them; a
    one-point outline is drawn as a marker). At each
    contact the drawing shows the force on the moving body (body B, or A if B
    is the universe): its normal (black arrow), its friction cone (two grey
    lines at ``atan μ``), the cone edge the sliding force lies on (red), and
    the direction in which that body slides relative to the other (blue).

    Returns:
        The path written.
    """
    plt = _pyplot()
    path = Path(path)
    result = scene.analyze(s)
    analyzer = scene.analyzer
    points, normals, flips = _contact_frames(analyzer, scene.plan(s).q)
    bodies = scene.outlines(s) if scene.outlines is not None else []
    stacked = np.vstack([p for _, p in bodies] + [points[:, :2]])
    width, height = np.ptp(stacked, axis=0) + 1e-9
    fig, ax = plt.subplots(figsize=(7, float(np.clip(6.0 * height / width + 2.0, 4.0, 9.0))))
    palette = ["#aab7c4", "#f0c987", "#9ecae1", "#c7e9c0"]
    for i, (label, polygon) in enumerate(bodies):
        if len(polygon) == 1:  # a marked point, e.g. a compliance centre
            ax.plot(polygon[0, 0], polygon[0, 1], "P", color="tab:purple", ms=9, label=label)
            continue
        ax.fill(
            polygon[:, 0],
            polygon[:, 1],
            color=palette[i % len(palette)],
            ec="k",
            lw=1.0,
            label=label,
        )
    spread = float(np.max(np.ptp(points[:, :2], axis=0))) if len(points) > 1 else 0.0
    arrow = 0.3 * max(spread, 0.1 * _extent(bodies, points))
    for k, name in enumerate(analyzer.contact_names):
        _draw_contact(ax, points[k], normals[k], flips[k], analyzer, result, k, name, arrow)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.08)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    heading = title or f"{scene.name} at {scene.parameter.split(' [')[0]} = {s:.4g}"
    ax.set_title(f"{heading}\nverdict: {result.verdict.value}")
    fig.legend(loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.12, 1, 1))
    save_png(plt, fig, path)
    return path


def _contact_frames(analyzer, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[bool]]:
    data = analyzer.model.createData()
    pin.forwardKinematics(analyzer.model, data, np.asarray(q, dtype=float))
    points, normals, flips = [], [], []
    for bound in analyzer.bound_contacts:
        located_points, located_normals = bound.locate(data)
        points += list(located_points)
        normals += list(located_normals)
        flips += [jb == 0 for jb in bound.joint_b]
    return np.array(points), np.array(normals), flips


def _extent(bodies, points: np.ndarray) -> float:
    stacked = np.vstack([p for _, p in bodies] + [points[:, :2]])
    return float(np.max(np.ptp(stacked, axis=0)))


def _cone_edge(ax, point: np.ndarray, direction: np.ndarray, length: float, color: str,
               width: float, label: str | None) -> None:
    """A friction-cone edge from ``point`` along ``direction`` (scaled to ``length`` [m])."""
    edge = direction / np.linalg.norm(direction) * length
    ax.plot([point[0], point[0] + edge[0]], [point[1], point[1] + edge[1]],
            color=color, lw=width, label=label)


def _draw_contact(ax, point, normal, flip, analyzer, result: JamResult, k, name, arrow) -> None:
    p = point[:2]
    sign = -1.0 if flip else 1.0
    n = sign * normal[:2]
    tangent = np.array([-n[1], n[0]])
    mu = float(analyzer.mu[k])
    first = k == 0
    for side in (-1.0, 1.0):
        _cone_edge(ax, p, n + side * mu * tangent, arrow, "0.45", 1.0,
                   "friction cone" if first and side < 0 else None)
    ax.annotate("", xy=p + arrow * n, xytext=p, arrowprops=dict(arrowstyle="->", color="k", lw=1.6))
    if analyzer.modes[k] is Mode.SLIDING and result.sliding_directions is not None:
        slide = sign * result.sliding_directions[k][:2]
        _cone_edge(ax, p, n - mu * slide, arrow, "tab:red", 2.2,
                   "applicable cone edge" if first else None)
        ax.annotate(
            "",
            xy=p + 0.8 * arrow * slide,
            xytext=p,
            arrowprops=dict(arrowstyle="-|>", color="tab:blue", lw=1.8),
        )
        if first:
            ax.plot([], [], color="tab:blue", lw=1.8, label="sliding direction")
    if first:
        ax.plot([], [], color="k", lw=1.6, label="normal (force on moving body)")
    ax.plot(*p, "o", color="k", ms=5)
    ax.annotate(name, p, xytext=(6, -12), textcoords="offset points", fontsize=9)


def write_scene_images(
    folder: str | Path,
    block_mus: Sequence[float] = (0.3, 0.5, 0.7),
    peg_mus: Sequence[float] = (0.1, 0.3, 0.6),
) -> list[Path]:
    """Write the pictures of both bundled scenes into ``folder``; returns the paths.

    Files: ``block_in_palm.png`` / ``peg_in_hole.png`` (jamming-matrix elements
    for several μ) and ``block_in_palm_scene.png`` / ``peg_in_hole_scene.png``
    (the scene at one configuration).
    """
    from .scenes import block_in_palm, peg_in_hole

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written = [
        plot_jamming_matrix(
            lambda mu: block_in_palm(mu=mu), block_mus, folder / "block_in_palm.png"
        ),
        plot_jamming_matrix(lambda mu: peg_in_hole(mu=mu), peg_mus, folder / "peg_in_hole.png"),
        draw_planar_scene(block_in_palm(), 0.5, folder / "block_in_palm_scene.png"),
        draw_planar_scene(peg_in_hole(), 0.2, folder / "peg_in_hole_scene.png"),
    ]
    return written
