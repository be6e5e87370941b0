"""Formula (9) in float64, and the tangent frame it implies.

Arrays are (M, 3) float64: columns x, y, z. A is the object-space vector to
transform (L, V or H), N the unit normal; the result A' is in tangent space.

    A_N = A . N,  A_R = 1/sqrt(1 - Ny^2)
    A'x = (Ax Nz - Az Nx) A_R,  A'y = (Ay - Ny A_N) A_R,  A'z = A_N
"""

from __future__ import annotations

import numpy as np

from .rom import a_r, ar_address_float, ar_rom
from .spec import Spec


def f9_float(a: np.ndarray, n: np.ndarray, ar: np.ndarray | None = None) -> np.ndarray:
    """Formula (9); ``ar`` per vector, or the exact A_R (inf at |Ny| >= 1: then
    A'x and A'y are NaN or inf, the pole being singular)."""
    a = np.asarray(a, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    ax, ay, az = a[:, 0], a[:, 1], a[:, 2]
    nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
    an = ax * nx + ay * ny + az * nz
    if ar is None:
        ar = a_r(ny)
    with np.errstate(invalid="ignore", over="ignore"):
        return np.stack([(ax * nz - az * nx) * ar, (ay - ny * an) * ar, an], axis=1)


def f9_float_rom(a: np.ndarray, n: np.ndarray, spec: Spec) -> np.ndarray:
    """Formula (9) with A_R read from the quantised ROM of ``spec`` (float arithmetic)."""
    table = ar_rom(spec) * 2.0**-spec.rom_frac
    return f9_float(a, n, table[ar_address_float(np.asarray(n)[:, 1], spec)])


def implied_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """T and B of the frame formula (9) implies (method.md), for unit N:
    ``T = (Nz, 0, -Nx)/c``, ``B = (-Nx Ny, c^2, -Ny Nz)/c``, ``c = sqrt(Nx^2 + Nz^2)``.
    Singular at c = 0 (NaN there)."""
    n = np.asarray(n, dtype=np.float64)
    nx, ny, nz = n[:, 0], n[:, 1], n[:, 2]
    c = np.sqrt(nx * nx + nz * nz)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.stack([nz, np.zeros_like(nz), -nx], axis=1) / c[:, None]
        b = np.stack([-nx * ny, c * c, -ny * nz], axis=1) / c[:, None]
    return t, b


def swizzle_z(v: np.ndarray) -> np.ndarray:
    """The polar-axis select's signed swizzle: world (x, y, z) to local (x, -z, y).

    Applied to both A and N, it moves formula (9)'s singular axis from y to z."""
    v = np.asarray(v)
    return np.stack([v[:, 0], -v[:, 2], v[:, 1]], axis=1)


def implied_rotation(n: np.ndarray, axis_z: np.ndarray | None = None) -> np.ndarray:
    """The rotation formula (9) applies, as (M, 3, 3) rows (T, B, N) in world
    coordinates: A' = R A. With ``axis_z`` (bool (M,)) true, the polar-axis select's
    frame: formula (9) on the signed swizzle (x, -z, y) of A and N, so R = R9(S N) S.
    NaN where the (swizzled) normal sits on the pole (c = 0)."""
    n = np.asarray(n, dtype=np.float64)
    sel = np.zeros(len(n), dtype=bool) if axis_z is None else np.asarray(axis_z, dtype=bool)
    local = np.where(sel[:, None], swizzle_z(n), n)
    t, b = implied_frame(local)
    r = np.stack([t, b, local], axis=1)
    # a local row r maps to the world row r S, S the swizzle: (x, y, z) -> (x, -z, y)
    world = np.stack([r[:, :, 0], r[:, :, 2], -r[:, :, 1]], axis=2)
    return np.where(sel[:, None, None], world, r)
