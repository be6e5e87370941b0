"""Float formula (9) against the float TBN transform with its implied frame."""

import numpy as np
import pytest

from tanspace.model.bounds import f9_tbn_float_gap, unit_defect
from tanspace.model.f9 import f9_float, implied_frame, swizzle_z
from tanspace.model.tbn import tbn_float
from tanspace.model.vectorsets import pole_crowded, unit_sphere


def test_f9_equals_tbn_with_implied_frame(rng):
    """Within the derived gap (model/bounds.py, f9_tbn_float_gap), and the gap is tight
    at the pole: its 1/c^2 term is what the float inputs really cost there."""
    m = 200_000
    a = unit_sphere(m, rng)
    n = np.concatenate([unit_sphere(m - m // 4, rng), pole_crowded(m // 4, rng)])
    t, b = implied_frame(n)
    diff = np.abs(f9_float(a, n) - tbn_float(a, t, b, n))
    gap = f9_tbn_float_gap(a, n)
    assert np.isfinite(gap).all()
    worst = np.unravel_index(np.argmax(diff / gap), diff.shape)
    assert (diff <= gap).all(), f"vector {worst[0]}: |d{'xyz'[worst[1]]}| {diff[worst]:.3g} > {gap[worst]:.3g}"
    pole = n[:, 0] ** 2 + n[:, 2] ** 2 < 1e-4
    assert pole.sum() >= 10_000
    assert (diff[pole, :2] / gap[pole, :2]).max() > 0.5


def test_frame_is_right_handed_and_orthonormal(rng):
    n = unit_sphere(10_000, rng)
    t, b = implied_frame(n)
    np.testing.assert_allclose(np.cross(t, b), n, atol=1e-12)
    np.testing.assert_allclose((t * b).sum(1), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(t, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(b, axis=1), 1.0, atol=1e-12)


def test_a_equals_n_gives_z(rng):
    n = unit_sphere(50_000, rng)
    n = n[np.abs(n[:, 1]) < 0.999]
    np.testing.assert_allclose(f9_float(n, n), np.tile([0.0, 0.0, 1.0], (len(n), 1)), atol=1e-12)


def test_rotation_keeps_length(rng):
    a = unit_sphere(50_000, rng) * rng.uniform(0.1, 2.0, size=(50_000, 1))
    n = unit_sphere(50_000, rng)
    n = n[np.abs(n[:, 1]) < 0.99]
    a = a[: len(n)]
    np.testing.assert_allclose(np.linalg.norm(f9_float(a, n), axis=1), np.linalg.norm(a, axis=1), rtol=1e-12)


def test_swizzle_moves_the_pole_to_z():
    floor = np.array([[0.0, 1.0, 0.0]])
    ceiling = np.array([[0.0, -1.0, 0.0]])
    np.testing.assert_equal(swizzle_z(floor), [[0.0, 0.0, 1.0]])
    np.testing.assert_equal(swizzle_z(ceiling), [[0.0, 0.0, -1.0]])
    # floor frame from method.md: T = (1,0,0), B = (0,0,-1) in world space
    a = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])
    out = f9_float(swizzle_z(a), np.repeat(swizzle_z(floor), 3, 0))
    np.testing.assert_allclose(out, np.eye(3), atol=1e-15)


def test_unit_defect_is_exact(rng):
    """|v|^2 - 1 from exact rationals, on vectors whose defect is far below 2**-64."""
    from fractions import Fraction

    v = np.concatenate([unit_sphere(200, rng), pole_crowded(200, rng)])
    exact = [float(sum(Fraction(x) ** 2 for x in row) - 1) for row in v.tolist()]
    np.testing.assert_array_equal(unit_defect(v), exact)


def test_exact_transform_rounds_to_30u_up_to_the_pole(rng):
    """model/reference.py's claim: the exact transform in float64 is within 30 u |A| of
    the same formula in extended precision, however close N is to the pole."""
    from tanspace.model.reference import exact_transform

    if np.finfo(np.longdouble).nmant < 63:
        pytest.skip("no extended-precision long double here to evaluate the reference in")
    m = 100_000
    a = unit_sphere(m, rng) * rng.uniform(0.5, 2.0, size=(m, 1))
    n = np.concatenate([unit_sphere(m // 2, rng), pole_crowded(m // 2, rng, lo=1e-12)]) * 1.3
    al, nl = a.astype(np.longdouble), n.astype(np.longdouble)
    un = nl / np.sqrt((nl**2).sum(1))[:, None]
    nx, ny, nz = un[:, 0], un[:, 1], un[:, 2]
    c = np.sqrt(nx * nx + nz * nz)[:, None]
    t = np.stack([nz, 0 * nz, -nx], 1) / c
    b = np.stack([-nx * ny, c[:, 0] ** 2, -ny * nz], 1) / c
    v = np.stack([(t * al).sum(1), (b * al).sum(1), (un * al).sum(1)], 1)
    ref = v / np.sqrt((v**2).sum(1))[:, None] * np.sqrt((al**2).sum(1))[:, None]
    err = np.abs(exact_transform(a, n) - ref.astype(np.float64)).max(1)
    assert (err <= 30 * 2.0**-53 * np.linalg.norm(a, axis=1)).all()
