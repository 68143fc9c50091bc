"""``jampin sweep``: the swept parameter, the sweep, its boundaries and its report."""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from concurrent.futures import Executor
from contextlib import contextmanager
from functools import partial

import numpy as np

from .boundaries import BoundarySearch, find_boundaries
from .cli_exit import EXIT_CODES, UsageError, exit_code
from .cli_text import WIDTH, clip, header, number, wrap
from .result import JamResult
from .stability import StabilityFailure
from .executor import ProcessPool, map_chunks
from .recipes import SceneFileSweep
from .scene_file import CONFIGURATION, SceneFile
from .scene_values import check_count

CHUNK = 4096
"""Most values analysed in one batch (and sent to a worker at once)."""
from .sweep import Sweep, chunked
from .sweep_parts import Assembly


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
        parts = [float(p) for p in spec.split(":" if ":" in spec else ",")]
        if not all(math.isfinite(p) for p in parts):
            raise ValueError
        if ":" in spec:
            if len(parts) not in (2, 3) or not parts[0] < parts[1]:
                raise ValueError
            samples = int(parts[2]) if len(parts) == 3 else 50
            if samples < 2 or (len(parts) == 3 and parts[2] != samples):
                raise ValueError
        else:
            samples = len(parts)
    except ValueError:
        raise UsageError(
            f"--param {text!r}: expected {name}=LO:HI (50 samples), {name}=LO:HI:N (N >= 2 an "
            f"integer, LO < HI, all finite) or {name}=V1,V2,..."
        ) from None
    refused = check_count(samples, "samples")
    if refused:
        raise UsageError(f"--param {text!r}: {refused}")
    if ":" in spec:
        return name, np.linspace(parts[0], parts[1], samples)
    return name, np.array(parts)


def sweep_function(
    file: SceneFile, parameter: str, fixed: Mapping[str, float]
) -> SceneFileSweep:
    """``file.sweep_function`` (picklable), its errors saying at which value of ``parameter`` they arose."""
    return SceneFileSweep(file.path.resolve(), parameter, dict(fixed))


def run_sweep(
    file: SceneFile,
    parameter: str,
    s_values: np.ndarray,
    fixed: Mapping[str, float],
    progress: bool | None,
    executor: Executor | None = None,
    keep: bool = False,
) -> tuple[Sweep, SweepFailures, list[JamResult] | None, tuple[str, ...]]:
    """Analyse the scene at every value of ``parameter``, in batches of :data:`CHUNK` values.

    Returns the sweep, each value's failed condition and contacts, every
    :class:`JamResult` if ``keep`` (else None), and the position labels. With
    an ``executor`` the chunks go to its workers (the scene file is loaded and
    built once per worker) and come back in order. Memory holds the sweep's
    arrays and one chunk's results, whatever the number of values (unless ``keep``).
    """
    start = time.perf_counter()
    recipe = sweep_function(file, parameter, fixed)
    s = np.asarray(s_values, dtype=float).ravel()
    pieces = chunked(s, min(CHUNK, max(1, math.ceil(len(s) / 100))))
    assembly, failures = Assembly(s), SweepFailures()
    results: list[JamResult] | None = [] if keep else None
    first = 0
    for chunk in map_chunks(executor, partial(SceneFileSweep.chunk, recipe, keep=keep), pieces, progress=progress):
        assembly.add(first, chunk.part)
        first += len(chunk.part)
        failures.extend(chunk.failures)
        if results is not None:
            results += chunk.results
    swept = assembly.finish(Sweep, time.perf_counter() - start)
    return swept, failures, results, file.analyzer(fixed).position_labels


class SweepFailures(list):
    """Per sweep value, the failed first-order stability condition and where, or None.

    Equal failures are one shared object, so a long sweep costs a reference per value.
    """

    def __init__(self) -> None:
        super().__init__()
        self._shared: dict[tuple[int, tuple[str, ...]], StabilityFailure] = {}

    def extend(self, failures: Iterable[StabilityFailure | None]) -> None:
        shared = self._shared
        super().extend(
            None if f is None else shared.setdefault((f.condition, f.where), f) for f in failures
        )


@contextmanager
def sweep_executor(workers: int | None, scheduler: str | None) -> Iterator[Executor | None]:
    """The executor of ``--workers N`` (a renewable process pool) or ``--scheduler ADDRESS``
    (Dask), shut down (and the Dask client closed) on exit; None for neither."""
    if workers is not None:
        if workers < 1:
            raise UsageError(f"--workers {workers}: must be at least 1")
        with ProcessPool(workers) as pool:
            yield pool
        return
    if scheduler is None:
        yield None
        return
    try:
        import distributed
    except ImportError:
        raise UsageError(
            "--scheduler needs Dask's distributed scheduler: pip install 'jampin[distributed]'"
        ) from None
    try:
        client = distributed.Client(scheduler, timeout=10)
    except (OSError, ValueError, TypeError) as error:
        raise UsageError(f"--scheduler {scheduler}: cannot connect ({error})") from None
    with client, client.get_executor() as executor:
        yield executor


def boundary_search(
    file: SceneFile,
    parameter: str,
    s_values: np.ndarray,
    fixed: Mapping[str, float],
    swept: Sweep | None = None,
) -> BoundarySearch | None:
    """Where the verdict or the failed stability condition changes, each to within 1e-9.

    Only for a parameter swept over an interval (not a list of values or of
    configurations); ``jampin.find_boundaries`` starts from the same samples,
    reusing ``swept`` when it is their sweep. Its budget follows the number of
    brackets; should it still run out, a line on stderr says so and None is returned.
    """
    if parameter == CONFIGURATION or len(s_values) < 2:
        return None
    if not np.allclose(np.diff(s_values), s_values[1] - s_values[0], rtol=1e-9, atol=0.0):
        return None
    analyze = sweep_function(file, parameter, fixed)
    lo, hi, samples = float(s_values[0]), float(s_values[-1]), len(s_values)
    if swept is not None and not np.array_equal(swept.s, np.linspace(lo, hi, samples)):
        swept = None
    try:
        return find_boundaries(
            analyze, lo, hi, tol=1e-9, samples=samples, initial=swept,
            analyze_many=lambda values: analyze.chunk(np.array(values), keep=True).results,
        )
    except RuntimeError as error:  # the evaluation budget: report, keep the sweep
        print(f"jampin: boundaries not refined: {error}", file=sys.stderr)
        return None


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
    swept: Sweep,
    failures: Sequence[StabilityFailure | None],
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
    if show_all or len(swept.s) <= 60:
        lines += [""] + sweep_table(parameter, swept, failures, position_labels)
    else:
        lines += [
            "",
            f"({len(swept.s)} samples: per-sample table with --all, or in --out DIR as CSV)",
        ]
    lines += ["", "verdicts along the sweep"] + intervals(parameter, swept, failures)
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


def intervals(
    parameter: str, result: Sweep, failures: Sequence[StabilityFailure | None]
) -> list[str]:
    """Runs of equal verdicts along the sweep, with where a not-stable run first fails."""
    codes = result.verdict_codes
    ends = np.append(np.flatnonzero(codes[1:] != codes[:-1]) + 1, len(codes)).tolist()
    lines, start = [], 0
    for i in ends:
        lo, hi = result.s[start], result.s[i - 1]
        span = f"{parameter} = {lo:.6g}" if i - 1 == start else f"{lo:.6g} <= {parameter} <= {hi:.6g}"
        lines.append(f"  {result.verdicts[start].value:<13}{span}  ({i - start} samples)")
        failed = {id(f): f for f in failures[start:i] if f is not None}.values()  # often shared
        if failed:
            conditions = sorted({f.condition for f in failed})
            where = sorted({w for f in failed for w in f.where})
            text = f"condition {', '.join(map(str, conditions))} fails at {', '.join(where)}"
            lines += [f"{'':15}{part}" for part in wrap(text, WIDTH - 15)]
        start = i
    return lines
