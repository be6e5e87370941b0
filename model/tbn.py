"""The TBN baseline: A' = normalize([T.A, B.A, N.A]), in float64 and bit-exact
fixed point at the same widths as formula (9).

Fixed point (the contract of hdl/tbn_pipe.v)::

    v_k = sat_WM(rnd(row_k . A, FI-G))           sQ1.FM, 9 multiplications
    s   = vt^2 + vb^2 + vn^2                      uQ.(2 FM), exact, 3 multiplications
    y,j = rsqrt(s) with one Newton step           see rsqrt.py, 3 multiplications
    A'k = sat_W(rnd(v_k * y * 2^j, G + (W+1)))    sQ1.FI, 3 multiplications

18 multiplications in all (the paper counts 15 plus a square root and a
division: the table and Newton step replace those). s = 0 (A = 0) gives 0.
"""

from __future__ import annotations

import numpy as np

from . import rows
from .fixed import FixedResult, Int, narrow
from .rom import rsqrt_rom
from .rsqrt import rsqrt_fixed
from .spec import Spec


def tbn_float(a: np.ndarray, t: np.ndarray, b: np.ndarray, n: np.ndarray) -> np.ndarray:
    """float64 TBN transform then renormalisation to unit length (0 stays 0)."""
    a = np.asarray(a, dtype=np.float64)
    v = np.stack([rows.dot(t, a), rows.dot(b, a), rows.dot(n, a)], axis=1)
    norm = rows.norm(v)[:, None]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(norm > 0, v / norm, 0.0)


def tbn_fixed(
    a_q: Int, t_q: Int, b_q: Int, n_q: Int, spec: Spec, table: Int | None = None, detail: bool = False
) -> FixedResult:
    """Bit-exact fixed TBN: int64 (M, 3) sQ1.FI from four (M, 3) sQ1.FI inputs."""
    if table is None:
        table = rsqrt_rom(spec)
    a_q = np.asarray(a_q, dtype=np.int64)
    fi, g, wm = spec.frac_bits, spec.guard, spec.mid_width
    v = [narrow(rows.dot(np.asarray(r, dtype=np.int64), a_q), fi - g, wm) for r in (t_q, b_q, n_q)]
    s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
    y, j, det = rsqrt_fixed(s, 2 * spec.mid_frac, spec, table, newton=True)
    shift = g + spec.rsqrt_frac - j
    out = np.stack([narrow(vk * y, shift, spec.width) for vk in v], axis=1)
    if detail:
        det.update(v=np.stack(v, axis=1), s=s, y=y)
        return out, det
    return out
