"""MikkTSpace frames of a large mesh: time to load the OBJ and to compute its frames.

Writes the generated torus at 100,000 triangles (n_major 250, n_minor 200; 50,451
vertices) as OBJ and as .glb, then times, in this process, ``load_mesh`` (the file's
parser) and ``mesh_frames`` (MikkTSpace per face corner), and the whole of ``tanspace
frames`` (Python's start and imports, load, frames, the .npz) in a child process; best
of ``--repeat``.
A second mesh adds every kind of trouble MikkTSpace has a rule for (its rule meshes,
tanspace.mesh.rulemeshes, repeated side by side to about 10k triangles): the fans the
group-with-any triangles touch are built one corner at a time.

    python bench/frames_speed.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from tanspace.exits import guarded
from tanspace.mesh.frames import mesh_frames
from tanspace.mesh.load import Material, Mesh, load_mesh
from tanspace.mesh.rulemeshes import RULE_MESHES
from tanspace.mesh.testmeshes import torus
from tanspace.mesh.write import write_gltf, write_obj


def _best(fn, repeat: int) -> tuple[float, object]:
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def _troubled(copies: int) -> Mesh:
    """The rule meshes side by side, ``copies`` times (each copy shifted along z)."""
    parts = [RULE_MESHES[name].build() for name in RULE_MESHES]
    pos, nrm, uv, corners, sizes = [], [], [], [], []
    base = 0
    for k in range(copies):
        for m in parts:
            pos.append(m.positions + np.array([0.0, 0.0, 3.0 * k]))
            nrm.append(m.normals)
            uv.append(m.uv)
            corners.append(m.corners + base)
            sizes.append(m.poly_size)
            base += m.vertices
    from tanspace.mesh.load import fan_triangles

    corners_all, size_all = np.concatenate(corners), np.concatenate(sizes)
    faces, face_corner, _ = fan_triangles(corners_all, size_all)
    return Mesh(
        Path("troubled.generated"),
        "generated",
        np.concatenate(pos),
        np.concatenate(nrm),
        np.concatenate(uv),
        None,
        faces,
        np.zeros(len(faces), dtype=np.int64),
        [Material("troubled")],
        corners=corners_all,
        poly_size=size_all,
        face_corner=face_corner,
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of each step; the fastest is printed")
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="tanspace-bench-") as tmp:
        work = Path(tmp)
        big = torus(n_major=250, n_minor=200)
        meshes = {
            "torus .obj": (big, ".obj"),
            "torus .glb": (big, ".glb"),
            "rule meshes x 50 .obj": (_troubled(50), ".obj"),
        }
        for label, (mesh, suffix) in meshes.items():
            path = work / f"{label.split()[0]}{suffix}"
            (write_obj if suffix == ".obj" else lambda p, m: write_gltf(p, m, {}))(path, mesh)
            t_load, loaded = _best(lambda p=path: load_mesh(p), args.repeat)
            t_frames, frames = _best(lambda m=loaded: mesh_frames(m), args.repeat)
            cmd = [sys.executable, "-m", "tanspace.cli", "frames", "--mesh", str(path), "--out", str(work / "f.npz")]
            t_cli, _ = _best(lambda c=cmd: subprocess.run(c, check=True, capture_output=True), args.repeat)
            rows.append((label, loaded.triangles, len(loaded.corners), t_load, t_frames, t_cli, frames.degenerate_uv))
    print(f"{os.cpu_count()} cores; best of {args.repeat}")
    print("| mesh | triangles | corners | load_mesh s | mesh_frames s | `tanspace frames` s | zero-UV triangles |")
    print("|---|---|---|---|---|---|---|")
    for label, tris, corners, t_load, t_frames, t_cli, gwa in rows:
        print(f"| {label} | {tris:,} | {corners:,} | {t_load:.2f} | {t_frames:.2f} | {t_cli:.2f} | {gwa:,} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("frames_speed", main))
