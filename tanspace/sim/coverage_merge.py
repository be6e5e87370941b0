"""``tanspace coverage-merge DIR ...``: the functional coverage of several shards of
the regression (each DIR a shard's ``build/sim``, or one folder they all wrote into),
merged into one summary (tanspace.sim.coverage.merge_functional); exit 1 on a bin no
build hit."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tanspace.sim.build import BUILD, FUNCOV
from tanspace.sim.coverage import functional_files, merge_functional


def add_arguments(ap: argparse.ArgumentParser) -> None:
    ap.add_argument("merge", nargs="+", type=Path, metavar="DIR", help="a shard's build/sim (or any folder of builds)")
    ap.add_argument("--since", type=float, default=0.0, help="only files written at or after this time.time()")


def run(args: argparse.Namespace) -> int:
    files = [f for d in args.merge for f in functional_files(args.since, d)]
    missing = [d for d in args.merge if not d.is_dir()]
    if missing:
        print(f"coverage: error: {', '.join(map(str, missing))}: no such folder", file=sys.stderr)
        return 2
    if not files:
        print(f"coverage: error: no {FUNCOV} under {', '.join(map(str, args.merge))}", file=sys.stderr)
        return 2
    text, empty = merge_functional(files)
    out = BUILD / "cov" / "functional.txt"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text + "\n")
    print(text)
    print(f"-> {out} ({len(files)} builds)")
    if empty:
        print(f"coverage: FAILED: {len(empty)} functional coverage bins no build hit: {', '.join(empty[:8])}")
        return 1
    return 0
