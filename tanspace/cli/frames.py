"""``tanspace frames``: a mesh's MikkTSpace tangent frames per face corner, to .npz or .json."""

from __future__ import annotations

import argparse
from pathlib import Path

from tanspace.cli.common import log
from tanspace.inputs import InputError, writable_target


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mesh", type=Path, required=True, help="the mesh (OBJ, glTF .gltf/.glb)")
    p.add_argument(
        "--out", type=Path, required=True, help="OUT.npz, or OUT.json for a small mesh (tanspace/mesh/corners.py)"
    )


def run(args: argparse.Namespace) -> int:
    from tanspace.mesh.corners import SUFFIXES, corner_table, write_corner_table
    from tanspace.mesh.frames import mesh_frames
    from tanspace.mesh.load import MeshError, load_mesh

    if args.out.suffix.lower() not in SUFFIXES:
        raise InputError(f"--out {args.out}: expected a .npz or .json file name")
    writable_target(args.out, "--out")
    try:
        mesh = load_mesh(args.mesh)
    except MeshError as exc:
        raise InputError(str(exc)) from None
    for note in mesh.notes:
        log(f"{args.mesh.name}: {note}")
    frames = mesh_frames(mesh)
    table = corner_table(mesh, frames)
    try:
        write_corner_table(args.out, table)
    except ValueError as exc:
        raise InputError(str(exc)) from None
    log(
        f"frames {args.mesh.name}: {int(table['corners']):,} face corners of {int(table['faces']):,} faces; tangents "
        + ("from the file" if frames.tangents_from_file else "MikkTSpace's")
        + (f"; {frames.degenerate_uv} triangle(s) with zero UV area" if frames.degenerate_uv else "")
        + (f", {frames.degenerate} with two equal positions" if frames.degenerate else "")
        + (f"; {frames.inherited} corner(s) without a tangent of their own" if frames.inherited else "")
        + f" -> {args.out}"
    )
    return 0
