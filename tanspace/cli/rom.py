"""``tanspace rom``: the ROM images of a format set."""

from __future__ import annotations

import argparse
from pathlib import Path

from tanspace.cli.common import spec_arg
from tanspace.inputs import writable_target
from tanspace.model.spec import DEFAULT, SPEC_HELP


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--spec", type=spec_arg, default=DEFAULT, help=SPEC_HELP)
    p.add_argument("--out", type=Path, default=Path("build/rom"), help="folder (default build/rom)")


def run(args: argparse.Namespace) -> int:
    from tanspace.model.rom import write_roms

    writable_target(args.out, "--out", folder=True)
    for path in write_roms(args.spec, args.out).values():
        print(path)
    return 0
