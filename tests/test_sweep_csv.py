"""The sweep's CSV: the text Python's csv writer makes of its rows, written whole or not at all."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest

from jampin.cli.sweep import stream_sweep
from jampin.files.scene_file import bundled_files, load
from jampin.files.sweep_csv import sweep_blocks, sweep_header, write_sweep_table
from jampin.plan.sweep import Sweep
from jampin.verdict import Verdict


def csv_module_text(swept: Sweep, parameter: str, labels) -> str:
    """The reference: every row through ``csv.writer`` (plain Python numbers)."""
    text = io.StringIO()
    writer = csv.writer(text)
    writer.writerow(sweep_header(swept, parameter, labels))
    n = len(swept.s)
    for i in range(n):
        writer.writerow(
            [repr(float(swept.s[i])), swept.verdicts[i].value, float(swept.margins[i]),
             int(swept.failed_condition[i]), float(swept.statics_condition[i])]
            + swept.intensities[i].tolist() + swept.position_efforts[i].tolist()
            + swept.jamming_matrices[i].ravel().tolist()
        )
    return text.getvalue()


@pytest.mark.parametrize("name", ["block_in_palm", "peg_in_hole", "stacked_boxes"])
def test_the_table_of_a_bundled_sweep_is_the_csv_writers_text(name: str) -> None:
    file = load(bundled_files()[name])
    spec = file.sweep
    done = stream_sweep(file, spec.parameter, spec.values, {}, False, assemble=True)
    swept, labels = done.swept, done.position_labels
    want = csv_module_text(swept, spec.parameter, labels)
    for block in (1, 7, 8192):
        for compiled in (True, False):
            assert "".join(sweep_blocks(swept, spec.parameter, labels, block, compiled)) == want


def awkward_sweep(n: int) -> Sweep:
    """Numbers the formatting could get wrong: signed zeros, NaN, infinities, extremes, repeats."""
    rng = np.random.default_rng(11)
    special = np.array([0.0, -0.0, np.nan, np.inf, -np.inf, 1e16, 1e-5, 1e-4, 5e-324,
                        1.7976931348623157e308, 0.1, 1 / 3, -2.5, 123456789012345678.0])
    wide = rng.standard_normal(n) * 10.0 ** rng.integers(-30, 30, n)
    few = special[rng.integers(0, len(special), n)]
    verdicts = tuple(list(Verdict)[k] for k in rng.integers(0, len(Verdict), n))
    matrices = np.stack([wide, few, wide, -few], axis=1).reshape(n, 2, 2)
    return Sweep(
        np.linspace(0.0, 1.0, n), verdicts, few.copy(), np.stack([wide, few], axis=1), ("a:n", "b,n"),
        few[:, None].copy(), matrices, ("r1", "r2"), ("c1", "c\"2"), rng.integers(0, 4, n),
        wide.copy(), 0.0,
    )


def test_awkward_numbers_and_labels_read_as_the_csv_writer_writes_them(tmp_path: Path) -> None:
    swept = awkward_sweep(3000)
    want = csv_module_text(swept, "x", ["j,1"])
    for block in (1, 999, 8192):
        for compiled in (True, False):
            assert "".join(sweep_blocks(swept, "x", ["j,1"], block, compiled)) == want
    path = write_sweep_table(tmp_path / "t.csv", swept, "x", ["j,1"])
    assert path.read_bytes() == want.encode()
    rows = list(csv.reader(io.StringIO(want)))
    assert rows[0][6] == "c:b,n" and rows[0][-1] == 'XEJM:r2:c"2' and len(rows) == 3001


def test_an_error_while_writing_leaves_no_file(tmp_path: Path) -> None:
    swept = awkward_sweep(50)

    class Broken(Sweep):
        @property
        def verdict_codes(self) -> np.ndarray:
            raise KeyboardInterrupt

    broken = Broken(*(getattr(swept, f) for f in Sweep.__dataclass_fields__))
    with pytest.raises(KeyboardInterrupt):
        write_sweep_table(tmp_path / "t.csv", broken, "x", ["j"])
    assert list(tmp_path.iterdir()) == []
