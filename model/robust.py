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

``fine`` (the ``precise`` core): TBN's accuracy for unit normals, three changes to
the unit-normal form (:func:`fine_formats` gives the widths):

* 1/c from the linearly interpolated table (model/rsqrt.py, :func:`rsqrt_linear`):
  its error is some 1e-7, against the piecewise-constant table's 1.8e-4;
* |N| divided out to first order: with e = |N|^2 - 1 (exact, rounded to EW bits,
  FE fraction bits, saturating: a unit normal quantised to W bits has |e| about
  2**-(W-2)), A'y is Y' (1/c)(1 - e/2) and A'z = A_N (1 - e/2): three
  multiplications (Ny^2, (1/c) e, A_N e) instead of a second rsqrt;
* d_x and Y' normalised to sQ1.W (W + 2 bits, one fraction bit more than the robust
  cores' sQ2.(FI+G-1)), so each output is rounded about once.
"""

from __future__ import annotations

import numpy as np

from .fixed import FixedResult, Int, narrow, round_shift
from .rom import robust_rsqrt_rom, rsqrt_lin_rom
from .rsqrt import rsqrt_fixed, rsqrt_linear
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


def fine_formats(spec: Spec) -> dict[str, int]:
    """The fine core's widths (fraction bits F*, widths *W): d_x and Y' normalised to
    sQ1.FD in W + 2 bits; e in EW bits with FE fraction bits (range +-2**-6); A_N
    rounded to sQ1.FA in W + 2 bits for its correction."""
    fi = spec.frac_bits
    fe = min(spec.width + 7, 2 * fi)
    return {"FD": spec.width, "DW": spec.width + 2, "FE": fe, "EW": fe - 5, "FA": spec.width, "AW": spec.width + 2}


def robust_fixed(
    a_q: Int,
    n_q: Int,
    spec: Spec,
    axis_z: Int | None = None,
    newton: bool = False,
    normalize_n: bool = True,
    table: Int | None = None,
    detail: bool = False,
    fine: bool = False,
) -> FixedResult:
    """A' int64 (M, 3) sQ1.FI; ``axis_z`` bool (M,) selects the z polar axis;
    ``fine``: the precise core (module docstring; unit normals, no ``normalize_n``)."""
    if fine and (normalize_n or newton):
        raise ValueError("the fine form is for unit normals with the linear table: no normalize_n, no newton")
    if table is None and not fine:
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

    if fine:
        y_c, j_c, det = rsqrt_linear(c2, 2 * fi, spec, *rsqrt_lin_rom(spec))
    else:
        y_c, j_c, det = rsqrt_fixed(c2, 2 * fi, spec, table, newton)
    y_c = np.where(pole, 1 << fr, y_c)
    j_c = np.where(pole, 0, j_c)
    if fine:
        f = fine_formats(spec)
        fd = f["FD"]
        dxn = narrow(dx, 2 * fi - fd - j_c, f["DW"])
        ypn = narrow(yp, 3 * fi - fd - j_c, f["DW"])
        e = narrow(c2 + ny * ny - (1 << (2 * fi)), 2 * fi - f["FE"], f["EW"])  # |N|^2 - 1
        y_cn = y_c - round_shift(y_c * e, f["FE"] + 1)  # (1/c)(1 - e/2), uQ1.FR
        an_r = narrow(an, 2 * fi - f["FA"], f["AW"])
        z_full = (an << 1) - round_shift(an_r * e, f["FA"] + f["FE"] - 2 * fi)  # A_N (1 - e/2), 2 FI + 1 bits
        out = np.stack(
            [narrow(dxn * y_c, fd + fr - fi, w), narrow(ypn * y_cn, fd + fr - fi, w), narrow(z_full, fi + 1, w)],
            axis=1,
        )
        if detail:
            return out, {
                "c2": c2,
                "pole": pole,
                "j_c": j_c,
                "y_c": y_c,
                "dxn": dxn,
                "ypn": ypn,
                "e": e,
                "idx": det["idx"],
            }
        return out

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
