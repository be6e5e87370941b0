"""The formats a fit searches for each core, and the cost model that orders them.

A core's formats: every width W its RTL takes, guard bits G = 0..4 (within its limits),
and for each table it reads its address bits (ADDR_BITS, up to what hdl/ts_rom.v maps onto
ECP5 block RAM) and, where the table has one, its sample point. The A_R ROM word is W + 2
bits (uQ5.(W-3)), the rule both named format sets follow, capped where the core caps it.
The other Spec fields stay at their defaults.

The cost model orders formats without synthesising them, cheapest first, by:

1. MULT18X18D blocks, estimated: the core's multiplications per vector (the registry's
   count) times the blocks one product takes at W + G bits (1 up to the block's 18-bit
   port, 2 up to 36: hdl/ts_mulw.v's two-block split, 4 beyond);
2. DP16KD blocks, counted: for each table, its depth and word in the cheapest of the
   block's aspect ratios (16384 x 1 ... 512 x 36), twice for a table read twice;
3. logic, by the datapath's bits: W + G, then W, then the tables' address bits.

The estimate orders the report's synthesised formats of each core as synthesis does
(tests/test_fit.py); the fit's winners are then synthesised for their real figures.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

from tanspace.model.spec import DEFAULT, SAMPLES, Spec, SpecError
from tanspace.registry import Design

#: guard bits searched (the cores take more; none of the report's formats needs more)
GUARDS = range(0, 5)
#: table address bits searched: from 64 entries to the deepest table ECP5 block RAM holds here
ADDR_BITS = range(6, 12)
#: the Spec fields a table's format is searched over: its address bits, and its sample point if it has one
TABLE_KNOBS: dict[str, tuple[str, ...]] = {
    "ar": ("rom_addr_bits", "rom_sample"),
    "rsqrt": ("rsqrt_addr_bits", "rsqrt_sample"),
    "rsqrt_robust": ("robust_rsqrt_addr_bits",),
    "rsqrt_lin": ("rsqrt_addr_bits",),
}
#: a multiplier block's port, bits (hdl/ts_lat.vh, TS_MUL_PORT_W)
MUL_PORT_W = 18
#: DP16KD's aspect ratios, (words, bits a word)
DP16KD_SHAPES = ((16384, 1), (8192, 2), (4096, 4), (2048, 9), (1024, 18), (512, 36))
#: the A_R ROM word's bits beyond W (both named format sets: 18 at W = 16, 14 at W = 12)
ROM_WORD_EXTRA = 2


@dataclass(frozen=True)
class Cost:
    """The cost model's figures of one core at one format (see the module docstring)."""

    mult18: int
    dp16kd: int
    bits: tuple[int, ...]  # W + G, W, the tables' address bits

    @property
    def key(self) -> tuple[int, ...]:
        return (self.mult18, self.dp16kd, *self.bits)


def product_blocks(bits: int) -> int:
    """MULT18X18D blocks of one product of ``bits``-bit operands (hdl/ts_mulw.v's splits)."""
    return 1 if bits <= MUL_PORT_W else 2 if bits <= 2 * MUL_PORT_W else 4


def table_blocks(words: int, word_bits: int) -> int:
    """DP16KD blocks of a ``words`` x ``word_bits`` table in the cheapest aspect ratio."""
    return min(-(-words // depth) * -(-word_bits // width) for depth, width in DP16KD_SHAPES)


def cost(design: Design, spec: Spec) -> Cost:
    reads = 2 if dict(design.params).get("NORMALIZE_N") else 1
    bram = sum(
        reads * table_blocks(1 << design.table_addr_bits(t, spec), design.table_words(t, spec)) for t in design.tables
    )
    addr = tuple(design.table_addr_bits(t, spec) for t in design.tables)
    return Cost(
        design.multipliers * product_blocks(spec.width + spec.guard),
        bram,
        (spec.width + spec.guard, spec.width, *addr),
    )


def knobs(design: Design) -> tuple[str, ...]:
    """The Spec fields a fit varies for ``design``: width, guard, its tables' knobs."""
    return ("width", "guard", *dict.fromkeys(k for t in design.tables for k in TABLE_KNOBS[t]))


def _values(field: str) -> tuple:
    if field.endswith("_sample"):
        return SAMPLES
    return tuple(ADDR_BITS)


def formats(design: Design) -> list[Spec]:
    """Every format the fit searches for ``design``, cheapest first by :func:`cost` (ties
    in the order of their Spec fields)."""
    lo, hi = design.limits.width
    fields = knobs(design)[2:]
    out = []
    for width, guard in product(range(lo, hi + 1), GUARDS):
        word = ROM_WORD_EXTRA + width if "ar" in design.tables else DEFAULT.rom_word_bits
        if design.limits.rom_word_bits_max is not None:
            word = min(word, design.limits.rom_word_bits_max)
        for values in product(*(_values(f) for f in fields)):
            try:
                tables = dict(zip(fields, values, strict=True))
                spec = DEFAULT.with_(width=width, guard=guard, rom_word_bits=word, **tables)
                design.check(spec)
            except SpecError:
                continue
            out.append(spec)
    return sorted(out, key=lambda s: (cost(design, s).key, tuple(str(v) for v in s.as_dict().values())))


def spec_text(spec: Spec) -> str:
    """The format as ``key=value`` changes to the default set (what --spec takes), or ``default``."""
    base = DEFAULT.as_dict()
    changes = [f"{k}={v}" for k, v in spec.as_dict().items() if base[k] != v]
    return ",".join(changes) or "default"
