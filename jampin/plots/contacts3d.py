"""The contacts of a 3D picture: points, normals, friction cones, sliding directions, names.

Drawn by :func:`draw_contacts` on an mplot3d axes, in display coordinates (see
:func:`jampin.plots.scene_plots.display_axes`); used by :func:`jampin.plots.scene_plots.draw_scene_3d`.
"""

from __future__ import annotations

import numpy as np

from jampin.contacts.contact import Mode
from jampin.plan.plan_point import PlanScene
from jampin.plots.shapes3d import Focus


def draw_contacts(
    ax, scene: PlanScene, points, normals, slides, focus: Focus, labels: bool
) -> None:
    """Contact points, normals (force on B, black), cones (grey), sliding of B (blue).

    Names are written beside each point, away from the centre of the contacts.
    """
    analyzer = scene.analyzer
    length = 0.35 * focus.half
    ax.scatter(*points.T, color="k", s=14, depthshade=False, zorder=5, label="contact point")
    arrows(ax, points, normals, length, "k", 2.0, 0.25, "normal (force on B)")
    for k, (point, normal) in enumerate(zip(points, normals)):
        draw_cone(ax, point, normal, float(analyzer.mu[k]), length, first=k == 0)
        if labels:
            ax.text(
                *label_position(point, normal, points.mean(axis=0), length),
                analyzer.contact_names[k],
                fontsize=9,
                color="0.05",
                zorder=6,
                ha="center",
                va="center",
                # an opaque-ish box: the name stays readable where it meets an arrow or an edge
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="0.6", lw=0.5, alpha=0.85),
            )
    if slides is None:
        return
    sliding = [k for k, mode in enumerate(analyzer.modes) if mode is Mode.SLIDING]
    if sliding:
        arrows(ax, points[sliding], slides[sliding], length, "#0a58ca", 2.4, 0.3,
               "sliding direction (B relative to A)")


def arrows(ax, points, directions, length: float, colour: str, width: float, head: float,
           label: str) -> None:
    """Arrows of ``length`` [m] from ``points`` along unit ``directions``, shapes (k, 3)."""
    ax.quiver(*points.T, *directions.T, length=length, color=colour, lw=width,
              arrow_length_ratio=head, zorder=4, label=label)


def label_position(
    point: np.ndarray, normal: np.ndarray, centre: np.ndarray, length: float
) -> np.ndarray:
    """Where a contact's name goes: off the point, away from the contacts' centre and against the
    normal (the normal and the cone point the other way), at about half an arrow's length."""
    away = point - centre
    away = away - (away @ normal) * normal
    size = np.linalg.norm(away)
    away = away / size if size > 1e-9 else np.zeros(3)
    return point + length * (0.55 * away - 0.45 * normal)  # behind the normal's foot, off the arrows


def draw_cone(ax, point, normal, mu: float, length: float, first: bool) -> None:
    """The friction cone's rim at the normal's tip and four of its generators."""
    u = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    scale = length / np.sqrt(1.0 + mu**2)
    angles = np.linspace(0.0, 2.0 * np.pi, 41)
    rim = point + scale * (
        normal + mu * (np.outer(np.cos(angles), u) + np.outer(np.sin(angles), v))
    )
    ax.plot(*rim.T, color="0.55", lw=0.8, zorder=3, label="friction cone" if first else None)
    for i in (0, 10, 20, 30):
        ax.plot(*np.array([point, rim[i]]).T, color="0.55", lw=0.6, zorder=3)
