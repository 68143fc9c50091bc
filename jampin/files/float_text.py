"""Numbers as text, compiled: the shortest decimal that reads back as the same float.

:func:`write_repr` writes ``repr(x)`` of a float64 into a byte buffer, the same
characters as Python's ``repr`` (shortest round-trip digits, the nearest of
them to x; fixed notation for decimal exponents -4 to 16, ``1e-05`` form
otherwise; ``nan``, ``inf``, ``-0.0``). The digits come from the Ryū
algorithm (U. Adams, "Ryū: fast float-to-string conversion", PLDI 2018):
x = m·2^e is multiplied by a 125-bit approximation of 5^q or 5^-q (tables
computed here exactly with Python integers) so that the interval of decimals
that read back as x is known, and digits are removed while the interval
still holds one. ``tests/test_float_text.py`` compares it with ``repr``.
"""

from __future__ import annotations

import numpy as np

from jampin.compiled import kernel

POW5_INV_BITS = 125
POW5_BITS = 125
MASK32 = (1 << 32) - 1
MASK64 = (1 << 64) - 1


def _tables() -> tuple[np.ndarray, np.ndarray]:
    """5^-q as ceil(2^(bits(5^q) - 1 + 125) / 5^q), q < 342, and 5^i to 125 bits, i < 326: (n, 2) uint64."""
    inverse = np.zeros((342, 2), dtype=np.uint64)
    for q in range(342):
        power = 5**q
        value = ((1 << (power.bit_length() - 1 + POW5_INV_BITS)) // power) + 1
        inverse[q] = (value & MASK64, value >> 64)
    direct = np.zeros((326, 2), dtype=np.uint64)
    for i in range(326):
        power = 5**i
        shift = power.bit_length() - POW5_BITS
        value = power >> shift if shift >= 0 else power << -shift
        direct[i] = (value & MASK64, value >> 64)
    return inverse, direct


POW5_INV_SPLIT, POW5_SPLIT = _tables()
U0, U1, U2, U4, U5, U10, U32, U63, U64, U100 = (np.uint64(v) for v in (0, 1, 2, 4, 5, 10, 32, 63, 64, 100))
UMASK32 = np.uint64(MASK32)
MANTISSA_MASK = np.uint64((1 << 52) - 1)
HIDDEN = np.uint64(1 << 52)


@kernel()  # not inlined: numba compiles an inlined body once per call site
def _umul128(a, b):
    """(low, high) 64-bit words of the 128-bit product of two uint64."""
    a_lo, a_hi = a & UMASK32, a >> U32
    b_lo, b_hi = b & UMASK32, b >> U32
    lo_lo, hi_lo = a_lo * b_lo, a_hi * b_lo
    lo_hi, hi_hi = a_lo * b_hi, a_hi * b_hi
    middle = (lo_lo >> U32) + (hi_lo & UMASK32) + lo_hi
    low = (middle << U32) | (lo_lo & UMASK32)
    high = hi_hi + (hi_lo >> U32) + (middle >> U32)
    return low, high


@kernel()  # not inlined: numba compiles an inlined body once per call site
def _mul_shift(m, mul_lo, mul_hi, j):
    """(m · mul) >> j for a 125-bit ``mul`` and 64 < j < 128 (m < 2^55)."""
    _, high0 = _umul128(m, mul_lo)
    low2, high2 = _umul128(m, mul_hi)
    total_lo = high0 + low2
    total_hi = high2 + (U1 if total_lo < high0 else U0)
    shift = np.uint64(j - 64)
    return (total_hi << (U64 - shift)) | (total_lo >> shift)


@kernel()  # not inlined: numba compiles an inlined body once per call site
def _pow5_factor(value):
    count = 0
    while value % U5 == U0:
        value //= U5
        count += 1
    return count


@kernel()
def _shortest(bits):
    """Ryū: (digits, exponent) with x = digits · 10^exponent, the shortest round-trip decimal."""
    mantissa = bits & MANTISSA_MASK
    exponent = int((bits >> np.uint64(52)) & np.uint64(0x7FF))
    if exponent == 0:
        e2 = 1 - 1023 - 52 - 2
        m2 = mantissa
    else:
        e2 = exponent - 1023 - 52 - 2
        m2 = HIDDEN | mantissa
    accept = (m2 & U1) == U0
    mv = U4 * m2
    mm_shift = U1 if (mantissa != U0 or exponent <= 1) else U0
    vm_zeros = False
    vr_zeros = False
    if e2 >= 0:
        q = ((e2 * 78913) >> 18) - (1 if e2 > 3 else 0)
        e10 = q
        k = POW5_INV_BITS + _pow5bits_jit(q) - 1
        j = -e2 + q + k
        lo, hi = POW5_INV_SPLIT[q, 0], POW5_INV_SPLIT[q, 1]
        vr = _mul_shift(mv, lo, hi, j)
        vp = _mul_shift(mv + U2, lo, hi, j)
        vm = _mul_shift(mv - U1 - mm_shift, lo, hi, j)
        if q <= 21:
            if mv % U5 == U0:
                vr_zeros = _pow5_factor(mv) >= q
            elif accept:
                vm_zeros = _pow5_factor(mv - U1 - mm_shift) >= q
            else:
                vp -= U1 if _pow5_factor(mv + U2) >= q else U0
    else:
        q = ((-e2 * 732923) >> 20) - (1 if -e2 > 1 else 0)
        e10 = q + e2
        i = -e2 - q
        k = _pow5bits_jit(i) - POW5_BITS
        j = q - k
        lo, hi = POW5_SPLIT[i, 0], POW5_SPLIT[i, 1]
        vr = _mul_shift(mv, lo, hi, j)
        vp = _mul_shift(mv + U2, lo, hi, j)
        vm = _mul_shift(mv - U1 - mm_shift, lo, hi, j)
        if q <= 1:
            vr_zeros = True
            if accept:
                vm_zeros = mm_shift == U1
            else:
                vp -= U1
        elif q < 63:
            vr_zeros = (mv & ((U1 << np.uint64(q)) - U1)) == U0
    removed = 0
    last = U0
    if vm_zeros or vr_zeros:
        # while the interval holds a shorter decimal, then (vm exact) while vm ends in 0;
        # once the first condition fails it stays false
        while vp // U10 > vm // U10 or (vm_zeros and vm % U10 == U0):
            vm_zeros = vm_zeros and vm % U10 == U0
            vr_zeros = vr_zeros and last == U0
            last = vr % U10
            vr //= U10
            vp //= U10
            vm //= U10
            removed += 1
        if vr_zeros and last == U5 and vr % U2 == U0:
            last = U4
        up = (vr == vm and (not accept or not vm_zeros)) or last >= U5
        output = vr + (U1 if up else U0)
    else:
        up = False
        if vp // U100 > vm // U100:
            up = vr % U100 >= np.uint64(50)
            vr //= U100
            vp //= U100
            vm //= U100
            removed += 2
        while vp // U10 > vm // U10:
            up = vr % U10 >= U5
            vr //= U10
            vp //= U10
            vm //= U10
            removed += 1
        output = vr + (U1 if (vr == vm or up) else U0)
    return output, e10 + removed


@kernel()  # not inlined: numba compiles an inlined body once per call site
def _pow5bits_jit(e):
    return ((e * 1217359) >> 19) + 1


POWERS_OF_TEN = np.array([10**k for k in range(20)], dtype=np.uint64)
DIGIT_PAIRS = np.frombuffer(b"".join(b"%02d" % k for k in range(100)), dtype=np.uint8).copy()


@kernel()
def _write_digits(out, at, value):
    """The decimal digits of ``value`` (uint64) at ``out[at:]``, two at a time; returns the new end."""
    count = 1
    while count < 20 and value >= POWERS_OF_TEN[count]:
        count += 1
    end = at + count
    place = end
    while value >= U100:
        pair = 2 * int(value % U100)
        value //= U100
        place -= 2
        out[place], out[place + 1] = DIGIT_PAIRS[pair], DIGIT_PAIRS[pair + 1]
    if value >= U10:
        pair = 2 * int(value)
        out[place - 2], out[place - 1] = DIGIT_PAIRS[pair], DIGIT_PAIRS[pair + 1]
    else:
        out[place - 1] = np.uint8(48 + int(value))
    return end


U8DIGITS = np.uint64(100_000_000)
U32_100, U32_10000 = np.uint32(100), np.uint32(10000)


@kernel(inline="always")
def _decimal_length(value):
    """Decimal digits of ``value`` (uint64 below 10^17, as Ryū's digits are), at least 1."""
    if value >= POWERS_OF_TEN[16]:
        return 17
    if value >= POWERS_OF_TEN[15]:
        return 16
    count = 1
    while count < 15 and value >= POWERS_OF_TEN[count]:
        count += 1
    return count


@kernel(inline="always")
def _put_eight(out, end, chunk):
    """The eight decimal digits of ``chunk`` (below 10^8, leading zeros written) at ``out[end - 8:end]``."""
    c = np.uint32(chunk)
    high, low = c // U32_10000, c % U32_10000
    a, b = 2 * int(low // U32_100), 2 * int(low % U32_100)
    out[end - 4], out[end - 3] = DIGIT_PAIRS[a], DIGIT_PAIRS[a + 1]
    out[end - 2], out[end - 1] = DIGIT_PAIRS[b], DIGIT_PAIRS[b + 1]
    a, b = 2 * int(high // U32_100), 2 * int(high % U32_100)
    out[end - 8], out[end - 7] = DIGIT_PAIRS[a], DIGIT_PAIRS[a + 1]
    out[end - 6], out[end - 5] = DIGIT_PAIRS[b], DIGIT_PAIRS[b + 1]


@kernel(inline="always")
def _put_digits(out, end, value):
    """The decimal digits of ``value`` (uint64), the last just before ``out[end]``: eight at a
    time (32-bit arithmetic) while more than eight are left, then two at a time."""
    place = end
    while value >= U8DIGITS:
        _put_eight(out, place, value % U8DIGITS)
        value //= U8DIGITS
        place -= 8
    small = np.uint32(value)
    while small >= U32_100:
        pair = 2 * int(small % U32_100)
        small //= U32_100
        place -= 2
        out[place], out[place + 1] = DIGIT_PAIRS[pair], DIGIT_PAIRS[pair + 1]
    if small >= np.uint32(10):
        pair = 2 * int(small)
        out[place - 2], out[place - 1] = DIGIT_PAIRS[pair], DIGIT_PAIRS[pair + 1]
    else:
        out[place - 1] = np.uint8(48 + int(small))


@kernel()
def write_repr(out, at, x):
    """``repr(x)`` of a float64 as ASCII at ``out[at:]`` (at most 24 bytes); returns the new end.

    The digits are written straight to their place (their number known first), so only
    the integer part of ``dd.ddd`` (or the first digit of ``d.ddde+XX``) moves, by one byte.
    """
    bits = np.float64(x).view(np.uint64)
    negative = (bits >> U63) != U0
    if x != x:
        out[at], out[at + 1], out[at + 2] = 110, 97, 110  # nan
        return at + 3
    if negative:
        out[at] = 45
        at += 1
    if x == np.inf or x == -np.inf:
        out[at], out[at + 1], out[at + 2] = 105, 110, 102  # inf
        return at + 3
    if x == 0.0:
        out[at], out[at + 1], out[at + 2] = 48, 46, 48  # 0.0
        return at + 3
    digits, exponent = _shortest(bits & ~(U1 << U63))
    count = _decimal_length(digits)
    point = exponent + count  # x = 0.d1d2... · 10^point
    if -4 < point <= 0:  # 0.000ddd
        out[at], out[at + 1] = 48, 46
        for k in range(-point):
            out[at + 2 + k] = 48
        end = at + 2 - point + count
        _put_digits(out, end, digits)
        return end
    if 0 < point <= 16:
        if point >= count:  # ddd000.0
            _put_digits(out, at + count, digits)
            for k in range(count, point):
                out[at + k] = 48
            end = at + point
            out[end], out[end + 1] = 46, 48
            return end + 2
        end = at + count + 1  # dd.ddd: the digits one place on, the integer part moved back
        _put_digits(out, end, digits)
        for k in range(point):
            out[at + k] = out[at + 1 + k]
        out[at + point] = 46
        return end
    end = at + 1 + count  # d.ddde+XX: the first digit moved back, the point after it
    _put_digits(out, end, digits)
    out[at] = out[at + 1]
    if count > 1:
        out[at + 1] = 46
    else:
        end = at + 1
    power = point - 1
    out[end] = 101
    out[end + 1] = 45 if power < 0 else 43
    power = -power if power < 0 else power
    end += 2
    if power < 10:
        out[end] = 48
        end += 1
    return _write_digits(out, end, np.uint64(power))


@kernel()
def write_int(out, at, value):
    """``str(value)`` of an int64 as ASCII at ``out[at:]``; returns the new end."""
    if value < 0:
        out[at] = 45
        at += 1
        return _write_digits(out, at, np.uint64(-value))
    return _write_digits(out, at, np.uint64(value))
