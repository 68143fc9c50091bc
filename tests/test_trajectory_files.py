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


# Hostile input, round 2: NPZ archives that lie, and large CSV files.

def good_npz(analyzer, path, **extra):
    t = np.array([0.0, 0.5, 1.0])
    np.savez(path, t=t, q=np.array([push(v) for v in t]), names=np.array(coordinate_names(analyzer.model)), **extra)
    return path


def npy_member(shape, dtype="<f8", data=b""):
    """The bytes of a .npy member whose header claims ``shape`` of ``dtype``, followed by ``data``."""
    import io

    handle = io.BytesIO()
    np.lib.format.write_array_header_1_0(handle, {"descr": dtype, "fortran_order": False, "shape": shape})
    return handle.getvalue() + data


def test_npz_that_is_empty_truncated_or_not_a_zip(analyzer, tmp_path):
    path = tmp_path / "bad.npz"
    path.write_bytes(b"")
    with pytest.raises(TrajectoryFileError, match="bad.npz: is empty: expected a .npz archive"):
        read_trajectory(path, analyzer.model)
    whole = good_npz(analyzer, tmp_path / "good.npz").read_bytes()
    for cut in (len(whole) // 2, len(whole) - 10):
        path.write_bytes(whole[:cut])
        with pytest.raises(TrajectoryFileError, match="bad.npz: is not a readable .npz archive"):
            read_trajectory(path, analyzer.model)
    path.write_bytes(whole[:300] + bytes(200) + whole[500:])  # data overwritten: the CRC fails
    with pytest.raises(TrajectoryFileError, match="bad.npz, (t|q|names): is not a readable"):
        read_trajectory(path, analyzer.model)


def test_npz_headers_are_checked_before_anything_is_allocated(analyzer, tmp_path):
    import zipfile

    path = tmp_path / "bad.npz"
    names = np.array(coordinate_names(analyzer.model))
    for member, pattern in [
        (npy_member((10**6, 10**6)), r"q: its header claims 1000000000000 elements .* more than the limit of 20000000"),
        (npy_member((3, 5)), r"q: its header claims shape \(3, 5\) of float64 \(120 bytes\), the member holds 0 bytes"),
        (npy_member((3, 5), "|O"), "q: holds Python objects"),
    ]:
        good_npz(analyzer, path)
        with zipfile.ZipFile(path, "w") as archive:
            archive.writestr("t.npy", npy_member((3,), data=np.array([0.0, 0.5, 1.0]).tobytes()))
            archive.writestr("names.npy", npy_member(names.shape, names.dtype.str, names.tobytes()))
            archive.writestr("q.npy", member)
        with pytest.raises(TrajectoryFileError, match=pattern) as error:
            read_trajectory(path, analyzer.model)
        assert error.value.entry == "q"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("t.npy", npy_member((1_000_001,)))
        archive.writestr("q.npy", npy_member((3, 5)))
        archive.writestr("names.npy", npy_member(names.shape, names.dtype.str, names.tobytes()))
    with pytest.raises(TrajectoryFileError, match=r"t: its header claims 1000001 elements .* limit of 1000000"):
        read_trajectory(path, analyzer.model)
    np.savez(path, t=np.array([0.0, 1.0]), q=np.array([None, None], dtype=object), names=names)
    with pytest.raises(TrajectoryFileError, match="q: holds Python objects"):
        read_trajectory(path, analyzer.model)


def forge_uncompressed_size(path, member, size):
    """Patch the uncompressed size of ``member`` in the zip's local and central headers (a zip bomb's claim)."""
    data = bytearray(path.read_bytes())
    name = member.encode()
    for signature, field in ((b"PK\x03\x04", 22), (b"PK\x01\x02", 24)):
        at = data.find(signature)
        while at >= 0:
            if data[at + (30 if signature == b"PK\x03\x04" else 46):].startswith(name):
                data[at + field : at + field + 4] = size.to_bytes(4, "little")
            at = data.find(signature, at + 4)
    path.write_bytes(bytes(data))


def test_npz_reads_only_its_arrays_and_refuses_a_zip_bomb(analyzer, tmp_path):
    path = good_npz(analyzer, tmp_path / "p.npz", extra=np.zeros(1000))
    forge_uncompressed_size(path, "extra.npy", 2**32 - 2)  # 4 GB claimed, never read
    times, q = read_trajectory(path, analyzer.model)
    np.testing.assert_array_equal(times, [0.0, 0.5, 1.0])
    np.savez_compressed(path, t=np.array([0.0, 0.5, 1.0]), q=np.array([push(v) for v in (0.0, 0.5, 1.0)]),
                        names=np.array(coordinate_names(analyzer.model)))
    read_trajectory(path, analyzer.model)
    forge_uncompressed_size(path, "q.npy", 2**32 - 2)
    with pytest.raises(TrajectoryFileError, match=r"q: declares 4294967294 bytes uncompressed, more than the limit"):
        read_trajectory(path, analyzer.model)


def test_sizes_over_the_limits_are_refused_from_the_size(analyzer, tmp_path):
    from jampin.files.trajectory_csv import MAX_CSV_BYTES
    from jampin.files.trajectory_npz import MAX_NPZ_BYTES

    for suffix, limit in ((".csv", MAX_CSV_BYTES), (".npz", MAX_NPZ_BYTES)):
        path = tmp_path / f"huge{suffix}"
        with path.open("wb") as handle:  # a sparse file: no byte is written or read
            handle.truncate(limit + 1)
        with pytest.raises(TrajectoryFileError, match=f"is {limit + 1} bytes, more than the limit of {limit} bytes"):
            read_trajectory(path, analyzer.model)


def test_csv_blocks_read_as_python_float_does(analyzer, tmp_path):
    """Blocks parsed at once and line by line give the same numbers; a bad line is named in any block."""
    t = np.linspace(0.0, 1.0, 30_000)  # 2 MB: two blocks and a bit
    q = np.array([push(v) for v in t])
    rows = write_trajectory(tmp_path / "w.csv", analyzer.model, t, q).read_text().splitlines()[1:]
    first = rows[3].split(",")
    rows[3] = ",".join([f" {first[0]} ", first[1], "+" + first[2], *first[3:]])  # whitespace, a sign
    lines = ["# comment", HEADER, *rows[:20_000], "", "# mid-file comment", ",,,,,", *rows[20_000:]]
    path = tmp_path / "p.csv"
    path.write_text("\r\n".join(lines) + "\r\n")
    times, samples = read_trajectory(path, analyzer.model)
    np.testing.assert_array_equal(times, t)
    np.testing.assert_array_equal(samples, q)
    for at in (12, 25_000):  # in the first block, in the last
        for bad, pattern in [("1_0", None), (" ", "not a number: ''"), ("nan(1)", r"not a number: 'nan\(1\)'"),
                             ("1e", "not a number: '1e'"), ("0x1p0", "not a number: '0x1p0'")]:
            edited = list(lines)
            cells = edited[at].split(",")
            edited[at] = ",".join([*cells[:2], bad, *cells[3:]])
            path.write_text("\n".join(edited) + "\n")
            if pattern is None:  # Python's float reads it: the block is read line by line
                assert read_trajectory(path, analyzer.model)[1][at - (2 if at < 22 else 5), 1] == 10.0
                continue
            with pytest.raises(TrajectoryFileError, match=rf"line {at + 1}, column 'block_planar\[1\]': {pattern}"):
                read_trajectory(path, analyzer.model)
        edited = list(lines)
        edited[at] += ",1"
        path.write_text("\n".join(edited) + "\n")
        with pytest.raises(TrajectoryFileError, match=f"line {at + 1}: has 7 fields, the header has 6"):
            read_trajectory(path, analyzer.model)
        edited = list(lines)
        edited[at] += "\u00a0"
        path.write_text("\n".join(edited) + "\n", encoding="latin-1")
        with pytest.raises(TrajectoryFileError, match=f"line {at + 1}: cannot be read as UTF-8 text"):
            read_trajectory(path, analyzer.model)


def test_quoted_csv_reads_as_the_csv_module_does(analyzer, tmp_path):
    t = (0.0, 0.5, 1.0)
    path = tmp_path / "p.csv"
    path.write_text(HEADER + "\n" + "\n".join(",".join(f'"{x!r}"' for x in (v, *push(v))) for v in t) + "\n")
    np.testing.assert_array_equal(read_trajectory(path, analyzer.model)[1], [push(v) for v in t])
    path.write_text(path.read_text().replace('"0.5"', '"half"'))
    with pytest.raises(TrajectoryFileError, match="line 3, column 't': not a number: 'half'"):
        read_trajectory(path, analyzer.model)
