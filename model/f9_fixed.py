"""The bit-exact model of the formula (9) datapaths ``fig2``, ``fig2_ii2`` and
``pipe``: the contract the scoreboard holds the RTL to.

All three RTL variants compute this same function; they differ only in
schedule. Inputs and outputs are int64 arrays of shape (M, 3) in sQ1.FI.
Every step below is one RTL operation (see hdl/f9_fig2.v for the cycle table)::

    A_N  = sat_WM(rnd(Ax*Nx + Ay*Ny + Az*Nz, FI-G))     sQ1.FM   SUM1
    dx   = sat_WM(rnd(Ax*Nz - Az*Nx, FI-G))             sQ1.FM   SUB1
    dy   = sat_WM(rnd(Ay*2^FM - A_N*Ny, FI))            sQ1.FM   SUB2
    A_R  = ROM[min(floor(|Ny| 2^R), 2^R - 1)]           uQ.FR    PROM
    A'x  = sat_W(rnd(dx*A_R, G+FR))                     sQ1.FI
    A'y  = sat_W(rnd(dy*A_R, G+FR))                     sQ1.FI
    A'z  = sat_W(rnd(Ax*Nx + Ay*Ny + Az*Nz, FI))        sQ1.FI

``rnd(x, k)`` drops k fraction bits rounding half up; products and sums are exact
before it.
"""

from __future__ import annotations

import numpy as np

from .fixed import FixedResult, Int, narrow
from .rom import ar_address, ar_rom
from .spec import Spec


def f9_fixed(a_q: Int, n_q: Int, spec: Spec, rom: Int | None = None, detail: bool = False) -> FixedResult:
    """A' as int64 (M, 3) sQ1.FI; with ``detail`` also the intermediates by name."""
    a_q = np.asarray(a_q, dtype=np.int64)
    n_q = np.asarray(n_q, dtype=np.int64)
    if rom is None:
        rom = ar_rom(spec)
    fi, g, w, wm = spec.frac_bits, spec.guard, spec.width, spec.mid_width
    ax, ay, az = a_q[:, 0], a_q[:, 1], a_q[:, 2]
    nx, ny, nz = n_q[:, 0], n_q[:, 1], n_q[:, 2]

    dot = ax * nx + ay * ny + az * nz  # 2FI fraction bits, exact
    an = narrow(dot, fi - g, wm)
    dx = narrow(ax * nz - az * nx, fi - g, wm)
    dy = narrow((ay << (fi + g)) - an * ny, fi, wm)
    addr = ar_address(ny, spec)
    ar = rom[addr]
    shift = g + spec.rom_frac
    out = np.stack([narrow(dx * ar, shift, w), narrow(dy * ar, shift, w), narrow(dot, fi, w)], axis=1)
    if detail:
        return out, {"an": an, "dx": dx, "dy": dy, "addr": addr, "ar": ar, "dot": dot}
    return out
