"""Bit-exact reciprocal square root: leading-one normalisation, a mantissa table
indexed by exponent parity and the next mantissa bits, and an optional Newton
step. Used by the TBN renormalisation and by the robust formula (9) variant.

For an unsigned integer ``X`` with ``frac`` fraction bits (value x > 0)::

    p  = position of the leading one of X          (p = 0 when X = 0)
    e  = p - frac;  parity = e mod 2;  j = (parity - e) / 2
    m  = x * 4**j  in [1, 4)                        (exponent parity picks [1,2) or [2,4))
    y0 = TABLE[parity * 2**(S-1) + next S-1 bits of X after the leading one]   uQ1.(W+1)
    1/sqrt(x) ~= y * 2**j

Linear interpolation (:func:`rsqrt_linear`): each entry holds f(m_k) at its interval's
left end and the slope s_k = f(m_k) - f(m_k+1) (FR + 4 fraction bits); with d the D
mantissa bits after the index (:attr:`Spec.rsqrt_lin_delta_bits`)::

    y = f(m_k) - rnd(s_k d / 2**(D + 4))                uQ1.(W+1)

Newton step (when enabled), all roundings half up::

    M   = rnd(x * 4**j, to FN = W + 2 fraction bits)    uQ2.FN (4.0 possible: 3 int bits)
    y0s = rnd(y0 * y0, to FN)                           uQ1.FN
    t   = rnd(M * y0s, to FN)                           ~1
    y   = sat(rnd(y0 * (3 * 2**FN - t), FN + 1))        uQ1.(W+1)
"""

from __future__ import annotations

import numpy as np

from .fixed import round_shift
from .spec import Spec


def leading_one(x: np.ndarray) -> np.ndarray:
    """Bit position of the most significant one of non-negative int64 ``x`` (0 for 0)."""
    x = np.asarray(x, dtype=np.int64)
    if x.size and int(x.max()) >= (1 << 53):
        raise OverflowError("leading_one: operand wider than 53 bits")
    _, e = np.frexp(np.maximum(x, 1).astype(np.float64))
    return (e - 1).astype(np.int64)


def rsqrt_fixed(
    x: np.ndarray, frac: int, spec: Spec, table: np.ndarray, newton: bool
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """(y, j, detail): 1/sqrt(x * 2**-frac) ~= y * 2**-(W+1) * 2**j, y in uQ1.(W+1)."""
    x = np.asarray(x, dtype=np.int64)
    half_bits = len(table).bit_length() - 2  # the table has 2**(half_bits + 1) entries
    p = leading_one(x)
    e = p - frac
    parity = e & 1
    j = (parity - e) >> 1
    below = p - half_bits  # shift that brings the S-1 bits after the leading one to the bottom
    k = np.where(below >= 0, x >> np.maximum(below, 0), x << np.maximum(-below, 0))
    k &= (1 << half_bits) - 1
    idx = (parity << half_bits) | k
    y0 = table[idx]
    detail = {"idx": idx, "j": j, "y0": y0}
    if not newton:
        return y0, j, detail
    m = round_shift(x, frac - 2 * j - spec.newton_frac)
    y = newton_step(y0, m, spec)
    detail.update(m=m)
    return y, j, detail


def _mantissa_bits(x: np.ndarray, p: np.ndarray, start: int, bits: int) -> np.ndarray:
    """The ``bits`` bits of ``x`` that follow its leading one (at ``p``) after ``start``
    bits, zeros beyond its end."""
    below = p - start - bits
    k = np.where(below >= 0, x >> np.maximum(below, 0), x << np.maximum(-below, 0))
    return k & ((1 << bits) - 1)


def rsqrt_linear(
    x: np.ndarray, frac: int, spec: Spec, y0: np.ndarray, slope: np.ndarray
) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """(y, j, detail) as :func:`rsqrt_fixed`, from the linear table (``y0`` the left
    ends, ``slope`` the slopes, :func:`tanspace.model.rom.rsqrt_lin_rom`)."""
    x = np.asarray(x, dtype=np.int64)
    half_bits = len(y0).bit_length() - 2
    p = leading_one(x)
    e = p - frac
    parity = e & 1
    j = (parity - e) >> 1
    idx = (parity << half_bits) | _mantissa_bits(x, p, 0, half_bits)
    dbits = spec.rsqrt_lin_delta_bits
    d = _mantissa_bits(x, p, half_bits, dbits)
    corr = round_shift(slope[idx] * d, dbits + spec.RSQRT_LIN_SLOPE_EXTRA)
    return y0[idx] - corr, j, {"idx": idx, "j": j, "d": d}


def newton_step(y0: np.ndarray, m: np.ndarray, spec: Spec) -> np.ndarray:
    """y = sat(rnd(y0 (3 - rnd(m rnd(y0^2))) / 2)): y0 uQ1.(W+1), m uQ2.FN; FN = W + 2."""
    fn, fr = spec.newton_frac, spec.rsqrt_frac
    y0s = round_shift(y0 * y0, 2 * fr - fn)
    t = round_shift(m * y0s, fn)
    return np.clip(round_shift(y0 * ((3 << fn) - t), fn + 1), 0, (1 << spec.rsqrt_word_bits) - 1)
