"""Stimulus for the robust datapaths: rows ``Ax Ay Az Nx Ny Nz axis`` (sQ1.FI
components, the axis bit 0 or 1), pure NumPy."""

from __future__ import annotations

import numpy as np

from tanspace.model.fixed import quantize
from tanspace.model.spec import Spec
from tanspace.model.vectorsets import normals_8bit, pole_crowded, scaled, unit_sphere
from tb.f9_stimulus import directed as f9_directed


def with_axis(rows: np.ndarray, axis) -> np.ndarray:
    axis = np.broadcast_to(np.asarray(axis, dtype=np.int64), (len(rows),))
    return np.concatenate([rows, axis[:, None]], axis=1)


def directed(spec: Spec, rng: np.random.Generator) -> dict[str, np.ndarray]:
    q = lambda x: quantize(np.asarray(x, dtype=np.float64), spec)  # noqa: E731
    one = 1 << spec.frac_bits
    m = 24
    a = q(unit_sphere(m, rng))
    cases = {f"{k} (axis y)": with_axis(v, 0) for k, v in f9_directed(spec, rng).items()}
    cases.update({f"{k} (axis z)": with_axis(v, 1) for k, v in f9_directed(spec, rng).items()})
    for sign in (1, -1):
        cases[f"N = (0, {sign:+d}, 0), axis y: the fallback frame"] = with_axis(
            np.concatenate([a, np.tile([0, sign * one, 0], (m, 1))], 1), 0
        )
        cases[f"N = (0, 0, {sign:+d}), axis z: the fallback frame"] = with_axis(
            np.concatenate([a, np.tile([0, 0, sign * one], (m, 1))], 1), 1
        )
        cases[f"floor/ceiling N = (0, {sign:+d}, 0), axis z"] = with_axis(
            np.concatenate([a, np.tile([0, sign * one, 0], (m, 1))], 1), 1
        )
    tiny = np.array([[dx, dz] for dx in (-2, -1, 0, 1, 2) for dz in (-2, -1, 0, 1, 2)], dtype=np.int64)
    ny = np.array([one, one - 1, one - 3, -one, -(one - 1)])
    near = np.array([[t[0], y, t[1]] for y in ny for t in tiny], dtype=np.int64)
    cases["Nx, Nz within 2 LSB of the pole"] = with_axis(np.concatenate([q(unit_sphere(len(near), rng)), near], 1), 0)
    big = np.array([[0, v, 0] for v in (spec.qmax, spec.qmin, int(0.9 * one), int(1.1 * one), 1, -1)])
    cases["Nx = Nz = 0, |Ny| != 1"] = with_axis(np.concatenate([q(unit_sphere(len(big), rng)), big], 1), 0)
    cases["N = 0"] = with_axis(np.concatenate([a, np.zeros((m, 3), np.int64)], 1), 0)
    return cases


def rsqrt_sweep(spec: Spec, rng: np.random.Generator) -> np.ndarray:
    """One vector per robust rsqrt entry: integer Nx, Nz with Nx^2 + Nz^2 (= c^2,
    exact) in the middle of each entry's mantissa interval, c^2 in [1/4, 1)."""
    half = 1 << (spec.robust_rsqrt_addr_bits - 1)
    k = np.arange(half)
    m = np.concatenate([1 + (k + 0.5) / half, 2 * (1 + (k + 0.5) / half)])  # mantissa in [1, 4)
    target = np.floor(m / 4 * float(1 << (2 * spec.frac_bits))).astype(np.int64)  # c^2 in 2 FI fraction bits
    nz = np.floor(np.sqrt(target)).astype(np.int64)
    nx = np.rint(np.sqrt(np.maximum(target - nz * nz, 0))).astype(np.int64)
    c2 = (nx * nx + nz * nz) * 2.0 ** (-2 * spec.frac_bits)
    ny = np.rint(np.sqrt(np.maximum(1 - c2, 0)) * (1 << spec.frac_bits)).astype(np.int64) * rng.choice([-1, 1], len(m))
    flip = rng.choice([-1, 1], size=(len(m), 2))
    n = np.stack([nx * flip[:, 0], ny, nz * flip[:, 1]], axis=1)
    return with_axis(np.concatenate([quantize(unit_sphere(len(m), rng), spec), n], 1), 0)


def random_set(name: str, m: int, spec: Spec, rng: np.random.Generator) -> np.ndarray:
    a = unit_sphere(m, rng)
    n = {"sphere": unit_sphere, "pole": pole_crowded, "n8": normals_8bit}.get(name)
    n = n(m, rng) if n else scaled(unit_sphere(m, rng), rng)
    axis = rng.integers(0, 2, size=m)
    return with_axis(np.concatenate([quantize(a, spec), quantize(n, spec)], 1), axis)


def local(rows: np.ndarray, spec: Spec) -> tuple[np.ndarray, np.ndarray]:
    """The quantised A and N in the frame the axis bit selects (the signed swizzle
    (x, -z, y) of method.md), as floats: the exact reference's inputs."""
    from tanspace.model.fixed import dequantize
    from tanspace.model.robust import signed_swizzle

    axis = rows[:, 6].astype(bool)
    a = signed_swizzle(dequantize(rows[:, 0:3], spec.frac_bits), axis)
    n = signed_swizzle(dequantize(rows[:, 3:6], spec.frac_bits), axis)
    return a, n
