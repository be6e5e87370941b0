"""The batch path: vectors through the RTL without Python per vector.

A stimulus file (``$readmemh``) is played by tb/batch/ts_batch_tb.v, the outputs
are dumped with ``$writememh`` and checked once, in NumPy, against the bit-exact
model. Used by ``tanspace vectors --engine rtl``, the renders and the sweep.
Builds are cached per (simulator, variant, format set) under build/sim/.
"""

from __future__ import annotations

import hashlib
import os
import re
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .model.fixed import from_unsigned, to_unsigned
from .model.rom import write_atomic
from .model.spec import Spec
from .simbuild import BUILD, HDL, TB, build_dir, build_lock, generated, hdl_params, rom_files
from .toolchain import use, verilator_env
from .variants import Variant, model_outputs

BATCH_TB = TB / "batch" / "ts_batch_tb.v"
MAX_VECTORS = 1 << 20  # per simulator run; larger inputs are split
_HEX = np.frombuffer(b"0123456789abcdef", dtype=np.uint8)
_UNHEX = np.full(256, 255, dtype=np.uint8)  # hex digit -> value; 255 for anything else (x, z)
for _i, _c in enumerate(b"0123456789abcdef"):
    _UNHEX[_c] = _UNHEX[ord(chr(_c).upper())] = _i


class RtlCheckFailed(RuntimeError):
    """The RTL disagreed with the model, or outputs went missing."""


@dataclass
class BatchResult:
    outputs: np.ndarray  # int64 (M, 3) sQ1.FI
    cycles: int  # clock cycles from reset release to the last output, summed over runs
    sim_seconds: float  # wall time of the batch path: encoding, simulator runs, decoding
    build_seconds: float
    latency: int  # cycles from the first acceptance to the first output (first run)


# ---- $readmemh / $writememh words ------------------------------------------------


def _limbs(comps_q: np.ndarray, width: int) -> np.ndarray:
    """Pack rows of signed components into little-endian 64-bit limbs (component 0 lowest)."""
    m, k = comps_q.shape
    u = to_unsigned(comps_q, width).astype(np.uint64)
    limbs = np.zeros((m, (k * width + 63) // 64), dtype=np.uint64)
    for c in range(k):
        lo = c * width
        j, off = divmod(lo, 64)
        limbs[:, j] |= u[:, c] << np.uint64(off)
        if off + width > 64:  # the component straddles two limbs
            limbs[:, j + 1] |= u[:, c] >> np.uint64(64 - off)
    return limbs


def encode_hex(comps_q: np.ndarray, width: int, flags: np.ndarray | None = None) -> bytes:
    """Rows of signed components to one hex word per line, component 0 in the low
    bits; ``flags`` (0/1 per row) becomes one more bit above the components."""
    comps_q = np.asarray(comps_q, dtype=np.int64)
    if flags is not None:
        # the flag is one more component of one bit: pack it through the limb path
        return _encode_with_flag(comps_q, width, np.asarray(flags, dtype=np.int64).reshape(-1))
    m, k = comps_q.shape
    nhex = (k * width + 3) // 4
    chars = np.empty((m, nhex + 1), dtype=np.uint8)
    chars[:, nhex] = ord("\n")
    if width % 4 == 0:  # each component is whole hex digits: no limbs needed
        per = width // 4
        u = to_unsigned(comps_q, width)
        for c in range(k):
            for d in range(per):
                chars[:, nhex - 1 - (c * per + d)] = _HEX[(u[:, c] >> (4 * d)) & 0xF]
        return chars.tobytes()
    limbs = _limbs(comps_q, width)
    for d in range(nhex):  # digit d counts from the least significant end; none straddles a limb
        j, off = divmod(4 * d, 64)
        chars[:, nhex - 1 - d] = _HEX[((limbs[:, j] >> np.uint64(off)) & np.uint64(0xF)).astype(np.intp)]
    return chars.tobytes()


def _encode_with_flag(comps_q: np.ndarray, width: int, flags: np.ndarray) -> bytes:
    m, k = comps_q.shape
    total = k * width + 1
    nhex = (total + 3) // 4
    limbs = np.zeros((m, (nhex * 4 + 63) // 64), dtype=np.uint64)
    base = _limbs(comps_q, width)
    limbs[:, : base.shape[1]] = base
    j, off = divmod(k * width, 64)
    limbs[:, j] |= (flags.astype(np.uint64) & np.uint64(1)) << np.uint64(off)
    chars = np.empty((m, nhex + 1), dtype=np.uint8)
    for d in range(nhex):
        jj, o = divmod(4 * d, 64)
        chars[:, nhex - 1 - d] = _HEX[((limbs[:, jj] >> np.uint64(o)) & np.uint64(0xF)).astype(np.intp)]
    chars[:, nhex] = ord("\n")
    return chars.tobytes()


def decode_hex(text: bytes, count: int, width: int) -> np.ndarray:
    """Inverse of :func:`encode_hex` for ``count`` components per word; comment and
    address lines of ``$writememh`` are skipped."""
    nhex = (count * width + 3) // 4
    if b"/" in text[:4096] or b"@" in text[:4096] or b"\r" in text[:4096]:
        lines = [ln.strip() for ln in text.split(b"\n")]
        text = b"\n".join(ln for ln in lines if ln and not ln.startswith((b"//", b"@"))) + b"\n"
    if not text.strip():
        return np.zeros((0, count), dtype=np.int64)
    raw = np.frombuffer(text, dtype=np.uint8)
    if raw.size % (nhex + 1):
        raise RtlCheckFailed(f"RTL output dump: {raw.size} bytes is not a whole number of {nhex}-digit lines")
    chars = raw.reshape(-1, nhex + 1)
    if not (chars[:, nhex] == ord("\n")).all():
        raise RtlCheckFailed(f"RTL output dump: lines are not {nhex} hex digits long")
    digits = _UNHEX[chars[:, :nhex]]
    if (digits == 255).any():
        raise RtlCheckFailed("RTL output holds X or Z bits (non-hex digits in the dump)")
    m = len(chars)
    if width % 4 == 0:
        per = width // 4
        powers = np.int64(1) << (4 * np.arange(per - 1, -1, -1, dtype=np.int64))
        groups = digits[:, nhex - count * per :].reshape(m, count, per)[:, ::-1, :]
        return from_unsigned(groups.astype(np.int64) @ powers, width)
    val = digits.astype(np.uint64)
    limbs = np.zeros((m, (nhex * 4 + 63) // 64), dtype=np.uint64)
    for d in range(nhex):
        j, off = divmod(4 * d, 64)
        limbs[:, j] |= val[:, nhex - 1 - d] << np.uint64(off)
    mask = np.uint64((1 << width) - 1)
    comps = np.empty((m, count), dtype=np.int64)
    for c in range(count):
        j, off = divmod(c * width, 64)
        part = limbs[:, j] >> np.uint64(off)
        if off + width > 64:
            part |= limbs[:, j + 1] << np.uint64(64 - off)
        comps[:, c] = (part & mask).astype(np.int64)
    return from_unsigned(comps, width)


# ---- building ------------------------------------------------------------------


def _stamp(cmd: list[str], files: list[Path]) -> str:
    h = hashlib.sha256("\0".join(cmd).encode())
    for f in files:
        h.update(f.read_bytes())
    return h.hexdigest()


def dut_wrapper(variant: Variant, spec: Spec, gate: bool = False) -> str:
    """Verilog of ``ts_batch_dut``, the batch testbench's DUT: ``variant``'s top with
    its parameters at ``spec``, or (``gate``) its synthesised netlist, which has none."""
    in_w = variant.in_components * spec.width + variant.flag_bits
    out_w = 3 * spec.width
    if gate:
        params = ""
    else:
        items = [f"        .{k}({v})" for k, v in hdl_params(variant, spec).items()]
        params = " #(\n" + ",\n".join(items) + "\n    )"
    return f"""`timescale 1ns / 1ps
`default_nettype none
// ts_batch_dut: generated by tanspace/rtl.py for {variant.name} at {spec.tag}{" (gate-level netlist)" if gate else ""}.
module ts_batch_dut (
    input  wire             clk,
    input  wire             rst,
    input  wire             in_valid,
    output wire             in_ready,
    input  wire [{in_w - 1}:0] in_data,
    output wire             out_valid,
    input  wire             out_ready,
    output wire [{out_w - 1}:0] out_data
);
    {variant.top}{params} dut (
        .clk      (clk),
        .rst      (rst),
        .in_valid (in_valid),
        .in_ready (in_ready),
        .in_data  (in_data),
        .out_valid(out_valid),
        .out_ready(out_ready),
        .out_data (out_data)
    );
endmodule

`default_nettype wire
"""


def build_batch(variant: Variant, spec: Spec, sim: str, netlist: Path | None = None) -> tuple[list[str], float]:
    """Compile the batch testbench (if its inputs changed); return (run command, seconds).
    With ``netlist`` (a Yosys ``write_verilog`` of ``variant`` at ``spec``), the DUT is
    that gate-level netlist, simulated with the ECP5 cell models (tanspace.gate).
    The seconds include any wait for another process building the same folder."""
    use(sim)
    bdir = build_dir(sim, variant, spec, "gate" if netlist else "batch")
    bdir.mkdir(parents=True, exist_ok=True)
    _, inc_dir = generated(spec)
    wrapper = bdir / "ts_batch_dut.v"
    text = dut_wrapper(variant, spec, gate=netlist is not None)
    if not wrapper.exists() or wrapper.read_text() != text:
        write_atomic(wrapper, text)
    params = {
        "IN_W": variant.in_components * spec.width + variant.flag_bits,
        "OUT_W": 3 * spec.width,
        "MAX_VECTORS": MAX_VECTORS,
    }
    if netlist is None:
        sources = [HDL / f for f in variant.sources]
        includes = [f"-I{inc_dir}", f"-I{HDL}"]
    else:
        from .gate import cell_models, yosys_share

        sources = [netlist, *cell_models()]
        includes = [f"-I{yosys_share()}"]
    sources += [wrapper, BATCH_TB]
    if sim == "icarus":
        exe = bdir / "sim.vvp"
        cmd = ["iverilog", "-g2012", "-o", str(exe), "-s", "ts_batch_tb", *includes]
        cmd += [f"-Pts_batch_tb.{k}={v}" for k, v in params.items()] + [str(s) for s in sources]
        run = ["vvp", "-n", str(exe)]
        env = None
    else:
        exe = bdir / "sim"
        cmd = [
            "verilator",
            "--binary",
            "--timing",
            "-j",
            "2",
            "-Wno-fatal",
            "-Wno-lint",
            "-Wno-style",
            *(["-Wno-SPECIFYIGN", "-Wno-MODDUP", "-Wno-MULTIDRIVEN"] if netlist else []),
            "-O3",
            "--x-assign",
            "fast",
            "--x-initial",
            "fast",
            "--noassert",
            "-CFLAGS",
            # a netlist is simulated for correctness, on few vectors: unoptimised C++ compiles
            # in a third of the time (Verilator's own -O3 keeps the C++ small)
            "-std=c++20 -O0" if netlist else "-std=c++20 -O2",
            "--top-module",
            "ts_batch_tb",
            "-Mdir",
            str(bdir / "obj"),
            "-o",
            str(exe),
            *includes,
        ]
        cmd += [f"-G{k}={v}" for k, v in params.items()] + [str(s) for s in sources]
        run = [str(exe)]
        env = verilator_env()
    stamp = bdir / "stamp"
    key = _stamp(cmd, [*sources, *rom_files(variant, spec)])
    t0 = time.perf_counter()
    with build_lock(bdir):
        if not (exe.exists() and stamp.exists() and stamp.read_text() == key):
            stamp.unlink(missing_ok=True)
            res = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=bdir)
            if res.returncode != 0:
                tail = "\n".join((res.stdout + res.stderr).strip().splitlines()[-20:])
                raise RtlCheckFailed(f"building the {sim} batch testbench for {variant.name} failed:\n{tail}")
            stamp.write_text(key)
    return run, time.perf_counter() - t0


# ---- running ---------------------------------------------------------------------

_LINE = re.compile(rb"BATCH in=(\d+) out=(\d+) extra=(\d+) cycles=(\d+) first_in=(-?\d+) first_out=(-?\d+)")


@dataclass
class _Run:
    start: int
    outputs: np.ndarray
    cycles: int
    seconds: float
    latency: int


def _run_chunk(
    run_cmd,
    env,
    work: Path,
    tag: str,
    start: int,
    part: np.ndarray,
    flags: np.ndarray | None,
    variant: Variant,
    sim: str,
    width: int,
    plusargs: list[str],
) -> _Run:
    stim, out = work / f"{tag}_{start}.in.hex", work / f"{tag}_{start}.out.hex"
    stim.write_bytes(encode_hex(part, width, flags))
    t0 = time.perf_counter()
    res = subprocess.run(
        [*run_cmd, f"+stim={stim}", f"+out={out}", f"+n={len(part)}", *plusargs], capture_output=True, env=env
    )
    seconds = time.perf_counter() - t0
    found = _LINE.search(res.stdout)
    try:
        if not found:
            tail = (res.stdout + res.stderr).decode(errors="replace").strip().splitlines()[-10:]
            raise RtlCheckFailed(f"{sim} batch run of {variant.name} ended without a result line:\n" + "\n".join(tail))
        n_in, n_out, extra, n_cyc, f_in, f_out = (int(x) for x in found.groups())
        got = decode_hex(out.read_bytes(), 3, width) if n_out else np.zeros((0, 3), np.int64)
    finally:
        stim.unlink(missing_ok=True)
        out.unlink(missing_ok=True)
    if n_out != len(part) or extra or len(got) != n_out:
        lost = f"{len(part) - n_out} missing from row {start + n_out}" if n_out < len(part) else "duplicates"
        raise RtlCheckFailed(
            f"{variant.name} on {sim}: {len(part)} vectors in (rows {start}..{start + len(part) - 1}), "
            f"{n_in} accepted, {n_out} outputs, {extra} extra: {lost}"
        )
    return _Run(start, got, n_cyc, seconds, f_out - f_in)


def run_batch(
    blocks: list[np.ndarray],
    variant: Variant,
    spec: Spec,
    sim: str = "verilator",
    gap: int = 0,
    backpressure: int = 0,
    seed: int = 1,
    check: bool = True,
    log=None,
    chunk: int | None = None,
    progress=None,
    jobs: int = 2,
    netlist: Path | None = None,
) -> BatchResult:
    """Push rows through the RTL of ``variant``; with ``check``, raise
    :class:`RtlCheckFailed` on any mismatch with the model or any lost output.

    ``blocks`` are the (M, 3) sQ1.FI operand blocks ([A, N] or [A, T, B, N]);
    ``gap`` and ``backpressure`` are percentages of idle input / stalled output cycles.
    ``chunk`` vectors go through each simulator run (default: the rows split over
    ``jobs`` runs, at least 64k each), ``jobs`` runs at a time; ``progress(n)`` is
    called as each run ends. With ``netlist`` the DUT is that gate-level netlist.
    """
    from concurrent.futures import ThreadPoolExecutor

    comps = [b for b in blocks if b.shape[1] == 3]
    flags = np.concatenate([b for b in blocks if b.shape[1] == 1], axis=1)[:, 0] if variant.flag_bits else None
    rows_q = np.concatenate(comps, axis=1)
    m = len(rows_q)
    if chunk is None:
        chunk = max(1 << 16, -(-m // max(1, jobs)))
    chunk = max(1, min(chunk, MAX_VECTORS))
    run_cmd, build_s = build_batch(variant, spec, sim, netlist)
    work = BUILD / "sim" / "runs"
    work.mkdir(parents=True, exist_ok=True)
    tag = f"{sim}_{variant.name}_{spec.tag}_{os.getpid()}_{time.time_ns()}"
    env = verilator_env() if sim == "verilator" else None
    plusargs = [f"+gap={gap}", f"+bp={backpressure}", f"+seed={seed}"]
    t0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        futures = [
            pool.submit(
                _run_chunk,
                run_cmd,
                env,
                work,
                tag,
                start,
                rows_q[start : start + chunk],
                None if flags is None else flags[start : start + chunk],
                variant,
                sim,
                spec.width,
                plusargs,
            )
            for start in range(0, m, chunk)
        ]
        runs = []
        for fut in futures:
            runs.append(fut.result())
            if progress:
                progress(len(runs[-1].outputs))
    wall = time.perf_counter() - t0
    outputs = np.concatenate([r.outputs for r in runs]) if runs else np.zeros((0, 3), np.int64)
    cycles = sum(r.cycles for r in runs)
    latency = runs[0].latency if runs else -1
    if check:
        expect = model_outputs(blocks, variant, spec)
        bad = np.flatnonzero((outputs != expect).any(1))
        if bad.size:
            i = int(bad[0])
            raise RtlCheckFailed(
                f"{variant.name} on {sim}: {bad.size} of {m} outputs differ from the model; first at row {i}: "
                f"inputs {rows_q[i].tolist()}, RTL {outputs[i].tolist()}, model {expect[i].tolist()}"
            )
    if log:
        log(
            f"RTL {variant.name} on {sim}: {m} vectors, {cycles} cycles, {wall:.2f} s on the batch path"
            + (f", built in {build_s:.1f} s" if build_s > 1 else "")
        )
    return BatchResult(outputs, cycles, wall, build_s, latency)
