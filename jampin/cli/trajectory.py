"""``jampin trajectory SCENE [TRAJECTORY]``: verdict intervals along a planner's trajectory file.

The scene file gives the model, contacts, roles and the plan's ``tau`` and
``jammed``; the trajectory file (the argument, or ``[plan] trajectory``) gives
the samples (:mod:`jampin.files.trajectory_files`). The planned velocities come from
the samples (:func:`jampin.check_trajectory`). Output: the intervals on
standard output (or JSON with ``--json``); with ``--out DIR`` a CSV with one
row per sample (verdict, margin, every jamming-matrix entry) and a picture.
The exit code is that of the most serious verdict (:mod:`jampin.cli.exit_codes`).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from jampin import __version__
from jampin.cli.commands import output_run, parse_assignments
from jampin.cli.exit_codes import EXIT_CODES, UsageError, exit_code
from jampin.cli.text import WIDTH, clip, emit, header, wrap
from jampin.exceptions import InputError, JampinError
from jampin.files.output_files import output_path
from jampin.files.scene_file import load, resolve

if TYPE_CHECKING:  # the trajectory layer is imported by the command that uses it, not by jampin's start-up
    from jampin.trajectory.report import TrajectoryReport


def trajectory_arguments(sub: argparse.ArgumentParser) -> None:
    """Options of ``jampin trajectory`` (after SCENE and --set)."""
    sub.add_argument(
        "trajectory", nargs="?", metavar="TRAJECTORY",
        help="trajectory file: CSV with header t,<coordinate names> or .npz with t, q, names "
        "(default: the scene file's [plan] trajectory)",
    )
    sub.add_argument("--json", action="store_true", help="print the intervals and every sample as JSON")
    sub.add_argument("--out", metavar="DIR", help="write a CSV (one row per sample) and a PNG into DIR")


def command_trajectory(args: argparse.Namespace) -> int:
    """``jampin trajectory SCENE [TRAJECTORY]``."""
    from jampin.cli.trajectory_output import plot_trajectory, report_dict, write_report_csv
    from jampin.files.trajectory_files import load_trajectory
    from jampin.trajectory.check import check_trajectory

    file = load(resolve(args.scene))
    values = file.values(parse_assignments(args.set, "--set"))
    built = file.build(values)
    named, tau, jammed = file.trajectory_plan(built, values)
    path = Path(args.trajectory) if args.trajectory else named
    if path is None:
        raise UsageError(f"give a TRAJECTORY file: the [plan] of {file.path} names none (trajectory = \"...\")")
    samples = load_trajectory(path, built.analyzer.model)  # read once: the manifest hashes these bytes
    times, q = samples.times, samples.q
    try:
        report = check_trajectory(built.analyzer, q, times=times, tau=tau, jammed=jammed)
    except JampinError as error:  # say where: the trajectory file and the time
        notes = " ".join(getattr(error, "__notes__", []))
        raise InputError(str(path), f"{error} {notes}".strip()) from None
    code = exit_code(report.verdicts)
    if args.json:
        document = {"jampin": __version__, "scene": file.name, "file": str(file.path),
                    "trajectory": str(path), "parameters": values, "exit_code": code}
        print(json.dumps(document | report_dict(report), indent=1))
    else:
        emit(header(file, values) + report_lines(report, path, code))
    if args.out:  # names made safe (inside --out), files atomic, a manifest of the run
        folder = Path(args.out)
        details = {
            "parameters": values,
            "trajectory": {"path": str(path.resolve()), "sha256": samples.sha256},
            "exit_code": code,
        }
        with output_run(args, file.name, "_trajectory", {file.name: file.source}, details) as run:
            table = write_report_csv(report, output_path(folder, file.name, "_trajectory.csv"))
            print(f"wrote {run.add(table)}", file=sys.stderr)
            picture = output_path(folder, file.name, "_trajectory.png")
            plot_trajectory(report, picture, f"{file.name}: {path.name}")
            print(f"wrote {run.add(picture)}", file=sys.stderr)
    return code


def report_lines(report: TrajectoryReport, path: Path, code: int) -> list[str]:
    """The intervals, the first unsafe time and the exit code, for the terminal."""
    lines = [
        f"trajectory  {clip(path.name, WIDTH - 12)}",
        f"            {len(report.times)} samples, t = {report.times[0]:.6g} to {report.times[-1]:.6g} s; "
        "velocities from the samples",
        "",
        f"{'from [s]':>14} {'to [s]':>14}  verdict",
    ]
    lines += [f"{i.start:14.6g} {i.end:14.6g}  {i.verdict.value}" for i in report.intervals]
    lines.append("")
    if report.first_unsafe is None:
        lines.append("jamming is impossible at every sample")
    else:
        k = int(report.times.searchsorted(report.first_unsafe))
        after = f" (the change lies after t = {report.times[k - 1]:.6g} s)" if k else ""
        lines.append(f"first unsafe t = {report.first_unsafe:.6g} s{after}")
    lines += [
        f"exit code   {code}: {part}" if i == 0 else f"{'':15}{part}"
        for i, part in enumerate(wrap(EXIT_CODES[code], WIDTH - 15))
    ]
    return lines
