"""ROM generation: sample points, quantisation, the last entry, the images."""

import math
from decimal import ROUND_FLOOR, Decimal, getcontext

import numpy as np
import pytest

from tanspace.model.rom import (
    a_r,
    ar_interval,
    ar_rom,
    ar_rom_rel_error,
    ar_values,
    robust_rsqrt_rom,
    rsqrt_lin_rom,
    rsqrt_lin_words,
    rsqrt_rom,
    rsqrt_rom_rel_error,
    write_roms,
)
from tanspace.model.spec import SAMPLES


def test_left_edge_is_the_papers_table(spec):
    s = spec.with_(rom_sample="left")
    k = np.arange(s.rom_depth)
    np.testing.assert_allclose(ar_values(s), 1 / np.sqrt(1 - (k / s.rom_depth) ** 2), rtol=1e-15)


def test_minimax_minimises_each_intervals_worst_error(spec):
    """Before quantisation, minimax's worst relative error over the representable
    |Ny| of each interval is never above left's or mid's."""
    lo, hi, reach = ar_interval(spec)

    def worst(vals):
        return np.maximum(np.abs(vals / a_r(lo) - 1), np.abs(vals / a_r(hi) - 1))[reach]

    w = {s: worst(ar_values(spec.with_(rom_sample=s))) for s in SAMPLES}
    assert (w["minimax"] <= w["mid"] * (1 + 1e-12) + 1e-15).all()
    assert (w["minimax"] <= w["left"] * (1 + 1e-12) + 1e-15).all()
    if spec.frac_bits > spec.rom_addr_bits:  # else each interval holds one |Ny| and left is exact
        assert w["minimax"].max() < w["left"].max()


def exact_word(p: int, q: int, frac: int, width: int) -> int:
    """round-half-up(2^frac / sqrt(1 - (p/q)^2)) saturated to ``width`` bits, in integers
    only (independent of the model's float path): with t = 2^(frac+1) q and
    m = q^2 - p^2 the value is (t / sqrt(m) + 1) / 2, and floor((x + 1) / 2) =
    (floor(x) + 1) // 2, floor(t / sqrt(m)) = isqrt(t^2 // m)."""
    t, m = (1 << (frac + 1)) * q, q * q - p * p
    return min((math.isqrt(t * t // m) + 1) // 2, (1 << width) - 1)


@pytest.mark.parametrize("sample", ["left", "mid"])
def test_entries_equal_the_exact_formula(spec, sample):
    """Every A_R entry, the top one included, against the integer formula at the
    sample point |Ny| = k / 2^R (left) or (k + 1/2) / 2^R (mid)."""
    s = spec.with_(rom_sample=sample)
    d = s.rom_depth
    points = [(k, d) for k in range(d)] if sample == "left" else [(2 * k + 1, 2 * d) for k in range(d)]
    expect = [exact_word(p, q, s.rom_frac, s.rom_word_bits) for p, q in points]
    np.testing.assert_equal(ar_rom(s), expect)
    assert ar_rom(s).min() >= 1 << s.rom_frac  # A_R >= 1


def test_minimax_entries_lie_between_their_intervals_ends(spec):
    """A minimax entry sits between A_R at the smallest and the largest representable
    |Ny| that address it (rounded by the integer formula)."""
    s = spec.with_(rom_sample="minimax")
    lo, hi, reach = ar_interval(s)
    den = 1 << s.frac_bits
    words = ar_rom(s)
    for k in np.flatnonzero(reach):
        lo_w = exact_word(round(lo[k] * den), den, s.rom_frac, s.rom_word_bits)
        hi_w = exact_word(round(hi[k] * den), den, s.rom_frac, s.rom_word_bits)
        assert lo_w <= words[k] <= hi_w, (k, lo_w, words[k], hi_w)
    err = ar_rom_rel_error(s)
    assert np.isfinite(err).all() and (err[:-1] < 0.5).all()


def _decimal_word(value: Decimal, frac: int, width: int) -> int:
    """round half up(value 2^frac), saturated to ``width`` bits."""
    return min(int((value * (1 << frac) + Decimal("0.5")).to_integral_value(rounding=ROUND_FLOOR)), (1 << width) - 1)


def _decimal_sample(lo: Decimal, hi: Decimal, f, how: str) -> Decimal:
    """An entry's value at its sample point; minimax, for a monotonic f, is the
    harmonic mean 2 f(lo) f(hi) / (f(lo) + f(hi)) of the ends."""
    if how == "left":
        return f(lo)
    if how == "mid":
        return f((lo + hi) / 2)
    return 2 * f(lo) * f(hi) / (f(lo) + f(hi))


def test_minimax_entries_equal_the_formula_in_decimal(spec):
    """Every minimax A_R entry, the top one included, from its interval's smallest
    and largest representable |Ny| (integers), in 60-digit decimal arithmetic: no
    float64, none of the model's code."""
    getcontext().prec = 60
    s = spec.with_(rom_sample="minimax")
    fi, r = s.frac_bits, s.rom_addr_bits
    assert fi >= r  # every entry is reached by some |Ny| at the regression's formats

    def a_r_dec(y: Decimal) -> Decimal:
        return 1 / (1 - y * y).sqrt()

    expect = []
    for k in range(s.rom_depth):
        lo = Decimal(k << (fi - r)) / (1 << fi)
        hi = Decimal(min(((k + 1) << (fi - r)) - 1, (1 << fi) - 1)) / (1 << fi)  # |Ny| < 1
        expect.append(_decimal_word(_decimal_sample(lo, hi, a_r_dec, "minimax"), s.rom_frac, s.rom_word_bits))
    np.testing.assert_equal(ar_rom(s), expect)


@pytest.mark.parametrize("sample", SAMPLES)
@pytest.mark.parametrize("table", ["rsqrt", "rsqrt_robust"])
def test_rsqrt_entries_equal_the_formula_in_decimal(spec, table, sample):
    """Every entry of both rsqrt tables at every sample point: entry p 2^(S-1) + k
    covers the mantissas (1 + p) [1 + k / 2^(S-1), 1 + (k + 1) / 2^(S-1)); its word is
    1/sqrt at the sample point, round half up to uQ1.(W+1), in 60-digit decimal."""
    getcontext().prec = 60
    s = spec.with_(rsqrt_sample=sample)
    bits = s.robust_rsqrt_addr_bits if table == "rsqrt_robust" else s.rsqrt_addr_bits
    half = (1 << bits) // 2
    expect = []
    for parity in (0, 1):
        for k in range(half):
            lo = (1 + parity) * (1 + Decimal(k) / half)
            hi = (1 + parity) * (1 + Decimal(k + 1) / half)
            v = _decimal_sample(lo, hi, lambda m: 1 / m.sqrt(), sample)
            expect.append(_decimal_word(v, s.rsqrt_frac, s.rsqrt_word_bits))
    words = robust_rsqrt_rom(s) if table == "rsqrt_robust" else rsqrt_rom(s)
    np.testing.assert_equal(words, expect)


def test_linear_rsqrt_entries_equal_the_formula_in_decimal(spec):
    """Every entry of the linear table: f(m_k) = 1/sqrt(m_k) at the interval's left end,
    round half up to uQ1.(W+1), and the slope, the difference of f at both ends each
    rounded half up to FR + 4 fraction bits, in 60-digit decimal; the slopes fit the
    spec's width, and the packed words hold both."""
    getcontext().prec = 60
    half = spec.rsqrt_depth // 2
    fr, extra = spec.rsqrt_frac, spec.RSQRT_LIN_SLOPE_EXTRA
    y0_expect, slope_expect = [], []
    for parity in (0, 1):
        for k in range(half):
            lo = (1 + parity) * (1 + Decimal(k) / half)
            hi = (1 + parity) * (1 + Decimal(k + 1) / half)
            y0_expect.append(_decimal_word(1 / lo.sqrt(), fr, spec.rsqrt_word_bits))
            ends = [_decimal_word(1 / m.sqrt(), fr + extra, 64) for m in (lo, hi)]
            slope_expect.append(ends[0] - ends[1])
    y0, slope = rsqrt_lin_rom(spec)
    np.testing.assert_equal(y0, y0_expect)
    np.testing.assert_equal(slope, slope_expect)
    assert slope.max() < 1 << spec.rsqrt_lin_slope_bits
    words = rsqrt_lin_words(spec)
    np.testing.assert_equal(words & ((1 << spec.rsqrt_word_bits) - 1), y0)
    np.testing.assert_equal(words >> spec.rsqrt_word_bits, slope)


def test_linear_rsqrt_is_accurate(spec):
    """The linear table's result against 1/sqrt, over every mantissa code at 16 bits
    of it: within 1.5 of its LSB (the interpolation error is some 1e-7 relative)."""
    from tanspace.model.rsqrt import rsqrt_linear

    frac = 16
    x = np.arange(1 << frac, 4 << frac, dtype=np.int64)  # m in [1, 4)
    y, j, _ = rsqrt_linear(x, frac, spec, *rsqrt_lin_rom(spec))
    got = y * 2.0 ** (j - spec.rsqrt_frac)
    exact = 1.0 / np.sqrt(x * 2.0**-frac)
    assert np.abs(got - exact).max() * (1 << spec.rsqrt_frac) <= 1.5


def test_rsqrt_table(spec):
    words = rsqrt_rom(spec)
    assert len(words) == spec.rsqrt_depth
    assert words.max() <= 1 << spec.rsqrt_frac  # values <= 1.0
    assert rsqrt_rom_rel_error(spec).max() < 2.0 ** -(spec.rsqrt_addr_bits - 1)


def test_images_round_trip(spec, tmp_path):
    paths = write_roms(spec, tmp_path)
    ar_path = paths["ar"]
    robust = rsqrt_rom(spec, spec.robust_rsqrt_addr_bits)
    for path, words in ((ar_path, ar_rom(spec)), (paths["rsqrt"], rsqrt_rom(spec)), (paths["rsqrt_robust"], robust)):
        lines = path.read_text().splitlines()
        assert lines[0].startswith("//")
        np.testing.assert_equal([int(x, 16) for x in lines[1:]], words)
    mtime = ar_path.stat().st_mtime_ns
    write_roms(spec, tmp_path)  # unchanged content: file left alone (make stays quiet)
    assert ar_path.stat().st_mtime_ns == mtime
