"""``tanspace rebake``: a mesh's normal maps re-baked into formula (9)'s frame (or into a unique UV set)."""

from __future__ import annotations

import argparse
from pathlib import Path

from tanspace.cli.common import chart_request, log, unique_uv_args
from tanspace.inputs import InputError, int_at_least, writable_target


def _rebake_unique(args: argparse.Namespace, chart) -> int:
    """`rebake --unique-uv`: the unique-UV file <out>/<mesh>.glb, its coverage image and rebake.json."""
    import json

    from PIL import Image

    from tanspace.mesh.asset import load_asset, unique_asset
    from tanspace.mesh.load import MeshError
    from tanspace.mesh.rebake import COVERAGE_COLOURS
    from tanspace.mesh.unique import write_unique_glb

    try:
        source = load_asset(args.mesh, args.normal_map, args.directx, log)
        asset, stored = unique_asset(source, chart, log)
    except MeshError as exc:
        raise InputError(str(exc)) from None
    args.out.mkdir(parents=True, exist_ok=True)
    glb = args.out / f"{args.mesh.stem}.glb"
    write_unique_glb(glb, source.mesh, stored, asset.unique)
    b = asset.unique.baked
    Image.fromarray(COVERAGE_COLOURS[b.coverage]).save(args.out / f"{args.mesh.stem}.coverage.png")
    man = {"format": 2, "kind": "unique-uv", "mesh": args.mesh.name, "mesh_sha1": source.digest, "glb": glb.name}
    man["counts"] = b.counts
    (args.out / "rebake.json").write_text(json.dumps(man, indent=2) + "\n")
    c = b.counts
    log(
        f"{glb.name}: atlas {b.f9.shape[1]} x {b.f9.shape[0]}, {c['covered']:,} texels covered, {c['shared']:,} "
        f"by several triangles, {c['conflicting']} conflicting, {c['pole']} on the pole, {c['gutter']:,} gutter; "
        f"{c['atlas_texels'] / max(c['original_texels'], 1):.2f}x the original maps' texels"
    )
    log(f"-> {glb}")
    return 0


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mesh", type=Path, required=True, help="the mesh (OBJ, glTF .gltf/.glb)")
    p.add_argument("--normal-map", type=Path, help="a map in place of the file's own (a one-material mesh)")
    p.add_argument("--directx", action="store_true", help="the map is DirectX convention (-Y): flip green")
    p.add_argument("--mirror-x", action="store_true", help="bake one side of an x-mirrored mesh; flip n'x on the other")
    p.add_argument(
        "--object-space",
        action="store_true",
        help="write the decoded object-space normals instead (<stem>.object.png: (n + 1) / 2, as Blender bakes them)",
    )
    unique_uv_args(p)
    p.add_argument(
        "--size",
        "--atlas-size",
        dest="atlas_size",
        type=int_at_least(8),
        help="with --unique-uv: an atlas of N x N texels",
    )
    p.add_argument(
        "--out", type=Path, required=True, help="folder for the maps and rebake.json (with --unique-uv: <mesh>.glb)"
    )


def run(args: argparse.Namespace) -> int:
    from tanspace.mesh.asset import load_asset, manifest, rebake_asset
    from tanspace.mesh.load import MeshError
    from tanspace.mesh.rebake import write_baked

    if args.object_space and args.mirror_x:
        raise InputError("--mirror-x with --object-space: an object-space map has no mirror flip")
    chart = chart_request(args)
    writable_target(args.out, "--out", folder=True)
    if chart is not None:
        return _rebake_unique(args, chart)
    try:
        asset = load_asset(args.mesh, args.normal_map, args.directx, log)
        mesh = asset.mesh
        log(
            f"rebake {mesh.path.name}: {mesh.triangles:,} triangles, {mesh.vertices:,} vertices, "
            f"{len(mesh.materials)} material(s); tangents "
            + ("from the file" if asset.frames.tangents_from_file else "MikkTSpace's")
            + (f"; {asset.frames.degenerate_uv} triangle(s) with zero UV area" if asset.frames.degenerate_uv else "")
        )
        baked = rebake_asset(asset, args.mirror_x, log, object_space=args.object_space)
    except MeshError as exc:
        raise InputError(str(exc)) from None
    write_baked(args.out, [b for b in baked if b is not None], manifest(asset, baked, args.mirror_x))
    for b in baked:
        if b is None:
            continue
        c = b.counts
        log(
            f"{b.stem}: {c['covered']:,} texels covered, {c['shared']:,} shared, {c['conflicting']:,} conflicting "
            f"({100 * c['conflicting'] / max(c['covered'], 1):.1f}%)"
            + (f"; without the flip {c['conflicting_without_flip']:,}" if args.mirror_x else "")
            + ("" if args.object_space else f", {c['pole']} on the pole")
            + f", {c['gutter']:,} gutter"
            + (" (object-space normals)" if args.object_space else "")
        )
    log(f"-> {args.out}")
    return 0
