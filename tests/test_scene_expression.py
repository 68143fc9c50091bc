"""Numbers in scene files: arithmetic on parameters, and nothing else."""

from __future__ import annotations

import math

import numpy as np
import pytest

from jampin.files.scene_expression import ExpressionError, evaluate


def test_expressions_evaluate_with_parameters_and_record_use():
    used: set[str] = set()
    assert evaluate(
        "atan2(alpha, x) + pi", {"alpha": 1.0, "x": 0.5, "y": 2.0}, used
    ) == pytest.approx(math.atan2(1.0, 0.5) + math.pi)
    assert used == {"alpha", "x"}
    assert evaluate("-beta / 2 ** 2", {"beta": 2.0}) == -0.5


@pytest.mark.parametrize(
    "text, message",
    [
        ("alpah * 2", r"unknown name 'alpah'; known names are: alpha"),
        ("__import__('os')", r"unknown function '__import__'"),
        ("__import__('os').getcwd()", r"is not allowed"),
        ("alpha.real", r"is not allowed"),
        ("1 / 0", r"cannot be evaluated"),
        ("sqrt(-1)", r"cannot be evaluated"),
        ("2 +", r"not an arithmetic expression"),
        ("exp(1000)", r"cannot be evaluated|not a finite number"),
    ],
)
def test_bad_expressions_are_named(text, message):
    with pytest.raises(ExpressionError, match=message):
        evaluate(text, {"alpha": 1.0})


@pytest.mark.parametrize(
    "text, message",
    [
        ("9 ** 9 ** 9", r"'9 \*\* 9 \*\* 9' is not a finite number"),  # no huge integer built
        ("10 ** 400", r"is not a finite number \(it overflows"),
        ("2 ** 1024", r"is not a finite number \(it overflows"),
        ("(-8) ** 0.5", r"'\(-8\) \*\* 0.5' is undefined"),  # not a complex number
        ("1" * 400, r"a number too large for a float"),
        ("1e400", r"a number too large for a float"),
        ("x/0", r"'x / 0' divides by zero"),
        ("1e308 * 10 - 1e308 * 10", r"'1e\+308 \* 10' is not a finite number"),
        ("+".join(["x"] * 1000), r"1999 characters long; at most 500"),
        ("-" * 1000 + "1", r"1001 characters long; at most 500"),
        ("-" * 200 + "1", r"nests 201 levels deep; at most 100"),
        ("max()", r"cannot be evaluated"),
    ],
)
def test_expressions_that_would_hang_or_crash_are_refused_before_the_work(text, message):
    with pytest.raises(ExpressionError, match=message):
        evaluate(text, {"x": 1.0})


def test_limits_leave_ordinary_arithmetic_alone():
    from jampin.files.scene_expression import MAX_DEPTH, MAX_LENGTH

    assert evaluate("-" * (MAX_DEPTH - 1) + "1", {}) == -1.0
    assert evaluate("+".join(["x"] * (MAX_DEPTH - 1)), {"x": 0.5}) == (MAX_DEPTH - 1) / 2
    assert evaluate("(" * 200 + "x" + ")" * 200, {"x": 2.0}) == 2.0  # parentheses add no level
    assert len("(" * 200 + "x" + ")" * 200) <= MAX_LENGTH
    assert evaluate("2 ** 10 + 7 % 3 - -7 % 3", {}) == 1023.0
    assert evaluate("2 ** -1074", {}) == 5e-324  # underflow to a subnormal is a finite number


ARRAY_EXPRESSIONS = [
    "atan2(alpha, x) + pi",
    "-x / 2 ** 2 - alpha * x",
    "x ** 1.5 + x % 0.3 + abs(-x)",
    "hypot(x, alpha) * sin(x) - cos(x) / tan(x + 0.1)",
    "exp(x) + log(x) + sqrt(x) + degrees(x) - radians(alpha)",
    "max(x, 0.5, alpha / 3) - min(x, 0.5) + asin(x / 2) + acos(x / 2) + atan(x)",
    "alpha * 3",  # reads no array: a number
]


@pytest.mark.parametrize("text", ARRAY_EXPRESSIONS)
def test_an_expression_over_an_array_equals_it_at_each_value(text):
    x = np.random.default_rng(3).uniform(0.01, 1.9, 500)
    used: set[str] = set()
    got = evaluate(text, {"alpha": 1.3, "x": x}, used)
    used_one: set[str] = set()
    want = [evaluate(text, {"alpha": 1.3, "x": value}, used_one) for value in x.tolist()]
    assert used == used_one
    if "x" in used:
        assert isinstance(got, np.ndarray) and got.shape == x.shape
        assert got.tolist() == want  # exactly, not approximately
    else:
        assert isinstance(got, float) and got == want[0]


@pytest.mark.parametrize(
    "text, bad",
    [("1 / (x - 0.5)", 0.5), ("sqrt(x - 1)", 0.5), ("log(x)", 0.0), ("x % (x - 0.5)", 0.5),
     ("exp(1000 * x)", 2.0), ("max(x)", None)],
)
def test_an_array_with_a_bad_value_is_refused_as_that_value_alone_is(text, bad):
    x = np.array([0.7, 0.9, 1.0] + ([] if bad is None else [bad]))
    with pytest.raises(ExpressionError, match="cannot be evaluated"):
        evaluate(text, {"x": x})
    with pytest.raises(ExpressionError, match="cannot be evaluated"):
        evaluate(text, {"x": float(x[-1])})
