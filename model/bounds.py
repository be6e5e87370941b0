"""Error bounds of the bit-exact models against their float64 references,
derived from the formats in model/spec.py. Tests hold the models (and so the
RTL) to them.

All references are evaluated in float64 on the *quantised* inputs: the values
the hardware receives. Bounds are per vector and per component, in output LSB
(2**-FI); ``h = 2**-(G+1)`` is half an intermediate LSB expressed in output LSB.

Formula (9), datapath only (reference: float formula (9) with the same
quantised ROM word A_Rq). One half-up rounding errs by at most 1/2 of its
target LSB; A_N and dy feed on rounded values::

    |A'x - ref x| <= 1/2 + A_Rq h
    |A'y - ref y| <= 1/2 + A_Rq (1 + |Ny|) h        (A_N's rounding is scaled by Ny)
    |A'z - ref z| <= 1/2

Formula (9), total (reference: exact A_R = 1/sqrt(1 - Ny^2)): add the ROM's
sampling and quantisation error, ``|ref_k| * eps[addr]`` for k = x, y, where
``eps`` is the entry's worst relative error over the |Ny| that address it
(:func:`tanspace.model.rom.ar_rom_rel_error`). Finite for |Ny| < 1; it explodes in
the last entries, which is where "away from the pole" ends.

Both hold while no narrowing saturates: :func:`f9_unsaturated` tells which
vectors qualify (unit inputs away from the pole always do).

TBN (reference: float TBN on the quantised inputs): with ``d`` the exact dot
products and ``v`` their rounded values, ``|v - d| <= sqrt(3) h`` LSB, the unit
vector moves by at most ``2 |v - d| / |v|``, the rsqrt is off by a relative
``delta`` (:func:`rsqrt_newton_delta`, exhaustive over the mantissas)::

    |A'k - ref k| <= 1/2 + mv + (|ref k| + mv LSB) delta / LSB,   mv = 2 sqrt(3) h / |v|

TBN on a mesh (reference: the MikkTSpace decode the map was baked against): the TBN
frame a renderer has there is interpolated, not orthonormal, and TBN's shading then
differs from the decode's by a factor of two lengths (:func:`tbn_decode_gap`).
"""

from __future__ import annotations

import math

import numpy as np

from .fixed import dequantize
from .rom import a_r, ar_address, ar_rom, ar_rom_rel_error, rsqrt_rom
from .rsqrt import newton_step, rsqrt_fixed
from .spec import Spec


def f9_bound_lsb(n_q: np.ndarray, spec: Spec, ref_exact: np.ndarray | None = None) -> np.ndarray:
    """Per-component bound (M, 3) in LSB for the formula (9) model.

    Without ``ref_exact``: against float formula (9) with the quantised ROM.
    With ``ref_exact`` (float formula (9), exact A_R, on the same inputs): against it.
    """
    n_q = np.asarray(n_q, dtype=np.int64)
    addr = ar_address(n_q[:, 1], spec)
    arq = ar_rom(spec)[addr] * 2.0**-spec.rom_frac
    h = 2.0 ** -(spec.guard + 1)
    ny = np.abs(dequantize(n_q[:, 1], spec.frac_bits))
    bx = 0.5 + arq * h
    by = 0.5 + arq * (1.0 + ny) * h
    bz = np.full_like(bx, 0.5)
    if ref_exact is not None:
        eps = ar_rom_rel_error(spec)[addr]
        ref = np.asarray(ref_exact, dtype=np.float64)
        bx = bx + np.abs(ref[:, 0]) * eps / spec.lsb
        by = by + np.abs(ref[:, 1]) * eps / spec.lsb
    return np.stack([bx, by, bz], axis=1)


def f9_unsaturated(detail: dict[str, np.ndarray], out_q: np.ndarray, spec: Spec) -> np.ndarray:
    """True where no narrowing of the formula (9) model reached a saturation limit
    (conservative: a value sitting exactly on a limit counts as saturated)."""
    lo_m, hi_m = -(1 << (spec.mid_width - 1)), (1 << (spec.mid_width - 1)) - 1
    ok = np.ones(out_q.shape[0], dtype=bool)
    for key in ("an", "dx", "dy"):
        ok &= (detail[key] > lo_m) & (detail[key] < hi_m)
    ok &= ((out_q > spec.qmin) & (out_q < spec.qmax)).all(1)
    return ok


def angle_bound_deg(bound_lsb: np.ndarray, ref: np.ndarray, spec: Spec) -> np.ndarray:
    """Largest angle (degrees) between ``ref`` and any vector within the component
    bounds: asin(|e| / |ref|), |e| the bound vector's length (90 if it reaches 0)."""
    e = np.linalg.norm(bound_lsb, axis=1) * spec.lsb
    r = np.linalg.norm(np.asarray(ref, dtype=np.float64), axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(r > 0, e / r, np.inf)
    return np.degrees(np.arcsin(np.minimum(ratio, 1.0)))


def f9_band_bounds(spec: Spec, bands: tuple[tuple[float, float], ...]) -> list[dict[str, float]]:
    """Worst case of the formula (9) bounds per |Ny| band for unit vectors
    (|ref_k| <= 1), over every representable |Ny| < 1 of the band."""
    ny_q = np.arange(0, 1 << spec.frac_bits, dtype=np.int64)
    ny = ny_q * spec.lsb
    addr = ar_address(ny_q, spec)
    arq = ar_rom(spec)[addr] * 2.0**-spec.rom_frac
    eps = ar_rom_rel_error(spec)[addr]
    h = 2.0 ** -(spec.guard + 1)
    bx = 0.5 + arq * h
    by = 0.5 + arq * (1 + ny) * h
    rows = []
    for lo, hi in bands:
        sel = (ny >= lo) & (ny < hi) if hi < 1 else (ny >= lo)
        dpx, dpy = bx[sel].max(), by[sel].max()
        tot = (bx + eps / spec.lsb)[sel].max(), (by + eps / spec.lsb)[sel].max()
        e_dp = np.hypot(np.hypot(bx[sel], by[sel]), 0.5) * spec.lsb
        e_tot = np.hypot(np.hypot(bx[sel] + eps[sel] / spec.lsb, by[sel] + eps[sel] / spec.lsb), 0.5)
        rows.append(
            {
                "lo": lo,
                "hi": hi,
                "datapath_x_lsb": float(dpx),
                "datapath_y_lsb": float(dpy),
                "datapath_deg": float(np.degrees(np.arcsin(min(1.0, e_dp.max())))),
                "rom_eps_max": float(eps[sel].max()),
                "total_x_lsb": float(tot[0]),
                "total_y_lsb": float(tot[1]),
                "total_deg": float(np.degrees(np.arcsin(min(1.0, (e_tot * spec.lsb).max())))),
                "ar_exact_max": float(a_r(ny[sel]).max()),
            }
        )
    return rows


def rsqrt_newton_delta(spec: Spec) -> float:
    """Worst relative error of the rsqrt with its Newton step, exhaustive over
    every mantissa the Newton step can see (uQ2.FN in [1, 4]) paired with the
    table entry it can come with (its own, or the previous one when rounding
    carried it over an interval boundary)."""
    fn = spec.newton_frac
    x = np.arange(1 << fn, (4 << fn) + 1, dtype=np.int64)  # m = x 2^-fn in [1, 4]
    table = rsqrt_rom(spec)
    y, j, det = rsqrt_fixed(x, fn, spec, table, newton=True)
    worst = np.abs(y * 2.0**-spec.rsqrt_frac * 2.0 ** j.astype(np.float64) * np.sqrt(x * 2.0**-fn) - 1)
    # The index comes from the unrounded mantissa: a mantissa rounded up onto the
    # start of an interval can still carry the previous entry.
    idx = det["idx"]
    prev = np.where(np.diff(idx, prepend=idx[0]) != 0)[0]
    yp = newton_step(table[idx[prev - 1]], x[prev], spec)
    jp = 2.0 ** j[prev - 1].astype(np.float64)
    worst_prev = np.abs(yp * 2.0**-spec.rsqrt_frac * jp * np.sqrt(x[prev] * 2.0**-fn) - 1)
    exhaustive = max(worst.max(), worst_prev.max() if worst_prev.size else 0.0)
    # A finer x is first rounded to M: |M - m| <= 2^-(FN+1) moves 1/sqrt by at most
    # a relative 2^-(FN+2).
    return float((1 + exhaustive) * (1 + 2.0 ** -(fn + 2)) - 1)


def tbn_bound_lsb(v_q: np.ndarray, ref: np.ndarray, spec: Spec, delta: float) -> np.ndarray:
    """Per-component bound (M, 3) in LSB of the fixed TBN against float TBN on the
    same quantised inputs; ``v_q`` the model's rounded dot products (sQ1.FM)."""
    v = np.linalg.norm(dequantize(v_q, spec.mid_frac), axis=1)
    h = 2.0 ** -(spec.guard + 1)
    with np.errstate(divide="ignore"):
        move = np.where(v > 0, 2.0 * np.sqrt(3.0) * h / v, np.inf)[:, None]  # LSB
    # the rsqrt error scales v_k/|v|, which is within `move` of ref_k
    return 0.5 + move + (np.abs(np.asarray(ref)) + move * spec.lsb) * delta / spec.lsb


# float64's unit roundoff: one rounding errs by a relative 2**-53 at most
_U = 2.0**-53
# the rounding terms of f9_tbn_float_gap, in u, each summed in its docstring
_F9_ROUNDING_U = 7
_TBN_ROUNDING_U = 20
_UNIT_A_U = 4


def unit_defect(v: np.ndarray) -> np.ndarray:
    """``|v|^2 - 1`` per row of a float64 (M, 3) array, exact and then rounded once.

    A float unit vector is unit only to a few u, and that defect is all formula (9)'s
    float error near the pole: the squares are split (Veltkamp) into parts whose
    products float64 holds exactly, and summed exactly (``math.fsum``). Extended
    precision would not do: near the pole the defect is smaller than its rounding."""
    v = np.asarray(v, dtype=np.float64)
    hi = v * (2.0**27 + 1)
    hi = hi - (hi - v)  # the top 26 bits of v
    lo = v - hi
    parts = np.concatenate([hi * hi, 2 * hi * lo, lo * lo], axis=1)
    return np.array([math.fsum([*row, -1.0]) for row in parts.tolist()])


def f9_tbn_float_gap(a: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Per-component bound (M, 3) on ``|f9_float(A, N) - tbn_float(A, T, B, N)|``, (T, B)
    the frame formula (9) implies (``f9.implied_frame``), both in float64: the two float
    references agree to it. ``a``, ``n``: (M, 3) float64, A normalised in float (|A| - 1
    within 4u, u = 2**-53, as ``vectorsets.unit_sphere`` makes it), N of any length near
    1: its exact defect ``nu = |N|^2 - 1`` (:func:`unit_defect`) enters the bound.
    Infinite where ``c^2 = Nx^2 + Nz^2`` is not above ``4 |nu|``.

    Exactly, and with |N| = 1, A'x = (Ax Nz - Az Nx)/c = A.T and A'y = (Ay - Ny A_N)/c =
    A.B, because c (A.B) = Ay (c^2 + Ny^2) - Ny A_N. In float64 they differ by:

    * N not unit. Formula (9) takes 1 - Ny^2 = c^2 - nu for c^2, so its A_R is
      (1/c) (1 - nu/c^2)^(-1/2), off by a relative ``g = |nu| / (2 c^2) (1 + |nu| / c^2)``
      (for ``|nu| <= c^2 / 4``) on A'x and A'y, which are at most |A| (Cauchy-Schwarz:
      ``|Ax Nz - Az Nx| <= |A| c``). And Ay - Ny A_N = c (A.B) - nu Ay: ``|nu| |A| / c``
      more on A'y. TBN divides by |(A.T, A.B, A.N)| = |A| (1 + nu'), |nu'| <= |nu| / 2
      (T is unit, B and N have length sqrt(1 + nu), all three orthogonal), and formula (9)
      keeps |A|: ``|nu| / 2 + (|A| - 1)`` on every component.
    * Formula (9)'s rounding. Ay - Ny A_N is computed to 5u |A| absolute (A_N to 3u, the
      product and the difference one u each), not in proportion to c, so A_R makes it
      ``5u |A| / c``. The rest is relative, 7u: Ax Nz - Az Nx (2u of |A| c), A_R (3.5u:
      (1 - |Ny|)(1 + |Ny|), the square root, the division), the last product (u); A'z
      = A_N (3u) is within it.
    * TBN's rounding, relative to |A|, 20u: T and B (8u at most, B_y = c^2 / c with c
      to 2u), the dot products (3u), the renormalisation (3.5u), second-order terms
      (rounded up).

    So, with ``r = (7 + 20 + 4) u + |nu| / 2``::

        |dx| <= |A| (g + r)
        |dy| <= |A| (g + (|nu| + 5u) / c + r)
        |dz| <= |A| r

    g's 1/c^2 is formula (9)'s own near the pole: there a float N whose length is off by
    a few u already moves A' by ``nu / (2 c^2)``.
    """
    a = np.asarray(a, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    nu = np.abs(unit_defect(n))
    c2 = n[:, 0] ** 2 + n[:, 2] ** 2
    c = np.sqrt(c2)
    a_len = np.linalg.norm(a, axis=1) * (1 + 4 * _U)
    r = (_F9_ROUNDING_U + _TBN_ROUNDING_U + _UNIT_A_U) * _U + nu / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        ok = c2 > 4 * nu
        g = np.where(ok, nu / (2 * c2) * (1 + nu / c2), np.inf)
        gy = np.where(ok, (nu + 5 * _U) / c, np.inf)
    return a_len[:, None] * np.stack([g + r, g + gy + r, np.where(ok, r, np.inf)], axis=1)


def tbn_decode_gap(t: np.ndarray, b: np.ndarray, n: np.ndarray, truth: np.ndarray) -> np.ndarray:
    """Bound (M,) on ``|s . tbn_float(A, T, B, N) - truth|``, the TBN baseline's shading
    against the MikkTSpace decode's, ``truth = normalize(M^T s) . A``, M the matrix of
    rows T, B, N (a mesh's interpolated frame: not orthonormal), s and A unit (the map's
    sample and L or H). Both shade with M^T s . A: TBN divides it by |M A|, the decode by
    |M^T s|, so the gap is exactly ``truth (|M^T s| / |M A| - 1)``, and both lengths lie
    between M's least and largest singular values: |gap| <= |truth| (kappa - 1),
    kappa = sigma_max / sigma_min (infinite for a singular M). Zero for an orthonormal
    frame (the map scenes)."""
    m = np.stack([np.asarray(t, np.float64), np.asarray(b, np.float64), np.asarray(n, np.float64)], axis=1)
    sv = np.linalg.svd(m, compute_uv=False)
    with np.errstate(divide="ignore"):
        kappa = np.where(sv[:, 2] > 0, sv[:, 0] / sv[:, 2], np.inf)
    return np.abs(np.asarray(truth, np.float64)) * (kappa - 1.0)
