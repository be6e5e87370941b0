"""The named, seeded vector sets every test, benchmark and sweep draws from.

All return float64 (M, 3) arrays; pairs are (A, N). Unit vectors unless named
otherwise.
"""

from __future__ import annotations

import numpy as np


def unit_sphere(m: int, rng: np.random.Generator) -> np.ndarray:
    """Uniform on the unit sphere (normalised Gaussians)."""
    v = rng.normal(size=(m, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def pole_crowded(m: int, rng: np.random.Generator, lo: float = 1e-6, hi: float = 1e-1) -> np.ndarray:
    """Unit normals crowded at the y pole: 1 - |Ny| log-uniform in [lo, hi], either
    sign, azimuth uniform."""
    gap = np.exp(rng.uniform(np.log(lo), np.log(hi), size=m))
    ny = (1.0 - gap) * rng.choice([-1.0, 1.0], size=m)
    c = np.sqrt(gap * (2.0 - gap))  # sqrt(1 - ny^2), without cancellation
    phi = rng.uniform(-np.pi, np.pi, size=m)
    return np.stack([c * np.sin(phi), ny, c * np.cos(phi)], axis=1)


def normals_8bit(m: int, rng: np.random.Generator) -> np.ndarray:
    """Unit normals rounded as an 8-bit normal map stores them: (n + 1) / 2 * 255,
    rounded, decoded back (so |N| != 1 by up to about 1%)."""
    n = unit_sphere(m, rng)
    code = np.rint((n + 1.0) * 0.5 * 255.0)
    return code / 255.0 * 2.0 - 1.0


def scaled(v: np.ndarray, rng: np.random.Generator, lo: float = 0.9, hi: float = 1.1) -> np.ndarray:
    """Rows rescaled to lengths uniform in [lo, hi] (interpolated normals)."""
    return v * rng.uniform(lo, hi, size=(v.shape[0], 1))


def pairs(name: str, m: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(A, N) of a named set: ``sphere``, ``pole``, ``n8`` (8-bit normals),
    ``nonunit`` (|N| in [0.9, 1.1])."""
    rng = np.random.default_rng(seed)
    a = unit_sphere(m, rng)
    if name == "sphere":
        n = unit_sphere(m, rng)
    elif name == "pole":
        n = pole_crowded(m, rng)
    elif name == "n8":
        n = normals_8bit(m, rng)
    elif name == "nonunit":
        n = scaled(unit_sphere(m, rng), rng)
    else:
        raise ValueError(f"vector set {name!r}: expected sphere, pole, n8 or nonunit")
    return a, n
