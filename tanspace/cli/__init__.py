"""The ``tanspace`` command line: the verbs of tanspace.verbs; its exit codes are
those of :mod:`tanspace.exits`."""

from __future__ import annotations

import argparse
import sys

from tanspace import exits
from tanspace.cli.common import CheckFailed, pick_sim
from tanspace.inputs import InputError
from tanspace.verbs import VERBS

__all__ = ["CheckFailed", "build_parser", "main", "pick_sim"]


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog="tanspace",
        description="The tanspace command line: formula (9) normal mapping in RTL, its models and their checks.",
        epilog=exits.HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = ap.add_subparsers(dest="cmd", required=True)
    ap.set_defaults(verb_parsers={verb.name: verb.add_to(sub) for verb in VERBS})
    return ap


def main(argv: list[str] | None = None) -> int:
    from tanspace.sim.batch import RtlCheckFailed
    from tanspace.sim.toolchain import ToolchainError

    args, extra = build_parser().parse_known_args(sys.argv[1:] if argv is None else argv)
    if extra:  # said by the verb's parser: its usage, not the whole command's
        args.verb_parsers[args.cmd].error(f"unrecognized arguments: {' '.join(extra)}")

    def run() -> int:
        try:
            return args.func(args)
        except (InputError, ToolchainError) as exc:
            print(f"tanspace: error: {exc}", file=sys.stderr)
            return exits.BAD_INPUT
        except (CheckFailed, RtlCheckFailed) as exc:
            print(f"tanspace: check failed: {exc}", file=sys.stderr)
            return exits.CHECK_FAILED

    return exits.guarded("tanspace", run)


if __name__ == "__main__":
    raise SystemExit(main())
