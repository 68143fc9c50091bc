"""The ``jampin`` command: analyse scene files from a terminal or a script.

Subcommands (``jampin --help``, ``docs/cli.md``):

* ``jampin analyze SCENE``: the verdict at the scene's plan, with its proof;
* ``jampin sweep SCENE [--param NAME=LO:HI[:N]]``: verdicts along a parameter;
* ``jampin scenes [NAME]``: list the bundled scene files, or print one;
* ``jampin describe SCENE``: joints, roles, collision objects and contacts at the plan;
* ``jampin demo`` (also ``jampin`` alone): the main job on every bundled scene.

SCENE is a path to a TOML scene file or the name of a bundled one.
Exit codes (:data:`EXIT_CODES`) let scripts act on the verdict.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict
from pathlib import Path

import numpy as np

from . import __version__
from .boundaries import Boundary, BoundarySearch, find_boundaries
from .exceptions import JampinError
from .result import JamResult
from .scene_file import (
    CONFIGURATION,
    BuiltScene,
    SceneFile,
    SceneFileError,
    bundled_files,
    load,
    resolve,
)
from .scenes.scene import PlanScene
from .sweep import Sweep, sweep
from .verdict import Verdict
from .view_command import VIEW_DESCRIPTION, VIEW_HELP, command_view, view_arguments

WIDTH = 80
EXIT_IMPOSSIBLE = 0
EXIT_USAGE = 2
EXIT_POSSIBLE = 3
EXIT_UNDETERMINED = 4
EXIT_NOT_STABLE = 5
EXIT_CODES = {
    EXIT_IMPOSSIBLE: "jamming is impossible at every analysed configuration (or: command done)",
    1: "internal error (a bug: please report it with the traceback)",
    EXIT_USAGE: "usage or input error: bad arguments, or a scene file that is wrong",
    EXIT_POSSIBLE: "jamming is possible at some analysed configuration",
    EXIT_UNDETERMINED: "undetermined at some configuration (no proof either way), none possible",
    EXIT_NOT_STABLE: "not first-order stable at some configuration, none possible or undetermined",
}
VERDICT_EXIT = {
    Verdict.IMPOSSIBLE: EXIT_IMPOSSIBLE,
    Verdict.POSSIBLE: EXIT_POSSIBLE,
    Verdict.UNDETERMINED: EXIT_UNDETERMINED,
    Verdict.NOT_STABLE: EXIT_NOT_STABLE,
}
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


class UsageError(Exception):
    """A command-line argument that is wrong; the message says what would be valid."""


# -- exit codes ----------------------------------------------------------------


def exit_code(verdicts: Sequence[Verdict]) -> int:
    """The exit code for the verdicts of one command: the most serious one wins.

    Order: possible (3) > undetermined (4) > not-stable (5) > impossible (0).
    """
    for verdict in (Verdict.POSSIBLE, Verdict.UNDETERMINED, Verdict.NOT_STABLE):
        if verdict in verdicts:
            return VERDICT_EXIT[verdict]
    return EXIT_IMPOSSIBLE


# -- JSON ------------------------------------------------------------------------


def plain(value: object) -> object:
    """``value`` as JSON-ready data: arrays to lists, NaN and ±inf to None."""
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, Verdict):
        return value.value
    return value


def result_dict(result: JamResult, position_labels: Sequence[str]) -> dict[str, object]:
    """Everything in a :class:`JamResult`, as JSON-ready data (see docs/cli.md)."""
    matrix = result.jamming_matrix
    return plain(
        {
            "verdict": result.verdict,
            "verified": result.verify(),
            "failure": None if result.failure is None else asdict(result.failure),
            "margin": result.margin,
            "method": result.method,
            "solver_status": result.solver_status,
            "proof_value": result.proof_value,
            "witness": result.witness,
            "certificate": result.certificate,
            "jamming_matrix": None
            if matrix is None
            else {
                "values": matrix.values,
                "rows": matrix.rows,
                "columns": matrix.columns,
                "n_y": matrix.n_y,
                "row_scale": matrix.row_scale,
            },
            "contact_names": result.contact_names,
            "intensity_labels": result.intensity_labels,
            "intensities": result.intensities,
            "position_labels": position_labels,
            "position_efforts": result.position_efforts,
            "velocity": result.velocity,
            "sliding_directions": result.sliding_directions,
            "conditioning": asdict(result.conditioning),
            "tolerances": asdict(result.tolerances),
            "seconds": result.seconds,
        }
    )


# -- tables ----------------------------------------------------------------------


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


def matrix_table(
    values: np.ndarray, rows: Sequence[str], columns: Sequence[str], width: int = WIDTH
) -> list[str]:
    """A labelled matrix in blocks of columns that fit in ``width`` characters.

    A matrix with more columns than fit on a line and fewer rows than columns
    is printed transposed (one line per column), under a note saying so.
    """
    label = min(max([len(r) for r in rows] + [6]), 24) + 1
    wide = min(max([len(c) for c in columns] + [10]) + 2, 22)
    if len(columns) > max((width - label) // wide, 1) and len(rows) < len(columns):
        return ["(transposed: one line per column)"] + matrix_table(
            np.asarray(values).T, columns, rows, width
        )
    cell = min(max([len(c) for c in columns] + [10]) + 2, 22)
    per_block = max((width - label) // cell, 1)
    lines = []
    for start in range(0, len(columns), per_block):
        block = range(start, min(start + per_block, len(columns)))
        lines.append(
            " " * label + "".join(f" {clip(columns[j], cell - 2):>{cell - 1}}" for j in block)
        )
        for i, row in enumerate(rows):
            lines.append(
                f"{clip(row, label - 1):<{label}}"
                + "".join(" " + number(values[i, j], cell - 1, 6) for j in block)
            )
    return lines


def labelled_values(labels: Sequence[str], values: np.ndarray, width: int = WIDTH) -> list[str]:
    """``label value`` pairs, as many per line as fit in ``width`` characters."""
    cells = [f"{clip(l, 22)} {number(v, 10).strip()}" for l, v in zip(labels, values)]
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
    lines += [
        f"what next   {part}" if i == 0 else f"            {part}"
        for i, part in enumerate(wrap(ADVICE[result.verdict], WIDTH - 12))
    ]
    return lines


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


def sweep_table(
    parameter: str, result: Sweep, results: Sequence[JamResult], position_labels: Sequence[str]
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
        failure = results[i].failure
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
        where = ", ".join(failure.where) if failure else ""
        lines.append(clip(f"{line}  {where}".rstrip(), WIDTH))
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


def intervals(parameter: str, result: Sweep, results: Sequence[JamResult]) -> list[str]:
    """Runs of equal verdicts along the sweep, with where a not-stable run first fails."""
    lines, start = [], 0
    for i in range(1, len(result.s) + 1):
        if i == len(result.s) or result.verdicts[i] is not result.verdicts[start]:
            lo, hi = result.s[start], result.s[i - 1]
            span = (
                f"{parameter} = {lo:.6g}"
                if i - 1 == start
                else f"{lo:.6g} <= {parameter} <= {hi:.6g}"
            )
            lines.append(f"  {result.verdicts[start].value:<13}{span}  ({i - start} samples)")
            failures = [r.failure for r in results[start:i] if r.failure is not None]
            if failures:
                conditions = sorted({f.condition for f in failures})
                where = sorted({w for f in failures for w in f.where})
                text = f"condition {', '.join(map(str, conditions))} fails at {', '.join(where)}"
                lines += [f"{'':15}{part}" for part in wrap(text, WIDTH - 15)]
            start = i
    return lines


# -- commands --------------------------------------------------------------------


def parse_assignments(items: Sequence[str] | None, option: str) -> dict[str, float]:
    """``NAME=VALUE`` strings as a dict of floats."""
    values = {}
    for item in items or ():
        name, sep, text = item.partition("=")
        try:
            values[name.strip()] = float(text)
        except ValueError:
            sep = ""
        if not sep or not name.strip():
            raise UsageError(f"{option} {item!r}: expected NAME=NUMBER, e.g. {option} mu=0.3")
    return values


def parse_param(text: str, file: SceneFile) -> tuple[str, np.ndarray]:
    """``--param`` as (name, values): ``NAME=LO:HI[:N]``, ``NAME=V1,V2,...`` or ``NAME``."""
    name, sep, spec = text.partition("=")
    name = name.strip()
    choices = sorted(file.parameters) + (
        [CONFIGURATION] if file.sweep and file.sweep.parameter == CONFIGURATION else []
    )
    if name not in choices:
        raise UsageError(
            f"--param {text!r}: {name!r} is not a parameter of {file.path}; valid: {', '.join(choices) or '(none: add [parameters])'}"
        )
    if not sep:
        if file.sweep is not None and file.sweep.parameter == name:
            return name, file.sweep.values
        raise UsageError(
            f"--param {text!r}: give values, e.g. --param {name}=0.1:1.0:50 or --param {name}=0.1,0.2,0.3"
        )
    try:
        if ":" in spec:
            parts = [float(p) for p in spec.split(":")]
            if len(parts) not in (2, 3) or not parts[0] < parts[1]:
                raise ValueError
            samples = int(parts[2]) if len(parts) == 3 else 50
            if samples < 2 or (len(parts) == 3 and parts[2] != samples):
                raise ValueError
            return name, np.linspace(parts[0], parts[1], samples)
        return name, np.array([float(p) for p in spec.split(",")])
    except ValueError:
        raise UsageError(
            f"--param {text!r}: expected {name}=LO:HI (50 samples), {name}=LO:HI:N (N >= 2 an "
            f"integer, LO < HI) or {name}=V1,V2,..."
        ) from None


def header(file: SceneFile, values: Mapping[str, float], skip: str | None = None) -> list[str]:
    """Scene name, description, file and parameter values."""
    lines = [f"scene       {file.name}"]
    lines += [f"            {part}" for part in wrap(file.description, WIDTH - 12)]
    lines.append(f"file        {clip(str(file.path), WIDTH - 12)}")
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


def command_analyze(args: argparse.Namespace) -> int:
    """``jampin analyze SCENE``."""
    file = load(resolve(args.scene))
    values = file.values(parse_assignments(args.set, "--set"))
    built = file.build(values)
    analyzer = built.analyzer
    result = file.analyze_plan(built, file.plan(built, values))
    code = exit_code([result.verdict])
    if args.json:
        print(
            json.dumps(
                {
                    "jampin": __version__,
                    "scene": file.name,
                    "file": str(file.path),
                    "parameters": values,
                    "exit_code": code,
                    "result": result_dict(result, analyzer.position_labels),
                },
                indent=1,
            )
        )
    else:
        emit(header(file, values) + result_report(result, analyzer.position_labels))
    if args.friction:
        mu = ", ".join(f"{n} {m:g}" for n, m in zip(analyzer.contact_names, analyzer.mu))
        lines = ["critical friction scale k (every mu times k; nominal mu:"] + [
            f"  {part}" for part in wrap(mu + ")", WIDTH - 2)
        ]
        stream = sys.stderr if args.json else sys.stdout
        stream.write(
            "\n".join(lines + friction_lines(built, file.plan(built, values), "at the plan")) + "\n"
        )
    if args.out:
        written = write_scene_picture(file, built, values, Path(args.out))
        if written is not None:
            print(f"wrote {written}", file=sys.stderr)
    return code


def sweep_function(
    file: SceneFile, parameter: str, fixed: Mapping[str, float]
) -> Callable[[float], JamResult]:
    """``file.sweep_function``, its errors saying at which value of ``parameter`` they arose."""
    analyze = file.sweep_function(parameter, fixed)

    def at(s: float) -> JamResult:
        try:
            return analyze(s)
        except SceneFileError as error:
            message = f"at {parameter} = {s:.9g}: {error.message}"
            raise SceneFileError(error.file, error.key, message) from None

    return at


def boundary_search(
    file: SceneFile, parameter: str, s_values: np.ndarray, fixed: Mapping[str, float]
) -> BoundarySearch | None:
    """Where the verdict or the failed stability condition changes, each to within 1e-9.

    Only for a parameter swept over an interval (not a list of values or of
    configurations); ``jampin.find_boundaries`` starts from the same samples.
    """
    if parameter == CONFIGURATION or len(s_values) < 2:
        return None
    if not np.allclose(np.diff(s_values), s_values[1] - s_values[0], rtol=1e-9, atol=0.0):
        return None
    analyze = sweep_function(file, parameter, fixed)
    return find_boundaries(
        analyze, float(s_values[0]), float(s_values[-1]), tol=1e-9, samples=len(s_values)
    )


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


def friction_lines(built: BuiltScene, point, label: str) -> list[str]:
    """The critical friction scale k at one plan point (every μ times k, k in [0.01, 4])."""
    from .friction import critical_friction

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


def boundary_dict(boundary: Boundary) -> dict[str, object]:
    """A refined boundary as JSON-ready data."""
    return {
        "s": boundary.s,
        "lo": boundary.lo,
        "hi": boundary.hi,
        "from": boundary.left.value,
        "to": boundary.right.value,
        "from_condition": boundary.left_state.condition,
        "to_condition": boundary.right_state.condition,
        "cause": boundary.cause,
        "signals": list(boundary.signals),
    }


def run_sweep(
    file: SceneFile,
    parameter: str,
    s_values: np.ndarray,
    fixed: Mapping[str, float],
    progress: bool | None,
) -> tuple[Sweep, list[JamResult], tuple[str, ...]]:
    """Analyse the scene at every value of ``parameter``; keep every result."""
    analyze = sweep_function(file, parameter, fixed)
    results: list[JamResult] = []

    def record(s: float) -> JamResult:
        result = analyze(s)
        results.append(result)
        return result

    swept = sweep(record, s_values, progress=progress)
    return swept, results, file.analyzer(fixed).position_labels


def command_sweep(args: argparse.Namespace) -> int:
    """``jampin sweep SCENE [--param ...]``."""
    file = load(resolve(args.scene))
    fixed = file.values(parse_assignments(args.set, "--set"))
    if args.param:
        parameter, s_values = parse_param(args.param, file)
    elif file.sweep is not None:
        parameter, s_values = file.sweep.parameter, file.sweep.values
    else:
        raise UsageError(
            f"{file.path} has no [sweep] section: give --param NAME=LO:HI[:N]; parameters: "
            f"{', '.join(sorted(file.parameters)) or '(none)'}"
        )
    if parameter in fixed and args.set and parameter in parse_assignments(args.set, "--set"):
        raise UsageError(f"--set {parameter}=... and a sweep over {parameter}: choose one")
    progress = False if args.no_progress else None
    swept, results, labels = run_sweep(file, parameter, s_values, fixed, progress)
    search = boundary_search(file, parameter, s_values, fixed)
    code = exit_code(swept.verdicts)
    if args.json:
        print(
            json.dumps(
                plain(
                    {
                        "jampin": __version__,
                        "scene": file.name,
                        "file": str(file.path),
                        "parameter": parameter,
                        "values": swept.s,
                        "fixed": {k: v for k, v in fixed.items() if k != parameter},
                        "verdicts": list(swept.verdicts),
                        "margins": swept.margins,
                        "changes": [
                            {"between": [a, b], "from": f, "to": t}
                            for a, b, f, t in swept.changes()
                        ],
                        "boundaries": None
                        if search is None
                        else [boundary_dict(b) for b in search],
                        "exit_code": code,
                        "seconds": swept.seconds,
                        "results": [result_dict(r, labels) for r in results],
                    }
                ),
                indent=1,
            )
        )
    else:
        emit(sweep_report(file, parameter, swept, results, labels, fixed, args.all, search))
    if args.out:
        written = write_sweep_files(file, parameter, swept, labels, Path(args.out), fixed)
        for path in written:
            print(f"wrote {path}", file=sys.stderr)
        if not any(path.suffix == ".png" for path in written):
            print(f"no picture: {parameter} is not a plan parameter swept over an interval", file=sys.stderr)
    return code


def sweep_report(
    file: SceneFile,
    parameter: str,
    swept: Sweep,
    results: Sequence[JamResult],
    position_labels: Sequence[str],
    fixed: Mapping[str, float],
    show_all: bool = False,
    search: BoundarySearch | None = None,
    exit_line: bool = True,
) -> list[str]:
    """The lines ``jampin sweep`` prints."""
    lines = header(file, fixed, skip=parameter)
    lines.append(
        f"sweep       {parameter} from {swept.s[0]:.6g} to {swept.s[-1]:.6g}, {len(swept.s)} samples, "
        f"{swept.seconds:.2f} s"
    )
    table = sweep_table(parameter, swept, results, position_labels)
    if show_all or len(swept.s) <= 60:
        lines += [""] + table
    else:
        lines += [
            "",
            f"({len(swept.s)} samples: per-sample table with --all, or in --out DIR as CSV)",
        ]
    lines += ["", "verdicts along the sweep"] + intervals(parameter, swept, results)
    for left, right, before, after in swept.changes():
        lines.append(
            f"  changes from {before.value} to {after.value} between {parameter} = {left:.6g} and {right:.6g}"
        )
    if search is not None:
        lines += boundary_lines(parameter, search)
    code = exit_code(swept.verdicts)
    if exit_line:
        lines += [
            f"exit code   {code}: {part}" if i == 0 else f"{'':15}{part}"
            for i, part in enumerate(wrap(EXIT_CODES[code], WIDTH - 15))
        ]
    return lines


def write_sweep_files(
    file: SceneFile,
    parameter: str,
    swept: Sweep,
    labels: Sequence[str],
    folder: Path,
    fixed: Mapping[str, float],
) -> list[Path]:
    """Write ``<scene>_sweep.csv`` (one row per sample) and the sweep's plot into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{file.name}_sweep.csv"
    entries = [
        (r, c) for r in range(len(swept.matrix_rows)) for c in range(len(swept.matrix_columns))
    ]
    with path.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(
            [parameter, "verdict", "margin", "failed_condition", "statics_condition"]
            + [f"c:{l}" for l in swept.intensity_labels]
            + [f"tau:{l}" for l in labels]
            + [f"XEJM:{swept.matrix_rows[r]}:{swept.matrix_columns[c]}" for r, c in entries]
        )
        for i in range(len(swept.s)):
            writer.writerow(
                [
                    repr(float(swept.s[i])),
                    swept.verdicts[i].value,
                    swept.margins[i],
                    swept.failed_condition[i],
                    swept.statics_condition[i],
                ]
                + list(swept.intensities[i])
                + list(swept.position_efforts[i])
                + [swept.jamming_matrices[i, r, c] for r, c in entries]
            )
    written = [path]
    picture = write_sweep_picture(file, parameter, swept, folder, fixed)
    if picture is not None:
        written.append(picture)
    return written


def plan_scene(
    file: SceneFile, parameter: str, fixed: Mapping[str, float], s_range: tuple[float, float]
) -> PlanScene:
    """The scene file as a :class:`PlanScene` along ``parameter`` (a plan parameter: one analyzer)."""
    built = file.build(fixed)
    return PlanScene(
        file.name,
        built.analyzer,
        parameter,
        lambda s: file.plan(built, {**fixed, parameter: s}),
        s_range,
        file.description,
    )


def write_sweep_picture(
    file: SceneFile, parameter: str, swept: Sweep, folder: Path, fixed: Mapping[str, float]
) -> Path | None:
    """``<scene>_sweep.png``: the jamming-matrix elements along the sweep (:mod:`jampin.plots`).

    Written for a plan parameter swept over an interval; a parameter that
    changes the model (μ, sizes) or a list of configurations gets no picture.
    """
    from .plots import plot_jamming_matrix

    file.build(fixed)
    if parameter == CONFIGURATION or parameter in file.model_parameters or len(swept.s) < 2:
        return None
    scene = plan_scene(file, parameter, fixed, (float(swept.s[0]), float(swept.s[-1])))
    mu = np.unique(scene.analyzer.mu)
    path = folder / f"{file.name}_sweep.png"
    title = f"{file.name}: X E_J M along {parameter}" + (
        "" if len(mu) == 1 else f" (mu {', '.join(f'{m:g}' for m in scene.analyzer.mu)})"
    )
    plot_jamming_matrix(
        lambda _: scene, [float(mu[0])], path, samples=max(len(swept.s), 200), title=title
    )
    return path


def write_scene_picture(
    file: SceneFile, built: BuiltScene, values: Mapping[str, float], folder: Path
) -> Path | None:
    """``<scene>.png``: a planar scene at its plan, drawn by :func:`jampin.plots.draw_planar_scene`."""
    from .plots import draw_planar_scene

    if not built.analyzer.planar:
        print("no picture: jampin draws planar scenes only", file=sys.stderr)
        return None
    folder.mkdir(parents=True, exist_ok=True)
    scene = PlanScene(
        file.name,
        built.analyzer,
        "s",
        lambda s: file.plan(built, values),
        (0.0, 1.0),
        file.description,
    )
    path = folder / f"{file.name}.png"
    swept = file.sweep.parameter if file.sweep is not None else None
    at = f" at {swept} = {values[swept]:.4g}" if swept in values else ""
    draw_planar_scene(scene, 0.0, path, title=f"{file.name}{at} (contacts only)")
    return path


def describe_lines(file: SceneFile, built: BuiltScene, values: Mapping[str, float]) -> list[str]:
    """What a scene file builds: joints and their roles, collision objects, contacts at the plan."""
    import pinocchio as pin

    analyzer, robot = built.analyzer, built.robot
    model = analyzer.model
    data = model.createData()
    point = file.plan(built, values)
    pin.forwardKinematics(model, data, point.q)
    roles = analyzer.partition.joint_roles

    def vector(values: np.ndarray) -> str:
        return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"

    lines = [
        f"model       nq = {model.nq}, nv = {model.nv}, gravity {vector(model.gravity.linear)} m/s^2",
        "joints at the plan: type, role; q, and the joint origin in the world [m]",
    ]
    for j in range(1, model.njoints):
        joint, name = model.joints[j], model.names[j]
        role = roles[name].value if name in roles else "-"
        lines.append(f"  {name:<28}{joint.shortname().removeprefix('JointModel'):<14}{role}")
        lines.append(
            clip(
                f"      q {vector(point.q[joint.idx_q : joint.idx_q + joint.nq])}"
                f"  origin {vector(data.oMi[j].translation)}",
                WIDTH,
            )
        )
    lines.append("collision objects (names for [[contact_pairs]]): shape, body")
    for item in robot.geometry.geometryObjects:
        body = model.names[item.parentJoint] if item.parentJoint else "universe"
        lines.append(clip(f"  {item.name:<28}{type(item.geometry).__name__:<16}{body}", WIDTH))
    lines.append("contacts at the plan: mode, mu; point [m] and normal (force on B) in the world")
    for bound in analyzer.bound_contacts:
        try:
            points, normals = bound.locate(data)
        except JampinError as error:
            lines += [f"  {part}" for part in wrap(f"cannot locate: {error}", WIDTH - 2)]
            continue
        for k, name in enumerate(bound.names):
            lines.append(f"  {name:<28}{bound.modes[k].value:<9}mu {bound.mu[k]:g}")
            lines.append(
                clip(f"      point {vector(points[k])}  normal {vector(normals[k])}", WIDTH)
            )
    return lines


def command_describe(args: argparse.Namespace) -> int:
    """``jampin describe SCENE``: the names and places a scene file can use."""
    file = load(resolve(args.scene))
    values = file.values(parse_assignments(args.set, "--set"))
    built = file.build(values)
    emit(header(file, values) + describe_lines(file, built, values))
    return 0


def command_scenes(args: argparse.Namespace) -> int:
    """``jampin scenes [NAME]``: list the bundled scene files, or print one."""
    files = bundled_files()
    if args.name:
        if args.name not in files:
            raise UsageError(f"no bundled scene {args.name!r}; bundled: {', '.join(files)}")
        sys.stdout.write(files[args.name].read_text())
        return 0
    lines = [
        "bundled scene files: jampin analyze NAME, jampin sweep NAME;",
        "copy one to start your own: jampin scenes NAME > my_scene.toml",
    ]
    width = max(len(name) for name in files) + 2
    for name, path in files.items():
        file = load(path)
        lines.append(f"  {name:<{width}}{clip(file.description, WIDTH - width - 2)}")
    lines.append(f"folder: {next(iter(files.values())).parent}" if files else "(none)")
    emit(lines)
    return 0


def command_demo(args: argparse.Namespace) -> int:
    """``jampin demo``: every bundled scene along its default sweep (the main job)."""
    written: list[Path] = []
    for k, (name, path) in enumerate(bundled_files().items()):
        file = load(path)
        fixed = file.values()
        lines = [] if k == 0 else [""]
        if file.sweep is None:
            built = file.build(fixed)
            result = file.analyze_plan(built, file.plan(built, fixed))
            emit(
                lines + header(file, fixed) + result_report(result, built.analyzer.position_labels)
            )
            continue
        parameter, s_values = file.sweep.parameter, file.sweep.values
        swept, results, labels = run_sweep(
            file, parameter, s_values, fixed, False if args.no_progress else None
        )
        search = boundary_search(file, parameter, s_values, fixed)
        lines += sweep_report(
            file, parameter, swept, results, labels, fixed, search=search, exit_line=False
        )
        built = file.build(fixed)
        if search is not None and built.analyzer.planar:
            lines.append(
                "critical friction scale k (every mu times k) at a quarter, half, three quarters:"
            )
            for fraction in (0.25, 0.5, 0.75):
                s_value = float(s_values[0] + fraction * (s_values[-1] - s_values[0]))
                point = file.plan(built, {**fixed, parameter: s_value})
                lines += friction_lines(built, point, f"{parameter} = {s_value:.6g}")
        emit(lines)
        if args.out:
            written += write_sweep_files(file, parameter, swept, labels, Path(args.out), fixed)
    if args.out:
        written += demo_pictures(Path(args.out))
        emit(["", "sweep tables (CSV) and pictures (PNG) written to", f"  {Path(args.out).resolve()}:"]
             + [f"  {path.name}" for path in written])
    return 0


def demo_pictures(folder: Path) -> list[Path]:
    """The main job's pictures: Figure 4 and a drawing for each planar scene, one per 3D scene."""
    from .plots import write_scene_images
    from .plots3d import write_3d_scene_images

    return write_scene_images(folder) + write_3d_scene_images(folder)


# -- entry point -----------------------------------------------------------------


def parser() -> argparse.ArgumentParser:
    """The argument parser of the ``jampin`` command."""
    codes = "\n".join(f"  {code}  {text}" for code, text in EXIT_CODES.items())
    main_parser = argparse.ArgumentParser(
        prog="jampin",
        description="Tell when quasistatic jamming is impossible. With no command: jampin demo.",
        epilog=f"SCENE is a TOML scene file or a bundled scene name (jampin scenes).\nexit codes:\n{codes}",
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    main_parser.add_argument("--version", action="version", version=f"jampin {__version__}")
    commands = main_parser.add_subparsers(dest="command", metavar="COMMAND")

    def scene_command(name: str, text: str) -> argparse.ArgumentParser:
        sub = commands.add_parser(
            name,
            help=text,
            description=text,
            epilog=f"exit codes:\n{codes}",
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        sub.add_argument("scene", metavar="SCENE", help="scene file (.toml) or bundled scene name")
        sub.add_argument(
            "--set",
            action="append",
            metavar="NAME=VALUE",
            help="set a parameter of the scene file (repeatable)",
        )
        sub.add_argument("--json", action="store_true", help="print the full result as JSON")
        sub.add_argument("--out", metavar="DIR", help="write files (CSV, PNG) into DIR")
        return sub

    analyze = scene_command("analyze", "the verdict at the scene's plan, with its proof")
    analyze.add_argument(
        "--friction",
        action="store_true",
        help="also the friction scale k (all mu times k) at which the verdict changes",
    )
    analyze.set_defaults(run=command_analyze)
    sweep_parser = scene_command("sweep", "verdicts along one parameter of the scene")
    sweep_parser.add_argument(
        "--param",
        metavar="NAME=LO:HI[:N]",
        help="the parameter to sweep: NAME=LO:HI[:N] (N samples, default 50), NAME=V1,V2,... "
        "or NAME alone for the file's [sweep] values (default: the file's [sweep])",
    )
    sweep_parser.add_argument("--all", action="store_true", help="print every sample, however many")
    sweep_parser.add_argument(
        "--no-progress", action="store_true", help="no progress bar on stderr"
    )
    sweep_parser.set_defaults(run=command_sweep)
    describe = commands.add_parser(
        "describe",
        help="joints, roles, collision objects and contacts of a scene at its plan",
        description="joints (type, role, q, world position), collision objects and contact points "
        "of a scene at its plan: the names and places a scene file can use",
    )
    describe.add_argument("scene", metavar="SCENE", help="scene file (.toml) or bundled scene name")
    describe.add_argument(
        "--set", action="append", metavar="NAME=VALUE", help="set a parameter (repeatable)"
    )
    describe.set_defaults(run=command_describe)
    view_parser = commands.add_parser("view", help=VIEW_HELP, description=VIEW_DESCRIPTION)
    view_parser.add_argument("scene", metavar="SCENE", help="scene file (.toml) or bundled scene name")
    view_parser.add_argument(
        "--set", action="append", metavar="NAME=VALUE", help="set a parameter (repeatable)"
    )
    view_arguments(view_parser)
    view_parser.set_defaults(run=command_view)
    scenes = commands.add_parser("scenes", help="list the bundled scene files, or print one")
    scenes.add_argument("name", nargs="?", metavar="NAME", help="print this bundled scene file")
    scenes.set_defaults(run=command_scenes)
    demo = commands.add_parser("demo", help="the main job: every bundled scene along its sweep")
    demo.add_argument(
        "--out", metavar="DIR", default="jampin-output",
        help="write CSV and PNG files into DIR (default: ./jampin-output; '' for none)",
    )
    demo.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    demo.set_defaults(run=command_demo)
    return main_parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``jampin`` console script and ``python -m jampin``; returns the exit code."""
    arguments = parser()
    args = arguments.parse_args(argv)
    if args.command is None:
        args = arguments.parse_args(["demo", *([] if argv is None else argv)])
    try:
        return args.run(args)
    except (UsageError, SceneFileError, JampinError) as error:
        print(f"jampin: error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return EXIT_IMPOSSIBLE


if __name__ == "__main__":
    sys.exit(main())
