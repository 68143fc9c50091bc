"""A streamed sweep: the same table, boundaries and report as the assembled one, in bounded memory."""

from __future__ import annotations

import io

import numpy as np
import pytest

from jampin.cli.sweep import stream_sweep, sweep_function
from jampin.files.scene_file import bundled_files, load
from jampin.files.sweep_csv import SweepTable, sweep_blocks
from jampin.plan.boundaries import find_boundaries
from jampin.plan.boundary_scan import SampleScan
from jampin.plan.signal_spill import SignalSpill, median_magnitude


@pytest.fixture(scope="module")
def block_in_palm():
    return load(bundled_files()["block_in_palm"])


@pytest.mark.parametrize(
    "values",
    [[0.75, 0.75, 0.8, 0.3, 0.75, 1.2], [0.75, 0.75], [0.3, 0.75, 0.9]],
    ids=["matrix-after-two-chunks", "no-matrix-at-all", "matrix-first"],
)
def test_a_streamed_table_is_the_assembled_ones_text(block_in_palm, tmp_path, values) -> None:
    """x = 3/4 fails condition 2 (no jamming matrix): chunks before the first matrix wait
    in a temporary file; the text is still that of the assembled sweep, and no file stays."""
    text = io.StringIO()
    labels = block_in_palm.analyzer({}).position_labels
    table = SweepTable(text, "x", lambda: labels, len(values))
    done = stream_sweep(block_in_palm, "x", np.array(values), {}, False, assemble=True,
                        consumers=[table], folder=tmp_path)
    assert text.getvalue() == "".join(sweep_blocks(done.swept, "x", labels))
    assert done.swept.jamming_matrices.shape[1] == (0 if values == [0.75, 0.75] else 1)
    assert list(tmp_path.iterdir()) == []
    assert done.summary.n == len(values)
    assert done.summary.changes() == done.swept.changes()


@pytest.fixture(scope="module")
def swept(block_in_palm):
    return stream_sweep(block_in_palm, "x", np.linspace(0.05, 1.5, 1000), {}, False, assemble=True).swept


@pytest.fixture(scope="module")
def dipping():
    """A sweep with near-zero dips (over the configurations of a bundled scene)."""
    file = load(bundled_files()["panda_face_push"])
    return stream_sweep(file, file.sweep.parameter, file.sweep.values, {}, False, assemble=True).swept


@pytest.mark.parametrize("size", [1, 2, 3, 7, 4096])
@pytest.mark.parametrize("which", ["brackets", "dips"])
def test_the_scan_of_blocks_is_that_of_the_arrays_whatever_the_block_size(swept, dipping, which, size) -> None:
    swept = swept if which == "brackets" else dipping
    whole = SampleScan.of_sweep(swept, refine=True)
    scan = SampleScan(refine=True)
    scan.start(swept.layout())
    for block in swept.blocks(size):
        scan.add(block)
    try:
        assert len(whole.pairs if which == "brackets" else whole.dips) > 0
        assert np.array_equal(scan.pairs, whole.pairs) and scan.dips == whole.dips
        assert scan.kept() == whole.kept() and scan.labels == whole.labels
        for k in scan.kept():
            a, b = scan.probe(k), whole.probe(k)
            assert (a.s, a.state, a.statics_condition) == (b.s, b.state, b.statics_condition)
            assert np.array_equal(a.signals, b.signals, equal_nan=True)
        for k in range(len(scan.labels)):
            column = np.concatenate([swept.jamming_matrices.reshape(len(swept.s), -1), swept.intensities], axis=1)[:, k]
            magnitude = np.abs(np.append(column, [-2.5, np.nan]))
            want = float(np.median(magnitude[np.isfinite(magnitude)]))
            assert scan.typical(k, [-2.5, np.nan]) == whole.typical(k, [-2.5, np.nan]) == want
    finally:
        scan.close()
        whole.close()


def test_boundaries_from_the_streamed_scan_are_those_from_the_sweep(block_in_palm, swept) -> None:
    scan = SampleScan(refine=True)
    analyze = sweep_function(block_in_palm, "x", {})
    try:
        stream_sweep(block_in_palm, "x", swept.s, {}, False, consumers=[scan])
        streamed = find_boundaries(analyze, 0.05, 1.5, tol=1e-9, samples=1000, initial=scan)
    finally:
        scan.close()
    assembled = find_boundaries(analyze, 0.05, 1.5, tol=1e-9, samples=1000, initial=swept)
    assert len(streamed.boundaries) == 1
    assert streamed.boundaries == assembled.boundaries
    assert streamed.sign_changes == assembled.sign_changes
    assert streamed.evaluations == assembled.evaluations
    assert streamed.regions() == assembled.regions()


def test_the_median_magnitude_is_numpys_median_in_bounded_memory() -> None:
    rng = np.random.default_rng(3)
    cases = [rng.standard_normal(200_000) * 1e-200, np.round(rng.standard_normal(100_001), 1),
             np.array([np.nan, np.inf, -0.0, 0.0, 3.0, -3.0]), np.array([np.nan]),
             rng.integers(-3, 3, 70_000).astype(float)]
    for values in cases:
        magnitude = np.abs(values)[np.isfinite(values)]
        want = float(np.median(magnitude)) if magnitude.size else 0.0
        assert median_magnitude(lambda: (values[i : i + 999] for i in range(0, len(values), 999))) == want


def test_a_signal_spill_reads_back_columns_and_leaves_no_file(tmp_path) -> None:
    values = np.arange(30.0).reshape(10, 3)
    with SignalSpill(tmp_path) as spill:
        spill.append(values[:4])
        spill.append(values[4:])
        assert np.array_equal(np.concatenate(list(spill.column(2))), values[:, 2])
        assert len(list(tmp_path.iterdir())) == 1
    assert list(tmp_path.iterdir()) == []


def test_an_error_mid_sweep_leaves_no_table_and_no_temporary_file(tmp_path, capsys) -> None:
    """peg_in_hole's plan divides by zero at phi = 0, the third of five samples: by then the
    table, the waiting chunks and the scan's signals have files; none stays."""
    from jampin.cli.main import main

    out = tmp_path / "out"
    code = main(["sweep", "peg_in_hole", "--param", "phi=-0.1:0.1:5", "--out", str(out), "--no-progress"])
    assert code == 2 and "divides by zero" in capsys.readouterr().err
    assert [p.name for p in out.iterdir()] == ["peg_in_hole_sweep.manifest.json"]
