"""The datapath variants: their RTL top module, their bit-exact model, and how
their input vectors are laid out.

A formula (9) variant takes rows ``Ax Ay Az Nx Ny Nz``; ``tbn`` takes
``Ax Ay Az Tx Ty Tz Bx By Bz Nx Ny Nz`` (or the formula (9) rows, its T and B
then being the implied frame of N). All values are sQ1.FI integers here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model.f9 import implied_frame
from .model.f9_fixed import f9_fixed
from .model.fixed import dequantize, quantize
from .model.spec import Spec
from .model.tbn import tbn_fixed


@dataclass(frozen=True)
class Variant:
    name: str
    top: str  # RTL module in hdl/
    family: str  # "f9" or "tbn": which model and which input layout
    cycles_per_vector: int  # by construction (measured in simulation too)
    multipliers: int
    summary: str
    rtl: bool = True  # an RTL implementation exists in hdl/

    @property
    def sources(self) -> list[str]:
        """HDL files (under hdl/) of this variant, its top last."""
        common = ["ts_skid.v", "ts_rnd_sat.v", "ts_rom.v"]
        family = ["f9_ar_addr.v"] if self.family == "f9" else ["ts_rsqrt.v"]
        return [*common, *family, f"{self.top}.v"]

    @property
    def uses_ar_rom(self) -> bool:
        return self.family == "f9"

    @property
    def uses_rsqrt(self) -> bool:
        return self.family != "f9"

    @property
    def in_components(self) -> int:
        return 12 if self.family == "tbn" else 6


VARIANTS: dict[str, Variant] = {
    v.name: v
    for v in (
        Variant("fig2", "f9_fig2", "f9", 4, 5, "Fig. 2 as drawn: 5 multipliers, MUL5 time-shared, 4 cycles/vector"),
        Variant(
            "fig2_ii2",
            "f9_fig2_ii2",
            "f9",
            2,
            5,
            "Fig. 2's 5 multipliers on a modulo schedule, 2 cycles/vector",
        ),
        Variant("pipe", "f9_pipe", "f9", 1, 8, "formula (9) fully pipelined: 8 multipliers, 1 vector/cycle"),
        Variant("tbn", "tbn_pipe", "tbn", 1, 18, "TBN + renormalisation (rsqrt table + Newton), 1 vector/cycle"),
    )
}


def get_variant(name: str) -> Variant:
    try:
        return VARIANTS[name]
    except KeyError:
        raise ValueError(f"variant {name!r}: expected one of {', '.join(VARIANTS)}") from None


def split_inputs(rows_q: np.ndarray, variant: Variant, spec: Spec) -> list[np.ndarray]:
    """The (M, 3) operand blocks of quantised rows: [A, N] or [A, T, B, N]."""
    blocks = [rows_q[:, i : i + 3] for i in range(0, rows_q.shape[1], 3)]
    if variant.family == "f9":
        return blocks
    if len(blocks) == 4:
        return blocks
    a_q, n_q = blocks
    n = dequantize(n_q, spec.frac_bits)
    t, b = implied_frame(n)
    if not (np.isfinite(t).all() and np.isfinite(b).all()):
        row = int(np.argwhere(~np.isfinite(t).all(1) | ~np.isfinite(b).all(1))[0, 0])
        raise ValueError(
            f"row {row}: N has Nx = Nz = 0, so the implied frame is undefined; give T and B "
            "explicitly (12 columns) for the tbn variant"
        )
    return [a_q, quantize(t, spec, "implied T"), quantize(b, spec, "implied B"), n_q]


def model_outputs(blocks: list[np.ndarray], variant: Variant, spec: Spec) -> np.ndarray:
    """The bit-exact model of ``variant``: int64 (M, 3) sQ1.FI."""
    if variant.family == "f9":
        return f9_fixed(blocks[0], blocks[1], spec)
    return tbn_fixed(*blocks, spec)
