"""Text tables never cut a name: long labels wrap or get a numbered key."""

from __future__ import annotations

import numpy as np

from jampin.cli.main import main
from jampin.cli.sweep_report import where_lines
from jampin.cli.text import WIDTH, matrix_table


def test_long_column_names_get_a_key_with_the_full_names():
    columns = ["upper_on_lower_front:z", "lower_floor_left:y"]
    lines = matrix_table(np.array([[1.0, 2.0]]), ["pusher_lower_joint"], columns)
    assert not any("~" in line for line in lines)
    key = " ".join(lines)
    assert "c1 = upper_on_lower_front:z" in key and "c2 = lower_floor_left:y" in key
    assert all(len(line) <= WIDTH for line in lines)


def test_failing_contacts_too_long_for_the_row_go_on_the_next_line_whole():
    line = "x" * 60
    lines = where_lines(line, ["left_support", "right_support", "forearm"])
    assert lines[0] == line
    assert " ".join(lines[1:]).split("where: ")[1].split(", ") == ["left_support", "right_support", "forearm"]
    assert all(len(part) <= WIDTH for part in lines)
    assert where_lines("short", ["a", "b"]) == ["short  a, b"]


def test_bundled_sweeps_and_analyses_print_no_cut_names(capsys):
    for scene in ("block_in_palm", "ur5_forearm_push", "stacked_boxes"):
        main(["sweep", scene, "--no-progress"])
        main(["analyze", scene])
        out = capsys.readouterr().out
        assert "~" not in out, scene
        assert "left_support" in out or "left_palm" in out or "lower_floor_left" in out


def test_a_long_scene_file_path_is_printed_whole_on_wrapped_lines(tmp_path, capsys):
    from jampin.files.scene_file import resolve

    deep = tmp_path / ("a_rather_long_folder_name_" * 3) / "and_another_long_one"
    deep.mkdir(parents=True)
    path = deep / "block_in_palm.toml"
    path.write_text(resolve("block_in_palm").read_text())
    assert main(["analyze", str(path)]) == 0
    lines = capsys.readouterr().out.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("file        "))
    shown = lines[start][12:]
    for line in lines[start + 1 :]:
        if not line.startswith(" " * 12) or line[12:].startswith(" "):
            break
        shown += line[12:]
    assert shown.startswith(str(path)) and "~" not in "\n".join(lines)
    assert all(len(line) <= WIDTH for line in lines[start : start + 4])
