"""Reading one table of a scene file: typed values, every error quoting file and key.

:class:`Reader` gives numbers (plain or arithmetic expressions, see
:mod:`jampin.files.scene_expression`), strings, arrays and sub-tables of a parsed TOML
table; each mistake is a :class:`SceneFileError` naming the file, the dotted key,
the offending value and the valid choices.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from jampin.exceptions import MISSING, SHOWN, SceneFileError
from jampin.files.scene_expression import ExpressionError, evaluate
from jampin.tolerances import UNIT_LENGTH


@dataclass
class Reader:
    """Typed access to one table of a scene file; every error quotes file and key.

    Attributes:
        file: the scene file's path.
        key: dotted key of this table ("" for the document).
        table: the table's content.
        parameters: parameter values for expressions.
        used: names of the parameters read so far (added to).
    """

    file: Path
    key: str
    table: Mapping[str, Any]
    parameters: Mapping[str, float]
    used: set[str]

    def where(self, key: str) -> str:
        """The dotted key of ``key`` in this table."""
        if not self.key:
            return key
        return f"{self.key}{key}" if key.startswith("[") else f"{self.key}.{key}"

    def error(self, key: str, message: str, value: object = MISSING, valid=None) -> SceneFileError:
        """A :class:`SceneFileError` at ``key`` of this table."""
        return SceneFileError(self.file, self.where(key), message, value, valid)

    def check_keys(self, allowed: Iterable[str], required: Iterable[str] = ()) -> None:
        """Refuse keys not in ``allowed`` and missing ``required`` ones, naming both at once.

        An unknown key is reported with the allowed keys it is close to (a misspelling),
        and with the required keys that are missing.
        """
        allowed = list(allowed)
        unknown = [key for key in self.table if key not in allowed]
        missing = [key for key in required if key not in self.table]
        if unknown:
            key = unknown[0]
            message = "unknown key" + self.close_to(key, allowed)
            if missing:
                message += f"; missing required {', '.join(map(repr, missing))}"
            raise self.error(key, message, valid=allowed)
        if missing:
            raise self.error(missing[0], "missing required key", valid=allowed)

    def close_to(self, key: str, choices: Iterable[str]) -> str:
        """`` (did you mean 'x'?)`` for the choices close to ``key`` ('' if none)."""
        close = difflib.get_close_matches(key, list(choices), n=3, cutoff=0.6)
        return f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""

    def missing(self, key: str, what: str = "key", valid=None) -> SceneFileError:
        """The error for a missing required ``key``, naming unknown keys close to it."""
        unknown = [k for k in self.table if difflib.get_close_matches(k, [key], n=1, cutoff=0.6)]
        hint = (
            f" (found the unknown {', '.join(map(repr, unknown))}: misspelled?)" if unknown else ""
        )
        return self.error(key, f"missing required {what}{hint}", valid=valid)

    def raw(self, key: str, default: object = MISSING) -> Any:
        """The value at ``key`` as parsed, or ``default``."""
        if key in self.table:
            return self.table[key]
        if default is MISSING:
            raise self.missing(key)
        return default

    def child(self, key: str, default: object = MISSING) -> Reader:
        """A reader for the sub-table at ``key``."""
        value = self.raw(key, {} if default is MISSING else default)
        if key not in self.table and default is MISSING:
            raise self.missing(key, "table")
        if not isinstance(value, Mapping):
            raise self.error(key, "must be a table", value)
        return Reader(self.file, self.where(key), value, self.parameters, self.used)

    def children(self, key: str) -> list[Reader]:
        """Readers for an array of tables (``[[key]]``), empty if absent."""
        value = self.raw(key, [])
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            raise self.error(key, f"must be an array of tables ([[{key}]] entries)", value)
        return [
            Reader(self.file, self.where(f"{key}[{i}]"), v, self.parameters, self.used)
            for i, v in enumerate(value)
        ]

    def number_value(self, value: Any, key: str) -> float | np.ndarray:
        """``value`` (a number or an expression string) as a float.

        An expression over a parameter given as an array (a chunk of a sweep)
        is an array of shape (B,) (:mod:`jampin.files.scene_expression`).
        """
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise self.error(key, "must be a number or an arithmetic expression string", value)
        if isinstance(value, str):
            try:
                return evaluate(value, self.parameters, self.used)
            except ExpressionError as error:
                raise self.error(key, f"expression {error}", value) from None
        if isinstance(value, int) and value.bit_length() > 1024:
            raise self.error(key, "is too large for a float (above 1.8e308)", value)
        if not math.isfinite(value):
            raise self.error(key, "must be finite", value)
        return float(value)

    def number_error(self, key: str, message: str, value: float) -> SceneFileError:
        """The error for the number ``value`` read at ``key``: an expression shows its value too."""
        raw = self.table.get(key)
        if isinstance(raw, str):
            shown = f"{value:.6g} from the expression {SHOWN.repr(raw)}"
            return self.error(key, f"{message} (got {shown})")
        return self.error(key, message, raw)

    def number(self, key: str, default: object = MISSING) -> float:
        """The number at ``key`` (``default`` if absent and given)."""
        if key not in self.table and default is not MISSING:
            return default
        return self.number_value(self.raw(key), key)

    def numbers(self, key: str, size: int | None = None, default: object = MISSING) -> np.ndarray:
        """The array of numbers at ``key``, shape (size,) if ``size`` is given (``default`` if absent)."""
        if key not in self.table and default is not MISSING:
            return default
        return self.numbers_value(self.raw(key), key, size)

    def numbers_value(self, value: Any, key: str, size: int | None = None) -> np.ndarray:
        """``value`` as an array of numbers, shape (size,) if ``size`` is given.

        Shape (B, size) if an element reads a parameter given as an array of B values.
        """
        if not isinstance(value, list):
            raise self.error(key, f"must be an array of {size or 'some'} numbers", value)
        if size is not None and len(value) != size:
            raise self.error(key, f"must have {size} numbers, has {len(value)}", value)
        return stack_numbers([self.number_value(v, f"{key}[{i}]") for i, v in enumerate(value)])

    @property
    def batch(self) -> int | None:
        """B if a parameter is given as an array of B values (a chunk of a sweep), else None."""
        return next((len(v) for v in self.parameters.values() if isinstance(v, np.ndarray)), None)

    def unit(self, key: str) -> np.ndarray:
        """The unit 3-vector at ``key`` (norm 1 within 1e-6), shape (3,)."""
        vector = self.numbers(key, 3)
        norm = float(np.linalg.norm(vector))
        if abs(norm - 1.0) > UNIT_LENGTH:
            raise self.error(key, f"must be a unit vector, has norm {norm:.6g}", self.raw(key))
        return vector

    def boolean(self, key: str, default: object = MISSING) -> bool:
        """The ``true``/``false`` at ``key`` (``default`` if absent)."""
        flag = self.raw(key, default)
        if not isinstance(flag, bool):
            raise self.error(key, "must be true or false", flag, ["true", "false"])
        return flag

    def child_value_string(self, values: list, key: str, choices: Sequence[str]) -> list[str]:
        """Each element of the array at ``key`` as one of ``choices``."""
        for i, value in enumerate(values):
            if value not in choices:
                raise self.error(f"{key}[{i}]", "is not a valid choice", value, choices)
        return list(values)

    def string(
        self, key: str, choices: Sequence[str] | None = None, default: object = MISSING
    ) -> str:
        """The string at ``key``, one of ``choices`` if given (``default`` if absent)."""
        if key not in self.table:
            if default is not MISSING:
                return default
            raise self.missing(key, valid=choices)
        value = self.raw(key)
        if not isinstance(value, str):
            raise self.error(key, "must be a string", value, choices)
        if choices is not None and value not in choices:
            raise self.error(key, "is not a valid choice", value, choices)
        return value


def stack_numbers(values: Sequence[float | np.ndarray]) -> np.ndarray:
    """Numbers as an array, shape (n,); shape (B, n) if some are arrays of B values
    (the numbers repeated along the first axis)."""
    arrays = [v for v in values if isinstance(v, np.ndarray)]
    if not arrays:
        return np.array(values, dtype=float)
    result = np.empty((len(arrays[0]), len(values)))
    for k, v in enumerate(values):
        result[:, k] = v
    return result
