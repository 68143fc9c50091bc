"""Numbers in scene files: arithmetic on parameters, and nothing else."""

from __future__ import annotations

import math

import pytest

from jampin.scene_expression import ExpressionError, evaluate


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
