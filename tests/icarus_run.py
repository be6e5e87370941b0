"""Compile and run a small Verilog testbench with Icarus, for the block tests."""

from __future__ import annotations

import subprocess
from pathlib import Path


def icarus(tmp: Path, files: list[Path], top: str = "tb", includes: tuple[Path, ...] = ()) -> str:
    """Compile ``files`` with ``top`` as the root (and ``includes`` as -I folders) into
    ``tmp``, run it there; return what it printed. Either step failing raises."""
    exe = tmp / "sim.vvp"
    cmd = ["iverilog", "-g2012", "-o", str(exe), "-s", top, *[f"-I{d}" for d in includes], *[str(f) for f in files]]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return subprocess.run(["vvp", "-n", str(exe)], check=True, capture_output=True, text=True, cwd=tmp).stdout
