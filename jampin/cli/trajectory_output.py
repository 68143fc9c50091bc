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


SHOWN = 10  # entries drawn in colour and named; further used entries are thin grey lines


def proof_entries(report: TrajectoryReport) -> dict[str, np.ndarray]:
    """How much each ``X E_J M`` entry weighs in the proof at each time, by ``"row/column"`` label.

    A certificate λ (jamming impossible) uses the entries of the rows it weighs (λ_j > 0), a
    witness c (jamming possible) the entries of the columns it uses (c_k ≠ 0); the weight of an
    entry is ``|value| · λ_j`` or ``|value| · |c_k| / max |c|``. Zero where the proof does not
    use the entry, and at times with no proof (undetermined, not-stable). Shape (N,) each, the
    labels of :meth:`TrajectoryReport.matrix_entries`.
    """
    weights: dict[str, np.ndarray] = {label: np.zeros(len(report.samples)) for label in report.matrix_entries()}
    for k, ((batch, i), verdict) in enumerate(zip(report.samples, report.verdicts)):
        matrix = batch.jamming_matrix(i)
        if matrix is None or verdict not in (Verdict.POSSIBLE, Verdict.IMPOSSIBLE):
            continue
        values = np.abs(np.nan_to_num(np.asarray(matrix.values, dtype=float)))
        if verdict is Verdict.POSSIBLE:
            c = np.abs(np.nan_to_num(batch.witness[i]))
            scale = c / c.max() if c.max() > 0 else c
            used = values * scale[None, :]
        else:
            lam = np.nan_to_num(batch.certificate[i][batch.jammed[i]])
            scale = lam / lam.sum() if lam.sum() > 0 else lam
            used = values * scale[:, None]
        used[used < 1e-9 * max(used.max(), 1e-300)] = 0.0
        for r, row in enumerate(matrix.rows):
            for c_, column in enumerate(matrix.columns):
                weights[f"{row}/{column}"][k] = used[r, c_]
    return weights


def plot_trajectory(report: TrajectoryReport, path: str | Path, title: str = "") -> Path:
    """Verdict, jam margin and the jamming-matrix entries that decide it over time, as a PNG.

    The background of every panel is shaded by the verdict intervals (the
    colours of :mod:`jampin.plots.plan_plots`); a dashed line marks ``first_unsafe``.
    The third panel draws only the ``X E_J M`` entries that some certificate or witness
    along the trajectory uses (:func:`proof_entries`; all entries if no time has a proof):
    the :data:`SHOWN` that weigh most in colour, each with its own colour and line style and
    named in the legend, further used entries thin and grey; a note says how many entries
    no proof uses and are not drawn. The CSV (:func:`write_report_csv`) has every entry.
    """
    from jampin.plots.plan_plots import COLOURS, _pyplot, save_png

    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(10, 6.4), sharex=True, height_ratios=(1, 2, 3))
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
    weights = proof_entries(report)
    weight = {label: float(w.max()) for label, w in weights.items()}
    used = [label for label in entries if weight[label] > 0.0]
    unused = len(entries) - len(used)
    if not used:  # no proof anywhere: rank every entry by its size
        used, unused = list(entries), 0
        weight = {label: float(np.nanmax(np.abs(v), initial=0.0)) for label, v in entries.items()}
    used.sort(key=lambda label: -weight[label])  # stable: ties keep the matrix's order
    named, rest = used[:SHOWN], used[SHOWN:]
    drawn = np.abs(np.concatenate([entries[label][np.isfinite(entries[label])] for label in used] or [np.zeros(0)]))
    for n, label in enumerate(rest):
        axes[2].plot(t, entries[label], lw=0.7, color="0.55", alpha=0.8,
                     label=f"{len(rest)} more used entries" if n == 0 else None)
    styles = ("-", "--", "-.", ":")
    for n, label in enumerate(named):  # SHOWN ≤ 10 colours: none repeats
        axes[2].plot(t, entries[label], lw=1.6, color=f"C{n % 10}", ls=styles[n % len(styles)], label=label)
    if drawn.size:
        limit = float(max(np.percentile(drawn, 95), 1e-9)) * 1.2
        axes[2].set_ylim(-limit, limit)
    axes[2].axhline(0.0, color="k", lw=0.5)
    axes[2].set_ylabel("X E_J M entries\nused by the proof")
    axes[2].set_xlabel("t [s]")
    if unused:
        axes[2].text(0.0, 1.02, f"{unused} of {len(entries)} entries used by no certificate "
                     "or witness: not drawn (all in the CSV)", transform=axes[2].transAxes, fontsize=8,
                     va="bottom")
    if used:
        axes[2].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    fig.tight_layout()
    save_png(plt, fig, Path(path))  # atomic: jampin.files.output_files
    return Path(path)
