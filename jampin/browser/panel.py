"""The browser view's control panel: the slider, the status lines and the colour key.

Colours are RGB in 0–255: one per verdict for the contacts, black normals, blue
sliding directions. viser puts HTML (and markdown, which may hold HTML) into the
page as it is, so every string from a scene file (contact, joint, parameter,
body and file names, notes) is escaped with :func:`html.escape` here.
"""

from __future__ import annotations

from html import escape

from jampin.browser.frames import ViewFrames
from jampin.browser.scene import ViewGeometry
from jampin.verdict import Verdict

VERDICT_RGB = {
    Verdict.IMPOSSIBLE: (46, 158, 79),
    Verdict.POSSIBLE: (214, 40, 40),
    Verdict.UNDETERMINED: (230, 170, 0),
    Verdict.NOT_STABLE: (142, 68, 173),
}
NORMAL_RGB = (20, 20, 20)
SLIDE_RGB = (10, 88, 202)


def slider_for(gui, frames: ViewFrames):
    """A slider over the parameter's values when they are evenly spaced, else over positions.

    Marks: the ends and every position where the verdict changes.
    """
    shown = sorted({0, len(frames) - 1, *frames.changes()})
    if frames.even:
        step = float(frames.values[1] - frames.values[0])
        marks = tuple((float(frames.values[i]), f"{frames.values[i]:.3g}") for i in shown)
        return gui.add_slider(
            frames.parameter, min=float(frames.values[0]), max=float(frames.values[-1]),
            step=step, initial_value=float(frames.values[0]), marks=marks,
            hint="marks: the ends and where the verdict changes",
        )
    marks = tuple((i, f"{frames.values[i]:.3g}") for i in shown)
    return gui.add_slider(
        f"{frames.parameter} (#)", min=0, max=len(frames) - 1, step=1, initial_value=0,
        marks=marks, hint="position number; marks: values at the ends and where the verdict changes",
    )


def status_html(frames: ViewFrames, i: int) -> str:
    """The panel's first lines at position ``i``: value, verdict in its colour, why."""
    verdict = frames.verdicts[i]
    rgb = "rgb({}, {}, {})".format(*VERDICT_RGB[verdict])
    where = "plan" if frames.parameter == "plan" else f"{frames.parameter} = {frames.values[i]:.6g}"
    faults = [n for n, bad in zip(frames.contact_names, frames.at_fault[i]) if bad]
    fault_line = f"<br>contacts at fault (larger balls): {escape(', '.join(faults))}" if faults else ""
    return (
        f'<div style="font-size: 0.9em; line-height: 1.35; padding: 0 0.75em">{escape(where)}: '
        f'<b style="color: {rgb}">{verdict.value}</b><br>{escape(frames.notes[i])}{fault_line}</div>'
    )


def text_html(text: str) -> str:
    """``text`` (an ``explain()``, with the scene's names) as preformatted, escaped HTML."""
    return (
        '<pre style="font-size: 0.75em; line-height: 1.3; margin: 0 0.75em; overflow-x: auto">'
        f"{escape(text)}</pre>"
    )


def legend_html(geometry: ViewGeometry) -> str:
    """The colour key, and what is not drawn."""
    chips = " ".join(
        f'<span style="color: rgb({r}, {g}, {b})">&#9679;</span>&nbsp;{verdict.value}'
        for verdict, (r, g, b) in VERDICT_RGB.items()
    )
    lines = [
        f"contacts: {chips}",
        "black arrow: normal (force on B); cone: friction cone; "
        + '<span style="color: rgb(10, 88, 202)">blue arrow</span>: sliding of B relative to A',
    ]
    if geometry.visual_note and geometry.collision.ngeoms:
        lines.append(f"collision geometry shown: {escape(geometry.visual_note)}")
    elif geometry.visual_note:
        lines.append(f"links drawn as lines: {escape(geometry.visual_note)}, no collision geometry")
    if geometry.skipped:
        lines.append(f"not drawn: {escape(', '.join(geometry.skipped))}")
    return f'<div style="font-size: 0.8em; line-height: 1.35; padding: 0 0.75em">{"<br>".join(lines)}</div>'

