"""Fixed-point primitives shared by every bit-exact model: rounding, saturation,
and conversion between float64 and integer words.

All integer arrays are int64. The RTL implements exactly these operations; see
:mod:`tanspace.model.spec` for the rounding and saturation rules.
"""

from __future__ import annotations

import numpy as np

from .spec import Spec

Int = np.ndarray  # int64 arrays
#: a bit-exact model's answer: A' (M, 3) sQ1.FI, or with ``detail`` also its intermediates by name
FixedResult = Int | tuple[Int, dict[str, Int]]


class RangeError(ValueError):
    """A float input that the fixed-point format cannot represent."""


def round_shift(x: Int, shift: int | Int) -> Int:
    """``floor(x / 2**shift + 1/2)``: drop ``shift`` fraction bits, round half up.

    ``shift`` may be an array (per element) and may be zero or negative (then the
    value is shifted left, exactly).
    """
    x = np.asarray(x, dtype=np.int64)
    if np.isscalar(shift) or np.ndim(shift) == 0:
        s = int(shift)
        if s > 0:
            return (x + (np.int64(1) << (s - 1))) >> s
        return x << (-s)
    s = np.asarray(shift, dtype=np.int64)
    pos = np.maximum(s, 0)
    half = np.where(pos > 0, np.int64(1) << np.maximum(pos - 1, 0), 0)
    right = (x + half) >> pos
    return np.where(s > 0, right, x << np.maximum(-s, 0))


def saturate(x: Int, width: int) -> Int:
    """Clamp to the signed range of a ``width``-bit two's-complement word."""
    lo = -(1 << (width - 1))
    hi = (1 << (width - 1)) - 1
    return np.clip(x, lo, hi)


def narrow(x: Int, shift: int | Int, width: int) -> Int:
    """Round half up by ``shift`` bits, then saturate to ``width`` bits."""
    return saturate(round_shift(x, shift), width)


def quantize(x: np.ndarray, spec: Spec, what: str = "value") -> Int:
    """Float to sQ1.FI integers, rounding to nearest (half up).

    Raises :class:`RangeError` naming the first offending element (its row and
    column when ``x`` is 2-D) when a value is not finite or does not fit.
    """
    x = np.asarray(x, dtype=np.float64)
    q = np.floor(x * (1 << spec.frac_bits) + 0.5)
    fits = (q >= spec.qmin) & (q <= spec.qmax)  # False for NaN and inf too
    if not fits.all():
        idx = np.argwhere(~fits)[0]
        lo, hi = spec.qmin * spec.lsb, spec.qmax * spec.lsb
        where = f"row {idx[0]}, column {idx[1]}" if x.ndim == 2 else f"index {tuple(idx)}"
        raise RangeError(
            f"{what} {where}: {float(x[tuple(idx)])!r} is not representable in sQ1.{spec.frac_bits}; "
            f"expected a finite value in [{lo}, {hi}]"
        )
    return q.astype(np.int64)


def dequantize(q: Int, frac_bits: int) -> np.ndarray:
    """Integer words with ``frac_bits`` fraction bits to float64 (exact)."""
    return np.asarray(q, dtype=np.float64) * (2.0**-frac_bits)


def to_unsigned(q: Int, width: int) -> Int:
    """Two's-complement bit pattern of a signed word, as a non-negative integer."""
    return np.asarray(q, dtype=np.int64) & ((1 << width) - 1)


def from_unsigned(u: Int, width: int) -> Int:
    """Signed value of a ``width``-bit two's-complement bit pattern."""
    u = np.asarray(u, dtype=np.int64) & ((1 << width) - 1)
    return np.where(u >= (1 << (width - 1)), u - (1 << width), u)
