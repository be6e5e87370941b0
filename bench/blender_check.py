"""tanspace's MikkTSpace and decode against Blender's, with the figures the tests only
hold to a threshold (tests/test_mikktspace.py): per mesh, the largest angle between
`tanspace frames`' tangent and Blender's ``calc_tangents()`` over every face corner,
the corners whose bitangent sign differs, and whether tanspace's MikkTSpace fed
Blender's own inputs is bit-exact; then Cycles' object-space normal bake against
`tanspace rebake --object-space` on the texels a single triangle covers.

    python bench/blender_check.py

Needs Blender's Python (.venv-blender, or TS_BLENDER_PYTHON; tanspace/mesh/blender.py).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np

from tanspace.cli import main as tanspace
from tanspace.exits import guarded
from tanspace.maps import read_png16
from tanspace.mesh import blender
from tanspace.mesh.corners import read_corner_table
from tanspace.mesh.load import load_mesh
from tanspace.mesh.mikktspace import mikktspace
from tanspace.mesh.rebake import rasterize
from tanspace.mesh.rulemeshes import RULE_MESHES, write_rule_mesh
from tanspace.mesh.testmeshes import TEST_MESHES, write_test_mesh

#: the meshes baked (one material, most texels covered by one triangle: the others share every texel)
BAKED = ("torus", "seam")


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    cos = (a * b).sum(1) / np.maximum(np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1), 1e-300)
    return np.where((a == b).all(1), 0.0, np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))))


def main() -> int:
    try:
        blender.blender_python()
    except blender.BlenderMissing as exc:
        print(f"blender_check: {exc}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory(prefix="tanspace-bench-") as tmp:
        work = Path(tmp)
        meshes = {name: write_rule_mesh(name, work) for name in RULE_MESHES}
        assets = {name: write_test_mesh(name, work / "assets") for name in TEST_MESHES}
        meshes.update({name: p["obj"] for name, p in assets.items()})
        jobs = [{"kind": "tangents", "obj": str(p), "out": str(work / f"{n}.b.npz")} for n, p in meshes.items()]
        baked = {n: p for n, p in assets.items() if n in BAKED}
        jobs += [
            {"kind": "bake", "obj": str(p["obj"]), "map": str(p["map"]), "size": 256, "out": str(work / f"{n}.k.npz")}
            for n, p in baked.items()
        ]
        blender.run_oracle(jobs)
        print("| mesh | face corners | largest tangent angle to Blender's, deg | signs that differ | "
              "on Blender's inputs |")  # fmt: skip
        print("|---|---|---|---|---|")
        for name, path in meshes.items():
            table = work / f"{name}.npz"
            tanspace(["frames", "--mesh", str(path), "--out", str(table)])
            ours, theirs = read_corner_table(table), dict(np.load(work / f"{name}.b.npz"))
            c = theirs["corner"]
            err = _angle(ours["tangent"][c], theirs["tangent"])
            if name == "ngons":
                exact = "- (Blender triangulates its n-gons its own way)"
            else:
                ts = mikktspace(theirs["position"], theirs["normal"], theirs["uv"], theirs["face_size"])
                same = np.array_equal(ts.tangent, theirs["tangent"]) and np.array_equal(ts.sign, theirs["sign"])
                exact = "bit-exact" if same else "differs"
            signs = int((ours["sign"][c] != theirs["sign"]).sum())
            print(f"| {name} | {int(ours['corners']):,} | {err.max():.2g} | {signs} | {exact} |")
        print("\n| mesh | texels one triangle covers | Cycles bake against rebake --object-space: median deg "
              "| p99 deg | largest |")  # fmt: skip
        print("|---|---|---|---|---|")
        for name, p in baked.items():
            out = work / f"{name}.obj-space"
            tanspace(["rebake", "--mesh", str(p["obj"]), "--object-space", "--out", str(out)])
            png = out / f"{name}_normal.object.png"
            ours = read_png16(png, png.read_bytes()).astype(np.float64).reshape(-1, 3) / 65535.0 * 2.0 - 1.0
            theirs = np.load(work / f"{name}.k.npz")["rgb"].astype(np.float64).reshape(-1, 3) * 2.0 - 1.0
            mesh = load_mesh(p["obj"])
            texel = np.concatenate([t for t, _, _ in rasterize(mesh, np.arange(mesh.triangles), (256, 256))])
            once = np.flatnonzero(np.bincount(texel, minlength=256 * 256) == 1)
            if not once.size:
                print(f"| {name} | 0 (every texel shared) | - | - | - |")
                continue
            e = _angle(ours[once], theirs[once])
            print(f"| {name} | {once.size:,} | {np.median(e):.2g} | {np.percentile(e, 99):.2g} | {e.max():.2g} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("blender_check", main))
