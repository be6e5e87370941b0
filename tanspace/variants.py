"""The datapath variants: their RTL top module, their bit-exact model, and how
their input vectors are laid out.

A formula (9) variant takes rows ``Ax Ay Az Nx Ny Nz``; ``tbn`` takes
``Ax Ay Az Tx Ty Tz Bx By Bz Nx Ny Nz`` (or the formula (9) rows, its T and B
then being the implied frame of N); the robust variants take the formula (9)
rows with an optional seventh column, the polar-axis bit (0: y, 1: z). All
values are sQ1.FI integers here; on the stream the axis bit sits above the
components (in_data[6W]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model.f9 import implied_frame
from .model.f9_fixed import f9_fixed
from .model.fixed import dequantize, quantize
from .model.robust import robust_fixed
from .model.spec import Spec
from .model.tbn import tbn_fixed


@dataclass(frozen=True)
class Variant:
    name: str
    top: str  # RTL module in hdl/
    family: str  # "f9", "tbn" or "robust": which model and which input layout
    cycles_per_vector: int  # by construction (measured in simulation too)
    multipliers: int
    summary: str
    rtl: bool = True  # an RTL implementation exists in hdl/
    params: tuple[tuple[str, int], ...] = ()  # fixed RTL parameters of this variant (robust options)
    synth_only: bool = False  # built for synthesis figures only (not in the regression)

    @property
    def sources(self) -> list[str]:
        """HDL files (under hdl/) of this variant, its top last."""
        common = ["ts_fifo.v", "ts_shell.v", "ts_delay.v", "ts_add.v", "ts_mul.v", "ts_narrow.v", "ts_rom.v"]
        rsqrt = ["ts_norm.v", "ts_mulw.v", "ts_narrow_var.v", "ts_rsqrt.v"]
        family = {
            "f9": ["f9_ar_addr.v", "ts_rnd_sat.v"],
            "robust": [*rsqrt, "f9_axis_swap.v"],
        }.get(self.family, rsqrt)
        return [*common, *family, f"{self.top}.v"]

    @property
    def uses_ar_rom(self) -> bool:
        return self.family == "f9"

    @property
    def uses_rsqrt(self) -> bool:
        return self.family != "f9"

    @property
    def rsqrt_table(self) -> str:
        """Which rsqrt image (a key of tanspace.model.rom.rom_paths) the variant reads."""
        return "rsqrt_robust" if self.family == "robust" else "rsqrt"

    def rsqrt_bits(self, spec: Spec) -> int | None:
        if not self.uses_rsqrt:
            return None
        return spec.robust_rsqrt_addr_bits if self.family == "robust" else spec.rsqrt_addr_bits

    @property
    def extra_params(self) -> dict[str, int]:
        return dict(self.params)

    @property
    def in_components(self) -> int:
        return 12 if self.family == "tbn" else 6

    @property
    def flag_bits(self) -> int:
        """Bits above the components on in_data: the robust variants' axis select."""
        return 1 if self.family == "robust" else 0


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
        Variant(
            "robust",
            "f9_robust",
            "robust",
            1,
            14,
            "formula (9) with A_R = 1/sqrt(Nx^2+Nz^2), |N| divided out, axis select, 1 vector/cycle",
            params=(("NORMALIZE_N", 1),),
        ),
        Variant(
            "robust_u",
            "f9_robust",
            "robust",
            1,
            11,
            "robust for unit normals (no |N| division), axis select, 1 vector/cycle",
            params=(("NORMALIZE_N", 0),),
        ),
        Variant(
            "robust_noaxis",
            "f9_robust",
            "robust",
            1,
            14,
            "robust without the polar-axis select (synthesis comparison only)",
            params=(("NORMALIZE_N", 1), ("AXIS_SELECT", 0)),
            synth_only=True,
        ),
    )
}


def get_variant(name: str) -> Variant:
    try:
        return VARIANTS[name]
    except KeyError:
        raise ValueError(f"variant {name!r}: expected one of {', '.join(VARIANTS)}") from None


def split_inputs(rows_q: np.ndarray, variant: Variant, spec: Spec, axis: np.ndarray | None = None) -> list[np.ndarray]:
    """The operand blocks of quantised rows: [A, N], [A, T, B, N] or, for the
    robust variants, [A, N, axis (M, 1)]."""
    blocks = [rows_q[:, i : i + 3] for i in range(0, 6 if variant.family == "robust" else rows_q.shape[1], 3)]
    if variant.family == "f9":
        return blocks
    if variant.family == "robust":
        if axis is None:
            axis = np.zeros(len(rows_q), dtype=np.int64)
        return [*blocks, np.asarray(axis, dtype=np.int64).reshape(-1, 1)]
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
    if variant.family == "robust":
        axis = blocks[2][:, 0].astype(bool) if len(blocks) > 2 else None
        if not variant.extra_params.get("AXIS_SELECT", 1):
            axis = None  # the axis bit is wired off
        normalize = bool(variant.extra_params["NORMALIZE_N"])
        return robust_fixed(blocks[0], blocks[1], spec, axis_z=axis, normalize_n=normalize)
    return tbn_fixed(*blocks, spec)
