"""The robust formula (9) model: the 0.02 degree target, the fallback frame at
the exact pole, the polar-axis select's frames, non-unit normals."""

import numpy as np
import pytest

from tanspace.model.f9 import f9_float
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.metrics import angle_deg
from tanspace.model.reference import TARGET_DEG, exact_transform
from tanspace.model.robust import robust_fixed, signed_swizzle
from tanspace.model.rom import rsqrt_rom_rel_error
from tanspace.model.spec import DEFAULT
from tanspace.model.vectorsets import pairs, unit_sphere

TARGET = TARGET_DEG
exact = exact_transform


def run(name, m, seed, normalize, axis=None):
    sp = DEFAULT
    a, n = pairs(name, m, seed)
    a_q, n_q = quantize(a, sp), quantize(n, sp)
    axis = np.zeros(m, bool) if axis is None else axis
    out = dequantize(robust_fixed(a_q, n_q, sp, axis_z=axis, normalize_n=normalize), sp.frac_bits)
    ad = signed_swizzle(dequantize(a_q, sp.frac_bits), axis)
    nd = signed_swizzle(dequantize(n_q, sp.frac_bits), axis)
    return angle_deg(out, exact(ad, nd)), nd


@pytest.mark.parametrize("normalize", [True, False], ids=["robust", "robust_u"])
@pytest.mark.parametrize("name", ["sphere", "pole"])
def test_target_over_the_whole_sphere(name, normalize):
    """1e6 vectors each set, |Ny| >= 0.999 included: max 0.02 degrees against the
    exact transform of the same (W = 16) inputs."""
    ang, nd = run(name, 1_000_000, seed=41, normalize=normalize)
    assert np.isfinite(ang).all()
    assert ang.max() <= TARGET, ang.max()
    if name == "pole":
        assert (np.abs(nd[:, 1]) >= 0.999).sum() > 500_000


def test_target_with_the_axis_select():
    rng = np.random.default_rng(5)
    ang, _ = run("pole", 200_000, seed=42, normalize=True, axis=rng.integers(0, 2, 200_000).astype(bool))
    assert ang.max() <= TARGET


def test_a_perfect_ny_rom_cannot_reach_the_target():
    """Why the robust A_R uses Nx^2 + Nz^2: even the exact A_R(Ny) (any ROM indexed by
    Ny, uniform or not) misses by far near the pole, |N_q| being 1 only to ~1e-4."""
    sp = DEFAULT
    a, n = pairs("pole", 200_000, 43)
    ad, nd = dequantize(quantize(a, sp), sp.frac_bits), dequantize(quantize(n, sp), sp.frac_bits)
    with np.errstate(invalid="ignore", divide="ignore"):
        ang = angle_deg(f9_float(ad, nd), exact(ad, nd))
    assert np.nanmax(ang) > 100 * TARGET or np.isnan(ang).any()


def test_non_unit_normals():
    """|N| in [0.9, 1.1]: robust keeps the direction (and unit length); robust_u does not."""
    ang_r, _ = run("nonunit", 200_000, seed=44, normalize=True)
    ang_u, _ = run("nonunit", 200_000, seed=44, normalize=False)
    assert ang_r.max() <= TARGET
    assert ang_u.max() > 1.0


def test_fallback_frame_is_the_limit_from_plus_z():
    """Exact pole: A' = (Ax, -Ny Az, A_N); Nz = k LSB > 0 (Nx = 0) approaches it."""
    sp = DEFAULT
    one = 1 << sp.frac_bits
    a_q = quantize(unit_sphere(500, np.random.default_rng(6)), sp)
    for sign in (1, -1):
        pole = robust_fixed(a_q, np.tile([0, sign * one, 0], (500, 1)), sp)
        expect = np.stack([a_q[:, 0], -sign * a_q[:, 2], sign * a_q[:, 1]], 1)
        assert np.abs(pole - expect).max() <= 4  # the rsqrt word of 1.0 and the rounding
        for k in (1, 2, 4):
            near = robust_fixed(a_q, np.tile([0, sign * one, k], (500, 1)), sp)
            assert np.abs(near - pole).max() <= 2 + 2 * k


@pytest.mark.parametrize("normalize", [True, False])
def test_axis_select_frames(normalize):
    """Floor N = +y: T = (1,0,0), B = (0,0,-1); ceiling N = -y: T = (-1,0,0), B = (0,0,-1)."""
    sp = DEFAULT
    one = 1 << sp.frac_bits
    a = unit_sphere(1000, np.random.default_rng(7))
    a_q = quantize(a, sp)
    ax = np.ones(1000, bool)
    floor = robust_fixed(a_q, np.tile([0, one, 0], (1000, 1)), sp, axis_z=ax, normalize_n=normalize)
    ceil = robust_fixed(a_q, np.tile([0, -one, 0], (1000, 1)), sp, axis_z=ax, normalize_n=normalize)
    f = np.stack([a_q[:, 0], -a_q[:, 2], a_q[:, 1]], 1)
    c = np.stack([-a_q[:, 0], -a_q[:, 2], -a_q[:, 1]], 1)
    # c = |N| = 1: each rsqrt word is off by at most eps; A'x carries 1/c, A'z 1/|N|, A'y both
    eps = rsqrt_rom_rel_error(sp, sp.robust_rsqrt_addr_bits).max()
    factors = np.array([1, 2, 1]) if normalize else np.array([1, 1, 0])
    tol = 1.5 + np.abs(f) * eps * factors
    assert (np.abs(floor - f) <= tol).all() and (np.abs(ceil - c) <= tol).all()


def test_axis_select_is_the_signed_swizzle_exactly():
    """The reflection plus the reversed subtraction equals formula (9) on (x, -z, y)."""
    sp = DEFAULT
    rng = np.random.default_rng(8)
    a_q = rng.integers(sp.qmin + 1, sp.qmax, size=(20000, 3))
    n_q = quantize(unit_sphere(20000, rng), sp)
    sw = lambda v: np.stack([v[:, 0], -v[:, 2], v[:, 1]], 1)  # noqa: E731
    for normalize in (True, False):
        via_select = robust_fixed(a_q, n_q, sp, axis_z=np.ones(20000, bool), normalize_n=normalize)
        direct = robust_fixed(sw(a_q), sw(n_q), sp, normalize_n=normalize)
        np.testing.assert_equal(via_select, direct)


@pytest.mark.parametrize("name", ["sphere", "pole"])
def test_precise_is_as_accurate_as_tbn(name):
    """The precise core (fine form) against TBN on the same 1e6 inputs each set (TBN
    given the exact frame of N, quantised): its max error against the exact transform
    of its inputs is at most TBN's, with and without the axis select, at W = 16."""
    from tanspace.model.f9 import implied_frame
    from tanspace.model.tbn import tbn_fixed, tbn_float

    sp = DEFAULT
    a, n = pairs(name, 1_000_000, seed=43)
    keep = np.hypot(n[:, 0], n[:, 2]) > 0
    a, n = a[keep], n[keep]
    a_q, n_q = quantize(a, sp), quantize(n, sp)
    t, b = implied_frame(n / np.linalg.norm(n, axis=1, keepdims=True))
    t_q, b_q = quantize(t, sp), quantize(b, sp)
    d = lambda x: dequantize(x, sp.frac_bits)  # noqa: E731
    tbn = angle_deg(d(tbn_fixed(a_q, t_q, b_q, n_q, sp)), tbn_float(d(a_q), d(t_q), d(b_q), d(n_q)))
    for axis in (np.zeros(len(a), bool), np.ones(len(a), bool)):
        out = d(robust_fixed(a_q, n_q, sp, axis_z=axis, normalize_n=False, fine=True))
        ref = exact(signed_swizzle(d(a_q), axis), signed_swizzle(d(n_q), axis))
        ok = np.isfinite(ref).all(1)
        precise = angle_deg(out[ok], ref[ok])
        assert precise.max() <= tbn.max(), (precise.max(), tbn.max())
