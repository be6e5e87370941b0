"""``tanspace meshes``: the project's generated test meshes (OBJ, glTF) and their maps."""

from __future__ import annotations

import argparse
from pathlib import Path

from tanspace.cli.common import log
from tanspace.inputs import writable_target


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", type=Path, default=Path("build/meshes"), help="folder (default build/meshes)")


def run(args: argparse.Namespace) -> int:
    from tanspace.mesh.testmeshes import TEST_MESHES, write_test_mesh

    writable_target(args.out, "--out", folder=True)
    for name, t in TEST_MESHES.items():
        paths = write_test_mesh(name, args.out)
        log(f"{name}: {t.summary} -> {', '.join(str(p) for k, p in paths.items() if k != 'map')}")
    return 0
