"""Scene files: bundled files agree with the Python builders; every mistake is named."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jampin.files.scene_file import SceneFileError, bundled_files, load, resolve
from jampin.scenes import (
    block_in_palm,
    block_in_palm_geometry,
    panda_push,
    peg_in_hole,
    stacked_boxes,
)
from jampin.verdict import Verdict

BLOCK = bundled_files()["block_in_palm"]


def assert_same_result(a, b, tol=1e-12):
    """Two results agree in verdict, failure, intensities, efforts, matrix and margin."""
    assert a.verdict is b.verdict
    assert (a.failure is None) == (b.failure is None)
    if a.failure is not None:
        assert (a.failure.condition, a.failure.where) == (b.failure.condition, b.failure.where)
    assert a.contact_names == b.contact_names
    for x, y in ((a.intensities, b.intensities), (a.position_efforts, b.position_efforts)):
        assert (x is None) == (y is None)
        if x is not None:
            np.testing.assert_allclose(x, y, rtol=tol, atol=tol)
    assert (a.jamming_matrix is None) == (b.jamming_matrix is None)
    if a.jamming_matrix is not None:
        np.testing.assert_allclose(
            a.jamming_matrix.values, b.jamming_matrix.values, rtol=tol, atol=tol
        )
        assert a.jamming_matrix.rows == b.jamming_matrix.rows
        assert a.jamming_matrix.columns == b.jamming_matrix.columns
    np.testing.assert_allclose(a.margin, b.margin, rtol=tol, atol=tol)  # NaN == NaN here


def write(tmp_path: Path, text: str, name: str = "scene.toml") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def block_text(**replace: str) -> str:
    """The bundled block-in-palm file with whole lines replaced (``old line -> new``)."""
    text = BLOCK.read_text()
    for old, new in replace.items():
        old = old.replace("__", " ")
        assert old in text, old
        text = text.replace(old, new)
    return text


# -- agreement with the builders ---------------------------------------------------


@pytest.mark.parametrize("mu", [0.5, 0.2, 0.8])
def test_block_in_palm_file_matches_builder(mu):
    scene, file = block_in_palm(mu=mu), load(BLOCK)
    analyze = file.sweep_function("x", {"mu": mu})
    for x in np.linspace(0.05, 1.5, 25):
        assert_same_result(analyze(float(x)), scene.analyze(float(x)))


@pytest.mark.parametrize("mu", [0.5, 0.2])
def test_block_in_palm_geometry_file_matches_builders(mu):
    """Contacts found by coal on the URDF boxes: the file gives its builder's numbers,
    and the explicit builder's to 1e-9."""
    file = load(bundled_files()["block_in_palm_geometry"])
    geometry, explicit = block_in_palm_geometry(mu=mu), block_in_palm(mu=mu)
    analyze = file.sweep_function("x", {"mu": mu})
    for x in np.linspace(0.05, 1.5, 25):
        result = analyze(float(x))
        assert_same_result(result, geometry.analyze(float(x)), tol=1e-12)
        assert_same_result(result, explicit.analyze(float(x)), tol=1e-9)


@pytest.mark.parametrize("mu, moment", [(0.3, 1.0), (0.1, 2.0)])
def test_peg_in_hole_file_matches_builder(mu, moment):
    scene = peg_in_hole(mu=mu, moment=moment)
    file = load(bundled_files()["peg_in_hole"])
    analyze = file.sweep_function("phi", {"mu_wall": mu, "mu_corner": mu, "moment": moment})
    lo, hi = scene.default_range
    np.testing.assert_allclose([file.sweep.values[0], file.sweep.values[-1]], [lo, hi], rtol=1e-12)
    for phi in np.linspace(lo, hi, 23):
        assert_same_result(analyze(float(phi)), scene.analyze(float(phi)), tol=1e-9)


def test_stacked_boxes_file_matches_builder():
    scene, file = stacked_boxes(mu_boxes=0.5), load(bundled_files()["stacked_boxes"])
    analyze = file.sweep_function("s", {"mu_boxes": 0.5})
    for s in np.linspace(0.0, 0.1, 5):
        assert_same_result(analyze(float(s)), scene.analyze(float(s)), tol=1e-12)


def test_panda_push_file_matches_builder():
    """The file lists the builder's inverse-kinematics configurations at s = -0.1 ... 0.1 m."""
    scene, file = panda_push(), load(bundled_files()["panda_push"])
    analyze = file.sweep_function("configuration")
    for k, s in enumerate(np.linspace(-0.1, 0.1, 5)):
        assert_same_result(analyze(k), scene.analyze(float(s)), tol=1e-9)
    assert_same_result(file.analyze(), scene.analyze(0.0), tol=1e-9)
    assert_same_result(
        file.analyze({"mu_table": 0.5, "grip": 5.0}),
        panda_push(mu_table=0.5, grip=5.0).analyze(0.0),
        tol=1e-9,
    )


def test_block_in_palm_file_reproduces_paper_numbers():
    result = load(BLOCK).analyze()  # x = 0.3 by default
    np.testing.assert_allclose(result.intensities, [0.9167, 0.9722, 1.1600], atol=5e-5)
    np.testing.assert_allclose(result.position_efforts, [-1.2111], atol=5e-5)
    np.testing.assert_allclose(
        result.jamming_matrix.values, [[-2.4222, -2.4222, -1.8561]], atol=5e-5
    )
    assert result.verdict is Verdict.IMPOSSIBLE and result.verify()


def test_sweeping_mu_rebuilds_the_analyzer_and_matches_builder():
    file = load(BLOCK)
    analyze = file.sweep_function("mu", {"x": 0.4})
    assert "mu" in file.model_parameters and "x" not in file.model_parameters
    for mu in (0.1, 0.5, 0.9):
        assert_same_result(analyze(mu), block_in_palm(mu=mu).analyze(0.4))


def test_configuration_table_by_joint_name_equals_raw_vector(tmp_path):
    text = block_text(
        **{
            'q = ["x", 0.0, 1.0, 0.0, "atan2(alpha, x)"]': 'q = { block_planar = ["x", 0, 0], finger_joint = "atan2(alpha, x)" }'
        }
    )
    by_name = load(write(tmp_path, text))
    for x in (0.2, 0.6, 1.0):
        assert_same_result(by_name.analyze({"x": x}), load(BLOCK).analyze({"x": x}))


def test_configuration_list_sweep(tmp_path):
    text = BLOCK.read_text().split("\nunit = ")[0].replace(  # the unit goes too: a list takes no other key
        'parameter = "x"\nrange = [0.05, 1.5]\nsamples = 30',
        'configurations = [[0.3, 0, 1, 0, "atan2(1, 0.3)"], { block_planar = [0.9, 0, 0], finger_joint = "atan2(1, 0.9)" }]',
    )
    file = load(write(tmp_path, text))
    assert file.sweep.parameter == "configuration" and list(file.sweep.values) == [0, 1]
    analyze = file.sweep_function("configuration")
    assert_same_result(analyze(0), block_in_palm().analyze(0.3))
    assert_same_result(analyze(1), block_in_palm().analyze(0.9))


def test_resolve_names_and_paths():
    assert resolve("block_in_palm") == BLOCK
    assert resolve(str(BLOCK)) == BLOCK
    with pytest.raises(SceneFileError, match="no such scene file or bundled scene.*block_in_palm"):
        resolve("no_such_scene")


def test_every_bundled_file_loads_and_analyzes():
    for name, path in bundled_files().items():
        file = load(path)
        assert file.name == name
        assert file.analyze().verdict in tuple(Verdict)


# -- errors quote the file, the key, the value and the valid choices -----------------


@pytest.mark.parametrize(
    "replace, key, message",
    [
        (
            {"[analysis]": "[analysys]"},
            r"analysys",
            r"unknown key.*valid: scene, parameters, robot",
        ),
        (
            {
                'mode = "sliding"\nmu = "mu"\n\n[[contacts]]\nname = "right_palm"': 'mode = "slipping"\nmu = "mu"\n\n[[contacts]]\nname = "right_palm"'
            },
            r"contacts\[0\]\.mode",
            r"'slipping'.*valid: rolling, sliding",
        ),
        (
            {'finger_joint = "position"': 'finger_joint = "stiff"'},
            r"roles\.finger_joint",
            r"'stiff'.*valid: passive, effort, position",
        ),
        (
            {'finger_joint = "position"': 'fingerjoint = "position"'},
            r"roles\.fingerjoint",
            r"valid: block_planar, finger_joint",
        ),
        (
            {"face_normal = [0.0, -1.0, 0.0]": "face_normal = [0.0, -2.0, 0.0]"},
            r"contacts\[2\]\.face_normal",
            r"unit vector, has norm 2",
        ),
        (
            {'vertex = [0.0, "alpha", 0.0]': 'vertex = [0.0, "alpah", 0.0]'},
            r"contacts\[2\]\.vertex\[1\]",
            r"unknown name 'alpah'; known names are: alpha, beta, mu, x",
        ),
        (
            {'face_body = "finger"': 'face_body = "fingr"'},
            r"contacts\[2\]\.face_body",
            r"'fingr'.*valid: .*finger",
        ),
        ({'plane = "xy"': 'plane = "xz"'}, r"analysis\.plane", r"'xz'.*valid: xy, yz, zx"),
        (
            {'bundled_urdf = "block_in_palm.urdf"': 'bundled_urdf = "palm.urdf"'},
            r"robot\.bundled_urdf",
            r"'palm.urdf'.*valid: block_in_palm.urdf",
        ),
        (
            {'bundled_urdf = "block_in_palm.urdf"': 'urdf = "missing.urdf"'},
            r"robot\.urdf",
            r"no such file",
        ),
        (
            {
                'q = ["x", 0.0, 1.0, 0.0, "atan2(alpha, x)"]': 'q = ["x", 0.0, 1.0, "atan2(alpha, x)"]'
            },
            r"plan\.q",
            r"must have 5 numbers, has 4",
        ),
        (
            {'q = ["x", 0.0, 1.0, 0.0, "atan2(alpha, x)"]': 'q = ["x", 0.0, 2.0, 0.0, 1.0]'},
            r"plan\.q",
            r"not a normalized configuration",
        ),
        (
            {'q = ["x", 0.0, 1.0, 0.0, "atan2(alpha, x)"]': "q = { block = [0.3, 0, 0] }"},
            r"plan\.q\.block",
            r"no joint of this name.*valid: block_planar, finger_joint",
        ),
        (
            {
                'q = ["x", 0.0, 1.0, 0.0, "atan2(alpha, x)"]': "q = { block_planar = [0.3, 0], finger_joint = 1.2 }"
            },
            r"plan\.q\.block_planar",
            r"Planar joint takes \[x, y, theta\]",
        ),
        (
            {"v = { finger_joint = -1.0 }": "v = { finger_joint = true }"},
            r"plan\.v\.finger_joint",
            r"must be a number or an arithmetic expression string \(got True\)",
        ),
        ({"samples = 30": "samples = 1"}, r"sweep\.samples", r"integer >= 2 \(got 1\)"),
        (
            {'parameter = "x"': 'parameter = "z"'},
            r"sweep\.parameter",
            r"'z'.*valid: alpha, beta, mu, x",
        ),
        ({"format = 1": "format = 2"}, r"scene\.format", r"format 1 \(got 2\)"),
        ({"mu = 0.5 ": 'mu = "half" '}, r"parameters\.mu", r"plain number"),
        (
            {"mu = 0.5 ": "sin = 0.5 "},
            r"parameters\.sin",
            r"must be an identifier and not a function",
        ),
    ],
)
def test_errors_quote_file_key_value_and_choices(tmp_path, replace, key, message):
    path = write(tmp_path, block_text(**{k.replace(" ", "__"): v for k, v in replace.items()}))
    with pytest.raises(SceneFileError) as caught:
        load(path).analyze()
    text = str(caught.value)
    assert text.startswith(f"{path}: "), text
    assert caught.value.file == str(path)
    import re

    assert re.search(key, caught.value.key), (caught.value.key, key)
    assert re.search(message, text), text


def test_core_errors_are_attributed_to_the_scene_file(tmp_path):
    # one contact made rolling: 4 constraint rows for 3 passive coordinates
    text = block_text(
        **{'mode = "sliding"\nmu = "mu"\n\n[roles]': 'mode = "rolling"\nmu = "mu"\n\n[roles]'}
    )
    path = write(tmp_path, text)
    with pytest.raises(SceneFileError, match=rf"^{path}: roles: .*contacts impose 4"):
        load(path).analyze()
    # the plan moves the block off the palm: the vertex-face check fails at analysis
    text = block_text(
        **{
            'q = ["x", 0.0, 1.0, 0.0, "atan2(alpha, x)"]': 'q = ["x", 0.1, 1.0, 0.0, "atan2(alpha, x)"]'
        }
    )
    path = write(tmp_path, text, "lifted.toml")
    with pytest.raises(
        SceneFileError, match=rf"^{path}: plan: contact 'left_palm': vertex is 0.1 m away from the face"
    ):
        load(path).analyze()


def test_not_toml_and_missing_sections(tmp_path):
    path = write(tmp_path, "[robot\nurdf = 1")
    with pytest.raises(SceneFileError, match=rf"^{path}: is not valid TOML: .*line 1"):
        load(path)
    path = write(tmp_path, '[robot]\nbundled_urdf = "block_in_palm.urdf"\n', "partial.toml")
    with pytest.raises(SceneFileError, match=r"roles: missing required key"):
        load(path)
    with pytest.raises(SceneFileError, match="no such scene file"):
        load(tmp_path / "absent.toml")


def test_unknown_parameter_override_lists_parameters():
    with pytest.raises(
        SceneFileError, match=r"parameters\.m: no such parameter.*valid: alpha, beta, mu, x"
    ):
        load(BLOCK).values({"m": 1.0})


def test_the_documented_scene_file_runs(tmp_path):
    """The scene-file example of docs/cli.md is the bundled block-in-palm, comments aside."""
    docs = Path(__file__).resolve().parent.parent / "docs" / "cli.md"
    blocks = docs.read_text().split("```toml\n")[1:]
    example = next(block.split("```")[0] for block in blocks if block.startswith("[scene]"))
    file = load(write(tmp_path, example, "documented.toml"))
    for x in (0.3, 0.8):
        assert_same_result(file.analyze({"x": x}), block_in_palm().analyze(x))


def test_geometry_contact_errors_name_the_pair_and_the_distance(tmp_path):
    geometry = bundled_files()["block_in_palm_geometry"].read_text()
    path = write(tmp_path, geometry.replace('a = "finger_stick"', 'a = "finger_stik"'))
    with pytest.raises(
        SceneFileError,
        match=r"contact_pairs: unknown geometry object 'finger_stik'.*"
        r"valid names are: block_box, finger_stick, palm",
    ):
        load(path).analyze()
    lifted = geometry.replace('q = ["x", 0.0, 1.0', 'q = ["x", 0.01, 1.0')
    path = write(tmp_path, lifted, "lifted.toml")
    with pytest.raises(
        SceneFileError,
        match=r"plan: contact 'palm': objects 'palm' and 'block_box' "
        r"are apart: signed distance 0.01 m",
    ):
        load(path).analyze()
    shapes = geometry.replace(
        "[robot]", '[[environment]]\nname = "wall"\nshape = "cone"\n\n[robot]'
    )
    with pytest.raises(
        SceneFileError,
        match=r"environment\[0\]\.shape: is not a valid choice "
        r"\(got 'cone'\); valid: box, cylinder, sphere, halfspace",
    ):
        load(write(tmp_path, shapes, "shapes.toml")).analyze()


def test_workpieces_are_composed_and_passive_by_default(tmp_path):
    """A box workpiece on a free-flyer over a halfspace floor joins the model, passive."""
    text = """
[parameters]
h = 0.05
[robot]
bundled_urdf = "block_in_palm.urdf"
[[workpieces]]
name = "crate"
shape = "box"
size = [0.2, 0.1, "2 * h"]
mass = 2.0
placement = { xyz = [3.0, 0.0, 0.0] }
[[environment]]
name = "floor"
shape = "halfspace"
normal = [0.0, 0.0, 1.0]
offset = 0.0
[roles]
finger_joint = "position"
[plan]
q = { crate_joint = [3.0, 0.0, "h", 0.0, 0.0, 0.0] }
v = { finger_joint = 1.0 }
"""
    pair = (
        '[[contact_pairs]]\nname = "rest"\na = "floor"\nb = "crate"\nmu = 0.5\nmode = "sliding"\n'
    )
    # the composed model has the crate's free-flyer, passive by default, next to the block's joint
    with pytest.raises(
        SceneFileError,
        match=r"roles: .*contacts impose 1 .* but 9 coordinates are "
        r"passive or effort-controlled \(block_planar, crate_joint\)",
    ):
        load(write(tmp_path, text + pair)).build()
    # a rolling face-on-floor contact of the crate alone: 4 corners x 3 rows = 12 rows vs 9
    rolling = text + pair.replace('mode = "sliding"', 'mode = "rolling"\npoints = 4')
    with pytest.raises(SceneFileError, match=r"contacts impose 12"):
        load(write(tmp_path, rolling, "rolling.toml")).build()


def test_exact_mode_from_a_scene_file(tmp_path):
    """`tolerances = { require_exact = true }` turns on the rational check; 1 is not a bool."""
    exact = load(write(tmp_path, BLOCK.read_text().replace(
        '\nplane = "xy"', '\nplane = "xy"\ntolerances = { require_exact = true }'
    )))
    result = exact.analyze()
    assert result.tolerances.require_exact and result.exact is not None and result.exact.holds
    assert result.verdict is Verdict.IMPOSSIBLE
    path = write(tmp_path, BLOCK.read_text().replace(
        '\nplane = "xy"', '\nplane = "xy"\ntolerances = { require_exact = 1 }'
    ), "one.toml")
    with pytest.raises(SceneFileError, match=r"analysis\.tolerances\.require_exact: must be true or false \(got 1\)"):
        load(path).analyze()
