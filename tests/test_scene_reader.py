"""Scene files that would hang, crash or mislead: each is a named error, quickly.

Reproductions of hostile or careless files (bounded expressions and TOML,
sweep sizes, misspelled keys, meshes, negative friction by expression); every
one must give a :class:`SceneFileError` naming the key, never another exception.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from jampin.files.scene_file import MAX_SAMPLES, SceneFileError, bundled_files, load

BLOCK = bundled_files()["block_in_palm"]
PANDA = bundled_files()["panda_push"]
FIRST_MU = 'mode = "sliding"\nmu = "mu"\n'  # the first contact's mode and friction


def edited(tmp_path: Path, old: str, new: str, source: Path = BLOCK) -> Path:
    """The bundled file with the first ``old`` replaced by ``new``, written to tmp_path."""
    text = source.read_text()
    assert old in text, old
    path = tmp_path / "scene.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def refused(path: Path, key: str, message: str) -> SceneFileError:
    """Load and analyse ``path``; the error must be at ``key`` and match ``message``."""
    with pytest.raises(SceneFileError) as caught:
        load(path).analyze()
    error = caught.value
    assert error.key == key, (error.key, str(error))
    assert re.search(message, str(error)), str(error)
    assert str(error).startswith(f"{path}: {key}: ")
    return error


@pytest.mark.parametrize(
    "expression, message",
    [
        ("9 ** 9 ** 9", "is not a finite number"),
        ("10 ** 400", "is not a finite number"),
        ("2 ** 1024", "is not a finite number"),
        ("(-8) ** 0.5", "is undefined"),
        ("+".join(["mu"] * 1000), "characters long; at most 500"),
        ("-" * 1000 + "mu", "characters long; at most 500"),
    ],
)
def test_expressions_that_hang_or_crash_name_their_key(tmp_path, expression, message):
    path = edited(tmp_path, FIRST_MU, f'mode = "sliding"\nmu = "{expression}"\n')
    refused(path, "contacts[0].mu", message)


def test_a_400_digit_integer_is_named(tmp_path):
    path = edited(tmp_path, "mu = 0.5 ", f"mu = {'9' * 400} ")
    error = refused(path, "parameters.mu", "too large for a float")
    assert len(str(error)) < 400  # the value is quoted shortened, not in full
    path = edited(tmp_path, "mu = 0.5 ", f"mu = {'9' * 5000} ")  # past Python's int limit
    with pytest.raises(SceneFileError, match="is not valid TOML"):
        load(path)


def test_arrays_nested_100000_deep_are_not_valid_toml(tmp_path):
    path = edited(tmp_path, "mu = 0.5 ", "mu = " + "[" * 100_000 + "]" * 100_000 + " ")
    with pytest.raises(SceneFileError, match="nested too deeply") as caught:
        load(path)
    assert caught.value.file == str(path)
    # nested less deeply: parsed, then refused as a value, quoted shortened
    path = edited(tmp_path, "mu = 0.5 ", "mu = " + "[" * 100 + "1" + "]" * 100 + " ")
    error = refused(path, "parameters.mu", "plain number")
    assert "[[[[...]]]]" in str(error) and len(str(error)) < 400


def test_sweep_sizes_are_bounded_and_values_made_only_when_sweeping(tmp_path):
    path = edited(tmp_path, "samples = 30", "samples = 1000000000000")
    with pytest.raises(SceneFileError, match=rf"more than the {MAX_SAMPLES} a sweep may have"):
        load(path)
    path = edited(tmp_path, "samples = 30", f"samples = {MAX_SAMPLES}")
    file = load(path)
    assert file.sweep.samples == MAX_SAMPLES and file.sweep.span == (0.05, 1.5)
    assert not any(hasattr(v, "shape") for v in vars(file.sweep).values())  # no array kept
    assert file.analyze().verdict.value == "impossible"  # analyze builds no sweep values
    values = file.sweep.values
    assert values.shape == (MAX_SAMPLES,) and values[0] == 0.05 and values[-1] == 1.5
    listed = "values = [" + ", ".join(["0.1"] * (MAX_SAMPLES + 1)) + "]"
    path = edited(tmp_path, "range = [0.05, 1.5]\nsamples = 30", listed)
    with pytest.raises(SceneFileError, match=rf"{MAX_SAMPLES + 1} values are more than"):
        load(path)


def test_misspelled_mode_names_the_unknown_key_and_the_missing_one(tmp_path):
    path = edited(tmp_path, FIRST_MU, 'mdoe = "sliding"\nmu = "mu"\n')
    error = refused(path, "contacts[0].mdoe", r"unknown key \(did you mean 'mode'\?\)")
    assert "missing required 'mode'" in str(error)
    path = edited(tmp_path, 'mode = "rolling"', 'mdoe = "rolling"', PANDA)  # a contact pair
    with pytest.raises(SceneFileError) as caught:
        load(path).build()
    assert caught.value.key == "contact_pairs[0].mdoe"
    assert "did you mean 'mode'?" in str(caught.value) and "missing required 'mode'" in str(
        caught.value
    )


def test_a_missing_key_points_at_a_close_unknown_one(tmp_path):
    from jampin.files.scene_reader import Reader

    reader = Reader(tmp_path / "f.toml", "robot", {"gravty": [0, 0, -9.81]}, {}, set())
    error = reader.missing("gravity")
    assert "missing required key (found the unknown 'gravty': misspelled?)" in str(error)


def test_negative_friction_by_expression_shows_its_value(tmp_path):
    path = edited(tmp_path, FIRST_MU, 'mode = "sliding"\nmu = "mu - 0.8"\n')
    refused(
        path,
        "contacts[0].mu",
        r"must be >= 0 \(got -0.3 from the expression 'mu - 0.8'\)",
    )
    path = edited(tmp_path, FIRST_MU, 'mode = "sliding"\nmu = -0.25\n')
    refused(path, "contacts[0].mu", r"must be >= 0 \(got -0.25\)")


def test_a_mesh_pair_is_refused_with_the_scene_file_key_to_allow_it(tmp_path):
    path = edited(tmp_path, 'a = "panda_leftfinger_3"', 'a = "panda_hand_0"', PANDA)
    with pytest.raises(SceneFileError) as caught:
        load(path).build()
    error = caught.value
    assert error.key == "contact_pairs[0].a"
    assert "'panda_hand_0' is a mesh" in str(error)
    assert 'meshes = "convex-hull" to [analysis]' in str(error)
    assert "GeometryContacts" not in str(error)  # the Python API is not what a file user has


@pytest.mark.parametrize("points", ["1000000000", "65", "0", "true"])
def test_a_pair_declaring_more_points_than_a_patch_has_is_refused(tmp_path, points):
    path = edited(tmp_path, 'mode = "rolling"', f'mode = "rolling"\npoints = {points}', PANDA)
    with pytest.raises(SceneFileError) as caught:  # before any of 10⁹ point names is made
        load(path).build()
    assert caught.value.key == "contact_pairs[0].points"
    assert 'must be an integer from 1 to 64 or "face"' in str(caught.value)


def test_the_python_api_bounds_the_points_of_a_pair_too():
    from jampin import ContactError, ContactPair

    with pytest.raises(ContactError, match="at most 64"):
        ContactPair("grip", "a", "b", mu=0.5, mode="sliding", points=10**9).names()
    with pytest.raises(ContactError, match="at most 1024"):  # a face's vertices: as for a FaceContact
        ContactPair("grip", "a", "b", mu=0.5, mode="sliding", points="face", anchors=[[0, 0, 0]] * 1025).names()
