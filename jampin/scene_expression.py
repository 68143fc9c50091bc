"""Numbers in scene files: plain numbers or arithmetic on named parameters.

A numeric value in a scene file may be a TOML number or a string holding an
arithmetic expression over the file's ``[parameters]``, e.g. ``"atan2(alpha, x)"``
or ``"beta / 2"``. Only arithmetic (``+ - * / ** %``, unary ``-``), numbers,
parameter names, the constants ``pi``, ``tau`` and ``e`` and the functions in
:data:`FUNCTIONS` are allowed; anything else is refused, so a scene file cannot
run code.
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable, Mapping

FUNCTIONS: dict[str, Callable[..., float]] = {
    "abs": abs,
    "acos": math.acos,
    "asin": math.asin,
    "atan": math.atan,
    "atan2": math.atan2,
    "cos": math.cos,
    "degrees": math.degrees,
    "exp": math.exp,
    "hypot": math.hypot,
    "log": math.log,
    "max": max,
    "min": min,
    "radians": math.radians,
    "sin": math.sin,
    "sqrt": math.sqrt,
    "tan": math.tan,
}
CONSTANTS: dict[str, float] = {"pi": math.pi, "tau": math.tau, "e": math.e}
RESERVED = frozenset(FUNCTIONS) | frozenset(CONSTANTS)

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: operator.pow,
    ast.Mod: operator.mod,
}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}


class ExpressionError(ValueError):
    """An expression that is malformed, uses something not allowed, or fails to evaluate."""


def evaluate(text: str, parameters: Mapping[str, float], used: set[str] | None = None) -> float:
    """Evaluate an arithmetic expression over ``parameters``.

    Args:
        text: the expression, e.g. ``"atan2(alpha, x)"``.
        parameters: parameter values by name.
        used: if given, the names of the parameters the expression reads are added to it.

    Raises:
        ExpressionError: naming what is wrong (unknown name, listing the known ones;
            a construct that is not arithmetic; a math domain error).
    """
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as error:
        raise ExpressionError(f"not an arithmetic expression ({error.msg})") from None
    try:
        value = _eval(tree.body, parameters, used)
    except (ArithmeticError, ValueError, TypeError) as error:
        if isinstance(error, ExpressionError):
            raise
        raise ExpressionError(f"cannot be evaluated: {error}") from None
    value = float(value)
    if not math.isfinite(value):
        raise ExpressionError(f"evaluates to {value}, not a finite number")
    return value


def _eval(node: ast.AST, parameters: Mapping[str, float], used: set[str] | None) -> float:
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return node.value
    if isinstance(node, ast.Name):
        if node.id in parameters:
            if used is not None:
                used.add(node.id)
            return parameters[node.id]
        if node.id in CONSTANTS:
            return CONSTANTS[node.id]
        known = sorted(parameters) + sorted(CONSTANTS)
        raise ExpressionError(
            f"unknown name {node.id!r}; known names are: {', '.join(known)} "
            "(declare parameters in [parameters])"
        )
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _BINARY[type(node.op)](
            _eval(node.left, parameters, used), _eval(node.right, parameters, used)
        )
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_eval(node.operand, parameters, used))
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        if node.func.id not in FUNCTIONS:
            raise ExpressionError(
                f"unknown function {node.func.id!r}; allowed: {', '.join(sorted(FUNCTIONS))}"
            )
        return FUNCTIONS[node.func.id](*(_eval(a, parameters, used) for a in node.args))
    raise ExpressionError(
        f"{ast.unparse(node)!r} is not allowed: only numbers, parameter names, + - * / ** %, "
        f"and the functions {', '.join(sorted(FUNCTIONS))}"
    )
