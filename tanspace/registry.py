"""The design registry: one entry per core, owning every fact about it that a tool
needs. Simulation builds, the batch path, the cocotb benches, synthesis, the gate
level, the renders, the report, lint and the CLI all read these entries; adding a
core is one entry here, its HDL in hdl/, its model in model/ and its tests
(docs/adding_a_core.md).

A core takes vectors made of *blocks*: ``A``, ``T``, ``B``, ``N`` (three sQ1.FI
components each, int64 (M, 3)) and ``axis`` (the robust cores' polar-axis bit, int64
(M,) of 0 or 1). A design's ``blocks`` list its blocks in stream order: the
components of the blocks of three in order, component 0 in the lowest bits of the
input word, then the one-bit blocks above them (tanspace.sim.words packs them).
Vectors travel as a :data:`Vectors` dict keyed by block name.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import KW_ONLY, dataclass
from pathlib import Path

import numpy as np

from tanspace.keyed import by_name
from tanspace.model.f9 import implied_frame
from tanspace.model.f9_fixed import f9_fixed
from tanspace.model.fixed import dequantize, quantize
from tanspace.model.robust import robust_fixed
from tanspace.model.spec import Spec, SpecError
from tanspace.model.tbn import tbn_fixed

Vectors = dict[str, np.ndarray]

#: components per block: three W-bit components, or one bit (a flag above the components)
BLOCK_COMPONENTS = {"A": 3, "T": 3, "B": 3, "N": 3, "axis": 0}


@dataclass(frozen=True)
class Limits:
    """The formats a core accepts (its RTL's elaboration checks are generated from
    these: tanspace.model.spec.verilog_defines)."""

    width: tuple[int, int] = (8, 24)  # W, inclusive
    guard: tuple[int, int | None] = (0, None)  # G, inclusive; None: up to W - 2
    rom_word_bits_max: int | None = None  # the A_R ROM word, when the core cannot take wider

    def problems(self, spec: Spec) -> list[str]:
        out = []
        lo, hi = self.width
        if not lo <= spec.width <= hi:
            out.append(f"width={spec.width}: expected {lo}..{hi}")
        g_lo, g_hi = self.guard
        g_hi = spec.width - 2 if g_hi is None else g_hi
        if not g_lo <= spec.guard <= g_hi:
            out.append(f"guard={spec.guard}: expected {g_lo}..{g_hi}")
        if self.rom_word_bits_max is not None and spec.rom_word_bits > self.rom_word_bits_max:
            out.append(f"rom_word_bits={spec.rom_word_bits}: expected at most {self.rom_word_bits_max}")
        return out


@dataclass(frozen=True)
class Sideband:
    """The AXI4-Stream sideband hdl/ts_axis.v carries with each vector: tuser, tid and
    tdest bits (0: the signal is absent) and whether tlast is carried. It travels as
    one word, {tdest, tid, tuser, tlast}, through the core's shell (SIDE_W bits)."""

    user: int = 0
    last: bool = False
    id: int = 0
    dest: int = 0

    @property
    def width(self) -> int:
        """The shell's SIDE_W: bits carried beside each vector."""
        return self.user + int(self.last) + self.id + self.dest

    def params(self) -> dict[str, int]:
        """ts_axis's sideband parameters."""
        return {"USER_W": self.user, "LAST_EN": int(self.last), "ID_W": self.id, "DEST_W": self.dest}

    @property
    def text(self) -> str:
        """``user=2,last=1,id=3,dest=2``, or ``none`` (what :meth:`parse` reads)."""
        if not self.width:
            return "none"
        return f"user={self.user},last={int(self.last)},id={self.id},dest={self.dest}"

    @classmethod
    def parse(cls, text: str) -> Sideband:
        """``user=2,last=1,id=3,dest=2`` (any subset) or ``none``; ValueError naming the
        part that is not."""
        if text.strip() in ("", "none"):
            return cls()
        fields: dict[str, int] = {}
        for part in text.split(","):
            key, _, value = part.partition("=")
            if key.strip() not in ("user", "last", "id", "dest") or not value.strip().isdigit():
                raise ValueError(f"sideband {text!r}: {part!r}: expected user=BITS, last=0|1, id=BITS, dest=BITS")
            fields[key.strip()] = int(value)
        if fields.get("last", 0) > 1:
            raise ValueError(f"sideband {text!r}: last={fields['last']}: expected 0 or 1")
        return cls(fields.get("user", 0), bool(fields.get("last", 0)), fields.get("id", 0), fields.get("dest", 0))


#: ts_axis's tdata lanes: a component in 8 * ceil(W / 8) bits
LANE_BITS = 8


@dataclass(frozen=True)
class Design:
    """One core: its RTL, its stream layout, its model and its tests."""

    name: str
    top: str  # the RTL module in hdl/
    summary: str
    sources: tuple[str, ...]  # files under hdl/, the top's last
    _: KW_ONLY  # the rest by keyword: several are numbers a swap would pass unseen
    blocks: tuple[str, ...]  # the input vector's blocks, in stream order
    tables: tuple[str, ...]  # the ROM images it reads (keys of tanspace.model.rom.rom_paths)
    model: Callable[[Vectors, Spec], np.ndarray]  # the bit-exact model: int64 (M, 3) sQ1.FI
    cycles_per_vector: int  # by construction (measured in simulation too)
    # clock edges from the edge that accepts a vector to the edge that reads its result,
    # the sink ready, at the default formats: proven as a bound by `make formal`, measured
    # by the report (a format whose products outgrow one multiplier block schedules every
    # product at the split's latency, hdl/ts_lat.vh, and takes longer)
    latency: int
    multipliers: int  # multiplications per vector, counted in the RTL
    # where those multiplications are, in words (the report's cost table)
    multiplier_terms: str
    testbench: str  # the cocotb test module (tb.<name>)
    limits: Limits = Limits()
    params: tuple[tuple[str, int], ...] = ()  # fixed RTL parameters of this design
    synth_only: bool = False  # built for synthesis figures only (no testbench of its own)
    # the accuracy family: cores of one family compute one function (the report sweeps
    # its accuracy once, on the models)
    family: str = ""
    # the Spec fields the report's accuracy sweep varies for this family, besides the width
    sweep: tuple[str, ...] = ()

    def table_label(self, spec: Spec) -> str:
        """The tables this core reads at ``spec``, in words (the report's sweep table)."""
        names = {
            "ar": f"A_R {spec.rom_depth}",
            "rsqrt": f"rsqrt {spec.rsqrt_depth} + Newton",
            "rsqrt_robust": f"rsqrt {1 << spec.robust_rsqrt_addr_bits}",
            "rsqrt_lin": f"rsqrt {spec.rsqrt_depth}, linear",
        }
        text = " + ".join(names[t] for t in self.tables)
        # |N| divided out exactly: the 1/c table is read a second time, for 1/|N|
        return f"{text} x 2" if dict(self.params).get("NORMALIZE_N") else text

    # ---- the stream ------------------------------------------------------------------------------
    @property
    def components(self) -> int:
        """W-bit components per input vector."""
        return sum(BLOCK_COMPONENTS[b] for b in self.blocks)

    @property
    def flag_bits(self) -> int:
        """One-bit blocks above the components."""
        return sum(1 for b in self.blocks if BLOCK_COMPONENTS[b] == 0)

    def in_width(self, spec: Spec) -> int:
        return self.components * spec.width + self.flag_bits

    def out_width(self, spec: Spec) -> int:
        return 3 * spec.width

    @property
    def capacity(self) -> int:
        """Vectors the core may hold (accepted, not yet read) at the default formats: the
        shell's credit (hdl/ts_shell.v's CAP), from its depth, latency - 1 - II there."""
        depth = self.latency - 1 - self.cycles_per_vector
        in_flight = (depth + 2 + self.cycles_per_vector - 1) // self.cycles_per_vector + 3
        return (1 << (in_flight - 1).bit_length()) + 1

    # ---- the AXI4-Stream face (hdl/ts_axis.v) ------------------------------------------------------------
    def axis_lane(self, spec: Spec) -> int:
        """Bits of one component's byte-aligned tdata lane."""
        return LANE_BITS * -(-spec.width // LANE_BITS)

    def axis_in_width(self, spec: Spec) -> int:
        """s_axis_tdata's bits: a lane per component, the one-bit blocks in byte lanes above."""
        return self.components * self.axis_lane(spec) + LANE_BITS * -(-self.flag_bits // LANE_BITS)

    def axis_out_width(self, spec: Spec) -> int:
        """m_axis_tdata's bits: A'x, A'y, A'z a lane each, sign-extended."""
        return 3 * self.axis_lane(spec)

    def axis_params(self, spec: Spec, images: dict[str, Path], sideband: Sideband) -> dict[str, object]:
        """ts_axis's parameters for this core at ``spec`` with ``sideband``."""
        return {"CORE": self.top, **self.hdl_params(spec, images), **sideband.params()}

    # ---- formats ------------------------------------------------------------------------------------
    def check(self, spec: Spec) -> None:
        """Raise SpecError when this core's RTL would refuse ``spec`` at elaboration."""
        bad = self.limits.problems(spec)
        if bad:
            raise SpecError(f"{self.name} does not take {'; '.join(bad)}")

    def hdl_params(self, spec: Spec, images: dict[str, Path]) -> dict[str, object]:
        """The top's parameters at ``spec`` (strings as Python strings), ``images`` the
        ROM image paths (tanspace.model.rom.write_roms)."""
        params: dict[str, object] = {"W": spec.width, "G": spec.guard}
        for table in self.tables:
            if table == "ar":
                params.update(
                    ROM_ADDR_BITS=spec.rom_addr_bits,
                    ROM_WORD_BITS=spec.rom_word_bits,
                    ROM_INT_BITS=spec.rom_int_bits,
                    ROM_FILE=str(images["ar"]),
                )
            else:
                params.update(RSQRT_ADDR_BITS=self.table_addr_bits(table, spec), RSQRT_FILE=str(images[table]))
        params.update(dict(self.params))
        return params

    def table_addr_bits(self, table: str, spec: Spec) -> int:
        """Address bits of ``table`` at ``spec``: it holds 2**bits words."""
        if table == "ar":
            return spec.rom_addr_bits
        return spec.robust_rsqrt_addr_bits if table == "rsqrt_robust" else spec.rsqrt_addr_bits

    def table_words(self, table: str, spec: Spec) -> int:
        """Bits of one word of ``table``."""
        if table == "ar":
            return spec.rom_word_bits
        return spec.rsqrt_lin_word_bits if table == "rsqrt_lin" else spec.rsqrt_word_bits

    def table_param(self, table: str) -> str:
        """The top's parameter that takes ``table``'s image as one vector (ECP5 synthesis)."""
        return "ROM_INIT" if table == "ar" else "RSQRT_INIT"

    # ---- vectors -----------------------------------------------------------------------------------
    def outputs(self, vectors: Vectors, spec: Spec) -> np.ndarray:
        """The bit-exact model's A' for ``vectors``: int64 (M, 3) sQ1.FI."""
        return self.model(vectors, spec)

    def blocks_of(
        self,
        spec: Spec,
        A: np.ndarray,
        N: np.ndarray,
        T: np.ndarray | None = None,
        B: np.ndarray | None = None,
        axis: np.ndarray | None = None,
    ) -> Vectors:
        """This core's input blocks from float arrays (M, 3) of A, N (and T, B), or from
        int64 codes (sQ1.FI) as they are: floats are quantised here (RangeError naming
        the block and the row). T and B go to a core that takes them; without them it
        gets the frame formula (9) implies (which needs Nx, Nz not both 0). ``axis``
        (M,) of 0/1 goes to a core with the axis block (default 0, the y axis)."""
        given = {"A": A, "N": N, "T": T, "B": B}
        codes = {k: _codes(v, spec, k) for k, v in given.items() if v is not None}
        m = len(codes["A"])
        out: Vectors = {}
        if "T" in self.blocks and ("T" not in codes or "B" not in codes):
            t, b = implied_frame(dequantize(codes["N"], spec.frac_bits))
            if not (np.isfinite(t).all() and np.isfinite(b).all()):
                row = int(np.argwhere(~np.isfinite(t).all(1) | ~np.isfinite(b).all(1))[0, 0])
                raise ValueError(
                    f"row {row}: N has Nx = Nz = 0, so the implied frame is undefined; give T and B "
                    f"explicitly (12 columns) for {self.name}"
                )
            codes["T"], codes["B"] = quantize(t, spec, "implied T"), quantize(b, spec, "implied B")
        for name in self.blocks:
            if name == "axis":
                bits = np.zeros(m, dtype=np.int64) if axis is None else np.asarray(axis).reshape(m)
                bad = ~np.isin(bits, (0, 1))
                if bad.any():
                    row = int(np.flatnonzero(bad)[0])
                    raise ValueError(f"row {row}: axis bit {bits[row]!r}: expected 0 or 1")
                out["axis"] = bits.astype(np.int64)
            else:
                out[name] = codes[name]
        return out

    def vectors_from_rows(self, rows: np.ndarray, spec: Spec, what: str = "rows") -> Vectors:
        """Blocks from rows (floats, or int64 sQ1.FI codes): ``Ax Ay Az Nx Ny Nz``, or for
        a core that takes T and B ``A T B N`` in 12 columns (6 columns: the implied
        frame), then the axis bit for a core with the axis block (optional: 0); the
        layouts :meth:`row_widths` lists. Errors name ``what``, the row and the column."""
        rows = np.asarray(rows)
        if rows.ndim != 2 or rows.shape[1] not in self.row_widths():
            want = " or ".join(str(w) for w in self.row_widths())
            raise ValueError(f"{what}: shape {rows.shape}: expected {want} columns for {self.name}")
        has_axis = "axis" in self.blocks and rows.shape[1] % 6 == 1
        n_comp = rows.shape[1] - has_axis
        comps = _codes(rows[:, :n_comp], spec, what)  # one quantisation: the messages give the file's columns
        axis = None
        if has_axis:
            axis = rows[:, n_comp]
            bad = ~np.isin(axis, (0, 1))
            if bad.any():
                row = int(np.flatnonzero(bad)[0])
                raise ValueError(
                    f"{what} row {row}, column {n_comp}: {axis[row].item()!r} is not an axis bit; expected 0 or 1"
                )
        if n_comp == 12:
            names = ("A", "T", "B", "N")
        else:
            names = ("A", "N")
        cols = {name: comps[:, 3 * k : 3 * k + 3] for k, name in enumerate(names)}
        return self.blocks_of(spec, axis=axis, **cols)

    def row_widths(self) -> tuple[int, ...]:
        """Columns a row of this core's vectors may have (tanspace vectors, the bench):
        A and N; with T and B; with the axis bit last."""
        widths = (6, 12) if "T" in self.blocks else (6,)
        return tuple(w + k for w in widths for k in ((0, 1) if "axis" in self.blocks else (0,)))


def _codes(values: np.ndarray, spec: Spec, name: str) -> np.ndarray:
    """int64 sQ1.FI codes of a block: floats quantised (RangeError naming the block and
    row), integer arrays taken as codes."""
    arr = np.asarray(values)
    if arr.dtype.kind in "iu":
        return arr.astype(np.int64, copy=False)
    return quantize(arr, spec, name)


# ---- the models, per design ---------------------------------------------------------------------------


def _f9(v: Vectors, spec: Spec) -> np.ndarray:
    return f9_fixed(v["A"], v["N"], spec)


def _tbn(v: Vectors, spec: Spec) -> np.ndarray:
    return tbn_fixed(v["A"], v["T"], v["B"], v["N"], spec)


def _robust(normalize_n: bool, axis_select: bool = True, fine: bool = False) -> Callable[[Vectors, Spec], np.ndarray]:
    def model(v: Vectors, spec: Spec) -> np.ndarray:
        axis = v["axis"].astype(bool) if axis_select else None  # without the select the bit is wired off
        return robust_fixed(v["A"], v["N"], spec, axis_z=axis, normalize_n=normalize_n, fine=fine)

    return model


# ---- the sources ----------------------------------------------------------------------------------------

_SHELL = ("ts_formats.v", "ts_fifo.v", "ts_shell.v", "ts_delay.v", "ts_add.v", "ts_mul.v", "ts_narrow.v", "ts_rom.v")
_RSQRT = ("ts_norm.v", "ts_narrow_var.v", "ts_rsqrt.v")


def _sources(top: str, *extra: str) -> tuple[str, ...]:
    return (*_SHELL, *extra, f"{top}.v")


#: the blocks the pipelined formula (9) cores share besides the shell's
_F9_PIPELINED = ("ts_mulw.v", "f9_ar_addr.v", "f9_ar_prom.v", "f9_sums.v", "f9_dy.v")


def _f9_core(name: str, summary: str, blocks: tuple[str, ...], **design) -> Design:
    """A formula (9) core with the uniform A_R PROM: top f9_<name>, the A and N blocks,
    model/f9_fixed.py as its model, tb/test_f9.py as its testbench."""
    top = f"f9_{name}"
    return Design(
        name,
        top,
        summary,
        _sources(top, *blocks),
        blocks=("A", "N"),
        tables=("ar",),
        model=_f9,
        testbench="tb.test_f9",
        family="f9",
        sweep=("rom_addr_bits", "rom_sample"),
        **design,
    )


def _robust_core(
    name: str,
    summary: str,
    *,
    normalize_n: bool,
    multipliers: int,
    multiplier_terms: str,
    latency: int,
    axis_select: bool = True,
    fine: bool = False,
) -> Design:
    """One f9_robust configuration (1 vector per cycle); without the axis select it is
    built for the synthesis comparison only; ``fine``: TBN's accuracy for unit normals
    (the linear rsqrt table, |N| divided out to first order)."""
    return Design(
        name,
        "f9_robust",
        f"{summary}, 1 vector/cycle",
        _sources("f9_robust", "ts_mulw.v", *_RSQRT, "f9_axis_swap.v"),
        blocks=("A", "N", "axis"),
        tables=("rsqrt_lin",) if fine else ("rsqrt_robust",),
        model=_robust(normalize_n, axis_select, fine),
        cycles_per_vector=1,
        latency=latency,
        multipliers=multipliers,
        multiplier_terms=multiplier_terms,
        testbench="tb.test_robust",
        limits=Limits(width=(8, 20), guard=(1, None)),
        params=(("NORMALIZE_N", int(normalize_n)),)
        + (() if axis_select else (("AXIS_SELECT", 0),))
        + ((("FINE", 1),) if fine else ()),
        synth_only=not axis_select,
        family=name,
        sweep=("rsqrt_addr_bits",) if fine else ("robust_rsqrt_addr_bits",),
    )


DESIGNS: dict[str, Design] = by_name(
    _f9_core(
        "fig2",
        "Fig. 2 as drawn: 5 multipliers, MUL5 time-shared, 4 cycles/vector",
        ("f9_ar_addr.v", "ts_rnd_sat.v"),
        cycles_per_vector=4,
        latency=9,
        multipliers=5,
        multiplier_terms="formula (9)'s 8 on 5 multipliers, MUL5 taking four of them",
    ),
    _f9_core(
        "fig2_ii2",
        "Fig. 2's 5 multipliers on a pipelined modulo schedule, 2 cycles/vector",
        _F9_PIPELINED,
        cycles_per_vector=2,
        latency=25,
        multipliers=5,
        multiplier_terms="formula (9)'s 8 on 5 multipliers, two cycles a vector",
        limits=Limits(rom_word_bits_max=18),
    ),
    _f9_core(
        "pipe",
        "formula (9) fully pipelined: 8 multipliers, 1 vector/cycle",
        _F9_PIPELINED,
        cycles_per_vector=1,
        latency=21,
        multipliers=8,
        multiplier_terms="formula (9)'s 8",
    ),
    Design(
        "tbn",
        "tbn_pipe",
        "TBN + renormalisation (rsqrt table + Newton), 1 vector/cycle",
        _sources("tbn_pipe", "ts_mulw.v", *_RSQRT),
        blocks=("A", "T", "B", "N"),
        tables=("rsqrt",),
        model=_tbn,
        cycles_per_vector=1,
        latency=56,
        multipliers=18,
        multiplier_terms="9 + 3 squares + 3 Newton + 3 scale",
        testbench="tb.test_tbn",
        family="tbn",
    ),
    _robust_core(
        "robust",
        "formula (9) with A_R = 1/sqrt(Nx^2+Nz^2), |N| divided out, axis select",
        normalize_n=True,
        multipliers=14,
        multiplier_terms="robust_u's 11 + Ny^2 + 2 for 1/|N|",
        latency=35,
    ),
    _robust_core(
        "robust_u",
        "robust for unit normals (no |N| division), axis select",
        normalize_n=False,
        multipliers=11,
        multiplier_terms="5 of A and N + Nx^2, Nz^2 + 2 for Y' + 2 to divide by c",
        latency=30,
    ),
    _robust_core(
        "precise",
        "formula (9) at TBN's accuracy for unit normals: 1/c linearly interpolated, |N| divided out to first "
        "order, axis select",
        normalize_n=False,
        multipliers=15,
        multiplier_terms="robust_u's 11 + Ny^2 + the interpolation + 2 for the first-order 1/|N|",
        latency=33,
        fine=True,
    ),
    _robust_core(
        "robust_noaxis",
        "robust without the polar-axis select (synthesis comparison only)",
        normalize_n=True,
        multipliers=14,
        multiplier_terms="robust's 14",
        latency=35,
        axis_select=False,
    ),
)

#: the cores users run (synthesis-only entries aside)
CORES = [d.name for d in DESIGNS.values() if not d.synth_only]

#: What the report compares, and which core stands for each part: the report, the
#: renders it makes and the CLI's defaults name roles, never cores, so a core takes
#: over a role (a faster TBN, a better formula (9)) by one edit here.
ROLES: dict[str, tuple[str, str]] = {
    "baseline": ("tbn", "TBN with renormalisation: every claim is measured against it"),
    "as_drawn": ("fig2", "Fig. 2 as the paper draws it (the CLI's default render)"),
    "as_drawn_modulo": ("fig2_ii2", "Fig. 2's multipliers on a modulo schedule"),
    "formula9": ("pipe", "formula (9) with the uniform A_R ROM at one vector a cycle"),
    "pole_safe": ("robust", "formula (9) robust at the poles and for non-unit normals"),
    "pole_safe_unit": ("robust_u", "the robust formula (9) for unit normals"),
    "no_axis": ("robust_noaxis", "robust without its polar-axis select: what the select costs"),
}


def role(name: str) -> Design:
    """The core that plays ``name`` in :data:`ROLES`."""
    if name not in ROLES:
        raise ValueError(f"role {name!r}: expected one of {', '.join(ROLES)}")
    return get_design(ROLES[name][0], include_synth_only=True)


def cores_tested_by(testbench: str) -> list[str]:
    """The cores whose cocotb testbench is the module ``testbench`` (e.g. ``tb.test_f9``)."""
    return [d.name for d in DESIGNS.values() if d.testbench == testbench and not d.synth_only]


def limit_defines() -> str:
    """The formats each top module accepts, as Verilog defines for the generated include:
    ``TS_LIMITS_<TOP>`` holds ts_formats' limit parameters (hdl/ts_formats.v, the cores'
    elaboration check); the CLI reads :meth:`Design.check`; both from :class:`Limits`.
    ``TS_COMPONENTS_<TOP>`` and ``TS_FLAGS_<TOP>``: its input vector's W-bit components
    and one-bit blocks (hdl/ts_axis.v lays its lanes out from them)."""
    lines = ["// the formats each core accepts, and its input blocks (tanspace/registry.py)"]
    seen: dict[str, Design] = {}
    for d in DESIGNS.values():
        if d.top in seen:
            if seen[d.top].limits != d.limits:
                raise ValueError(f"{d.name}: its top {d.top} is listed with other limits too")
            if seen[d.top].blocks != d.blocks:
                raise ValueError(f"{d.name}: its top {d.top} is listed with other blocks too")
            continue
        seen[d.top] = d
        lines.append(f"`define TS_COMPONENTS_{d.top.upper()} {d.components}")
        lines.append(f"`define TS_FLAGS_{d.top.upper()} {d.flag_bits}")
        g_hi = "W - 2" if d.limits.guard[1] is None else str(d.limits.guard[1])
        rom_max = d.limits.rom_word_bits_max or 0  # 0: no limit of the core's own
        lines.append(
            f"`define TS_LIMITS_{d.top.upper()} .W_MIN({d.limits.width[0]}), .W_MAX({d.limits.width[1]}), "
            f".G_MIN({d.limits.guard[0]}), .G_MAX({g_hi}), .ROM_WORD_MAX({rom_max})"
        )
    return "\n".join(lines) + "\n"


def families() -> list[str]:
    """The accuracy families, in registry order."""
    return list(dict.fromkeys(d.family for d in DESIGNS.values() if not d.synth_only))


#: the accuracy families whose cores' summaries do not describe the family
_FAMILY_SUMMARY = {"f9": "formula (9) with the uniform A_R ROM"}


def family_summary(family: str) -> str:
    """An accuracy family in words, with its cores when it has several."""
    cores = [d.name for d in DESIGNS.values() if d.family == family and not d.synth_only]
    text = _FAMILY_SUMMARY.get(family) or family_design(family).summary
    return f"{family}: {text}" + (f" ({', '.join(cores)})" if len(cores) > 1 else "")


def family_design(family: str) -> Design:
    """The first core of an accuracy family (its cores share one model)."""
    for d in DESIGNS.values():
        if d.family == family and not d.synth_only:
            return d
    raise ValueError(f"accuracy family {family!r}: expected one of {sorted({d.family for d in DESIGNS.values()})}")


def variant_help(default: str | None = None, *, include_synth_only: bool = False) -> str:
    """A command's --variant (make's VARIANT=) help: the cores it takes and the default
    (None: every one of them)."""
    names = DESIGNS if include_synth_only else CORES
    return f"a core: {', '.join(names)} (default {default or 'all, each in turn'})"


def get_design(name: str, *, include_synth_only: bool = False) -> Design:
    """The registry entry ``name``; ValueError naming the choices otherwise."""
    d = DESIGNS.get(name)
    if d is None or (d.synth_only and not include_synth_only):
        choices = DESIGNS if include_synth_only else CORES
        raise ValueError(f"variant {name!r}: expected one of {', '.join(choices)}")
    return d
