"""``tanspace quickstart`` (``make render``): the built-in map through two cores, and a re-baked mesh."""

from __future__ import annotations

import argparse
from pathlib import Path

from tanspace.inputs import writable_target


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, default=Path("renders"), help="folder for the renders (default renders)")
    p.add_argument("--meshes", type=Path, default=Path("build/meshes"), help="where the generated mesh is written")


def run(args: argparse.Namespace) -> int:
    """`make render`: the quick start's renders (tanspace.render.quickstart), one after another."""
    from tanspace.mesh.testmeshes import SHOWCASE, write_test_mesh
    from tanspace.render.quickstart import map_renders, mesh_render

    writable_target(args.out, "--out", folder=True)
    from tanspace.cli import build_parser
    from tanspace.cli.render import run as render

    parser = build_parser()
    for r in map_renders():
        render(parser.parse_args(["render", *r.args, "--out", str(args.out), "--name", r.name]))
    write_test_mesh(SHOWCASE, args.meshes)
    r = mesh_render(args.meshes)
    return render(parser.parse_args(["render", *r.args, "--out", str(args.out), "--name", r.name]))
