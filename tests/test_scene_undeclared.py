"""Scene files check the collision pairs that are not declared contacts (a shelf through the hand)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from jampin.cli.main import main
from jampin.files.scene_file import resolve

SHELF = """
[[environment]]
name = "shelf"
shape = "box"
size = [0.05, 0.05, 0.01]
placement = { xyz = [0.45, 0.0, 0.17] }   # 1 cm slab through the Panda's hand at s = 0
"""


def shelf_scene(tmp_path: Path, analysis: str = "") -> Path:
    text = resolve("panda_push").read_text()
    at = text.index("# Both fingertips roll")
    text = text[:at] + SHELF + "\n" + text[at:]
    text = text.replace("[analysis]\n", "[analysis]\n" + analysis, 1)
    path = tmp_path / "shelf.toml"
    path.write_text(text)
    return path


def test_an_undeclared_penetration_refuses_the_analysis_naming_the_pair_and_depth(tmp_path, capsys):
    code = main(["analyze", str(shelf_scene(tmp_path)), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert "'panda_hand_0' and 'shelf' penetrate by 0.00" in err and "ignored_pairs" in err
    assert "Traceback" not in err
    assert not any((tmp_path / "out").glob("*.csv"))  # no partial files


@pytest.mark.parametrize(
    "analysis", ['ignored_pairs = ["panda_hand_0/shelf"]\n', "check_undeclared = false\n"]
)
def test_an_ignored_pair_or_a_disabled_check_lets_the_scene_be_analysed(tmp_path, capsys, analysis):
    code = main(["analyze", str(shelf_scene(tmp_path, analysis)), "--json"])
    result = json.loads(capsys.readouterr().out)["result"]
    assert code == 0 and result["verdict"] == "impossible" and result["verified"]
    assert result["undeclared_touching"] == []


@pytest.mark.parametrize(
    ("analysis", "message"),
    [
        ('ignored_pairs = ["panda_hand_0/shelve"]\n', "ignored_pairs[0]: unknown collision object 'shelve'"),
        ('ignored_pairs = ["panda_hand_0"]\n', "ignored_pairs[0]: must be a string 'objectA/objectB'"),
        ('ignored_pairs = "panda_hand_0/shelf"\n', "ignored_pairs: must be an array"),
        ('check_undeclared = "no"\n', "check_undeclared: must be true or false"),
    ],
)
def test_bad_undeclared_pair_settings_name_their_key(tmp_path, capsys, analysis, message):
    assert main(["analyze", str(shelf_scene(tmp_path, analysis))]) == 2
    assert message in capsys.readouterr().err


def test_touching_undeclared_pairs_are_printed_as_a_warning_and_in_json():
    from dataclasses import replace

    from jampin.cli.json_output import result_dict
    from jampin.cli.text import result_report
    from jampin.scenes import block_in_palm

    result = replace(block_in_palm().analyze(0.3), undeclared_touching=("box/stop",))
    lines = result_report(result, ["finger"])
    assert any(line.startswith("warning     touching but not declared contacts") and "box/stop" in line for line in lines)
    assert result_dict(result, ["finger"])["undeclared_touching"] == ["box/stop"]
