"""A :class:`jampin.TrajectoryReport` as files: a CSV table, a picture, a JSON-ready dict."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np

from jampin.files.output_files import write_text
from jampin.trajectory.report import TrajectoryReport
from jampin.verdict import Verdict


def report_table(report: TrajectoryReport) -> tuple[list[str], list[list[object]]]:
    """Header and rows: ``t, phase, verdict, failed_condition, margin, jammed, left_out`` and every
    ``X E_J M`` entry. ``jammed``: E_J's labels, space-separated; ``left_out``: ``label:reason``
    of each position-controlled coordinate not in E_J (reasons as ``JamResult.left_out``)."""
    entries = report.matrix_entries()
    header = ["t", "phase", "verdict", "failed_condition", "margin", "jammed", "left_out", *entries]
    margins, failed, jammed = report.margins, report.failed_conditions, report.jammed_joints()
    rows = [
        [float(t), int(report.phases[i]), report.verdicts[i].value, int(failed[i]), float(margins[i]),
         " ".join(jammed[i][0]), " ".join(f"{label}:{reason}" for label, reason in jammed[i][1].items()),
         *(float(values[i]) for values in entries.values())]
        for i, t in enumerate(report.times)
    ]
    return header, rows


def write_report_csv(report: TrajectoryReport, path: str | Path) -> Path:
    """Write :func:`report_table` as CSV (NaN where a field does not apply), atomically."""
    header, rows = report_table(report)
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow(header)
    writer.writerows(rows)
    return write_text(Path(path), text.getvalue())


def report_dict(report: TrajectoryReport) -> dict[str, object]:
    """The report as plain JSON types: intervals, first unsafe time and the per-point table."""
    header, rows = report_table(report)
    return {
        "source": report.source,
        "tol": report.tol,
        "first_unsafe": report.first_unsafe,
        "intervals": [
            {"start": i.start, "end": i.end, "verdict": i.verdict.value} for i in report.intervals
        ],
        "points": [
            {key: (None if isinstance(value, float) and not np.isfinite(value) else value)
             for key, value in zip(header, row)}
            for row in rows
        ],
    }


def plot_trajectory(report: TrajectoryReport, path: str | Path, title: str = "") -> Path:
    """Verdict, jam margin and jamming-matrix entries over time, one panel each, as a PNG.

    The background of every panel is shaded by the verdict intervals (the
    colours of :mod:`jampin.plots.plan_plots`); a dashed line marks ``first_unsafe``.
    """
    from jampin.plots.plan_plots import COLOURS, _pyplot, save_png

    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(8, 6.4), sharex=True, height_ratios=(1, 2, 3))
    t = report.times
    for ax in axes:
        for k, interval in enumerate(report.intervals):
            start = t[0] if k == 0 else 0.5 * (report.intervals[k - 1].end + interval.start)
            end = t[-1] if k == len(report.intervals) - 1 else 0.5 * (interval.end + report.intervals[k + 1].start)
            ax.axvspan(start, end, color=COLOURS[interval.verdict], alpha=0.7, lw=0)
        if report.first_unsafe is not None:
            ax.axvline(report.first_unsafe, color="k", ls="--", lw=1)
    order = list(Verdict)
    axes[0].step(t, [order.index(v) for v in report.verdicts], where="mid", color="k", lw=1)
    axes[0].set_yticks(range(len(order)), [v.value for v in order])
    axes[0].set_ylim(-0.5, len(order) - 0.5)
    axes[0].set_title(title or "verdict along the trajectory (dashed: first unsafe)")
    margins = report.margins
    axes[1].plot(t, np.where(np.isfinite(margins), margins, np.nan), ".-", color="C3", ms=2, lw=1)
    axes[1].set_ylabel("jam margin t*")
    entries = report.matrix_entries()
    finite = np.abs(np.concatenate([v[np.isfinite(v)] for v in entries.values()] or [np.zeros(0)]))
    for k, (label, values) in enumerate(entries.items()):
        axes[2].plot(t, values, lw=1.2, label=label if k < 12 else None)
    if finite.size:
        limit = float(max(np.percentile(finite, 95), 1e-9)) * 1.2
        axes[2].set_ylim(-limit, limit)
    axes[2].axhline(0.0, color="k", lw=0.5)
    axes[2].set_ylabel("X E_J M entries")
    axes[2].set_xlabel("t [s]")
    if entries:
        axes[2].legend(fontsize=7, ncol=3, loc="best")
    fig.tight_layout()
    save_png(plt, fig, Path(path))  # atomic: jampin.files.output_files
    return Path(path)
