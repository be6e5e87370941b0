"""Stimulus for the formula (9) datapaths: directed hard cases and random sets,
as quantised sQ1.FI rows ``Ax Ay Az Nx Ny Nz`` (int64, shape (M, 6)).

Pure NumPy: the cocotb tests and the batch runs both draw from here.
"""

from __future__ import annotations

import numpy as np

from tanspace.model.fixed import quantize
from tanspace.model.spec import Spec
from tanspace.model.vectorsets import normals_8bit, pairs, unit_sphere


def _normal_with_ny(ny_q: np.ndarray, spec: Spec, rng: np.random.Generator) -> np.ndarray:
    """Quantised (near) unit normals with exactly the given Ny codes, azimuth random."""
    one = float(1 << spec.frac_bits)
    ny = ny_q.astype(np.float64)
    c = np.sqrt(np.maximum(0.0, one * one - ny * ny))
    phi = rng.uniform(-np.pi, np.pi, size=len(ny_q))
    return np.stack([np.rint(c * np.sin(phi)), ny, np.rint(c * np.cos(phi))], axis=1).astype(np.int64)


def _rows(a_q: np.ndarray, n_q: np.ndarray) -> np.ndarray:
    return np.concatenate([a_q, n_q], axis=1).astype(np.int64)


def directed(spec: Spec, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """The named hard cases of the RTL issue, each a block of rows."""
    q = lambda x: quantize(np.asarray(x, dtype=np.float64), spec)  # noqa: E731
    one = 1 << spec.frac_bits
    m = 24
    a_unit = q(unit_sphere(m, rng))
    cases: dict[str, np.ndarray] = {}

    for sign, name in ((1, "Ny = +1"), (-1, "Ny = -1")):
        cases[name] = _rows(a_unit, np.tile([0, sign * one, 0], (m, 1)))

    # |Ny| at and around each of the last four ROM boundaries, both signs
    step = one >> spec.rom_addr_bits if spec.frac_bits >= spec.rom_addr_bits else 1
    bounds = [one - k * step for k in (3, 2, 1, 0)]
    ny_codes = np.array([b + d for b in bounds for d in (-1, 0, 1) if b + d <= spec.qmax])
    ny_codes = np.concatenate([ny_codes, -ny_codes])
    n_b = _normal_with_ny(np.repeat(ny_codes, 4), spec, rng)
    cases["last four ROM boundaries"] = _rows(q(unit_sphere(len(n_b), rng)), n_b)

    n_eq = _normal_with_ny(np.zeros(m, dtype=np.int64), spec, rng)
    cases["Ny = 0"] = _rows(a_unit, n_eq)
    n = unit_sphere(4 * m, rng)
    back = n[n[:, 2] < 0][:m]
    cases["Nz < 0"] = _rows(a_unit[: len(back)], q(back))
    phi = rng.uniform(-np.pi / 2, np.pi / 2, size=m)
    cases["Nz = 0"] = _rows(a_unit, q(np.stack([np.cos(phi), np.sin(phi), 0 * phi], 1)))
    cases["Nx = 0"] = _rows(a_unit, q(np.stack([0 * phi, np.sin(phi), np.cos(phi)], 1)))

    n_q = q(unit_sphere(m, rng))
    cases["A = N"] = _rows(n_q, n_q)
    cases["A = -N"] = _rows(-n_q, n_q)
    nf = unit_sphere(m, rng)
    perp = np.cross(nf, unit_sphere(m, rng))
    perp /= np.linalg.norm(perp, axis=1, keepdims=True)
    cases["A perpendicular to N"] = _rows(q(perp), q(nf))
    cases["A = 0"] = _rows(np.zeros((m, 3), dtype=np.int64), n_q)

    lo, hi = spec.qmin, spec.qmax
    grid = np.array(np.meshgrid(*[[lo, hi]] * 6, indexing="ij")).reshape(6, -1).T
    cases["largest and smallest codes"] = grid.astype(np.int64)
    small = np.array(np.meshgrid(*[[-1, 0, 1]] * 6, indexing="ij")).reshape(6, -1).T
    cases["smallest magnitudes (0, +-1 LSB)"] = small[rng.permutation(len(small))[:128]].astype(np.int64)

    base = unit_sphere(m, rng)
    cases["|N| = 0.9"] = _rows(a_unit, q(0.9 * base))
    cases["|N| = 1.1"] = _rows(a_unit, q(1.1 * base))
    cases["8-bit normals"] = _rows(q(unit_sphere(4 * m, rng)), q(normals_8bit(4 * m, rng)))
    return cases


def rom_sweep(spec: Spec, rng: np.random.Generator) -> np.ndarray:
    """One vector per reachable ROM entry and sign of Ny: every address is read."""
    one = 1 << spec.frac_bits
    if spec.frac_bits >= spec.rom_addr_bits:
        step = one >> spec.rom_addr_bits
        codes = np.arange(spec.rom_depth) * step + rng.integers(0, step, size=spec.rom_depth)
    else:
        codes = np.arange(one)
    codes = np.concatenate([codes, -codes])
    n_q = _normal_with_ny(codes, spec, rng)
    return _rows(quantize(unit_sphere(len(codes), rng), spec), n_q)


def random_set(name: str, m: int, spec: Spec, rng: np.random.Generator) -> np.ndarray:
    """A named set of tanspace.model.vectorsets (``sphere``, ``pole``: 1 - |Ny| log-uniform in
    [1e-6, 1e-1], ``nonunit``: |N| in [0.9, 1.1]), quantised; seeded from ``rng``."""
    a, n = pairs(name, m, seed=int(rng.integers(1 << 31)))
    return _rows(quantize(a, spec), quantize(n, spec))
