"""Peak memory and speed of whole renders against the map's size.

For each size N, writes an N x N 8-bit normal map (the built-in bricks, tiled),
runs ``tanspace render --scene wall --variant pipe --sim verilator`` on it in a
child process, and prints the child's peak RSS (from wait4) and the render's
pixels/s (its stats.json). The wall renders one pixel per texel, so N x N pixels
go through the RTL, two vectors each.

    python bench/render_memory.py              # 1024, 4096, 8192
    python bench/render_memory.py --sizes 1024 2048
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

from tanspace.exits import guarded
from tanspace.maps import default_map
from tanspace.registry import role


def map_png(path: Path, n: int) -> None:
    """An n x n 8-bit RGB normal map: the 256 x 256 bricks, tiled."""
    tile = np.rint((default_map(256, 256) + 1.0) * 127.5).astype(np.uint8)
    reps = -(-n // 256)
    Image.fromarray(np.tile(tile, (reps, reps, 1))[:n, :n]).save(path, compress_level=1)


def child(cmd: list[str], what: str) -> tuple[float, float]:
    """(wall seconds, peak RSS MB, from wait4) of a command run to completion; exits,
    naming ``what``, if it fails."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{what} failed:\n{err[-2000:]}")
    return wall, usage.ru_maxrss / 1024  # Linux: KiB


def run(n: int, work: Path, sim: str) -> dict[str, float]:
    png = work / f"map{n}.png"
    map_png(png, n)
    cmd = [sys.executable, "-m", "tanspace.cli", "render", "--normal-map", str(png), "--scene", "wall"]
    cmd += ["--variant", role("formula9").name, "--sim", sim, "--out", str(work), "--name", f"r{n}"]
    wall, rss = child(cmd, f"render of {n} x {n}")
    stats = json.loads((work / f"r{n}" / "wall" / "stats.json").read_text())
    return {
        "n": n,
        "pixels": stats["pixels"],
        "peak_rss_mb": rss,
        "wall_s": wall,
        "render_pixels_per_s": stats["pixels_per_s"],
        "mismatches": stats["mismatches"],
    }


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1024, 4096, 8192])
    ap.add_argument("--sim", default="verilator", choices=("icarus", "verilator"))
    args = ap.parse_args()
    print("| map | pixels | peak RSS MB | bytes per pixel | wall s (process) | render pixels/s | mismatches |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory(prefix="tanspace-bench-") as tmp:
        for n in args.sizes:
            r = run(n, Path(tmp), args.sim)
            per_pixel = r["peak_rss_mb"] * 2**20 / r["pixels"]
            print(
                f"| {n} x {n} | {r['pixels']:,} | {r['peak_rss_mb']:,.0f} | {per_pixel:.0f} | {r['wall_s']:.1f} "
                f"| {r['render_pixels_per_s']:,.0f} | {r['mismatches']} |",
                flush=True,
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("render_memory", main))
