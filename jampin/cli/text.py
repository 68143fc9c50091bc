"""Text the ``jampin`` command prints: numbers, tables, wrapped lines, one result's report.

Every line fits in :data:`WIDTH` (80) columns.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping, Sequence

import numpy as np

from jampin.analysis.result import JamResult
from jampin.files.scene_file import BuiltScene, SceneFile
from jampin.verdict import Verdict

WIDTH = 80

ADVICE = {
    Verdict.IMPOSSIBLE: "no sliding contact can stick and jam here: the plan is safe from jamming",
    Verdict.POSSIBLE: (
        "a sliding contact may stick and jam the jammed joints: change the plan (direction, "
        "configuration), lower friction, or make more joints effort-controlled"
    ),
    Verdict.UNDETERMINED: (
        "no proof either way (near-degenerate data or solver trouble): treat as possible; "
        "move slightly along the plan or check conditioning"
    ),
    Verdict.NOT_STABLE: (
        "the plan is not first-order stable here, so the test does not apply: fix the "
        "condition named above (contact modes, roles, efforts) before asking about jamming"
    ),
}


def number(value: float | None, width: int = 10, digits: int = 4) -> str:
    """A number right-aligned in ``width`` characters ('-' for NaN or None)."""
    if value is not None and value == 0.0:
        value = 0.0  # no "-0"
    if value is None or not math.isfinite(value):
        text = "-" if value is None or math.isnan(value) else ("inf" if value > 0 else "-inf")
    else:
        text = f"{value:.{digits}g}"
        if width and len(text) > width:
            text = f"{value:.{max(digits - 3, 1)}e}"
    return f"{text:>{width}}"


def clip(text: str, width: int) -> str:
    """``text`` cut to ``width`` characters, with '~' marking a cut."""
    return text if len(text) <= width else text[: max(width - 1, 0)] + "~"


def wrap_path(path: str, width: int) -> list[str]:
    """``path`` on lines of at most ``width`` characters, broken after a '/' where it can be."""
    lines: list[str] = []
    while len(path) > width:
        cut = path.rfind("/", 0, width) + 1 or width
        lines.append(path[:cut])
        path = path[cut:]
    return lines + [path]


def wrap(text: str, width: int) -> list[str]:
    """``text`` broken at spaces into lines of at most ``width`` characters."""
    lines, line = [], ""
    for word in text.split():
        if line and len(line) + 1 + len(word) > width:
            lines.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    return lines + ([line] if line else [])


def keyed(labels: Sequence[str], width: int, prefix: str) -> tuple[list[str], list[str]]:
    """``labels`` as they fit in ``width`` characters, and the key lines for any replaced.

    If every label fits it is kept; otherwise every label becomes ``prefix`` + its
    number (``c1``, ``c2``, ...) and the key lists the full names, wrapped.
    """
    if all(len(label) <= width for label in labels):
        return list(labels), []
    short = [f"{prefix}{k + 1}" for k in range(len(labels))]
    key = ", ".join(f"{s} = {label}" for s, label in zip(short, labels))
    return short, wrap(key, WIDTH - 2)


def matrix_table(
    values: np.ndarray, rows: Sequence[str], columns: Sequence[str], width: int = WIDTH
) -> list[str]:
    """A labelled matrix in blocks of columns that fit in ``width`` characters.

    A matrix with more columns than fit on a line and fewer rows than columns
    is printed transposed (one line per column), under a note saying so. Labels
    too long for their cell are replaced by numbered keys listed below the table
    (never cut: a cut name could hide which contact it is).
    """
    label = min(max([len(r) for r in rows] + [6]), 32) + 1
    wide = min(max([len(c) for c in columns] + [10]) + 2, 22)
    if len(columns) > max((width - label) // wide, 1) and len(rows) < len(columns):
        return ["(transposed: one line per column)"] + matrix_table(
            np.asarray(values).T, columns, rows, width
        )
    row_names, row_key = keyed(rows, label - 1, "r")
    label = min(label, max(len(r) for r in row_names) + 1) if row_names else label
    cell = min(max([len(c) for c in columns] + [10]) + 2, 22)
    column_names, column_key = keyed(columns, cell - 2, "c")
    per_block = max((width - label) // cell, 1)
    lines = []
    for start in range(0, len(columns), per_block):
        block = range(start, min(start + per_block, len(columns)))
        lines.append(" " * label + "".join(f" {column_names[j]:>{cell - 1}}" for j in block))
        for i, row in enumerate(row_names):
            lines.append(
                f"{row:<{label}}" + "".join(" " + number(values[i, j], cell - 1, 6) for j in block)
            )
    return lines + [f"  {line}" for line in row_key + column_key]


def labelled_values(labels: Sequence[str], values: np.ndarray, width: int = WIDTH) -> list[str]:
    """``label value`` pairs, as many per line as fit in ``width`` characters (labels whole)."""
    cells = [f"{l} {number(v, 10).strip()}" for l, v in zip(labels, values)]
    cell = max(len(c) for c in cells) + 3
    per_line = max((width - 2) // cell, 1)
    return [
        "  " + "".join(f"{c:<{cell}}" for c in cells[i : i + per_line]).rstrip()
        for i in range(0, len(cells), per_line)
    ]


def result_report(result: JamResult, position_labels: Sequence[str]) -> list[str]:
    """The lines ``jampin analyze`` prints for one result."""
    verified = "proof verified" if result.verify() else "no proof"
    lines = [f"verdict     {result.verdict.value}  (method {result.method}, {verified})"]
    if result.failure is not None:
        failure = result.failure
        lines.append(
            f"failed      first-order stability condition {failure.condition} at {', '.join(failure.where)}"
        )
        lines += [f"            {part}" for part in wrap(failure.detail, WIDTH - 12)]
    if result.verdict in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
        lines.append(
            f"margin      {number(result.margin, 0, 6).strip()}"
            + ("  (> 0: jamming possible)" if result.verdict is Verdict.POSSIBLE else "")
        )
    if result.intensities is not None:
        lines.append("contact intensities c_A [N]")
        lines += labelled_values(result.intensity_labels, result.intensities)
        lines.append("efforts of the position-controlled joints tau_II [N or N m]")
        lines += labelled_values(position_labels, result.position_efforts)
    if result.jamming_matrix is not None:
        matrix = result.jamming_matrix
        lines.append(
            "jamming matrix X E_J M (rows: jammed joints; columns: y sideways, z into cone)"
        )
        lines += [
            "  " + line
            for line in matrix_table(matrix.values, matrix.rows, matrix.columns, WIDTH - 2)
        ]
    if result.certificate is not None:
        lines.append("certificate lambda (weights of the rows; Motzkin, checked)")
        lines += labelled_values(result.jamming_matrix.rows, result.certificate)
    if result.witness is not None:
        lines.append("witness c (a conversion that jams; c_z >= 0)")
        lines += labelled_values(result.jamming_matrix.columns, result.witness)
    lines.append(
        f"conditioning A_I {number(result.conditioning.kinematics, 0, 3).strip()}, "
        f"Phi_I {number(result.conditioning.statics, 0, 3).strip()}; {result.seconds * 1e3:.2f} ms"
    )
    if result.tolerances.changed():
        lines += [("tolerances  " if i == 0 else " " * 12) + part for i, part in enumerate(wrap(result.tolerances.describe(), WIDTH - 12))]
    if result.undeclared_touching:
        touching = "touching but not declared contacts (not analysed): " + ", ".join(result.undeclared_touching)
        lines += [("warning     " if i == 0 else " " * 12) + part for i, part in enumerate(wrap(touching, WIDTH - 12))]
    lines += [
        f"what next   {part}" if i == 0 else f"            {part}"
        for i, part in enumerate(wrap(ADVICE[result.verdict], WIDTH - 12))
    ]
    return lines


def header(file: SceneFile, values: Mapping[str, float], skip: str | None = None) -> list[str]:
    """Scene name, description, file and parameter values."""
    lines = [f"scene       {file.name}"]
    lines += [f"            {part}" for part in wrap(file.description, WIDTH - 12)]
    lines += [
        f"file        {part}" if i == 0 else f"            {part}"
        for i, part in enumerate(wrap_path(str(file.path), WIDTH - 12))
    ]
    shown = [f"{k} = {v:.6g}" for k, v in values.items() if k != skip]
    if shown:
        lines += [
            f"parameters  {part}" if i == 0 else f"            {part}"
            for i, part in enumerate(wrap(", ".join(shown), WIDTH - 12))
        ]
    return lines


def emit(lines: Sequence[str]) -> None:
    """Print lines to standard output."""
    sys.stdout.write("\n".join(lines) + "\n")


def friction_lines(built: BuiltScene, point, label: str) -> list[str]:
    """The critical friction scale k at one plan point (every μ times k, k in [0.01, 4])."""
    from jampin.plan.friction import critical_friction

    try:
        found = critical_friction(built.analyzer, point)
    except RuntimeError as error:  # the boundary search's evaluation budget
        return [f"  {label}: not found ({error})"]
    lines = [f"  {label}: {found.nominal.value} at k = 1"]
    for direction, boundary in (("lower", found.below), ("higher", found.above)):
        if boundary is None:
            lines.append(f"    {direction} friction: no change for k in [0.01, 4]")
        elif direction == "lower":
            lines.append(
                f"    {direction} friction: {boundary.left_state} for k < {boundary.s:.9g}"
            )
        else:
            lines.append(
                f"    {direction} friction: {boundary.right_state} for k > {boundary.s:.9g}"
            )
    return lines
