"""The registered building blocks of hdl/ on their own, against NumPy, on Icarus:
ts_add, ts_mul, ts_mulw, ts_narrow, ts_norm, ts_delay. Each gets random and
extreme operands, one per clock, and every output is compared, at the block's
latency as hdl/ts_lat.vh states it (so a block whose structure and define
disagree fails here)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from icarus_run import icarus

from tanspace.model.fixed import from_unsigned, round_shift, saturate, to_unsigned
from tanspace.model.rsqrt import leading_one
from tanspace.sim.build import HDL

#: the latency defines of ts_lat.vh: name -> (argument or None, body)
LAT = {
    m.group(1): (m.group(2), m.group(3))
    for m in re.finditer(r"`define (TS_\w+LAT\w*)(?:\((\w+)\))?\s+(.+)", (HDL / "ts_lat.vh").read_text())
}


def latency(name: str, arg: int | None = None) -> int:
    """A latency define of ts_lat.vh, evaluated (defines may refer to others); ``arg``
    is the argument of one that takes one (the product latency M of ts_rsqrt's)."""
    param, expr = LAT[name]
    if param is not None:
        expr = re.sub(rf"\b{param}\b", str(arg), expr)
    while "`" in expr:
        expr = re.sub(r"`(TS_\w+LAT\w*)", lambda m: f"({LAT[m.group(1)][1]})", expr)
    return int(eval(expr, {"__builtins__": {}}))  # only integers and + * of the defines


def run_block(tmp_path, module: str, params: dict, inputs: dict, outputs: dict, files: list[str]) -> dict:
    """Drive ``inputs`` (name -> (width, int array)) one row per clock into ``module``
    with ``params``; return each output (name -> width) sampled every cycle, as
    unsigned ints: row t is the output sampled after clock edge t (input row t is
    applied before that edge)."""
    n = len(next(iter(inputs.values()))[1])
    lines = ["`timescale 1ns / 1ps", "module tb;", "    reg clk = 0;"]
    for name, (w, vals) in inputs.items():
        (tmp_path / f"{name}.hex").write_text("\n".join(f"{int(v):x}" for v in to_unsigned(vals, w)) + "\n")
        lines += [f"    reg [{w - 1}:0] {name}_mem[0:{n - 1}];", f"    reg [{w - 1}:0] {name} = 0;"]
    for name, w in outputs.items():
        lines += [f"    wire [{w - 1}:0] {name};", f"    reg [{w - 1}:0] {name}_mem[0:{n - 1}];"]
    ports = ", ".join(f".{k}({k})" for k in [*inputs, *outputs])
    plist = ", ".join(f".{k}({v})" for k, v in params.items())
    enable = "" if "en" in inputs else ".en(1'b1), "  # an input named en drives the enable
    lines.append(f"    {module} #({plist}) dut (.clk(clk), {enable}{ports});")
    lines.append("    integer t;")
    lines.append("    initial begin")
    for name in inputs:
        lines.append(f'        $readmemh("{tmp_path}/{name}.hex", {name}_mem);')
    lines.append(f"        for (t = 0; t < {n}; t = t + 1) begin")
    for name in inputs:
        lines.append(f"            {name} = {name}_mem[t];")
    lines.append("            #5 clk = 1; #1;")
    for name in outputs:
        lines.append(f"            {name}_mem[t] = {name};")
    lines.append("            #4 clk = 0;")
    lines.append("        end")
    for name in outputs:
        lines.append(f'        $writememh("{tmp_path}/{name}.out", {name}_mem);')
    lines += ["        $finish;", "    end", "endmodule"]
    (tmp_path / "tb.v").write_text("\n".join(lines) + "\n")
    icarus(tmp_path, [tmp_path / "tb.v", *[HDL / f for f in files]], includes=(HDL,))
    out = {}
    for name in outputs:
        lines_out = (tmp_path / f"{name}.out").read_text().splitlines()
        text = [ln.strip() for ln in lines_out if ln.strip() and not ln.startswith(("//", "@"))]
        # X or Z (a stage not yet filled) reads as -1, which no result equals
        out[name] = np.array([int(x, 16) if re.fullmatch(r"[0-9a-f]+", x) else -1 for x in text], dtype=object)
    return out


def signed(u: np.ndarray, w: int) -> np.ndarray:
    return from_unsigned(u, w)


def rand_ints(rng, n: int, w: int, signed_: bool) -> np.ndarray:
    """Uniform codes plus the extremes (most negative, -1, 0, 1, most positive)."""
    lo, hi = (-(1 << (w - 1)), (1 << (w - 1)) - 1) if signed_ else (0, (1 << w) - 1)
    edge = np.array([lo, hi, 0, 1, lo + 1, hi - 1] + ([-1] if signed_ else []), dtype=np.int64)
    vals = rng.integers(lo, hi + 1, size=n, dtype=np.int64)
    vals[: len(edge)] = edge
    return vals


def check_delayed(got: np.ndarray, expect: np.ndarray, lat: int) -> None:
    """A block of ``lat`` register stages: row t is sampled after clock edge t, so the
    input applied before edge t has come through when row t + lat - 1 is sampled
    (a wire, lat = 0, shows it in row t)."""
    k = max(lat - 1, 0)
    assert [int(v) for v in got[k:]] == [int(v) for v in expect[: len(expect) - k]]


N = 600


@pytest.mark.sim
@pytest.mark.parametrize("w,sub", [(34, 0), (35, 1), (36, 1), (7, 0), (1, 1)])
def test_ts_add(tmp_path, w, sub):
    rng = np.random.default_rng(w + 100 * sub)
    a, b = rand_ints(rng, N, w, True), rand_ints(rng, N, w, True)
    rng.shuffle(b)
    got = run_block(tmp_path, "ts_add", {"W": w, "SUB": sub}, {"a": (w, a), "b": (w, b)}, {"s": w}, ["ts_add.v"])
    expect = to_unsigned(a - b if sub else a + b, w)
    check_delayed(got["s"], expect, latency("TS_ADD_LAT"))


@pytest.mark.sim
@pytest.mark.parametrize(
    "aw,asg,bw,bsg", [(16, 1, 16, 1), (18, 1, 18, 0), (18, 0, 18, 0), (18, 0, 18, 1), (3, 0, 18, 0), (20, 1, 16, 1)]
)
def test_ts_mul(tmp_path, aw, asg, bw, bsg):
    rng = np.random.default_rng(aw * 7 + bw)
    a, b = rand_ints(rng, N, aw, bool(asg)), rand_ints(rng, N, bw, bool(bsg))
    rng.shuffle(b)
    params = {"A_W": aw, "A_SIGNED": asg, "B_W": bw, "B_SIGNED": bsg}
    got = run_block(tmp_path, "ts_mul", params, {"a": (aw, a), "b": (bw, b)}, {"p": aw + bw}, ["ts_mul.v"])
    check_delayed(got["p"], to_unsigned(a * b, aw + bw), latency("TS_MUL_LAT"))


#: ts_mulw's shapes: each branch (one block at `TS_MUL_LAT; at `TS_MULW_LAT one block
#: padded, the two-block split, the limb split with 2, 3 and 4 limb products and a 1-bit
#: top limb, and the behavioural fallback beyond it)
MULW_SHAPES = [
    (20, 1, 20, 1, "TS_MUL_LAT"),
    (17, 0, 15, 0, "TS_MULW_LAT"),
    (33, 0, 16, 1, "TS_MULW_LAT"),
    (33, 1, 16, 1, "TS_MULW_LAT"),
    (21, 0, 19, 0, "TS_MULW_LAT"),
    (22, 1, 18, 0, "TS_MULW_LAT"),
    (16, 1, 19, 0, "TS_MULW_LAT"),
    (36, 1, 18, 1, "TS_MULW_LAT"),
    (18, 1, 20, 1, "TS_MULW_LAT"),
    (23, 0, 21, 0, "TS_MULW_LAT"),
    (20, 1, 20, 1, "TS_MULW_LAT"),
    (19, 1, 19, 1, "TS_MULW_LAT"),
    (37, 1, 18, 1, "TS_MULW_LAT"),
    (37, 0, 18, 1, "TS_MULW_LAT"),
    (40, 1, 30, 1, "TS_MULW_LAT"),
]


@pytest.mark.sim
@pytest.mark.parametrize("aw,asg,bw,bsg,lat", MULW_SHAPES)
def test_ts_mulw(tmp_path, aw, asg, bw, bsg, lat):
    rng = np.random.default_rng(aw * 11 + bw)
    a, b = rand_ints(rng, N, aw, bool(asg)), rand_ints(rng, N, bw, bool(bsg))
    rng.shuffle(b)
    params = {"A_W": aw, "A_SIGNED": asg, "B_W": bw, "B_SIGNED": bsg, "LAT": latency(lat)}
    got = run_block(
        tmp_path,
        "ts_mulw",
        params,
        {"a": (aw, a), "b": (bw, b)},
        {"p": aw + bw},
        ["ts_mulw.v", "ts_mul.v", "ts_add.v", "ts_delay.v"],
    )
    # the exact product (Python ints: it may exceed 64 bits before the wrap)
    expect = np.array([(int(x) * int(y)) % (1 << (aw + bw)) for x, y in zip(a, b, strict=True)], dtype=object)
    check_delayed(got["p"], expect, latency(lat))


@pytest.mark.sim
@pytest.mark.parametrize("in_w,shift,out_w", [(34, 12, 18), (36, 15, 16), (37, 16, 20), (20, 0, 16), (12, 3, 16)])
def test_ts_narrow(tmp_path, in_w, shift, out_w):
    rng = np.random.default_rng(in_w * 3 + shift)
    x = rand_ints(rng, N, in_w, True)
    # a few codes either side of where the rounded value leaves the output's range
    half = (1 << shift) >> 1
    ends = [(1 << (out_w - 1 + shift)) - half, -(1 << (out_w - 1 + shift)) - half]
    near = [c + d for c in ends for d in range(-2, 3) if -(1 << (in_w - 1)) <= c + d < (1 << (in_w - 1))]
    x[len(x) - len(near) :] = near
    got = run_block(
        tmp_path,
        "ts_narrow",
        {"IN_W": in_w, "SHIFT": shift, "OUT_W": out_w},
        {"din": (in_w, x)},
        {"dout": out_w},
        ["ts_narrow.v"],
    )
    expect = to_unsigned(saturate(round_shift(x, shift), out_w), out_w)
    check_delayed(got["dout"], expect, latency("TS_NARROW_LAT"))


@pytest.mark.sim
@pytest.mark.parametrize("x_w", [36, 33, 34, 13])
def test_ts_norm(tmp_path, x_w):
    rng = np.random.default_rng(x_w)
    # every leading-one position, then random words
    x = np.concatenate(
        [
            np.array([0], dtype=np.int64),
            np.int64(1) << np.arange(x_w, dtype=np.int64),
            rng.integers(0, 1 << x_w, size=N, dtype=np.int64) >> rng.integers(0, x_w, size=N),
        ]
    )
    p_w = int(np.ceil(np.log2(x_w)))
    got = run_block(
        tmp_path, "ts_norm", {"X_W": x_w}, {"x": (x_w, x)}, {"p": p_w, "xn": x_w}, ["ts_norm.v", "ts_delay.v"]
    )
    p = leading_one(x)
    xn = np.where(x > 0, x << (x_w - 1 - p), 0)
    lat = latency("TS_NORM_LAT")
    check_delayed(got["p"], p, lat)
    check_delayed(got["xn"], xn, lat)


@pytest.mark.sim
@pytest.mark.parametrize("depth", [0, 1, 5])
def test_ts_delay(tmp_path, depth):
    rng = np.random.default_rng(depth)
    x = rng.integers(0, 1 << 20, size=200, dtype=np.int64)
    got = run_block(
        tmp_path, "ts_delay", {"DATA_W": 20, "DEPTH": depth}, {"din": (20, x)}, {"dout": 20}, ["ts_delay.v"]
    )
    if depth == 0:
        # a wire: the output right after each edge is the input applied before it
        check_delayed(got["dout"], x, 0)
    else:
        check_delayed(got["dout"], x, depth)


@pytest.mark.sim
@pytest.mark.parametrize("depth", [1, 4])
def test_ts_delay_holds_while_disabled(tmp_path, depth):
    """With en low the line holds: the output after an edge is the input of the
    DEPTH-th latest enabled edge (the cores drive en high; the block takes it)."""
    rng = np.random.default_rng(depth + 10)
    x = rng.integers(0, 1 << 12, size=300, dtype=np.int64)
    en = (rng.random(300) < 0.6).astype(np.int64)
    en[:depth] = 1
    got = run_block(
        tmp_path,
        "ts_delay",
        {"DATA_W": 12, "DEPTH": depth},
        {"din": (12, x), "en": (1, en)},
        {"dout": 12},
        ["ts_delay.v"],
    )
    taken = np.flatnonzero(en)  # the edges that load
    expect = []
    for t in range(len(x)):
        loaded = taken[taken <= t]
        expect.append(int(x[loaded[-depth]]) if len(loaded) >= depth else -1)
    known = np.array(expect) >= 0
    assert [int(v) for v in got["dout"][known]] == [v for v in np.array(expect)[known]]


@pytest.mark.sim
@pytest.mark.parametrize(
    "newton,x_w,x_frac,table",
    [
        (1, 36, 32, "rsqrt"),
        (0, 33, 28, "rsqrt_robust"),
        (0, 34, 28, "rsqrt_robust"),
        (1, 28, 24, "narrow"),
        # odd fraction widths: the exponent's parity starts the other way
        (1, 36, 31, "rsqrt"),
        (0, 33, 27, "rsqrt_robust"),
        # linear interpolation (the precise core's 1/c), an even and an odd fraction width
        (0, 33, 28, "linear"),
        (0, 33, 27, "linear"),
    ],
)
def test_ts_rsqrt(tmp_path, newton, x_w, x_frac, table):
    from tanspace.model.rom import robust_rsqrt_rom, rsqrt_lin_rom, rsqrt_rom, write_roms
    from tanspace.model.rsqrt import rsqrt_fixed, rsqrt_linear
    from tanspace.model.spec import DEFAULT, NARROW

    spec = NARROW if table == "narrow" else DEFAULT
    key = {"rsqrt_robust": "rsqrt_robust", "linear": "rsqrt_lin"}.get(table, "rsqrt")
    image = write_roms(spec, tmp_path / "rom")[key]
    words = robust_rsqrt_rom(spec) if key == "rsqrt_robust" else rsqrt_rom(spec)
    bits = len(words).bit_length() - 1
    linear = int(table == "linear")
    rng = np.random.default_rng(x_w + newton)
    x = np.concatenate(
        [
            np.array([0, 1, 2, 3], dtype=np.int64),
            np.int64(1) << np.arange(x_w, dtype=np.int64),
            rng.integers(1, 1 << x_w, size=N, dtype=np.int64) >> rng.integers(0, x_w, size=N),
        ]
    )
    x[-1] = (1 << x_w) - 1
    params = {
        "W": spec.width,
        "X_W": x_w,
        "X_FRAC": x_frac,
        "ADDR_BITS": bits,
        "NEWTON": newton,
        "LINEAR": linear,
        "RSQRT_FILE": f'"{image}"',
    }
    files = ["ts_rsqrt.v", "ts_norm.v", "ts_rom.v", "ts_narrow.v", "ts_mul.v", "ts_mulw.v", "ts_add.v", "ts_delay.v"]
    got = run_block(tmp_path, "ts_rsqrt", params, {"x": (x_w, x)}, {"y": spec.rsqrt_word_bits, "j": 8}, files)
    if linear:
        y, j, _ = rsqrt_linear(x, x_frac, spec, *rsqrt_lin_rom(spec))
        lat = latency("TS_RSQRT_LAT_LINEAR", latency("TS_MUL_LAT"))
    else:
        y, j, _ = rsqrt_fixed(x, x_frac, spec, words, bool(newton))
        lat = latency("TS_RSQRT_LAT_NEWTON", latency("TS_MUL_LAT")) if newton else latency("TS_RSQRT_LAT_TABLE")
    check_delayed(got["y"], y, lat)
    check_delayed(got["j"], to_unsigned(j, 8), lat)


@pytest.mark.sim
@pytest.mark.parametrize("in_w,sh_min,rng_,out_w", [(36, 3, 17, 16), (33, -1, 16, 18), (50, 12, 16, 18), (20, 1, 3, 8)])
def test_ts_narrow_var(tmp_path, in_w, sh_min, rng_, out_w):
    rng = np.random.default_rng(in_w + rng_)
    x = rand_ints(rng, N, in_w, True)
    k = rng.integers(0, rng_ + 1, size=N, dtype=np.int64)
    k[:8] = [0, rng_, 0, rng_, 0, rng_, 0, rng_]
    k_w = max(3, int(rng_).bit_length())
    params = {"IN_W": in_w, "SH_MIN": sh_min, "RANGE": rng_, "OUT_W": out_w, "K_W": k_w}
    got = run_block(
        tmp_path,
        "ts_narrow_var",
        params,
        {"din": (in_w, x), "k": (k_w, k)},
        {"dout": out_w},
        ["ts_narrow_var.v", "ts_add.v"],
    )
    expect = [int(v) % (1 << out_w) for v in saturate(round_shift(x, sh_min + k), out_w)]
    check_delayed(got["dout"], np.array(expect, dtype=object), latency("TS_NARROW_VAR_LAT"))


@pytest.mark.sim
@pytest.mark.parametrize(
    "addr_bits,push_pct,ready_pct,lag",
    [(4, 90, 30, 0), (4, 50, 50, 7), (5, 95, 95, 3), (2, 70, 10, 0), (6, 80, 40, 20)],
)
def test_ts_fifo_order_under_credit(tmp_path, addr_bits, push_pct, ready_pct, lag):
    """Words 0, 1, 2, ... pushed (through a delay of ``lag`` cycles, as a pipeline
    would) whenever the writer holds a credit (2**ADDR_BITS + 1 words not yet read),
    read with random backpressure: every word comes out once, in order."""
    cap = (1 << addr_bits) + 1
    n = 3000
    tb = f"""`timescale 1ns / 1ps
module tb;
    reg clk = 0, rst = 1;
    reg [15:0] next_q = 0;
    integer used = 0, got = 0, bad = 0, cyc = 0, seed = {push_pct * 7 + ready_pct}, max_used = 0;
    reg [{lag}:0] pv_q = 0;
    reg [16*({lag}+1)-1:0] pd_q = 0;
    reg out_ready = 0, want = 0;
    wire out_valid;
    wire [15:0] out_data;
    wire send = !rst && want && used < {cap} && next_q < {n};
    ts_fifo #(.DATA_W(16), .ADDR_BITS({addr_bits})) dut (.clk(clk), .rst(rst), .push(pv_q[{lag}]),
        .din(pd_q[16*{lag}+:16]), .out_valid(out_valid), .out_ready(out_ready), .out_data(out_data));
    always #5 clk = ~clk;
    always @(posedge clk) begin
        cyc <= cyc + 1;
        if (cyc == 3) rst <= 0;
        pv_q <= {{pv_q, send}};
        pd_q <= {{pd_q, next_q}};
        if (send) next_q <= next_q + 1;
        used <= used + send - (out_valid && out_ready);
        if (used > max_used) max_used <= used;
        if (!rst && (out_valid === 1'bx || out_valid === 1'bz)) bad <= bad + 1;  // out of reset, never X
        if (out_valid && out_ready) begin
            if (out_data !== got) bad <= bad + 1;  // !==: an X or Z word is a mismatch
            got <= got + 1;
        end
        out_ready <= ($unsigned($random(seed)) % 100) < {ready_pct};
        want <= ($unsigned($random(seed)) % 100) < {push_pct};
        if (got == {n} || cyc > 200000) begin
            $display("RESULT got=%0d bad=%0d max_used=%0d", got, bad, max_used);
            $finish;
        end
    end
endmodule
"""
    (tmp_path / "tb.v").write_text(tb)
    out = icarus(tmp_path, [tmp_path / "tb.v", HDL / "ts_fifo.v"])
    m = re.search(r"RESULT got=(\d+) bad=(\d+) max_used=(\d+)", out)
    assert m, out
    got, bad, max_used = (int(x) for x in m.groups())
    assert (got, bad) == (n, 0)
    assert max_used == cap  # the credit was reached: the FIFO was full at least once
