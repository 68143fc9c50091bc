"""The report ``jampin sweep`` prints: the sweep's verdicts, its table and its boundaries."""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from jampin.analysis.stability import StabilityFailure
from jampin.cli.exit_codes import EXIT_CODES, exit_code
from jampin.cli.sweep import TABLE_SAMPLES, SweepRun
from jampin.cli.text import WIDTH, clip, header, number, wrap
from jampin.files.scene_file import CONFIGURATION, SceneFile
from jampin.plan.boundaries import BoundarySearch
from jampin.plan.sweep import Sweep
from jampin.plan.sweep_stream import SweepSummary


def boundary_lines(parameter: str, search: BoundarySearch) -> list[str]:
    """The refined boundaries, one per line (wrapped at 80 columns)."""
    lines = [
        f"boundaries, each to within {search.tol:g} ({search.evaluations} analyses, {search.seconds:.2f} s)"
    ]
    if not search.boundaries:
        lines.append("  none")
    for boundary in search:
        text = (
            f"{parameter} = {boundary.s:.10g}: {boundary.left_state} -> {boundary.right_state} "
            f"({boundary.cause}{': ' + ', '.join(boundary.signals) if boundary.signals else ''})"
        )
        lines += [
            f"  {part}" if i == 0 else f"      {part}"
            for i, part in enumerate(wrap(text, WIDTH - 6))
        ]
    return lines


def sweep_report(
    file: SceneFile,
    parameter: str,
    done: SweepRun,
    fixed: Mapping[str, float],
    show_all: bool = False,
    search: BoundarySearch | None = None,
    exit_line: bool = True,
) -> list[str]:
    """The lines ``jampin sweep`` prints (the per-sample table needs ``done.swept``)."""
    summary = done.summary
    lines = header(file, fixed, skip=parameter)
    lines.append(
        f"sweep       {parameter} from {summary.runs[0].lo:.6g} to {summary.runs[-1].hi:.6g}, "
        f"{summary.n} samples, {summary.seconds:.2f} s"
    )
    if show_all or summary.n <= TABLE_SAMPLES:
        lines += [""] + sweep_table(parameter, done.swept, done.failures, done.position_labels)
    else:
        lines += [
            "",
            f"({summary.n} samples: per-sample table with --all, or in --out DIR as CSV)",
        ]
    lines += ["", "verdicts along the sweep"] + intervals(parameter, summary)
    for left, right, before, after in summary.changes():
        lines.append(
            f"  changes from {before.value} to {after.value} between {parameter} = {left:.6g} and {right:.6g}"
        )
    if search is not None:
        lines += boundary_lines(parameter, search)
    code = exit_code(summary.verdicts)
    if exit_line:
        lines += [
            f"exit code   {code}: {part}" if i == 0 else f"{'':15}{part}"
            for i, part in enumerate(wrap(EXIT_CODES[code], WIDTH - 15))
        ]
    return lines


def sweep_table(
    parameter: str,
    result: Sweep,
    failures: Sequence[StabilityFailure | None],
    position_labels: Sequence[str],
) -> list[str]:
    """One line per sample, at most 80 columns, with a legend.

    Columns: s; verdict; margin (or the failed first-order stability condition);
    τ_II if at most 2 coordinates; the entries of X E_J M if at most 4 (else the
    largest); where a not-stable sample fails.
    """
    matrices = result.jamming_matrices
    entries = [(r, c) for r in range(matrices.shape[1]) for c in range(matrices.shape[2])]
    efforts = list(range(result.position_efforts.shape[1])) if len(position_labels) <= 2 else []
    name = "config #" if parameter == CONFIGURATION else parameter
    head = f"{clip(name, 9):>9}  {'verdict':<13}{'margin':>8}"
    head += "".join(f"{'tau' + (str(k + 1) if len(efforts) > 1 else ''):>10}" for k in efforts)
    show_entries = len(entries) <= 4
    head += (
        "".join(f"{'M' + str(k + 1):>9}" for k in range(len(entries)))
        if show_entries
        else f"{'max M':>9}"
    )
    lines = [head + "  where"]
    for i in range(len(result.s)):
        failure = failures[i]
        third = (
            f"{'cond ' + str(failure.condition):>8}" if failure else number(result.margins[i], 8, 3)
        )
        line = f"{number(result.s[i], 9, 5)}  {result.verdicts[i].value:<13}{third}"
        line += "".join(number(result.position_efforts[i, k], 10, 5) for k in efforts)
        if show_entries:
            line += "".join(number(matrices[i, r, c], 9, 4) for r, c in entries)
        else:
            finite = matrices[i][np.isfinite(matrices[i])]
            line += number(float(finite.max()) if finite.size else np.nan, 9, 4)
        lines += where_lines(line, failure.where if failure else ())
    legend = []
    if efforts:
        legend.append(
            "tau: effort of " + ", ".join(position_labels[k] for k in efforts) + " [N or N m]"
        )
    if entries:
        rows, columns = result.matrix_rows, result.matrix_columns
        names = [f"{rows[r]}/{columns[c]}" if len(rows) > 1 else columns[c] for r, c in entries]
        legend.append(
            ("M1.. = X E_J M entries " + ", ".join(names))
            if show_entries
            else f"max M = largest entry of X E_J M ({len(rows)} x {len(columns)})"
        )
    legend.append("margin > 0: jamming possible; cond N: first-order stability condition N fails")
    return lines + [
        clip(f"  {text}", WIDTH) if len(text) < WIDTH - 2 else f"  {text}" for text in legend
    ]


def where_lines(line: str, where: Sequence[str]) -> list[str]:
    """``line`` with the contacts ``where`` after it, or on the next lines (names never cut)."""
    text = ", ".join(where)
    if not text or len(line) + 2 + len(text) <= WIDTH:
        return [f"{line}  {text}".rstrip()]
    return [line] + [f"{'    where: ' if k == 0 else ' ' * 11}{part}"
                     for k, part in enumerate(wrap(text, WIDTH - 11))]


def intervals(parameter: str, summary: SweepSummary) -> list[str]:
    """Runs of equal verdicts along the sweep, with where a not-stable run first fails."""
    lines = []
    for run in summary.runs:
        span = f"{parameter} = {run.lo:.6g}" if run.count == 1 else f"{run.lo:.6g} <= {parameter} <= {run.hi:.6g}"
        lines.append(f"  {run.verdict.value:<13}{span}  ({run.count} samples)")
        if run.conditions:
            text = f"condition {', '.join(map(str, sorted(run.conditions)))} fails at {', '.join(sorted(run.where))}"
            lines += [f"{'':15}{part}" for part in wrap(text, WIDTH - 15)]
    return lines
