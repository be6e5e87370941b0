"""tanspace.synth.cells against Yosys's own cell models: a netlist in write_verilog's
layout holding LUT4s and a TRELLIS_FF of every form, simulated twice side by side (as
instances of share/lattice/common_sim.vh and as the rewrite), every output compared at
time zero and after every input change and clock edge. The gate-level tests
(tests/test_gate.py) then run real netlists through the rewrite against the bit-exact
model on Verilator; this test is what says the rewrite is the model, cell by cell."""

from __future__ import annotations

import itertools
import random
import re

import pytest
from icarus_run import icarus

from tanspace.synth.cells import inline_cells
from tanspace.synth.gate import yosys_share

pytestmark = pytest.mark.sim

# every parameter a TRELLIS_FF model reads, at each of its values; None: left out (the default)
FF_FORMS = list(
    itertools.product(
        ("1", "0", "CE", "INV"),  # CEMUX
        ("tied", "driven"),  # LSR: 1'h0 as synth_ecp5 ties it, or a signal
        ("LSR", "INV"),  # LSRMUX
        ("RESET", "SET"),  # REGSET
        (None, "LSR_OVER_CE", "ASYNC"),  # SRMODE
        ("CLK", "INV"),  # CLKMUX
    )
)
# the forms the rewrite leaves to the model: an asynchronous set/reset (and LSRMODE "PRLD", added)
WRITTEN_FF = [f for f in FF_FORMS if f[4] != "ASYNC"]
KEPT_FF = [f for f in FF_FORMS if f[4] == "ASYNC"]
LUT_INITS = ["0000", "ffff", "8000", "0001", "aaaa", "5555", "135f", "ccf0"] + [
    f"{random.Random(7 + k).getrandbits(16):04x}" for k in range(24)
]


def cell(kind: str, name: str, params: dict[str, str], pins: dict[str, str]) -> str:
    """One cell as write_verilog -noattr lays it out."""
    ps = ",\n".join(f"    .{k}({v})" for k, v in params.items())
    cs = ",\n".join(f"    .{k}({v})" for k, v in pins.items())
    return f"  {kind} #(\n{ps}\n  ) {name} (\n{cs}\n  );\n"


def ff(name: str, form: tuple, k: int, q: str) -> str:
    """A TRELLIS_FF of ``form`` (one of FF_FORMS) on bit ``k`` of d, ce and lsr, into ``q``."""
    ce_mux, lsr, lsr_mux, regset, srmode, clk_mux = form
    params = {"CEMUX": f'"{ce_mux}"', "CLKMUX": f'"{clk_mux}"', "GSR": '"DISABLED"', "LSRMUX": f'"{lsr_mux}"'}
    params["REGSET"] = f'"{regset}"'
    if srmode:
        params["SRMODE"] = f'"{srmode}"'
    pins = {"CE": f"ce[{k}]"} if ce_mux in ("CE", "INV") else {}
    pins |= {"CLK": "clk", "DI": f"d[{k}]", "LSR": "1'h0" if lsr == "tied" else f"lsr[{k}]", "Q": q}
    return cell("TRELLIS_FF", name, params, pins)


#: the test netlist's inputs and outputs, and their widths
N_LUT, N_FF = len(LUT_INITS) + 2, len(FF_FORMS) + 1
INPUTS = {"clk": 1, "x": 4, "d": N_FF, "ce": N_FF, "lsr": N_FF, "m": N_FF}
OUTPUTS = {"z": N_LUT, "q": len(WRITTEN_FF), "p": len(WRITTEN_FF) + 1, "k": len(KEPT_FF) + 1, "e": 2}


def netlist(module: str) -> str:
    """The test netlist. LUT4s: every INIT of LUT_INITS on x in order, one on permuted
    inputs (two of them an escaped net's bits), one with constant inputs. Flip-flops of
    every form the rewrite writes, twice: into q (every bit a flip-flop's: declared reg)
    and into p, whose top bit has a continuous driver (the register beside the net); the
    forms it keeps into k; two into the escaped net ``\\r.q``, which a LUT reads and the
    output e copies."""
    lines = [f"module {module}({', '.join([*INPUTS, *OUTPUTS])});"]
    for name, w in INPUTS.items():
        rng = f"[{w - 1}:0] " if w > 1 else ""
        lines += [f"  input {rng}{name};", f"  wire {rng}{name};"]
    for name, w in OUTPUTS.items():
        lines += [f"  output [{w - 1}:0] {name};", f"  wire [{w - 1}:0] {name};"]
    lines += ["  wire [1:0] \\r.q ;", f"  assign p[{len(WRITTEN_FF)}] = x[0];", "  assign e = \\r.q ;"]
    body = []
    for k, init in enumerate(LUT_INITS):
        pins = {p: f"x[{i}]" for i, p in enumerate("ABCD")} | {"Z": f"z[{k}]"}
        body.append(cell("LUT4", f"\\lut[{k}] ", {"INIT": f"16'h{init}"}, pins))
    permuted = {"A": "x[3]", "B": "\\r.q [1]", "C": "x[0]", "D": "\\r.q [0]", "Z": f"z[{N_LUT - 2}]"}
    body.append(cell("LUT4", "lut_permuted", {"INIT": "16'h1e6b"}, permuted))
    consts = {"A": "1'h1", "B": "x[1]", "C": "1'h0", "D": "x[2]", "Z": f"z[{N_LUT - 1}]"}
    body.append(cell("LUT4", "lut_const", {"INIT": "16'hfe01"}, consts))
    for j, form in enumerate(WRITTEN_FF):
        k = FF_FORMS.index(form)
        body += [ff(f"\\ffq[{j}] ", form, k, f"q[{j}]"), ff(f"\\ffp[{j}] ", form, k, f"p[{j}]")]
    for j, form in enumerate(KEPT_FF):
        body.append(ff(f"ffk_{j}", form, FF_FORMS.index(form), f"k[{j}]"))
    prld = {"CEMUX": '"1"', "CLKMUX": '"CLK"', "LSRMODE": '"PRLD"', "LSRMUX": '"LSR"', "REGSET": '"RESET"'}
    k = N_FF - 1
    prld_pins = {"CLK": "clk", "DI": f"d[{k}]", "LSR": f"lsr[{k}]", "M": f"m[{k}]", "Q": f"k[{len(KEPT_FF)}]"}
    body.append(cell("TRELLIS_FF", "ff_prld", prld, prld_pins))
    body += [ff("\\ffr0 ", FF_FORMS[0], 0, "\\r.q [0]"), ff("\\ffr1 ", FF_FORMS[9], 9, "\\r.q [1]")]
    return "\n".join(lines) + "\n" + "".join(body) + "endmodule\n"


CYCLES = 600  # clock cycles of random d, ce, lsr, m; x counts through every LUT input
TB = """`timescale 1ns/1ps
module tb;
  reg clk = 0;
  reg [3:0] x = 0;
  reg [{n_ff}-1:0] d = 0, ce = 0, lsr = 0, m = 0;
{wires}
  cells_ref u_ref({ref});
  cells_new u_new({new});
  integer i, k, checks = 0, bad = 0;
  task check;
    begin
      checks = checks + 1;
      if ({differ}) begin
        bad = bad + 1;
        if (bad <= 5) $display("DIFF at %0t: {fmt}", $time, {shown});
      end
    end
  endtask
  initial begin
    #1 check;
    for (i = 0; i < {cycles}; i = i + 1) begin
      x = i[3:0];
      for (k = 0; k < {n_ff}; k = k + 1) begin
        d[k] = $random; ce[k] = $random; m[k] = $random; lsr[k] = ($random & 3) == 0;
      end
      #1 check;
      clk = 1; #1 check;
      clk = 0; #1 check;
    end
    $display("CHECKS %0d BAD %0d", checks, bad);
    $finish;
  end
endmodule
"""


def side_by_side_tb() -> str:
    """Both netlists on the same inputs; every output compared (``!==``: X differs too)."""
    wires = "\n".join(f"  wire [{w - 1}:0] {o}_ref, {o}_new;" for o, w in OUTPUTS.items())
    conns = {
        s: ", ".join([*(f".{i}({i})" for i in INPUTS), *(f".{o}({o}_{s})" for o in OUTPUTS)]) for s in ("ref", "new")
    }
    return TB.format(
        cycles=CYCLES,
        n_ff=N_FF,
        wires=wires,
        ref=conns["ref"],
        new=conns["new"],
        differ=" || ".join(f"{o}_ref !== {o}_new" for o in OUTPUTS),
        fmt=" ".join(f"{o} %h/%h" for o in OUTPUTS),
        shown=", ".join(f"{o}_ref, {o}_new" for o in OUTPUTS),
    )


def models(*names: str) -> str:
    """The modules ``names`` as common_sim.vh has them (Icarus 11 cannot parse the whole
    file: a ``$error`` in a generate block of another cell)."""
    text = (yosys_share() / "common_sim.vh").read_text()
    return "".join(re.search(rf"^module {n}\(.*?^endmodule\n", text, re.S | re.M).group(0) for n in names)


def test_every_cell_form_is_its_model_on_icarus(tmp_path):
    text = netlist("cells_ref")
    new, written, kept = inline_cells(text.replace("module cells_ref(", "module cells_new("))
    assert written == {"LUT4": N_LUT, "TRELLIS_FF": 2 * len(WRITTEN_FF) + 2}
    assert kept == {"TRELLIS_FF": len(KEPT_FF) + 1}
    assert len(re.findall(r"^  TRELLIS_FF #", new, re.M)) == len(KEPT_FF) + 1 and "LUT4 #" not in new
    # the net every bit of which a flip-flop drives is a reg, the net with another driver is not
    assert f"  reg [{len(WRITTEN_FF) - 1}:0] q;" in new and f"  wire [{len(WRITTEN_FF)}:0] p;" in new
    assert "  reg [1:0] \\r.q ;" in new
    files = {"ref.v": text, "new.v": new, "tb.v": side_by_side_tb(), "models.v": models("LUT4", "TRELLIS_FF")}
    for name, body in files.items():
        (tmp_path / name).write_text(body)
    out = icarus(tmp_path, [tmp_path / name for name in files])
    assert f"CHECKS {1 + 3 * CYCLES} BAD 0" in out, out
