"""The robust formula (9): A_R accurate up to the pole, a defined frame at it,
non-unit normals, and the polar-axis select. Bit-exact model of hdl/f9_robust.v.

Three changes to formula (9), each measured in the report:

1. A_R = 1/sqrt(Nx^2 + Nz^2) from the normalised rsqrt table (model/rsqrt.py)
   instead of 1/sqrt(1 - Ny^2) from a table uniform in Ny. For a quantised N,
   1 - Ny^2 and Nx^2 + Nz^2 differ by |N|^2 - 1 (about 1e-4 at W = 16), which
   near the pole is larger than c^2 = Nx^2 + Nz^2 itself.
2. A'y from a form without cancellation: Ay - Ny A_N = (Ay c^2 - Ny P) / |N|^2
   with P = Ax Nx + Az Nz. The paper's form subtracts two nearly equal numbers
   near the pole and assumes |N| = 1.
3. d_x and Y' = Ay c^2 - Ny P are scaled by 2^j (the rsqrt exponent, ~1/c)
   before rounding, so they keep their relative precision as c -> 0.

Exact pole (Nx = Nz = 0): the frame of the limit from the +z side, T = (1, 0, 0),
B = (0, 0, -sign Ny): A' = (Ax, -Ny Az, A_N). With ``normalize_n`` A'y and A'z are
divided by |N| (a second rsqrt of |N|^2), so A' is the exact transform of A in the
frame of N/|N|; without it they carry a factor |N| (fine for normals unit up to
quantisation, wrong in direction by up to |N| - 1 for interpolated ones).

Polar-axis select (per vector): ``axis_z`` moves the singular axis from y to z,
as the signed swizzle local = (x, -z, y) of method.md does (a y-up floor gets
T = (1, 0, 0), B = (0, 0, -1), a ceiling T = (-1, 0, 0), B = (0, 0, -1)). It is
built as the reflection (x, z, y), pure wiring, plus the subtraction of Y'
reversed (Ny P - Ay c^2, a multiplexer on the subtractor's operands): the
reflection negates local y, which changes the sign of Y' and nothing else (the
pole's fallback included), so the results are the signed swizzle's exactly,
with no negation anywhere.

Formats (W = 16): products exact (2 FI fraction bits), d_x and Y' normalised to
sQ2.(FI+G-1), rsqrt words uQ1.(W+1), outputs sQ1.FI; round half up, saturate.
"""

from __future__ import annotations

import numpy as np

from .fixed import narrow, round_shift
from .rom import robust_rsqrt_rom
from .rsqrt import rsqrt_fixed
from .spec import Spec


def reflect(v_q: np.ndarray, axis_z: np.ndarray) -> np.ndarray:
    """(x, z, y) where ``axis_z``: swap y and z (the hardware's wiring)."""
    v_q = np.asarray(v_q)
    sw = np.stack([v_q[:, 0], v_q[:, 2], v_q[:, 1]], axis=1)
    return np.where(np.asarray(axis_z, dtype=bool)[:, None], sw, v_q)


def signed_swizzle(v: np.ndarray, axis_z: np.ndarray) -> np.ndarray:
    """(x, -z, y) where ``axis_z``: the frame the select means (for references, float)."""
    v = np.asarray(v, dtype=np.float64)
    sw = np.stack([v[:, 0], -v[:, 2], v[:, 1]], axis=1)
    return np.where(np.asarray(axis_z, dtype=bool)[:, None], sw, v)


def norm_frac(spec: Spec) -> int:
    """FK: fraction bits of the normalised d_x and Y' (sQ2.FK, W + G bits)."""
    return spec.mid_frac - 1


def robust_fixed(
    a_q: np.ndarray,
    n_q: np.ndarray,
    spec: Spec,
    axis_z: np.ndarray | None = None,
    newton: bool = False,
    normalize_n: bool = True,
    table: np.ndarray | None = None,
    detail: bool = False,
):
    """A' int64 (M, 3) sQ1.FI; ``axis_z`` bool (M,) selects the z polar axis."""
    if table is None:
        table = robust_rsqrt_rom(spec)
    a_q = np.asarray(a_q, dtype=np.int64)
    n_q = np.asarray(n_q, dtype=np.int64)
    if axis_z is None:
        axis_z = np.zeros(len(a_q), dtype=bool)
    axis_z = np.asarray(axis_z, dtype=bool)
    a_q, n_q = reflect(a_q, axis_z), reflect(n_q, axis_z)
    fi, w, wm, fk, fr = spec.frac_bits, spec.width, spec.mid_width, norm_frac(spec), spec.rsqrt_frac
    ax, ay, az = a_q.T
    nx, ny, nz = n_q.T

    p = ax * nx + az * nz  # 2 FI fraction bits, exact
    an = p + ay * ny
    dx = ax * nz - az * nx
    c2 = nx * nx + nz * nz
    pole = c2 == 0
    dx = np.where(pole, ax << fi, dx)  # the +z limit: as if (Nx, Nz) = (0, 1) here
    py = np.where(pole, az << fi, p)
    yp = ay * c2 - ny * py  # 3 FI fraction bits, exact
    yp = np.where(axis_z, -yp, yp)  # the reflection's sign, undone (operands swapped)

    y_c, j_c, det = rsqrt_fixed(c2, 2 * fi, spec, table, newton)
    y_c = np.where(pole, 1 << fr, y_c)
    j_c = np.where(pole, 0, j_c)

    dxn = narrow(dx, 2 * fi - fk - j_c, wm)
    ypn = narrow(yp, 3 * fi - fk - j_c, wm)
    out_x = narrow(dxn * y_c, fk + fr - fi, w)
    if normalize_n:
        s2 = c2 + ny * ny
        y_n, j_n, _ = rsqrt_fixed(s2, 2 * fi, spec, table, newton)
        yy = round_shift(y_c * y_n, fr)
        an_m = narrow(an, 2 * fi - spec.mid_frac, wm)
        out_y = narrow(ypn * yy, fk + fr - fi - j_n, w)
        out_z = narrow(an_m * y_n, spec.mid_frac + fr - fi - j_n, w)
    else:
        out_y = narrow(ypn * y_c, fk + fr - fi, w)
        out_z = narrow(an, fi, w)
    out = np.stack([out_x, out_y, out_z], axis=1)
    if detail:
        return out, {"c2": c2, "pole": pole, "j_c": j_c, "y_c": y_c, "dxn": dxn, "ypn": ypn, "idx": det["idx"]}
    return out
