"""``tanspace vectors``: push a file of vectors through a model or the RTL.

IN is a ``.npy`` float64 array of shape (M, 6) (``Ax Ay Az Nx Ny Nz``; the
``tbn`` variant also takes (M, 12) with T and B, the robust variants (M, 7)
with the polar-axis bit, 0 for y or 1 for z). OUT is float64 (M, 3): A'
dequantised from sQ1.FI. ``--raw`` also writes the int64 words to
``OUT`` with the suffix ``.raw.npy``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from tanspace.cli.common import core_of, face_arg, log, spec_arg
from tanspace.inputs import InputError, writable_target
from tanspace.model.fixed import RangeError, dequantize
from tanspace.model.spec import DEFAULT, SPEC_HELP, Spec
from tanspace.registry import CORES, Design, role, variant_help


def check_paths(in_path: Path, out_path: Path) -> None:
    """OUT is a .npy file other than IN, in a folder that can be written."""
    if out_path.suffix != ".npy":
        raise InputError(f"OUT {out_path}: expected a file name ending in .npy (NumPy adds it otherwise)")
    if in_path.exists() and out_path.exists() and in_path.resolve() == out_path.resolve():
        raise InputError(f"OUT {out_path}: is the input file; give another name")
    writable_target(out_path, "OUT")


def load_rows(path: Path, variant: Design) -> np.ndarray:
    """Load and check IN; raise :class:`InputError` with a one-line message."""
    try:
        with open(path, "rb") as fh:
            magic = fh.read(6)
    except FileNotFoundError:
        raise InputError(f"{path}: no such file") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    if magic != b"\x93NUMPY":
        raise InputError(f"{path}: not a NumPy .npy file (no .npy header)")
    _check_header(path)
    try:
        arr = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as exc:
        raise InputError(f"{path}: not a NumPy .npy array ({exc})") from None
    if not isinstance(arr, np.ndarray) or arr.dtype.kind != "f":
        raise InputError(f"{path}: dtype {arr.dtype}: expected float64 values")
    widths = variant.row_widths()
    if arr.ndim != 2 or arr.shape[1] not in widths:
        want = " or ".join(f"(M, {w})" for w in widths)
        raise InputError(f"{path}: shape {arr.shape}: expected {want} for variant {variant.name}")
    return arr.astype(np.float64, copy=False)


def _check_header(path: Path) -> None:
    """The header's shape must fit the file's size: a header claiming more rows than
    the file holds is refused before anything is allocated."""
    try:
        with open(path, "rb") as fh:
            version = np.lib.format.read_magic(fh)
            read = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}
            if version not in read:
                raise ValueError(f".npy format version {version[0]}.{version[1]}: expected 1.0 or 2.0")
            shape, _, dtype = read[version](fh)
            offset = fh.tell()
    except (ValueError, OSError) as exc:
        raise InputError(f"{path}: not a NumPy .npy array ({exc})") from None
    need = int(np.prod(shape, dtype=object)) * dtype.itemsize
    have = path.stat().st_size - offset
    if need != have:
        raise InputError(f"{path}: header says shape {shape} ({need:,} bytes of data) but the file holds {have:,}")


def run_vectors(
    in_path: Path,
    out_path: Path,
    variant: Design,
    spec: Spec,
    engine: str,
    raw: bool = False,
    sim: str = "verilator",
    log=print,
    face: str = "core",
) -> dict[str, float]:
    """Run IN through ``engine`` (``model`` or ``rtl``; ``face``: the RTL's ports, its own or
    its AXI4-Stream face), write OUT; return timings."""
    check_paths(in_path, out_path)
    rows = load_rows(in_path, variant)
    try:
        vectors = variant.vectors_from_rows(rows, spec, what=str(in_path))
    except RangeError as exc:
        raise InputError(str(exc)) from None
    except ValueError as exc:
        raise InputError(str(exc) if str(exc).startswith(str(in_path)) else f"{in_path}: {exc}") from None
    t0 = time.perf_counter()
    if engine == "model":
        out_q = variant.outputs(vectors, spec)
        stats = {"vectors": len(rows), "seconds": time.perf_counter() - t0}
    elif engine == "rtl":
        from tanspace.progress import Progress
        from tanspace.sim.batch import BatchSim

        batch = BatchSim(variant, spec, sim, log=log, face=face)
        bar = Progress(f"{len(rows):,} vectors through {variant.name} on {sim}", len(rows))
        # runs of at most 256k vectors, so the bar moves (a run costs about 0.1 s to start)
        result = batch.run(vectors, chunk=1 << 18, progress=bar.advance, log=log)
        bar.close()
        out_q = result.outputs
        stats = {"vectors": len(rows), "seconds": result.sim_seconds, "cycles": result.cycles}
    else:
        raise InputError(f"engine {engine!r}: expected model or rtl")
    out_path.parent.mkdir(parents=True, exist_ok=True)
    np.save(out_path, dequantize(out_q, spec.frac_bits))
    if raw:
        np.save(raw_path(out_path), out_q)
    return stats


def raw_path(out_path: Path) -> Path:
    name = out_path.name[:-4] if out_path.name.endswith(".npy") else out_path.name
    return out_path.with_name(name + ".raw.npy")


VECTORS_SIM = "verilator"  # `tanspace vectors --engine rtl`'s simulator: the batch path's fast one


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("input", type=Path, help="IN.npy, float64 (M, 6): Ax Ay Az Nx Ny Nz")
    p.add_argument("output", type=Path, help="OUT.npy, float64 (M, 3): A'")
    p.add_argument(
        "--engine", choices=("model", "rtl"), default="model", help="the bit-exact model or the RTL (default model)"
    )
    p.add_argument("--variant", choices=CORES, default=role("as_drawn").name, help=variant_help(role("as_drawn").name))
    p.add_argument("--sim", choices=("icarus", "verilator"), help=f"with --engine rtl (default {VECTORS_SIM})")
    face_arg(p, "with --engine rtl: ")
    p.add_argument("--spec", type=spec_arg, default=DEFAULT, help=SPEC_HELP)
    p.add_argument("--raw", action="store_true", help="also write the integer outputs (OUT.raw.npy)")


def run(args: argparse.Namespace) -> int:
    variant = core_of(args)
    if args.sim is not None and args.engine != "rtl":
        raise InputError(f"--sim {args.sim} needs --engine rtl (the model runs in NumPy)")
    if args.face != "core" and args.engine != "rtl":
        raise InputError(f"--face {args.face} needs --engine rtl (the model has no ports)")
    sim = args.sim or VECTORS_SIM
    stats = run_vectors(
        args.input, args.output, variant, args.spec, args.engine, raw=args.raw, sim=sim, log=log, face=args.face
    )
    rate = stats["vectors"] / stats["seconds"] if stats["seconds"] > 0 else float("inf")
    log(
        f"{stats['vectors']} vectors through {args.engine} ({variant.name}, {args.spec.tag}"
        + (f", {sim}" if args.engine == "rtl" else "")
        + f") in {stats['seconds']:.3f} s: {rate:,.0f} vectors/s -> {args.output}"
    )
    if args.raw:
        log(f"raw sQ1.{args.spec.frac_bits} words -> {raw_path(args.output)}")
    return 0
