"""Stimulus for the TBN datapath: rows ``A T B N`` (12 sQ1.FI components), pure NumPy."""

from __future__ import annotations

import numpy as np

from tanspace.model.f9 import implied_frame
from tanspace.model.fixed import quantize
from tanspace.model.spec import Spec
from tanspace.model.vectorsets import normals_8bit, unit_sphere


def random_rotations(m: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orthonormal right-handed frames (T, B, N), uniform over rotations."""
    q = rng.normal(size=(m, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    w, x, y, z = q.T
    rot = np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], 1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], 1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], 1),
        ],
        1,
    )
    return rot[:, 0], rot[:, 1], rot[:, 2]


def rows(a, t, b, n, spec: Spec) -> np.ndarray:
    return np.concatenate([quantize(x, spec) for x in (a, t, b, n)], axis=1)


def random_set(name: str, m: int, spec: Spec, rng: np.random.Generator) -> np.ndarray:
    """``frames``: random rotations, |A| in [0, 1.6]; ``implied``: the frame formula
    (9) implies; ``interpolated``: frames whose rows are perturbed and scaled as
    interpolation leaves them; ``n8``: implied frames of 8-bit normals."""
    a = unit_sphere(m, rng) * rng.uniform(0.0, 1.6, size=(m, 1))
    if name == "frames":
        t, b, n = random_rotations(m, rng)
    elif name == "implied":
        n = unit_sphere(m, rng)
        n = n[np.abs(n[:, 1]) < 0.9999]
        a = a[: len(n)]
        t, b = implied_frame(n)
    elif name == "interpolated":
        t, b, n = random_rotations(m, rng)
        t, b, n = (x * rng.uniform(0.9, 1.1, size=(m, 1)) + rng.normal(0, 0.02, size=(m, 3)) for x in (t, b, n))
    elif name == "n8":
        n = normals_8bit(m, rng)
        n = n[np.hypot(n[:, 0], n[:, 2]) > 1e-3]
        a = a[: len(n)]
        t, b = implied_frame(n / np.linalg.norm(n, axis=1, keepdims=True))
    else:
        raise ValueError(f"tbn random set {name!r}")
    return rows(a, t, b, n, spec)


def directed(spec: Spec, rng: np.random.Generator) -> dict[str, np.ndarray]:
    m = 32
    t, b, n = random_rotations(m, rng)
    q = lambda x: quantize(x, spec)  # noqa: E731
    cases = {
        "A = 0": np.concatenate([np.zeros((m, 3), np.int64), q(t), q(b), q(n)], 1),
        "A = N": rows(n, t, b, n, spec),
        "A = -T": rows(-t, t, b, n, spec),
        "floor frame (N = +y)": rows(
            unit_sphere(m, rng),
            np.tile([1.0, 0, 0], (m, 1)),
            np.tile([0, 0, -1.0], (m, 1)),
            np.tile([0, 1.0, 0], (m, 1)),
            spec,
        ),
    }
    one_lsb = np.zeros((m, 3), np.int64)
    one_lsb[np.arange(m), rng.integers(0, 3, m)] = rng.choice([-1, 1], m)
    cases["|A| = 1 LSB (largest exponent)"] = np.concatenate([one_lsb, q(t), q(b), q(n)], 1)
    lo, hi = spec.qmin, spec.qmax
    ext = rng.choice([lo, hi, 0, 1, -1], size=(256, 12))
    ext[:2] = [[hi] * 12, [lo] * 12]
    cases["largest and smallest codes"] = ext.astype(np.int64)
    return cases
