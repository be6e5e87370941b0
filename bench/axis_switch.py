"""Where the robust maps switch to the z polar axis: PSNR and the share of axis-seam
pixels against AXIS_SWITCH_C, per generated test mesh, through robust's bit-exact model.

A texel takes the z axis where sqrt(1 - Ny^2) < AXIS_SWITCH_C. A switch mixes two
frames wherever bilinear filtering straddles it (an axis seam), so fewer and shorter
switches are better; but with the y axis close to its pole the frame turns fast from
texel to texel. This prints both effects for each value.

    python bench/axis_switch.py
"""

from __future__ import annotations

import argparse
import tempfile
from pathlib import Path

import tanspace.mesh.rebake as rebake
from tanspace.exits import guarded
from tanspace.mesh.testmeshes import TEST_MESHES
from tanspace.model.spec import DEFAULT
from tanspace.registry import role
from tanspace.render.run import model_render


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--values", type=float, nargs="+", default=[0.1, 0.2, 0.3, 0.5, 0.7071])
    ap.add_argument("--size", type=int, default=256, help="render size (square)")
    args = ap.parse_args()
    from tanspace.report.meshes import mesh_scene

    robust = role("pole_safe")
    print("| AXIS_SWITCH_C | " + " | ".join(f"{n}: PSNR dB, seam pixels" for n in TEST_MESHES) + " |")
    print("|---|" + "---|" * len(TEST_MESHES))
    with tempfile.TemporaryDirectory(prefix="tanspace-bench-") as tmp:
        for c in args.values:
            rebake.AXIS_SWITCH_C = c
            cells = []
            for name in TEST_MESHES:
                scene, _ = mesh_scene(name, Path(tmp), (args.size, args.size))
                s = model_render(scene, robust, DEFAULT)
                seam = s["causes"]["axis seam"]
                cells.append(f"{s['psnr_db']:.1f}, {100 * seam['frac']:.2f}%")
            print(f"| {c:g} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("axis_switch", main))
