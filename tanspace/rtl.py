"""The batch path: vectors through the RTL without Python per vector.

A stimulus file (``$readmemh``) is played by tb/batch/ts_batch_tb.v, the outputs
are dumped with ``$writememh`` and checked once, in NumPy, against the bit-exact
model. Used by ``tanspace vectors --engine rtl``, the renders and the sweep.
Builds are cached per (simulator, variant, format set) under build/sim/.
"""

from __future__ import annotations

import hashlib
import re
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .model.fixed import from_unsigned, to_unsigned
from .model.spec import Spec
from .simbuild import BUILD, HDL, TB, build_dir, generated, hdl_params
from .toolchain import use, verilator_env
from .variants import Variant, model_outputs

BATCH_TB = TB / "batch" / "ts_batch_tb.v"
MAX_VECTORS = 1 << 20  # per simulator run; larger inputs are split
_HEX = np.frombuffer(b"0123456789abcdef", dtype=np.uint8)


class RtlCheckFailed(RuntimeError):
    """The RTL disagreed with the model, or outputs went missing."""


@dataclass
class BatchResult:
    outputs: np.ndarray  # int64 (M, 3) sQ1.FI
    cycles: int  # clock cycles from reset release to the last output, summed over runs
    sim_seconds: float  # wall time of the simulator runs, file I/O included
    build_seconds: float
    latency: int  # cycles from the first acceptance to the first output (first run)


# ---- $readmemh / $writememh words ------------------------------------------------


def encode_hex(comps_q: np.ndarray, width: int) -> bytes:
    """Rows of signed components to one hex word per line, component 0 in the low bits."""
    comps_q = np.asarray(comps_q, dtype=np.int64)
    m, k = comps_q.shape
    total = k * width
    nhex = (total + 3) // 4
    out = []
    for lo in range(0, m, 1 << 17):
        u = to_unsigned(comps_q[lo : lo + (1 << 17)], width).astype(np.uint64)
        bits = ((u[:, :, None] >> np.arange(width, dtype=np.uint64)) & 1).astype(np.uint8)
        bits = bits.reshape(len(u), total)[:, ::-1]  # MSB first
        bits = np.pad(bits, ((0, 0), (nhex * 4 - total, 0)))
        nib = bits.reshape(len(u), nhex, 4) @ np.array([8, 4, 2, 1], dtype=np.uint8)
        chars = _HEX[nib]
        out.append(np.concatenate([chars, np.full((len(u), 1), ord("\n"), np.uint8)], axis=1).tobytes())
    return b"".join(out)


def decode_hex(text: bytes, count: int, width: int) -> np.ndarray:
    """Inverse of :func:`encode_hex` for ``count`` components per word; comment and
    address lines of ``$writememh`` are skipped."""
    lines = [ln.strip() for ln in text.split(b"\n")]
    lines = [ln for ln in lines if ln and not ln.startswith((b"//", b"@"))]
    if not lines:
        return np.zeros((0, count), dtype=np.int64)
    total = count * width
    nhex = (total + 3) // 4
    lines = [ln.rjust(nhex, b"0")[-nhex:] for ln in lines]
    chars = np.frombuffer(b"".join(lines), dtype=np.uint8).reshape(len(lines), nhex)
    if not np.isin(chars, np.frombuffer(b"0123456789abcdefABCDEF", np.uint8)).all():
        raise RtlCheckFailed("RTL output holds X or Z bits (non-hex digits in the dump)")
    val = np.where(chars <= ord("9"), chars - ord("0"), (chars | 0x20) - ord("a") + 10).astype(np.uint8)
    bits = ((val[:, :, None] >> np.array([3, 2, 1, 0], dtype=np.uint8)) & 1).reshape(len(lines), nhex * 4)
    bits = bits[:, ::-1][:, :total]  # LSB first
    comps = bits.reshape(len(lines), count, width).astype(np.int64) @ (np.int64(1) << np.arange(width))
    return from_unsigned(comps, width)


# ---- building ------------------------------------------------------------------


def _stamp(cmd: list[str], files: list[Path]) -> str:
    h = hashlib.sha256("\0".join(cmd).encode())
    for f in files:
        h.update(f.read_bytes())
    return h.hexdigest()


def build_batch(variant: Variant, spec: Spec, sim: str) -> tuple[list[str], float]:
    """Compile the batch testbench (if its inputs changed); return (run command, seconds)."""
    use(sim)
    bdir = build_dir(sim, variant, spec, "batch")
    bdir.mkdir(parents=True, exist_ok=True)
    _, _, inc_dir = generated(spec)
    params = dict(hdl_params(variant, spec))
    params["IN_COMPONENTS"] = variant.in_components
    params["MAX_VECTORS"] = MAX_VECTORS
    if variant.family == "f9":
        params.pop("RSQRT_ADDR_BITS", None)
        params.pop("RSQRT_FILE", None)
    sources = [HDL / f for f in variant.sources] + [BATCH_TB]
    defines = [f"-DTS_DUT={variant.top}", f"-DTS_FAMILY_{variant.family.upper()}"]
    includes = [f"-I{inc_dir}", f"-I{HDL}"]
    if sim == "icarus":
        exe = bdir / "sim.vvp"
        cmd = ["iverilog", "-g2012", "-o", str(exe), "-s", "ts_batch_tb", *defines, *includes]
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
            "-O3",
            "--x-assign",
            "fast",
            "--x-initial",
            "fast",
            "--noassert",
            "-CFLAGS",
            "-std=c++20 -O2",
            "--top-module",
            "ts_batch_tb",
            "-Mdir",
            str(bdir / "obj"),
            "-o",
            str(exe),
            *defines,
            *includes,
        ]
        cmd += [f"-G{k}={v}" for k, v in params.items()] + [str(s) for s in sources]
        run = [str(exe)]
        env = verilator_env()
    stamp = bdir / "stamp"
    key = _stamp(cmd, [*sources, *_rom_files(params)])
    t0 = time.perf_counter()
    if not (exe.exists() and stamp.exists() and stamp.read_text() == key):
        res = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=bdir)
        if res.returncode != 0:
            tail = "\n".join((res.stdout + res.stderr).strip().splitlines()[-20:])
            raise RtlCheckFailed(f"building the {sim} batch testbench for {variant.name} failed:\n{tail}")
        stamp.write_text(key)
    return run, time.perf_counter() - t0


def _rom_files(params: dict[str, object]) -> list[Path]:
    return [Path(str(v).strip('"')) for k, v in params.items() if k.endswith("_FILE")]


# ---- running ---------------------------------------------------------------------

_LINE = re.compile(rb"BATCH in=(\d+) out=(\d+) extra=(\d+) cycles=(\d+) first_in=(-?\d+) first_out=(-?\d+)")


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
) -> BatchResult:
    """Push rows through the RTL of ``variant``; with ``check``, raise
    :class:`RtlCheckFailed` on any mismatch with the model or any lost output.

    ``blocks`` are the (M, 3) sQ1.FI operand blocks ([A, N] or [A, T, B, N]);
    ``gap`` and ``backpressure`` are percentages of idle input / stalled output cycles.
    """
    rows_q = np.concatenate(blocks, axis=1)
    m = len(rows_q)
    run_cmd, build_s = build_batch(variant, spec, sim)
    work = BUILD / "sim" / "runs"
    work.mkdir(parents=True, exist_ok=True)
    tag = f"{sim}_{variant.name}_{spec.tag}_{time.time_ns()}"
    outs, cycles, sim_s, latency = [], 0, 0.0, -1
    env = verilator_env() if sim == "verilator" else None
    for start in range(0, m, MAX_VECTORS):
        chunk = rows_q[start : start + MAX_VECTORS]
        stim, out = work / f"{tag}_{start}.in.hex", work / f"{tag}_{start}.out.hex"
        stim.write_bytes(encode_hex(chunk, spec.width))
        t0 = time.perf_counter()
        res = subprocess.run(
            [
                *run_cmd,
                f"+stim={stim}",
                f"+out={out}",
                f"+n={len(chunk)}",
                f"+gap={gap}",
                f"+bp={backpressure}",
                f"+seed={seed}",
            ],
            capture_output=True,
            env=env,
        )
        sim_s += time.perf_counter() - t0
        found = _LINE.search(res.stdout)
        if not found:
            tail = (res.stdout + res.stderr).decode(errors="replace").strip().splitlines()[-10:]
            raise RtlCheckFailed(f"{sim} batch run of {variant.name} ended without a result line:\n" + "\n".join(tail))
        n_in, n_out, extra, n_cyc, f_in, f_out = (int(x) for x in found.groups())
        got = decode_hex(out.read_bytes(), 3, spec.width) if n_out else np.zeros((0, 3), np.int64)
        stim.unlink(missing_ok=True)
        out.unlink(missing_ok=True)
        if n_out != len(chunk) or extra or len(got) != n_out:
            raise RtlCheckFailed(
                f"{variant.name} on {sim}: {len(chunk)} vectors in (rows {start}..{start + len(chunk) - 1}), "
                f"{n_in} accepted, {n_out} outputs, {extra} extra: "
                + (f"{len(chunk) - n_out} missing from row {start + n_out}" if n_out < len(chunk) else "duplicates")
            )
        outs.append(got)
        cycles += n_cyc
        if latency < 0:
            latency = f_out - f_in
    outputs = np.concatenate(outs) if outs else np.zeros((0, 3), np.int64)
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
            f"RTL {variant.name} on {sim}: {m} vectors, {cycles} cycles, {sim_s:.2f} s in the simulator"
            + (f", built in {build_s:.1f} s" if build_s > 1 else "")
        )
    return BatchResult(outputs, cycles, sim_s, build_s, latency)
