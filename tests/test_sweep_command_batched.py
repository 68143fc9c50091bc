"""``jampin sweep`` in batches gives what the per-value path gave, on every bundled scene file."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jampin.cli.sweep import boundary_search, stream_sweep
from jampin.files.scene_batch import SceneFileBatch, stack_points
from jampin.files.scene_file import CONFIGURATION, SceneFileError, bundled_files, load
from jampin.files.scene_file_sweep import SceneFileSweep
from jampin.plan.boundaries import find_boundaries
from jampin.plan.sweep import collect

FIELDS = ("s", "margins", "intensities", "position_efforts", "jamming_matrices",
          "failed_condition", "statics_condition")


def short_sweep(name: str) -> tuple[str, np.ndarray]:
    """The file's own sweep parameter over at most 12 of its values."""
    spec = load(bundled_files()[name]).sweep
    values = spec.values
    return spec.parameter, values[np.linspace(0, len(values) - 1, min(12, len(values))).astype(int)]


@pytest.mark.parametrize("name", sorted(bundled_files()))
def test_batched_sweep_equals_per_value(name: str) -> None:
    file = load(bundled_files()[name])
    parameter, s = short_sweep(name)
    done = stream_sweep(file, parameter, s, {}, False, keep=True, assemble=True)
    swept, failures, results = done.swept, done.failures, done.results
    one_by_one = SceneFileSweep(file.path.resolve(), parameter, {})
    expected = [one_by_one(float(v)) for v in s]
    reference = collect(s, expected, 0.0)
    assert swept.verdicts == reference.verdicts
    for field in FIELDS:
        np.testing.assert_array_equal(getattr(swept, field), getattr(reference, field), err_msg=field)
    assert (swept.matrix_rows, swept.matrix_columns) == (reference.matrix_rows, reference.matrix_columns)
    assert [None if f is None else (f.condition, f.where) for f in failures] == [
        None if r.failure is None else (r.failure.condition, r.failure.where) for r in expected
    ]
    for got, want in zip(results, expected):
        assert got.verdict is want.verdict and got.failure == want.failure
        for name in ("witness", "certificate", "intensities"):
            a, b = getattr(got, name), getattr(want, name)
            assert (a is None and b is None) or np.array_equal(a, b), name
        assert got.proof_value == want.proof_value or np.isnan(want.proof_value)
        assert got.method == want.method and got.undeclared_touching == want.undeclared_touching
    # the batched path is the one taken (the analyzer of these sweeps does not depend on s)
    batch = SceneFileBatch(file, parameter, file.values({}))
    assert batch.batched == (parameter == CONFIGURATION or parameter not in file.model_parameters)
    if batch.batched:
        assert batch.analyze(s) is not None


def test_model_parameter_sweep_goes_value_by_value() -> None:
    file = load(bundled_files()["block_in_palm"])
    s = np.array([0.3, 0.5, 0.8])
    assert not SceneFileBatch(file, "mu", file.values({})).batched
    done = stream_sweep(file, "mu", s, {}, False, assemble=True)
    swept, failures = done.swept, done.failures
    one_by_one = SceneFileSweep(file.path.resolve(), "mu", {})
    reference = collect(s, [one_by_one(float(v)) for v in s], 0.0)
    assert swept.verdicts == reference.verdicts
    np.testing.assert_array_equal(swept.margins, reference.margins)


@pytest.mark.parametrize("name", ["block_in_palm", "peg_in_hole"])
def test_batched_bisection_finds_what_the_serial_one_finds(name: str) -> None:
    file = load(bundled_files()[name])
    spec = file.sweep
    swept = stream_sweep(file, spec.parameter, spec.values, {}, False, assemble=True).swept
    batched = boundary_search(file, spec.parameter, spec.values, {}, swept)
    serial = find_boundaries(
        SceneFileSweep(file.path.resolve(), spec.parameter, {}),
        spec.span[0], spec.span[1], tol=1e-9, samples=spec.samples, initial=swept,
    )
    assert batched.evaluations == serial.evaluations
    assert [(b.lo, b.hi, b.left_state, b.right_state, b.cause) for b in batched] == [
        (b.lo, b.hi, b.left_state, b.right_state, b.cause) for b in serial
    ]
    assert batched.sign_changes == serial.sign_changes


PLAN_PARAMETERS = [
    (name, parameter)
    for name, path in sorted(bundled_files().items())
    for parameter in sorted(load(path).parameters)
]


@pytest.mark.parametrize("name, parameter", PLAN_PARAMETERS)
def test_plan_points_over_an_array_equal_the_points_one_by_one(name: str, parameter: str) -> None:
    """Every bundled file, every parameter it can sweep without rebuilding the model."""
    file = load(bundled_files()[name])
    batch = SceneFileBatch(file, parameter, file.values({}))
    if not batch.batched:
        pytest.skip(f"{parameter} changes the model: swept value by value")
    default = file.parameters[parameter]
    s = default + np.linspace(-0.05, 0.05, 9) * max(abs(default), 1.0)
    got, want = batch.plan_batch(s), stack_points(batch.points(s))
    np.testing.assert_array_equal(got.q, want.q)
    assert got.q.shape == (len(s), file.build().analyzer.model.nq)
    assert got.jammed == want.jammed
    for mine, theirs in ((got.v_plan, want.v_plan), (got.tau, want.tau)):
        assert (mine is None) == (theirs is None)
        if mine is not None:
            assert list(mine) == list(theirs)
            for joint in theirs:
                np.testing.assert_array_equal(mine[joint], theirs[joint], err_msg=joint)


def test_configuration_list_points_are_stacked_one_by_one() -> None:
    file = load(bundled_files()["panda_push"])
    batch = SceneFileBatch(file, CONFIGURATION, file.values({}))
    s = np.arange(file.sweep.samples, dtype=float)
    got, want = batch.plan_batch(s), stack_points(batch.points(s))
    np.testing.assert_array_equal(got.q, want.q)


def test_a_bad_value_in_a_chunk_is_reported_as_the_per_value_sweep_reports_it(tmp_path: Path) -> None:
    """The array path refuses the chunk; the chunk goes value by value and names key and value."""
    text = bundled_files()["block_in_palm"].read_text().replace(
        '"atan2(alpha, x)"', '"atan2(alpha, x) + 0 / (x - 0.5)"'
    )
    path = tmp_path / "bad.toml"
    path.write_text(text)
    file = load(path)
    s = np.array([0.3, 0.4, 0.5, 0.6])
    assert SceneFileBatch(file, "x", file.values({})).analyze(s) is None
    with pytest.raises(SceneFileError) as per_value:
        SceneFileSweep(path.resolve(), "x", {})(0.5)
    with pytest.raises(SceneFileError) as chunked:
        SceneFileSweep(path.resolve(), "x", {}).chunk(s)
    assert chunked.value.key == per_value.value.key == "plan.q[4]"
    assert str(chunked.value) == str(per_value.value)
    assert "at x = 0.5" in str(chunked.value) and "divides by zero" in str(chunked.value)
    assert SceneFileBatch(file, "x", file.values({})).analyze(np.array([0.3, 0.6])) is not None


def test_rows_of_configurations_are_normalized_as_pinocchio_says_row_by_row() -> None:
    import pinocchio as pin

    from jampin.files.scene_values import normalized

    model = load(bundled_files()["block_in_palm"]).build().analyzer.model  # planar + revolute
    theta = np.linspace(-3.0, 3.0, 50)
    q = np.stack([theta, 0 * theta, np.cos(theta), np.sin(theta), theta], axis=1)
    assert normalized(model, q) and all(pin.isNormalized(model, row, 1e-9) for row in q)
    q[17, 2] *= 1.0 + 1e-6  # one cos, sin pair not unit
    assert not normalized(model, q) and not pin.isNormalized(model, q[17], 1e-9)
    constant = np.tile([0.3, 0.0, 1.0, 0.0, 0.2], (40, 1))
    constant[:, 0] = np.linspace(0.0, 1.0, 40)  # only a Euclidean coordinate varies
    assert normalized(model, constant)
    constant[:, 3] = 1e-3
    assert not normalized(model, constant)
