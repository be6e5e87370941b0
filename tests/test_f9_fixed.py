"""The bit-exact formula (9) model against its derived error bounds, and its
documented behaviour at the pole."""

import numpy as np
import pytest

from tanspace.model.bounds import f9_bound_lsb, f9_unsaturated
from tanspace.model.f9 import f9_float, f9_float_rom
from tanspace.model.f9_fixed import f9_fixed
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.rom import ar_address, ar_rom
from tanspace.model.vectorsets import normals_8bit, pole_crowded, unit_sphere


def _run(a, n, spec):
    a_q, n_q = quantize(a, spec), quantize(n, spec)
    out, det = f9_fixed(a_q, n_q, spec, detail=True)
    ad, nd = dequantize(a_q, spec.frac_bits), dequantize(n_q, spec.frac_bits)
    return a_q, n_q, out, det, ad, nd


@pytest.mark.parametrize("normals", ["sphere", "pole", "n8"])
def test_datapath_bound(spec, rng, normals):
    m = 200_000
    a = unit_sphere(m, rng)
    n = {"sphere": unit_sphere, "pole": pole_crowded, "n8": normals_8bit}[normals](m, rng)
    _a_q, n_q, out, det, ad, nd = _run(a, n, spec)
    ok = f9_unsaturated(det, out, spec)
    err = np.abs(dequantize(out, spec.frac_bits) - f9_float_rom(ad, nd, spec)) / spec.lsb
    bound = f9_bound_lsb(n_q, spec)
    # away from the pole nothing saturates, so the bound applies to every vector
    assert ok[np.abs(nd[:, 1]) < 0.99].all()
    if normals == "sphere":
        assert ok.all()
    assert ok.mean() > 0.5
    assert (err[ok] <= bound[ok]).all(), (err - bound)[ok].max()
    # the bound is not slack: some vector comes within 10% of it
    assert (err[ok] / bound[ok]).max() > 0.9


def test_total_bound_against_exact_ar(spec, rng):
    m = 200_000
    a = unit_sphere(m, rng)
    n = np.concatenate([unit_sphere(m // 2, rng), pole_crowded(m // 2, rng)])
    _a_q, n_q, out, det, ad, nd = _run(a, n, spec)
    finite = np.abs(nd[:, 1]) < 1.0
    ok = f9_unsaturated(det, out, spec) & finite
    ref = f9_float(ad, nd)
    err = np.abs(dequantize(out, spec.frac_bits) - ref) / spec.lsb
    bound = f9_bound_lsb(n_q, spec, ref_exact=ref)
    # the bound is tight (reached exactly where an entry is exact): allow float64 rounding
    assert (err[ok] <= bound[ok] + 1e-9).all()


def test_a_equals_n(spec, rng):
    n = unit_sphere(20_000, rng)
    n_q = quantize(n, spec)
    out = f9_fixed(n_q, n_q, spec)
    assert (out[:, 0] == 0).all()
    # |N_q|^2 - 1 <= 2 sqrt(3) h_in + 3 h_in^2, under 1.8 LSB, plus the 1/2 LSB rounding
    assert (np.abs(out[:, 2] - (1 << spec.frac_bits)) <= 2).all()
    nd = dequantize(n_q, spec.frac_bits)
    err = np.abs(dequantize(out, spec.frac_bits) - f9_float_rom(nd, nd, spec)) / spec.lsb
    assert (err <= f9_bound_lsb(n_q, spec)).all()


def test_exact_pole_gives_0_0_an(spec, rng):
    """|Ny| = 1 exactly: dx = dy = 0, A' = (0, 0, A_N) (tangent components lost)."""
    a_q = quantize(unit_sphere(1000, rng), spec)
    one = 1 << spec.frac_bits
    for sign in (1, -1):
        n_q = np.tile([0, sign * one, 0], (1000, 1))
        out = f9_fixed(a_q, n_q, spec)
        np.testing.assert_equal(out, np.stack([0 * a_q[:, 1], 0 * a_q[:, 1], sign * a_q[:, 1]], 1))


def test_last_rom_interval(spec, rng):
    """|Ny| in [1 - 2^-R, 1) reads the last ROM entry, defined and finite; |Ny| >= 1
    (also the most negative code) clamps to it instead of overflowing."""
    rom = ar_rom(spec)
    last = spec.rom_depth - 1
    lo = ((1 << spec.rom_addr_bits) - 1) << (spec.frac_bits - spec.rom_addr_bits)
    ny_q = np.arange(lo, (1 << spec.frac_bits) + 1)
    ny_q = np.concatenate([ny_q, -ny_q, [spec.qmin, spec.qmax]])
    np.testing.assert_equal(ar_address(ny_q, spec), last)
    assert 0 < rom[last] <= (1 << spec.rom_word_bits) - 1
    assert (np.diff(rom) >= 0).all()  # A_R grows with |Ny|: no wrapped entry
    # outputs there are exactly the formula with the last entry
    m = len(ny_q)
    a_q = quantize(unit_sphere(m, rng), spec)
    gap = np.sqrt(np.maximum(0, (1 << 2 * spec.frac_bits) - ny_q.astype(float) ** 2))
    phi = rng.uniform(-np.pi, np.pi, m)
    n_q = np.stack([np.rint(gap * np.sin(phi)), ny_q, np.rint(gap * np.cos(phi))], 1).astype(np.int64)
    _out, det = f9_fixed(a_q, n_q, spec, detail=True)
    np.testing.assert_equal(det["ar"], rom[last])


def test_saturation_at_extremes(spec):
    """Largest and smallest codes everywhere: every narrowing saturates, nothing wraps."""
    lo, hi = spec.qmin, spec.qmax
    cases = np.array(np.meshgrid(*[[lo, hi]] * 6)).reshape(6, -1).T
    out = f9_fixed(cases[:, :3], cases[:, 3:], spec)
    # a wrapped narrowing would flip a sign or land mid-range: every component has the
    # sign of the exact formula with the same ROM word, and is the range's end where
    # that value lies beyond it (within the rounding of the in-range ones otherwise)
    ref = f9_float_rom(dequantize(cases[:, :3], spec.frac_bits), dequantize(cases[:, 3:], spec.frac_bits), spec)
    ref_q = ref / spec.lsb
    nonzero = np.abs(ref_q) >= 1
    assert (np.sign(out[nonzero]) == np.sign(ref_q[nonzero])).all()
    beyond = (ref_q > hi + 1) | (ref_q < lo - 1)
    assert beyond.any() and (out[beyond] == np.where(ref_q[beyond] > 0, hi, lo)).all()
    # A = N = (hi, hi, hi): A_N = 3 * 4 saturates to the largest code, dx = 0
    row = np.flatnonzero((cases == hi).all(1))[0]
    assert out[row, 2] == hi and out[row, 0] == 0
