"""The compiled ``repr`` of a float64 is Python's ``repr``, character for character."""

from __future__ import annotations

import numpy as np
import pytest
from numba import njit

from jampin.files.float_text import write_int, write_repr


@njit(cache=True)
def _write_all(values, out, ends):
    at = 0
    for i in range(len(values)):
        at = write_repr(out, at, values[i])
        ends[i] = at
    return at


def texts(values: np.ndarray) -> list[str]:
    out = np.zeros(25 * len(values), dtype=np.uint8)
    ends = np.zeros(len(values), dtype=np.int64)
    text = out[: _write_all(values, out, ends)].tobytes().decode("ascii")
    starts = [0] + ends[:-1].tolist()
    return [text[a:b] for a, b in zip(starts, ends.tolist())]


SPECIAL = [0.0, -0.0, np.nan, -np.nan, np.inf, -np.inf, 5e-324, -5e-324, 1e-323,
           2.2250738585072014e-308, 2.225073858507201e-308, 1.7976931348623157e308,
           1e16, 1e15, 9.999999999999999e15, 1e-4, 1e-5, 9.99999e-5, 0.1, 0.2, 0.3, 1 / 3,
           2.0**53, 2.0**53 + 2, 9007199254740993.0, 123456789012345678.0, 1e22, 1e23,
           0.5, 100.0, 1.5e-7, 12345.678, -1.432142857142857, 0.7500090000900009]


def distributions(seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    n = 40_000
    return {
        "special": np.array(SPECIAL),
        "normal": rng.standard_normal(n),
        "any exponent": rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n),
        "any bits": rng.integers(0, 0x7FF0_0000_0000_0000, n, dtype=np.int64).view(np.float64),
        "subnormal": rng.integers(1, 1 << 52, n, dtype=np.int64).view(np.float64),
        "integers": rng.integers(-(10**17), 10**17, n).astype(float),
        "short decimals": np.round(rng.uniform(-1000, 1000, n), 3),
        "powers": np.array([10.0**k for k in range(-323, 309)] + [2.0**k for k in range(-1074, 1024)]),
        "neighbours of powers of ten": np.nextafter(
            np.repeat([10.0**k for k in range(-300, 300)], 2), np.tile([0.0, np.inf], 600)),
    }


@pytest.mark.parametrize("seed", [0, 1])
def test_every_kind_of_float_reads_as_python_repr(seed: int) -> None:
    for name, values in distributions(seed).items():
        got, want = texts(values), list(map(repr, values.tolist()))
        wrong = [(v, g, w) for v, g, w in zip(values.tolist(), got, want) if g != w]
        assert not wrong, (name, wrong[:5])
        assert all(float(g) == v or v != v for g, v in zip(got, values.tolist()))


def test_integers_read_as_str() -> None:
    values = np.array([0, 1, -1, 9, 10, 3, 123456789, -(2**62), 2**63 - 1], dtype=np.int64)

    @njit
    def one(value):
        out = np.zeros(24, dtype=np.uint8)
        return out[: write_int(out, 0, value)]

    assert [one(v).tobytes().decode() for v in values] == [str(v) for v in values.tolist()]
