"""``make lint``: Verilator ``--lint-only -Wall`` on every datapath at every
regression format set and at the wide format (its split products), behind its
AXI4-Stream face (hdl/ts_axis.v, with and without sideband), and on its ECP5
synthesis path (``TS_ECP5``: the instantiated MULT18X18D and DP16KD) at the default
and the wide one (a gate: any warning fails), then ruff on the Python.

Waivers live in the sources, each next to the reason it is safe; the ECP5 path's
few (the primitives' models, and the ROM port B outputs ts_rom leaves open) in tanspace/synth/models/lint.vlt.
A clean lint is kept by the key of its inputs (lint_key) and not run again while they stay.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import shutil
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from tanspace import procs
from tanspace.model.spec import DEFAULT, NAMED, WIDE
from tanspace.registry import DESIGNS, Sideband
from tanspace.sim.build import AXIS_TOP, BUILD, HDL, ROOT, axis_params, generated, hdl_params
from tanspace.sim.toolchain import ToolchainError, use_verilator, verilator_env
from tanspace.synth.gate import ECP5_MODELS as ECP5

Lint = tuple[list[str], str, str]  # a Verilator command, what it lints, at which form


def rtl_lints() -> list[Lint]:
    """Every core at every regression format set and the wide one, then its ECP5 path."""
    forms = {**NAMED, "wide": WIDE}
    runs = [(v, name, spec, False) for v in DESIGNS.values() for name, spec in forms.items()]
    ecp5_forms = {"default": DEFAULT, "wide": WIDE}
    runs += [(v, f"ecp5 {name}", spec, True) for v in DESIGNS.values() for name, spec in ecp5_forms.items()]
    lints = []
    for variant, name, spec, ecp5 in runs:
        _, inc_dir = generated(spec)
        cmd = ["verilator", "--lint-only", "-Wall", f"-I{inc_dir}", f"-I{HDL}", "--top-module", variant.top]
        if ecp5:
            cmd += ["-DTS_ECP5", str(ECP5 / "lint.vlt"), str(ECP5 / "MULT18X18D.v"), str(ECP5 / "DP16KD.v")]
        cmd += [f"-G{k}={v}" for k, v in hdl_params(variant, spec).items()] + [str(HDL / f) for f in variant.sources]
        lints.append((cmd, variant.top, name))
    # the AXI4-Stream face around each core, with every sideband signal and with none
    _, inc_dir = generated(DEFAULT)
    for variant in DESIGNS.values():
        for sideband in (Sideband(user=2, last=True, id=3, dest=2), Sideband()):
            cmd = ["verilator", "--lint-only", "-Wall", f"-I{inc_dir}", f"-I{HDL}", "--top-module", AXIS_TOP]
            cmd += [f"-G{k}={v}" for k, v in axis_params(variant, DEFAULT, sideband).items()]
            cmd += [str(HDL / f) for f in (*variant.sources, f"{AXIS_TOP}.v")]
            lints.append((cmd, AXIS_TOP, f"{variant.name} sb{sideband.width}"))
    return lints


def _lint_core(lint: Lint) -> str:
    """The core a lint is of: its top module, or for the AXI face and the batch testbench
    the core named in its form (``pipe sb8``, ``pipe/axis``)."""
    _, what, form = lint
    return what if what not in (AXIS_TOP, "ts_batch_tb") else re.split(r"[ /]", form)[0]


def batch_lints() -> list[Lint]:
    """The batch testbench (tanspace/sim/ts_batch_tb.v) with each core's generated
    wrapper, at the default formats."""
    from tanspace.sim.batch import BATCH_TB, FACES, MAX_VECTORS, dut_wrapper

    spec = DEFAULT
    _, inc_dir = generated(spec)
    lints = []
    for variant, face in ((v, f) for v in DESIGNS.values() for f in FACES):
        wrapper = BUILD / "lint" / variant.name / face / "ts_batch_dut.v"
        wrapper.parent.mkdir(parents=True, exist_ok=True)
        wrapper.write_text(dut_wrapper(variant, spec, face=face))
        # as batch.py builds it: the Verilator branch, its clock from the C++ harness, no --timing
        cmd = ["verilator", "--lint-only", "-Wall", "--no-timing", f"-I{inc_dir}", f"-I{HDL}"]
        widths = {"IN_W": variant.in_width(spec), "OUT_W": variant.out_width(spec), "MAX_VECTORS": MAX_VECTORS}
        cmd += ["--top-module", "ts_batch_tb", *(f"-G{k}={v}" for k, v in widths.items())]
        sources = [*variant.sources, f"{AXIS_TOP}.v"] if face == "axis" else variant.sources
        cmd += [str(HDL / f) for f in sources] + [str(wrapper), str(BATCH_TB)]
        lints.append((cmd, "ts_batch_tb", f"{variant.name}/{face}"))
    return lints


#: where a clean lint leaves its key (lint_key): the same lint is clean again
KEPT = BUILD / "lint" / "kept"


def lint_key(cmd: list[str], tool: str) -> str:
    """A lint's identity: its command, ``tool`` (the Verilator it runs, as its --version
    names it, and where), and the bytes of every file it names and of every file in the
    folders it includes from (-I), since Verilator may read any of them."""
    h = hashlib.sha256("\0".join([tool, *cmd]).encode())
    for arg in cmd:
        folder = Path(arg[2:]) if arg.startswith("-I") else None
        files = sorted(f for f in folder.iterdir() if f.is_file()) if folder and folder.is_dir() else []
        if folder is None and not arg.startswith("-") and Path(arg).is_file():
            files = [Path(arg)]
        for f in files:
            h.update(f"\0{f}\0".encode())
            h.update(f.read_bytes())
    return h.hexdigest()


def lint_rtl(only: set[str] | None = None, kept: Path | None = None) -> int:
    """Run every lint (with ``only``, those of the cores named in it), as many at once as
    there are CPUs (each Verilator lint is one process on one core); print each verdict,
    in order; return how many failed. A lint whose inputs (lint_key) are those of a clean
    run is clean without running again, as ruff keeps its own verdicts per file; ``kept``:
    where those keys live (default KEPT). A failing lint always runs."""
    env = verilator_env()
    kept = KEPT if kept is None else kept
    lints = rtl_lints() + batch_lints()
    if only is not None:
        keep = set(only) | {DESIGNS[n].top for n in only}
        lints = [ln for ln in lints if _lint_core(ln) in keep]
    version = procs.run(["verilator", "--version"], text=True, env=env).stdout.strip()
    tool = f"{version} at {shutil.which('verilator', path=env.get('PATH'))}"

    def run(lint: Lint) -> tuple[Lint, list[str], bool, bool]:
        key = lint_key(lint[0], tool)
        if (kept / key).is_file():
            return lint, [], True, True
        res = procs.run(lint[0], text=True, env=env)  # in a pool: an interrupt kills it
        out = [ln for ln in (res.stdout + res.stderr).splitlines() if ln.startswith("%")]
        ok = res.returncode == 0 and not out
        if ok:
            kept.mkdir(parents=True, exist_ok=True)
            (kept / key).touch()
        return lint, out, ok, False

    failures = 0
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        for (_, what, form), out, ok, unchanged in pool.map(run, lints):
            verdict = "clean (inputs as at a clean run)" if unchanged else ("clean" if ok else "FAILED")
            print(f"lint {what:14s} {form:20s} {verdict}", flush=True)
            if not ok:
                print("\n".join(out[:40]))
            failures += not ok
    return failures


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """Verilator --lint-only -Wall over every core and format, then ruff."""
    ap.add_argument(
        "--variant", action="append", choices=list(DESIGNS), help="lint only this core's HDL (repeatable; default all)"
    )
    ap.add_argument("--ruff-only", action="store_true", help="no HDL: ruff alone (make check, when no core changed)")


def run(args: argparse.Namespace) -> int:
    failures = 0
    if not args.ruff_only:
        try:
            use_verilator()
        except ToolchainError as exc:
            print(f"lint: error: {exc}", file=sys.stderr)
            return 2
        failures = lint_rtl(set(args.variant) if args.variant else None)
    ruff = subprocess.run(
        [sys.executable, "-m", "ruff", "check", "model", "tanspace", "tb", "tests", "bench", "scripts"], cwd=ROOT
    )
    fmt = ruff.returncode
    print("ruff", "clean" if fmt == 0 else "FAILED")
    return 1 if failures or fmt else 0
