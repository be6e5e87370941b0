"""Float formula (9) against the float TBN transform with its implied frame."""

import numpy as np

from tanspace.model.f9 import f9_float, implied_frame, swizzle_z
from tanspace.model.tbn import tbn_float
from tanspace.model.vectorsets import pole_crowded, unit_sphere

EPS = np.finfo(np.float64).eps


def test_f9_equals_tbn_with_implied_frame(rng):
    m = 200_000
    a = unit_sphere(m, rng)
    n = np.concatenate([unit_sphere(m, rng), pole_crowded(m // 4, rng)])[:m]
    t, b = implied_frame(n)
    diff = np.abs(f9_float(a, n) - tbn_float(a, t, b, n)).max(1)
    c2 = n[:, 0] ** 2 + n[:, 2] ** 2
    # Float N is unit only to a few eps; formula (9) assumes 1 - Ny^2 == Nx^2 + Nz^2,
    # so that residue is amplified by A_R^2 = 1/c^2 (derived in tests/README.md).
    away = c2 >= 1e-3
    assert away.sum() >= 100_000
    assert diff[away].max() <= 1e-12
    assert (diff <= 1e-14 + 8 * EPS / c2).all()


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
