"""Numbers in scene files: plain numbers or arithmetic on named parameters.

A numeric value in a scene file may be a TOML number or a string holding an
arithmetic expression over the file's ``[parameters]``, e.g. ``"atan2(alpha, x)"``
or ``"beta / 2"``. Only arithmetic (``+ - * / ** %``, unary ``-``), numbers,
parameter names, the constants ``pi``, ``tau`` and ``e`` and the functions in
:data:`FUNCTIONS` are allowed; anything else is refused, so a scene file cannot
run code.

The work is bounded before it is done: an expression has at most
:data:`MAX_LENGTH` characters and its syntax tree at most :data:`MAX_DEPTH`
levels; every number is a float and every intermediate value must be finite,
so ``9 ** 9 ** 9`` or ``10 ** 400`` overflow at once instead of building huge
integers, and ``(-8) ** 0.5`` is a domain error instead of a complex number.

A parameter may also be an array of values, shape (B,) (a chunk of a sweep):
the expression is then evaluated once over the array and gives an array,
element for element equal to evaluating it at each value (``+ - * /`` in
numpy, which rounds as Python does; every other operation and function by the
same ``math`` call per element). Every intermediate array must be finite; an
error names the expression, not the value (evaluate that value alone to learn
which one and why).
"""

from __future__ import annotations

import ast
import math
import operator
from collections.abc import Callable, Mapping
from functools import lru_cache

import numpy as np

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
MAX_LENGTH = 500
"""Longest expression [characters]: far beyond any formula of a plan, short enough to parse at once."""
MAX_DEPTH = 100
"""Deepest syntax tree [levels]: a level per operator or call (a sum of n terms has n)."""

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
    ast.Pow: math.pow,
    ast.Mod: operator.mod,
}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}
_EXACT_IN_NUMPY = frozenset({operator.add, operator.sub, operator.mul, operator.truediv})
"""Operations numpy rounds exactly as Python floats do (IEEE 754); the rest go per element."""

Value = float | np.ndarray
"""A number, or the numbers of a chunk of a sweep, shape (B,)."""


class ExpressionError(ValueError):
    """An expression that is malformed, uses something not allowed, or fails to evaluate."""


def evaluate(text: str, parameters: Mapping[str, Value], used: set[str] | None = None) -> Value:
    """Evaluate an arithmetic expression over ``parameters``.

    Args:
        text: the expression, e.g. ``"atan2(alpha, x)"``.
        parameters: parameter values by name (numbers, or arrays of shape (B,):
            then the result is an array of shape (B,) if it reads one of them).
        used: if given, the names of the parameters the expression reads are added to it.

    Raises:
        ExpressionError: naming what is wrong (unknown name, listing the known ones;
            a construct that is not arithmetic; a math domain error or overflow;
            an expression longer than :data:`MAX_LENGTH` or deeper than :data:`MAX_DEPTH`).
    """
    tree = _parsed(text.strip())
    try:
        return _eval(tree.body, parameters, used)
    except ExpressionError:
        raise
    except (ArithmeticError, ValueError, TypeError) as error:
        raise ExpressionError(f"cannot be evaluated: {error}") from None


@lru_cache(maxsize=1024)
def _parsed(text: str) -> ast.Expression:
    """The checked syntax tree of ``text`` (parsed once per distinct text; never mutated)."""
    if len(text) > MAX_LENGTH:
        raise ExpressionError(
            f"is {len(text)} characters long; at most {MAX_LENGTH} are allowed "
            "(split it into [parameters])"
        )
    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as error:
        raise ExpressionError(f"not an arithmetic expression ({error.msg})") from None
    except (RecursionError, MemoryError):
        raise ExpressionError(f"nests deeper than {MAX_DEPTH} levels") from None
    depth = _depth(tree.body)
    if depth > MAX_DEPTH:
        raise ExpressionError(f"nests {depth} levels deep; at most {MAX_DEPTH} are allowed")
    return tree


def _depth(root: ast.AST) -> int:
    """Levels of the tree under ``root`` (iterative, so any depth is measured safely)."""
    deepest, stack = 0, [(root, 1)]
    while stack:
        node, level = stack.pop()
        deepest = max(deepest, level)
        stack.extend((child, level + 1) for child in ast.iter_child_nodes(node))
    return deepest


def _apply(function: Callable[..., float], arguments: list[Value], node: ast.AST) -> Value:
    """``function(*arguments)`` as a finite float; an overflow or domain error names ``node``.

    With an array among the arguments, the result is the array of ``function``
    per element (numpy for the operations of :data:`_EXACT_IN_NUMPY`), every
    element finite.
    """
    try:
        if any(isinstance(a, np.ndarray) for a in arguments):
            value = _per_element(function, arguments)
        else:
            value = float(function(*arguments))
    except OverflowError:
        value = math.inf
    except ZeroDivisionError:
        raise ExpressionError(
            f"cannot be evaluated: {ast.unparse(node)!r} divides by zero"
        ) from None
    except ValueError as error:
        raise ExpressionError(
            f"cannot be evaluated: {ast.unparse(node)!r} is undefined ({error})"
        ) from None
    if not bool(np.all(np.isfinite(value))):
        raise ExpressionError(
            f"cannot be evaluated: {ast.unparse(node)!r} is not a finite number "
            "(it overflows 1.8e308 or is NaN)"
        )
    return value


def _per_element(function: Callable[..., float], arguments: list[Value]) -> np.ndarray:
    """``function`` over arrays of shape (B,) (and numbers), equal per element to the scalar call."""
    if function in _EXACT_IN_NUMPY:
        with np.errstate(all="ignore"):  # inf and NaN are refused by the caller
            return np.asarray(function(*arguments), dtype=float)
    size = next(len(a) for a in arguments if isinstance(a, np.ndarray))
    columns = [a.tolist() if isinstance(a, np.ndarray) else [a] * size for a in arguments]
    # map calls the function per element without a Python-level loop; np.array(dtype=float)
    # converts each result as float() does
    return np.array(list(map(function, *columns)), dtype=float)


def _eval(node: ast.AST, parameters: Mapping[str, Value], used: set[str] | None) -> Value:
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        if (isinstance(node.value, int) and node.value.bit_length() > 1024) or not math.isfinite(
            node.value
        ):
            raise ExpressionError("has a number too large for a float (above 1.8e308)")
        return float(node.value)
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
        left, right = _eval(node.left, parameters, used), _eval(node.right, parameters, used)
        return _apply(_BINARY[type(node.op)], [left, right], node)
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        return _UNARY[type(node.op)](_eval(node.operand, parameters, used))
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
        if node.func.id not in FUNCTIONS:
            raise ExpressionError(
                f"unknown function {node.func.id!r}; allowed: {', '.join(sorted(FUNCTIONS))}"
            )
        arguments = [_eval(a, parameters, used) for a in node.args]
        return _apply(FUNCTIONS[node.func.id], arguments, node)
    raise ExpressionError(
        f"{ast.unparse(node)!r} is not allowed: only numbers, parameter names, + - * / ** %, "
        f"and the functions {', '.join(sorted(FUNCTIONS))}"
    )
