"""The one fixed-point specification of every tanspace datapath.

Every width in the RTL, every ROM image and every bit-exact model derives from a
:class:`Spec`. Nothing here is duplicated by hand elsewhere: the Verilog parameter
defaults come from :func:`verilog_defines` (written by ``make`` into a generated
include), the ROM images from :mod:`tanspace.model.rom`, the models read the same
object.

Notation: ``sQi.f`` is a signed two's-complement word with ``i`` integer bits
(not counting the sign) and ``f`` fraction bits, width ``1 + i + f``; ``uQi.f`` is
unsigned with width ``i + f``. One LSB of an ``f``-fraction word is ``2**-f``.

Formats at the defaults (``W = 16``, ``G = 2``)::

    inputs A, N (and T, B)   sQ1.14  16 bit  range [-2, 2 - 2**-14]
    intermediates A_N, dx, dy sQ1.16 18 bit  (W + G bits, G guard fraction bits)
    A_R ROM word             uQ5.13  18 bit  1024 entries indexed by |Ny|
    outputs A'               sQ1.14  16 bit  same format as the inputs

Rounding rule: *round half up* at every narrowing, ``y = floor(x / 2**k + 1/2)``,
i.e. add half an LSB of the target and shift right arithmetically (ties go
towards +inf). Error of one narrowing: in (-1/2, +1/2] target LSB.

Saturation rule: every narrowing clamps to the target's signed range
(``[-2**(w-1), 2**(w-1) - 1]``); ROM entries clamp to the unsigned word's maximum.
Products and sums are kept at full width before a narrowing, so no
intermediate wraps.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Literal

Sample = Literal["left", "mid", "minimax"]
SAMPLES: tuple[str, ...] = ("left", "mid", "minimax")


class SpecError(ValueError):
    """An illegal combination of format parameters."""


@dataclass(frozen=True)
class Spec:
    """Fixed-point formats of the datapaths; see the module docstring for notation.

    Attributes:
        width: W, bits of every input and output component, signed, sQ1.(W-2).
        guard: G, extra fraction bits kept in the intermediates A_N, dx, dy and in
            the TBN dot products.
        rom_addr_bits: R, the A_R ROM has 2**R entries over |Ny| in [0, 1).
        rom_word_bits: unsigned width of one A_R ROM word.
        rom_int_bits: integer bits of the A_R ROM word (entries saturate below
            2**rom_int_bits).
        rom_sample: where inside each |Ny| interval the ROM is sampled: ``left``
            (the paper's left edge), ``mid`` (midpoint) or ``minimax`` (the value
            minimising the interval's worst relative error).
        rsqrt_addr_bits: the normalised reciprocal-square-root table (TBN
            renormalisation, robust A_R) has 2**rsqrt_addr_bits entries: one bit of
            exponent parity, the rest mantissa.
        rsqrt_sample: sample point of the rsqrt table, as ``rom_sample``.
        robust_rsqrt_addr_bits: the robust formula (9)'s own rsqrt table (it has no
            Newton step, so it needs more entries than the TBN's).
    """

    width: int = 16
    guard: int = 2
    rom_addr_bits: int = 10
    rom_word_bits: int = 18
    rom_int_bits: int = 5
    rom_sample: str = "mid"
    rsqrt_addr_bits: int = 10
    rsqrt_sample: str = "minimax"
    robust_rsqrt_addr_bits: int = 11

    def __post_init__(self) -> None:
        if not 8 <= self.width <= 24:
            raise SpecError(f"width W={self.width}: expected 8..24 bits")
        if not 0 <= self.guard <= 6:
            raise SpecError(f"guard G={self.guard}: expected 0..6 bits")
        if not 4 <= self.rom_addr_bits <= 14:
            raise SpecError(f"rom_addr_bits={self.rom_addr_bits}: expected 4..14")
        if not 1 <= self.rom_int_bits < self.rom_word_bits <= 27:
            raise SpecError(
                f"rom_int_bits={self.rom_int_bits}, rom_word_bits={self.rom_word_bits}: "
                "expected 1 <= int bits < word bits <= 27"
            )
        for name in ("rsqrt_addr_bits", "robust_rsqrt_addr_bits"):
            if not 4 <= getattr(self, name) <= 14:
                raise SpecError(f"{name}={getattr(self, name)}: expected 4..14")
        for name in ("rom_sample", "rsqrt_sample"):
            if getattr(self, name) not in SAMPLES:
                raise SpecError(f"{name}={getattr(self, name)!r}: expected one of {SAMPLES}")

    # ---- inputs and outputs -------------------------------------------------
    @property
    def frac_bits(self) -> int:
        """FI: fraction bits of inputs and outputs (one sign, one integer bit)."""
        return self.width - 2

    @property
    def lsb(self) -> float:
        """One input/output LSB, 2**-FI."""
        return 2.0**-self.frac_bits

    @property
    def qmin(self) -> int:
        return -(1 << (self.width - 1))

    @property
    def qmax(self) -> int:
        return (1 << (self.width - 1)) - 1

    # ---- intermediates ----------------------------------------------------
    @property
    def mid_width(self) -> int:
        """WM = W + G: width of A_N, dx, dy (sQ1.(FI+G))."""
        return self.width + self.guard

    @property
    def mid_frac(self) -> int:
        """FM = FI + G: fraction bits of the intermediates."""
        return self.frac_bits + self.guard

    # ---- A_R ROM ----------------------------------------------------------
    @property
    def rom_depth(self) -> int:
        return 1 << self.rom_addr_bits

    @property
    def rom_frac(self) -> int:
        """Fraction bits of an A_R ROM word (uQ(rom_int_bits).rom_frac)."""
        return self.rom_word_bits - self.rom_int_bits

    # ---- normalised rsqrt table (TBN, robust) -------------------------------
    @property
    def rsqrt_depth(self) -> int:
        return 1 << self.rsqrt_addr_bits

    @property
    def rsqrt_word_bits(self) -> int:
        """Width of an rsqrt table word, uQ1.(W+1): values in (1/2, 1]."""
        return self.width + 2

    @property
    def rsqrt_frac(self) -> int:
        return self.rsqrt_word_bits - 1

    # ---- the linearly interpolated rsqrt table (the fine robust core) -------------------
    #: extra fraction bits of the interpolation slopes, below the table word's
    RSQRT_LIN_SLOPE_EXTRA = 4

    @property
    def rsqrt_lin_slope_bits(self) -> int:
        """Unsigned width of a slope, f(m_k) - f(m_k+1) in FR + 4 fraction bits: below
        2**-S (f = 1/sqrt is convex with f'(1) = -1/2, an interval 2**-(S-1) wide), so
        below 2**(FR + 4 - S) (one bit more: the rounded ends may reach it)."""
        return self.rsqrt_frac + self.RSQRT_LIN_SLOPE_EXTRA - self.rsqrt_addr_bits + 1

    @property
    def rsqrt_lin_delta_bits(self) -> int:
        """D: the mantissa bits after the table index that the slope multiplies
        (dropping the rest costs at most 2**-4 of the word's LSB)."""
        return self.rsqrt_frac - self.rsqrt_addr_bits + 4

    @property
    def rsqrt_lin_word_bits(self) -> int:
        """A linear-table word: {slope, f(m_k)}."""
        return self.rsqrt_lin_slope_bits + self.rsqrt_word_bits

    @property
    def newton_frac(self) -> int:
        """FN: fraction bits of the Newton-step operands (m, y0^2, m*y0^2): W + 2."""
        return self.width + 2

    # ---- names --------------------------------------------------------------
    @property
    def tag(self) -> str:
        """Short unique name of this format set, used for build folders and files."""
        base = Spec()
        parts = [f"w{self.width}"]
        if self.guard != base.guard:
            parts.append(f"g{self.guard}")
        parts.append(f"r{self.rom_addr_bits}{self.rom_sample}")
        if (self.rom_word_bits, self.rom_int_bits) != (base.rom_word_bits, base.rom_int_bits):
            parts.append(f"q{self.rom_int_bits}.{self.rom_frac}")
        if (self.rsqrt_addr_bits, self.rsqrt_sample) != (base.rsqrt_addr_bits, base.rsqrt_sample):
            parts.append(f"s{self.rsqrt_addr_bits}{self.rsqrt_sample}")
        if self.robust_rsqrt_addr_bits != base.robust_rsqrt_addr_bits:
            parts.append(f"rs{self.robust_rsqrt_addr_bits}")
        return "_".join(parts)

    def with_(self, **changes: object) -> Spec:
        return replace(self, **changes)

    def as_dict(self) -> dict[str, object]:
        return asdict(self)

    def describe(self) -> str:
        """One paragraph naming every format, for notes and reports."""
        fi, fm = self.frac_bits, self.mid_frac
        return (
            f"W={self.width}: inputs/outputs sQ1.{fi} ({self.width} bit); "
            f"intermediates sQ1.{fm} ({self.mid_width} bit, G={self.guard}); "
            f"A_R ROM {self.rom_depth} x uQ{self.rom_int_bits}.{self.rom_frac} "
            f"({self.rom_word_bits} bit, {self.rom_sample}); "
            f"rsqrt table {self.rsqrt_depth} x uQ1.{self.rsqrt_frac} ({self.rsqrt_sample}; robust: "
            f"{1 << self.robust_rsqrt_addr_bits}); "
            "round half up, saturate at every narrowing"
        )


DEFAULT = Spec()
#: The narrow format set of the regression.
NARROW = Spec(width=12, guard=2, rom_addr_bits=10, rom_word_bits=14, rom_int_bits=5)

#: the name of the default format set (what every tool takes when no SPEC is given)
DEFAULT_NAME = "default"

NAMED: dict[str, Spec] = {DEFAULT_NAME: DEFAULT, "narrow": NARROW}

#: what a command's --spec (make's SPEC=) takes, as its --help says it
SPEC_HELP = (
    "format set: "
    + ", ".join(f"{name} (the default)" if name == DEFAULT_NAME else name for name in NAMED)
    + f", or key=value,... changes to {DEFAULT_NAME}, e.g. width=12,rom_addr_bits=8"
)

#: the widest format the report synthesises: there every core's products outgrow one
#: multiplier block (hdl/ts_mulw.v's splits, `TS_MUL_LAT_FOR in hdl/ts_lat.vh), so the
#: lint and a regression build that branch of every core here
WIDE = Spec(width=18)


def parse_spec(text: str) -> Spec:
    """A spec from a name (``default``, ``narrow``) or ``key=value,...`` overrides.

    Example: ``width=12,rom_addr_bits=8,rom_sample=minimax``.
    """
    text = text.strip()
    if text in NAMED:
        return NAMED[text]
    fields = Spec.__dataclass_fields__
    changes: dict[str, object] = {}
    for item in filter(None, (p.strip() for p in text.split(","))):
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or key not in fields:
            raise SpecError(
                f"format item {item!r}: expected a name in {sorted(NAMED)} or key=value with key in {sorted(fields)}"
            )
        changes[key] = value.strip() if fields[key].type == "str" else int(value)
    return replace(DEFAULT, **changes)


def verilog_params(
    spec: Spec, rom_file: str | None, rsqrt_file: str | None, rsqrt_bits: int | None = None
) -> dict[str, object]:
    """Parameter overrides for the RTL top levels (names as in ``hdl/*.v``): the
    A_R ROM's when ``rom_file`` is given, the rsqrt table's (``rsqrt_bits``
    address bits, default the TBN's) when ``rsqrt_file`` is."""
    params: dict[str, object] = {"W": spec.width, "G": spec.guard}
    if rom_file is not None:
        params.update(
            ROM_ADDR_BITS=spec.rom_addr_bits,
            ROM_WORD_BITS=spec.rom_word_bits,
            ROM_INT_BITS=spec.rom_int_bits,
            ROM_FILE=rom_file,
        )
    if rsqrt_file is not None:
        params.update(RSQRT_ADDR_BITS=rsqrt_bits or spec.rsqrt_addr_bits, RSQRT_FILE=rsqrt_file)
    return params


def verilog_defines(spec: Spec, rom_file: str, rsqrt_file: str, robust_file: str = "", extra: str = "") -> str:
    """The generated ``tanspace_spec.vh``: the default parameter values of ``hdl/``, and
    ``extra`` defines (the cores' format limits, from tanspace.registry)."""
    lines = [
        "// Generated by `python -m tanspace.model.rom` from model/spec.py: do not edit.",
        "`ifndef TANSPACE_SPEC_VH",
        "`define TANSPACE_SPEC_VH",
        f"`define TS_W {spec.width}",
        f"`define TS_G {spec.guard}",
        f"`define TS_ROM_ADDR_BITS {spec.rom_addr_bits}",
        f"`define TS_ROM_WORD_BITS {spec.rom_word_bits}",
        f"`define TS_ROM_INT_BITS {spec.rom_int_bits}",
        f'`define TS_ROM_FILE "{rom_file}"',
        f"`define TS_RSQRT_ADDR_BITS {spec.rsqrt_addr_bits}",
        f'`define TS_RSQRT_FILE "{rsqrt_file}"',
        f"`define TS_ROBUST_RSQRT_ADDR_BITS {spec.robust_rsqrt_addr_bits}",
        f'`define TS_ROBUST_RSQRT_FILE "{robust_file}"',
        *extra.splitlines(),
        "`endif",
        "",
    ]
    return "\n".join(lines)
