"""The bit-exact TBN model against its derived bound."""

import numpy as np

from tanspace.model.bounds import rsqrt_newton_delta, tbn_bound_lsb
from tanspace.model.f9 import implied_frame
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.rom import rsqrt_rom
from tanspace.model.rsqrt import rsqrt_fixed
from tanspace.model.tbn import tbn_fixed, tbn_float
from tanspace.model.vectorsets import normals_8bit, unit_sphere


def _frames(n):
    keep = np.abs(n[:, 1]) < 0.9999
    t, b = implied_frame(n[keep])
    return n[keep], t, b, keep


def test_tbn_bound(spec, rng):
    m = 200_000
    n, t, b, _keep = _frames(np.concatenate([unit_sphere(m // 2, rng), normals_8bit(m // 2, rng)]))
    a = unit_sphere(len(n), rng) * rng.uniform(0.5, 1.5, size=(len(n), 1))
    q = [quantize(x, spec) for x in (a, t, b, n)]
    out, det = tbn_fixed(*q, spec, detail=True)
    ref = tbn_float(*[dequantize(x, spec.frac_bits) for x in q])
    err = np.abs(dequantize(out, spec.frac_bits) - ref) / spec.lsb
    bound = tbn_bound_lsb(det["v"], ref, spec, rsqrt_newton_delta(spec))
    assert (err <= bound).all()
    assert err.max() > 0.5  # rounding is really exercised


def test_rsqrt_newton_relative_error(spec, rng):
    x = rng.integers(1, 1 << 40, size=100_000)
    y, j, _ = rsqrt_fixed(x, 32, spec, rsqrt_rom(spec), newton=True)
    rel = np.abs(y * 2.0 ** (j - spec.rsqrt_frac) * np.sqrt(x * 2.0**-32) - 1)
    assert rel.max() <= rsqrt_newton_delta(spec)
    assert rsqrt_newton_delta(spec) < 4 * 2.0**-spec.width


def test_zero_vector_gives_zero(spec, rng):
    n, t, b, _ = _frames(unit_sphere(100, rng))
    q = [quantize(x, spec) for x in (t, b, n)]
    out = tbn_fixed(np.zeros_like(q[0]), *q, spec)
    np.testing.assert_equal(out, 0)


def test_extremes_saturate_without_wrapping(spec):
    """The largest codes everywhere: each dot product saturates, the same way for all
    three, so A' keeps the direction of the unsaturated float TBN (a wrapped narrowing
    would flip a sign): +-1/sqrt(3) per component, within the rounding."""
    big = np.full((4, 3), spec.qmax)
    small = np.full((4, 3), spec.qmin)
    for a in (big, small):
        out = tbn_fixed(a, big, small, big, spec)
        q = [dequantize(x, spec.frac_bits) for x in (a, big, small, big)]
        ref = tbn_float(*q)
        assert (np.sign(out) == np.sign(ref)).all()
        assert (np.abs(dequantize(out, spec.frac_bits) - ref) <= 2 * spec.lsb).all()
