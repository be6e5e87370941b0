"""The generated files, and their one writer: the ROM images of a format set and the
Verilog include of the RTL's defaults (build/rom/, build/gen/tanspace_spec.vh; never
committed). ``make`` runs :func:`main`; every tool that needs them calls
:func:`generated`, which rewrites a file only when its content changes.
"""

from __future__ import annotations

import sys
from pathlib import Path

from tanspace.exits import guarded
from tanspace.model.rom import write_atomic, write_roms
from tanspace.model.spec import DEFAULT, NAMED, Spec, verilog_defines
from tanspace.registry import limit_defines

ROOT = Path(__file__).resolve().parents[2]
HDL = ROOT / "hdl"
BUILD = ROOT / "build"


def generated(spec: Spec) -> tuple[dict[str, Path], Path]:
    """Write (if changed) the ROM images of ``spec`` and the defaults include;
    return the images (keys ``ar``, ``rsqrt``, ``rsqrt_robust``) and the include folder."""
    roms = write_roms(spec, BUILD / "rom")
    inc_dir = BUILD / "gen"
    inc_dir.mkdir(parents=True, exist_ok=True)
    inc = inc_dir / "tanspace_spec.vh"
    # the include holds the *default* parameter values; other specs override them
    d = write_roms(DEFAULT, BUILD / "rom")
    text = verilog_defines(DEFAULT, str(d["ar"]), str(d["rsqrt"]), str(d["rsqrt_robust"]), limit_defines())
    if not inc.exists() or inc.read_text() != text:
        write_atomic(inc, text)
    return roms, inc_dir


def main() -> int:
    """Write the images of every named format set and the include."""
    for spec in NAMED.values():
        generated(spec)
    print(BUILD / "gen" / "tanspace_spec.vh", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("make roms", main))
