"""Meshes nobody here made, through the RTL: the README's table of them.

    python bench/real_meshes.py DIR [--size 512]

DIR holds the files (fetched, never committed): DamagedHelmet.glb,
NormalTangentMirrorTest.glb, NormalTangentTest.glb, PenguinBaseMesh.obj (+ .mtl) from
github.com/asny/three-d (examples/assets, examples/assets/gltf) and
AlphaBlendModeTest.glb from github.com/mikedh/trimesh (models). A file that is missing
is left out, with a line. The penguin has no normal map of its own: it gets the
helmet's (taken out of the .glb); penguin_nonormals.obj is the penguin with its ``vn``
lines (and its faces' normal indices) removed, written into a scratch folder.
DamagedHelmet is mirrored across x = 0: it is rendered with and without ``--mirror-x``.

Each row is `tanspace render --mesh FILE --size N x N` through pipe, then robust, on
Verilator (every output checked against the model), with the map re-baked in memory,
and again with ``--unique-uv`` (a unique UV set; not for the ``--mirror-x`` row); the
figures are the renders' stats.json: the share of covered texels that several
triangles share and that conflict, the shading normal's error against the truth
(degrees, median / max) with the original map and re-baked, the PSNRs, and the unique
UV set's atlas texels.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from tanspace.exits import guarded
from tanspace.mesh.load import load_mesh

ROWS = (
    ("AlphaBlendModeTest.glb", "AlphaBlendModeTest.glb", ()),
    ("DamagedHelmet.glb", "DamagedHelmet.glb", ()),
    ("DamagedHelmet.glb, `--mirror-x`", "DamagedHelmet.glb", ("--mirror-x",)),
    ("NormalTangentMirrorTest.glb", "NormalTangentMirrorTest.glb", ()),
    ("PenguinBaseMesh.obj", "PenguinBaseMesh.obj", ("helmet map",)),
    ("penguin_nonormals.obj", "penguin_nonormals.obj", ("helmet map",)),
    ("NormalTangentTest.glb", "NormalTangentTest.glb", ()),
)


def _helmet_map(src: Path, work: Path) -> Path | None:
    """The helmet's normal map, out of its .glb, as a file."""
    helmet = src / "DamagedHelmet.glb"
    if not helmet.is_file():
        return None
    for mat in load_mesh(helmet).materials:
        if mat.map_data is not None:
            kind = "png" if mat.map_data[:4] == b"\x89PNG" else "jpg"
            path = work / f"helmet_normal.{kind}"
            path.write_bytes(mat.map_data)
            return path
    return None


def _render(cmd: list[str], out: Path, name: str) -> dict:
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        last = (res.stderr.strip().splitlines() or ["no output"])[-1]
        raise SystemExit(f"real_meshes: {' '.join(cmd)} exited {res.returncode}: {last}")
    return json.loads((out / name / "mesh" / "stats.json").read_text())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir", type=Path, help="the folder holding the files (see above)")
    ap.add_argument("--size", type=int, default=512, help="render size, square (default 512)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="tanspace-bench-") as tmp:
        work = Path(tmp)
        helmet_map = _helmet_map(args.dir, work)
        penguin = args.dir / "PenguinBaseMesh.obj"
        if penguin.is_file():
            kept = [ln for ln in penguin.read_text().splitlines(keepends=True) if not ln.startswith("vn ")]
            text = re.sub(r"(-?\d+/-?\d*)/-?\d+", r"\1", "".join(kept))  # v/vt/vn -> v/vt
            (work / "penguin_nonormals.obj").write_text(text)
        rows = []
        for label, file, extra in ROWS:
            path = (work if file == "penguin_nonormals.obj" and penguin.is_file() else args.dir) / file
            if not path.is_file():
                print(f"real_meshes: {path}: missing, left out", file=sys.stderr)
                continue
            flags = [f for f in extra if f != "helmet map"]
            if "helmet map" in extra:
                if helmet_map is None:
                    print(f"real_meshes: {label}: no helmet map to give it, left out", file=sys.stderr)
                    continue
                flags += ["--normal-map", str(helmet_map)]
            stats = {}
            for core in ("pipe", "robust"):
                for unique in (False, True):
                    if unique and "--mirror-x" in flags:
                        continue  # no texel of a unique UV set is shared: the row without the flip has it
                    name = f"{len(rows)}-{core}-{'u' if unique else 'r'}"
                    cmd = [sys.executable, "-m", "tanspace.cli", "render", "--mesh", str(path), *flags]
                    cmd += ["--variant", core, "--sim", "verilator", "--size", f"{args.size}x{args.size}"]
                    cmd += ["--out", str(work), "--name", name, *(["--unique-uv"] if unique else [])]
                    stats[(core, unique)] = _render(cmd, work, name)
                    print(
                        f"real_meshes: {label}: {core} rendered{' (unique UVs)' if unique else ''}",
                        file=sys.stderr,
                        flush=True,
                    )
            rows.append((label, stats))
    print(f"{args.size}x{args.size} renders through the RTL (Verilator); errors in degrees, median / max")
    print(
        "| mesh | triangles | tangents | normals | texels shared | texels conflicting | original map: error "
        "| re-baked: error | PSNR dB, original | PSNR dB, re-baked (pipe) | PSNR dB, re-baked (robust) "
        "| atlas texels | PSNR dB, unique UVs (pipe) | PSNR dB, unique UVs (robust) |"
    )
    print("|" + "---|" * 14)
    for label, st in rows:
        p, r = st[("pipe", False)], st[("robust", False)]
        pu, ru = st.get(("pipe", True)), st.get(("robust", True))
        o, b = p["rtl_original_normal_err"], p["rtl_normal_err"]
        psnr = lambda x: "inf" if x is None else f"{x:.1f}"  # noqa: E731
        atlas = "-" if pu is None else f"{pu['atlas']['width'] * pu['atlas']['height']:,}"
        print(
            f"| {label} | {p['triangles']:,} | {'file' if p['tangents_from_file'] else 'MikkTSpace'} "
            f"| {'file' if p['normals_from_file'] else 'computed'} | {100 * p['shared_texel_frac']:.1f}% "
            f"| {100 * p['conflicting_texel_frac']:.1f}% | {o['median_deg']:.3g} / {o['max_deg']:.3g} "
            f"| {b['median_deg']:.3g} / {b['max_deg']:.3g} | {psnr(p['rtl_original_psnr_db'])} "
            f"| {psnr(p['psnr_db'])} | {psnr(r['psnr_db'])} | {atlas} "
            f"| {'-' if pu is None else psnr(pu['psnr_db'])} | {'-' if ru is None else psnr(ru['psnr_db'])} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(guarded("real_meshes", main))
