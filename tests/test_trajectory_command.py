"""``jampin trajectory SCENE TRAJECTORY``: intervals, files, JSON, exit codes, and a scene's [plan] trajectory."""

from __future__ import annotations

import json

import numpy as np
import pytest

from jampin.cli.exit_codes import EXIT_IMPOSSIBLE, EXIT_NOT_STABLE, EXIT_USAGE
from jampin.cli.main import main
from jampin.files.scene_file import bundled_files
from jampin.files.trajectory_files import write_trajectory
from jampin.scenes import block_in_palm

T_STAR = 0.45 / 0.7


def samples(t):
    x = 0.3 + 0.7 * np.asarray(t)
    return np.column_stack([x, 0 * x, 1 + 0 * x, 0 * x, np.arctan2(1.0, x)])


@pytest.fixture()
def push_file(tmp_path):
    t = np.linspace(0.0, 1.0, 27)
    return write_trajectory(tmp_path / "push.csv", block_in_palm().analyzer.model, t, samples(t)), t


def test_prints_intervals_and_writes_files(push_file, tmp_path, capsys):
    path, t = push_file
    code = main(["trajectory", "block_in_palm", str(path), "--out", str(tmp_path / "out")])
    out, err = capsys.readouterr()
    assert code == EXIT_NOT_STABLE
    k = int(np.searchsorted(t, T_STAR))
    assert f"{t[k - 1]:14.6g} {'impossible'}" not in out  # an interval ends, not starts, there
    assert f"{0.0:14.6g} {t[k - 1]:14.6g}  impossible" in out
    assert f"{t[k]:14.6g} {1.0:14.6g}  not-stable" in out
    assert f"first unsafe t = {t[k]:.6g} s (the change lies after t = {t[k - 1]:.6g} s)" in out
    table = (tmp_path / "out" / "block_in_palm_trajectory.csv").read_text().splitlines()
    assert table[0].startswith("t,phase,verdict,failed_condition,margin,jammed,left_out,finger_joint/left_palm:z")
    assert len(table) == len(t) + 1 and table[1].split(",")[2] == "impossible"
    assert table[1].split(",")[5:7] == ["finger_joint", ""]  # E_J, and no joint left out
    assert (tmp_path / "out" / "block_in_palm_trajectory.png").stat().st_size > 10_000
    assert "wrote" in err


def test_json(push_file, capsys):
    path, t = push_file
    assert main(["trajectory", "block_in_palm", str(path), "--json"]) == EXIT_NOT_STABLE
    document = json.loads(capsys.readouterr().out)
    assert document["exit_code"] == EXIT_NOT_STABLE
    assert [i["verdict"] for i in document["intervals"]] == ["impossible", "not-stable"]
    assert len(document["points"]) == len(t) and document["first_unsafe"] > T_STAR


def test_safe_part_exits_0(tmp_path, capsys):
    t = np.linspace(0.0, 0.6, 7)
    path = write_trajectory(tmp_path / "early.npz", block_in_palm().analyzer.model, t, samples(t))
    assert main(["trajectory", "block_in_palm", str(path)]) == EXIT_IMPOSSIBLE
    assert "jamming is impossible at every sample" in capsys.readouterr().out


def test_scene_file_names_its_trajectory(push_file, tmp_path, capsys):
    path, _ = push_file
    scene = bundled_files()["block_in_palm"].read_text()
    (tmp_path / "scene.toml").write_text(scene.replace("[plan]\n", '[plan]\ntrajectory = "push.csv"\n'))
    assert main(["trajectory", str(tmp_path / "scene.toml")]) == EXIT_NOT_STABLE
    assert "push.csv" in capsys.readouterr().out
    assert main(["analyze", str(tmp_path / "scene.toml")]) == EXIT_IMPOSSIBLE  # [plan] q, v still work


def trajectory_only(tmp_path, trajectory: str | None) -> str:
    """block_in_palm.toml whose [plan] has no q and no v, only ``trajectory`` (if given)."""
    scene = bundled_files()["block_in_palm"].read_text()
    plan = f'[plan]\ntrajectory = "{trajectory}"\n' if trajectory else "[plan]\n"
    scene = scene.replace('q = ["x", 0.0, 1.0, 0.0, "atan2(alpha, x)"]\n', "").replace("v = { finger_joint = -1.0 }", "")
    (tmp_path / "scene.toml").write_text(scene.replace("[plan]\n", plan))
    return str(tmp_path / "scene.toml")


def test_describe_a_scene_whose_plan_is_a_trajectory(push_file, tmp_path, capsys):
    """Without [plan] q, describe shows the trajectory's first sample and says the plan comes from it."""
    path, t = push_file
    scene = trajectory_only(tmp_path, "push.csv")
    assert main(["trajectory", scene]) == EXIT_NOT_STABLE
    capsys.readouterr()
    assert main(["describe", scene]) == EXIT_IMPOSSIBLE  # exit 0: the command ran
    out = " ".join(capsys.readouterr().out.split())
    assert f"plan: from the trajectory {path} (jampin trajectory): {len(t)} samples, t = 0 to 1 s" in out
    assert "shown at its first sample, t = 0 s" in out
    assert "joints at the trajectory's first sample" in out and "contacts at the trajectory's first sample" in out
    assert "q [0.3, 0, 1, 0]" in out  # the block at x = 0.3 m: the finger touches its corner there
    assert "finger sliding mu 0.5 point [0.3, 1, 0]" in out


def test_describe_without_q_or_trajectory_shows_the_reference_configuration(tmp_path, capsys):
    assert main(["describe", trajectory_only(tmp_path, None)]) == EXIT_IMPOSSIBLE
    out = " ".join(capsys.readouterr().out.split())
    assert "plan: [plan] has no q and names no trajectory" in out and "joints at the reference configuration" in out
    (tmp_path / "push.csv").write_text("t,nothing\n0,1\n")
    assert main(["describe", trajectory_only(tmp_path, "push.csv")]) == EXIT_IMPOSSIBLE
    out = " ".join(capsys.readouterr().out.split())
    assert "push.csv, which cannot be read" in out and "contacts at the reference configuration" in out


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda text: text.replace("0.5,", "0.5,x,", 1), "line"),
        (lambda text: text.replace("finger_joint", "finger"), "column 'finger'"),
    ],
)
def test_bad_files_exit_2_without_output(push_file, tmp_path, capsys, edit, message):
    path, _ = push_file
    path.write_text(edit(path.read_text()))
    assert main(["trajectory", "block_in_palm", str(path), "--out", str(tmp_path / "out")]) == EXIT_USAGE
    err = capsys.readouterr().err
    assert err.startswith("jampin: error: ") and message in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_no_trajectory_and_a_standstill_are_named(tmp_path, capsys):
    assert main(["trajectory", "block_in_palm"]) == EXIT_USAGE
    assert "give a TRAJECTORY file" in capsys.readouterr().err
    t = np.linspace(0.0, 1.0, 5)
    q = samples(t)
    q[1:4] = q[1]
    path = write_trajectory(tmp_path / "dwell.csv", block_in_palm().analyzer.model, t, q)
    assert main(["trajectory", "block_in_palm", str(path)]) == EXIT_USAGE
    assert "at t = 0.5 s no position-controlled joint moves" in capsys.readouterr().err
    scene = bundled_files()["block_in_palm"].read_text()
    (tmp_path / "scene.toml").write_text(scene.replace("[plan]\n", '[plan]\ntrajectory = "none.csv"\n'))
    assert main(["trajectory", str(tmp_path / "scene.toml")]) == EXIT_USAGE
    assert "plan.trajectory" in capsys.readouterr().err


def npz_claiming(tmp_path, shape):
    """An .npz whose q.npy header claims ``shape`` (and holds no data)."""
    import io
    import zipfile

    header = io.BytesIO()
    np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False, "shape": shape})
    path = tmp_path / "claims.npz"
    with zipfile.ZipFile(path, "w") as archive:
        for name in ("t.npy", "names.npy", "q.npy"):
            archive.writestr(name, header.getvalue())
    return path


@pytest.mark.parametrize("command", [["trajectory", "block_in_palm"], ["view", "block_in_palm", "--trajectory"]])
def test_hostile_npz_files_exit_2_with_one_line(tmp_path, capsys, command):
    """Before: EOFError and MemoryError tracebacks, exit 1."""
    (tmp_path / "empty.npz").write_bytes(b"")
    (tmp_path / "text.npz").write_text("t,q\n")
    for path, message in [
        (tmp_path / "empty.npz", "empty.npz: is empty"),
        (tmp_path / "text.npz", "text.npz: is not a readable .npz archive"),
        (npz_claiming(tmp_path, (10**6, 10**6)), "claims.npz, t: its header claims 1000000000000 elements"),
    ]:
        assert main([*command, str(path)]) == EXIT_USAGE
        err = capsys.readouterr().err
        assert err.startswith("jampin: error: ") and message in err and "Traceback" not in err
        assert len(err.strip().splitlines()) == 1


def test_picture_draws_the_entries_the_proofs_use(push_file):
    # block_in_palm has one jammed joint: a certificate weighs its row, so every entry is used
    # wherever the verdict is impossible, and none where it is not-stable (no proof).
    from jampin.cli.trajectory_output import proof_entries
    from jampin.trajectory.check import check_trajectory
    from jampin.verdict import Verdict

    path, t = push_file
    report = check_trajectory(block_in_palm().analyzer, samples(t), times=t)
    weights = proof_entries(report)
    assert set(weights) == set(report.matrix_entries())
    impossible = np.array([v is Verdict.IMPOSSIBLE for v in report.verdicts])
    for label, w in weights.items():
        assert np.all(w[~impossible] == 0.0) and np.all(w[impossible] >= 0.0)
    assert any(np.all(w[impossible] > 0.0) for w in weights.values())
