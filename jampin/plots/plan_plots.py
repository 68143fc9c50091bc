"""Pictures of plans (matplotlib, Agg backend, PNG files; nothing is shown on screen).

* :func:`plot_jamming_matrix`: the jamming-matrix elements along the plan's
  parameter for several friction coefficients (the paper's Figure 4), one panel
  per μ, with the verdict regions shaded and the boundaries marked.
* :func:`draw_planar_scene`: a planar scene at one configuration: bodies,
  contact points, normals, friction cones and sliding directions.
"""

from __future__ import annotations

import math
import textwrap

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pinocchio as pin

from jampin.contacts.contact import Mode
from jampin.files.output_files import atomic_file
from jampin.plan.boundaries import BoundarySearch, find_boundaries
from jampin.plan.plan_point import PlanScene
from jampin.plan.sweep import sweep
from jampin.verdict import Verdict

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
        len(mus), 1, figsize=(10, 2.4 * len(mus) + 1.0), sharex=True, squeeze=False
    )
    scene, panel = None, 2.4  # inches per panel
    for ax, mu in zip(axes[:, 0], mus):
        scene = scene_for_mu(mu)
        lo, hi = s_range or scene.default_range
        values = sweep(scene.analyze, np.linspace(lo, hi, samples), progress=False)
        search = find_boundaries(scene.analyze, lo, hi, samples=101)
        _shade(ax, search)
        limit = _element_curves(ax, values)
        ax.axhline(0.0, color="k", lw=0.7)
        for boundary in search:
            ax.axvline(boundary.s, color="k", ls="--", lw=0.9)
        ax.set_ylim(-1.1 * limit, 1.1 * limit)
        ax.set_xlim(lo, hi)
        friction = np.unique(scene.analyzer.mu)
        ax.set_ylabel(
            f"mu = {friction[0]:g}\nX E_J M" if len(friction) == 1
            else f"mu {friction.min():g} to {friction.max():g}\n(per contact)\nX E_J M"
        )
        legend = ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)
        lines = sum(text.get_text().count("\n") + 1.5 for text in legend.get_texts())
        panel = max(panel, LEGEND_LINE * lines + 0.3)  # inches a panel needs to hold its legend
    fig.set_figheight(panel * len(mus) + 1.0)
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


SHOWN = 6  # elements drawn in colour and named; the others are thin grey lines
LABEL_WIDTH = 36  # characters per line of an element's name in the legend
LEGEND_LINE = 0.15  # inches per line of an 8-point legend
MARKERS = ("o", "s", "^", "D", "v", "P")  # one per named element, with its own colour and line style
STYLES = ("-", "--", "-.", ":")


def _element_curves(ax, values) -> float:
    """Draw the jamming-matrix elements along the sweep; return the y half-range.

    Elements equal at every sample (the block's two palm corners) are one curve,
    labelled ``"left_palm:z = right_palm:z"``. With more than :data:`SHOWN` curves only
    the :data:`SHOWN` largest (by their 90th percentile of ``|value|``) are coloured and
    named in the legend, each with its own colour, line style and marker (markers
    staggered along the curves so that close curves stay apart); the others are drawn
    thin and grey under one legend entry. The y axis is symmetric-logarithmic, linear
    within the smallest fifth of the values: curves that differ by a few tens of per cent
    stay apart where elements diverge at a boundary.
    """
    matrices = values.jamming_matrices
    limit = _robust_limit(matrices)
    rows, columns = values.matrix_rows, values.matrix_columns
    elements = [(j, k) for j in range(len(rows)) for k in range(len(columns))]
    groups: list[list[tuple[int, int]]] = []
    for e in elements:  # elements equal at every sample: one curve
        for group in groups:
            a, b = matrices[:, group[0][0], group[0][1]], matrices[:, e[0], e[1]]
            if np.array_equal(np.isnan(a), np.isnan(b)) and np.allclose(a, b, rtol=1e-12, atol=0.0, equal_nan=True):
                group.append(e)
                break
        else:
            groups.append([e])
    size = {
        g[0]: float(np.nanpercentile(np.abs(matrices[:, g[0][0], g[0][1]]), 90))
        if np.isfinite(matrices[:, g[0][0], g[0][1]]).any() else 0.0
        for g in groups
    }
    named = sorted(groups, key=lambda g: -size[g[0]])[:SHOWN] if len(groups) > SHOWN else groups
    rest = [g for g in groups if g not in named]
    for n, group in enumerate(rest):
        j, k = group[0]
        curve = np.where(np.abs(matrices[:, j, k]) > 4 * limit, np.nan, matrices[:, j, k])
        count = sum(len(g) for g in rest)
        ax.plot(values.s, curve, lw=0.7, color="0.55", alpha=0.7,
                label=f"{count} other elements" if n == 0 else None)
    step = max(len(values.s) // 12, 1)
    for n, group in enumerate(named):
        j, k = group[0]
        curve = np.where(np.abs(matrices[:, j, k]) > 4 * limit, np.nan, matrices[:, j, k])
        names = [columns[c] if len(rows) == 1 else f"{rows[r]} / {columns[c]}" for r, c in group]
        label = " = ".join(names[:2]) + (f" (+{len(names) - 2} equal)" if len(names) > 2 else "")
        label = textwrap.fill(label, LABEL_WIDTH)  # a long legend would leave the axes no room
        ax.plot(values.s, curve, lw=1.6, color=f"C{n}", ls=STYLES[n % len(STYLES)],
                marker=MARKERS[n % len(MARKERS)], ms=5, markevery=(n * step // max(len(named), 1), step),
                label=label)
    finite = np.abs(matrices[np.isfinite(matrices)])
    finite = finite[finite > 0.0]
    linear = float(np.percentile(finite, 20)) if finite.size else 1.0
    threshold = 10.0 ** math.floor(math.log10(max(linear, 1e-9 * limit, 1e-300)))  # a decade
    ax.set_yscale("symlog", linthresh=threshold, linscale=1.0)
    from matplotlib.ticker import FixedLocator, FuncFormatter

    # 0 and the decades outside the linear band; ±threshold too only where fewer than two decades
    # show (on a panel spanning several decades it would crowd 0)
    top = float(finite.max()) if finite.size else 1.0
    decades = [threshold * 10.0**k for k in range(1, 40) if threshold * 10.0**k <= 4 * limit]
    if sum(d <= top for d in decades) < 2:
        decades.insert(0, threshold)
    ax.yaxis.set_major_locator(FixedLocator(sorted([0.0, *decades, *(-d for d in decades)])))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _: f"{y:g}"))  # 10, not 10¹
    return limit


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
    axes, names = drawing_plane(analyzer.plane, np.asarray(analyzer.model.gravity.linear))
    points, normals, flips = _contact_frames(analyzer, scene.plan(s).q)
    points, normals = points @ axes.T, normals @ axes.T  # world -> drawing (2D) coordinates
    bodies = scene.outlines(s) if scene.outlines is not None else []
    stacked = np.vstack([p for _, p in bodies] + [points])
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
    spread = float(np.max(np.ptp(points, axis=0))) if len(points) > 1 else 0.0
    arrow = 0.3 * max(spread, 0.1 * _extent(bodies, points))
    sliding = None if result.sliding_directions is None else result.sliding_directions @ axes.T
    for k in range(len(analyzer.contact_names)):
        _draw_contact(ax, points[k], normals[k], flips[k], analyzer, sliding, k, arrow)
    for where, label in contact_labels(points, analyzer.contact_names, 0.02 * _extent(bodies, points)):
        ax.annotate(label, where, xytext=(6, -12), textcoords="offset points", fontsize=9, va="top")
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.margins(0.12)
    low, high = ax.get_ylim()
    ax.set_ylim(low - 0.08 * (high - low), high)  # room for the labels below the lowest contacts
    ax.xaxis.set_major_locator(plt.MaxNLocator(7))
    ax.set_xlabel(f"{names[0]} [m]")
    ax.set_ylabel(f"{names[1]} [m]")
    heading = title or f"{scene.name} at {scene.parameter.split(' [')[0]} = {s:.4g}"
    ax.set_title(f"{heading}\nverdict: {result.verdict.value}")
    fig.legend(loc="lower center", ncol=3, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    save_png(plt, fig, path)
    return path


def drawing_plane(normal: np.ndarray | None, gravity: np.ndarray) -> tuple[np.ndarray, tuple[str, str]]:
    """The world directions drawn as the picture's horizontal and vertical axes.

    For a plane of motion normal to a world axis the other two axes are drawn,
    the one most aligned with −gravity upwards (``xy`` → x, y; ``zx`` with
    gravity along −z → x, z); for another normal, "up" is −gravity projected
    into the plane (or any in-plane direction).

    Args:
        normal: unit normal of the plane of motion, shape (3,) (None: the xy plane).
        gravity: world gravity [m/s²], shape (3,).

    Returns:
        ``(P, names)``: P, shape (2, 3), maps world to drawing coordinates; axis names.
    """
    n = np.array([0.0, 0.0, 1.0]) if normal is None else np.asarray(normal, dtype=float)
    k = int(np.argmax(np.abs(n)))
    if abs(abs(n[k]) - 1.0) < 1e-9:  # a world axis
        plane = [(k + 1) % 3, (k + 2) % 3]
        up = max(plane, key=lambda i: abs(gravity[i])) if np.any(gravity[plane]) else plane[1]
        side = plane[0] if up == plane[1] else plane[1]
        axes, names = np.eye(3)[[side, up]], ["xyz"[side], "xyz"[up]]
        if gravity[up] > 0.0:  # up is −axis
            axes[1] *= -1.0
            names[1] = f"-{names[1]}"
        return axes, (names[0], names[1])
    lift = -gravity - (-gravity @ n) * n
    if np.linalg.norm(lift) < 1e-9 * max(np.linalg.norm(gravity), 1.0):
        lift = np.eye(3)[int(np.argmin(np.abs(n)))] - n[int(np.argmin(np.abs(n)))] * n
    vertical = lift / np.linalg.norm(lift)
    return np.array([np.cross(vertical, n), vertical]), ("in-plane u", "in-plane v (up)")


def contact_labels(
    points: np.ndarray, names: Sequence[str], radius: float
) -> list[tuple[np.ndarray, str]]:
    """One label per group of contacts closer than ``radius``: ``(point, names one per line)``."""
    groups: list[tuple[np.ndarray, list[str]]] = []
    for point, name in zip(points, names):
        for anchor, members in groups:
            if np.linalg.norm(point - anchor) <= radius:
                members.append(name)
                break
        else:
            groups.append((point, [name]))
    return [(anchor, "\n".join(members)) for anchor, members in groups]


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
    stacked = np.vstack([p for _, p in bodies] + [points])
    return float(np.max(np.ptp(stacked, axis=0))) or 1.0


def _cone_edge(ax, point: np.ndarray, direction: np.ndarray, length: float, color: str,
               width: float, label: str | None) -> None:
    """A friction-cone edge from ``point`` along ``direction`` (scaled to ``length`` [m])."""
    norm = np.linalg.norm(direction)
    if norm < 1e-12:  # perpendicular to the drawing: nothing to draw
        return
    edge = direction / norm * length
    ax.plot([point[0], point[0] + edge[0]], [point[1], point[1] + edge[1]],
            color=color, lw=width, label=label)


def _draw_contact(ax, point, normal, flip, analyzer, sliding, k, arrow) -> None:
    """Cone, normal and sliding direction of contact ``k``, in drawing coordinates."""
    p = point
    sign = -1.0 if flip else 1.0
    n = sign * normal
    tangent = np.array([-n[1], n[0]])
    mu = float(analyzer.mu[k])
    first = k == 0
    for side in (-1.0, 1.0):
        _cone_edge(ax, p, n + side * mu * tangent, arrow, "0.45", 1.0,
                   "friction cone" if first and side < 0 else None)
    ax.annotate("", xy=p + arrow * n, xytext=p, arrowprops=dict(arrowstyle="->", color="k", lw=1.6))
    if analyzer.modes[k] is Mode.SLIDING and sliding is not None:
        slide = sign * sliding[k]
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
