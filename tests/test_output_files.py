"""Output files: whole or not at all, and inside their folder whatever the name."""

from __future__ import annotations

import csv
import json

import pytest

from jampin.files.output_files import (
    atomic_file,
    output_path,
    safe_stem,
    sha256,
    write_blocks,
    write_csv,
    write_json,
)


@pytest.mark.parametrize(
    "name, stem",
    [
        ("block_in_palm", "block_in_palm"),
        ("../x", "x"),
        ("../../etc/passwd", "etc_passwd"),
        ("/tmp/abs", "tmp_abs"),
        ("sub/dir/x", "sub_dir_x"),
        ("..", "scene"),
        ("", "scene"),
        (".hidden", "hidden"),
        ("-rf", "rf"),
        ("a b\\c:d", "a_b_c_d"),
        ("x" * 300, "x" * 100),
    ],
)
def test_names_become_stems_that_stay_in_the_folder(tmp_path, name, stem):
    assert safe_stem(name) == stem
    path = output_path(tmp_path, name, "_sweep.csv")
    assert path.parent == tmp_path and path.name == f"{stem}_sweep.csv"
    assert path.resolve().parent == tmp_path.resolve()


def test_an_interrupted_write_leaves_the_previous_file_and_no_temporary(tmp_path):
    path = tmp_path / "table.csv"
    write_csv(path, ["a", "b"], [[1, 2], [3, 4]])
    before = path.read_bytes()

    def rows():
        yield [5, 6]
        yield [7, 8]
        raise KeyboardInterrupt  # Ctrl-C in the middle of the rows

    with pytest.raises(KeyboardInterrupt):
        write_csv(path, ["a", "b"], rows())
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["table.csv"]
    assert list(csv.reader(path.open())) == [["a", "b"], ["1", "2"], ["3", "4"]]


def test_an_error_while_writing_a_new_file_leaves_nothing(tmp_path):
    with pytest.raises(ValueError), atomic_file(tmp_path / "new.json") as handle:
        handle.write("{")
        raise ValueError("broken")
    assert list(tmp_path.iterdir()) == []


def test_written_files_are_complete_readable_and_hashed(tmp_path):
    path = write_json(tmp_path / "sub" / "data.json", {"a": [1, 2]})  # the folder is made
    assert json.loads(path.read_text()) == {"a": [1, 2]}
    assert path.stat().st_mode & 0o777 != 0o600  # an ordinary file, not mkstemp's private one
    import hashlib

    assert sha256(path) == hashlib.sha256(path.read_bytes()).hexdigest()
    with atomic_file(tmp_path / "picture.png", "wb") as handle:
        handle.write(b"\x89PNG\r\n\x1a\n")
    assert (tmp_path / "picture.png").read_bytes() == b"\x89PNG\r\n\x1a\n"


def test_blocks_are_written_as_they_come_and_an_interruption_keeps_the_old_file(tmp_path):
    path = tmp_path / "t.csv"
    write_blocks(path, ["a,b\r\n", "1,2\r\n"], newline="")
    assert path.read_bytes() == b"a,b\r\n1,2\r\n"
    made = []

    def blocks():
        for k in range(3):
            made.append(k)
            yield f"{k}\r\n"
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_blocks(path, blocks(), newline="")
    assert made == [0, 1, 2]
    assert path.read_bytes() == b"a,b\r\n1,2\r\n"
    assert [p.name for p in tmp_path.iterdir()] == ["t.csv"]
