"""Mesh renders and the re-bake against the map scenes: time and peak memory.

Writes the generated torus at about 10k triangles (n_major 128, n_minor 40: 10,240)
with a 2048 x 2048 map, then, each in a child process (peak RSS from wait4):

1. ``tanspace rebake`` of that mesh and map;
2. a 1024 x 1024 wall render of a 1024 x 1024 map (``--scene wall``: every pixel
   through the RTL);
3. a 1024 x 1024 render of the mesh (``--maps`` from step 1: ray casting, frames and
   sampling, not the re-bake), both through pipe on Verilator, warm builds;

and prints a table with the mesh render's time as a ratio of the wall's, measured in
the same run. Repeat with ``--repeat N`` (the best of N).

    python bench/mesh_speed.py
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

from tanspace.exits import guarded
from tanspace.mesh.testmeshes import write_test_mesh
from tanspace.registry import role

sys.path.insert(0, str(Path(__file__).resolve().parent))
from render_memory import child, map_png


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=1, help="runs of each step; the fastest is printed")
    ap.add_argument("--size", type=int, default=1024, help="render size (square)")
    args = ap.parse_args()
    cli = [sys.executable, "-m", "tanspace.cli"]
    with tempfile.TemporaryDirectory(prefix="tanspace-bench-") as tmp:
        work = Path(tmp)
        paths = write_test_mesh("torus", work / "mesh", map_size=2048, n_major=128, n_minor=40)
        map_png(work / "wall.png", args.size)
        size = f"{args.size}x{args.size}"
        through_pipe = ["--variant", role("formula9").name, "--sim", "verilator", "--out", str(work)]
        steps = {
            "rebake 2048 x 2048, 10,240 triangles": [
                *cli, "rebake", "--mesh", str(paths["obj"]), "--out", str(work / "baked")
            ],
            f"wall {size} (pipe, verilator)": [
                *cli, "render", "--normal-map", str(work / "wall.png"), "--scene", "wall",
                *through_pipe, "--name", "wall",
            ],
            f"mesh {size} (pipe, verilator, --maps)": [
                *cli, "render", "--mesh", str(paths["obj"]), "--maps", str(work / "baked"), "--view", "20,50",
                "--size", size, *through_pipe, "--name", "mesh",
            ],
        }  # fmt: skip
        # warm the batch build once, outside the timings
        child([*steps[f"wall {size} (pipe, verilator)"][:-1], "warm"], "the warm-up render")
        results = {}
        for label, cmd in steps.items():
            runs = [child(cmd, label) for _ in range(args.repeat)]
            results[label] = min(runs)
        pixels = {
            name: json.loads((work / name / scene / "stats.json").read_text())["pixels"]
            for name, scene in (("wall", "wall"), ("mesh", "mesh"))
        }
    wall_s = results[f"wall {size} (pipe, verilator)"][0]
    print(f"{os.cpu_count()} cores; best of {args.repeat}")
    print("| step | wall s (process) | peak RSS MB | pixels | time / wall render |")
    print("|---|---|---|---|---|")
    for label, (sec, rss) in results.items():
        px = pixels["wall"] if label.startswith("wall") else pixels["mesh"] if label.startswith("mesh") else "-"
        ratio = f"{sec / wall_s:.2f}" if label.startswith(("wall", "mesh")) else "-"
        print(f"| {label} | {sec:.1f} | {rss:,.0f} | {px if px == '-' else f'{px:,}'} | {ratio} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("mesh_speed", main))
