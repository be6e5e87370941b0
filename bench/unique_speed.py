"""The unique-UV re-bake: time and peak memory, and xatlas's share of the time.

Writes the generated torus at 15,360 triangles (n_major 128, n_minor 60) with its
256 x 256 map, then:

1. xatlas alone charting and packing it for a 2048-texel atlas, in this process;
2. `tanspace rebake --unique-uv --size 2048` of it in a child process (wall time and
   peak RSS from wait4: loading, MikkTSpace, xatlas, the re-bake of 4.2 million
   texels, the .glb);

best of ``--repeat``.

    python bench/unique_speed.py [--repeat 2]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from tanspace.exits import guarded
from tanspace.mesh.atlas import chart
from tanspace.mesh.load import load_mesh
from tanspace.mesh.testmeshes import write_test_mesh

sys.path.insert(0, str(Path(__file__).resolve().parent))
from render_memory import child

SIZE = 2048


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2, help="runs of each step; the fastest is printed")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="tanspace-bench-") as tmp:
        work = Path(tmp)
        paths = write_test_mesh("torus", work, n_major=128, n_minor=60)
        mesh = load_mesh(paths["obj"])
        xatlas_s = float("inf")
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            chart(mesh, [(256, 256)], size=SIZE)
            xatlas_s = min(xatlas_s, time.perf_counter() - t0)
        cmd = [sys.executable, "-m", "tanspace.cli", "rebake", "--mesh", str(paths["obj"]), "--unique-uv"]
        cmd += ["--size", str(SIZE), "--out", str(work / "u")]
        runs = [child(cmd, "the unique-UV re-bake") for _ in range(args.repeat)]
        wall, rss = min(runs)
    print(
        f"{os.cpu_count()} cores; best of {args.repeat}; "
        f"the torus at {mesh.triangles:,} triangles, {SIZE} x {SIZE} atlas"
    )
    print("| step | wall s | peak RSS MB | share of the re-bake's time |")
    print("|---|---|---|---|")
    print(f"| xatlas: chart and pack | {xatlas_s:.1f} | - | {100 * xatlas_s / wall:.0f}% |")
    print(f"| `tanspace rebake --unique-uv --size {SIZE}` (process) | {wall:.1f} | {rss:,.0f} | 100% |")
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("unique_speed", main))
