"""Trajectory files: CSV and NPZ round trips, and a located error for every malformation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jampin import check_trajectory
from jampin.exceptions import TrajectoryFileError
from jampin.files.trajectory_files import coordinate_names, read_trajectory, write_trajectory
from jampin.scenes import block_in_palm

HEADER = "t,block_planar[0],block_planar[1],block_planar[2],block_planar[3],finger_joint"


@pytest.fixture(scope="module")
def analyzer():
    return block_in_palm().analyzer


def push(t):
    x = 0.3 + 0.7 * t
    return [x, 0.0, 1.0, 0.0, math.atan2(1.0, x)]


def csv_text(rows, header=HEADER):
    return header + "\n" + "\n".join(",".join(repr(v) for v in row) for row in rows) + "\n"


def test_coordinate_names(analyzer):
    assert ",".join(["t", *coordinate_names(analyzer.model)]) == HEADER


@pytest.mark.parametrize("suffix", [".csv", ".npz"])
def test_round_trip_gives_the_same_verdicts(analyzer, tmp_path, suffix):
    t = np.linspace(0.0, 1.0, 15)
    q = np.array([push(v) for v in t])
    path = write_trajectory(tmp_path / f"push{suffix}", analyzer.model, t, q)
    times, samples = read_trajectory(path, analyzer.model)
    np.testing.assert_array_equal(times, t)
    np.testing.assert_array_equal(samples, q)
    assert check_trajectory(analyzer, samples, times=times).verdicts == check_trajectory(analyzer, q, times=t).verdicts
    assert [p.name for p in tmp_path.iterdir()] == [f"push{suffix}"]  # no temporary left behind


def test_columns_in_any_order_with_comments(analyzer, tmp_path):
    path = tmp_path / "p.csv"
    path.write_text(
        "# a planner's output\nfinger_joint,t,block_planar[0],block_planar[1],block_planar[2],block_planar[3]\n"
        "\n" + "\n".join(f"{push(t)[4]!r},{t!r},{push(t)[0]!r},0,1,0" for t in (0.0, 0.5, 1.0)) + "\n"
    )
    with pytest.raises(TrajectoryFileError, match="line 2, column 'finger_joint': the first column must be 't'"):
        read_trajectory(path, analyzer.model)
    path.write_text(
        "# a planner's output\nt,finger_joint,block_planar[0],block_planar[1],block_planar[2],block_planar[3]\n\n"
        + "\n".join(f"{t!r},{push(t)[4]!r},{push(t)[0]!r},0,1,0" for t in (0.0, 0.5, 1.0)) + "\n"
    )
    times, q = read_trajectory(path, analyzer.model)
    np.testing.assert_allclose(q, [push(t) for t in (0.0, 0.5, 1.0)])


ROWS = [[0.0, *push(0.0)], [0.5, *push(0.5)], [1.0, *push(1.0)]]


@pytest.mark.parametrize(
    "text, pattern",
    [
        ("", "is empty"),
        (csv_text(ROWS, HEADER.replace("finger_joint", "finger")), "line 1, column 'finger': is not a coordinate of the model; valid: block_planar"),
        (csv_text(ROWS, HEADER + ",finger_joint"), "line 1, column 'finger_joint': appears twice"),
        (csv_text([r[:-1] for r in ROWS], HEADER.rsplit(",", 1)[0]), r"line 1: no column for coordinates \['finger_joint'\]"),
        (csv_text(ROWS[:1]), "has 1 sample"),
        (csv_text(ROWS).replace("0.5,", "0.5,,", 1), "line 3: has 7 fields, the header has 6"),
        (csv_text(ROWS).replace("0.5,", "half,", 1), "line 3, column 't': not a number: 'half'"),
        (csv_text([ROWS[0], ROWS[2], ROWS[1]]), "line 4, column 't': times must increase strictly: 0.5 s follows 1.0 s"),
        (csv_text([ROWS[0], [0.5, *push(0.5)[:4], float("nan")], ROWS[2]]), "line 3, column 'finger_joint': value is nan"),
        (csv_text([ROWS[0], [0.5, *push(0.5)[:2], 2.0, 0.0, 0.1], ROWS[2]]), "line 3: joint 'block_planar' is not normalized"),
    ],
)
def test_csv_errors_name_line_and_column(analyzer, tmp_path, text, pattern):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(TrajectoryFileError, match=pattern) as error:
        read_trajectory(path, analyzer.model)
    assert error.value.file == str(path)


def test_npz_errors(analyzer, tmp_path):
    names = np.array(coordinate_names(analyzer.model))
    q = np.array([push(t) for t in (0.0, 0.5, 1.0)])
    path = tmp_path / "bad.npz"
    np.savez(path, t=np.array([0.0, 0.5, 1.0]), q=q)
    with pytest.raises(TrajectoryFileError, match=r"has no array\(s\) \['names'\]"):
        read_trajectory(path, analyzer.model)
    np.savez(path, t=np.array([0.0, 0.5, 1.0]), q=q[:, :4], names=names)
    with pytest.raises(TrajectoryFileError, match=r"bad.npz, q: must have shape \(3, 5\)"):
        read_trajectory(path, analyzer.model)
    np.savez(path, t=np.array([0.0, 1.0, 0.5]), q=q, names=names)
    with pytest.raises(TrajectoryFileError, match=r"t\[2\], column 't': times must increase strictly"):
        read_trajectory(path, analyzer.model)
    np.savez(path, t=np.array([0.0, 0.5, 1.0]), q=q, names=np.array([*names[:-1], "elbow"]))
    with pytest.raises(TrajectoryFileError, match="names, column 'elbow': is not a coordinate"):
        read_trajectory(path, analyzer.model)
    path.write_text("not a zip")
    with pytest.raises(TrajectoryFileError, match="is not a readable .npz archive"):
        read_trajectory(path, analyzer.model)


def test_missing_file_and_unknown_type(analyzer, tmp_path):
    with pytest.raises(TrajectoryFileError, match="no such file"):
        read_trajectory(tmp_path / "none.csv", analyzer.model)
    with pytest.raises(TrajectoryFileError, match=r"unknown trajectory file type '.txt'; valid: .csv, .npz"):
        read_trajectory(tmp_path / "none.txt", analyzer.model)
