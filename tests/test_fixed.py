"""Fixed-point primitives: rounding, saturation, quantisation round trips."""

import numpy as np
import pytest

from tanspace.model.fixed import (
    RangeError,
    dequantize,
    from_unsigned,
    narrow,
    quantize,
    round_shift,
    to_unsigned,
)


def test_round_half_up():
    x = np.array([-6, -5, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6])  # /4
    np.testing.assert_equal(round_shift(x, 2), np.floor(x / 4 + 0.5).astype(int))
    np.testing.assert_equal(round_shift(x, 0), x)
    np.testing.assert_equal(round_shift(x, -3), x * 8)
    np.testing.assert_equal(round_shift(x, np.full(x.shape, 2)), round_shift(x, 2))


def test_narrow_saturates():
    np.testing.assert_equal(narrow(np.array([1 << 20, -(1 << 20), 5]), 0, 8), [127, -128, 5])


def test_quantize_round_trip(spec, rng):
    codes = rng.integers(spec.qmin, spec.qmax + 1, size=10_000)
    x = dequantize(codes, spec.frac_bits)
    np.testing.assert_equal(quantize(x, spec), codes)
    y = rng.uniform(-1.5, 1.5, size=10_000)
    assert np.abs(dequantize(quantize(y, spec), spec.frac_bits) - y).max() <= spec.lsb / 2
    np.testing.assert_equal(from_unsigned(to_unsigned(codes, spec.width), spec.width), codes)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, 2.0, -2.01, 7.5])
def test_quantize_rejects_out_of_range(spec, bad):
    x = np.zeros((4, 6))
    x[2, 3] = bad
    with pytest.raises(RangeError, match=r"row 2, column 3"):
        quantize(x, spec)


def test_quantize_accepts_the_full_range(spec):
    x = np.array([[spec.qmin * spec.lsb, spec.qmax * spec.lsb]])
    np.testing.assert_equal(quantize(x, spec), [[spec.qmin, spec.qmax]])
