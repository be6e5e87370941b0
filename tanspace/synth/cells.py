"""A gate-level netlist's LUT4 and TRELLIS_FF cells written as Verilog statements.

A netlist of ``synth_ecp5`` is mostly these two cells (``make synth`` prints the counts),
and Verilator spends most of a gate-level build inlining their instances: each is
written out instead as what Yosys's own model (share/lattice/common_sim.vh) does at its
parameters. A LUT4 is ``Z = INIT[{D,C,B,A}]``; a TRELLIS_FF is a register that holds
srval (0 for REGSET "RESET", 1 for "SET") from time zero and at a clock edge (CLKMUX:
rising, or falling for "INV") takes srval while LSR is high (SRMODE "LSR_OVER_CE", the
default; LSRMUX "INV" inverts it), else DI while CEMUX's enable is on ("1", "0", the CE
pin or, for "INV", its inverse). A flip-flop of any other form (SRMODE "ASYNC", LSRMODE
"PRLD", or a pin its form needs left unconnected) stays an instance, simulated with the
model. The rest of the netlist is kept as Yosys wrote it, but for the declarations of
nets whose every bit a flip-flop drives, now ``reg``.
tests/test_gate_cells.py simulates both forms of every cell form side by side.

The input is Yosys's ``write_verilog -noattr`` text: a cell is ``TYPE #(`` one
parameter a line ``) NAME (`` one ``.PIN(expr)`` a line ``);``.
"""

from __future__ import annotations

import re
from collections import Counter

# one cell with parameters, as write_verilog lays it out (two-space indent, one item a line)
_CELL = re.compile(
    r"^  (?P<type>LUT4|TRELLIS_FF) #\(\n(?P<params>(?:    \..*\n)+?)  \) (?P<name>\S+ ?) \(\n"
    r"(?P<pins>(?:    \..*\n)+?)  \);\n",
    re.M,
)
_ITEM = re.compile(r"^    \.(\w+)\((.*)\),?$", re.M)
_STRING = re.compile(r'^"(.*)"$')
# one bit of a net: ``name``, ``name[3]``, ``\\escaped`` or ``\\escaped [3]`` (groups: the net, the bit)
_BIT = re.compile(r"^(\\\S+ |[A-Za-z_][\w$]*)(?: ?\[(\d+)\])?$")
# a net's declaration: ``wire [signed] [[msb:lsb]] name;`` (groups: what precedes the name, its range, the name)
_WIRE = re.compile(r"^  wire ((?:signed )?(\[\d+:\d+\] )?)(\\\S+ |[A-Za-z_][\w$]*);$", re.M)


def _bits(rng: str | None) -> set[int | None]:
    """The bits a declaration's range ``[msb:lsb] `` spans ({None}: a one-bit net without one)."""
    if rng is None:
        return {None}
    msb, lsb = (int(x) for x in rng.strip()[1:-1].split(":"))
    return set(range(min(msb, lsb), max(msb, lsb) + 1))


def _items(text: str) -> dict[str, str]:
    """``.NAME(value)`` lines as {NAME: value}; a string parameter's quotes dropped."""
    out = {}
    for key, value in _ITEM.findall(text):
        m = _STRING.match(value)
        out[key] = m.group(1) if m else value
    return out


def _lut4(params: dict[str, str], pins: dict[str, str]) -> str | None:
    if not all(p in pins for p in "ABCDZ") or "INIT" not in params:
        return None
    index = ", ".join(pins[p] for p in "DCBA")
    return f"  assign {pins['Z']} = |({params['INIT']} & (16'h1 << {{{index}}}));\n"


def _ff_form(params: dict[str, str], pins: dict[str, str]) -> tuple[str, str, str, str] | None:
    """A flip-flop's (clock edge, enable, set/reset, srval) as expressions, or None for a
    form the model does differently (asynchronous, preload) or a pin it needs missing."""
    if params.get("SRMODE", "LSR_OVER_CE") != "LSR_OVER_CE" or params.get("LSRMODE", "LSR") != "LSR":
        return None
    ce_mux = params.get("CEMUX", "1")
    needs = ("CLK", "DI", "LSR", "Q") + (() if ce_mux in ("1", "0") else ("CE",))
    if not all(p in pins for p in needs) or not _BIT.match(pins["Q"]):
        return None
    ce = {"1": "1'b1", "0": "1'b0", "INV": f"~{pins.get('CE')}"}.get(ce_mux, pins.get("CE"))
    lsr = f"~{pins['LSR']}" if params.get("LSRMUX", "LSR") == "INV" else pins["LSR"]
    edge = "negedge" if params.get("CLKMUX", "CLK") == "INV" else "posedge"
    srval = "1'b1" if params.get("REGSET", "RESET") == "SET" else "1'b0"
    return edge, ce, lsr, srval


def _trellis_ff(name: str, form: tuple[str, str, str, str], pins: dict[str, str], own_net: bool) -> str:
    """The flip-flop as a register: the net of its Q itself when ``own_net`` (a net whose
    every bit a flip-flop drives, declared ``reg``), else a register of the cell's name
    copied onto Q by a continuous assignment (a net with other drivers stays a wire)."""
    edge, ce, lsr, srval = form
    # the instance's name is free once the instance is gone: the register may take it
    q, d = (pins["Q"] if own_net else name), pins["DI"]
    # the usual flip-flop (no enable, LSR tied low) in its plain form: less for Verilator to fold
    if ce != "1'b1":
        d = f"({ce}) ? {d} : {q}"
    if lsr not in ("1'h0", "1'b0"):
        d = f"({lsr}) ? {srval} : {d}"
    out = f"  initial {q} = {srval};\n  always @({edge} {pins['CLK']}) {q} <= {d};\n"
    return out if own_net else f"  reg {q};\n{out}  assign {pins['Q']} = {q};\n"


def inline_cells(text: str) -> tuple[str, Counter[str], Counter[str]]:
    """``text`` (a write_verilog netlist) with its LUT4 and TRELLIS_FF cells written as
    statements; a net whose every bit a flip-flop drives is declared ``reg`` and written by
    them directly. Returns (the new text, cells written out by type, cells of those types
    kept as instances by type)."""
    cells = [(m, _items(m.group("params")), _items(m.group("pins"))) for m in _CELL.finditer(text)]
    forms = [_ff_form(params, pins) if m.group("type") == "TRELLIS_FF" else None for m, params, pins in cells]
    # (net, bit) of each written flip-flop's Q (_ff_form matched it), None for the rest
    qs = [_BIT.match(pins["Q"]).groups() if form else None for (_, _, pins), form in zip(cells, forms, strict=True)]
    widths = {m.group(3): _bits(m.group(2)) for m in _WIRE.finditer(text)}
    driven: dict[str, set[int | None]] = {}
    for q in filter(None, qs):
        driven.setdefault(q[0], set()).add(None if q[1] is None else int(q[1]))
    own = {net for net, bits in driven.items() if widths.get(net) == bits}
    written: Counter[str] = Counter()
    kept: Counter[str] = Counter()
    out, at = [], 0
    for (m, params, pins), form, q in zip(cells, forms, qs, strict=True):
        kind = m.group("type")
        if kind == "LUT4":
            new = _lut4(params, pins)
        else:
            new = None if form is None else _trellis_ff(m.group("name"), form, pins, q[0] in own)
        (written if new is not None else kept)[kind] += 1
        out += [text[at : m.start()], m.group(0) if new is None else new]
        at = m.end()
    body = "".join(out) + text[at:]
    body = _WIRE.sub(lambda m: f"  reg {m.group(1)}{m.group(3)};" if m.group(3) in own else m.group(0), body)
    return body, written, kept
