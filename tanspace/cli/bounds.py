"""``tanspace bounds``: the derived error bounds of the bit-exact model per abs(Ny) band."""

from __future__ import annotations

import argparse

from tanspace.cli.common import spec_arg
from tanspace.model.spec import DEFAULT, SPEC_HELP


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--spec", type=spec_arg, default=DEFAULT, help=SPEC_HELP)


def run(args: argparse.Namespace) -> int:
    from tanspace.report.bounds import bounds_text

    print(bounds_text(args.spec))
    return 0
